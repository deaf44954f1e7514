"""The operator strategy: eq:map-update, eq:temporary-h-goal, eq:operator-plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.strategy.operator import (
    OperatorParams,
    operator_step,
    pick_frontier,
    plan_operator,
    safe_operator_map,
    with_pose_margin,
)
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


def test_with_robots_that_misplace_what_they_map_the_operator_keeps_that_much_farther():
    """E18: a one-cell gap past an adversary (2.9 m range, the gap's cells 3.0 m from it) is
    open to an operator told its robots map exactly, closed to one told they may be 0.28 m off."""
    from bodyguards.agent.knowledge import Knowledge
    from bodyguards.agent.strategy_api import AgentView, MissionParams

    known = ROOM.with_data(np.where(ROOM.data < 0, np.int8(core.FREE), ROOM.data).astype(np.int8))
    plans = []
    for pose_error in (0.0, 0.28):
        knowledge = Knowledge(known, np.zeros(known.shape), np.ones(known.shape, bool))
        knowledge.learn_adversary(0, core.Adversary((8.5, 1.5), 2.9))
        view = AgentView("operator", -1, (1.5, 2.5), knowledge, MissionParams(goal=(12.5, 2.5), pose_error=pose_error))
        plans.append(operator_step(view, PARAMS))
    assert plans[0].mode == "move" and plans[0].target == (12.5, 2.5)
    assert plans[1].mode == "wait" and plans[1].waypoints == ()
    grown, adversaries = with_pose_margin(PARAMS, [core.Adversary((8.5, 1.5), 2.9)], 0.28)
    assert grown.risk_range == pytest.approx(2.28) and adversaries[0].risk_range == pytest.approx(3.18)
    assert with_pose_margin(PARAMS, [], 0.0) == (PARAMS, [])


def test_operator_waits_when_nothing_safe_is_left():
    everything_unknown = ROOM.with_data(np.full(ROOM.shape, core.UNKNOWN, np.int8))
    plan = plan_operator((1.5, 2.5), everything_unknown, [], (12.5, 2.5), PARAMS)
    assert plan.path == ()


@pytest.mark.parametrize("field", ["risk_range", "sample_step", "min_cluster_size", "hole_area", "tie_margin",
                                   "unknown_cost"])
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


# The operator stands beside an unknown cell (a frontier at its feet); the corridor runs on to
# a second frontier towards the goal: chi is the same both ways (g from its feet takes the
# corridor), and only the second one gets the operator anywhere.
CORRIDOR = ascii_grid([
    "##########",
    "#........?",
    "#?########",
])


def test_of_equally_good_frontiers_the_operator_walks_to_the_farthest():
    params = OperatorParams(risk_range=2.0, sample_step=0.2, min_cluster_size=1, hole_area=0.0,
                            potential_zones=False, tie_margin=0.5)
    plan = plan_operator((1.5, 1.5), CORRIDOR, [], (9.5, 1.5), params)
    assert plan.target == (8.5, 1.5)
    assert plan.estimate == pytest.approx(8.0)
    assert math.dist(plan.path[-1], (8.5, 1.5)) < 1e-9


def test_pick_frontier_takes_the_farthest_within_the_margin_and_argmin_without_one():
    near = np.array([0.0, 7.0, 3.0])
    assert pick_frontier(near, np.array([8.0, 8.2, 9.5]), 0.5) == 1
    assert pick_frontier(near, np.array([8.0, 8.2, 9.5]), 0.0) == 0  # the paper's argmin
    assert pick_frontier(near, np.array([9.0, 8.0, 8.1]), 0.5) == 1
    assert pick_frontier(near, np.array([8.0, 9.0, np.inf]), 0.5) == 0


@pytest.mark.parametrize(("unknown_cost", "target"), [(1.0, (1.5, 2.5)), (2.0, (9.5, 1.5))])
def test_unknown_space_that_costs_more_sends_the_operator_round_through_known_space(unknown_cost, target):
    """E12: straight on through nine unknown cells (unknown-as-free: 9 + 2 m), or round the
    known corridor to two unknown cells before the goal (11 + 2 m; with each unknown step
    counted twice, 11 + 4 = 15 m against 2 + 18 m)."""
    hall = ascii_grid([
        "############",
        "#..........#",
        "#.########?#",
        "#.?????????#",
        "############",
    ])
    params = OperatorParams(min_cluster_size=1, potential_zones=False, tie_margin=0.0, unknown_cost=unknown_cost)
    plan = plan_operator((1.5, 3.5), hall, [], (10.5, 3.5), params)
    assert plan.target == target
