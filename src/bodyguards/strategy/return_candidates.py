"""Candidate pairs of ``eq:sub-problem``: where the robot leaves its plan, where the two meet.

Both are spread along polylines: ``p'_r`` along the robot's plan, ``p_com`` along the operator's
estimated plan, at most a budget of each, with the ends always among them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import List, Tuple

import numpy as np

from bodyguards import core

Point = core.Point


def polyline(start: Point, path: Sequence[Point], name: str) -> np.ndarray:
    """``(N + 1, 2)`` array ``[start, *path]``, checked finite."""
    try:
        pts = np.array([tuple(start), *(tuple(p) for p in path)], dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of (x, y) points in metres") from None
    if not np.isfinite(pts).all():
        raise ValueError(f"{name}: points must be finite")
    return pts


def arc_lengths(pts: np.ndarray) -> np.ndarray:
    """Cumulative arc length [m] at each vertex of a polyline."""
    return np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))


def _spread(n: int, budget: int) -> List[int]:
    """``budget`` of ``range(n)`` spread evenly (bin centres), or all of them."""
    if n <= budget:
        return list(range(n))
    return [(2 * j + 1) * n // (2 * budget) for j in range(budget)]


def robot_candidates(arcs: np.ndarray, spacing: float, budget: int) -> List[int]:
    """Vertex indices ``p'_r``: 0, the first vertex past each multiple of ``spacing``, the last."""
    last = arcs.size - 1
    picked = []
    for k in range(1, last):
        if math.floor(arcs[k] / spacing) > math.floor(arcs[k - 1] / spacing):
            picked.append(k)
    if last == 0:
        return [0]
    return [0] + [picked[j] for j in _spread(len(picked), budget - 2)] + [last]


def meeting_candidates(pts: np.ndarray, arcs: np.ndarray, spacing: float, budget: int,
                        free: np.ndarray, grid: core.GridMap) -> List[Tuple[Point, float]]:
    """``(p_com, arc)`` every ``spacing`` metres along the operator plan, its end last.

    A point interpolated onto a cell the operator's safe map does not hold free (a segment
    grazing a corner) moves to the nearer end of its segment.
    """
    total = float(arcs[-1])
    samples = []
    m = 1
    while m * spacing < total - 1e-9:
        s = m * spacing
        k = int(np.searchsorted(arcs, s, side="right")) - 1
        k = min(max(k, 0), arcs.size - 2)
        seg = arcs[k + 1] - arcs[k]
        u = (s - arcs[k]) / seg if seg > 0 else 0.0
        point = pts[k] + u * (pts[k + 1] - pts[k])
        xy = (float(point[0]), float(point[1]))
        on_free = False
        if grid.contains(xy):
            cx, cy = grid.cell_of(xy)
            on_free = bool(free[cy, cx])
        if not on_free:
            j = k if u < 0.5 else k + 1
            point, s = pts[j], float(arcs[j])
        samples.append(((float(point[0]), float(point[1])), float(s)))
        m += 1
    goal = (float(pts[-1][0]), float(pts[-1][1]))
    return [samples[j] for j in _spread(len(samples), budget - 1)] + [(goal, total)]
