"""Where every Stage model is and what solid it occupies (internal; see :mod:`stage`).

Follows Stage 4's geometry:

* A model's global pose composes its parents' poses. Heights stack: a child's base is
  its parent's base plus, when the parent has ``stack_children 1`` (the default), the
  parent's ``size`` z, plus the child's own pose z.
* A model's shape is its ``block``\\ s, the dark pixels of its ``bitmap`` (one
  rectangle per run of pixels, z ``[0 1]``), or else Stage's default unit square. With
  ``boundary 1`` a thin wall runs just inside the shape's bounding box.
* The shape's x-y bounding box is scaled and centred to fit ``size`` (default
  ``[0.1 0.1 0.1]``, as in Stage); z is scaled by ``size`` z over the highest block
  top. ``origin`` then shifts and turns the fitted shape within the model's pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, List, Optional, Tuple

import numpy as np

from bodyguards.world import _raster
from bodyguards.world._stage_parser import Property, StageModel
from bodyguards.world._stage_values import (
    Pose,
    Units,
    compose,
    height_of,
    number,
    pose_of,
    show,
    truthy,
    vector,
)
from bodyguards.world.errors import WorldError

DEFAULT_SIZE = (0.1, 0.1, 0.1)  # Stage's default model size [m]
DEFAULT_BLOCK_Z = (0.0, 1.0)  # Stage's default block z [lo hi]
DARK_BELOW = 128  # bitmap pixels darker than this are solid (Stage's threshold)
BOUNDARY_WIDTH = 0.001  # of the shape's extent: boundary walls are thin, but inside it
NOT_BODIES = ("window", "block", "sensor")  # built-ins that are no body of their own


@dataclass(frozen=True)
class Placed:
    """A model at its place in the world.

    Attributes:
        model: the model.
        pose: global ``(x [m], y [m], yaw [rad])`` of its pose (``origin`` not applied).
        base: height of its pose above the floor [m].
        owner: the nearest enclosing ``position`` model (itself excluded), or ``None``.
        parent: the enclosing model, or ``None`` at the top level.
    """

    model: StageModel
    pose: Pose
    base: float
    owner: Optional[StageModel]
    parent: Optional[StageModel]


@dataclass(frozen=True)
class Solid:
    """One prism of a model's body in the world frame.

    Attributes:
        polygon: ``(n, 2)`` corners [m].
        z: ``(bottom, top)`` above the floor [m].
        model: the model it belongs to.
    """

    polygon: np.ndarray
    z: Tuple[float, float]
    model: StageModel


def size_of(model: StageModel, units: Units) -> Tuple[float, float, float]:
    """``size`` ``[x y (z)]`` [m]; missing parts keep Stage's default."""
    prop = model.props.get("size")
    if prop is None:
        return DEFAULT_SIZE
    v = vector(prop, "size", (2, 3))
    size = (v[0] * units.length, v[1] * units.length, v[2] * units.length if len(v) == 3 else DEFAULT_SIZE[2])
    if min(size) < 0:
        raise WorldError(f"size: expected positive sizes, got {show(prop.value)}", prop.path, prop.line)
    return size


def placed(models: List[StageModel], units: Units) -> Iterator[Placed]:
    """Every model (blocks and sensors included) with its global pose, depth first, in file order."""
    yield from _placed(models, units, (0.0, 0.0, 0.0), 0.0, None, None)


def _placed(models: List[StageModel], units: Units, parent_pose: Pose, parent_top: float,
            owner: Optional[StageModel], parent: Optional[StageModel]) -> Iterator[Placed]:
    for model in models:
        if model.kind == "block":
            yield Placed(model, parent_pose, parent_top, owner, parent)
            continue
        pose = compose(parent_pose, pose_of(model, "pose", units))
        base = parent_top + height_of(model, "pose", units)
        yield Placed(model, pose, base, owner, parent)
        top = base + size_of(model, units)[2] if truthy(model.get("stack_children", 1)) else base
        child_owner = model if model.is_a("position") else owner
        yield from _placed(model.children, units, pose, top, child_owner, model)


def is_obstacle(item: Placed) -> bool:
    """A static body: not a robot or part of one, not a non-body, ``obstacle_return`` not 0."""
    model = item.model
    if item.owner is not None or model.is_a("position") or model.kind in NOT_BODIES:
        return False
    return truthy(model.get("obstacle_return", 1))


