"""Differential-drive kinematics: exact arcs, velocity and acceleration limits, collision stop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits, integrate, wrap_angle
from bodyguards.platform.footprint import Footprint
from conftest import ascii_grid

BOX = Footprint.rectangle(0.6, 0.5)


def open_field(width_m: float = 10.0, height_m: float = 6.0, res: float = 0.1) -> core.GridMap:
    return core.GridMap(np.zeros((round(height_m / res), round(width_m / res)), dtype=np.int8), res)


def walled_field(wall_x: float, res: float = 0.1) -> core.GridMap:
    """10 m x 6 m, free but for a wall filling the column starting at ``wall_x``."""
    grid = open_field(res=res)
    data = grid.data.copy()
    data[:, round(wall_x / res)] = core.OCCUPIED
    return grid.with_data(data)


@pytest.mark.parametrize(
    ("pose", "v", "w", "dt", "expected"),
    [
        ((0.0, 0.0, 0.0), 1.0, 0.0, 2.0, (2.0, 0.0, 0.0)),
        ((1.0, 1.0, math.pi / 2), 0.5, 0.0, 2.0, (1.0, 2.0, math.pi / 2)),
        # Quarter circle of radius 2/pi to the left.
        ((0.0, 0.0, 0.0), 1.0, math.pi / 2, 1.0, (2 / math.pi, 2 / math.pi, math.pi / 2)),
        # Turning in place.
        ((3.0, -1.0, 0.0), 0.0, 1.0, math.pi, (3.0, -1.0, math.pi)),
    ],
)
def test_integrate_follows_the_exact_arc(pose, v, w, dt, expected):
    got = integrate(pose, v, w, dt)
    assert got[0] == pytest.approx(expected[0], abs=1e-9)
    assert got[1] == pytest.approx(expected[1], abs=1e-9)
    assert wrap_angle(got[2] - expected[2]) == pytest.approx(0.0, abs=1e-9)


def test_integrating_in_small_steps_matches_one_step():
    pose = (0.5, 0.5, 0.3)
    for _ in range(100):
        pose = integrate(pose, 0.7, -0.9, 0.01)
    assert pose == pytest.approx(integrate((0.5, 0.5, 0.3), 0.7, -0.9, 1.0), abs=1e-9)


def test_commands_are_clipped_to_the_limits():
    base = DiffDrive(open_field(), BOX, DriveLimits(0.8, 1.5), (2.0, 3.0, 0.0))
    state = base.step(5.0, 10.0, 1.0)
    assert (state.v, state.w) == (0.8, 1.5)
    expected = integrate((2.0, 3.0, 0.0), 0.8, 1.5, 1.0)
    assert state.pose == pytest.approx(expected, abs=1e-9)
    state = base.step(-5.0, -10.0, 0.5)
    assert (state.v, state.w) == (-0.8, -1.5)


def test_acceleration_limits_ramp_the_velocity():
    base = DiffDrive(open_field(), BOX, DriveLimits(0.8, 1.5, max_accel=0.5, max_turn_accel=1.0), (2.0, 3.0, 0.0))
    speeds = [base.step(0.8, 1.5, 0.1).v for _ in range(20)]
    assert speeds[0] == pytest.approx(0.05)
    assert speeds[9] == pytest.approx(0.5)
    assert speeds[-1] == pytest.approx(0.8)
    assert base.state.w == pytest.approx(1.5)


def test_non_finite_commands_count_as_stop():
    base = DiffDrive(open_field(), BOX, DriveLimits(), (2.0, 3.0, 0.0))
    state = base.step(float("nan"), float("inf"), 0.1)
    assert (state.x, state.y, state.v, state.w) == (2.0, 3.0, 0.0, 0.0)


def test_driving_into_a_wall_stops_in_front_of_it():
    base = DiffDrive(walled_field(5.0), BOX, DriveLimits(0.8, 1.5), (2.0, 3.0, 0.0))
    stalled_at = None
    for k in range(100):
        state = base.step(0.8, 0.0, 0.1)
        if state.stalled:
            stalled_at = k
            break
    assert stalled_at is not None
    front = base.state.x + 0.3
    assert front <= 5.0  # never inside the wall cell [5.0, 5.1)
    assert front > 5.0 - 0.1  # and stopped within one step of it
    assert (base.state.v, base.state.w) == (0.0, 0.0)
    # Still pushing: it stays put and keeps reporting the stall.
    before = base.state.pose
    assert base.step(0.8, 0.0, 0.1).stalled
    assert base.state.pose == before
    # Backing off is allowed.
    state = base.step(-0.5, 0.0, 0.2)
    assert not state.stalled
    assert state.x == pytest.approx(before[0] - 0.1)


def test_a_step_longer_than_the_wall_is_thick_does_not_tunnel_through():
    base = DiffDrive(walled_field(5.0), BOX, DriveLimits(0.8, 1.5), (4.2, 3.0, 0.0))
    base.step(0.8, 0.0, 2.0)  # 1.6 m in one call, the wall is 0.1 m thick
    assert base.state.x + 0.3 <= 5.0


def test_the_grid_edge_blocks():
    base = DiffDrive(open_field(), BOX, DriveLimits(0.8, 1.5), (9.0, 3.0, 0.0))
    for _ in range(50):
        base.step(0.8, 0.0, 0.1)
    assert base.state.stalled
    assert base.state.x + 0.3 <= 10.0


def test_turning_next_to_a_wall_is_stopped_by_the_corners():
    # The box's half-width (0.25 m) clears the wall, its half-diagonal (0.39 m) does not.
    base = DiffDrive(walled_field(5.0), BOX, DriveLimits(0.8, 1.5), (4.7, 3.0, math.pi / 2))
    assert not base.collides(base.state.pose)
    for _ in range(20):
        base.step(0.0, 1.5, 0.1)
    assert base.state.stalled
    assert not base.collides(base.state.pose)


def test_a_robot_placed_overlapping_an_obstacle_may_drive_out():
    grid = ascii_grid(["..........", "..........", "....#.....", "..........", ".........."], resolution=0.2)
    base = DiffDrive(grid, BOX, DriveLimits(0.8, 1.5), (0.9, 0.5, 0.0))
    assert base.collides(base.state.pose)
    for _ in range(10):
        state = base.step(-0.5, 0.0, 0.1)
    assert not state.stalled
    assert not base.collides(base.state.pose)


@pytest.mark.parametrize("name", ["max_speed", "max_turn_rate", "max_accel"])
def test_bad_limits_are_rejected_by_name(name):
    with pytest.raises(ValueError, match=name):
        DriveLimits(**{name: 0.0})
