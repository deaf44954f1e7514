"""The operator strategy: eq:map-update, eq:temporary-h-goal, eq:operator-plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.strategy.operator import OperatorParams, plan_operator, safe_operator_map
from conftest import ascii_grid

PARAMS = OperatorParams(risk_range=2.0, sample_step=0.2, min_cluster_size=1)

# Known room on the left, unknown on the right; the goal lies in the unknown.
ROOM = ascii_grid([
    "##############",
    "#.......??????",
    "#.......??????",
    "#.......??????",
    "#.......??????",
    "##############",
])


def test_temporary_goal_is_a_safe_frontier_never_inside_a_potential_risk_zone():
    plan = plan_operator((1.5, 2.5), ROOM, [], (12.5, 2.5), PARAMS)
    safe = safe_operator_map(ROOM, [], PARAMS)
    x, y = ROOM.cell_of(plan.target)
    assert not safe.zones[y, x]
    assert safe.grid.known_free()[y, x]
    assert core.frontier_mask(safe.grid)[y, x]
    assert not plan.to_goal and math.isfinite(plan.estimate)
    for a, b in zip([(1.5, 2.5), *plan.path[:-1]], plan.path):  # every leg stays in the safe map
        assert core.segment_passable(safe.grid, a, b)


def test_goal_in_the_safe_known_map_is_taken_directly():
    known = ROOM.with_data(np.where(ROOM.data < 0, np.int8(core.FREE), ROOM.data).astype(np.int8))
    plan = plan_operator((1.5, 2.5), known, [], (12.5, 2.5), PARAMS)
    assert plan.to_goal and plan.target == (12.5, 2.5)
    assert plan.estimate == pytest.approx(11.0)
    assert math.dist(plan.path[-1], (12.5, 2.5)) < 0.71


def test_known_risk_region_is_avoided_and_can_trap_the_operator():
    known = ROOM.with_data(np.where(ROOM.data < 0, np.int8(core.FREE), ROOM.data).astype(np.int8))
    blocker = core.Adversary((8.5, 2.5), 3.0)
    plan = plan_operator((1.5, 2.5), known, [blocker], (12.5, 2.5), PARAMS)
    assert plan.path == () and math.isinf(plan.estimate)  # the only corridor is covered: wait


def test_operator_waits_when_nothing_safe_is_left():
    everything_unknown = ROOM.with_data(np.full(ROOM.shape, core.UNKNOWN, np.int8))
    plan = plan_operator((1.5, 2.5), everything_unknown, [], (12.5, 2.5), PARAMS)
    assert plan.path == ()


@pytest.mark.parametrize("field", ["risk_range", "sample_step", "min_cluster_size", "hole_area"])
def test_bad_parameters_are_named(field):
    with pytest.raises(ValueError, match=field):
        OperatorParams(**{field: -1})


def test_an_adversary_sees_through_an_unknown_pocket_the_operator_fills_to_walk():
    """bench safety's generated mission 170: a filled pocket hid part of a known adversary's disc."""
    view = ascii_grid([
        "#########",
        "#...?...#",
        "#########",
    ], resolution=0.2)
    adversary = core.Adversary((1.5, 0.3), 1.2)  # cell (7, 1); the pocket is cell (4, 1)
    safe = safe_operator_map(view, [adversary], OperatorParams(risk_range=1.2, hole_area=0.1))
    assert safe.grid.data[1, 4] == core.OCCUPIED  # filled: never walked through
    assert safe.risk[1, 2] and safe.grid.data[1, 2] == core.OCCUPIED  # seen through it: unsafe
    blind = OperatorParams(risk_range=1.2, hole_area=0.1, potential_zones=False)
    assert safe_operator_map(view, [adversary], blind).risk[1, 2]  # the N-PRZ operator too


def test_bench_safety_mission_170_is_safe_now():
    from bodyguards.bench.safety_bench import mission_world, safety_task
    from bodyguards.world.generate_mission import team_size

    row = safety_task(mission_world(170), "bodyguards", team_size(170), 170)
    assert row["status"] == "reached" and row["safety_violations"] == 0
