"""ROS ``map_server`` maps: a YAML file naming an image, its resolution and origin.

Semantics follow ``map_server``'s image loader: with ``negate: 0`` a pixel's occupancy
probability is ``p = (255 - v) / 255`` (``v / 255`` with ``negate: 1``), colour averaged
over its channels; ``p > occupied_thresh`` is occupied (100), ``p < free_thresh`` free
(0), anything between unknown (-1). ``mode: scale`` maps the band between the
thresholds to 1..99 and transparent pixels to unknown; ``mode: raw`` takes the pixel
value itself (values above 100 unknown). The image's top row is the map's max y.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import numpy as np

from bodyguards import core
from bodyguards.world import _raster, _yaml
from bodyguards.world.errors import PathLike, WorldError

__all__ = ["load_map_yaml", "resample_grid"]

_MODES = ("trinary", "scale", "raw")


def load_map_yaml(path: PathLike, resolution: Optional[float] = None) -> core.GridMap:
    """Load a ``map_server`` map.

    Args:
        path: the map's YAML file (keys ``image``, ``resolution``, ``origin``,
            ``negate``, ``occupied_thresh``, ``free_thresh``, optional ``mode``);
            a relative ``image`` resolves against it.
        resolution: resample to this cell size [m] with :func:`resample_grid`;
            default the map's own.

    Returns:
        The grid, row 0 at ``origin``.

    Raises:
        WorldError: naming the file and the key (and its line) when a key is missing
            or invalid, the origin's yaw is not 0, or the image cannot be read.
    """
    path = Path(path)
    doc, key_lines = _yaml.load_mapping(path)
    lines = {str(k[0]): v for k, v in key_lines.items() if len(k) == 1}

    def fail(key: str, message: str) -> WorldError:
        return WorldError(f"{key}: {message}", path, lines.get(key, key_lines[()]))

    def number(key: str, lo: float = -math.inf, hi: float = math.inf, positive: bool = False) -> float:
        if key not in doc:
            raise fail(key, "missing")
        value = doc[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise fail(key, f"expected a number, got {value!r}")
        if (positive and value <= 0) or not (lo <= value <= hi):
            bound = "> 0" if positive else f"in [{lo:g}, {hi:g}]"
            raise fail(key, f"must be {bound}, got {value!r}")
        return float(value)

    if not isinstance(doc.get("image"), str) or not doc.get("image"):
        raise fail("image", "missing" if "image" not in doc else f"expected a file name, got {doc['image']!r}")
    map_resolution = number("resolution", positive=True)
    origin = doc.get("origin")
    if "origin" not in doc:
        raise fail("origin", "missing")
    if not (
        isinstance(origin, list)
        and len(origin) == 3
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin)
    ):
        raise fail("origin", f"expected [x, y, yaw], got {origin!r}")
    if abs(origin[2]) > 1e-9:
        raise fail("origin", f"yaw must be 0 (rotated maps are not supported), got {origin[2]!r}")
    negate = doc.get("negate")
    if "negate" not in doc:
        raise fail("negate", "missing")
    if negate not in (0, 1) or isinstance(negate, float):
        raise fail("negate", f"expected 0 or 1, got {negate!r}")
    occupied = number("occupied_thresh", 0.0, 1.0)
    free = number("free_thresh", 0.0, 1.0)
    if free > occupied:
        raise fail("free_thresh", f"must not exceed occupied_thresh ({occupied:g}), got {free:g}")
    mode = doc.get("mode", "trinary")
    if mode not in _MODES:
        raise fail("mode", f"expected one of {', '.join(_MODES)}, got {mode!r}")

    image = Path(doc["image"]).expanduser()
    image = image if image.is_absolute() else path.parent / image
    gray, opaque = _raster.read_image(image, path, lines.get("image"), what="image")
    data = _classify(gray, opaque, bool(negate), occupied, free, mode)
    grid = core.GridMap(np.ascontiguousarray(np.flipud(data)), map_resolution, (float(origin[0]), float(origin[1])))
    if resolution is None:
        return grid
    return resample_grid(grid, resolution, path, lines.get("resolution"))


def _classify(gray: np.ndarray, opaque: np.ndarray, negate: bool, occupied: float, free: float,
              mode: str) -> np.ndarray:
    value = gray.astype(np.float64)
    if mode == "raw":
        out = np.where(gray <= 100, gray, -1).astype(np.int8)
        return out
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    out = np.full(gray.shape, core.UNKNOWN, dtype=np.int8)
    out[p > occupied] = core.OCCUPIED
    out[p < free] = core.FREE
    if mode == "scale":
        band = (p >= free) & (p <= occupied)
        if occupied > free:
            scaled = np.rint(1.0 + 98.0 * (p - free) / (occupied - free))
            out[band] = scaled[band].astype(np.int8)
        out[~opaque] = core.UNKNOWN
    return out


def resample_grid(grid: core.GridMap, resolution: float, path: Optional[PathLike] = None,
                  line: Optional[int] = None) -> core.GridMap:
    """``grid`` at cell size ``resolution`` [m], same origin, covering at least its extent.

    A coarser cell is occupied when any finer cell whose centre it holds is occupied,
    else unknown when any is unknown, else free; a finer cell takes the coarse cell
    under its centre. Values come out trinary (100 / -1 / 0).

    Raises:
        WorldError: when ``resolution`` is not a positive number or the grid would be
            too large (``path`` and ``line`` locate the message: the map's resolution).
    """
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        res = math.nan
    if not (math.isfinite(res) and res > 0):
        raise WorldError(f"resolution: expected a positive number [m], got {resolution!r}", path)
    if math.isclose(res, grid.resolution, rel_tol=1e-9):
        return grid
    cols = _raster.cell_count(grid.width * grid.resolution, res)
    rows = _raster.cell_count(grid.height * grid.resolution, res)
    _raster.check_size(rows, cols, Path(path) if path is not None else Path("grid"), line)
    ox, oy = grid.origin
    c0, c1, _ = _raster.axis_ranges(cols, ox, res, ox, grid.width * grid.resolution, grid.width)
    r0, r1, _ = _raster.axis_ranges(rows, oy, res, oy, grid.height * grid.resolution, grid.height)
    occupied = _raster.block_any(grid.occupied(), r0, r1, c0, c1)
    unknown = _raster.block_any(grid.unknown(), r0, r1, c0, c1)
    data = np.full((rows, cols), core.FREE, dtype=np.int8)
    data[unknown] = core.UNKNOWN
    data[occupied] = core.OCCUPIED
    return core.GridMap(data, res, grid.origin, grid.occupied_threshold)
