"""Unknown holes: small pockets of unknown cells that no pose will ever see.

Sensors grazing rock faces and wall corners leave pockets of a few unknown cells. Each such
pocket stays a frontier, and by ``eq:TEZ`` a potential risk zone, for ever: an operator
waiting for it to be explored waits for good. A pocket too small to hold an adversary cannot
hide one, so strategies may treat it as an obstacle (the C++ core's ``fillUnknownHoles``).
"""

from __future__ import annotations

from bodyguards import _core, core


def fill_unknown_holes(grid: core.GridMap, max_area_m2: float = 0.3) -> core.GridMap:
    """A copy of ``grid`` with unknown pockets of at most ``max_area_m2`` marked occupied.

    A pocket is an 8-connected component of unknown cells. The grid is the whole workspace,
    so a pocket on its border is no different: nothing lies beyond it. Returns ``grid``
    itself when there is nothing to fill.

    Args:
        grid: the map.
        max_area_m2: largest pocket to fill [m^2], >= 0.
    """
    data, filled = _core.fill_unknown_holes(grid._grid, float(max_area_m2))
    return grid.with_data(data) if filled else grid
