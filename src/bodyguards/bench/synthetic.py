"""Seeded synthetic office-like maps, part explored, for benchmarks and property tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bodyguards import core


@dataclass(frozen=True)
class SyntheticScene:
    """A ground-truth office, a partly explored map of it, and points of interest.

    Attributes:
        truth: fully known ground truth.
        known: the explored map (unknown beyond the explored region).
        start: explorer's position [m], a free cell in the explored region.
        far: a known free point far from ``start`` [m].
        goal: a free point in the unexplored part [m] (``start`` if there is none).
    """

    truth: core.GridMap
    known: core.GridMap
    start: core.Point
    far: core.Point
    goal: core.Point


def office_truth(width: int, height: int, rng: np.random.Generator, min_room: int = 18) -> np.ndarray:
    """Rooms by recursive binary splits with a door in every wall, outer wall all round.

    Args:
        width: columns [cells].
        height: rows [cells].
        rng: random source.
        min_room: rooms are not split below twice this size [cells].

    Returns:
        ``(height, width)`` int8 array of 0 (free) and 100 (occupied).
    """
    g = np.zeros((height, width), dtype=np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = core.OCCUPIED
    stack = [(1, 1, width - 1, height - 1)]  # x0, y0, x1, y1 (exclusive) of free interiors
    while stack:
        x0, y0, x1, y1 = stack.pop()
        w, h = x1 - x0, y1 - y0
        vertical = w >= h
        span = w if vertical else h
        if span < 2 * min_room:
            continue
        cut = int(rng.integers(min_room, span - min_room + 1))
        door = 4 + int(rng.integers(0, 3))
        if vertical:
            x = x0 + cut
            g[y0:y1, x] = core.OCCUPIED
            d = y0 + int(rng.integers(0, max(1, h - door)))
            g[d : d + door, x] = core.FREE
            stack += [(x0, y0, x, y1), (x + 1, y0, x1, y1)]
        else:
            y = y0 + cut
            g[y, x0:x1] = core.OCCUPIED
            d = x0 + int(rng.integers(0, max(1, w - door)))
            g[y, d : d + door] = core.FREE
            stack += [(x0, y0, x1, y), (x0, y + 1, x1, y1)]
    # Furniture: a few small blocks, never closing a door (kept off walls).
    for _ in range(width * height // 2500):
        x, y = int(rng.integers(3, width - 5)), int(rng.integers(3, height - 5))
        block = g[y - 2 : y + 4, x - 2 : x + 4]
        if (block == core.OCCUPIED).any():
            continue
        g[y : y + 2, x : x + 2] = core.OCCUPIED
    return g


def _dilate(mask: np.ndarray) -> np.ndarray:
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    out[:, 1:] |= out[:, :-1].copy()
    out[:, :-1] |= out[:, 1:].copy()
    return out


def office_scene(
    width: int, height: int, seed: int = 0, unknown_fraction: float = 0.4, resolution: float = 0.2
) -> SyntheticScene:
    """A seeded office with about ``unknown_fraction`` of its cells unexplored.

    The explored region is everything within a geodesic radius of a start cell near one
    corner, chosen so that the requested fraction stays unknown; its bounding walls are known.
    """
    rng = np.random.default_rng(seed)
    truth = core.GridMap(office_truth(width, height, rng), resolution)
    free = np.argwhere(truth.known_free())  # (row, col)
    corner = free[np.argmin(free[:, 0] + free[:, 1])]
    start = truth.center_of((int(corner[1]), int(corner[0])))
    dist = core.distance_field(truth, start)
    reachable = np.isfinite(dist)
    radius = np.quantile(dist[reachable], 1.0 - unknown_fraction)
    explored = _dilate(dist <= radius)
    known = np.where(explored, truth.data, np.int8(core.UNKNOWN)).astype(np.int8)
    known_map = truth.with_data(np.ascontiguousarray(known))
    inside = np.where(dist <= radius, dist, -1.0)
    fy, fx = np.unravel_index(int(np.argmax(inside)), inside.shape)
    beyond = np.argwhere(reachable & ~explored)
    if beyond.size:
        gy, gx = beyond[np.argmax(dist[beyond[:, 0], beyond[:, 1]])]
        goal = truth.center_of((int(gx), int(gy)))
    else:
        goal = start
    return SyntheticScene(truth, known_map, start, truth.center_of((int(fx), int(fy))), goal)
