"""``bodyguards bench safety``: generated missions, the tally, the JSON, and replaying a failed seed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bodyguards import cli
from bodyguards.bench.safety_bench import mission_world, replay_command, safety_specs, safety_task, tally
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.reference import ReferenceStrategy
from bodyguards.world.generate_mission import ADVERSARIES, generated_mission, team_size

# Measured fields that must replay exactly (wall time and planner timings do not).
REPLAYED = ("status", "sim_time_s", "reach_time_s", "find_time_s", "operator_distance_m", "safety_violations",
            "return_events", "meeting_events", "explored_area_m2")


def test_generated_missions_are_seeded_varied_and_solvable():
    missions = [generated_mission(seed) for seed in range(8)]
    again = generated_mission(3)
    assert (again.start, again.goal, again.adversaries) == (missions[3].start, missions[3].goal,
                                                             missions[3].adversaries)
    np.testing.assert_array_equal(again.truth.data, missions[3].truth.data)
    assert {m.name.rsplit("_", 1)[1] for m in missions} == {"office", "cave"}
    assert len({m.truth.shape for m in missions}) == len(missions)  # sizes vary
    for seed, m in enumerate(missions):
        assert ADVERSARIES[0] <= len(m.adversaries) <= ADVERSARIES[1]
        assert m.robots == team_size(seed) and 1 <= m.robots <= 3
        for point in (m.start, m.goal):
            x, y = m.truth.cell_of(point)
            assert m.truth.known_free()[y, x]
        # A safe route is left after the simulator's jitter moves the adversaries.
        assert build_simulation(m, ReferenceStrategy(), seed=seed).goal_safely_reachable()


def _row(method, seed, status, violations=0):
    return {"world": mission_world(seed), "method": method, "robots": team_size(seed), "seed": seed, "overrides": "",
            "status": status, "safety_violations": violations, "mission": f"m{seed}"}


def test_tally_counts_missions_reached_violations_and_failed_seeds():
    specs = safety_specs(4, ["a", "b"])
    rows = [_row("a", 0, "reached"), _row("a", 1, "timeout"), _row("a", 2, "reached", violations=2),
            _row("a", 3, "unreachable"), _row("b", 0, "reached"), _row("b", 1, "reached"),
            _row("a", 9, "timeout")]  # not one of the specs: ignored
    stats = tally(rows, specs)
    assert stats["a"] == {"missions": 4, "reached": 2, "violations": 1, "failed_seeds": [1, 2, 3],
                          "violation_seeds": [2], "statuses": {"reached": 2, "timeout": 1, "unreachable": 1}}
    assert stats["b"]["missions"] == 2 and stats["b"]["failed_seeds"] == []


def test_bench_json_reports_failed_seeds_that_replay(tmp_path, capsys):
    out = tmp_path / "safety"
    command = ["bench", "safety", "--missions", "2", "--first-seed", "7", "--methods", "reference",
               "--time-limit", "300", "--workers", "1", "--out", str(out)]
    assert cli.main([*command, "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert set(stats) == {"reference"}
    entry = stats["reference"]
    assert {"missions", "reached", "violations", "failed_seeds"} <= set(entry)
    assert entry["missions"] == 2 and sum(entry["statuses"].values()) == 2
    # 300 s is too short for either mission: both fail, each explained by its status.
    assert entry["failed_seeds"] == [7, 8] and entry["statuses"] == {"timeout": 2} and entry["reached"] == 0

    rows = {int(r["seed"]): r for r in _runs(out)}
    seed = entry["failed_seeds"][0]
    again = safety_task(mission_world(seed), "reference", team_size(seed), seed, {"time_limit": 300.0})
    assert {k: again[k] for k in REPLAYED} == pytest.approx({k: rows[seed][k] for k in REPLAYED})

    replay = replay_command(rows[seed]).split()
    assert replay[:2] == ["bodyguards", "run"] and "--time-limit" in replay
    assert cli.main([*replay[1:], "--out", str(tmp_path / "replay")]) == 0
    summary = json.loads((tmp_path / "replay" / "summary.json").read_text())
    assert {k: summary[k] for k in REPLAYED} == pytest.approx({k: rows[seed][k] for k in REPLAYED})

    capsys.readouterr()
    assert cli.main(command) == 0  # resumes: nothing left to run, the same figures
    text = capsys.readouterr().out
    assert "2 runs: 0 run now, 2 already in runs.csv" in text
    seven = rows[7]
    assert (f"reference seed 7: timeout, 0 violations, robots explored {float(seven['explored_fraction']):.0%}, "
            f"the operator knew {float(seven['operator_received_area_m2']):.0f} m2 at 300 s, "
            f"{seven['mission']}") in text


def _runs(folder):
    from bodyguards.bench.runs_csv import RunsFile

    return RunsFile(folder / "runs.csv").load()


def test_bad_generated_mission_and_unknown_method_are_one_line_errors(tmp_path, capsys):
    assert cli.main(["run", "generated:x", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "generated:SEED" in err and "\n" not in err
    assert cli.main(["bench", "safety", "--missions", "1", "--methods", "nope", "--out", str(tmp_path)]) == 2
    assert "unknown method nope" in capsys.readouterr().err
    with pytest.raises(ValueError, match="time_limit"):
        safety_task(mission_world(1), "reference", 1, 1, {"comm_range": 3.0})
    with pytest.raises(ValueError, match="generated:2"):
        safety_task(mission_world(1), "reference", 1, 2)


def test_bench_ends_a_mission_at_its_first_violation_the_same_as_the_full_run():
    """nprz walks generated mission 123 into a risk region; without the bench's rule it runs on."""
    from bodyguards.sim.config import SimConfig
    from bodyguards.strategy.registry import METHODS

    seed = 123
    full = build_simulation(generated_mission(seed), METHODS["nprz"](), seed=seed, config=SimConfig(time_limit=400))
    first = []
    full.listeners.append(lambda sim: first or not sim.safety.report.violations or first.append(sim.t))
    assert full.run() != "violated" and full.safety.report.violations >= 1

    row = safety_task(mission_world(seed), "nprz", team_size(seed), seed)
    assert row["status"] == "violated" and row["success"] == 0
    assert row["safety_violations"] == 1 and row["reach_time_s"] is None
    assert row["sim_time_s"] == pytest.approx(first[0]) and row["sim_time_s"] < full.t
    assert "--end-on-violation" in replay_command(row).split()


def test_mission_719_an_adversary_in_a_one_cell_pocket_is_kept_away_from():
    """The adversary of generated mission 719 stands in the one uncleared cell against a wall; the
    operator once walked into its disc (the pocket was filled and counted as nothing, E6)."""
    seed = 719
    row = safety_task(mission_world(seed), "bodyguards", team_size(seed), seed)
    assert row["safety_violations"] == 0 and row["status"] == "reached"
