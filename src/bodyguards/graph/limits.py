"""What a node accepts from the wire, and a count of what it rejected, without ROS.

A receiver checks a packet's header against :class:`PacketLimits` before it builds anything
from it (a map whose header claims more cells than ``max_cells`` is refused from its width and
height alone), refuses stamps too far ahead of its own clock, and counts every rejection by
sender and by reason in a :class:`RejectCounter` that the diagnostics publisher reports.

Reasons (``REASONS``):

- ``size``: field lengths that disagree (``map.data`` or ``cleared`` vs width x height).
- ``nan``: a number that is NaN or infinite (a pose, a point, a stamp, the resolution).
- ``too_large``: a map with more cells than ``max_cells``.
- ``future``: a stamp more than ``max_future_s`` ahead of the receiver's clock.
- ``other``: anything else (bad names, frames, occupancy values, an empty plan, ...).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Tuple

from bodyguards.agent.packets import PacketError

REASONS = ("size", "nan", "too_large", "future", "other")
MAX_SENDERS = 64  # distinct senders counted one by one; further ones share OTHER_SENDERS
OTHER_SENDERS = "(other senders)"
_MAX_NAME = 64  # characters of a sender's name kept in the counts


@dataclass(frozen=True)
class PacketLimits:
    """Input limits of a node's packet inbox.

    Attributes:
        max_cells: most map cells (width x height) accepted in one packet [cells].
        max_future_s: how far a stamp may be ahead of the receiver's clock [s].
    """

    max_cells: int = 4_000_000
    max_future_s: float = 5.0

    def validate(self) -> None:
        """Raises ``ValueError`` naming a field out of its domain."""
        if isinstance(self.max_cells, bool) or not isinstance(self.max_cells, int) or self.max_cells < 1:
            raise ValueError(f"max_cells: must be a whole number >= 1 [cells], got {self.max_cells!r}")
        if not (math.isfinite(self.max_future_s) and self.max_future_s >= 0):
            raise ValueError(f"max_future_s: must be >= 0 [s], got {self.max_future_s!r}")


def reason_of(err: Exception) -> str:
    """The reason category of a rejection (``other`` for errors that carry none)."""
    reason = getattr(err, "reason", "other")
    return reason if reason in REASONS else "other"


def check_map_header(width: int, height: int, n_data: int, n_cleared: int, limits: PacketLimits) -> None:
    """Checks a packet map's header before any cell is touched.

    Args:
        width, height: the header's size [cells].
        n_data: the number of occupancy values carried.
        n_cleared: the number of cleared flags carried (0: none checked).

    Raises:
        PacketError: ``too_large`` over ``limits.max_cells``, ``size`` when the lengths disagree.
    """
    cells = int(width) * int(height)
    if cells > limits.max_cells:
        raise PacketError(f"map: {width} x {height} = {cells} cells, more than the limit {limits.max_cells}",
                          reason="too_large")
    if n_data != cells:
        raise PacketError(f"map: {n_data} cells for {width} x {height}", reason="size")
    if n_cleared not in (0, cells):
        raise PacketError(f"cleared: {n_cleared} cells, expected {cells} like map.data", reason="size")


def check_number(name: str, value: float) -> None:
    """Raises :class:`PacketError` (``nan``) when ``value`` is NaN or infinite."""
    if not math.isfinite(value):
        raise PacketError(f"{name}: not finite ({value})", reason="nan")


def check_stamp(name: str, stamp: float, now: float, limits: PacketLimits) -> None:
    """Checks a stamp [s] against the receiver's clock ``now`` [s].

    Raises:
        PacketError: ``nan`` when not finite, ``future`` when more than ``limits.max_future_s`` ahead.
    """
    check_number(name, stamp)
    if stamp - now > limits.max_future_s:
        raise PacketError(f"{name}: {stamp:.3f} s is {stamp - now:.1f} s ahead of the receiver's clock "
                          f"({now:.3f} s; limit {limits.max_future_s:g} s)", reason="future")


# ---- counting ---------------------------------------------------------------------------
@dataclass(frozen=True)
class DiagnosticSummary:
    """What the diagnostics topic reports, without ROS.

    Attributes:
        level: "OK" when nothing was rejected since the previous summary, "WARN" otherwise.
        message: one line for the operator's screen.
        values: (key, value) pairs, in a fixed order.
    """

    level: str
    message: str
    values: Tuple[Tuple[str, str], ...]


class RejectCounter:
    """Counts packets received and rejected, by sender and reason; thread-safe."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.received = 0
        self.counts: Dict[Tuple[str, str], int] = {}
        self.last = ""
        self._since_summary = 0

    def receive(self) -> None:
        """One packet arrived (accepted or not)."""
        with self._lock:
            self.received += 1

    def reject(self, sender: str, reason: str, text: str) -> None:
        """One packet from ``sender`` was rejected for ``reason`` (one of ``REASONS``); ``text`` says why."""
        if reason not in REASONS:
            raise ValueError(f"reason: expected one of {', '.join(REASONS)}, got {reason!r}")
        sender = str(sender)[:_MAX_NAME] or "(no name)"
        with self._lock:
            if sender not in {s for s, _ in self.counts} and len({s for s, _ in self.counts}) >= MAX_SENDERS:
                sender = OTHER_SENDERS
            self.counts[(sender, reason)] = self.counts.get((sender, reason), 0) + 1
            self.last = text
            self._since_summary += 1

    def rejected(self, reason: Optional[str] = None, sender: Optional[str] = None) -> int:
        """Rejections so far, of one reason and/or one sender (all if None)."""
        with self._lock:
            return sum(n for (s, r), n in self.counts.items()
                       if (reason is None or r == reason) and (sender is None or s == sender))

    def summary(self) -> DiagnosticSummary:
        """The counts so far; the level is WARN when something was rejected since the previous summary."""
        with self._lock:
            fresh, self._since_summary = self._since_summary, 0
            counts = dict(self.counts)
            received, last = self.received, self.last
        total = sum(counts.values())
        values = [("received", str(received)), ("accepted", str(received - total)), ("rejected", str(total))]
        values += [(f"rejected {reason}", str(_sum(counts.items(), reason=reason))) for reason in REASONS]
        for sender in sorted({s for s, _ in counts}):
            parts = [f"{r} {counts[(sender, r)]}" for r in REASONS if (sender, r) in counts]
            values.append((f"rejected from {sender}", ", ".join(parts)))
        values.append(("last rejection", last))
        if fresh:
            return DiagnosticSummary("WARN", f"{fresh} packets rejected since the last report", tuple(values))
        return DiagnosticSummary("OK", f"{received} packets received, {total} rejected in all", tuple(values))


def _sum(items: Iterable[Tuple[Tuple[str, str], int]], reason: str) -> int:
    return sum(n for (_, r), n in items if r == reason)
