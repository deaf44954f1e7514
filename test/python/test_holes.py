"""Small unknown pockets become obstacles; large unknown regions stay unknown."""

from __future__ import annotations

import pytest

from bodyguards import core
from bodyguards.strategy.holes import fill_unknown_holes, pocket_zones
from bodyguards.strategy.operator import OperatorParams, safe_operator_map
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


SEALED = [
    "..........",
    "..###.....",
    "..#?#..?..",
    "..###.....",
    "..........",
]


def test_robots_fill_only_pockets_sealed_off_from_free_space():
    grid = ascii_grid(SEALED)
    every = fill_unknown_holes(grid, max_area_m2=1.0)
    assert every.data[2, 3] == core.OCCUPIED and every.data[2, 7] == core.OCCUPIED
    sealed = fill_unknown_holes(grid, max_area_m2=1.0, sealed_only=True)
    assert sealed.data[2, 3] == core.OCCUPIED   # walled in: nothing in it sees out, nobody sees in
    assert sealed.data[2, 7] == core.UNKNOWN    # open to free space: a frontier to explore


def test_an_adversary_in_a_filled_pocket_is_a_potential_risk_for_the_operator():
    # bench safety mission 719: an adversary stood in the one uncleared cell against a wall.
    grid = ascii_grid(SEALED)
    filled = fill_unknown_holes(grid, max_area_m2=1.0)
    zones = pocket_zones(grid, filled, risk_range=2.5)
    assert zones[2, 9] and zones[0, 7] and zones[2, 5]  # in sight of the open pocket
    assert not zones[2, 1] and not zones[0, 3]          # the sealed pocket's walls block its sight
    safe = safe_operator_map(grid, [], OperatorParams(risk_range=2.5, hole_area=1.0))
    assert safe.zones[2, 9] and safe.grid.data[2, 9] == core.UNKNOWN
