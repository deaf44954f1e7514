"""A robot drives its A* path pulled straight over known-free cells (strategy/drive_path.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bodyguards import core
from bodyguards.strategy.drive_path import drive_path
from conftest import ascii_grid

ROOM = [
    "############",
    "#..........#",
    "#..........#",
    "#..........#",
    "#....#######",
    "#....#......",
    "#...........",
    "############",
]


def headings(start, points):
    pts = [start, *points]
    return [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]


def test_a_staircase_in_open_space_becomes_one_straight_leg():
    grid = ascii_grid(ROOM, resolution=0.5)
    start, goal = (0.8, 0.8), (5.25, 1.75)  # about 12 degrees: A* goes there in steps
    path = core.astar(grid, start, goal)
    assert len(set(round(h, 6) for h in headings(start, path.waypoints))) > 1
    out = drive_path(grid, start, path.waypoints)
    assert out[-1] == path.waypoints[-1]
    assert max(headings(start, out)) - min(headings(start, out)) < 1e-9  # no turn on the way
    steps = [math.dist(a, b) for a, b in zip([start, *out], out)]
    assert max(steps) <= grid.resolution + 1e-9
    assert sum(steps) == pytest.approx(math.dist(start, goal))


def test_it_never_cuts_a_wall_and_keeps_the_corner():
    grid = ascii_grid(ROOM)
    start, goal = (1.5, 1.5), (10.5, 5.5)  # round the end of the wall in row 4
    path = core.astar(grid, start, goal)
    out = drive_path(grid, start, path.waypoints)
    legs = list(zip([start, *out], out))
    assert all(core.segment_passable(grid, a, b) for a, b in legs)
    assert out[-1] == path.waypoints[-1]
    assert sum(math.dist(a, b) for a, b in legs) <= path.length + 1e-9


def test_a_robot_off_its_cells_centre_does_not_step_back_to_it():
    grid = ascii_grid(ROOM)
    start = (2.9, 1.5)  # heading east, near the east edge of cell (2, 1)
    path = core.astar(grid, start, (8.5, 1.5))
    assert path.waypoints[0] == (2.5, 1.5)  # A* starts at the cell's centre, behind the robot
    out = drive_path(grid, start, path.waypoints)
    assert all(p[0] > start[0] for p in out)


def test_nothing_to_drive_and_a_bad_spacing():
    grid = ascii_grid(ROOM)
    assert drive_path(grid, (1.5, 1.5), ()) == ()
    with pytest.raises(ValueError, match="spacing"):
        drive_path(grid, (1.5, 1.5), [(2.5, 1.5)], spacing=0.0)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**31 - 1))
def test_on_random_maps_every_leg_is_clear_and_never_longer(seed):
    rng = np.random.default_rng(seed)
    data = np.where(rng.random((12, 14)) < 0.25, core.OCCUPIED, core.FREE).astype(np.int8)
    data[rng.random((12, 14)) < 0.1] = core.UNKNOWN
    grid = core.GridMap(data, 0.2, (0.0, 0.0))
    free = np.argwhere(grid.known_free())
    if len(free) < 2:
        return
    (ay, ax), (by, bx) = free[rng.choice(len(free), 2, replace=False)]
    start = grid.center_of((int(ax), int(ay)))
    start = (start[0] + rng.uniform(-0.09, 0.09), start[1] + rng.uniform(-0.09, 0.09))
    path = core.astar(grid, start, grid.center_of((int(bx), int(by))))
    if not path.found:
        return
    out = drive_path(grid, start, path.waypoints)
    assert out[-1] == path.waypoints[-1]
    legs = list(zip([start, *out], out))
    assert all(core.segment_passable(grid, a, b) for a, b in legs)
    assert sum(math.dist(a, b) for a, b in legs) <= math.dist(start, path.waypoints[0]) + path.length + 1e-9
