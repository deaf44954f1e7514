"""Rigid 2-D frames and grid warping: map merging with known initial poses.

Each agent keeps its map in its own frame (``robot_0/map``, ...), placed in a common
``world`` frame by its initial pose. Like ``multirobot_map_merge`` with known poses, a map
moves from one frame to another by the rigid transform between them, resampled with
OpenCV's ``warpAffine`` (nearest cell, unknown outside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Tuple

import cv2
import numpy as np

from bodyguards import core


@dataclass(frozen=True)
class Pose2D:
    """A planar rigid transform: a point ``p`` in the child frame is ``R(yaw) p + (x, y)`` in the parent.

    Attributes:
        x: [m].
        y: [m].
        yaw: [rad].
    """

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """``self * other``: first ``other``, then ``self``."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(self.x + c * other.x - s * other.y, self.y + s * other.x + c * other.y, self.yaw + other.yaw)

    def inverse(self) -> Pose2D:
        """The transform back."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(-(c * self.x + s * self.y), s * self.x - c * self.y, -self.yaw)

    def apply(self, point: core.Point) -> core.Point:
        """``point`` [m] of the child frame in the parent frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (self.x + c * point[0] - s * point[1], self.y + s * point[0] + c * point[1])

    def matrix(self) -> np.ndarray:
        """The 3x3 homogeneous matrix."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, self.x], [s, c, self.y], [0.0, 0.0, 1.0]])

    def is_identity(self, tolerance: float = 1e-9) -> bool:
        """True when the transform moves nothing (within ``tolerance`` [m], [rad])."""
        yaw = (self.yaw + math.pi) % (2 * math.pi) - math.pi
        return abs(self.x) <= tolerance and abs(self.y) <= tolerance and abs(yaw) <= tolerance


@dataclass(frozen=True)
class GridGeometry:
    """Where a grid lies in its frame.

    Attributes:
        resolution: cell edge [m/cell].
        origin: lower-left corner of cell (0, 0) [m].
        width: columns [cells].
        height: rows [cells].
    """

    resolution: float
    origin: core.Point
    width: int
    height: int

    @classmethod
    def of(cls, grid: core.GridMap) -> GridGeometry:
        """The geometry of ``grid``."""
        return cls(grid.resolution, grid.origin, grid.width, grid.height)

    @property
    def shape(self) -> Tuple[int, int]:
        """``(height, width)`` [cells]."""
        return (self.height, self.width)

    def corners(self) -> np.ndarray:
        """The four corners [m], ``(4, 2)``."""
        x0, y0 = self.origin
        x1 = x0 + self.width * self.resolution
        y1 = y0 + self.height * self.resolution
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])

    def same_as(self, other: GridGeometry, tolerance: float = 1e-6) -> bool:
        """True when both describe the same cells (origin within ``tolerance`` [m])."""
        return (self.shape == other.shape and abs(self.resolution - other.resolution) <= 1e-9
                and math.dist(self.origin, other.origin) <= tolerance)

    def pixel_to_frame(self) -> np.ndarray:
        """3x3 matrix from (column, row) cell indices to the cell centre [m]."""
        r = self.resolution
        return np.array([[r, 0.0, self.origin[0] + 0.5 * r], [0.0, r, self.origin[1] + 0.5 * r], [0.0, 0.0, 1.0]])


def bounding_geometry(source: GridGeometry, dst_from_src: Pose2D) -> GridGeometry:
    """The axis-aligned geometry, in the destination frame, that holds all of ``source``.

    A pure translation keeps the cells exactly (origin moved, same size); a rotation grows
    the box to the rotated corners.
    """
    r = source.resolution
    if abs(math.sin(dst_from_src.yaw)) < 1e-9 and math.cos(dst_from_src.yaw) > 0:
        return GridGeometry(r, dst_from_src.apply(source.origin), source.width, source.height)
    corners = np.array([dst_from_src.apply(tuple(c)) for c in source.corners()])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    width, height = (max(1, math.ceil((hi[k] - lo[k]) / r - 1e-9)) for k in (0, 1))
    return GridGeometry(r, (float(lo[0]), float(lo[1])), width, height)


def union_geometry(a: GridGeometry, b: GridGeometry) -> GridGeometry:
    """The smallest geometry on ``a``'s cell lattice holding both (``a`` if it already does)."""
    r = a.resolution
    corners = np.vstack([a.corners(), b.corners()])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    # Stay on a's lattice so a's own cells are copied exactly.
    ix0 = math.floor((lo[0] - a.origin[0]) / r + 1e-9)
    iy0 = math.floor((lo[1] - a.origin[1]) / r + 1e-9)
    ix1 = math.ceil((hi[0] - a.origin[0]) / r - 1e-9)
    iy1 = math.ceil((hi[1] - a.origin[1]) / r - 1e-9)
    ix0, iy0 = min(ix0, 0), min(iy0, 0)
    ix1, iy1 = max(ix1, a.width), max(iy1, a.height)
    return GridGeometry(r, (a.origin[0] + ix0 * r, a.origin[1] + iy0 * r), ix1 - ix0, iy1 - iy0)


def warp(data: np.ndarray, source: GridGeometry, dst_from_src: Pose2D, target: GridGeometry,
         fill: float) -> np.ndarray:
    """Resamples a per-cell array from one frame and geometry into another (nearest cell).

    Args:
        data: ``source.shape`` array: ``int8`` occupancy, ``bool`` masks or ``float64`` times.
        source: where ``data`` lies in its frame.
        dst_from_src: the source frame in the destination frame.
        target: the geometry to fill, in the destination frame.
        fill: value of cells that ``data`` does not cover (e.g. -1 unknown).

    Returns:
        a ``target.shape`` array of ``data``'s dtype.
    """
    if data.shape != source.shape:
        raise ValueError(f"data: shape {data.shape} differs from the source geometry's {source.shape}")
    if target.width == 0 or target.height == 0:
        return np.full(target.shape, fill, dtype=data.dtype)
    if data.size == 0:
        return np.full(target.shape, fill, dtype=data.dtype)
    if dst_from_src.is_identity() and source.same_as(target):
        return data.copy()
    # Destination cell index -> destination frame -> source frame -> source cell index.
    src_from_dst = dst_from_src.inverse().matrix()
    to_source = np.linalg.inv(source.pixel_to_frame()) @ src_from_dst @ target.pixel_to_frame()
    kind = data.dtype
    if kind == np.int8:
        image, border = data.view(np.uint8), int(np.int8(fill).view(np.uint8))
    elif kind == np.bool_:
        image, border = data.view(np.uint8), int(bool(fill))
    else:
        image, border = data, float(fill)
    out = cv2.warpAffine(np.ascontiguousarray(image), to_source[:2], (target.width, target.height),
                         flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=border)
    return out.view(kind) if kind in (np.int8, np.bool_) else out


def transform_points(points: Iterable[core.Point], dst_from_src: Pose2D) -> Tuple[core.Point, ...]:
    """Each point [m] in the destination frame."""
    return tuple(dst_from_src.apply(p) for p in points)


def combine_grids(grids: Iterable[np.ndarray]) -> np.ndarray:
    """Cell by cell union of aligned maps, as ``multirobot_map_merge`` combines them.

    Known beats unknown; where maps disagree, occupied beats free (the higher value wins).
    """
    out = None
    for data in grids:
        out = data.copy() if out is None else np.maximum(out, data)
    if out is None:
        raise ValueError("grids: need at least one map")
    return out
