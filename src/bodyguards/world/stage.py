"""Player/Stage ``.world`` files: parse them and rasterise their floorplans to a grid.

Files are read as Stage's ``worldfile.cc`` reads them (comments, strings, vectors,
nested blocks, ``include``, ``define NAME BASE ( ... )`` chains, top-level settings);
see :func:`parse_world`. :func:`load_stage_world` then rasterises every floorplan
bitmap the way Stage places it: the image is scaled to the model's ``size`` and
centred on its ``pose`` (plus its ``origin`` offset), its top row at the model's max
y, dark pixels (< 128) solid. Only yaws that are multiples of 90 degrees are supported.

Differences from Stage, deliberately: Stage scales the bounding box of a bitmap's dark
pixels (plus the image border when ``boundary 1``) to ``size``; here the whole image is
scaled, which is the same whenever the image has a dark border or ``boundary 1`` is
set. Models without a bitmap (Stage's solid boxes) are not rasterised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.world import _raster
from bodyguards.world._stage_parser import Property, StageFile, StageModel, Value, parse
from bodyguards.world.errors import PathLike, WorldError

__all__ = ["BUILTIN_TYPES", "StageFile", "StageModel", "StageWorld", "load_stage_world", "parse_world"]

BUILTIN_TYPES = frozenset(
    {
        "model", "floorplan", "position", "ranger", "laser", "sensor", "camera", "fiducial", "blobfinder",
        "gripper", "actuator", "window", "bumper", "blinkenlight", "wifi", "lightindicator",
    }
)
DEFAULT_RESOLUTION = 0.05
DARK_BELOW = 128
_RANGE_KINDS = ("ranger", "laser", "sensor")

Pose = Tuple[float, float, float]


@dataclass(frozen=True)
class StageWorld:
    """A loaded Stage world.

    Attributes:
        path: the world file.
        grid: the rasterised floorplans (occupied outside them).
        start_poses: global ``(x [m], y [m], yaw [rad])`` of each ``position`` model
            with a ``pose``, in file order.
        rangers: one dict per range sensor, with ``type``, ``kind`` (``ranger``,
            ``laser`` or ``sensor``), ``name``, ``owner`` (name of the carrying
            position model, or ``None``) and, when given, ``fov`` [deg],
            ``samples`` and ``range`` ``(min, max)`` [m].
        settings: top-level settings, e.g. ``{"resolution": 0.02, "interval_sim": 100}``.
        models: the parsed top-level models.
    """

    path: Path
    grid: core.GridMap
    start_poses: List[Pose]
    rangers: List[Dict[str, Any]]
    settings: Dict[str, Value]
    models: List[StageModel]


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


def load_stage_world(path: PathLike, resolution: Optional[float] = None) -> StageWorld:
    """Load a Stage world and rasterise its floorplans.

    Args:
        path: the ``.world`` file.
        resolution: grid cell size [m]; default the world's top-level ``resolution``,
            else 0.05.

    Returns:
        The world; its grid spans the bounding box of all floorplans, cells outside
        every floorplan occupied.

    Raises:
        WorldError: at ``file:line`` for parse errors, malformed properties, missing
            or unreadable bitmaps, non-axis-aligned floorplans, or a world without a
            floorplan bitmap.
    """
    world_file = parse_world(path)
    units = _Units(world_file)
    res = _resolution(world_file, units, resolution)
    placed = list(_placed(world_file.models, units))
    floorplans = [(m, pose) for m, pose, owner, _ in placed if owner is None and _is_floorplan(m)]
    if not floorplans:
        raise WorldError("no floorplan model with a bitmap: nothing to rasterise", world_file.path, 1)
    setting = world_file.settings.get("resolution") if resolution is None else None
    grid = _rasterise(world_file.path, floorplans, res, units,
                      (setting.path, setting.line) if setting is not None else None)
    starts = [pose for m, pose, _, _ in placed if m.is_a("position") and "pose" in m.props]
    rangers = [r for m, _, owner, parent in placed for r in _ranger_entries(m, owner, parent, units)]
    settings = {name: prop.value for name, prop in world_file.settings.items()}
    return StageWorld(world_file.path, grid, starts, rangers, settings, list(world_file.models))


class _Units:
    """``unit_length`` / ``unit_angle`` settings (metres and degrees by default)."""

    def __init__(self, world_file: StageFile) -> None:
        self.length = 1.0
        self.angle = math.pi / 180.0  # file angle unit -> radians
        self.to_degrees = 1.0  # file angle unit -> degrees
        prop = world_file.settings.get("unit_length")
        if prop is not None:
            factors = {"m": 1.0, "cm": 0.01, "mm": 0.001}
            if prop.value not in factors:
                raise WorldError(f'unit_length: expected "m", "cm" or "mm", got {_show(prop.value)}', prop.path,
                                 prop.line)
            self.length = factors[str(prop.value)]
        prop = world_file.settings.get("unit_angle")
        if prop is not None:
            factors = {"degrees": math.pi / 180.0, "radians": 1.0}
            if prop.value not in factors:
                raise WorldError(f'unit_angle: expected "degrees" or "radians", got {_show(prop.value)}',
                                 prop.path, prop.line)
            self.angle = factors[str(prop.value)]
            self.to_degrees = math.degrees(self.angle)


def _show(value: Value) -> str:
    if isinstance(value, tuple):
        return "[ " + " ".join(_show(v) for v in value) + " ]"
    return f'"{value}"' if isinstance(value, str) else repr(value)


def _number(prop: Property, name: str, positive: bool = False) -> float:
    value = prop.value
    ok = isinstance(value, (int, float)) and math.isfinite(value) and (value > 0 or not positive)
    if not ok:
        what = "a positive number" if positive else "a number"
        raise WorldError(f"{name}: expected {what}, got {_show(value)}", prop.path, prop.line)
    return float(value)


def _vector(prop: Property, name: str, lengths: Sequence[int]) -> Tuple[float, ...]:
    value = prop.value
    ok = (
        isinstance(value, tuple)
        and len(value) in lengths
        and all(isinstance(v, (int, float)) and math.isfinite(v) for v in value)
    )
    if not ok:
        sizes = " or ".join(str(n) for n in lengths)
        raise WorldError(f"{name}: expected a vector of {sizes} numbers, got {_show(value)}", prop.path, prop.line)
    return tuple(float(v) for v in value)


def _pose_of(model: StageModel, key: str, units: _Units) -> Pose:
    """``pose``/``origin`` as ``(x, y, yaw_rad)``: ``[x y z a]``, legacy ``[x y a]`` or ``[x y]``."""
    prop = model.props.get(key)
    if prop is None:
        return (0.0, 0.0, 0.0)
    v = _vector(prop, key, (2, 3, 4))
    yaw = v[3] if len(v) == 4 else (v[2] if len(v) == 3 else 0.0)
    return (v[0] * units.length, v[1] * units.length, yaw * units.angle)


def _compose(a: Pose, b: Pose) -> Pose:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def _placed(
    models: List[StageModel], units: _Units, parent_pose: Pose = (0.0, 0.0, 0.0),
    owner: Optional[StageModel] = None, parent: Optional[StageModel] = None,
) -> Iterator[Tuple[StageModel, Pose, Optional[StageModel], Optional[StageModel]]]:
    """Every model with its global pose, its carrying position model and its parent."""
    for model in models:
        pose = _compose(parent_pose, _pose_of(model, "pose", units))
        yield model, pose, owner, parent
        child_owner = model if model.is_a("position") else owner
        yield from _placed(model.children, units, pose, child_owner, model)


def _is_floorplan(model: StageModel) -> bool:
    return "bitmap" in model.props and not any(model.is_a(k) for k in ("position", "window", *_RANGE_KINDS))


def _resolution(world_file: StageFile, units: _Units, resolution: Optional[float]) -> float:
    if resolution is not None:
        try:
            res = float(resolution)
        except (TypeError, ValueError):
            res = math.nan
        if not (math.isfinite(res) and res > 0):
            raise WorldError(f"resolution: expected a positive number [m], got {resolution!r}", world_file.path)
        return res
    prop = world_file.settings.get("resolution")
    if prop is None:
        return DEFAULT_RESOLUTION
    return _number(prop, "resolution", positive=True) * units.length


def _footprint(model: StageModel, pose: Pose, units: _Units) -> Tuple[Tuple[float, float, float, float], int]:
    """``((x0, y0, width, height), quarter_turns)`` of a floorplan in the world."""
    size_prop = model.props.get("size")
    label = f"{model.type} '{model.name}'" if model.name else model.type
    if size_prop is None:
        raise WorldError(f"{label} has a bitmap but no size", model.path, model.line)
    size = _vector(size_prop, "size", (2, 3))
    sx, sy = size[0] * units.length, size[1] * units.length
    if not (sx > 0 and sy > 0):
        raise WorldError(f"size: expected positive x and y, got {_show(size_prop.value)}", size_prop.path,
                         size_prop.line)
    cx, cy, yaw = _compose(pose, _pose_of(model, "origin", units))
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


def _bitmap_path(world_path: Path, prop: Property) -> Path:
    """Stage resolves ``bitmap`` against the main world file; fall back to the file it is written in."""
    if not isinstance(prop.value, str) or not prop.value:
        raise WorldError(f"bitmap: expected a file name string, got {_show(prop.value)}", prop.path, prop.line)
    name = Path(prop.value).expanduser()
    if name.is_absolute():
        return name
    primary = world_path.parent / name
    if not primary.is_file() and (prop.path.parent / name).is_file():
        return prop.path.parent / name
    return primary


def _rasterise(world_path: Path, floorplans: List[Tuple[StageModel, Pose]], res: float, units: _Units,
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
        gray, opaque = _raster.read_image(_bitmap_path(world_path, prop), prop.path, prop.line)
        solid = (gray < DARK_BELOW) & opaque
        solid = np.flipud(np.rot90(solid, turns))  # row 0 = min y, column 0 = min x
        c0, c1, col_cov = _raster.axis_ranges(cols, x_lo, res, x0, wx, solid.shape[1])
        r0, r1, row_cov = _raster.axis_ranges(rows, y_lo, res, y0, wy, solid.shape[0])
        rs, cs = np.flatnonzero(row_cov), np.flatnonzero(col_cov)
        if rs.size == 0 or cs.size == 0:
            continue
        rows_sl, cols_sl = slice(rs[0], rs[-1] + 1), slice(cs[0], cs[-1] + 1)
        block = _raster.block_any(solid, r0[rows_sl], r1[rows_sl], c0[cols_sl], c1[cols_sl])
        if _truthy(model.get("boundary", 0)):
            block[0, :] = block[-1, :] = True
            block[:, 0] = block[:, -1] = True
        covered[rows_sl, cols_sl] = True
        dark[rows_sl, cols_sl] |= block
    data = np.full((rows, cols), core.OCCUPIED, dtype=np.int8)
    data[covered & ~dark] = core.FREE
    return core.GridMap(data, res, (x_lo, y_lo))


def _truthy(value: Optional[Value]) -> bool:
    return isinstance(value, (int, float)) and value != 0


def _ranger_entries(
    model: StageModel, owner: Optional[StageModel], parent: Optional[StageModel], units: _Units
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


def _range_fields(model: StageModel, units: _Units) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    if "fov" in model.props:
        out["fov"] = _number(model.props["fov"], "fov", positive=True) * units.to_degrees
    if "samples" in model.props:
        samples = _number(model.props["samples"], "samples", positive=True)
        if samples != int(samples):
            prop = model.props["samples"]
            raise WorldError(f"samples: expected a whole number, got {_show(prop.value)}", prop.path, prop.line)
        out["samples"] = int(samples)
    if "range" in model.props:
        lo, hi = _vector(model.props["range"], "range", (2,))
        out["range"] = (lo * units.length, hi * units.length)
    elif "range_max" in model.props:
        hi = _number(model.props["range_max"], "range_max", positive=True)
        lo = _number(model.props["range_min"], "range_min") if "range_min" in model.props else 0.0
        out["range"] = (lo * units.length, hi * units.length)
    return out
