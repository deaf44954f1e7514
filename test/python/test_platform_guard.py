"""The navigator's footprint check on velocity commands (bodyguards.platform.motion_guard)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.motion_guard import MotionGuard, padded
from bodyguards.platform.navigation import GoalRun, NavigationConfig
from bodyguards.platform.pure_pursuit import PursuitConfig
from test_platform_pursuit import BODY, GOAL, START, drive, grid_planner, l_world

LIMITS = DriveLimits(0.8, 1.5)


def room(walls=()) -> core.GridMap:
    """A 6 m x 6 m free room at 2 cm, origin (-3, -3), with ``walls`` as (x0, x1, y0, y1) [m] boxes."""
    res = 0.02
    data = np.zeros((300, 300), np.int8)
    for x0, x1, y0, y1 in walls:
        data[round((y0 + 3) / res):round((y1 + 3) / res), round((x0 + 3) / res):round((x1 + 3) / res)] = core.OCCUPIED
    return core.GridMap(data, res, (-3.0, -3.0))


def guard(grid: core.GridMap, **kwargs) -> MotionGuard:
    g = MotionGuard(BODY, LIMITS, **kwargs)
    g.set_map(grid)
    return g


def test_free_commands_pass_unchanged_and_no_map_means_no_check():
    g = guard(room())
    assert g.command((0.0, 0.0, 0.0), 0.8, 0.3) == (0.8, 0.3)
    assert MotionGuard(BODY, LIMITS).command((0.0, 0.0, 0.0), 0.8, 0.3) == (0.8, 0.3)


def test_a_command_into_a_wall_is_replaced_by_the_nearest_that_stays_clear():
    g = guard(room([(0.5, 0.7, -3.0, 3.0)]))  # a wall 0.2 m in front of the bumper (0.3 m)
    pose = (0.0, 0.0, 0.0)
    assert not g.admissible(pose, 0.8, 0.0)
    v, w = g.command(pose, 0.8, 0.0)
    assert (v, w) != (0.8, 0.0) and g.admissible(pose, v, w)
    assert v < 0.8


def test_a_turn_in_place_that_would_swing_a_corner_into_a_wall_is_not_made():
    # Side by side with a wall: the long body (0.6 m) cannot turn where it is 0.25 m half-wide.
    g = guard(room([(-3.0, 3.0, 0.28, 0.5)]))
    pose = (0.0, 0.0, 0.0)
    assert g.admissible(pose, 0.5, 0.0)
    assert not g.admissible(pose, 0.0, 1.5)
    v, w = g.command(pose, 0.0, 1.5)
    assert g.admissible(pose, v, w) and w <= 0.0  # turns the other way, or not at all


def test_boxed_in_it_stops():
    g = guard(room([(-3.0, 3.0, 0.28, 0.5), (-3.0, 3.0, -0.5, -0.28), (0.33, 0.5, -3.0, 3.0),
                    (-0.5, -0.33, -3.0, 3.0)]))  # 2-3 cm around the (padded) body
    assert g.command((0.0, 0.0, 0.0), 0.8, 0.5) == (0.0, 0.0)


def test_a_robot_touching_a_wall_may_back_away_but_not_press_on():
    g = guard(room([(0.28, 0.5, -3.0, 3.0)]), padding=0.0)  # the bumper already in the wall
    pose = (0.0, 0.0, 0.0)
    assert not g.admissible(pose, 0.3, 0.0)
    assert g.admissible(pose, -0.2, 0.0)


def test_the_roll_out_ends_with_the_path():
    g = guard(room([(0.7, 0.9, -3.0, 3.0)]))
    pose = (0.0, 0.0, 0.0)
    assert not g.admissible(pose, 0.8, 0.0, reach=math.inf)  # 0.4 m in 0.5 s: the bumper reaches the wall
    assert g.admissible(pose, 0.8, 0.0, reach=0.2)  # the path ends before it


def test_clearance_is_the_distance_to_the_nearest_obstacle_cell():
    g = guard(room([(0.5, 0.7, -3.0, 3.0)]))
    assert g.clearance((0.0, 0.0)) == pytest.approx(0.5)
    assert g.clearance((0.6, 1.0)) == 0.0
    assert g.clearance((-2.0, 0.0), reach=1.0) == 1.0  # nothing within reach
    assert MotionGuard(BODY, LIMITS).clearance((0.0, 0.0)) == 1.0  # no map yet


def test_a_robot_asked_to_turn_where_it_cannot_creeps_away_from_the_wall_first():
    g = guard(room([(-3.0, 3.0, -0.6, -0.3)]))  # a wall 0.3 m to the right: too close to turn
    pose = (0.0, 0.0, 0.0)
    assert not g.admissible(pose, 0.0, 1.5)
    v, w = g.command(pose, 0.0, 1.5)
    assert v != 0.0 and g.admissible(pose, v, w)
    base = DiffDrive(room([(-3.0, 3.0, -0.6, -0.3)]), BODY, LIMITS, pose)
    for _ in range(100):  # asked to face the other way, it gets there without touching the wall
        yaw = base.state.yaw
        if abs(abs(yaw) - math.pi) < 0.1:
            break
        v, w = g.command(base.state.pose, 0.0, 1.5)
        assert not base.step(v, w, 0.1).stalled
    assert abs(abs(base.state.yaw) - math.pi) < 0.1
    assert g.clearance(base.state.pose[:2]) >= g.turn_room


def test_a_command_that_would_leave_no_room_to_turn_gives_way_to_one_that_does():
    g = guard(room([(-3.0, 3.0, -0.6, -0.45)]))  # a wall 0.45 m to the right: room to turn, just
    pose = (0.0, 0.0, 0.0)
    assert g.clearance(pose[:2]) > g.turn_room
    v, w = g.command(pose, 0.8, -1.0)  # an arc toward the wall
    assert (v, w) != (0.8, -1.0) and v > 0.0
    end = g._end(pose, v, w, math.inf)
    assert g.clearance(end[:2]) >= g.turn_room or g.clearance(end[:2]) >= g.clearance(pose[:2])
    assert g.command(pose, 0.8, 0.5) == (0.8, 0.5)  # away from it: as asked


def test_padding_grows_the_footprint_outward():
    bigger = padded(BODY, 0.05)
    assert bigger.circumscribed_radius == pytest.approx(BODY.circumscribed_radius + 0.05)
    assert bigger.inscribed_radius > BODY.inscribed_radius
    with pytest.raises(ValueError, match="padding"):
        padded(BODY, -0.1)
    with pytest.raises(ValueError, match="horizon"):
        MotionGuard(BODY, LIMITS, horizon=0.0)
    with pytest.raises(ValueError, match="creep_speed"):
        MotionGuard(BODY, LIMITS, creep_speed=0.0)


@pytest.mark.parametrize("lookahead", [1.0, 1.5, 2.0])
def test_a_follower_that_cuts_the_corner_gets_round_it_without_touching_the_wall(lookahead):
    truth = l_world()
    plan, _ = grid_planner(truth)
    plan.clearance = 0.0  # the searched path hugs the inflation, as in a tight door
    config = NavigationConfig(pursuit=PursuitConfig(lookahead=lookahead), max_recoveries=0)
    step, base, _ = drive(GoalRun(GOAL, plan, config), truth, START)
    assert step.status == "aborted" and base.stalls > 0  # unguarded: into the corner, and stuck there
    step, base, _ = drive(GoalRun(GOAL, plan, config, guard(truth).command), truth, START)
    assert step.status == "succeeded" and base.stalls == 0


def test_the_guard_sees_what_the_base_would_hit():
    truth = l_world()
    g = guard(truth, padding=0.0)
    base = DiffDrive(truth, Footprint(BODY.polygon), LIMITS, START)
    rng = np.random.default_rng(1)
    for _ in range(200):
        pose = (START[0] + rng.uniform(-0.5, 1.5), START[1] + rng.uniform(-0.4, 0.4), rng.uniform(-math.pi, math.pi))
        if base.collides(pose):
            continue
        v, w = rng.uniform(-0.8, 0.8), rng.uniform(-1.5, 1.5)
        base.state = type(base.state)(*pose)
        stalled = any(base.step(v, w, 0.1).stalled for _ in range(5))
        if g.admissible(pose, v, w):
            assert not stalled, (pose, v, w)
