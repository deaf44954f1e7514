#!/usr/bin/env bash
# Runs every test suite (gtest, pytest, rostest) and prints one summary line.
# Usage: tools/run_tests.sh DEVEL_DIR VENV_DIR
set -uo pipefail
DEVEL=$1
VENV=$2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RESULTS=$(mktemp -d)
trap 'rm -rf "$RESULTS"' EXIT
# catkin's setup scripts read unset variables: source them without nounset.
set +u
# shellcheck disable=SC1091
source "$DEVEL/setup.bash"
set -u
export PATH="$VENV/bin:$PATH"
# Artefacts kept after the run (the RViz check's screenshot).
ARTEFACTS=$(cd "$DEVEL/.." && pwd)/test_results
mkdir -p "$ARTEFACTS"
export BODYGUARDS_ARTEFACTS=$ARTEFACTS

have_rviz() {  # rviz, its Python bindings, Xvfb and ImageMagick's import: what rviz_*.test needs
  command -v rviz >/dev/null && command -v Xvfb >/dev/null && command -v import >/dev/null \
    && "$VENV/bin/python" -c "from rviz import bindings" 2>/dev/null
}

failed_suites=()
passed=0
failed=0

run_suite() {  # name, command...
  local name=$1; shift
  echo "=== $name"
  if "$@"; then echo "=== $name: ok"; else echo "=== $name: FAILED"; failed_suites+=("$name"); fi
}

count_junit() {  # add a JUnit XML file's counts to the totals
  read -r t f < <("$VENV/bin/python" - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
suites = [root] if root.tag == "testsuite" else root.iter("testsuite")
tests = fails = 0
for s in suites:
    tests += int(s.get("tests", 0)) - int(s.get("skipped", s.get("disabled", 0)) or 0)
    fails += int(s.get("failures", 0)) + int(s.get("errors", 0))
print(tests, fails)
PY
)
  passed=$((passed + t - f)); failed=$((failed + f))
}

shopt -s nullglob
# Every gtest binary catkin built (core_test, grid_conversions_test, ...).
for t in "$DEVEL"/lib/bodyguards/*_test; do
  [[ -x $t ]] || continue
  name=$(basename "$t")
  run_suite "gtest $name" "$t" --gtest_output="xml:$RESULTS/gtest_$name.xml"
  if [[ -f $RESULTS/gtest_$name.xml ]]; then count_junit "$RESULTS/gtest_$name.xml"; else failed=$((failed + 1)); fi
done

run_suite pytest "$VENV/bin/python" -m pytest -q -rs -p no:cacheprovider "$ROOT/test/python" \
  --junitxml="$RESULTS/pytest.xml"
[[ -f $RESULTS/pytest.xml ]] && count_junit "$RESULTS/pytest.xml"

# Each rostest's test nodes write rosunit-*.xml with their test cases; a test node that
# died before writing one counts as one failure.
for t in "$ROOT"/test/rostest/*.test; do
  name=$(basename "$t" .test)
  if [[ $name == rviz_* ]] && ! have_rviz; then
    echo "=== rostest $name: skipped (needs rviz, python3-rviz, Xvfb and ImageMagick: tools/system_packages.sh)"
    continue
  fi
  out="$RESULTS/rostest_$name"
  mkdir -p "$out"
  # A mission's own output (summary.json, logs) goes with the results, which are removed at exit.
  mission_out=()
  if grep -q '<arg name="out"' "$t"; then mission_out=("out:=$out/mission"); fi
  failures_before=${#failed_suites[@]}
  ROS_TEST_RESULTS_DIR="$out" run_suite "rostest $name" rostest --results-base-dir "$out" \
    --results-filename "rostest_$name.xml" bodyguards "$(basename "$t")" "${mission_out[@]}"
  cases=("$out"/bodyguards/rosunit-*.xml)
  for x in "${cases[@]}"; do count_junit "$x"; done
  if [[ ${#cases[@]} -eq 0 && ${#failed_suites[@]} -gt $failures_before ]]; then failed=$((failed + 1)); fi
done

echo
for shot in "$ARTEFACTS"/*.png; do echo "artefact: $shot"; done
if [[ ${#failed_suites[@]} -gt 0 ]]; then
  echo "failed suites: ${failed_suites[*]}"
  echo "tests: $passed passed, $failed failed"
  exit 1
fi
echo "tests: $passed passed, $failed failed"
