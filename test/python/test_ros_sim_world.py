"""The embedded simulator driven by navigation goals (bodyguards.graph.sim_world)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import core
from bodyguards.graph.sim_world import PlannedElsewhere, SimWorld
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.world.mission import load_mission

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def world(mission: str = "tiny_rooms", robots: int = 1) -> SimWorld:
    sim = build_simulation(load_mission(WORLDS / f"{mission}.yaml"), PlannedElsewhere("bodyguards"), seed=3,
                           robots=robots, config=SimConfig(dt=0.5, time_limit=600.0))
    w = SimWorld(sim)
    assert w.start() is None
    return w


def test_the_world_never_plans_for_the_agent_nodes():
    """Every world here is built with :class:`PlannedElsewhere`: a planner call would raise."""
    w = world(robots=2)
    for _ in range(20):
        w.step()
    assert w.sim.t > 0 and w.sim.status is None
    with pytest.raises(RuntimeError, match="robot_0: the graph's world does not plan; robot_node does"):
        w.sim.strategy.plan_robot(0.0, w.sim.robots[0].view)
    with pytest.raises(RuntimeError, match="operator: the graph's world does not plan"):
        w.sim.strategy.plan_operator(0.0, w.sim.operator.view)


def test_each_agent_frame_is_the_world_moved_to_its_start_on_the_truth_lattice():
    w = world(robots=2)
    for agent in w.agents():
        name = agent.view.name
        frame = w.frame(name)
        assert (frame.x, frame.y) == agent.view.position and frame.yaw == 0.0
        local = w.local_geometry(name)
        assert local.shape == w.sim.truth.shape
        assert frame.apply(local.origin) == pytest.approx(w.sim.truth.origin)


def test_a_goal_is_reached_at_the_robot_speed_along_free_cells_only():
    w = world()
    robot = w.sim.robots[0]
    goal = (6.5, 1.5)
    w.set_goal(0, goal)
    ended = []
    positions = [robot.view.position]
    while not ended and w.sim.t < 120:
        ended = w.step()
        positions.append(robot.view.position)
    assert ended and ended[0][1].status == "succeeded"
    assert math.dist(robot.view.position, goal) < 1e-3
    step = w.sim.config.dt * w.sim.params.robot_speed
    for a, b in zip(positions, positions[1:]):
        assert math.dist(a, b) <= step + 1e-9
        assert core.segment_passable(w.sim.truth, a, b, core.Traversal.KNOWN_FREE)
    assert robot.distance >= math.dist(positions[0], goal) - 1e-6


@pytest.mark.parametrize("goal", [(4.3, 2.9), (7.7, 3.1)])
def test_a_goal_at_an_odd_angle_is_driven_straight_not_up_a_staircase(goal):
    # move_base's route is pulled taut like a navigation stack's smoothed plan: raw A* goes in
    # 8 directions, and the base turned on the spot at every stair of it.
    w = world()
    robot = w.sim.robots[0]
    w.set_goal(0, goal)
    route = w.navigation[0].path
    assert len(route) <= 3
    start = robot.view.position
    ended, still, before = [], 0, start
    while not ended and w.sim.t < 120:
        ended = w.step()
        still += not ended and math.dist(before, robot.view.position) < 1e-9  # the last step only ends it
        before = robot.view.position
    assert ended and ended[0][1].status == "succeeded"
    assert still == 0
    assert w.sim.t <= math.dist(start, goal) / w.sim.params.robot_speed + 2 * w.sim.config.dt


def test_a_goal_inside_a_wall_or_off_the_map_is_aborted():
    w = world()
    truth = w.sim.truth
    ys, xs = np.nonzero(truth.occupied())
    wall = truth.center_of((int(xs[len(xs) // 2]), int(ys[len(ys) // 2])))
    w.set_goal(0, wall)  # unknown to the robot yet: move_base tries, until it sees the wall
    ended = []
    while not ended and w.sim.t < 300:
        ended = w.step()
    assert ended and ended[0][1].status == "aborted" and ended[0][1].reason == "no path to the goal"
    w.set_goal(0, (-50.0, -50.0))
    ended = w.step()
    assert ended[0][1].status == "aborted" and "off the map" in ended[0][1].reason


def test_the_operator_walks_its_path_and_the_monitor_waits_for_its_first_map():
    w = world()
    operator = w.sim.operator
    start = operator.view.position
    w.set_operator_path([(start[0] + 1.0, start[1])])
    for _ in range(8):  # 1 m at 0.3 m/s
        w.step()
    assert operator.view.position == pytest.approx((start[0] + 1.0, start[1]))
    assert w.sim.safety.report.violations == 0  # no map yet: nothing to judge against
    unknown = core.GridMap(np.full(w.sim.truth.shape, core.UNKNOWN, np.int8), w.sim.truth.resolution,
                           w.local_geometry("operator").origin)
    w.set_operator_map(unknown, w.frame("operator"))
    w.step()
    assert w.sim.safety.report.unknown_entries == 1  # standing where its map knows nothing


def _wall_end(truth: core.GridMap) -> tuple:
    """An occupied cell (x, y) whose cells below, right and below right are free: a wall's end."""
    free = truth.data == 0
    for y, x in zip(*np.nonzero(truth.occupied())):
        if y > 0 and x + 1 < truth.width and free[y - 1, x] and free[y, x + 1] and free[y - 1, x + 1]:
            return int(x), int(y)
    raise AssertionError("no wall end in the truth")


