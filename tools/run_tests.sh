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

run_suite gtest "$DEVEL/lib/bodyguards/core_test" --gtest_output="xml:$RESULTS/gtest.xml"
[[ -f $RESULTS/gtest.xml ]] && count_junit "$RESULTS/gtest.xml"

run_suite pytest "$VENV/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/test/python" \
  --junitxml="$RESULTS/pytest.xml"
[[ -f $RESULTS/pytest.xml ]] && count_junit "$RESULTS/pytest.xml"

shopt -s nullglob
for t in "$ROOT"/test/rostest/*.test; do
  name=$(basename "$t" .test)
  run_suite "rostest $name" rostest --results-filename "rostest_$name.xml" bodyguards "$(basename "$t")"
done

echo
if [[ ${#failed_suites[@]} -gt 0 ]]; then
  echo "failed suites: ${failed_suites[*]}"
  echo "tests: $passed passed, $failed failed"
  exit 1
fi
echo "tests: $passed passed, $failed failed"
