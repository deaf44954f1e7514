"""Moving planned paths away from walls where there is room."""

from __future__ import annotations

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.clearance import clear_path, densify, obstacle_distance
from bodyguards.platform.footprint import inflate
from conftest import ascii_grid

ROOM = ascii_grid([
    "##############",
    "#............#",
    "#............#",
    "#............#",
    "#............#",
    "#............#",
    "##############",
], resolution=0.2)  # free x in [0.2, 2.6], y in [0.2, 1.2]


def legs_passable(grid: core.GridMap, pts) -> bool:
    return all(core.segment_passable(grid, a, b, core.Traversal.UNKNOWN_FREE) for a, b in zip(pts, pts[1:]))


def test_densify_keeps_the_points_and_bounds_the_spacing():
    pts = densify([(0.0, 0.0), (1.0, 0.0), (1.0, 0.35)], 0.1)
    assert tuple(pts[0]) == (0.0, 0.0) and tuple(pts[-1]) == (1.0, 0.35)
    assert np.hypot(*np.diff(pts, axis=0).T).max() <= 0.1 + 1e-12
    assert any(np.allclose(p, (1.0, 0.0)) for p in pts)


def test_obstacle_distance_is_measured_to_the_cell_edge():
    dist = obstacle_distance(ROOM)
    assert dist[3, 1] == pytest.approx(0.1)  # next to the left wall: its edge is half a cell away
    assert dist[3, 3] == pytest.approx(0.5)  # the room's middle row, 2.5 cells from every wall
    assert dist[0, 0] == 0.0


def test_a_path_along_a_wall_moves_to_the_clearance_and_keeps_its_ends():
    inflated = inflate(ROOM, 0.29)
    path = [(0.5, 0.5), (2.3, 0.5)]  # 0.3 m from the bottom wall's edge at y = 0.2
    out = clear_path(ROOM, inflated, path, clearance=0.45)
    assert out[0] == (0.5, 0.5) and out[-1] == (2.3, 0.5)
    middle = np.array(out[len(out) // 4: 3 * len(out) // 4])
    assert np.all(middle[:, 1] > 0.6)  # pushed up, at least 0.4 m from the wall
    assert np.all(middle[:, 1] < 0.85)  # and no further than needed (the room's middle is y = 0.7)
    assert legs_passable(inflated, out)


def test_in_a_narrow_corridor_the_path_settles_in_the_middle():
    corridor = ascii_grid(["##########", "#........#", "#........#", "#........#", "##########"], resolution=0.2)
    inflated = inflate(corridor, 0.29)
    out = clear_path(corridor, inflated, [(0.5, 0.5), (1.5, 0.5)], clearance=0.6)  # 0.6 m wide: no room
    assert all(abs(y - 0.5) < 0.11 for _, y in out)
    assert legs_passable(inflated, out)


def test_paths_it_cannot_improve_come_back_unchanged():
    inflated = inflate(ROOM, 0.29)
    assert clear_path(ROOM, inflated, [(0.5, 0.5)], 0.4) == [(0.5, 0.5)]
    assert clear_path(ROOM, inflated, [(0.5, 0.5), (9.0, 0.5)], 0.4) == [(0.5, 0.5), (9.0, 0.5)]  # off the map
