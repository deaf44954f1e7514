"""The embedded simulator with tracked robots: what sim_node keeps on the Stage-style platform."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.frames import Pose2D
from bodyguards.graph.sim_world import SimWorld, start_mismatch
from bodyguards.platform.stage_setup import start_poses
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.bodyguards import BodyGuardsStrategy
from bodyguards.world.mission import load_mission

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def tracked(mission: str = "tiny_rooms", robots: int = 2, frames=None) -> SimWorld:
    path = WORLDS / f"{mission}.yaml"
    sim = build_simulation(load_mission(path), BodyGuardsStrategy(), seed=0, robots=robots,
                           config=SimConfig(dt=0.5, time_limit=600.0))
    if frames is None:
        frames = [Pose2D(*pose) for pose in start_poses(path, robots=robots)]
    w = SimWorld(sim, frames)
    assert w.start() is None
    return w


def test_tracked_robots_start_on_the_platform_starts_with_their_heading():
    frames = [Pose2D(1.5, 0.7, 0.5), Pose2D(0.7, 1.5, -1.0)]
    w = tracked(frames=frames)
    for robot, frame in zip(w.sim.robots, frames):
        assert w.frame(robot.view.name) == frame
        assert robot.view.position == (frame.x, frame.y) and robot.heading == frame.yaw
    operator = w.sim.operator
    assert w.frame("operator") == Pose2D(*operator.view.position, 0.0)


def test_the_platform_starts_are_the_stage_worlds_robots():
    assert start_poses(WORLDS / "tiny_rooms.yaml", robots=2) == ((1.5, 0.7, 0.0), (0.7, 1.5, 0.0))
    three = start_poses(WORLDS / "tiny_rooms.yaml", robots=3)
    assert three[:2] == ((1.5, 0.7, 0.0), (0.7, 1.5, 0.0))  # the third placed near the mission start
    assert all(math.dist(three[2][:2], p[:2]) >= 0.8 for p in three[:2])


def test_tracked_robots_move_only_when_told_and_count_the_way():
    w = tracked()
    robot = w.sim.robots[0]
    start = robot.view.position
    w.set_goal(0, (6.5, 1.5))  # nobody routes goals for tracked robots: the navigator does
    for _ in range(4):
        w.step()
    assert robot.view.position == start and robot.distance == 0.0
    w.set_robot_pose(0, Pose2D(start[0] + 1.0, start[1], 0.3))
    w.set_robot_pose(0, Pose2D(start[0] + 1.0, start[1] + 2.0, 1.2))
    w.step()
    assert robot.view.position == (start[0] + 1.0, start[1] + 2.0) and robot.heading == 1.2
    assert robot.distance == pytest.approx(3.0)
    assert robot.trajectory[-1][1:] == (start[0] + 1.0, start[1] + 2.0)


def test_a_tracked_robot_detects_from_its_true_pose_by_the_engines_rule():
    w = tracked()
    sim = w.sim
    target = min(range(len(sim.adversaries)), key=lambda k: sim.adversaries[k].position[0])
    near = sim.adversaries[target].position
    w.step()
    assert target not in w.detected(0)
    free = sim.truth.known_free()
    ys, xs = np.nonzero(free)
    cells = [sim.truth.center_of((int(x), int(y))) for x, y in zip(xs, ys)]
    spot = min((c for c in cells if 1.0 <= math.dist(c, near) <= sim.params.detection_range - 0.5
                and core.segment_passable(sim.truth, c, near, core.Traversal.KNOWN_FREE)),
               key=lambda c: math.dist(c, near))
    w.set_robot_pose(0, Pose2D(*spot, 0.0))
    w.step()
    assert target in w.detected(0)
    assert w.detected(0)[target].position == pytest.approx(near)
    assert sim.robots[0].view.knowledge.detected[target] == pytest.approx(0.5)  # at the second step


def test_a_tracked_robots_slam_map_counts_in_its_turned_frame_and_sets_the_find_time():
    frame = Pose2D(1.5, 0.7, math.pi / 2)
    w = tracked(frames=[frame, Pose2D(0.7, 1.5, 0.0)])
    sim = w.sim
    res = sim.truth.resolution
    data = np.full((3, 3), core.UNKNOWN, np.int8)
    data[1, 2] = 0  # the cell 0.2 m ahead of the robot: local (0.2, 0) -> world (1.5, 0.9)
    grid = core.GridMap(data, res, (-1.5 * res, -1.5 * res))
    assert w.set_robot_map(0, grid, frame)
    assert not w.set_robot_map(0, grid, frame)  # the same map again changes nothing
    known = sim.robots[0].view.knowledge.grid
    assert np.count_nonzero(known.data >= 0) == 1
    x, y = known.cell_of((1.5, 0.9))
    assert known.data[y, x] == 0
    assert sim.find_time is None
    goal_local = frame.inverse().apply(sim.params.goal)
    big = core.GridMap(np.zeros((7, 7), np.int8), res, (goal_local[0] - 3.5 * res, goal_local[1] - 3.5 * res))
    w.step()
    w.set_robot_map(0, big, frame)
    assert sim.find_time == pytest.approx(0.5)
    assert sim.explored_mask().sum() == 49  # a SLAM map replaces the last one


def test_the_operator_is_judged_on_its_own_map_not_a_resampled_copy():
    w = tracked()
    sim = w.sim
    res = sim.truth.resolution
    operator = sim.operator
    sx, sy = operator.view.position  # a cell centre of the truth
    x, y = sx + 0.3 * res, sy + 0.4 * res  # off the start cell's centre (the start cell always counts as known)
    operator.view.position = (x + res, y)
    # The operator's map lies off the truth's lattice, known free only in a strip that holds
    # the operator but not the centre of the truth's cell it stands in.
    frame = w.frame("operator")
    data = np.full((5, 5), core.UNKNOWN, np.int8)
    data[0, :] = 0
    grid = core.GridMap(data, res, (x - 2.5 * res - frame.x, y - 0.2 * res - frame.y))
    w.set_operator_map(grid, frame)
    cx, cy = sim.truth.cell_of(operator.view.position)
    assert operator.view.knowledge.grid.data[cy, cx] == core.UNKNOWN  # what resampling made of it
    assert w.operator_map_here().data[cy, cx] == 0
    for _ in range(3):
        w.step()
    assert sim.safety.report.unknown_entries == 0
    w.set_operator_path([(x + res, y + 1.0)])  # walks out of the known strip
    for _ in range(8):
        w.step()
    assert sim.safety.report.unknown_entries == 1


def test_a_step_can_last_as_long_as_the_clock_says():
    w = tracked()
    w.step(0.7)
    w.step(0.2)
    assert w.sim.t == pytest.approx(0.9)
    with pytest.raises(ValueError, match="dt"):
        w.step(-0.1)


def test_tracking_needs_one_frame_per_robot_and_only_tracked_robots_take_poses():
    with pytest.raises(ValueError, match="robot_frames"):
        tracked(frames=[Pose2D(1.5, 0.7, 0.0)])
    sim = build_simulation(load_mission(WORLDS / "tiny_rooms.yaml"), BodyGuardsStrategy(), seed=0, robots=1)
    with pytest.raises(RuntimeError, match="not tracked"):
        SimWorld(sim).set_robot_pose(0, Pose2D(1.0, 1.0, 0.0))


@pytest.mark.parametrize(("actual", "ok"), [
    (Pose2D(1.5, 0.7, 0.0), True),
    (Pose2D(1.5004, 0.7, 2 * math.pi), True),
    (Pose2D(1.6, 0.7, 0.0), False),
    (Pose2D(1.5, 0.7, 0.1), False),
])
def test_a_robot_is_at_its_start_only_within_a_millimetre_and_a_milliradian(actual, ok):
    why = start_mismatch(Pose2D(1.5, 0.7, 0.0), actual)
    assert (why is None) == ok
    if not ok:
        assert "expected its start (1.500, 0.700, 0.000)" in why
