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
