"""The Python binding and its world-coordinate wrapper: results, errors, no copies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import _core, core
from conftest import ascii_grid


@pytest.mark.parametrize(
    ("data", "resolution", "message"),
    [
        (np.zeros((3, 3), np.float32), 1.0, "data: expected dtype int8"),
        (np.zeros((3, 3), np.int16), 1.0, "data: expected dtype int8"),
        (np.zeros(9, np.int8), 1.0, "data: expected a 2-D array"),
        (np.zeros((2, 3, 3), np.int8), 1.0, "data: expected a 2-D array"),
        (np.zeros((4, 6), np.int8)[:, ::2], 1.0, "data: expected a C-contiguous"),
        (np.zeros((0, 3), np.int8), 1.0, "data: the grid is empty"),
        (np.zeros((3, 3), np.int8), 0.0, "resolution"),
        (np.zeros((3, 3), np.int8), -0.2, "resolution"),
        (np.zeros((3, 3), np.int8), math.nan, "resolution"),
        ([[0, 0], [0, 0]], 1.0, "data: expected a numpy array"),
    ],
)
def test_bad_grids_raise_value_error_naming_the_argument(data, resolution, message):
    with pytest.raises(ValueError, match=message):
        core.GridMap(data, resolution)


def test_bad_occupied_threshold_is_named():
    with pytest.raises(ValueError, match="occupied_threshold"):
        core.GridMap(np.zeros((2, 2), np.int8), 1.0, occupied_threshold=0)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda g: core.distance_field(g, (10.0, 0.5)), "source"),
        (lambda g: core.distance_field(g, (math.nan, 0.5)), "source"),
        (lambda g: core.astar(g, (-0.1, 0.5), (1.5, 0.5)), "start"),
        (lambda g: core.astar(g, (0.5, 0.5), (1.5, 7.0)), "goal"),
        (lambda g: core.los_disc(g, (9.0, 9.0), 2.0), "center"),
        (lambda g: core.reveal(g, (9.0, 9.0), 2.0), "position"),
        (lambda g: core.scan(g, (9.0, 9.0), [0.0], 2.0), "position"),
        (lambda g: core.risk_regions(g, [core.Adversary((0.5, 0.5), 1.0), core.Adversary((50, 0), 1.0)]),
         r"adversaries\[1\]"),
        (lambda g: core.los_disc(g, (0.5, 0.5), -1.0), "radius"),
        (lambda g: core.distance_field(g, (0.5, 0.5), blocked=np.zeros((2, 2), bool)), "blocked"),
        (lambda g: core.distance_field(g, (0.5, 0.5), blocked=np.zeros((3, 4), np.float64)), "blocked"),
        (lambda g: core.update_safe(g, zones=np.zeros((3, 4), bool), unsafe_value=101), "unsafe_value"),
        (lambda g: core.potential_risk_zones(g, sample_step=0.0), "sample_step"),
        (lambda g: core.simplify_path(g, np.array([[0, 0], [9, 9]])), r"cells\[1\]"),
        (lambda g: core.simplify_path(g, np.array([0.5, 1.5])), "cells"),
        (lambda g: core.scan(g, (0.5, 0.5), [0.0], 0.0), "max_range"),
        (lambda g: core.distance_field(g, (0.5, 0.5), core.Traversal.UNKNOWN_FREE, unknown_cost=0.5), "unknown_cost"),
        (lambda g: core.distances_to(g, (0.5, 0.5), np.array([[1, 1]]), unknown_cost=math.inf), "unknown_cost"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(call, name):
    grid = ascii_grid(["....", "....", "...."])
    with pytest.raises(ValueError, match=name):
        call(grid)


def test_grid_is_a_view_of_the_callers_array_not_a_copy():
    data = np.zeros((1, 5), np.int8)
    grid = core.GridMap(data, 1.0)
    assert core.distance_field(grid, (0.5, 0.5))[0, 4] == 4.0
    data[0, 2] = core.OCCUPIED
    assert math.isinf(core.distance_field(grid, (0.5, 0.5))[0, 4])
    assert grid._grid.data is data or np.shares_memory(grid._grid.data, data)


def test_masks_and_fields_come_back_as_arrays_of_the_grids_shape():
    grid = ascii_grid(["..?", "..."])
    field = core.distance_field(grid, (0.5, 0.5))
    mask = core.frontier_mask(grid)
    assert field.shape == mask.shape == (2, 3)
    assert field.dtype == np.float64 and mask.dtype == np.bool_
    assert field.flags.c_contiguous and mask.flags.c_contiguous
    assert mask.tolist() == [[False, True, False], [False, True, True]]


def test_world_coordinates_follow_resolution_and_origin():
    grid = ascii_grid(["......", "......"], resolution=0.5, origin=(-1.0, 2.0))
    assert grid.cell_of((-0.9, 2.6)) == (0, 1)
    assert grid.center_of((1, 0)) == (-0.25, 2.25)
    path = core.astar(grid, (-0.75, 2.25), (1.75, 2.25))
    assert path.length == pytest.approx(2.5)
    np.testing.assert_allclose(path.points[0], (-0.75, 2.25))
    np.testing.assert_allclose(path.points[-1], (1.75, 2.25))
    assert path.cells[-1].tolist() == [5, 0]


def test_frontiers_report_world_centroids_and_cells():
    grid = ascii_grid([
        "......",
        "......",
        "....??",
    ], resolution=0.5)
    (front,) = core.frontiers(grid)
    assert front.size == 4  # (3,2) (3,1) (4,1) (5,1)
    assert sorted(map(tuple, front.cells.tolist())) == [(3, 1), (3, 2), (4, 1), (5, 1)]
    assert front.centroid == pytest.approx(((3.75 + 0.5) * 0.5, (1.25 + 0.5) * 0.5))
    assert tuple(front.representative_cell) in {(3, 1), (4, 1)}


def test_unreachable_goal_is_a_normal_result():
    grid = ascii_grid(["..#.."])
    path = core.astar(grid, (0.5, 0.5), (4.5, 0.5))
    assert not path.found and math.isinf(path.length)
    unknown = core.astar(ascii_grid(["..?.."]), (0.5, 0.5), (4.5, 0.5), core.Traversal.UNKNOWN_FREE)
    assert unknown.found and unknown.length == 4.0


def test_safe_map_marks_zones_unknown_and_risk_unsafe():
    grid = ascii_grid([
        "??????????",
        "..........",
        "..........",
        "..........",
        "..........",
        "..........",
    ])
    sm = core.safe_map(grid, [core.Adversary((8.5, 4.5), 1.0)], risk_range=2.0, sample_step=1.0)
    assert sm.zones[1:4, 1:9].all() and not sm.zones[4:, :].any()
    assert sm.risk[4, 8] and sm.risk[4, 7] and not sm.risk[4, 6]
    assert sm.grid.data[2, 5] == core.UNKNOWN
    assert sm.grid.data[4, 8] == core.OCCUPIED
    assert sm.grid.data[5, 2] == core.FREE
    same = core.update_safe(grid, sm.zones, sm.risk)
    np.testing.assert_array_equal(same.data, sm.grid.data)


def test_simplified_path_is_shorter_and_stays_in_known_free_space():
    grid = ascii_grid([
        "..........",
        "..........",
        "....#.....",
        "....#..?..",
        "....#.....",
        "..........",
    ])
    path = core.astar(grid, (0.5, 3.5), (9.5, 3.5))
    points, length = core.simplify_path(grid, path.cells)
    assert length <= path.length
    assert len(points) < len(path.cells)
    for a, b in zip(points[:-1], points[1:]):
        assert core.segment_passable(grid, a, b)


def test_scan_measures_to_the_first_wall():
    grid = ascii_grid(["#####", "#...#", "#####"], resolution=0.5)
    ranges = core.scan(grid, (1.1, 0.75), [0.0, math.pi, math.pi / 2], 10.0)
    # Walls: column 4 starts at x = 2.0 m, column 0 ends at 0.5 m, row 2 starts at 1.0 m.
    np.testing.assert_allclose(ranges, [0.9, 0.6, 0.25])


def test_returned_arrays_outlive_their_grid():
    grid = ascii_grid(["...", "..."])
    field = core.distance_field(grid, (0.5, 0.5))
    del grid
    assert field[1, 2] == pytest.approx(1 + math.sqrt(2))
    assert isinstance(_core.Traversal.KNOWN_FREE, _core.Traversal)


def _disc_cells(radius_cells: float) -> int:
    """Cells of the line-of-sight disc of ``radius_cells`` in the middle of a free 21 x 21 grid."""
    grid = core.GridMap(np.zeros((21, 21), np.int8), 1.0)
    return int(np.count_nonzero(core.los_disc(grid, (10.5, 10.5), radius_cells)))


@pytest.mark.parametrize("whole", [7.0, 9.0])
@pytest.mark.parametrize("just_below_first", [False, True])
def test_a_disc_depends_on_its_exact_radius_not_on_what_was_asked_before(whole, just_below_first):
    """A hair under a whole number of cells leaves out the four cells at that distance, in
    either order: the core's disc cache must not hand one radius the other's disc.

    6 cells asked as 0.3 m at 0.05 m is 5.999999999999999 cells; cached as 6 cells, it gave
    every later 3 m sensor at 0.5 m that disc (the property tests draw such radii), and
    missions of test_faults, test_record and test_sim_rules timed out now and then.
    """
    below = math.nextafter(whole, 0.0)
    order = [below, whole] if just_below_first else [whole, below]
    counts = dict(zip(order, [_disc_cells(r) for r in order]))
    offsets = np.arange(-10, 11)
    squared = offsets[:, None] ** 2 + offsets[None, :] ** 2
    assert counts[whole] == np.count_nonzero(squared <= whole**2)
    assert counts[below] == counts[whole] - 4


def test_grow_tree_keeps_edges_in_free_space_and_names_bad_samples():
    grid = ascii_grid(["...#....", "...#....", "...#....", "........"])
    nodes = core.grow_tree(grid, (0.5, 0.5), [(5.5, 0.5), (0.5, 3.5), (5.5, 3.5), (5.5, 0.5)], 10, 10.0)
    # The first sample is behind the wall; the others go round it, one edge each.
    np.testing.assert_array_equal(nodes, [[0.5, 3.5], [5.5, 3.5], [5.5, 0.5]])
    assert core.grow_tree(grid, (0.5, 0.5), np.empty((0, 2)), 10, 1.0).shape == (0, 2)
    with pytest.raises(ValueError, match="samples: expected shape"):
        core.grow_tree(grid, (0.5, 0.5), np.zeros((3, 3)), 10, 1.0)
    with pytest.raises(ValueError, match="step"):
        core.grow_tree(grid, (0.5, 0.5), [(1.5, 0.5)], 10, -1.0)


def test_unpickled_grids_and_masks_are_accepted():
    # An unpickled array's dtype equals int8 (bool) without being numpy's own instance; the
    # binding once compared by identity and refused a saved map as "expected int8, got int8".
    import pickle

    data = pickle.loads(pickle.dumps(np.zeros((3, 4), np.int8)))
    blocked = pickle.loads(pickle.dumps(np.zeros((3, 4), bool)))
    grid = core.GridMap(data, 1.0)
    assert core.distance_field(grid, (0.5, 0.5), blocked=blocked)[2, 3] == pytest.approx(2 * math.sqrt(2) + 1)
