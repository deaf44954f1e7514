"""Maps on the wire as what the receiver does not have yet.

The sender keeps, per receiver, the map that receiver acknowledged last; it sends the cells
that changed since (indices and values, zlib-compressed) or, when that would not be smaller or
there is no acknowledged base, the whole map compressed. The receiver applies a delta only onto
the version it was computed from, and asks for a whole map otherwise (:class:`NeedFullMapError`).
Decompression is bounded by the map's size, so a small frame cannot unpack into a large one.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Dict, Optional, Tuple

import numpy as np

KEEP_UNACKED = 8  # versions a sender keeps waiting for their acks
MAX_CELLS = 4_000_000


class NeedFullMapError(ValueError):
    """A delta that does not apply to what the receiver holds: it must be sent the whole map."""


@dataclass(frozen=True)
class Encoded:
    """One map on the wire.

    Attributes:
        version: the sender's version of the map.
        base: the version the delta applies to; None for a whole map.
        shape: the map's (rows, columns).
        body: the compressed cells (whole) or changes (delta).
    """

    version: int
    base: Optional[int]
    shape: Tuple[int, int]
    body: bytes

    @property
    def full(self) -> bool:
        return self.base is None


def whole_bytes(data: np.ndarray) -> bytes:
    """``data`` whole, compressed."""
    return zlib.compress(np.ascontiguousarray(data, dtype=np.int8).tobytes(), 6)


class DeltaSender:
    """The sender's side towards one receiver."""

    def __init__(self) -> None:
        self._acked: Optional[Tuple[int, np.ndarray]] = None
        self._sent: Dict[int, np.ndarray] = {}

    def encode(self, data: np.ndarray, version: int) -> Encoded:
        """``data`` (int8 cells) at ``version``, as a delta on the acked map or whole."""
        data = np.ascontiguousarray(data, dtype=np.int8)
        self._sent[version] = data.copy()
        while len(self._sent) > KEEP_UNACKED:
            del self._sent[min(self._sent)]
        whole = Encoded(version, None, data.shape, whole_bytes(data))
        if self._acked is None or self._acked[1].shape != data.shape:
            return whole
        base_version, base = self._acked
        changed = np.flatnonzero(data != base).astype(np.uint32)
        body = zlib.compress(changed.tobytes() + data.ravel()[changed].tobytes(), 6)
        return whole if len(body) >= len(whole.body) else Encoded(version, base_version, data.shape, body)

    def acked(self, version: int) -> None:
        """The receiver holds ``version``: later deltas start from it."""
        data = self._sent.get(version)
        if data is not None and (self._acked is None or version > self._acked[0]):
            self._acked = (version, data)
            self._sent = {v: d for v, d in self._sent.items() if v > version}

    def lost_track(self) -> None:
        """The receiver asked for a whole map: no delta until it acks one."""
        self._acked = None


def _inflate(body: bytes, limit: int) -> bytes:
    inflater = zlib.decompressobj()
    try:
        out = inflater.decompress(body, limit + 1)
    except zlib.error as err:
        raise ValueError(f"map body: {err}") from None
    if len(out) > limit or inflater.unconsumed_tail:
        raise ValueError(f"map body: unpacks to more than the {limit} bytes its shape allows")
    return out


class DeltaReceiver:
    """The receiver's side from one sender: its latest copy of the sender's map."""

    def __init__(self) -> None:
        self.version: Optional[int] = None
        self.data: Optional[np.ndarray] = None

    def apply(self, encoded: Encoded) -> np.ndarray:
        """The sender's map after ``encoded``.

        Raises:
            NeedFullMapError: a delta on a version this side does not hold.
            ValueError: a body that does not match its shape (nothing is changed then).
        """
        rows, cols = encoded.shape
        cells = rows * cols
        if not (0 < cells <= MAX_CELLS and rows > 0 and cols > 0):
            raise ValueError(f"map shape {encoded.shape}: out of bounds")
        if encoded.full:
            raw = _inflate(encoded.body, cells)
            if len(raw) != cells:
                raise ValueError(f"map body: {len(raw)} cells for shape {encoded.shape}")
            data = np.frombuffer(raw, dtype=np.int8).reshape(rows, cols).copy()
        else:
            if self.version != encoded.base or self.data is None or self.data.shape != (rows, cols):
                raise NeedFullMapError(f"delta on version {encoded.base}, this side holds {self.version}")
            raw = _inflate(encoded.body, 5 * cells)
            if len(raw) % 5:
                raise ValueError("map delta: not whole (index, value) pairs")
            n = len(raw) // 5
            index = np.frombuffer(raw[:4 * n], dtype=np.uint32)
            if n and int(index.max()) >= cells:
                raise ValueError("map delta: a cell index outside the map")
            data = self.data.copy()
            data.ravel()[index] = np.frombuffer(raw[4 * n:], dtype=np.int8)
        self.version, self.data = encoded.version, data
        return data

    def lost_track(self) -> None:
        """Forget the sender's map (a restart): the next delta asks for a whole one."""
        self.version = self.data = None
