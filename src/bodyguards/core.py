"""Typed wrapper over the C++ grid core, speaking world coordinates [m].

A :class:`GridMap` is a ``nav_msgs/OccupancyGrid``-like int8 array (row 0 at the map
origin, ``-1`` unknown, ``0..100`` occupancy) plus its resolution and origin. Every
function borrows the array without copying it; masks come back as ``bool`` arrays of the
grid's shape. Bad arguments raise :class:`ValueError` naming the argument.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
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
        return 0 <= x < self.width and 0 <= y < self.height

    def cell_of(self, point: Point, name: str = "point") -> tuple[int, int]:
        """The ``(x, y)`` cell containing world point ``point`` [m].

        Raises:
            ValueError: naming ``name`` when the point is not finite or off the map.
        """
        x, y = self._raw_cell(point, name)
        if not (0 <= x < self.width and 0 <= y < self.height):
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
            px, py = (float(v) for v in point)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected an (x, y) pair in metres, got {point!r}") from None
        if not (math.isfinite(px) and math.isfinite(py)):
            raise ValueError(f"{name}: point ({px}, {py}) is not finite")
        fx = (px - self.origin[0]) / self.resolution
        fy = (py - self.origin[1]) / self.resolution
        if not (abs(fx) < 2**31 and abs(fy) < 2**31):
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


def _mask(grid: GridMap, mask: np.ndarray | None, name: str) -> np.ndarray | None:
    if mask is None:
        return None
    if not isinstance(mask, np.ndarray):
        raise ValueError(f"{name}: expected a numpy bool/uint8 array, got {type(mask).__name__}")
    if mask.shape != grid.shape:
        raise ValueError(f"{name}: shape {mask.shape} differs from the grid's {grid.shape}")
    return mask


def frontier_mask(grid: GridMap, ignore_border: bool = False) -> np.ndarray:
    """Known-free cells 8-adjacent to unknown cells."""
    return _core.frontier_mask(grid._grid, bool(ignore_border))


def frontiers(grid: GridMap, min_cluster_size: int = 1, ignore_border: bool = False) -> list[Frontier]:
    """Frontier clusters of ``grid`` (Holz et al. 2010), in row-major order of first cell.

    Args:
        grid: the map.
        min_cluster_size: smaller clusters are dropped [cells].
        ignore_border: never use cells on the grid's outermost rows/columns.
    """
    out = []
    width = grid.width
    for idx, cx, cy, rx, ry in _core.find_frontiers(grid._grid, int(min_cluster_size), bool(ignore_border)):
        cells = np.empty((idx.shape[0], 2), dtype=np.int32)
        np.divmod(idx, width, out=(cells[:, 1], cells[:, 0]))
        centroid = (
            grid.origin[0] + (cx + 0.5) * grid.resolution,
            grid.origin[1] + (cy + 0.5) * grid.resolution,
        )
        out.append(Frontier(cells, centroid, grid.center_of((rx, ry)), (rx, ry)))
    return out


def distance_field(
    grid: GridMap,
    source: Point,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
    max_distance: float = math.inf,
) -> np.ndarray:
    """Geodesic distance [m] from world point ``source`` to every cell (inf if unreachable)."""
    sx, sy = grid.cell_of(source, "source")
    return _core.distance_field(
        grid._grid, sx, sy, traversal.value, float(max_distance), _mask(grid, blocked, "blocked")
    )


def astar(
    grid: GridMap,
    start: Point,
    goal: Point,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
) -> Path:
    """A* between world points; its length equals :func:`distance_field` at the goal."""
    sx, sy = grid.cell_of(start, "start")
    gx, gy = grid.cell_of(goal, "goal")
    cells, length = _core.astar(grid._grid, sx, sy, gx, gy, traversal.value, _mask(grid, blocked, "blocked"))
    return Path(cells, grid.centers_of(cells), float(length))


def los_disc(grid: GridMap, center: Point, radius: float) -> np.ndarray:
    """Cells within ``radius`` [m] of ``center`` in line of sight (``def:dangerous-region``)."""
    cx, cy = grid.cell_of(center, "center")
    return _core.los_disc(grid._grid, cx, cy, float(radius))


def _adversary_arrays(grid: GridMap, adversaries: Iterable[Adversary]) -> tuple[np.ndarray, np.ndarray]:
    adversaries = list(adversaries)
    cells = np.array(
        [grid.cell_of(a.position, f"adversaries[{k}]") for k, a in enumerate(adversaries)], dtype=np.int32
    ).reshape(-1, 2)
    ranges = np.array([float(a.risk_range) for a in adversaries], dtype=np.float64)
    return cells, ranges


def risk_regions(grid: GridMap, adversaries: Iterable[Adversary]) -> np.ndarray:
    """Known risk regions ``D_h``: the union of the adversaries' line-of-sight discs."""
    cells, ranges = _adversary_arrays(grid, adversaries)
    return _core.risk_regions(grid._grid, cells, ranges)


