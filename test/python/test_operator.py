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
