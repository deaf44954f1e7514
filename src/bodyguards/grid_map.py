"""The grid types every planner speaks: a :class:`GridMap` and what the core returns over it.

A :class:`GridMap` is a ``nav_msgs/OccupancyGrid``-like int8 array (row 0 at the map
origin, ``-1`` unknown, ``0..100`` occupancy) plus its resolution and origin. The functions
over them are in :mod:`bodyguards.core`, which re-exports these names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Tuple

import numpy as np

from bodyguards import _core

UNKNOWN = -1
FREE = 0
OCCUPIED = 100

Point = Tuple[float, float]


class Traversal(Enum):
    """Which cells a path may use (the ``d`` and ``g`` of ``def:via-distance``)."""

    KNOWN_FREE = _core.Traversal.KNOWN_FREE
    UNKNOWN_FREE = _core.Traversal.UNKNOWN_FREE


@dataclass(frozen=True)
class GridMap:
    """An occupancy grid with its geometry.

    Attributes:
        data: ``(height, width)`` C-contiguous int8 array, row 0 at the origin.
        resolution: cell edge [m/cell], > 0.
        origin: world position of the lower-left corner of cell (0, 0) [m].
        occupied_threshold: known values at or above it are occupied [0..100].
    """

    data: np.ndarray
    resolution: float
    origin: Point = (0.0, 0.0)
    occupied_threshold: int = 50
    _grid: _core.Grid = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.data, np.ndarray):
            raise ValueError(f"data: expected a numpy array, got {type(self.data).__name__}")
        try:
            res = float(self.resolution)
            ox, oy = (float(v) for v in self.origin)
        except (TypeError, ValueError) as err:
            raise ValueError(f"resolution/origin: not numbers ({err})") from None
        if not (res > 0.0 and math.isfinite(res)):
            raise ValueError(f"resolution: must be a positive number [m/cell], got {self.resolution}")
        grid = _core.Grid(self.data, res, ox, oy, int(self.occupied_threshold))
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy))
        object.__setattr__(self, "_grid", grid)

    @property
    def width(self) -> int:
        """Columns [cells]."""
        return int(self.data.shape[1])

    @property
    def height(self) -> int:
        """Rows [cells]."""
        return int(self.data.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` [cells]."""
        return (self.height, self.width)

    def with_data(self, data: np.ndarray) -> GridMap:
        """A grid with the same geometry over other cells."""
        return GridMap(data, self.resolution, self.origin, self.occupied_threshold)

    def contains(self, point: Point) -> bool:
        """True when world point ``point`` [m] lies on the map."""
        x, y = self._raw_cell(point)
        height, width = self.data.shape
        return 0 <= x < width and 0 <= y < height

    def cell_of(self, point: Point, name: str = "point") -> tuple[int, int]:
        """The ``(x, y)`` cell containing world point ``point`` [m].

        Raises:
            ValueError: naming ``name`` when the point is not finite or off the map.
        """
        x, y = self._raw_cell(point, name)
        height, width = self.data.shape
        if not (0 <= x < width and 0 <= y < height):
            raise ValueError(
                f"{name}: point ({point[0]:.3f}, {point[1]:.3f}) m is outside the map "
                f"[{self.origin[0]:.3f}, {self.origin[0] + self.width * self.resolution:.3f}] x "
                f"[{self.origin[1]:.3f}, {self.origin[1] + self.height * self.resolution:.3f}] m"
            )
        return x, y

    def center_of(self, cell: tuple[int, int]) -> Point:
        """World coordinates [m] of the centre of cell ``(x, y)``."""
        return (
            self.origin[0] + (cell[0] + 0.5) * self.resolution,
            self.origin[1] + (cell[1] + 0.5) * self.resolution,
        )

    def centers_of(self, cells: np.ndarray) -> np.ndarray:
        """World coordinates [m] of an ``(N, 2)`` array of ``[x, y]`` cells."""
        cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        return (cells + 0.5) * self.resolution + np.asarray(self.origin)

    def known_free(self) -> np.ndarray:
        """Mask of known free cells."""
        return (self.data >= 0) & (self.data < self.occupied_threshold)

    def unknown(self) -> np.ndarray:
        """Mask of unknown cells."""
        return self.data < 0

    def occupied(self) -> np.ndarray:
        """Mask of occupied cells."""
        return self.data >= self.occupied_threshold

    def _raw_cell(self, point: Point, name: str = "point") -> tuple[int, int]:
        try:
            px, py = point
            px, py = float(px), float(py)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected an (x, y) pair in metres, got {point!r}") from None
        ox, oy = self.origin
        fx = (px - ox) / self.resolution
        fy = (py - oy) / self.resolution
        if not (abs(fx) < 2**31 and abs(fy) < 2**31):  # also false for nan and inf
            if not (math.isfinite(px) and math.isfinite(py)):
                raise ValueError(f"{name}: point ({px}, {py}) is not finite")
            raise ValueError(f"{name}: point ({px}, {py}) is far outside the map")
        return math.floor(fx), math.floor(fy)


