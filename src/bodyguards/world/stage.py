"""Player/Stage ``.world`` files: parse them and rasterise the whole world to a grid.

Files are read as Stage's ``worldfile.cc`` reads them (comments, strings, vectors,
nested blocks, ``include``, ``define NAME BASE ( ... )`` chains, top-level settings);
see :func:`parse_world`. Which words are understood, and which are accepted and
ignored on purpose, is the table in :mod:`~bodyguards.world.stage_vocabulary`.

:func:`load_stage_world` then builds the ground truth:

* Floorplans set the grid's extent: the top-level models with a ``bitmap`` that are a
  ``floorplan`` or ``map`` (the names of Stage's ``map.inc``, now and in Stage 3), or
  every top-level bitmap model when none is. Each image is scaled to the model's
  ``size`` and centred on its ``pose`` (plus its ``origin``), its top row at the
  model's max y, dark pixels (< 128) solid, ``boundary 1`` a wall on its rim. Only
  yaws that are multiples of 90 degrees are supported for floorplans.
* Every other model that is an obstacle (``obstacle_return`` 1, Stage's default; not a
  ``position`` model or part of one) is rasterised at its pose from its ``block``
  polygons, its ``bitmap`` or its ``size`` box, as :mod:`._stage_shapes` describes,
  at any yaw. A block entirely above the robots' height, or below the floor, does not
  block. A cell is occupied when a solid overlaps it with positive area.

Differences from Stage, deliberately: Stage scales the bounding box of a floorplan
bitmap's dark pixels (plus the image border when ``boundary 1``) to ``size``; here the
whole image is scaled, which is the same whenever the image has a dark border or
``boundary 1`` is set. Nested bitmaps are fitted by their dark pixels, as in Stage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.world import _raster
from bodyguards.world._stage_parser import StageFile, StageModel, Value, parse
from bodyguards.world._stage_shapes import (
    DARK_BELOW,
    Placed,
    Solid,
    bitmap_path,
    is_obstacle,
    placed,
    robot_height,
    size_of,
    solids,
)
from bodyguards.world._stage_values import Pose, Units, compose, number, pose_of, show, truthy, vector
from bodyguards.world.errors import PathLike, WorldError
from bodyguards.world.stage_vocabulary import MODEL_TYPES

__all__ = ["BUILTIN_TYPES", "StageFile", "StageModel", "StageWorld", "load_stage_world", "parse_world"]

BUILTIN_TYPES = frozenset(MODEL_TYPES)
DEFAULT_RESOLUTION = 0.05
DEFAULT_ROBOT_HEIGHT = 0.5  # [m] when the world has no position model to measure
_RANGE_KINDS = ("ranger", "laser", "sensor")
FLOORPLAN_TYPES = ("floorplan", "map")  # map.inc's name for them, and Stage 3's


@dataclass(frozen=True)
class StageWorld:
    """A loaded Stage world.

    Attributes:
        path: the world file.
        grid: the ground truth: floorplans and obstacle models (occupied outside
            every floorplan).
        start_poses: global ``(x [m], y [m], yaw [rad])`` of each ``position`` model
            with a ``pose``, in file order.
        rangers: one dict per range sensor, with ``type``, ``kind`` (``ranger``,
            ``laser`` or ``sensor``), ``name``, ``owner`` (name of the carrying
            position model, or ``None``) and, when given, ``fov`` [deg],
            ``samples`` and ``range`` ``(min, max)`` [m].
        settings: top-level settings, e.g. ``{"resolution": 0.02, "interval_sim": 100}``.
        models: the parsed top-level models.
        robots: one dict per ``position`` model with a ``pose``, in file order:
            ``name`` (its name, else its type), ``type``, ``pose`` and ``size``
            ``(x, y, z)`` [m].
        obstacles: the models rasterised as obstacles (floorplans not included).
        robot_height: solids entirely at or above it do not block [m].
    """

    path: Path
    grid: core.GridMap
    start_poses: List[Pose]
    rangers: List[Dict[str, Any]]
    settings: Dict[str, Value]
    models: List[StageModel]
    robots: List[Dict[str, Any]] = field(default_factory=list)
    obstacles: List[StageModel] = field(default_factory=list)
    robot_height: float = DEFAULT_ROBOT_HEIGHT


def parse_world(path: PathLike) -> StageFile:
    """Parse a Stage world file without rasterising it.

    Args:
        path: the ``.world`` file; includes resolve against the including file.

    Returns:
        The settings, the resolved model tree, the defines and the included files.

    Raises:
        WorldError: at ``file:line`` for syntax errors (unterminated block, string or
            vector, unexpected text), unknown model types, missing includes.
    """
    return parse(Path(path), BUILTIN_TYPES)


def load_stage_world(path: PathLike, resolution: Optional[float] = None,
                     robot_height: Optional[float] = None) -> StageWorld:
    """Load a Stage world and rasterise its floorplans and obstacle models.

    Args:
        path: the ``.world`` file.
        resolution: grid cell size [m]; default the world's top-level ``resolution``,
            else 0.05.
        robot_height: solids whose bottom is at or above this height [m] do not
            block; default the top of the world's tallest robot (a ``position``
            model and the models it carries, stacked), else
            :data:`DEFAULT_ROBOT_HEIGHT`.

    Returns:
        The world; its grid spans the bounding box of all floorplans, cells outside
        every floorplan occupied.

    Raises:
        WorldError: at ``file:line`` for parse errors, malformed properties or blocks,
            missing or unreadable bitmaps, non-axis-aligned floorplans, a ``block``
            outside a model, or a world without a floorplan bitmap; naming the file for
            a ``resolution`` or ``robot_height`` argument that is not a positive number.
    """
    world_file = parse_world(path)
    units = Units(world_file)
    res = _resolution(world_file, units, resolution)
    items = list(placed(world_file.models, units))
    for item in items:
        if item.model.kind == "block" and item.parent is None:
            raise WorldError("block: only allowed inside a model", item.model.path, item.model.line)
    named = any(_is_floorplan(p, named=True) for p in items)
    floorplans = [(p.model, p.pose) for p in items if _is_floorplan(p, named)]
    if not floorplans:
        raise WorldError("no floorplan model with a bitmap: nothing to rasterise", world_file.path, 1)
    setting = world_file.settings.get("resolution") if resolution is None else None
    grid = _rasterise(world_file.path, floorplans, res, units,
                      (setting.path, setting.line) if setting is not None else None)
    height = _robot_height(items, units) if robot_height is None else _given_height(world_file, robot_height)
    obstacles = [p for p in items if is_obstacle(p) and not _is_floorplan(p, named)]
    blocking = [s for p in obstacles for s in solids(p, units, world_file.path) if s.z[1] > 0 and s.z[0] < height]
    grid = _with_solids(grid, blocking)
    robots = [p for p in items if p.model.is_a("position") and "pose" in p.model.props]
    starts = [p.pose for p in robots]
    rangers = [r for p in items for r in _ranger_entries(p.model, p.owner, p.parent, units)]
    settings = {name: prop.value for name, prop in world_file.settings.items()}
    robot_list = [{"name": p.model.name or p.model.type, "type": p.model.type, "pose": p.pose,
                   "size": size_of(p.model, units)} for p in robots]
    return StageWorld(world_file.path, grid, starts, rangers, settings, list(world_file.models), robot_list,
                      [p.model for p in obstacles], height)


def _robot_height(items: List[Placed], units: Units) -> float:
    return robot_height(items, units, DEFAULT_ROBOT_HEIGHT)


def _positive(world_file: StageFile, name: str, value) -> float:
    """``value`` as a positive finite number; else a WorldError naming ``name`` and the file."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise WorldError(f"{name}: expected a positive number [m], got {value!r}", world_file.path)
    return number


