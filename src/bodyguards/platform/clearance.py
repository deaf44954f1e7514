"""Moving a planned path away from obstacles, where there is room, before following it.

A shortest path on the inflated map grazes the inflation: the robot's centre keeps the
inscribed radius from walls, but a rectangular base turning there sweeps its
circumscribed radius, and a path follower cuts corners. :func:`clear_path` pushes each
point of the (densified) path up the distance-to-obstacle gradient until it has
``clearance`` or has moved ``max_shift``, smooths the result, and keeps a point only where
the new path stays passable on the inflated map. The ends never move. Where the corridor
is too narrow for ``clearance`` the points settle in its middle.
"""

from __future__ import annotations

import math
from typing import List, Sequence, Tuple

import cv2
import numpy as np

from bodyguards import core
from bodyguards.platform.footprint import passable

Point = Tuple[float, float]

_SMOOTHING_PASSES = 3


def densify(points: Sequence[Point], spacing: float) -> np.ndarray:
    """``points`` with points added so that none are more than ``spacing`` [m] apart."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2:
        return pts.copy()
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(a + t * (b - a))
    return np.vstack(out)


def obstacle_distance(grid: core.GridMap) -> np.ndarray:
    """Distance [m] from each cell centre to the nearest occupied cell's edge (unknown counts as free)."""
    free = (~grid.occupied()).astype(np.uint8)
    if free.all():
        return np.full(grid.shape, np.inf)
    centres = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)
    return np.maximum(centres - 0.5, 0.0) * grid.resolution


def clear_path(
    raw: core.GridMap,
    inflated: core.GridMap,
    points: Sequence[Point],
    clearance: float,
    traversal: core.Traversal = core.Traversal.UNKNOWN_FREE,
    max_shift: float = 0.4,
) -> List[Point]:
    """``points`` [m] moved away from the obstacles of ``raw`` toward ``clearance`` [m] (see the module).

    Args:
        raw: the map obstacles are measured on.
        inflated: the map the path must stay passable on (same geometry).
        points: the path, start to goal.
        clearance: wanted distance from the path to obstacles [m].
        traversal: which cells of ``inflated`` are passable.
        max_shift: no point moves further than this [m].

    Returns:
        The new path (densified at half a cell), or ``points`` unchanged when it is too
        short or a point is off the map.
    """
    res = raw.resolution
    if len(points) < 2 or not all(raw.contains(tuple(p)) for p in points):
        return [(float(x), float(y)) for x, y in points]
    dist = obstacle_distance(raw)
    if not np.isfinite(dist).any():
        return [(float(x), float(y)) for x, y in points]
    gy, gx = np.gradient(np.where(np.isfinite(dist), dist, clearance))
    ok_cells = passable(inflated, traversal)
    pts = densify(points, res / 2.0)
    original = pts.copy()

    def cell(p: np.ndarray) -> Tuple[int, int]:
        return raw.cell_of((float(p[0]), float(p[1])))

    for k in range(1, len(pts) - 1):
        cx, cy = cell(pts[k])
        d = dist[cy, cx]
        g = np.array([gx[cy, cx], gy[cy, cx]])
        norm = float(np.hypot(*g))
        if d >= clearance or norm < 1e-9:
            continue
        shift = min(clearance - d, max_shift)
        for _ in range(4):  # back off until the moved point is usable
            q = pts[k] + g / norm * shift
            if raw.contains(tuple(q)):
                qx, qy = cell(q)
                if ok_cells[qy, qx] and dist[qy, qx] > d:
                    pts[k] = q
                    break
            shift /= 2.0
    for _ in range(_SMOOTHING_PASSES):
        smooth = pts.copy()
        smooth[1:-1] = 0.5 * pts[1:-1] + 0.25 * (pts[:-2] + pts[2:])
        for k in range(1, len(pts) - 1):
            cx, cy = cell(smooth[k])
            if ok_cells[cy, cx] and np.hypot(*(smooth[k] - original[k])) <= max_shift:
                pts[k] = smooth[k]
    # Every leg that was passable must stay so (the first leg, from a robot standing in the
    # inflation, may not have been): where one is not, its points go back.
    required = [True] + [core.segment_passable(inflated, tuple(original[k - 1]), tuple(original[k]), traversal)
                         for k in range(1, len(pts))]
    for _ in range(len(pts)):
        broken = [k for k in range(1, len(pts)) if required[k] and not core.segment_passable(
            inflated, tuple(pts[k - 1]), tuple(pts[k]), traversal)]
        if not broken:
            return [(float(x), float(y)) for x, y in pts]
        for k in broken:
            pts[k - 1], pts[k] = original[k - 1], original[k]
    return [(float(x), float(y)) for x, y in original]
