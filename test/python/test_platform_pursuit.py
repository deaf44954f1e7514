"""Pure pursuit and the navigator's goal logic, closed loop on simulated differential-drive robots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.navigation import ABORTED, ACTIVE, SUCCEEDED, GoalRun, NavigationConfig
from bodyguards.platform.planning import InflatedPlanner
from bodyguards.platform.pure_pursuit import REACHED, STUCK, TRACKING, PurePursuit, PursuitConfig
from conftest import ascii_grid

DT = 0.1
BODY = Footprint.rectangle(0.6, 0.5)


def open_field(size: float = 12.0, res: float = 0.1) -> core.GridMap:
    n = round(size / res)
    return core.GridMap(np.zeros((n, n), dtype=np.int8), res, (-size / 2, -size / 2))


def distance_to_polyline(p, path) -> float:
    best = math.inf
    for a, b in zip(path, path[1:]):
        a, b = np.asarray(a), np.asarray(b)
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        best = min(best, float(np.hypot(*(a + t * (b - a) - p))))
    return best


def follow(path, start, config=None, grid=None, steps=600):
    config = config or PursuitConfig()
    base = DiffDrive(grid or open_field(), BODY, DriveLimits(config.max_speed, config.max_turn_rate), start)
    follower = PurePursuit(path, config)
    trace, commands = [], []
    for k in range(steps):
        cmd = follower.update(base.state.pose, k * DT)
        commands.append(cmd)
        if cmd.state != TRACKING:
            break
        base.step(cmd.v, cmd.w, DT)
        trace.append(base.state.pose)
    return commands, trace, base


@pytest.mark.parametrize(
    ("path", "start", "max_deviation"),
    [
        ([(0.0, 0.0), (4.0, 0.0)], (0.0, 0.0, 0.0), 0.05),
        ([(0.0, 0.0), (3.0, 0.0), (3.0, 3.0)], (0.0, 0.0, 0.0), 0.35),  # L: the corner is cut, a little
        ([(0.0, 0.0), (3.0, 0.0), (3.0, 3.0)], (0.0, 0.2, 0.5), 0.4),  # off the path and askew
    ],
)
def test_reaches_the_goal_within_tolerance_and_limits(path, start, max_deviation):
    cfg = PursuitConfig()
    commands, trace, base = follow(path, start, cfg)
    assert commands[-1].state == REACHED
    assert math.hypot(base.state.x - path[-1][0], base.state.y - path[-1][1]) <= cfg.goal_tolerance
    assert all(abs(c.v) <= cfg.max_speed + 1e-9 and abs(c.w) <= cfg.max_turn_rate + 1e-9 for c in commands)
    assert max(distance_to_polyline(np.array(p[:2]), path) for p in trace) <= max_deviation
    length = sum(math.dist(a, b) for a, b in zip(path, path[1:]))
    assert len(trace) * DT < 1.6 * length / cfg.max_speed + 3.0  # no dawdling


def test_a_goal_behind_the_robot_is_turned_to_first():
    follower = PurePursuit([(0.0, 0.0), (-3.0, 0.0)])
    cmd = follower.update((0.0, 0.0, 0.0), 0.0)
    assert cmd.v == 0.0 and abs(cmd.w) == pytest.approx(1.5)
    commands, _, base = follow([(0.0, 0.0), (-3.0, 0.0)], (0.0, 0.0, 0.0))
    assert commands[-1].state == REACHED
    assert base.state.x == pytest.approx(-3.0, abs=0.2)


def test_the_arc_is_kept_when_the_turn_rate_saturates():
    cfg = PursuitConfig(lookahead=0.5, max_turn_rate=0.5)
    a = math.radians(50.0)
    follower = PurePursuit([(0.0, 0.0), (3.0 * math.cos(a), 3.0 * math.sin(a))], cfg)
    cmd = follower.update((0.0, 0.0, 0.0), 0.0)  # the pursued point is 50 degrees off, 0.5 m away
    assert abs(cmd.w) == pytest.approx(0.5)
    assert cmd.w / cmd.v == pytest.approx(2.0 * math.sin(a) / 0.5, rel=1e-6)
    assert cmd.v < cfg.max_speed


def test_progress_never_skips_the_middle_of_a_hairpin():
    path = [(0.0, 0.0), (4.0, 0.0), (4.0, 0.6), (0.0, 0.6)]
    _, trace, base = follow(path, (0.0, 0.0, 0.0), PursuitConfig(lookahead=0.4))
    assert max(p[0] for p in trace) > 3.5  # it went round the far end
    assert math.hypot(base.state.x, base.state.y - 0.6) <= 0.2


def test_a_robot_that_does_not_move_is_stuck_after_stuck_time():
    cfg = PursuitConfig(stuck_time=3.0, stuck_distance=0.1)
    follower = PurePursuit([(0.0, 0.0), (5.0, 0.0)], cfg)
    states = [follower.update((0.5, 0.0, 0.0), k * DT).state for k in range(40)]
    first_stuck = states.index(STUCK)
    assert first_stuck * DT == pytest.approx(3.0, abs=DT)
    assert set(states[:first_stuck]) == {TRACKING}


def test_a_robot_that_creeps_on_is_not_stuck():
    cfg = PursuitConfig(stuck_time=3.0, stuck_distance=0.1)
    follower = PurePursuit([(0.0, 0.0), (5.0, 0.0)], cfg)
    states = [follower.update((0.5 + 0.005 * k, 0.0, 0.0), k * DT).state for k in range(100)]
    assert STUCK not in states


def test_stuck_against_a_wall_in_closed_loop():
    grid = open_field()
    data = grid.data.copy()
    cx, _ = grid.cell_of((2.0, 0.0))
    data[:, cx] = core.OCCUPIED  # a wall the path goes through
    commands, _, base = follow([(0.0, 0.0), (4.0, 0.0)], (0.0, 0.0, 0.0), PursuitConfig(stuck_time=2.0),
                               grid=grid.with_data(data))
    assert commands[-1].state == STUCK
    assert base.state.x < 2.0


# ---- GoalRun: plan, follow, replan, end -----------------------------------------------------
L_WORLD = [  # row 0 last: the top row is the one furthest from the origin
    "####################",
    "#..................#",
    "#..................#",
    "#..................#",
    "#..................#",
    "#..................#",
    "#..................#",
    "#############......#",
    "#############......#",
    "#############......#",
    "#############......#",
    "#############......#",
    "#############......#",
    "####################",
]


def l_world() -> core.GridMap:
    """An L of 1.2 m wide corridors at 0.2 m: along the top from x = 0.2 m, then down at x = 2.6..3.8 m."""
    return ascii_grid(L_WORLD[::-1], resolution=0.2)


START = (0.9, 2.1, 0.0)  # in the top arm
GOAL = (3.1, 0.5)  # at the bottom of the right arm
CLOSE_RIGHT_ARM = (7, slice(13, 19))  # a row of cells across the right arm


def grid_planner(known: core.GridMap):
    """The navigator's planner with the core's A* (and OMPL shortcuts) in place of the grid planner node."""
    calls = []

    def search(start, goal):
        calls.append((start, goal))
        path = core.astar(planner.inflated, start, goal, core.Traversal.UNKNOWN_FREE)
        if not path.found:
            return None, f"no path from {start} to {goal}"
        points, _ = core.simplify_path(planner.inflated, path.cells, core.Traversal.UNKNOWN_FREE)
        return [tuple(p) for p in points], ""

    planner = InflatedPlanner(Footprint.rectangle(0.6, 0.5), search)
    planner.set_map(known)
    return planner, calls


def drive(run: GoalRun, truth: core.GridMap, start, seconds: float = 60.0):
    cfg = run.config.pursuit
    base = DiffDrive(truth, BODY, DriveLimits(cfg.max_speed, cfg.max_turn_rate), start)
    base.stalls = 0
    step = None
    for k in range(round(seconds / DT)):
        step = run.update(k * DT, base.state.pose)
        if step.status != ACTIVE:
            return step, base, k * DT
        base.stalls += base.step(step.v, step.w, DT).stalled
    return step, base, seconds


def test_goal_run_reaches_a_goal_round_the_corner():
    truth = l_world()
    plan, calls = grid_planner(truth)
    run = GoalRun(GOAL, plan, NavigationConfig(replan_period=1.0))
    step, base, t = drive(run, truth, START)
    assert step.status == SUCCEEDED
    assert math.hypot(base.state.x - 3.1, base.state.y - 0.5) <= 0.2
    assert base.stalls == 0  # never touched a wall
    assert len(calls) == pytest.approx(t / 1.0, abs=2)  # replanned about every second


def test_goal_run_aborts_with_a_reason_when_no_path_exists():
    truth = l_world()
    data = truth.data.copy()
    data[CLOSE_RIGHT_ARM] = core.OCCUPIED  # close the vertical arm
    closed = truth.with_data(data)
    plan, _ = grid_planner(closed)
    run = GoalRun(GOAL, plan, NavigationConfig(planner_patience=2.0))
    step, _, t = drive(run, closed, START)
    assert step.status == ABORTED
    assert "no path to the goal (3.10, 0.50)" in step.reason and "no path from" in step.reason
    assert t == pytest.approx(2.0, abs=0.15)
    assert (step.v, step.w) == (0.0, 0.0)


def test_goal_run_aborts_when_the_robot_is_stuck():
    truth = l_world()
    data = truth.data.copy()
    data[CLOSE_RIGHT_ARM] = core.OCCUPIED  # a wall the planner does not know about
    plan, _ = grid_planner(truth)
    run = GoalRun(GOAL, plan, NavigationConfig(pursuit=PursuitConfig(stuck_time=3.0)))
    step, base, _ = drive(run, truth.with_data(data), START)
    assert step.status == ABORTED
    assert step.reason.startswith("stuck at") and "after 2 recoveries" in step.reason
    assert run.recoveries == 2
    assert base.state.y > 1.4


def test_a_stuck_robot_backs_up_and_plans_again_before_it_gives_up():
    truth = l_world()
    plan, _ = grid_planner(truth)
    run = None

    def first_cuts_the_corner(start, goal):  # a first path straight through the corner's wall
        return ([start, goal], "") if run.recoveries == 0 else plan(start, goal)

    run = GoalRun(GOAL, first_cuts_the_corner, NavigationConfig(pursuit=PursuitConfig(stuck_time=2.0)))
    cfg = run.config
    speeds = []
    base = DiffDrive(truth, BODY, DriveLimits(cfg.pursuit.max_speed, cfg.pursuit.max_turn_rate), START)
    for k in range(600):
        step = run.update(k * DT, base.state.pose)
        if step.status != ACTIVE:
            break
        speeds.append(step.v)
        base.step(step.v, step.w, DT)
    assert step.status == SUCCEEDED
    assert run.recoveries == 1
    backing = [v for v in speeds if v < 0]
    assert backing and all(v == pytest.approx(-cfg.recovery_speed) for v in backing)
    assert len(backing) * DT == pytest.approx(cfg.recovery_distance / cfg.recovery_speed, abs=2 * DT)


def test_without_recoveries_a_stuck_robot_aborts_at_once():
    truth = l_world()
    data = truth.data.copy()
    data[CLOSE_RIGHT_ARM] = core.OCCUPIED
    plan, _ = grid_planner(truth)
    config = NavigationConfig(pursuit=PursuitConfig(stuck_time=3.0), max_recoveries=0)
    step, _, _ = drive(GoalRun(GOAL, plan, config), truth.with_data(data), START)
    assert step.status == ABORTED and "recoveries" not in step.reason


@pytest.mark.parametrize("bad", [{"recovery_distance": -0.1}, {"recovery_speed": 0.0}, {"max_recoveries": -1},
                                 {"max_recoveries": 1.5}])
def test_recovery_settings_are_checked(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        NavigationConfig(**bad)


def test_goal_run_keeps_going_through_a_short_planning_outage():
    truth = l_world()
    plan, _ = grid_planner(truth)
    failures = iter([False, True, True, False] + [False] * 1000)

    def flaky(start, goal):
        return (None, "map being updated") if next(failures) else plan(start, goal)

    run = GoalRun(GOAL, flaky, NavigationConfig(replan_period=1.0, planner_patience=3.0))
    step, base, _ = drive(run, truth, START)
    assert step.status == SUCCEEDED
    assert base.stalls == 0


def test_a_goal_next_to_a_wall_ends_as_close_as_the_footprint_allows():
    truth = l_world()
    plan, _ = grid_planner(truth)
    run = GoalRun((3.7, 0.3), plan)  # the cell in the corner: free, but the robot's centre cannot get there
    step, base, _ = drive(run, truth, START)
    assert step.status == SUCCEEDED
    assert "as close as the footprint allows" in step.reason
    assert base.stalls == 0
    assert math.hypot(base.state.x - 3.7, base.state.y - 0.3) < 0.6


def test_a_goal_inside_a_wall_is_refused_not_snapped():
    truth = l_world()
    plan, calls = grid_planner(truth)
    run = GoalRun((1.5, 1.1), plan, NavigationConfig(planner_patience=1.0))  # in the block below the top arm
    step, _, _ = drive(run, truth, START)
    assert step.status == ABORTED
    assert "the goal (1.50, 1.10) is in an obstacle" in step.reason
    assert calls == []  # refused before any search