def _given_height(world_file: StageFile, value: float) -> float:
    return _positive(world_file, "robot_height", value)


def _with_solids(grid: core.GridMap, blocking: List[Solid]) -> core.GridMap:
    """``grid`` with every cell a solid overlaps occupied."""
    if not blocking:
        return grid
    mask = np.zeros(grid.shape, dtype=bool)
    for solid in blocking:
        _raster.fill_polygon(mask, grid.origin, grid.resolution, solid.polygon)
    data = grid.data.copy()
    data[mask] = core.OCCUPIED
    return core.GridMap(data, grid.resolution, grid.origin)


def _is_floorplan(item: Placed, named: bool) -> bool:
    """A top-level bitmap model that is no robot, sensor or window, and (when ``named``) a floorplan or map."""
    model = item.model
    if named and not any(model.is_a(k) for k in FLOORPLAN_TYPES):
        return False
    return (item.parent is None and "bitmap" in model.props
            and not any(model.is_a(k) for k in ("position", "window", "block", *_RANGE_KINDS)))


def _resolution(world_file: StageFile, units: Units, resolution: Optional[float]) -> float:
    if resolution is not None:
        return _positive(world_file, "resolution", resolution)
    prop = world_file.settings.get("resolution")
    if prop is None:
        return DEFAULT_RESOLUTION
    return number(prop, "resolution", positive=True) * units.length


