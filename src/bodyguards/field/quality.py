"""A link's quality from its own heartbeats: received over expected in a window, and round-trip time.

Each side sends a heartbeat every ``period``; a heartbeat carries the stamp of the latest one it
heard from the other side and how long ago it heard it, so the other side gets the round trip
without synchronised clocks (as NTP does). ``eq:com`` on hardware holds while the quality is
at or above the threshold (``comm_relay``'s ``quality_threshold``).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Optional, Tuple


@dataclass(frozen=True)
class QualityConfig:
    """Heartbeats and the window they are counted over.

    Attributes:
        heartbeat_period: [s] between a side's heartbeats.
        window: [s] over which heartbeats are counted.
    """

    heartbeat_period: float = 0.5
    window: float = 5.0

    def __post_init__(self) -> None:
        if not self.heartbeat_period > 0:
            raise ValueError(f"heartbeat_period: must be > 0 [s], got {self.heartbeat_period}")
        if not self.window >= self.heartbeat_period:
            raise ValueError(f"window: must be >= heartbeat_period [s], got {self.window}")

    @property
    def expected(self) -> float:
        """Heartbeats a perfect link delivers in a window."""
        return self.window / self.heartbeat_period


class LinkQuality:
    """One peer's heartbeats as this side heard them (times on this side's clock)."""

    def __init__(self, config: QualityConfig = QualityConfig()):
        self.config = config
        self._heard: Deque[float] = deque()
        self.rtt: float = math.nan  # [s] the latest round trip
        self.last_stamp: Optional[Tuple[float, float]] = None  # (peer's stamp, when heard here)

    def heard(self, now: float, stamp: float, echo: Optional[float] = None, held: float = 0.0) -> None:
        """A heartbeat arrived at ``now``.

        Args:
            now: this side's clock [s].
            stamp: the peer's clock when it sent the heartbeat [s].
            echo: the stamp of this side's heartbeat the peer last heard (this side's clock), if any.
            held: how long the peer had held ``echo`` before sending [s].
        """
        self._heard.append(now)
        self._trim(now)
        self.last_stamp = (stamp, now)
        if echo is not None and math.isfinite(echo) and math.isfinite(held):
            rtt = now - echo - held
            if rtt >= 0:
                self.rtt = rtt

    def echo(self, now: float) -> Tuple[Optional[float], float]:
        """What this side's next heartbeat tells the peer: its latest stamp heard, and how long ago."""
        if self.last_stamp is None:
            return None, 0.0
        stamp, when = self.last_stamp
        return stamp, now - when

    def quality(self, now: float) -> float:
        """Heartbeats heard in the last window over those expected, in [0, 1]."""
        self._trim(now)
        return min(1.0, len(self._heard) / self.config.expected)

    def _trim(self, now: float) -> None:
        while self._heard and self._heard[0] <= now - self.config.window:
            self._heard.popleft()
