"""The whole Stage-style stack without ROS: laser -> log-odds mapper -> inflated planning -> pure
pursuit -> differential drive on the ground truth, as stage.launch wires it, on tiny_corridor.

The robot starts at the world's scout pose (1.5, 1.1), so its map cells (0.2 m, aligned with its
start) straddle the world's 0.2 m walls: the opening between the corridors (1.0 m) is only four
cells wide in its map, two after inflation by the Scout-mini's footprint.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from bodyguards import core
from bodyguards.platform.diff_drive import DiffDrive
from bodyguards.platform.laser import Laser
from bodyguards.platform.log_odds_mapper import LogOddsMapper, MapperConfig
from bodyguards.platform.navigation import ACTIVE, SUCCEEDED, GoalRun
from bodyguards.platform.planning import InflatedPlanner
from bodyguards.platform.stage_setup import SCOUT_MINI, load_setup

MISSION = Path(__file__).resolve().parents[2] / "worlds" / "tiny_corridor.yaml"
MAP_PERIOD = 1.0  # [s] the mapper's map_update_interval


def to_map(start, pose):
    """A world pose in the robot's map frame (its start pose)."""
    c, s = math.cos(start[2]), math.sin(start[2])
    dx, dy = pose[0] - start[0], pose[1] - start[1]
    return (c * dx + s * dy, -s * dx + c * dy, pose[2] - start[2])


def run_stack(goal_world, seconds=60.0, noise=0.0):
    setup = load_setup(MISSION, range_noise=noise)
    spec = setup.robots[0]
    base = DiffDrive(setup.truth, spec.footprint, spec.limits, spec.start)
    laser = Laser(spec.laser, seed=2)
    mapper = LogOddsMapper(MapperConfig(resolution=0.2))

    def search(start, goal):  # what the grid planner's plan_path answers
        if not planner.inflated.contains(goal):
            return None, f"goal {goal} is outside the map"
        path = core.astar(planner.inflated, start, goal, core.Traversal.UNKNOWN_FREE)
        if not path.found:
            return None, "no path"
        return [tuple(p) for p in core.simplify_path(planner.inflated, path.cells, core.Traversal.UNKNOWN_FREE)[0]], ""

    planner = InflatedPlanner(SCOUT_MINI, search)  # the navigator plans for the real Scout-mini's size
    goal = to_map(spec.start, (*goal_world, 0.0))[:2]
    run = GoalRun(goal, planner)
    dt, stalls, step, last_map = setup.interval, 0, None, -math.inf
    for k in range(round(seconds / dt)):
        t = k * dt
        cfg = laser.config
        mapper.integrate(to_map(spec.start, base.state.pose), laser.scan(setup.truth, base.state.pose),
                         cfg.angle_min, cfg.angle_increment, cfg.range_min, cfg.range_max)
        if t - last_map >= MAP_PERIOD:
            planner.set_map(mapper.grid())
            last_map = t
        step = run.update(t, to_map(spec.start, base.state.pose))
        if step.status != ACTIVE:
            break
        stalls += base.step(step.v, step.w, dt).stalled
    return step, base, stalls, t


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_reaches_the_other_corridor_through_the_opening(noise):
    step, base, stalls, t = run_stack((10.0, 3.0), noise=noise)
    assert step.status == SUCCEEDED, step.reason
    assert math.hypot(base.state.x - 10.0, base.state.y - 3.0) <= 0.2
    assert stalls == 0
    assert t < 30.0  # about 11 m at up to 0.8 m/s


def test_a_goal_off_the_map_is_aborted_with_the_reason():
    step, base, _, t = run_stack((40.0, 1.0), seconds=20.0)
    assert step.status == "aborted"
    assert "no path to the goal" in step.reason and "outside the map" in step.reason
    assert t == pytest.approx(5.0, abs=0.2)  # planner_patience
    assert math.hypot(base.state.x - 1.5, base.state.y - 1.1) < 0.01  # never moved
