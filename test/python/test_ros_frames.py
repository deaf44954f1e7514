"""Frames and map warping of the ROS graph (bodyguards.agent.frames), without ROS."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.frames import (
    GridGeometry,
    Pose2D,
    bounding_geometry,
    combine_grids,
    transform_points,
    union_geometry,
    warp,
)
from conftest import ascii_grid


@pytest.mark.parametrize("pose", [Pose2D(1.0, -2.0, 0.3), Pose2D(0.0, 0.0, math.pi / 2), Pose2D(-4.5, 2.2, -2.9)])
def test_inverse_undoes_a_transform(pose):
    p = (0.7, -1.3)
    back = pose.inverse().apply(pose.apply(p))
    assert back == pytest.approx(p)
    assert pose.compose(pose.inverse()).is_identity(1e-9)


def test_compose_applies_right_then_left():
    a, b = Pose2D(1.0, 0.0, math.pi / 2), Pose2D(2.0, 0.0, 0.0)
    assert a.compose(b).apply((0.0, 0.0)) == pytest.approx(a.apply(b.apply((0.0, 0.0))))
    assert a.compose(b).apply((0.0, 0.0)) == pytest.approx((1.0, 2.0))


def test_translation_by_whole_cells_copies_cells_exactly():
    grid = ascii_grid(["..#?", ".#..", "?..."], resolution=0.2, origin=(1.0, 2.0))
    source = GridGeometry.of(grid)
    shift = Pose2D(0.6, -0.4, 0.0)  # 3 cells right, 2 down
    target = bounding_geometry(source, shift)
    assert target.shape == source.shape
    assert target.origin == pytest.approx((1.6, 1.6))
    np.testing.assert_array_equal(warp(grid.data, source, shift, target, core.UNKNOWN), grid.data)


def test_a_cell_lands_where_its_world_point_goes_under_rotation():
    data = np.full((5, 5), core.UNKNOWN, np.int8)
    data[1, 3] = core.OCCUPIED  # cell (x=3, y=1), centre (3.5, 1.5) m
    source = GridGeometry(1.0, (0.0, 0.0), 5, 5)
    quarter = Pose2D(0.0, 0.0, math.pi / 2)
    target = bounding_geometry(source, quarter)
    out = warp(data, source, quarter, target, core.UNKNOWN)
    x, y = quarter.apply((3.5, 1.5))  # (-1.5, 3.5)
    col = math.floor((x - target.origin[0]) / target.resolution)
    row = math.floor((y - target.origin[1]) / target.resolution)
    assert out[row, col] == core.OCCUPIED
    assert np.count_nonzero(out == core.OCCUPIED) == 1


@pytest.mark.parametrize("dtype, fill", [(np.bool_, False), (np.float64, -np.inf)])
def test_masks_and_times_warp_like_the_map(dtype, fill):
    source = GridGeometry(0.5, (0.0, 0.0), 4, 3)
    data = np.zeros(source.shape, dtype)
    data[2, 1] = 1
    shift = Pose2D(1.0, 0.0, 0.0)  # two cells right; target keeps the source box
    out = warp(data, source, shift, source, fill)
    assert out.dtype == dtype
    assert out[2, 3] == 1
    assert out[0, 0] == fill and out[2, 1] == (fill if dtype is np.float64 else 0)


def test_warp_checks_the_shape():
    with pytest.raises(ValueError, match="data"):
        warp(np.zeros((2, 2), np.int8), GridGeometry(1.0, (0, 0), 3, 2), Pose2D(), GridGeometry(1.0, (0, 0), 3, 2), -1)


def test_union_stays_on_the_first_lattice_and_holds_both():
    a = GridGeometry(0.2, (0.0, 0.0), 10, 5)
    b = GridGeometry(0.2, (-0.5, 0.3), 4, 10)
    u = union_geometry(a, b)
    ix = (a.origin[0] - u.origin[0]) / 0.2
    assert ix == pytest.approx(round(ix))
    lo, hi = u.corners().min(axis=0), u.corners().max(axis=0)
    for g in (a, b):
        assert (g.corners().min(axis=0) >= lo - 1e-9).all() and (g.corners().max(axis=0) <= hi + 1e-9).all()
    assert union_geometry(a, a).same_as(a)


def test_combined_maps_prefer_known_then_occupied():
    a = np.array([[-1, 0, 100, 0]], np.int8)
    b = np.array([[0, -1, 0, 100]], np.int8)
    np.testing.assert_array_equal(combine_grids([a, b]), [[0, 0, 100, 100]])


def test_points_move_with_the_frame():
    assert transform_points([(1.0, 0.0)], Pose2D(1.0, 1.0, math.pi))[0] == pytest.approx((0.0, 1.0))
