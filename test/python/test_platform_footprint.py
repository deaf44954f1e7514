"""Footprints, inflation by the footprint, and finding a passable point nearby."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.footprint import Footprint, inflate, inflation_kernel, nearest_passable
from conftest import ascii_grid


def test_scout_mini_rectangle_radii():
    body = Footprint.rectangle(0.612, 0.580)
    assert body.inscribed_radius == pytest.approx(0.290)
    assert body.circumscribed_radius == pytest.approx(math.hypot(0.306, 0.290))


def test_from_value_takes_a_radius_or_vertices():
    disc = Footprint.from_value(0.3)
    assert disc.inscribed_radius == pytest.approx(0.3)
    tri = Footprint.from_value([[0.5, 0.0], [-0.25, 0.3], [-0.25, -0.3]])
    assert tri.circumscribed_radius == pytest.approx(0.5)
    for bad in ([[0, 0], [1, 0]], "wide", True, [[1, 1], [2, 1], [2, 2]]):
        with pytest.raises(ValueError, match="footprint"):
            Footprint.from_value(bad)


def test_sample_points_cover_the_polygon():
    body = Footprint.rectangle(0.6, 0.4)
    pts = body.sample_points(0.05)
    assert np.all(np.abs(pts[:, 0]) <= 0.3 + 1e-9) and np.all(np.abs(pts[:, 1]) <= 0.2 + 1e-9)
    # Every point of the rectangle is within one spacing of a sample.
    gx, gy = np.meshgrid(np.linspace(-0.3, 0.3, 31), np.linspace(-0.2, 0.2, 21))
    probe = np.column_stack([gx.ravel(), gy.ravel()])
    nearest = np.min(np.hypot(probe[:, None, 0] - pts[None, :, 0], probe[:, None, 1] - pts[None, :, 1]), axis=1)
    assert nearest.max() <= 0.05


@pytest.mark.parametrize(
    ("radius", "expected"),
    [
        (0.0, ["1"]),
        (0.29, ["111", "111", "111"]),  # Scout-mini's inscribed radius at 0.2 m: the 8 neighbours
        (0.31, ["00100", "01110", "11111", "01110", "00100"]),  # (2, 1) is 0.316 m away
    ],
)
def test_inflation_kernel_is_centre_to_cell_distance(radius, expected):
    kernel = inflation_kernel(radius, 0.2)
    assert ["".join(str(v) for v in row) for row in kernel] == expected


def test_inflate_grows_obstacles_and_keeps_unknown():
    grid = ascii_grid([
        "..........",
        "..........",
        "....#.....",
        "..........",
        "........??",
    ], resolution=0.2)
    out = inflate(grid, 0.29)
    rows = ["".join("#" if v >= 50 else ("?" if v < 0 else ".") for v in row) for row in out.data]
    assert rows == [
        "..........",
        "...###....",
        "...###....",
        "...###....",
        "........??",
    ]
    assert np.array_equal(grid.data[2], ascii_grid(["....#....."]).data[0])  # the input is untouched


def test_a_robot_centred_in_a_free_cell_clears_the_wall_by_the_radius():
    # Walls at x in [0, 0.2) and [1.2, 1.4): 1.0 m of free space between them.
    grid = ascii_grid(["#.....#"] * 3, resolution=0.2)
    out = inflate(grid, 0.29)
    free = [grid.center_of((cx, 1))[0] for cx in range(grid.width) if out.data[1, cx] == core.FREE]
    assert free == pytest.approx([0.5, 0.7, 0.9])
    assert min(min(x - 0.2, 1.2 - x) for x in free) >= 0.29


def test_nearest_passable_escapes_inflation_and_snaps_goals():
    grid = ascii_grid([
        "##########",
        "#........#",
        "#........#",
        "#........#",
        "#####.####",
    ], resolution=0.2)
    inflated = inflate(grid, 0.29)
    # A point in the free, inflated rim moves to the nearest cell the robot's centre may use.
    escaped = nearest_passable(grid, inflated, (0.3, 0.3), 0.5)
    assert escaped == pytest.approx(grid.center_of((2, 2)))
    # A point already fine stays exactly where it is.
    assert nearest_passable(grid, inflated, (0.95, 0.45), 0.5) == (0.95, 0.45)
    # A point inside a wall, with nothing passable within reach, has no answer.
    assert nearest_passable(grid, inflated, (0.1, 0.9), 0.1) is None
    assert nearest_passable(grid, inflated, (5.0, 5.0), 1.0) is None  # off the map
