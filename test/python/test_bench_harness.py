"""Experiment harness: ``bodyguards bench table1|sensitivity`` on tiny worlds, pool and Dask."""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

import pytest

from bodyguards import cli
from bodyguards.bench.runs import KEY_COLUMNS, row_key, run_task
from bodyguards.bench.runs_csv import RunsFile
from bodyguards.bench.sweep import open_executor, run_sweep
from bodyguards.bench.table1 import table1_markdown, table1_specs

WORLD = "tiny_corridor"
METHODS = "bodyguards,reference"
SWEEP = ["--worlds", WORLD, "--methods", METHODS, "--robots", "1,2", "--seeds", "2"]
# Columns that measure the machine rather than the mission.
TIMING_COLUMNS = ("wall_time_s", "planning_ms_")


def read_rows(path: Path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_key(rows) -> dict:
    return {(r["world"], r["method"], r["robots"], r["seed"], r["overrides"]): r for r in rows}


def deterministic(row: dict) -> dict:
    return {k: v for k, v in row.items() if not k.startswith(TIMING_COLUMNS)}


@pytest.fixture(scope="module")
def pool_sweep(tmp_path_factory):
    """The 8-run table1 sweep (2 methods x 2 team sizes x 2 seeds) on a process pool."""
    out = tmp_path_factory.mktemp("pool")
    assert cli.main(["bench", "table1", *SWEEP, "--workers", "2", "--out", str(out)]) == 0
    return out


def test_run_task_row_holds_the_key_and_every_summary_field_flat():
    row = run_task(WORLD, "bodyguards", 2, 1)
    assert [row[k] for k in KEY_COLUMNS] == [WORLD, "bodyguards", 2, 1, ""]
    assert row["status"] == "reached" and row["safety_violations"] == 0 and row["success"] == 1
    assert row["strategy"] == "bodyguards"
    assert len(json.loads(row["robot_distance_m"])) == 2
    assert row["planning_ms_robot_cycle_calls"] > 0
    assert row["planning_ms_robot_cycle_p50"] <= row["planning_ms_robot_cycle_p95"]
    assert isinstance(json.loads(row["planning_ms_other"]), dict)
    assert not any(isinstance(v, (dict, list)) for v in row.values())


def test_run_task_applies_overrides_and_rejects_unknown_ones():
    slow = run_task(WORLD, "reference", 1, 0, {"operator_speed": 0.1})
    assert slow["overrides"] == '{"operator_speed": 0.1}'
    assert slow["reach_time_s"] >= slow["operator_distance_m"] / 0.1 - 1.0
    with pytest.raises(ValueError, match="gravity"):
        run_task(WORLD, "reference", 1, 0, {"gravity": 9.8})


def test_table1_writes_one_row_per_run_and_the_table(pool_sweep):
    rows = read_rows(pool_sweep / "runs.csv")
    assert len(rows) == 8 and len(by_key(rows)) == 8
    assert list(rows[0])[:6] == [*KEY_COLUMNS, "success"]
    assert {"find_time_s", "reach_time_s", "operator_distance_m", "safety_violations", "explored_fraction",
            "planning_ms_operator_p95", "sim_time_s", "wall_time_s"} <= set(rows[0])
    assert {(r["method"], r["robots"]) for r in rows} == {(m, n) for m in METHODS.split(",") for n in "12"}
    table = (pool_sweep / "table1.md").read_text().splitlines()
    header = [c.strip() for c in table[2].strip("|").split("|")]
    assert header[:4] == ["Scenario", "Method", "Find T. (s) Case1", "Find T. (s) Case2"]
    assert header[-4:] == ["Success Case1", "Success Case2", "Safety viol. Case1", "Safety viol. Case2"]
    body = [[c.strip() for c in line.strip("|").split("|")] for line in table[4:6]]
    assert [cells[:2] for cells in body] == [["**Tiny Corridor**", "Ours"], ["", "reference"]]
    assert all(len(cells) == len(header) for cells in body)
    assert all(cells[-4:-2] == ["2/2", "2/2"] or cells[-4:-2] == ["**2/2**", "**2/2**"] for cells in body)
    legend = table.index("## Paired statistics") - 2
    assert "Case1: 1 robot, Case2: 2 robots" in table[legend]
    stats = [[c.strip() for c in line.strip("|").split("|")] for line in table[legend + 4:] if line.startswith("| ")]
    assert stats[0][:3] == ["World", "Robots", "Method"] and len(stats) == 1 + 4  # 2 team sizes x 2 methods
    assert {row[2] for row in stats[1:]} == {"Ours", "reference"}


def _row(method, robots, seed, status="reached", violations=0, find=10.0, reach=20.0, dist=5.0):
    return {"world": WORLD, "method": method, "robots": robots, "seed": seed, "overrides": None, "status": status,
            "safety_violations": violations, "find_time_s": find, "reach_time_s": reach, "operator_distance_m": dist}


def test_table1_means_successful_runs_marks_none_with_dashes_and_bolds_the_best():
    specs = table1_specs([WORLD], ["bodyguards", "nprz", "reference"], [1, 2], 2)
    rows = [
        _row("bodyguards", 1, 0, find=10, reach=30), _row("bodyguards", 1, 1, find=20, reach=50),
        _row("bodyguards", 2, 0, reach=99), _row("bodyguards", 2, 1, status="timeout"),
        _row("nprz", 1, 0, violations=2), _row("nprz", 1, 1, violations=1, find=1, reach=2, dist=1),
        _row("nprz", 2, 0, violations=1), _row("nprz", 2, 1, status="unreachable", violations=1),
        _row("reference", 1, 0, find=16, reach=40),  # seed 1 of Case1 missing: 1 run
        _row("reference", 2, 0, find=12, reach=25), _row("reference", 2, 1, find=12, reach=25),
        _row("reference", 1, 7, find=1, reach=1, dist=1),  # a seed not asked for: ignored
    ]
    lines = table1_markdown(rows, specs).splitlines()
    cells = {row[1]: row[2:] for row in ([c.strip() for c in line.strip("|").split("|")] for line in lines[4:7])}
    # Find C1, Find C2, Reach C1, Reach C2, Dist C1, Dist C2, Success C1, Success C2, Viol. C1, Viol. C2
    assert cells == {
        "Ours": ["**15**", "**10**", "**40**", "99", "**5**", "**5**", "**2/2**", "1/2", "**0.0**", "**0.0**"],
        "N-PRZ": ["--", "--", "--", "--", "--", "--", "0/2", "0/2", "1.5", "1.0"],
        "reference": ["16", "12", "**40**", "**25**", "**5**", "**5**", "**1/1**", "**2/2**", "**0.0**", "**0.0**"],
    }
    assert lines[4].startswith("| **Tiny Corridor** | Ours |") and lines[5].startswith("|  | N-PRZ |")


def test_unknown_method_fails_with_one_line_naming_it(tmp_path, capsys):
    code = cli.main(["bench", "table1", "--worlds", WORLD, "--methods", "bodyguards,nosuch", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert code != 0 and "nosuch" in err and "\n" not in err
    assert not (tmp_path / "runs.csv").exists()


def test_runs_file_repairs_a_truncated_last_line(tmp_path):
    runs = RunsFile(tmp_path / "runs.csv")
    for seed in range(3):
        runs.append({"world": WORLD, "method": "m", "robots": 1, "seed": seed, "overrides": "", "note": "a,b"})
    data = runs.path.read_bytes()
    runs.path.write_bytes(data[: len(data) - 7])  # killed in the middle of the third row
    again = RunsFile(runs.path)
    assert [r["seed"] for r in again.load()] == [0, 1]
    assert again.repaired > 0 and runs.path.read_bytes().endswith(b"\n")
    again.append({"world": WORLD, "method": "m", "robots": 1, "seed": 2, "overrides": "", "note": "a,b"})
    rows = RunsFile(runs.path).load()
    assert [r["seed"] for r in rows] == [0, 1, 2] and {r["note"] for r in rows} == {"a,b"}


def _counting_task(world, method, robots, seed, overrides):
    with open(os.environ["BODYGUARDS_TEST_COUNT"], "a") as f:
        f.write(f"{method} {robots} {seed}\n")
    return run_task(world, method, robots, seed, overrides)


def test_resume_runs_only_what_runs_csv_lacks_and_redoes_a_truncated_run(pool_sweep, tmp_path, monkeypatch):
    count = tmp_path / "count.txt"
    monkeypatch.setenv("BODYGUARDS_TEST_COUNT", str(count))
    path = tmp_path / "runs.csv"
    shutil.copy(pool_sweep / "runs.csv", path)
    before = by_key(read_rows(path))
    cut = read_rows(path)[-1]
    data = path.read_bytes()
    path.write_bytes(data[: data.rstrip(b"\n").rfind(b"\n") + 20])  # the last row is cut short
    specs = table1_specs([WORLD], METHODS.split(","), [1, 2], 3)  # one more seed than pool_sweep ran
    with open_executor(workers=2) as executor:
        report = run_sweep(specs, RunsFile(path), executor, task=_counting_task)
    executed = count.read_text().splitlines()
    assert report.skipped == 7 and report.executed == len(executed) == 5 and report.repaired_bytes > 0
    seed_two = [f"{m} {n} 2" for m in METHODS.split(",") for n in (1, 2)]
    assert sorted(executed) == sorted([*seed_two, f"{cut['method']} {cut['robots']} {cut['seed']}"])
    after = by_key(read_rows(path))
    assert len(after) == 12 == len(read_rows(path))
    kept = [k for k in before if after[k]["wall_time_s"] == before[k]["wall_time_s"]]
    assert len(kept) == 7  # the seven complete rows were not run again
    with open_executor(workers=2) as executor:
        assert run_sweep(specs, RunsFile(path), executor, task=_counting_task).executed == 0
    assert len(count.read_text().splitlines()) == 5


def test_sensitivity_velocity_ratio_fixes_the_robot_speed_and_writes_csv_and_plot(tmp_path):
    args = ["bench", "sensitivity", "--param", "velocity-ratio", "--world", WORLD, "--values", "0.25,1",
            "--seeds", "1", "--workers", "2", "--out", str(tmp_path)]
    assert cli.main(args) == 0
    records = read_rows(tmp_path / "velocity_ratio.csv")
    assert [float(r["value"]) for r in records] == [0.25, 1.0]
    assert {"param", "runs", "successes", "mission_time_s_mean", "operator_received_area_m2_mean",
            "return_events_mean"} <= set(records[0])
    for r in records:
        operator_speed = float(r["value"]) * 0.8
        assert float(r["mission_time_s_mean"]) >= float(r["operator_distance_m_mean"]) / operator_speed - 1.0
    runs = read_rows(tmp_path / "velocity_ratio_runs.csv")
    assert {r["overrides"] for r in runs} == {'{"operator_speed": 0.2, "robot_speed": 0.8}',
                                             '{"operator_speed": 0.8, "robot_speed": 0.8}'}
    assert (tmp_path / "velocity_ratio.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sensitivity_comm_range_plots_area_and_return_events(tmp_path):
    args = ["bench", "sensitivity", "--param", "comm-range", "--world", "tiny_rooms", "--values", "1,200",
            "--seeds", "1", "--workers", "2", "--out", str(tmp_path)]
    assert cli.main(args) == 0
    records = {float(r["value"]): r for r in read_rows(tmp_path / "comm_range.csv")}
    assert set(records) == {1.0, 200.0}
    assert all(int(r["runs"]) == 1 for r in records.values())
    # fewer trips back to the operator when the radio reaches further (subsec:parameter)
    assert float(records[200.0]["return_events_mean"]) < float(records[1.0]["return_events_mean"])
    assert float(records[1.0]["operator_received_area_m2_mean"]) > 0
    assert (tmp_path / "comm_range.png").stat().st_size > 5000


def test_dask_cluster_gives_the_process_pool_results(pool_sweep, tmp_path):
    """Last in the file: the in-process cluster starts threads, and the pool forks."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        code = cli.main(["bench", "table1", *SWEEP, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path)])
    assert code == 0
    pool, dask = by_key(read_rows(pool_sweep / "runs.csv")), by_key(read_rows(tmp_path / "runs.csv"))
    assert set(dask) == set(pool) and len(pool) == 8
    for key in pool:
        assert deterministic(dask[key]) == deterministic(pool[key]), key
    assert (tmp_path / "table1.md").read_text() == (pool_sweep / "table1.md").read_text()
    specs = table1_specs([WORLD], METHODS.split(","), [1, 2], 2)
    assert {row_key(r) for r in RunsFile(tmp_path / "runs.csv").load()} == {s.key() for s in specs}