def solids(item: Placed, units: Units, world_path: Path) -> List[Solid]:
    """The prisms of ``item``'s body, fitted to its size and placed in the world."""
    model = item.model
    blocks = [child for child in model.children if child.kind == "block"]
    shapes = _bitmap_shapes(model, world_path) if "bitmap" in model.props else []
    shapes += [_block_shape(child, units) for child in blocks]
    shapes = [s for s in shapes if len(s[0])]
    if not shapes and (blocks or "bitmap" in model.props):
        return []  # a shape was given and it is empty: Stage drops the default square all the same
    if not shapes:
        square = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
        shapes = [(square, DEFAULT_BLOCK_Z)]
    points = np.concatenate([s[0] for s in shapes])
    lo, hi = points.min(axis=0), points.max(axis=0)
    z_top = max(s[1][1] for s in shapes)
    if truthy(model.get("boundary", 0)):
        shapes += _boundary(lo, hi, z_top)
    size = size_of(model, units)
    extent = hi - lo
    scale = np.array([size[i] / extent[i] if extent[i] > 0 else 1.0 for i in (0, 1)])
    z_scale = size[2] / z_top if z_top > 0 else 1.0
    frame = compose(item.pose, pose_of(model, "origin", units))
    base = item.base + height_of(model, "origin", units)
    c, s = math.cos(frame[2]), math.sin(frame[2])
    rotation = np.array([[c, -s], [s, c]])
    out = []
    for pts, (z0, z1) in shapes:
        local = (pts - (lo + hi) / 2.0) * scale
        world = local @ rotation.T + np.array(frame[:2])
        out.append(Solid(world, (base + z0 * z_scale, base + z1 * z_scale), model))
    return out


def _boundary(lo: np.ndarray, hi: np.ndarray, z_top: float) -> List[Tuple[np.ndarray, Tuple[float, float]]]:
    """Four thin walls just inside the bounding box ``lo``..``hi`` (Stage's ``boundary 1``)."""
    t = BOUNDARY_WIDTH * (hi - lo)
    walls = [(lo[0], lo[1], hi[0], lo[1] + t[1]), (lo[0], hi[1] - t[1], hi[0], hi[1]),
             (lo[0], lo[1], lo[0] + t[0], hi[1]), (hi[0] - t[0], lo[1], hi[0], hi[1])]
    return [(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float), (0.0, z_top))
            for x0, y0, x1, y1 in walls]


def _block_shape(block: StageModel, units: Units) -> Tuple[np.ndarray, Tuple[float, float]]:
    """A block's ``points N``, ``point[i] [x y]`` and ``z [lo hi]``."""
    count_prop: Optional[Property] = block.props.get("points")
    if count_prop is None:
        raise WorldError("block: missing 'points N' (the number of point[i] corners)", block.path, block.line)
    count = number(count_prop, "points")
    if count < 0 or count != int(count):
        raise WorldError(f"points: expected a whole number >= 0, got {show(count_prop.value)}", count_prop.path,
                         count_prop.line)
    corners = []
    for i in range(int(count)):
        prop = block.props.get(f"point[{i}]")
        if prop is None:
            raise WorldError(f"block: point[{i}] missing (points {int(count)})", block.path, block.line)
        corners.append(vector(prop, f"point[{i}]", (2,)))
    z = DEFAULT_BLOCK_Z
    if "z" in block.props:
        lo, hi = vector(block.props["z"], "z", (2,))
        z = (lo * units.length, hi * units.length)
    pts = np.array(corners, dtype=float).reshape(-1, 2) * units.length
    return pts, z


def _bitmap_shapes(model: StageModel, world_path: Path) -> List[Tuple[np.ndarray, Tuple[float, float]]]:
    """The dark pixels as rectangles (image x right, y up), merging runs that repeat row after row."""
    prop = model.props["bitmap"]
    gray, opaque = _raster.read_image(bitmap_path(world_path, prop), prop.path, prop.line)
    solid = (gray < DARK_BELOW) & opaque
    height = solid.shape[0]
    rects: List[List[int]] = []  # [c0, c1, r0, r1] in image rows/columns, end exclusive
    open_runs: dict = {}
    for r in range(height):
        padded = np.concatenate(([False], solid[r], [False]))
        edges = np.flatnonzero(padded[1:] != padded[:-1])
        runs = set(zip(edges[0::2].tolist(), edges[1::2].tolist()))
        still_open = {}
        for run in runs:
            rect = open_runs.get(run)
            if rect is None:
                rect = [run[0], run[1], r, r + 1]
                rects.append(rect)
            else:
                rect[3] = r + 1
            still_open[run] = rect
        open_runs = still_open
    shapes = []
    for c0, c1, r0, r1 in rects:
        y0, y1 = height - r1, height - r0
        pts = np.array([[c0, y0], [c1, y0], [c1, y1], [c0, y1]], dtype=float)
        shapes.append((pts, DEFAULT_BLOCK_Z))
    return shapes


def bitmap_path(world_path: Path, prop: Property) -> Path:
    """Stage resolves ``bitmap`` against the main world file; fall back to the file it is written in."""
    if not isinstance(prop.value, str) or not prop.value:
        raise WorldError(f"bitmap: expected a file name string, got {show(prop.value)}", prop.path, prop.line)
    name = Path(prop.value).expanduser()
    if name.is_absolute():
        return name
    primary = world_path.parent / name
    if not primary.is_file() and (prop.path.parent / name).is_file():
        return prop.path.parent / name
    return primary


def robot_height(items: List[Placed], units: Units, default: float) -> float:
    """The top of the tallest robot (a ``position`` model and the models it carries) [m], or ``default``."""
    tops = [p.base + size_of(p.model, units)[2] for p in items
            if p.model.is_a("position") or (p.owner is not None and p.model.kind not in NOT_BODIES)]
    return max(tops) if tops else default
