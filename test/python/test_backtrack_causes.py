"""tools/backtrack_causes.py: how far the operator walked away from the goal, and who knew better."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "backtrack_causes.py"


def _run(*args):
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=300)


def test_it_splits_each_seed_and_the_total():
    done = _run("--mission", "tiny_rooms", "--robots", "2", "--seeds", "0-1")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert [line.split(":")[0] for line in lines[:2]] == ["tiny_rooms 2 robots seed 0", "tiny_rooms 2 robots seed 1"]
    away, knew = (float(v) for v in re.match(r"total: walked away ([\d.]+) m, the team knew better for ([\d.]+) m",
                                             lines[2]).groups())
    assert 0.0 <= knew <= away


def test_a_missing_mission_is_a_one_line_error():
    done = _run("--mission", "no_such_world")
    assert done.returncode == 2
    assert done.stderr.startswith("backtrack_causes: ") and len(done.stderr.strip().splitlines()) == 1
