"""The waypoints a robot drives: its grid path pulled straight where its map is clear.

A* on a grid gives cell centres in 8 directions, so a path at any other angle is a staircase,
and a base that turns on the spot at every bend of it (the simulator's, at ``turn_rate``) spends
a quarter of its mission turning. A robot's plan is therefore its A* path pulled taut: from
where the robot stands, straight to the farthest waypoint it can reach in a straight line over
known-free cells of the map it plans on, and so on; each straight leg is sampled every
``spacing`` so the return optimisation still has departure points all along it.

The operator's paths are shortened separately (``core.simplify_path`` on its safe map).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import List, Tuple

from bodyguards import core


def drive_path(grid: core.GridMap, start: core.Point, waypoints: Sequence[core.Point],
               spacing: float | None = None) -> Tuple[core.Point, ...]:
    """``waypoints`` (a path from about ``start``) pulled straight over ``grid``'s known-free cells.

    Args:
        grid: the map the robot plans on.
        start: where the robot is [m]; the first leg starts here, not at its cell's centre.
        waypoints: the grid path [m]; its last point is kept exactly.
        spacing: [m] between the points of a straight leg; the grid's resolution by default.

    Returns:
        Points ending at ``waypoints[-1]``, each straight leg between two of them touching only
        known-free cells (a leg from ``start`` that does not is kept as the path had it).
    """
    points = [(float(p[0]), float(p[1])) for p in waypoints]
    step = grid.resolution if spacing is None else float(spacing)
    if not step > 0:
        raise ValueError(f"spacing: must be > 0, got {spacing}")
    out: List[core.Point] = []
    anchor = (float(start[0]), float(start[1]))
    i = 0
    while i < len(points):
        j = i
        while j + 1 < len(points) and core.segment_passable(grid, anchor, points[j + 1]):
            j += 1
        out.extend(_leg(anchor, points[j], step))
        anchor = points[j]
        i = j + 1
    return tuple(out)


def _leg(a: core.Point, b: core.Point, step: float) -> List[core.Point]:
    """Points every ``step`` at most from ``a`` (excluded) to ``b`` (included, exactly)."""
    n = max(1, math.ceil(math.dist(a, b) / step - 1e-9))
    return [(a[0] + (b[0] - a[0]) * m / n, a[1] + (b[1] - a[1]) * m / n) for m in range(1, n)] + [b]
