"""Unknown holes: small pockets of unknown cells enclosed by known ones.

Sensors grazing rock faces and wall corners leave pockets of a few unknown cells that no
pose will ever see. Each such pocket stays a frontier, and by ``eq:TEZ`` a potential risk
zone, for ever: an operator waiting for it to be explored waits for good. A pocket too small
to hold an adversary cannot hide one, so strategies may treat it as an obstacle.
"""

from __future__ import annotations

import cv2
import numpy as np

from bodyguards import core


def fill_unknown_holes(grid: core.GridMap, max_area_m2: float = 0.3) -> core.GridMap:
    """A copy of ``grid`` with enclosed unknown pockets of at most ``max_area_m2`` marked occupied.

    A pocket is an 8-connected component of unknown cells. The grid is the whole workspace,
    so a pocket on its border is no different: nothing lies beyond it.

    Args:
        grid: the map.
        max_area_m2: largest pocket to fill [m^2], >= 0.
    """
    if not max_area_m2 >= 0:
        raise ValueError(f"max_area_m2: must be >= 0, got {max_area_m2}")
    unknown = grid.unknown().astype(np.uint8)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(unknown, connectivity=8)
    max_cells = max_area_m2 / grid.resolution**2
    small = stats[:, cv2.CC_STAT_AREA] <= max_cells
    small[0] = False  # label 0 is the known background
    if not small[1:].any():
        return grid
    data = grid.data.copy()
    data[small[labels] & (unknown > 0)] = core.OCCUPIED
    return grid.with_data(data)
