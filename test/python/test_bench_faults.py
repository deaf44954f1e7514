"""``bodyguards bench faults``: fault overrides of a run, the paired tally, the report and its replay."""

from __future__ import annotations

import json

import pytest

from bodyguards import cli
from bodyguards.bench.faults_bench import fault_overrides, faults_specs, replay_command, tally
from bodyguards.bench.runs import run_key, run_task
from bodyguards.world.faults import RobotFailure

FAULTS = fault_overrides(RobotFailure(1, 20.0), 0.3)


def test_fault_overrides_reach_the_simulator_and_the_run_key():
    row = run_task("tiny_rooms", "bodyguards", 2, 0, FAULTS)
    assert json.loads(row["failed_robots"]) == [{"robot": "robot_1", "time_s": 20.0}]
    assert int(row["lost_exchanges"]) > 0
    assert (row["world"], row["method"], row["robots"], row["seed"], row["overrides"]) == run_key(
        "tiny_rooms", "bodyguards", 2, 0, FAULTS)
    assert json.loads(row["overrides"]) == {"fail_robot": 1.0, "fail_time": 20.0, "packet_loss": 0.3}
    with pytest.raises(ValueError, match="fail_robot and fail_time"):
        run_task("tiny_rooms", "bodyguards", 2, 0, {"fail_robot": 1.0})
    with pytest.raises(ValueError, match="packet_loss"):
        run_task("tiny_rooms", "bodyguards", 2, 0, {"packet_loss": 2.0})
    with pytest.raises(ValueError, match="cannot override warp"):
        run_task("tiny_rooms", "bodyguards", 2, 0, {"warp": 1.0})


def _row(world, seed, faults, status="reached", reach=100.0, violations=0):
    key = run_key(world, "bodyguards", 3, seed, faults)
    return {**dict(zip(("world", "method", "robots", "seed", "overrides"), key)), "status": status,
            "reach_time_s": reach if status == "reached" else None, "safety_violations": violations}


def test_the_slow_down_pairs_seeds_that_succeeded_both_ways():
    specs = faults_specs(["office"], "bodyguards", 3, 3, FAULTS)
    rows = [_row("office", 0, None, reach=100), _row("office", 0, FAULTS, reach=130),
            _row("office", 1, None, reach=200), _row("office", 1, FAULTS, status="timeout"),
            _row("office", 2, None, reach=300), _row("office", 2, FAULTS, reach=360, violations=1)]
    stats = tally(rows, specs)["office"]
    assert stats["without"]["runs"] == stats["with"]["runs"] == 3
    assert stats["with"]["reached"] == 2 and stats["with"]["violations"] == 1
    assert stats["with"]["failed_seeds"] == [1, 2] and stats["without"]["failed_seeds"] == []
    assert stats["without"]["mean_reach_time_s"] == pytest.approx(200.0)
    assert stats["with"]["mean_reach_time_s"] == pytest.approx(130.0)
    assert stats["paired_seeds"] == 1 and stats["slowdown"] == pytest.approx(0.3)  # seed 0 only


def test_bench_faults_reports_resumes_and_replays(tmp_path, capsys):
    out = tmp_path / "faults"
    command = ["bench", "faults", "--worlds", "tiny_rooms", "--robots", "2", "--seeds", "2", "--fail", "1@20",
               "--packet-loss", "0.3", "--workers", "1", "--out", str(out)]
    assert cli.main([*command, "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)["tiny_rooms"]
    assert stats["with"]["runs"] == stats["without"]["runs"] == 2
    assert stats["with"]["reached"] == 2 and stats["with"]["violations"] == 0
    assert stats["paired_seeds"] == 2 and stats["slowdown"] is not None

    assert cli.main(command) == 0  # resumes: nothing left to run
    text = capsys.readouterr().out
    assert "4 runs: 0 run now, 4 already in runs.csv" in text and text.splitlines()[0].startswith("world")

    replay = replay_command("tiny_rooms", "bodyguards", 2, 1, FAULTS).split()
    assert replay[:2] == ["bodyguards", "run"] and "--fail" in replay and "--packet-loss" in replay
    assert cli.main([*replay[1:], "--out", str(tmp_path / "replay")]) == 0
    summary = json.loads((tmp_path / "replay" / "summary.json").read_text())
    again = run_task("tiny_rooms", "bodyguards", 2, 1, FAULTS)
    assert summary["reach_time_s"] == pytest.approx(float(again["reach_time_s"]))
    assert summary["lost_exchanges"] == int(again["lost_exchanges"])


def test_bench_faults_rejects_a_failure_outside_the_team(tmp_path, capsys):
    assert cli.main(["bench", "faults", "--robots", "2", "--fail", "2@10", "--out", str(tmp_path)]) == 2
    assert "robot 2 is not in a team of 2" in capsys.readouterr().err
