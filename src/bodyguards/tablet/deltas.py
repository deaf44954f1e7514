"""The map on the wire: a full frame first, then only the window of rows and columns that changed.

Each client has its own :class:`MapSync`, which remembers the layers that client was last sent
and diffs the current layers against them at the moment of sending. A client that misses
updates (slow, or reconnecting) therefore gets one delta covering everything it missed, never
a delta against a base it does not have.
"""

from __future__ import annotations

import base64
import zlib
from typing import Optional, Tuple

import numpy as np

from bodyguards import core

ZLIB_LEVEL = 6  # compression level of map payloads (1 fast .. 9 small)


def encode_cells(cells: np.ndarray) -> str:
    """``uint8`` cells, row-major, zlib-compressed, as base64 text."""
    return base64.b64encode(zlib.compress(np.ascontiguousarray(cells, np.uint8).tobytes(), ZLIB_LEVEL)).decode()


def decode_cells(text: str, shape: Tuple[int, int]) -> np.ndarray:
    """Inverse of :func:`encode_cells`.

    Raises:
        ValueError: not base64 or zlib, or the wrong number of cells for ``shape``.
    """
    try:
        raw = zlib.decompress(base64.b64decode(text, validate=True))
    except (ValueError, zlib.error) as err:
        raise ValueError(f"map payload: {err}") from None
    if len(raw) != shape[0] * shape[1]:
        raise ValueError(f"map payload: {len(raw)} cells for a {shape[1]}x{shape[0]} window")
    return np.frombuffer(raw, np.uint8).reshape(shape).copy()


class MapSync:
    """One client's copy of the map: what to send it next."""

    def __init__(self) -> None:
        self._sent: Optional[np.ndarray] = None
        self.version = -1

    def message(self, layers: np.ndarray, version: int, grid: core.GridMap) -> Optional[dict]:
        """The ``map`` message that brings the client from what it has to ``layers``; None if nothing changed.

        Args:
            layers: the current layer codes (see :func:`bodyguards.tablet.snapshot.map_layers`).
            version: their version (the operator's ``Knowledge.version``).
            grid: the map's geometry (resolution, origin), sent with every message.
        """
        if self._sent is not None and self._sent.shape == layers.shape:
            changed = self._sent != layers
            rows = np.flatnonzero(changed.any(axis=1))
            if not len(rows):
                self.version = version
                return None
            cols = np.flatnonzero(changed.any(axis=0))
            y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
            full = False
        else:
            y0, x0 = 0, 0
            y1, x1 = layers.shape
            full = True
        window = layers[y0:y1, x0:x1]
        self._sent = layers.copy()
        self.version = version
        geometry = {"resolution": grid.resolution, "origin": [grid.origin[0], grid.origin[1]],
                    "width": grid.width, "height": grid.height}
        return {"type": "map", "full": full, "version": version, **geometry,
                "x0": x0, "y0": y0, "w": x1 - x0, "h": y1 - y0, "cells": encode_cells(window)}


def apply_map_message(current: Optional[np.ndarray], message: dict) -> np.ndarray:
    """What a client holds after ``message`` (the page does the same in JS; tests use this).

    Raises:
        ValueError: a delta without a full frame before it, or a window outside the map.
    """
    shape = (int(message["height"]), int(message["width"]))
    if message["full"]:
        current = np.zeros(shape, np.uint8)
    elif current is None or current.shape != shape:
        raise ValueError("map delta without a full frame before it")
    else:
        current = current.copy()
    x0, y0, w, h = (int(message[k]) for k in ("x0", "y0", "w", "h"))
    if x0 < 0 or y0 < 0 or x0 + w > shape[1] or y0 + h > shape[0]:
        raise ValueError(f"map window {w}x{h} at ({x0}, {y0}) outside the {shape[1]}x{shape[0]} map")
    current[y0:y0 + h, x0:x0 + w] = decode_cells(message["cells"], (h, w))
    return current
