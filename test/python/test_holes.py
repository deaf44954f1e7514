"""Small unknown pockets become obstacles; large unknown regions stay unknown."""

from __future__ import annotations

import pytest

from bodyguards import core
from bodyguards.strategy.holes import fill_unknown_holes
from conftest import ascii_grid

GRID = [
    "..........",
    ".?........",
    "......??..",
    "......??..",
    ".........?",
]


def test_small_enclosed_pockets_are_filled_and_others_kept():
    grid = ascii_grid(GRID)
    filled = fill_unknown_holes(grid, max_area_m2=1.0)
    assert filled.data[1, 1] == core.OCCUPIED       # 1-cell pocket
    assert filled.data[2, 6] == core.UNKNOWN        # 4-cell pocket is larger than 1 m^2
    assert filled.data[4, 9] == core.OCCUPIED       # on the border, still a small pocket
    assert grid.data[1, 1] == core.UNKNOWN          # the input is not modified
    bigger = fill_unknown_holes(grid, max_area_m2=4.0)
    assert bigger.data[2, 6] == core.OCCUPIED
    assert not core.frontiers(bigger, min_cluster_size=1) or all(
        tuple(f.representative_cell) not in {(1, 1), (6, 2)} for f in core.frontiers(bigger))


def test_nothing_to_fill_returns_the_grid_and_bad_area_is_named():
    grid = ascii_grid(["....", "...."])
    assert fill_unknown_holes(grid) is grid
    with pytest.raises(ValueError, match="max_area"):
        fill_unknown_holes(grid, -1.0)