def sample_boundary(
    grid: GridMap, sample_step: float = 0.4, ignore_border: bool = True, min_cluster_size: int = 1
) -> np.ndarray:
    """The boundary points of ``eq:TEZ``: ``(N, 2)`` ``[x, y]`` cells."""
    return _core.sample_boundary(grid._grid, 3.0, float(sample_step), bool(ignore_border), int(min_cluster_size))


def potential_risk_zones(
    grid: GridMap,
    risk_range: float = 3.0,
    sample_step: float = 0.4,
    ignore_border: bool = True,
    min_cluster_size: int = 1,
) -> np.ndarray:
    """Potential risk zones ``Z_h`` (``def:TEZ``) of the known region of ``grid``.

    Frontier clusters smaller than ``min_cluster_size`` cells give no boundary points.
    """
    return _core.potential_risk_zones(
        grid._grid, float(risk_range), float(sample_step), bool(ignore_border), int(min_cluster_size)
    )


def update_safe(
    grid: GridMap,
    zones: np.ndarray | None = None,
    risk: np.ndarray | None = None,
    unsafe_value: int = OCCUPIED,
) -> GridMap:
    """``UpdateSafe`` (``eq:map-update``): zones become unknown, risk regions unsafe."""
    out = _core.update_safe(
        grid._grid, _mask(grid, zones, "zones"), _mask(grid, risk, "risk"), int(unsafe_value)
    )
    return grid.with_data(out)


def safe_map(
    grid: GridMap,
    adversaries: Iterable[Adversary] = (),
    risk_range: float = 3.0,
    sample_step: float = 0.4,
    ignore_border: bool = True,
    min_cluster_size: int = 1,
    sight: GridMap | None = None,
) -> SafeMap:
    """``Z_h``, ``D_h`` and the safe map of ``eq:map-update`` in one call.

    ``sight``: the map whose obstacles block the adversaries' sight for ``D_h`` (default
    ``grid``), on the same cells: a map with small unknown pockets filled as obstacles to walk
    passes the unfilled one, since an adversary sees through a pocket that may be free; and
    one may stand in it, so ``Z_h`` then also holds the filled cells' line-of-sight discs.
    """
    cells, ranges = _adversary_arrays(grid, adversaries)
    zones, risk, safe = _core.safe_map(
        grid._grid, cells, ranges, float(risk_range), float(sample_step), bool(ignore_border), int(min_cluster_size),
        None if sight is None else sight._grid,
    )
    return SafeMap(zones, risk, grid.with_data(safe))


def simplify_path(
    grid: GridMap,
    cells: np.ndarray,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
    shortcut_attempts: int = 32,
    seed: int = 1,
) -> tuple[np.ndarray, float]:
    """Any-angle shortcut of a grid path with OMPL: ``(points (M, 2) [m], length [m])``.

    Never longer than the input and never touching a cell the traversal forbids.
    """
    cells = np.asarray(cells)
    return _core.simplify_path(
        grid._grid, cells, traversal.value, int(shortcut_attempts), int(seed), _mask(grid, blocked, "blocked")
    )


def segment_passable(
    grid: GridMap,
    a: Point,
    b: Point,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
) -> bool:
    """True when segment ``a``-``b`` [m] touches only passable cells."""
    return _core.segment_passable(
        grid._grid, float(a[0]), float(a[1]), float(b[0]), float(b[1]), traversal.value,
        _mask(grid, blocked, "blocked"),
    )


def reveal(grid: GridMap, position: Point, sensor_range: float) -> np.ndarray:
    """Cells a 360-degree sensor at ``position`` sees within ``sensor_range`` [m].

    The line-of-sight disc, plus every occupied cell in range beside a free cell in sight (the
    face of a wall seen at a grazing angle, which the ray to the cell's centre would miss).
    """
    cx, cy = grid.cell_of(position, "position")
    return _core.reveal(grid._grid, cx, cy, float(sensor_range))


def scan(grid: GridMap, position: Point, angles: Sequence[float] | np.ndarray, max_range: float) -> np.ndarray:
    """Laser ranges [m] from ``position`` along world-frame beam ``angles`` [rad]."""
    grid.cell_of(position, "position")
    return _core.scan(grid._grid, float(position[0]), float(position[1]), np.asarray(angles, dtype=np.float64),
                      float(max_range))
