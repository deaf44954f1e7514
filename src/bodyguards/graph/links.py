"""The comm relay's decisions, without ROS: whether ``eq:com`` holds between two agents now.

In simulation the condition is the embedded simulator's (range and line of sight on the
ground-truth map, :func:`bodyguards.agent.comm.in_contact`); on hardware it is a measured link
quality against the threshold ``c`` of ``eq:com``. Contacts after a gap are communication
events, as in the simulator. :class:`RelayFaults` are the faults the relay injects, the
embedded simulator's: a failed robot's radio is dead, and each delivery attempt is lost with
the packet-loss probability (drawn by the simulator's own :class:`FaultModel`) and retried
while the link holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Generic, List, Mapping, Optional, Tuple, TypeVar

from bodyguards import core
from bodyguards.agent import comm
from bodyguards.agent.contacts import ContactClock, event_kind
from bodyguards.agent.schedule import EVENT_GAP_S
from bodyguards.sim.faults import FaultModel
from bodyguards.world.faults import FaultSpec

LOST = "lost"  # the reason a delivery the packet loss dropped starts with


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
    """Turns link states into communication events (:class:`~bodyguards.agent.contacts.ContactClock`'s rule)."""

    def __init__(self, gap: float = EVENT_GAP_S):
        self.clock = ContactClock(gap)

    def update(self, link: Link, t: float) -> Optional[ContactEvent]:
        """Records ``link`` at time ``t`` [s]; returns the event it starts, if any."""
        if not link.connected:
            return None
        key = pair(link.a, link.b)
        if not self.clock.contact(key, t):
            return None
        return ContactEvent(t, event_kind(key), key)


P = TypeVar("P")


class RelayFaults(Generic[P]):
    """Failed robots and lost deliveries: the faults the comm relay injects.

    A failed robot's links are down for good. Each delivery attempt on a link that holds is
    lost with ``packet_loss``; a lost packet is kept and attempted again (:meth:`retries`) while
    the link holds, until it is delivered or a newer packet of the same sender replaces it.

    Args:
        packet_loss: probability in [0, 1] that one delivery attempt is lost.
        seed: seeds the draws (the simulator's packet-loss stream of that seed).
    """

    def __init__(self, packet_loss: float = 0.0, seed: int = 0):
        self.model = FaultModel(FaultSpec(packet_loss=packet_loss), seed)
        self.failed: Dict[str, float] = {}
        self._pending: Dict[Tuple[str, str], P] = {}

    @property
    def packet_loss(self) -> float:
        """The probability that one delivery attempt is lost."""
        return self.model.spec.packet_loss

    def set_failed(self, robots: Mapping[str, float]) -> None:
        """The robots that have failed so far, and when [s]; their pending packets are dropped."""
        self.failed = dict(robots)
        for key in [k for k in self._pending if k[0] in self.failed or k[1] in self.failed]:
            del self._pending[key]

    def silenced(self, link: Link) -> Link:
        """``link`` as the radios see it: down if either end has failed."""
        for name in (link.a, link.b):
            if name in self.failed:
                return Link(link.a, link.b, False, f"{name} has failed at {self.failed[name]:g} s", link.distance,
                            link.line_of_sight, link.quality)
        return link

    def attempt(self, sender: str, receiver: str, packet: P) -> str:
        """One delivery attempt of ``packet`` on a link that holds: "" if it gets through.

        A lost packet is kept for :meth:`retries` (replacing any older one of the same pair).
        """
        key = (sender, receiver)
        if self.model.exchange_lost():
            self._pending[key] = packet
            return f"{LOST} (packet loss {self.packet_loss:g}; retried while in range)"
        self._pending.pop(key, None)
        return ""

    def forget(self, sender: str, receiver: str) -> None:
        """The lost packet of ``sender`` for ``receiver`` is not retried: a newer one is on its
        way, or the link is down (a lost packet is retried only while in range)."""
        self._pending.pop((sender, receiver), None)

    def retries(self) -> List[Tuple[str, str, P]]:
        """The lost packets to attempt again, as ``(sender, receiver, packet)``."""
        return [(s, r, packet) for (s, r), packet in self._pending.items()]
