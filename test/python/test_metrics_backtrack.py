"""``operator_backtrack_m``: how far the operator walked away from the goal, on the ground truth."""

from __future__ import annotations

import json

import pytest

from bodyguards import cli, core
from bodyguards.bench.runs import world_path
from bodyguards.sim.config import SimConfig
from bodyguards.sim.metrics import operator_backtrack
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS
from bodyguards.world.mission import load_mission


@pytest.fixture(scope="module")
def sim():
    mission = load_mission(world_path("tiny_corridor"))
    return build_simulation(mission, METHODS["reference"](), seed=0, robots=1,
                            config=SimConfig(time_limit=mission.time_limit))


def _safe_path(sim):
    path = core.astar(sim.truth, sim.start, sim.params.goal, blocked=sim.safety.risk_mask)
    assert path.found
    return [(float(x), float(y)) for x, y in path.points]


def test_a_walk_along_the_shortest_safe_path_never_leads_away(sim):
    points = _safe_path(sim)
    sim.operator.trajectory[:] = [(float(k), x, y) for k, (x, y) in enumerate(points)]
    assert operator_backtrack(sim) == pytest.approx(0.0, abs=1e-9)


def test_walking_back_counts_the_way_back_once(sim):
    points = _safe_path(sim)
    ahead = points[:21]  # 20 steps towards the goal, then the same steps back to the start
    walk = ahead + ahead[-2::-1] + points[1:]
    sim.operator.trajectory[:] = [(float(k), x, y) for k, (x, y) in enumerate(walk)]
    field = core.distance_field(sim.truth, sim.params.goal, blocked=sim.safety.risk_mask)
    (x0, y0), (x1, y1) = sim.truth.cell_of(ahead[0]), sim.truth.cell_of(ahead[-1])
    assert operator_backtrack(sim) == pytest.approx(float(field[y0, x0] - field[y1, x1]))
    assert operator_backtrack(sim) > 20 * sim.truth.resolution - 1e-9


def test_a_run_reports_it_in_the_summary(tmp_path):
    assert cli.main(["run", str(world_path("tiny_rooms")), "--robots", "2", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    walked, shortest = summary["operator_distance_m"], summary["shortest_safe_path_m"]
    assert 0.0 <= summary["operator_backtrack_m"] <= (walked - shortest) / 2 + 0.5
