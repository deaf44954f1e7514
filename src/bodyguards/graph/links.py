"""The comm relay's decisions, without ROS: whether ``eq:com`` holds between two agents now.

In simulation the condition is the embedded simulator's (range and line of sight on the
ground-truth map, :func:`bodyguards.sim.comm.in_contact`); on hardware it is a measured link
quality against the threshold ``c`` of ``eq:com``. Contacts after a gap are communication
events, as in the simulator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional, Tuple

from bodyguards import core
from bodyguards.graph.packets import OPERATOR
from bodyguards.sim import comm


@dataclass(frozen=True)
class Link:
    """The state of one link now.

    Attributes:
        a: one agent.
        b: the other.
        connected: ``eq:com`` holds.
        reason: why not ("" when connected).
        distance: [m] between them (NaN if unknown).
        line_of_sight: no obstacle between them on the ground truth (simulation only).
        quality: the link-quality reading (hardware only; NaN otherwise).
    """

    a: str
    b: str
    connected: bool
    reason: str = ""
    distance: float = math.nan
    line_of_sight: bool = False
    quality: float = math.nan


def pair(a: str, b: str) -> Tuple[str, str]:
    """The unordered pair as a sorted tuple."""
    return (a, b) if a <= b else (b, a)


class SimulatedLinks:
    """``eq:com`` on the ground truth: within ``comm_range`` and in line of sight.

    Args:
        truth: the ground-truth map, in the frame of the positions.
        comm_range: [m]; ``inf``: everywhere.
    """

    def __init__(self, truth: core.GridMap, comm_range: float):
        self.truth = truth
        self.comm_range = comm_range

    def link(self, a: str, b: str, pa: Optional[core.Point], pb: Optional[core.Point]) -> Link:
        """The link between ``a`` at ``pa`` and ``b`` at ``pb`` [m] (None: pose unknown)."""
        if pa is None or pb is None:
            missing = a if pa is None else b
            return Link(a, b, False, f"no pose of {missing}")
        distance = math.dist(pa, pb)
        if not (self.truth.contains(pa) and self.truth.contains(pb)):
            return Link(a, b, False, "off the ground-truth map", distance)
        connected = comm.in_contact(self.truth, pa, pb, self.comm_range)
        sight = core.segment_passable(self.truth, pa, pb, core.Traversal.UNKNOWN_FREE)
        if connected:
            return Link(a, b, True, "", distance, sight)
        reason = (f"out of range ({distance:.2f} m > {self.comm_range:g} m)" if distance > self.comm_range
                  else "no line of sight")
        return Link(a, b, False, reason, distance, sight)


class MeasuredLinks:
    """``eq:com`` on hardware: the latest link-quality reading of a pair against a threshold.

    Args:
        threshold: the minimum quality ``c`` (units of the radio's reading, e.g. dBm or %).
        max_age: readings older than this [s] do not count (the link is down).
    """

    def __init__(self, threshold: float, max_age: float):
        self.threshold = threshold
        self.max_age = max_age
        self._readings: Dict[Tuple[str, str], Tuple[float, float]] = {}

    def record(self, a: str, b: str, quality: float, t: float) -> None:
        """A reading of the ``a``-``b`` link at time ``t`` [s] (links are symmetric)."""
        self._readings[pair(a, b)] = (quality, t)

    def link(self, a: str, b: str, t: float, distance: float = math.nan) -> Link:
        """The link between ``a`` and ``b`` at time ``t`` [s]."""
        reading = self._readings.get(pair(a, b))
        if reading is None:
            return Link(a, b, False, "no link-quality reading", distance)
        quality, when = reading
        if t - when > self.max_age:
            return Link(a, b, False, f"link-quality reading {t - when:.1f} s old", distance, quality=quality)
        if not quality > self.threshold:
            return Link(a, b, False, f"quality {quality:g} <= threshold {self.threshold:g}", distance,
                        quality=quality)
        return Link(a, b, True, "", distance, quality=quality)


@dataclass(frozen=True)
class ContactEvent:
    """A communication event: "return" (with the operator) or "meeting" (two robots)."""

    time: float
    kind: str
    agents: Tuple[str, str]


class ContactTracker:
    """Turns link states into communication events: a contact after ``gap`` [s] apart is a new one.

    Radios flicker at the edge of range, so the embedded simulator counts a contact as a new
    event only after a real gap; this does the same.
    """

    def __init__(self, gap: float = 10.0):
        self.gap = gap
        self._last: Dict[Tuple[str, str], float] = {}

    def update(self, link: Link, t: float) -> Optional[ContactEvent]:
        """Records ``link`` at time ``t`` [s]; returns the event it starts, if any."""
        if not link.connected:
            return None
        key = pair(link.a, link.b)
        new = t - self._last.get(key, -math.inf) > self.gap
        self._last[key] = t
        if not new:
            return None
        kind = "return" if OPERATOR in key else "meeting"
        return ContactEvent(t, kind, key)