def _round_a_wall_end(truth: core.GridMap) -> tuple:
    """Points [m] round a wall's end (:func:`_wall_end`): below left of it, the corner below
    right, beside it on the right, and below that again."""
    x, y = _wall_end(truth)
    r = truth.resolution
    left, bottom = truth.origin[0] + x * r, truth.origin[1] + y * r
    return ((left + 0.4 * r, bottom - 0.1 * r), (left + 1.05 * r, bottom - 0.05 * r),
            (left + 1.3 * r, bottom + 0.3 * r), (left + 1.5 * r, bottom - 0.5 * r))


def test_walking_round_a_wall_end_through_a_waypoint_is_no_bump():
    # The step runs from below the wall's end through a waypoint past it; the straight chord
    # from start to stop crosses the wall's cell, the path walked does not.
    w = world()
    truth = w.sim.truth
    start, corner, stop, _ = _round_a_wall_end(truth)
    assert not core.segment_passable(truth, start, stop, core.Traversal.KNOWN_FREE)
    operator = w.sim.operator
    operator.view.position = start
    w.set_operator_path([corner, stop])
    w.step(dt=1.0)  # 0.3 m: past the corner to the stop
    assert operator.view.position == pytest.approx(stop)
    assert operator.view.plan.mode == "move" and operator.view.plan.waypoints == ()


def test_a_path_planned_from_where_the_operator_was_is_walked_on_from_where_it_is():
    # The operator node planned from the pose it last heard of, below the wall's end; by the time
    # the world gets the path the operator has walked round the end. Stepping back to the path's
    # first point would cross the wall: a bump that stopped it for good (the graph's stall). It
    # goes straight on to the next point, which its map knows free, instead.
    w = world()
    truth = w.sim.truth
    r = truth.resolution
    planned_at, _, here, on = _round_a_wall_end(truth)
    assert not core.segment_passable(truth, here, planned_at, core.Traversal.KNOWN_FREE)
    assert core.segment_passable(truth, planned_at, on, core.Traversal.KNOWN_FREE)
    assert core.segment_passable(truth, here, on, core.Traversal.KNOWN_FREE)
    w.set_operator_map(core.GridMap(truth.data.copy(), r, w.local_geometry("operator").origin), w.frame("operator"))
    operator = w.sim.operator
    operator.view.position = here
    w.set_operator_path([planned_at, on])
    assert operator.view.plan.waypoints == (on,)
    w.step(dt=1.0)
    assert operator.view.position == pytest.approx(on)
    # Where stepping back is free, the path is walked as sent.
    w.set_operator_path([here, on])
    assert operator.view.plan.waypoints == (here, on)


def test_robots_see_only_by_their_own_sensing():
    w = world(robots=2)
    w.step()
    own = [w.own_map(r.view.name) for r in w.sim.robots]
    assert all(np.count_nonzero(g.data >= 0) > 0 for g in own)
    assert not (own[0].data >= 0).all()
    assert own[0].origin == pytest.approx(w.local_geometry("robot_0").origin)


def faulty_world(faults, robots: int = 1, mission: str = "tiny_rooms") -> SimWorld:
    sim = build_simulation(load_mission(WORLDS / f"{mission}.yaml"), PlannedElsewhere("bodyguards"), seed=3,
                           robots=robots, config=SimConfig(dt=0.5, time_limit=600.0), faults=faults)
    w = SimWorld(sim)
    assert w.start() is None
    return w


def test_a_failed_robot_stops_senses_nothing_and_its_goals_are_aborted():
    from bodyguards.world.faults import FaultSpec, RobotFailure

    w = faulty_world(FaultSpec(failures=(RobotFailure(0, 5.0),)), robots=2)
    failed, other = w.sim.robots
    w.set_goal(0, (6.5, 1.5))
    w.set_goal(1, (6.5, 1.5))
    ended = []
    while w.sim.t < 5.0:
        ended += w.step()
    assert w.failed() == {} and not ended
    ended = w.step()
    assert w.failed() == {"robot_0": 5.0}
    assert [(i, nav.status, nav.reason) for i, nav in ended] == [(0, "aborted", "the robot has failed")]
    where, version = failed.view.position, failed.view.knowledge.version
    before_other = other.view.position
    for _ in range(10):
        w.step()
    assert failed.view.position == where and failed.view.knowledge.version == version
    assert other.view.position != before_other  # the other robot goes on
    w.set_goal(0, (1.5, 1.5))  # a goal sent to a failed robot ends aborted at the next step
    ended = w.step()
    assert [(i, nav.status) for i, nav in ended] == [(0, "aborted")] and failed.view.position == where
    w.cancel(0)
    assert failed.view.plan.mode == "failed"


def test_a_lone_robot_failing_strands_the_operator_in_the_graph_world_too():
    from bodyguards.world.faults import FaultSpec, RobotFailure

    w = faulty_world(FaultSpec(failures=(RobotFailure(0, 1.0),)))
    while w.sim.status is None:
        w.step()
    assert w.sim.status == "stranded" and w.sim.t < 30.0


def test_pose_noise_shifts_what_a_world_moved_robot_maps():
    from bodyguards.world.faults import FaultSpec

    clean, noisy = faulty_world(FaultSpec()), faulty_world(FaultSpec(pose_noise=1.0))
    for w in (clean, noisy):
        w.set_goal(0, (6.5, 1.5))
        while w.sim.t < 20.0:
            w.step()
    assert noisy.sim.faults.pose_error(0, 0.0) != (0.0, 0.0)
    assert not np.array_equal(clean.sim.robots[0].view.knowledge.grid.data,
                              noisy.sim.robots[0].view.knowledge.grid.data)
