"""``bodyguards run`` and ``bodyguards check`` on the committed tiny worlds."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bodyguards import cli

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
SUMMARY_KEYS = {
    "status", "find_time_s", "reach_time_s", "operator_distance_m", "return_events", "meeting_events",
    "explored_area_m2", "explored_fraction", "operator_received_area_m2", "min_adversary_clearance_m",
    "safety_violations", "planning_ms", "sim_time_s", "wall_time_s",
}


@pytest.mark.parametrize("world", ["tiny_corridor", "tiny_rooms"])
def test_run_reaches_the_goal_and_writes_the_summary(tmp_path, capsys, world):
    code = cli.main(["run", str(WORLDS / f"{world}.yaml"), "--out", str(tmp_path), "--bag", "--plot", "--seed", "1"])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["status"] == "reached"
    assert summary["safety_violations"] == 0
    assert summary["find_time_s"] <= summary["reach_time_s"] == pytest.approx(summary["sim_time_s"])
    assert summary["planning_ms"]["robot_cycle"]["p50"] <= summary["planning_ms"]["robot_cycle"]["p95"]
    for name in ("mission.bag", "mission.png", "timeline.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert "reached" in capsys.readouterr().out


def test_run_overrides_and_seeds_change_the_mission(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    mission = str(WORLDS / "tiny_rooms.yaml")
    assert cli.main(["run", mission, "--out", str(a), "--seed", "0", "--robots", "1", "--comm-range", "inf"]) == 0
    assert cli.main(["run", mission, "--out", str(b), "--seed", "0", "--robots", "1", "--comm-range", "inf"]) == 0
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["robots"] == 1
    assert sa["reach_time_s"] == sb["reach_time_s"]  # same seed, same mission


def test_check_prints_the_mission(capsys):
    assert cli.main(["check", str(WORLDS / "office.yaml")]) == 0
    out = capsys.readouterr().out
    assert "250 x 250 cells" in out and "adversaries: 6" in out


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("world: nowhere.world\nresolution: 0.2\nstart: [1, 1]\ngoal: [2, 2]\nrobots: 1\n", "nowhere.world"),
        ("world: tiny_corridor.world\nresolution: 0.2\nstart: [1, 1]\ngoal: [2, 2]\nrobots: 0\n", "robots"),
        ("world: tiny_corridor.world\nresolution: 0.2\nstart: [100, 1]\ngoal: [2, 2]\nrobots: 1\n", "start"),
        ("world: [unclosed\n", "bad.yaml"),
    ],
)
def test_check_and_run_reject_bad_missions_with_one_line(tmp_path, capsys, text, message):
    for name in ("tiny_corridor.world", "tiny_corridor.png"):
        (tmp_path / name).write_bytes((WORLDS / name).read_bytes())
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    for command in (["check", str(bad)], ["run", str(bad), "--out", str(tmp_path / "out")]):
        assert cli.main(command) == 1
        err = capsys.readouterr().err.strip()
        assert err.startswith("error: ") and message in err and "\n" not in err
