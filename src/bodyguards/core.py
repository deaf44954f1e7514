"""Typed wrapper over the C++ grid core, speaking world coordinates [m].

The grid types (:class:`GridMap`, :class:`Frontier`, :class:`Path`, ...) live in
:mod:`bodyguards.grid_map` and are re-exported here. Every function borrows the grid's array
without copying it; masks come back as ``bool`` arrays of the grid's shape. Bad arguments
raise :class:`ValueError` naming the argument.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from bodyguards import _core
from bodyguards.grid_map import (  # noqa: F401  (re-exported: core.GridMap, core.FREE, ...)
    FREE,
    OCCUPIED,
    UNKNOWN,
    Adversary,
    Frontier,
    GridMap,
    Path,
    Point,
    SafeMap,
    Traversal,
    as_points,
    checked_mask,
)
from bodyguards.memo import Memo, array_key

# Exact reuse of results on equal inputs (bodyguards.memo): planning asks the same often.
_FRONTIERS = Memo("frontiers")
_DISTANCE_FIELD = Memo("distance_field")
_DISTANCES_TO = Memo("distances_to")
_ASTAR = Memo("astar")
_SAFE_MAP = Memo("safe_map")
_RISK_REGIONS = Memo("risk_regions")
_SIMPLIFY = Memo("simplify_path")


def grid_key(grid: GridMap) -> tuple:
    """A hashable stand-in for ``grid``'s cells and geometry (a :class:`~bodyguards.memo.Memo` key).

    Kept on a grid whose cells are read-only (memo results, :meth:`Knowledge.risk_view`): the
    same key object again hashes in no time (bytes keep their hash) and compares by identity.
    """
    kept = grid.__dict__.get("_memo_key")
    if kept is not None:
        return kept
    key = (array_key(grid.data), grid.resolution, grid.origin, grid.occupied_threshold)
    data = grid.data
    # Read-only and not a view of another array (which might still change under it).
    if not data.flags.writeable and not isinstance(data.base, np.ndarray):
        object.__setattr__(grid, "_memo_key", key)
    return key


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
    key = (grid_key(grid), int(min_cluster_size), bool(ignore_border))
    return list(_FRONTIERS.get(key, lambda: _frontiers(grid, min_cluster_size, ignore_border)))


def _frontiers(grid: GridMap, min_cluster_size: int, ignore_border: bool) -> tuple[Frontier, ...]:
    out = []
    width = grid.width
    for idx, cx, cy, rx, ry in _core.find_frontiers(grid._grid, int(min_cluster_size), bool(ignore_border)):
        cells = np.empty((idx.shape[0], 2), dtype=np.int32)
        np.divmod(idx, width, out=(cells[:, 1], cells[:, 0]))
        centroid = (
            grid.origin[0] + (cx + 0.5) * grid.resolution,
            grid.origin[1] + (cy + 0.5) * grid.resolution,
        )
        cells.flags.writeable = False
        out.append(Frontier(cells, centroid, grid.center_of((rx, ry)), (rx, ry)))
    return tuple(out)


def distance_field(
    grid: GridMap,
    source: Point,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
    max_distance: float = math.inf,
    unknown_cost: float = 1.0,
) -> np.ndarray:
    """Geodesic distance [m] from world point ``source`` to every cell (inf if unreachable).

    With ``UNKNOWN_FREE``, a step into an unknown cell costs ``unknown_cost`` (>= 1) times
    its length: 1 is the paper's unknown-as-free ``g``.
    """
    sx, sy = grid.cell_of(source, "source")
    blocked = checked_mask(grid, blocked, "blocked")
    key = (grid_key(grid), sx, sy, traversal.value, float(max_distance), array_key(blocked), float(unknown_cost))
    return _DISTANCE_FIELD.get(key, lambda: _core.distance_field(
        grid._grid, sx, sy, traversal.value, float(max_distance), blocked, float(unknown_cost)))


def distances_to(
    grid: GridMap,
    source: Point,
    targets: np.ndarray,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
    max_distance: float = math.inf,
    unknown_cost: float = 1.0,
) -> np.ndarray:
    """:func:`distance_field` at ``targets`` only, ``(N, 2)`` ``[x, y]`` cells: ``(N,)`` [m].

    Equal to the field at those cells bit for bit; the search stops once every target is
    settled, so a few near targets cost a fraction of a whole field.
    """
    sx, sy = grid.cell_of(source, "source")
    blocked = checked_mask(grid, blocked, "blocked")
    targets = np.ascontiguousarray(targets, dtype=np.int32).reshape(-1, 2)
    key = (grid_key(grid), sx, sy, array_key(targets), traversal.value, float(max_distance), array_key(blocked),
           float(unknown_cost))
    return _DISTANCES_TO.get(key, lambda: _core.distances_to(
        grid._grid, sx, sy, targets, traversal.value, float(max_distance), blocked, float(unknown_cost)))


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
    blocked = checked_mask(grid, blocked, "blocked")

    def compute() -> Path:
        cells, length = _core.astar(grid._grid, sx, sy, gx, gy, traversal.value, blocked)
        points = grid.centers_of(cells)
        cells.flags.writeable = points.flags.writeable = False
        return Path(cells, points, float(length))

    return _ASTAR.get((grid_key(grid), sx, sy, gx, gy, traversal.value, array_key(blocked)), compute)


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
    key = (grid_key(grid), array_key(cells), array_key(ranges))
    return _RISK_REGIONS.get(key, lambda: _core.risk_regions(grid._grid, cells, ranges))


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
        grid._grid, checked_mask(grid, zones, "zones"), checked_mask(grid, risk, "risk"), int(unsafe_value)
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

    def compute() -> SafeMap:
        zones, risk, safe = _core.safe_map(
            grid._grid, cells, ranges, float(risk_range), float(sample_step), bool(ignore_border),
            int(min_cluster_size), None if sight is None else sight._grid,
        )
        safe.flags.writeable = zones.flags.writeable = risk.flags.writeable = False
        return SafeMap(zones, risk, grid.with_data(safe))

    key = (grid_key(grid), array_key(cells), array_key(ranges), float(risk_range), float(sample_step),
           bool(ignore_border), int(min_cluster_size), None if sight is None else grid_key(sight))
    return _SAFE_MAP.get(key, compute)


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
    blocked = checked_mask(grid, blocked, "blocked")
    key = (grid_key(grid), array_key(cells), traversal.value, int(shortcut_attempts), int(seed), array_key(blocked))
    return _SIMPLIFY.get(key, lambda: _core.simplify_path(
        grid._grid, cells, traversal.value, int(shortcut_attempts), int(seed), blocked))


def shortcut_waypoints(grid: GridMap, path: Path, traversal: Traversal = Traversal.KNOWN_FREE) -> tuple[Point, ...]:
    """``path``'s waypoints shortcut by :func:`simplify_path` (as they are when it has two cells or fewer)."""
    if len(path.cells) <= 2:
        return path.waypoints
    points, _ = simplify_path(grid, path.cells, traversal)
    return as_points(points)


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
        checked_mask(grid, blocked, "blocked"),
    )


