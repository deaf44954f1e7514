"""Raster helpers shared by the Stage and map_server loaders (internal).

Resampling rule, per axis: an output cell takes every source pixel whose centre lies
inside it; a cell smaller than a pixel that holds no pixel centre takes the pixel under
its own centre (nearest). Masks are then OR-ed over those blocks with a summed-area
table, so a one-pixel wall survives any downsampling.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Tuple

import cv2
import numpy as np

from bodyguards.world.errors import GridSizeError, WorldError

MAX_CELLS = 64_000_000
_CHUNK_CELLS = 1 << 20


def read_image(path: Path, where: Path, line: Optional[int], what: str = "bitmap") -> Tuple[np.ndarray, np.ndarray]:
    """Read an image as ``(gray, opaque)``: uint8 gray levels and a bool alpha mask.

    Row 0 is the image's top row. Colour is averaged over its channels; a pixel with
    alpha below 128 is transparent (``opaque`` False). 16-bit and float images are
    scaled to 0..255.

    Raises:
        WorldError: located at ``where:line`` when the file is missing or unreadable.
    """
    if not path.is_file():
        raise WorldError(f"{what} '{path}' not found", where, line)
    try:
        img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    except cv2.error as err:  # e.g. a header claiming more pixels than OpenCV will allocate
        problem = str(err).strip().splitlines()[-1] if str(err).strip() else "unreadable"
        raise WorldError(f"{what} '{path}' is not an image OpenCV can read ({problem})", where, line) from None
    if img is None or img.size == 0:
        raise WorldError(f"{what} '{path}' is not an image OpenCV can read", where, line)
    if np.issubdtype(img.dtype, np.integer):
        img = img.astype(np.float64) * (255.0 / float(np.iinfo(img.dtype).max))
    else:
        img = np.nan_to_num(img.astype(np.float64), nan=0.0) * 255.0
    if img.ndim == 2:
        gray, alpha = img, None
    elif img.shape[2] == 4:
        gray, alpha = img[:, :, :3].mean(axis=2), img[:, :, 3]
    elif img.shape[2] == 2:
        gray, alpha = img[:, :, 0], img[:, :, 1]
    else:
        gray, alpha = img.mean(axis=2), None
    gray8 = np.clip(np.rint(gray), 0, 255).astype(np.uint8)
    opaque = np.ones(gray8.shape, dtype=bool) if alpha is None else alpha >= 127.5
    return gray8, opaque


def cell_count(extent: float, resolution: float) -> int:
    """Cells needed to cover ``extent`` [m] at ``resolution`` [m/cell], tolerant of rounding."""
    cells = extent / resolution - 1e-6
    if not math.isfinite(cells) or cells > 1e12:
        return 10**12  # refused by check_size
    return max(1, math.ceil(cells))


def check_size(rows: int, cols: int, where: Path, line: Optional[int]) -> None:
    """Refuse grids too large to allocate sensibly (:class:`GridSizeError`)."""
    if rows * cols > MAX_CELLS:
        raise GridSizeError(
            f"the grid would have {cols} x {rows} cells (more than {MAX_CELLS}); use a coarser resolution",
            where,
            line,
        )


def axis_ranges(
    n_out: int, out_lo: float, resolution: float, src_lo: float, src_len: float, n_src: int
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Source pixel ranges ``[i0, i1)`` of each output cell along one axis.

    Args:
        n_out: output cells.
        out_lo: world coordinate of the output's low edge [m].
        resolution: output cell size [m].
        src_lo: world coordinate of the source's low edge [m].
        src_len: source extent [m].
        n_src: source pixels along the axis.

    Returns:
        ``(i0, i1, covered)``: int arrays and a bool array telling whether the cell's
        centre lies on the source.
    """
    pixel = src_len / n_src
    edges = (out_lo + np.arange(n_out + 1, dtype=np.float64) * resolution - src_lo) / pixel
    lo, hi = edges[:-1], edges[1:]
    mid = 0.5 * (lo + hi)
    covered = (mid >= 0.0) & (mid < n_src)
    i0 = np.clip(np.ceil(lo - 0.5), 0, n_src)
    i1 = np.clip(np.ceil(hi - 0.5), 0, n_src)
    nearest = np.clip(np.floor(mid), 0, n_src - 1)
    empty = i1 <= i0
    i0 = np.where(empty, nearest, i0).astype(np.int64)
    i1 = np.where(empty, nearest + 1, i1).astype(np.int64)
    return i0, i1, covered


