"""Shared helpers: tiny grids written as text ('.' free, '#' occupied, '?' unknown).

The first string is row 0, the row at the map origin.
"""

from __future__ import annotations

import numpy as np

from bodyguards import core

_VALUES = {".": core.FREE, "#": core.OCCUPIED, "?": core.UNKNOWN}


def ascii_grid(rows: list[str], resolution: float = 1.0, origin=(0.0, 0.0)) -> core.GridMap:
    """A GridMap from text rows."""
    data = np.array([[_VALUES[c] for c in row] for row in rows], dtype=np.int8)
    return core.GridMap(data, resolution, origin)