def grow_tree(
    grid: GridMap,
    root: Point,
    samples: np.ndarray,
    max_nodes: int,
    step: float,
    traversal: Traversal = Traversal.KNOWN_FREE,
    blocked: np.ndarray | None = None,
) -> np.ndarray:
    """An RRT's extension step over ``(N, 2)`` ``samples`` [m], in order, from ``root`` [m].

    Each sample is steered to at most ``step`` [m] from its nearest node (the first of equally
    near ones) and kept when that edge is :func:`segment_passable`; a sample within half a cell
    of its nearest node is skipped; growth stops at ``max_nodes`` nodes besides the root.

    Returns:
        ``(M, 2)`` kept nodes [m] in the order they were added, without the root, ``M <= max_nodes``.
    """
    samples = np.asarray(samples, dtype=np.float64)
    if samples.size == 0:
        samples = samples.reshape(0, 2)
    return _core.grow_tree(grid._grid, float(root[0]), float(root[1]), samples, int(max_nodes), float(step),
                           traversal.value, checked_mask(grid, blocked, "blocked"))


def reveal(grid: GridMap, position: Point, sensor_range: float) -> np.ndarray:
    """Cells a 360-degree sensor at ``position`` sees within ``sensor_range`` [m].

    The line-of-sight disc, plus every occupied cell in range beside a free cell in sight (the
    face of a wall seen at a grazing angle, which the ray to the cell's centre would miss).
    """
    cx, cy = grid.cell_of(position, "position")
    return _core.reveal(grid._grid, cx, cy, float(sensor_range))


def reveal_window(grid: GridMap, position: Point, sensor_range: float,
                  shift: tuple[int, int] = (0, 0)) -> tuple[slice, slice]:
    """The rows and columns :func:`reveal` from ``position`` within ``sensor_range`` [m] can
    mark, moved by ``shift`` ``(dx, dy)`` cells and clipped to the grid: what a scan can change
    without a pass over the whole mask."""
    cx, cy = grid.cell_of(position, "position")
    r = math.ceil(sensor_range / grid.resolution)
    dx, dy = shift
    height, width = grid.shape
    rows = slice(min(height, max(0, cy + dy - r)), min(height, max(0, cy + dy + r + 1)))
    cols = slice(min(width, max(0, cx + dx - r)), min(width, max(0, cx + dx + r + 1)))
    return rows, cols


def visible_unknown_count(grid: GridMap, position: Point, sensor_range: float) -> int:
    """Unknown cells of :func:`reveal` from ``position`` within ``sensor_range`` [m] [cells].

    ``count_nonzero(reveal(...) & grid.unknown())`` without the masks: only the unknown cells'
    sight lines are traced.
    """
    cx, cy = grid.cell_of(position, "position")
    return int(_core.count_visible_unknown(grid._grid, cx, cy, float(sensor_range)))


def scan(grid: GridMap, position: Point, angles: Sequence[float] | np.ndarray, max_range: float) -> np.ndarray:
    """Laser ranges [m] from ``position`` along world-frame beam ``angles`` [rad]."""
    grid.cell_of(position, "position")
    return _core.scan(grid._grid, float(position[0]), float(position[1]), np.asarray(angles, dtype=np.float64),
                      float(max_range))