def as_points(points: np.ndarray) -> Tuple[Point, ...]:
    """An ``(N, 2)`` array of world positions as a tuple of ``(x, y)`` float pairs [m]."""
    return tuple((float(x), float(y)) for x, y in points)


@dataclass(frozen=True)
class Frontier:
    """One 8-connected cluster of frontier cells.

    Attributes:
        cells: ``(N, 2)`` int array of ``[x, y]`` cells.
        centroid: mean position of the cells [m].
        representative: centre of the cluster's cell nearest the centroid [m].
        representative_cell: that cell, ``(x, y)``.
    """

    cells: np.ndarray
    centroid: Point
    representative: Point
    representative_cell: tuple[int, int]

    @property
    def size(self) -> int:
        """Number of cells."""
        return int(self.cells.shape[0])

    def centers(self, grid: GridMap) -> np.ndarray:
        """``grid.centers_of(self.cells)``: the cells' world centres [m], ``(N, 2)``, read-only.

        Kept on the frontier when its cells are read-only (as :func:`bodyguards.core.frontiers`
        gives them): planning asks for them many times a cycle.
        """
        geometry = (grid.resolution, grid.origin)
        kept = self.__dict__.get("_centers")
        if kept is not None and kept[0] == geometry:
            return kept[1]
        centers = grid.centers_of(self.cells)
        centers.flags.writeable = False
        if not self.cells.flags.writeable:
            object.__setattr__(self, "_centers", (geometry, centers))
        return centers


@dataclass(frozen=True)
class Path:
    """A grid path: cells, their world centres and the length.

    Attributes:
        cells: ``(N, 2)`` int array of ``[x, y]`` cells, start to goal; empty when none.
        points: ``(N, 2)`` world positions [m].
        length: [m], ``inf`` when the goal is unreachable.
    """

    cells: np.ndarray
    points: np.ndarray
    length: float

    @property
    def found(self) -> bool:
        """True when a path exists."""
        return self.cells.shape[0] > 0

    @property
    def waypoints(self) -> Tuple[Point, ...]:
        """The path as waypoints [m], from the start cell's centre.

        Starting at the centre rather than after it matters: the leg from an agent's exact
        position to the next cell centre was never checked and may clip a corner, while the
        centre of its own cell is on the way.
        """
        return as_points(self.points)


@dataclass(frozen=True)
class SafeMap:
    """What ``eq:map-update`` produces: ``Z_h``, ``D_h`` and the safe map."""

    zones: np.ndarray
    risk: np.ndarray
    grid: GridMap


@dataclass(frozen=True)
class Adversary:
    """A known adversary: position [m] and risk range [m]."""

    position: Point
    risk_range: float


def checked_mask(grid: GridMap, mask: np.ndarray | None, name: str) -> np.ndarray | None:
    """``mask`` if it is an array of ``grid``'s shape (None stays None); else ValueError naming ``name``."""
    if mask is None:
        return None
    if not isinstance(mask, np.ndarray):
        raise ValueError(f"{name}: expected a numpy bool/uint8 array, got {type(mask).__name__}")
    if mask.shape != grid.shape:
        raise ValueError(f"{name}: shape {mask.shape} differs from the grid's {grid.shape}")
    return mask