def _footprint(model: StageModel, pose: Pose, units: Units) -> Tuple[Tuple[float, float, float, float], int]:
    """``((x0, y0, width, height), quarter_turns)`` of a floorplan in the world."""
    size_prop = model.props.get("size")
    label = f"{model.type} '{model.name}'" if model.name else model.type
    if size_prop is None:
        raise WorldError(f"{label} has a bitmap but no size", model.path, model.line)
    size = vector(size_prop, "size", (2, 3))
    sx, sy = size[0] * units.length, size[1] * units.length
    if not (sx > 0 and sy > 0):
        raise WorldError(f"size: expected positive x and y, got {show(size_prop.value)}", size_prop.path,
                         size_prop.line)
    cx, cy, yaw = compose(pose, pose_of(model, "origin", units))
    degrees = math.degrees(yaw)
    turns = round(degrees / 90.0)
    if abs(degrees - 90.0 * turns) > 1e-3:
        where = model.props.get("pose") or model.props.get("origin")
        line = where.line if where is not None else model.line
        path = where.path if where is not None else model.path
        raise WorldError(f"{label}: yaw {degrees:g} deg: only axis-aligned floorplans are supported", path, line)
    turns %= 4
    wx, wy = (sx, sy) if turns % 2 == 0 else (sy, sx)
    return (cx - wx / 2.0, cy - wy / 2.0, wx, wy), turns


def _rasterise(world_path: Path, floorplans: List[Tuple[StageModel, Pose]], res: float, units: Units,
               resolution_at: Optional[Tuple[Path, int]]) -> core.GridMap:
    """The floorplans' grid; a grid too large is blamed on the resolution setting, else the largest floorplan."""
    placed = [(m, *_footprint(m, pose, units)) for m, pose in floorplans]
    x_lo = min(box[0] for _, box, _ in placed)
    y_lo = min(box[1] for _, box, _ in placed)
    x_hi = max(box[0] + box[2] for _, box, _ in placed)
    y_hi = max(box[1] + box[3] for _, box, _ in placed)
    cols, rows = _raster.cell_count(x_hi - x_lo, res), _raster.cell_count(y_hi - y_lo, res)
    largest = max(placed, key=lambda item: item[1][2] * item[1][3])[0]
    _raster.check_size(rows, cols, *(resolution_at or (largest.path, largest.line)))
    covered = np.zeros((rows, cols), dtype=bool)
    dark = np.zeros((rows, cols), dtype=bool)
    for model, (x0, y0, wx, wy), turns in placed:
        prop = model.props["bitmap"]
        gray, opaque = _raster.read_image(bitmap_path(world_path, prop), prop.path, prop.line)
        solid = (gray < DARK_BELOW) & opaque
        solid = np.flipud(np.rot90(solid, turns))  # row 0 = min y, column 0 = min x
        c0, c1, col_cov = _raster.axis_ranges(cols, x_lo, res, x0, wx, solid.shape[1])
        r0, r1, row_cov = _raster.axis_ranges(rows, y_lo, res, y0, wy, solid.shape[0])
        rs, cs = np.flatnonzero(row_cov), np.flatnonzero(col_cov)
        if rs.size == 0 or cs.size == 0:
            continue
        rows_sl, cols_sl = slice(rs[0], rs[-1] + 1), slice(cs[0], cs[-1] + 1)
        block = _raster.block_any(solid, r0[rows_sl], r1[rows_sl], c0[cols_sl], c1[cols_sl])
        if truthy(model.get("boundary", 0)):
            block[0, :] = block[-1, :] = True
            block[:, 0] = block[:, -1] = True
        covered[rows_sl, cols_sl] = True
        dark[rows_sl, cols_sl] |= block
    data = np.full((rows, cols), core.OCCUPIED, dtype=np.int8)
    data[covered & ~dark] = core.FREE
    return core.GridMap(data, res, (x_lo, y_lo))


def _ranger_entries(
    model: StageModel, owner: Optional[StageModel], parent: Optional[StageModel], units: Units
) -> List[Dict[str, Any]]:
    """Entries for a ranger/laser/sensor block; a ranger's sensors report under the ranger."""
    if model.kind not in _RANGE_KINDS:
        return []
    if model.kind == "sensor" and parent is not None and parent.kind == "ranger":
        return []  # reported by its ranger
    sensors = [c for c in model.children if c.kind == "sensor"] if model.kind == "ranger" else []
    entries = []
    for source in sensors or [model]:
        entry: Dict[str, Any] = {
            "type": model.type,
            "kind": model.kind,
            "name": model.name,
            "owner": (owner.name or owner.type) if owner is not None else None,
        }
        entry.update(_range_fields(source, units))
        entries.append(entry)
    return entries


def _range_fields(model: StageModel, units: Units) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    if "fov" in model.props:
        out["fov"] = number(model.props["fov"], "fov", positive=True) * units.to_degrees
    if "samples" in model.props:
        samples = number(model.props["samples"], "samples", positive=True)
        if samples != int(samples):
            prop = model.props["samples"]
            raise WorldError(f"samples: expected a whole number, got {show(prop.value)}", prop.path, prop.line)
        out["samples"] = int(samples)
    if "range" in model.props:
        lo, hi = vector(model.props["range"], "range", (2,))
        out["range"] = (lo * units.length, hi * units.length)
    elif "range_max" in model.props:
        hi = number(model.props["range_max"], "range_max", positive=True)
        lo = number(model.props["range_min"], "range_min") if "range_min" in model.props else 0.0
        out["range"] = (lo * units.length, hi * units.length)
    return out
