"""Information packets between agents, without ROS: what one agent hands another when ``eq:com`` holds.

A packet carries the sender's map (with the cells it has cleared of adversaries), the
adversaries it knows, its latest news of the operator, and its own plan and position. The
comm relay moves it into the receiver's frame; the receiver merges it exactly as the embedded
simulator's exchange does (``Knowledge.merge_from``: known beats unknown, newer wins).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Dict, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.frames import GridGeometry, Pose2D, bounding_geometry, transform_points, warp
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.names import OPERATOR, is_agent
from bodyguards.agent.strategy_api import AgentView, OperatorNews, PeerNews, Plan

_SIM_ADVERSARY = re.compile(r"^adv_([0-9]+)$")
_FREE_KEYS = 1 << 20  # keys of adversaries with names not of the form adv_<k>


class PacketError(ValueError):
    """A malformed packet; the message says what is wrong with it.

    ``reason`` is its category for the diagnostics (``bodyguards.graph.limits.REASONS``).
    """

    def __init__(self, message: str, reason: str = "other"):
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class Packet:
    """One agent's information, in one frame.

    Attributes:
        sender: "robot_<i>" or "operator".
        receiver: the intended receiver, "" for anyone in contact.
        seq: the sender's packet counter.
        stamp: when it was sent [s].
        frame: frame of the map and of every point.
        position: the sender's position at ``stamp`` [m].
        grid: the sender's map (None when it knows none yet).
        cleared: cells of ``grid`` seen within detection range (``Knowledge.cleared``).
        adversaries: known adversaries by name.
        operator_news: the sender's latest news of the operator (the operator's own plan
            when the sender is the operator); None if it has none.
        plan: the sender's own plan.
        appointments: the sender's planned ring meetings: peer name -> (point [m], time [s]).
        acks: the ``seq`` of the latest packet the sender has received from each agent: it
            tells a robot what of its own the operator holds (``AgentView.shared_view``).
    """

    sender: str
    receiver: str
    seq: int
    stamp: float
    frame: str
    position: core.Point
    grid: Optional[core.GridMap] = None
    cleared: Optional[np.ndarray] = None
    adversaries: Dict[str, core.Adversary] = field(default_factory=dict)
    operator_news: Optional[OperatorNews] = None
    plan: Plan = field(default_factory=Plan)
    appointments: Dict[str, Tuple[core.Point, float]] = field(default_factory=dict)
    acks: Dict[str, int] = field(default_factory=dict)

    def validate(self) -> None:
        """Raises :class:`PacketError` when a field is out of its domain."""
        if not is_agent(self.sender):
            raise PacketError(f"sender: expected 'operator' or 'robot_<i>', got {self.sender!r}")
        if self.receiver and not is_agent(self.receiver):
            raise PacketError(f"receiver: expected '', 'operator' or 'robot_<i>', got {self.receiver!r}")
        if not math.isfinite(self.stamp):
            raise PacketError(f"stamp: not finite ({self.stamp})", reason="nan")
        _check_point("position", self.position)
        if (self.grid is None) != (self.cleared is None):
            raise PacketError("map: the grid and its cleared mask come together")
        if self.cleared is not None and self.cleared.shape != self.grid.shape:
            raise PacketError(f"map: cleared mask {self.cleared.shape} differs from the grid {self.grid.shape}")
        for name, adversary in self.adversaries.items():
            _check_point(f"adversaries[{name}].position", adversary.position)
            if not math.isfinite(adversary.risk_range):
                raise PacketError(f"adversaries[{name}].risk_range: not finite ({adversary.risk_range})", reason="nan")
            if adversary.risk_range <= 0:
                raise PacketError(f"adversaries[{name}].risk_range: must be > 0 [m], got {adversary.risk_range}")
        _check_plan("plan", self.plan)
        for peer, (point, when) in self.appointments.items():
            if not is_agent(peer) or peer == OPERATOR:
                raise PacketError(f"appointments: expected a peer 'robot_<i>', got {peer!r}")
            _check_point(f"appointments[{peer}].point", point)
            if not math.isfinite(when):
                raise PacketError(f"appointments[{peer}].stamp: not finite ({when})", reason="nan")
        for agent, seq in self.acks.items():
            if not is_agent(agent):
                raise PacketError(f"acked: expected 'operator' or 'robot_<i>', got {agent!r}")
            if isinstance(seq, bool) or not isinstance(seq, int) or seq < 0:
                raise PacketError(f"acked_seq[{agent}]: expected a packet counter >= 0, got {seq!r}")
        news = self.operator_news
        if news is not None:
            if not math.isfinite(news.time):
                raise PacketError(f"operator_stamp: not finite ({news.time})", reason="nan")
            _check_point("operator_plan.position", news.position)
            _check_plan("operator_plan", news.plan)


def _check_point(name: str, point: core.Point) -> None:
    if len(point) != 2:
        raise PacketError(f"{name}: expected a finite (x, y) [m], got {point!r}", reason="size")
    if not all(math.isfinite(v) for v in point):
        raise PacketError(f"{name}: expected a finite (x, y) [m], got {point!r}", reason="nan")


def _check_plan(name: str, plan: Plan) -> None:
    for k, point in enumerate(plan.waypoints):
        _check_point(f"{name}.path[{k}]", point)
    if plan.target is not None:
        _check_point(f"{name}.target", plan.target)


# ---- adversary names ---------------------------------------------------------------------
class AdversaryIds:
    """Maps adversary names on the wire (``adv_3``, or a detector's own ids) to ``Knowledge`` keys."""

    def __init__(self) -> None:
        self._keys: Dict[str, int] = {}
        self._names: Dict[int, str] = {}

    def key(self, name: str) -> int:
        """The key of ``name``, made on first sight."""
        if name not in self._keys:
            match = _SIM_ADVERSARY.match(name)
            key = int(match.group(1)) if match and int(match.group(1)) < _FREE_KEYS else _FREE_KEYS + len(self._keys)
            self._keys[name] = key
            self._names[key] = name
        return self._keys[name]

    def name(self, key: int) -> str:
        """The name of ``key`` (``adv_<key>`` for keys never named otherwise)."""
        return self._names.get(key, f"adv_{key}")


# ---- making, moving and applying packets ---------------------------------------------------
def packet_of(view: AgentView, t: float, seq: int, frame: str, ids: AdversaryIds, receiver: str = "",
              has_map: bool = True) -> Packet:
    """What the agent of ``view`` sends at time ``t`` [s].

    The operator sends its own plan as its news; a robot sends the latest news it has.
    """
    knowledge = view.knowledge
    news = view.operator_news
    if view.index < 0:
        news = OperatorNews(t, view.position, view.plan)
    return Packet(
        sender=view.name, receiver=receiver, seq=seq, stamp=t, frame=frame, position=view.position,
        grid=knowledge.grid if has_map else None, cleared=knowledge.cleared.copy() if has_map else None,
        adversaries={ids.name(k): a for k, a in knowledge.adversaries.items()},
        operator_news=news, plan=view.plan, appointments=dict(view.appointments),
    )


def _move_plan(plan: Plan, pose: Pose2D) -> Plan:
    target = pose.apply(plan.target) if plan.target is not None else None
    return Plan(transform_points(plan.waypoints, pose), plan.mode, target, plan.estimate)


def transform_packet(packet: Packet, dst_from_src: Pose2D, frame: str,
                     target: Optional[GridGeometry] = None) -> Packet:
    """The packet in another frame: map warped (into ``target`` if given), every point moved.

    Args:
        packet: in its sender's frame.
        dst_from_src: the packet's frame in the destination frame.
        frame: the destination frame's name.
        target: the receiver's map geometry; None: a box holding the whole map.
    """
    grid, cleared = packet.grid, packet.cleared
    if grid is not None:
        source = GridGeometry.of(grid)
        geometry = target if target is not None else bounding_geometry(source, dst_from_src)
        data = warp(grid.data, source, dst_from_src, geometry, core.UNKNOWN)
        cleared = warp(cleared, source, dst_from_src, geometry, False)
        grid = core.GridMap(data, geometry.resolution, geometry.origin, grid.occupied_threshold)
    news = packet.operator_news
    if news is not None:
        news = OperatorNews(news.time, dst_from_src.apply(news.position), _move_plan(news.plan, dst_from_src))
    adversaries = {name: core.Adversary(dst_from_src.apply(a.position), a.risk_range)
                   for name, a in packet.adversaries.items()}
    appointments = {peer: (dst_from_src.apply(point), when) for peer, (point, when) in packet.appointments.items()}
    return replace(packet, frame=frame, position=dst_from_src.apply(packet.position), grid=grid, cleared=cleared,
                   adversaries=adversaries, operator_news=news, plan=_move_plan(packet.plan, dst_from_src),
                   appointments=appointments)


def reframe_knowledge(knowledge: Knowledge, geometry: GridGeometry) -> Knowledge:
    """The same knowledge on other cells of the same frame (nearest cell; new cells unknown)."""
    source = GridGeometry.of(knowledge.grid)
    same = Pose2D()
    data = warp(knowledge.grid.data, source, same, geometry, core.UNKNOWN)
    grid = core.GridMap(data, geometry.resolution, geometry.origin, knowledge.grid.occupied_threshold)
    return Knowledge(grid, warp(knowledge.stamp, source, same, geometry, -np.inf),
                     warp(knowledge.cleared, source, same, geometry, False), dict(knowledge.adversaries),
                     knowledge.version + 1, dict(knowledge.detected))


def incoming_knowledge(packet: Packet, geometry: GridGeometry, ids: AdversaryIds) -> Knowledge:
    """The packet as :class:`Knowledge` on ``geometry``: its cells observed at the packet's stamp."""
    if packet.grid is None:
        data = np.full(geometry.shape, core.UNKNOWN, dtype=np.int8)
        cleared = np.zeros(geometry.shape, dtype=bool)
        threshold = 50
    else:
        source = GridGeometry.of(packet.grid)
        data = warp(packet.grid.data, source, Pose2D(), geometry, core.UNKNOWN)
        cleared = warp(packet.cleared, source, Pose2D(), geometry, False)
        threshold = packet.grid.occupied_threshold
    stamp = np.where(data >= 0, packet.stamp, -np.inf)
    grid = core.GridMap(data, geometry.resolution, geometry.origin, threshold)
    knowledge = Knowledge(grid, stamp, cleared)
    for name, adversary in packet.adversaries.items():
        knowledge.adversaries[ids.key(name)] = adversary
    return knowledge


def _newest(a: Optional[OperatorNews], b: Optional[OperatorNews]) -> Optional[OperatorNews]:
    if a is None or (b is not None and b.time > a.time):
        return b
    return a


def apply_packet(view: AgentView, packet: Packet, ids: AdversaryIds) -> int:
    """Merges a packet (in the receiver's frame) into the receiver's view, as the simulator's exchange does.

    The operator takes the map and adversaries. A robot also takes the operator's news: from
    the operator itself (its plan and position at the packet's stamp) or the newer of its own
    and another robot's; and it records the other robot's plan and position.

    Returns:
        the number of cells and adversaries that changed in the receiver's knowledge.
    """
    incoming = incoming_knowledge(packet, GridGeometry.of(view.knowledge.grid), ids)
    changed = view.knowledge.merge_from(incoming)
    if view.index < 0:
        return changed
    news = packet.operator_news
    if news is not None:
        view.operator_news = _newest(view.operator_news, news)
    if packet.sender == OPERATOR:  # only the robot's own exchanges with the operator count
        view.last_operator_contact = max(view.last_operator_contact, packet.stamp)
    if packet.sender != OPERATOR:
        view.peer_plans[packet.sender] = (packet.stamp, packet.plan)
        view.peers[packet.sender] = PeerNews(packet.stamp, packet.position, packet.plan, dict(packet.appointments))
    return changed
