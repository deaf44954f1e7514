"""Robot footprints, map inflation for planning, and finding a passable cell nearby.

The navigator plans on an *inflated* map: every cell whose centre lies within the
inflation radius of any point of an occupied cell becomes occupied (``cv2.dilate`` with
the matching kernel). A robot whose centre is at the centre of a cell left free therefore
keeps a disc of that radius clear of obstacles; with the footprint's inscribed radius
that is the footprint's width, as costmap_2d's "inscribed" cost. Unknown cells stay
unknown unless an obstacle's inflation reaches them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np

from bodyguards import core

Point = Tuple[float, float]


@dataclass(frozen=True)
class Footprint:
    """A convex or concave polygon in the robot's base frame, x forward [m].

    Attributes:
        polygon: at least three ``(x, y)`` vertices [m], in order, around the base frame origin.
    """

    polygon: Tuple[Point, ...]

    def __post_init__(self) -> None:
        try:
            points = tuple((float(x), float(y)) for x, y in self.polygon)
        except (TypeError, ValueError):
            raise ValueError(f"footprint: expected [[x, y], ...] in metres, got {self.polygon!r}") from None
        if len(points) < 3:
            raise ValueError(f"footprint: needs at least 3 vertices, got {len(points)}")
        if not all(math.isfinite(v) for p in points for v in p):
            raise ValueError(f"footprint: vertices must be finite, got {points}")
        if abs(_signed_area(np.asarray(points))) < 1e-12:
            raise ValueError("footprint: the polygon has no area")
        if not _contains(np.asarray(points), np.zeros((1, 2)))[0]:
            raise ValueError("footprint: the base frame origin must lie inside the polygon")
        object.__setattr__(self, "polygon", points)

    @classmethod
    def rectangle(cls, length: float, width: float) -> Footprint:
        """A ``length`` (x) by ``width`` (y) rectangle [m] centred on the base frame."""
        if not (length > 0 and width > 0):
            raise ValueError(f"footprint: length and width must be > 0 [m], got {length} x {width}")
        hx, hy = length / 2.0, width / 2.0
        return cls(((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)))

    @classmethod
    def disc(cls, radius: float, sides: int = 16) -> Footprint:
        """A regular polygon circumscribed about a disc of ``radius`` [m]."""
        if not radius > 0:
            raise ValueError(f"footprint: radius must be > 0 [m], got {radius}")
        r = radius / math.cos(math.pi / sides)
        return cls(tuple((r * math.cos(2 * math.pi * k / sides), r * math.sin(2 * math.pi * k / sides))
                         for k in range(sides)))

    @classmethod
    def from_value(cls, value) -> Footprint:
        """A footprint from a parameter: a radius [m] or a list of ``[x, y]`` vertices [m].

        Raises:
            ValueError: naming what is wrong with ``value``.
        """
        if isinstance(value, bool):
            raise ValueError(f"footprint: expected a radius or [[x, y], ...], got {value!r}")
        if isinstance(value, (int, float)):
            return cls.disc(float(value))
        if not isinstance(value, (list, tuple)) or not all(isinstance(p, (list, tuple)) and len(p) == 2
                                                            for p in value):
            raise ValueError(f"footprint: expected a radius or [[x, y], ...], got {value!r}")
        return cls(tuple(tuple(p) for p in value))

    @property
    def inscribed_radius(self) -> float:
        """Distance from the base frame origin to the nearest edge [m]."""
        pts = np.asarray(self.polygon)
        a, b = pts, np.roll(pts, -1, axis=0)
        return float(np.min(_point_segment_distance(np.zeros(2), a, b)))

    @property
    def circumscribed_radius(self) -> float:
        """Distance from the base frame origin to the farthest vertex [m]."""
        return float(np.max(np.hypot(*np.asarray(self.polygon).T)))

    def sample_points(self, spacing: float) -> np.ndarray:
        """``(N, 2)`` points covering the polygon (inside and on its edges) at most ``spacing`` [m] apart."""
        if not spacing > 0:
            raise ValueError(f"spacing: must be > 0 [m], got {spacing}")
        pts = np.asarray(self.polygon)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        nx = max(2, math.ceil((hi[0] - lo[0]) / spacing) + 1)
        ny = max(2, math.ceil((hi[1] - lo[1]) / spacing) + 1)
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny))
        inner = np.column_stack([gx.ravel(), gy.ravel()])
        inner = inner[_contains(pts, inner)]
        edges = []
        for a, b in zip(pts, np.roll(pts, -1, axis=0)):
            n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
            t = np.arange(n)[:, None] / n
            edges.append(a + t * (b - a))
        return np.vstack([inner, *edges])


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _contains(polygon: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Even-odd test of each point against the polygon (points on an edge may go either way)."""
    x, y = points[:, 0:1], points[:, 1:2]
    ax, ay = polygon[:, 0], polygon[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    crosses = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = ax + (y - ay) * (bx - ax) / (by - ay)
    return np.count_nonzero(crosses & (x < x_at), axis=1) % 2 == 1


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    closest = a + t[:, None] * ab
    return np.hypot(*(p - closest).T)


def inflation_kernel(radius: float, resolution: float) -> np.ndarray:
    """The ``uint8`` dilation kernel: offsets whose cell centre is within ``radius`` [m] of the centre cell's area.

    The distance from a cell centre to the nearest point of a cell ``(dx, dy)`` away is
    ``resolution * hypot(max(|dx| - 0.5, 0), max(|dy| - 0.5, 0))``.
    """
    if not (radius >= 0 and math.isfinite(radius)):
        raise ValueError(f"radius: must be a finite distance >= 0 [m], got {radius}")
    if not resolution > 0:
        raise ValueError(f"resolution: must be > 0 [m/cell], got {resolution}")
    n = max(0, math.ceil(radius / resolution + 0.5) - 1)  # the largest offset with a gap below radius
    d = np.abs(np.arange(-n, n + 1, dtype=np.float64))
    gap = np.maximum(d - 0.5, 0.0) * resolution
    dist = np.hypot(gap[None, :], gap[:, None])
    kernel = (dist < radius - 1e-9).astype(np.uint8)
    kernel[n, n] = 1
    return kernel


def inflate(grid: core.GridMap, radius: float) -> core.GridMap:
    """``grid`` with every cell within ``radius`` [m] of an occupied cell made occupied (see the module)."""
    occupied = grid.occupied().astype(np.uint8)
    if radius <= 0 or not occupied.any():
        return grid.with_data(grid.data.copy())
    grown = cv2.dilate(occupied, inflation_kernel(radius, grid.resolution), borderType=cv2.BORDER_CONSTANT,
                       borderValue=0).astype(bool)
    data = grid.data.copy()
    data[grown & ~grid.occupied()] = core.OCCUPIED
    return grid.with_data(data)


def passable(grid: core.GridMap, traversal: core.Traversal) -> np.ndarray:
    """Mask of the cells a path may enter under ``traversal``."""
    if traversal is core.Traversal.UNKNOWN_FREE:
        return ~grid.occupied()
    return grid.known_free()


def nearest_passable(
    raw: core.GridMap,
    inflated: core.GridMap,
    point: Sequence[float],
    max_distance: float,
    traversal: core.Traversal = core.Traversal.UNKNOWN_FREE,
) -> Optional[Point]:
    """The nearest point to ``point`` [m] from which the inflated map can be planned on.

    ``point`` itself when its cell is passable in ``inflated``; else the centre of the
    passable cell of ``inflated`` nearest to it along a path through ``raw`` (the
    uninflated map, same geometry), within ``max_distance`` [m]. This is how a robot
    standing in an obstacle's inflation finds its way out, and how a goal next to a wall
    becomes a goal the robot's centre can reach.

    Returns:
        The point, or None when there is none within ``max_distance`` or ``point`` is off the map.
    """
    if not raw.contains(tuple(point)):
        return None
    cx, cy = raw.cell_of(tuple(point))
    ok = passable(inflated, traversal)
    if ok[cy, cx]:
        return (float(point[0]), float(point[1]))
    if max_distance <= 0:
        return None
    dist = core.distance_field(raw, tuple(point), traversal, max_distance=max_distance)
    dist = np.where(ok & np.isfinite(dist), dist, np.inf)
    best = int(np.argmin(dist))
    if not math.isfinite(dist.flat[best]) or dist.flat[best] > max_distance:
        return None
    by, bx = divmod(best, raw.width)
    return raw.center_of((bx, by))
