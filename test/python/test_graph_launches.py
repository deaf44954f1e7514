"""tools/graph_launches.py without ROS: its seed lists and what it prints of each launch and of all."""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "tools" / "graph_launches.py"
_SPEC = importlib.util.spec_from_file_location("graph_launches", _PATH)
graph_launches = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(graph_launches)

REACHED = {"status": "reached", "reach_time_s": 500.0, "safety_violations": 0, "longest_stall_s": 12.5, "wall_s": 61.2}


def test_seed_lists_are_ranges_or_lists():
    assert graph_launches.seed_range("0-3") == [0, 1, 2, 3]
    assert graph_launches.seed_range("1,4,7") == [1, 4, 7]
    assert graph_launches.seed_range("5") == [5]
    with pytest.raises(argparse.ArgumentTypeError, match="--seeds"):
        graph_launches.seed_range("a-b")


def test_a_launch_line_names_its_stall():
    line = graph_launches.launch_line("cave", 3, 6, {**REACHED, "longest_stall_s": 322.5})
    assert line == "cave robots 3 seed 6: reached, reach 500.0 s, violations 0, longest stall 322.5 s, wall 61 s"
    assert graph_launches.launch_line("cave", 3, 1, {"status": "no summary.json"}) == \
        "cave robots 3 seed 1: no summary.json, violations -, wall 0 s"


def test_totals_count_only_safe_arrivals():
    unsafe = {**REACHED, "safety_violations": 1, "reach_time_s": 100.0, "longest_stall_s": 900.0}
    slow = {**REACHED, "reach_time_s": 700.0, "longest_stall_s": 40.0}
    line = graph_launches.totals([REACHED, slow, unsafe, {"status": "unreachable"}])
    assert line == "reached 2 of 4 launches: mean reach 600.0 s, longest stall 40.0 s"
    assert graph_launches.totals([{"status": "timeout"}]) == "reached 0 of 1 launches"


def test_a_launch_is_sim_launch_with_its_mission_seed_and_bag():
    out = Path("/tmp/x/cave_3_6")
    command = graph_launches.launch_command("cave", 3, 6, 10.0, "kinematic", out)
    assert command == ["roslaunch", "bodyguards", "sim.launch", "mission:=cave", "robots:=3", "seed:=6", "rate:=10",
                       "platform:=kinematic", "exit:=true", "out:=/tmp/x/cave_3_6"]
    assert graph_launches.launch_command("cave", 3, 6, 10.0, "kinematic", out, bag=True)[-1] == "bag:=true"
    ring = graph_launches.launch_command("office", 3, 0, 10.0, "kinematic", out, bag=True, method="bodyguards-ring")
    assert ring[-2:] == ["method:=bodyguards-ring", "bag:=true"]
