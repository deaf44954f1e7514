"""eq:sub-problem: the robot's return events, their LP and the choice of returning at all."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from ortools.linear_solver import pywraplp

from bodyguards import core
from bodyguards.strategy.meeting_lp import solve_meeting_lp
from bodyguards.strategy.operator import OperatorParams
from bodyguards.strategy.returns import (
    ReturnDecision,
    ReturnParams,
    ReturnPlan,
    merge_maps,
    optimize_return,
)
from conftest import ascii_grid

# --- solve_meeting_lp -------------------------------------------------------------------


def test_robot_first_means_no_wait_and_the_operator_sets_the_time():
    for can_wait in (False, True):
        t_com, t_w = solve_meeting_lp(10.0, 6.0, 2.0, 4.0, 2.0, can_wait)  # operator at 13 s, robot at 12 s
        assert t_w == pytest.approx(0.0, abs=1e-9)
        assert t_com == pytest.approx(10.0 + 6.0 / 2.0)


def test_robot_later_the_operator_waits_where_it_may():
    t_com, t_w = solve_meeting_lp(10.0, 6.0, 2.0, 10.0, 1.0, True)  # operator at 13 s, robot at 20 s
    assert t_com == pytest.approx(20.0)
    assert t_w == pytest.approx(20.0 - 13.0)


def test_robot_later_and_no_waiting_is_infeasible():
    assert solve_meeting_lp(10.0, 6.0, 2.0, 10.0, 1.0, False) is None


def test_simultaneous_arrival_needs_no_waiting():
    t_com, t_w = solve_meeting_lp(0.0, 4.0, 1.0, 8.0, 2.0, False)
    assert t_com == pytest.approx(4.0)
    assert t_w == pytest.approx(0.0, abs=1e-9)


def test_a_robot_that_never_arrives_is_infeasible():
    assert solve_meeting_lp(0.0, 4.0, 1.0, math.inf, 2.0, True) is None


@pytest.mark.parametrize("v_h, v_r, name", [(0.0, 1.0, "v_h"), (-1.0, 1.0, "v_h"), (1.0, 0.0, "v_r"),
                                            (1.0, math.nan, "v_r"), (math.inf, 1.0, "v_h")])
def test_bad_speeds_are_rejected(v_h, v_r, name):
    with pytest.raises(ValueError, match=name):
        solve_meeting_lp(0.0, 1.0, v_h, 1.0, v_r, True)


def test_bad_distances_and_times_are_rejected():
    with pytest.raises(ValueError, match="operator_arc"):
        solve_meeting_lp(0.0, -1.0, 1.0, 1.0, 1.0, True)
    with pytest.raises(ValueError, match="robot_travel"):
        solve_meeting_lp(0.0, 1.0, 1.0, math.nan, 1.0, True)
    with pytest.raises(ValueError, match="t:"):
        solve_meeting_lp(math.inf, 1.0, 1.0, 1.0, 1.0, True)


def test_a_reused_solver_gives_the_fresh_answers():
    solver = pywraplp.Solver.CreateSolver("GLOP")
    cases = [(0.0, 3.0, 1.0, 1.0, 1.0, False), (0.0, 3.0, 1.0, 9.0, 1.0, False), (0.0, 3.0, 1.0, 9.0, 1.0, True),
             (5.0, 0.0, 1.5, 0.0, 0.5, True), (2.0, 8.0, 2.0, 2.0, 4.0, False)]
    for case in cases:
        fresh = solve_meeting_lp(*case)
        reused = solve_meeting_lp(*case, solver=solver)
        assert (fresh is None) == (reused is None)
        if fresh is not None:
            assert reused == pytest.approx(fresh)
    assert solver.NumVariables() == 2


def test_a_solver_holding_another_model_is_rejected():
    solver = pywraplp.Solver.CreateSolver("GLOP")
    solver.NumVar(0.0, 1.0, "x")
    with pytest.raises(ValueError, match="solver"):
        solve_meeting_lp(0.0, 1.0, 1.0, 1.0, 1.0, True, solver)


# --- merge_maps ---------------------------------------------------------------------------


def test_merge_prefers_the_robots_known_cells():
    operator = ascii_grid(["..#?", "?.#?"])
    robot = ascii_grid(["#.??", "?..?"])
    operator_before, robot_before = operator.data.copy(), robot.data.copy()
    merged = merge_maps(operator, robot)
    expected = ascii_grid(["#.#?", "?..?"])
    np.testing.assert_array_equal(merged.data, expected.data)
    assert (merged.resolution, merged.origin) == (operator.resolution, operator.origin)
    np.testing.assert_array_equal(operator.data, operator_before)
    np.testing.assert_array_equal(robot.data, robot_before)


def test_merge_rejects_other_geometry():
    with pytest.raises(ValueError, match="shape"):
        merge_maps(ascii_grid(["...", "..."]), ascii_grid(["..", ".."]))
    with pytest.raises(ValueError, match="robot_map"):
        merge_maps(ascii_grid(["..", ".."]), ascii_grid(["..", ".."], resolution=0.5))


# --- params -------------------------------------------------------------------------------


@pytest.mark.parametrize("name, value", [("spacing", math.nan), ("max_robot_candidates", 1),
                                         ("max_meeting_candidates", 0), ("margin", -1.0), ("spacing", math.inf),
                                         ("max_meeting_candidates", 2.5)])
def test_params_are_validated(name, value):
    with pytest.raises(ValueError, match=name):
        ReturnParams(**{name: value})


# --- optimize_return on a corridor world --------------------------------------------------
# The operator's corridor (rows 1-4) runs east to unexplored space. A one-cell gap in its north
# wall (6, 5) opens on space the operator has not seen: too small a frontier to be a temporary
# goal, so the operator heads east. The robot went through the gap and found the target's room.

OPERATOR_ROWS = [
    "##########################",
    "#......................???",
    "#......................???",
    "#......................???",
    "#......................???",
    "######.################???",
    "??????????????????????????",
    "??????????????????????????",
    "??????????????????????????",
]
ROBOT_ROWS = [
    "##########################",
    "#......................???",
    "#......................???",
    "#......................???",
    "#......................???",
    "######.#######????????????",
    "#............#????????????",
    "#............#????????????",
    "##############????????????",
]
GOAL = (3.5, 7.5)
OPERATOR = (2.5, 2.5)
TEMPORARY_GOAL = (19.5, 2.5)  # the east frontier of M-bar_h for these params
OPERATOR_PATH = [(x + 0.5, 2.5) for x in range(3, 20)]
PARAMS = ReturnParams()
MODEL = OperatorParams(risk_range=2.0, sample_step=1.0)  # the operator as the robot models it
V_H = 1.0
T = 100.0


def operator_map() -> core.GridMap:
    return ascii_grid(OPERATOR_ROWS)


def robot_map() -> core.GridMap:
    return ascii_grid(ROBOT_ROWS)


def decide(robot_position, robot_path, robot=None, v_r=2.0, robot_adversaries=(), operator_path=OPERATOR_PATH,
           params=PARAMS) -> ReturnDecision:
    robot = robot_map() if robot is None else robot
    return optimize_return(T, robot_position, robot_path, robot, robot, list(robot_adversaries), OPERATOR,
                           operator_path, operator_map(), [], GOAL, v_r, V_H, params, MODEL)


def in_room():
    return (10.5, 6.5), [(x + 0.5, 6.5) for x in range(9, 1, -1)]


def behind():
    return (1.5, 1.5), [(1.5, 2.5), (1.5, 3.5)]


def arc_to(points, target) -> float:
    """Arc length along the polyline ``points`` to ``target``, which must lie on it."""
    if tuple(points[0]) == tuple(target):
        return 0.0
    total = 0.0
    for a, b in zip(points[:-1], points[1:]):
        a, b, p = np.asarray(a), np.asarray(b), np.asarray(target)
        seg = np.linalg.norm(b - a)
        if abs(np.linalg.norm(p - a) + np.linalg.norm(b - p) - seg) < 1e-9:
            return total + float(np.linalg.norm(p - a))
        total += float(seg)
    raise AssertionError(f"{target} is not on the path")


def robot_travel(plan: ReturnPlan, robot_position, robot_path, robot_nav) -> float:
    """``chi(p_r, p'_r, p_com, M_r)`` recomputed: plan arc to p'_r, then unknown-as-free to p_com."""
    plan_points = [robot_position, *robot_path][: plan.robot_index + 1]
    assert tuple(plan_points[-1]) == plan.robot_waypoint
    field = core.distance_field(robot_nav, plan.meeting_point, core.Traversal.UNKNOWN_FREE)
    cx, cy = robot_nav.cell_of(plan.robot_waypoint)
    plan_arc = sum(math.dist(a, b) for a, b in zip(plan_points[:-1], plan_points[1:]))
    return plan_arc + float(field[cy, cx])


def test_a_shortcut_the_operator_does_not_know_is_worth_a_return():
    position, path = in_room()
    decision = decide(position, path)
    assert decision.should_return
    best = decision.best
    assert best.objective < decision.baseline - PARAMS.margin
    # The meeting point lies on the operator's plan, near the gap, and the LP's constraints hold.
    operator_arc = arc_to([OPERATOR, *OPERATOR_PATH], best.meeting_point)
    assert abs(best.meeting_point[0] - 6.5) <= PARAMS.spacing
    assert best.meeting_time >= T + operator_arc / V_H - 1e-9
    assert best.meeting_time >= T + robot_travel(best, position, path, robot_map()) / 2.0 - 1e-9
    assert best.meeting_time == pytest.approx(T + operator_arc / V_H + best.wait_time)
    assert best.wait_time == 0.0
    assert 0 < decision.lp_solves <= PARAMS.max_robot_candidates * PARAMS.max_meeting_candidates
    assert decision.margin == PARAMS.margin


def test_a_robot_that_knows_nothing_new_does_not_return():
    decision = decide((10.5, 3.5), [(x + 0.5, 3.5) for x in range(11, 18)], robot=operator_map())
    assert not decision.should_return
    assert not decision.news_moves  # the operator would stay at p_g-hat all the same
    assert decision.best is not None
    assert decision.best.objective >= decision.baseline - PARAMS.margin
    # The baseline: the walk to p_g-hat, then its estimate through the unknown east end.
    assert decision.baseline > T + arc_to([OPERATOR, *OPERATOR_PATH], TEMPORARY_GOAL) / V_H


def test_a_robot_that_knows_less_does_not_return():
    less = ascii_grid(["?" * 26] * 9)
    decision = optimize_return(T, (10.5, 3.5), [(12.5, 3.5)], operator_map(), less, [], OPERATOR, OPERATOR_PATH,
                               operator_map(), [], GOAL, 2.0, V_H, PARAMS, MODEL)
    assert not decision.should_return


def test_an_adversary_at_the_shortcut_cancels_the_return():
    position, path = in_room()
    adversary = core.Adversary((6.5, 6.5), 1.5)  # its risk region closes the gap
    decision = decide(position, path, robot_adversaries=[adversary])
    assert not decision.should_return
    twice = decide(position, path, robot_adversaries=[adversary, core.Adversary((6.5, 6.5), 1.5)])
    assert twice == decision


@pytest.mark.parametrize("v_r", [0.25, 0.5, 1.0, 2.0, 4.0])
def test_waiting_happens_only_at_the_temporary_goal(v_r):
    for position, path in (in_room(), behind()):
        best = decide(position, path, v_r=v_r).best
        assert best is not None
        if best.wait_time > 0:
            assert best.meeting_point == TEMPORARY_GOAL


def test_a_slow_robot_behind_the_operator_meets_it_at_the_temporary_goal():
    position, path = behind()
    decision = decide(position, path, v_r=0.5)
    best = decision.best
    assert best is not None
    assert best.meeting_point == TEMPORARY_GOAL
    arrival = T + arc_to([OPERATOR, *OPERATOR_PATH], TEMPORARY_GOAL) / V_H
    travel = robot_travel(best, position, path, robot_map())
    assert best.wait_time > 0
    assert best.meeting_time == pytest.approx(T + travel / 0.5)
    assert best.meeting_time == pytest.approx(arrival + best.wait_time)
    assert decision.lp_solves > 1  # the points on the way were tried too


def test_the_decision_is_deterministic():
    position, path = in_room()
    first = decide(position, path)
    for _ in range(3):
        assert decide(position, list(path)) == first


def test_a_waiting_operator_is_met_where_it_stands():
    position, path = in_room()
    decision = decide(position, path, operator_path=[], v_r=0.5)
    assert decision.best.meeting_point == OPERATOR
    assert decision.best.meeting_time == pytest.approx(T + robot_travel(decision.best, position, path, robot_map())
                                                       / 0.5)
    assert decision.should_return
    # It leaves the plan before its end: the operator would wait for the rest of it.
    assert decision.leaves_plan
    assert decision.best.objective < decision.baseline - PARAMS.margin


def test_the_baseline_is_finishing_the_plan_then_meeting_at_the_temporary_goal():
    position, path = in_room()
    decision = decide(position, path, v_r=0.5)
    arrival = T + arc_to([OPERATOR, *OPERATOR_PATH], TEMPORARY_GOAL) / V_H
    field = core.distance_field(robot_map(), TEMPORARY_GOAL, core.Traversal.UNKNOWN_FREE)
    cx, cy = robot_map().cell_of(path[-1])
    plan_arc = sum(math.dist(a, b) for a, b in zip([position, *path][:-1], path))
    back = T + (plan_arc + float(field[cy, cx])) / 0.5
    # The operator waits at p_g-hat for the robot, then goes on with its news (chi_after).
    assert back > arrival
    assert decision.baseline > back
    assert decision.best.objective <= decision.baseline


def test_a_fast_robot_finishes_its_plan_then_comes_to_a_waiting_operator():
    # Leaving now would bring the robot 4 s sooner: within the margin, it maps on to the end of
    # its plan, and commits to coming then (HybPlan), since the operator waits for it.
    position, path = in_room()
    decision = decide(position, path, operator_path=[], v_r=2.0)
    assert decision.news_moves
    assert not decision.leaves_plan
    assert decision.best.robot_index == len(path)
    assert decision.best.wait_time > 0
    assert decision.should_return


def test_a_return_that_keeps_the_operator_walking_can_wait_for_the_next_decision():
    # The robot mapped the corridor's east end: news that moves the operator on from p_g-hat,
    # but no shortcut. It finishes its plan and still meets the operator there before it arrives.
    east = ascii_grid([row[:23] + ("..." if 1 <= i <= 4 else row[23:]) for i, row in enumerate(OPERATOR_ROWS)])
    position, path = (10.5, 3.5), [(x + 0.5, 3.5) for x in range(11, 14)]
    for v_r in (1.0, 2.0, 4.0):
        decision = decide(position, path, v_r=v_r, robot=east)
        assert decision.news_moves
        assert decision.best.robot_index == len(path) and decision.best.meeting_point == TEMPORARY_GOAL
        assert decision.best.wait_time == 0.0 and decision.best.objective == decision.baseline
        assert not decision.should_return


def test_a_fast_robot_maps_on_and_still_catches_the_operator_on_its_way():
    # Finishing the plan and then meeting the operator half-way beats meeting it at p_g-hat.
    position, path = in_room()
    decision = decide(position, path, v_r=4.0)
    assert decision.best.robot_index == len(path)
    assert decision.best.meeting_point != TEMPORARY_GOAL
    assert decision.best.wait_time == 0.0
    assert decision.should_return


def test_one_meeting_candidate_is_the_temporary_goal():
    position, path = in_room()
    decision = decide(position, path, params=ReturnParams(max_meeting_candidates=1))
    assert decision.best.meeting_point == TEMPORARY_GOAL
    assert decision.lp_solves <= PARAMS.max_robot_candidates


def test_ties_go_to_the_later_departure():
    position = (10.5, 6.5)
    decision = decide(position, [position, position])  # the last waypoint is where the robot stands
    assert decision.best.robot_index == 2


def test_equally_good_plans_leave_as_late_as_possible():
    position, path = in_room()
    for v_r in (0.5, 1.0, 2.0):
        first = decide(position, path, v_r=v_r)
        later = dataclasses.replace(PARAMS, margin=0.0)
        strict = decide(position, path, v_r=v_r, params=later)
        assert first.best.objective <= strict.best.objective + PARAMS.margin
        assert first.best.robot_index >= strict.best.robot_index


def test_a_trapped_robot_has_no_plan():
    trapped = ascii_grid(["#" * 26] * 9)
    trapped.data[6, 10] = core.FREE
    decision = decide((10.5, 6.5), [], robot=trapped)
    assert decision.best is None
    assert decision.lp_solves == 0
    assert not decision.should_return


def test_bad_arguments_are_rejected():
    position, path = in_room()
    with pytest.raises(ValueError, match="v_r"):
        decide(position, path, v_r=0.0)
    with pytest.raises(ValueError, match="params"):
        decide(position, path, params=None)
    with pytest.raises(ValueError, match="robot_map"):
        optimize_return(T, position, path, robot_map(), ascii_grid(["..", ".."]), [], OPERATOR, OPERATOR_PATH,
                        operator_map(), [], GOAL, 1.0, 1.0, PARAMS, MODEL)