def block_any(
    mask: np.ndarray, r0: np.ndarray, r1: np.ndarray, c0: np.ndarray, c1: np.ndarray
) -> np.ndarray:
    """``out[i, j]`` is True when ``mask[r0[i]:r1[i], c0[j]:c1[j]]`` has a True element."""
    table = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=np.int64)
    np.cumsum(np.cumsum(mask, axis=0, dtype=np.int64), axis=1, out=table[1:, 1:])
    out = np.empty((r0.size, c0.size), dtype=bool)
    step = max(1, _CHUNK_CELLS // max(1, c0.size))  # bounds the int64 temporaries
    for start in range(0, r0.size, step):
        a, b = r0[start:start + step], r1[start:start + step]
        counts = table[np.ix_(b, c1)] - table[np.ix_(a, c1)]
        counts -= table[np.ix_(b, c0)]
        counts += table[np.ix_(a, c0)]
        out[start:start + step] = counts > 0
    return out


def fill_polygon(mask: np.ndarray, origin: Tuple[float, float], resolution: float, polygon: np.ndarray) -> None:
    """Set every cell of ``mask`` that the polygon overlaps with positive area.

    A cell is set when its centre lies inside the polygon (even-odd rule) or when an
    edge passes through the cell's interior; an edge running exactly along a cell's
    side sets neither neighbour, and a polygon without area (a zero-width wall) still
    sets the cells its edges cross.

    Args:
        mask: ``(rows, cols)`` bool array, row 0 at ``origin``'s y; updated in place.
        origin: world position of the lower-left corner of cell (0, 0) [m].
        resolution: cell size [m].
        polygon: ``(n, 2)`` corners [m], in order.
    """
    pts = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2 or not np.isfinite(pts).all():
        return
    rows, cols = mask.shape
    eps = 1e-7 * resolution
    grid_pts = (pts - np.asarray(origin, dtype=np.float64)) / resolution  # in cells
    limits = np.array([cols, rows], dtype=np.float64)
    c_lo, r_lo = np.clip(np.floor(grid_pts.min(axis=0)), 0, limits).astype(np.int64)
    c_hi, r_hi = np.clip(np.ceil(grid_pts.max(axis=0)), 0, limits).astype(np.int64)
    if c_lo >= c_hi or r_lo >= r_hi:
        return
    cx = np.arange(c_lo, c_hi, dtype=np.float64)[None, :]
    cy = np.arange(r_lo, r_hi, dtype=np.float64)[:, None]
    inside = np.zeros((r_hi - r_lo, c_hi - c_lo), dtype=bool)  # even-odd parity of the cell centres
    touched = np.zeros_like(inside)  # cells an edge passes through
    eps_cells = eps / resolution
    mx, my = cx + 0.5, cy + 0.5  # cell centres in cell units
    for (ax, ay), (bx, by) in zip(grid_pts, np.roll(grid_pts, -1, axis=0)):
        if ay != by:
            crosses = (ay > my) != (by > my)
            x_at = ax + (my - ay) * (bx - ax) / (by - ay)
            inside ^= crosses & (mx < x_at)
        touched |= _edge_through_cells(ax, ay, bx, by, cx, cy, eps_cells)
    mask[r_lo:r_hi, c_lo:c_hi] |= inside | touched


def _edge_through_cells(ax: float, ay: float, bx: float, by: float, cx: np.ndarray, cy: np.ndarray,
                        eps: float) -> np.ndarray:
    """Cells (unit squares with lower-left corners ``(cx, cy)``) whose interior the segment crosses."""
    hit = (max(ax, bx) > cx + eps) & (min(ax, bx) < cx + 1 - eps)
    hit = hit & (max(ay, by) > cy + eps) & (min(ay, by) < cy + 1 - eps)
    nx, ny = ay - by, bx - ax  # normal of the segment
    length = math.hypot(nx, ny)
    if length == 0:
        return np.zeros_like(hit)
    d = [nx * (cx + dx - ax) + ny * (cy + dy - ay) for dx in (0, 1) for dy in (0, 1)]
    d_min = np.minimum(np.minimum(d[0], d[1]), np.minimum(d[2], d[3]))
    d_max = np.maximum(np.maximum(d[0], d[1]), np.maximum(d[2], d[3]))
    return hit & (d_min < -eps * length) & (d_max > eps * length)
