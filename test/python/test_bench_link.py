"""The link model of a sweep: ``bench table1 --link packets [--latency S]`` and the run overrides behind it."""

from __future__ import annotations

import json

import pytest

from bodyguards import cli
from bodyguards.bench.runs import run_task, world_path
from bodyguards.bench.table1 import table1_specs
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS
from bodyguards.world.mission import load_mission

PACKETS = {"link": "packets", "latency": 1.0}


def test_a_packets_run_is_the_simulator_on_the_packets_link():
    row = run_task("tiny_rooms", "bodyguards", 2, 0, PACKETS)
    mission = load_mission(world_path("tiny_rooms"))
    sim = build_simulation(mission, METHODS["bodyguards"](), seed=0, robots=2,
                           config=SimConfig(time_limit=mission.time_limit, link="packets", latency=1.0))
    assert sim.run() == row["status"]
    assert float(row["reach_time_s"]) == sim.reach_time
    assert json.loads(row["overrides"]) == PACKETS  # the link stays a name in the run's key
    ideal = run_task("tiny_rooms", "bodyguards", 2, 0)
    assert ideal["overrides"] == ""


def test_a_bad_link_or_latency_names_the_setting():
    with pytest.raises(ValueError, match="link: expected one of ideal, packets"):
        run_task("tiny_rooms", "reference", 1, 0, {"link": "carrier-pigeon"})
    with pytest.raises(ValueError, match="latency"):
        run_task("tiny_rooms", "reference", 1, 0, {"link": "packets", "latency": -1.0})


def test_table1_specs_carry_the_link_only_when_it_is_not_the_ideal_one():
    assert all(spec.overrides == () for spec in table1_specs(["tiny_rooms"], ["bodyguards"], [1], 2))
    specs = table1_specs(["tiny_rooms"], ["bodyguards"], [1], 2, "packets", 0.5)
    assert {dict(spec.overrides)["link"] for spec in specs} == {"packets"}
    assert {dict(spec.overrides)["latency"] for spec in specs} == {0.5}


def test_table1_refuses_a_latency_without_packets(tmp_path, capsys):
    code = cli.main(["bench", "table1", "--worlds", "tiny_rooms", "--methods", "reference", "--seeds", "1",
                     "--latency", "2", "--out", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--latency" in err[0] and "--link packets" in err[0]
    assert not (tmp_path / "runs.csv").exists()


def test_a_table1_sweep_on_the_packets_link_runs_and_names_its_link(tmp_path):
    from bodyguards.bench.sweep import RunSpec

    # Its progress label once formatted every override as a number, and a sweep on the
    # packets link stopped at its first finished run.
    assert RunSpec.make("tiny_rooms", "reference", 1, 0, {"link": "packets", "latency": 0.5}).label() \
        .endswith("latency=0.5 link=packets")
    code = cli.main(["bench", "table1", "--worlds", "tiny_rooms", "--methods", "reference", "--robots", "1",
                     "--seeds", "2", "--link", "packets", "--workers", "1", "--out", str(tmp_path)])
    assert code == 0
    rows = (tmp_path / "runs.csv").read_text().splitlines()
    assert len(rows) == 3 and all('""link"": ""packets""' in row for row in rows[1:])
