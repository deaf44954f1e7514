"""Shared helpers: tiny grids written as text ('.' free, '#' occupied, '?' unknown).

The first string is row 0, the row at the map origin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bodyguards import core

_VALUES = {".": core.FREE, "#": core.OCCUPIED, "?": core.UNKNOWN}


def ascii_grid(rows: list[str], resolution: float = 1.0, origin=(0.0, 0.0)) -> core.GridMap:
    """A GridMap from text rows."""
    data = np.array([[_VALUES[c] for c in row] for row in rows], dtype=np.int8)
    return core.GridMap(data, resolution, origin)


def long_tiny_rooms():
    """worlds/tiny_rooms.yaml with adversaries detected only within 3 m and a slow operator: the
    mission lasts long enough for a ring to give up on a failed robot (otherwise the operator is
    at the goal first)."""
    import dataclasses

    from bodyguards.world import load_mission

    return dataclasses.replace(load_mission(Path(__file__).resolve().parents[2] / "worlds" / "tiny_rooms.yaml"),
                               detection_range=3.0, operator_speed=0.1)
