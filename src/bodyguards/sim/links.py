"""The embedded simulator's link models: what agents in contact (``eq:com``) hear of each other.

- :class:`IdealLink` (``SimConfig.link = "ideal"``): while two agents are in contact they
  exchange at once, both ways, every ``exchange_period``; robots also pass on the plans they
  heard from others (second-hand). An attempt is lost with the mission's ``packet_loss`` and
  tried again at the next step.
- :class:`PacketLink` (``"packets"``): every agent sends a one-way packet every
  ``exchange_period`` (at once to a new contact), as the ROS graph's nodes do; each agent in
  contact at sending receives it ``latency`` later unless it is lost (``packet_loss``). Packets
  are the graph's own (:mod:`bodyguards.agent.packets`), taken in by the same
  :meth:`AgentRuntime.receive <bodyguards.agent.runtime.AgentRuntime.receive>`.

Both record the same communication events (a contact after ``event_gap`` apart; ``rule``:
why a returning robot came); who an agent hears is its runtime's ``contacts``: at this step
(ideal) or within the runtime's ``contact_timeout`` (packets).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Dict, List, Protocol, Tuple, Union

from bodyguards import core
from bodyguards.agent import comm
from bodyguards.agent.contacts import ContactClock, event_kind, return_rule
from bodyguards.agent.packets import Packet
from bodyguards.agent.strategy_api import MissionParams, OperatorNews, PeerNews
from bodyguards.sim.config import Agent, Event, SimConfig
from bodyguards.sim.faults import FaultModel


class Simulation(Protocol):
    """What a link model sees of the world (``sim/engine.py``'s ``Simulation``)."""

    t: float
    truth: core.GridMap
    params: MissionParams
    faults: FaultModel
    operator: Agent
    robots: List[Agent]
    events: List[Event]


def _record_event(sim: Simulation, a: Agent, b: Agent) -> None:
    """A new contact of robot ``a`` with ``b`` (a robot, or the operator: a return event)."""
    key = (a.view.name, b.view.name)
    rule = return_rule(a.view.plan.mode, a.view.memory) if b is sim.operator else ""
    sim.events.append(Event(sim.t, event_kind(key), key, a.view.position, rule))


def _pairs(sim: Simulation, working: List[Agent]) -> List[Tuple[Agent, Agent]]:
    """Each robot with the operator, then each pair of robots (robot first)."""
    pairs = [(r, sim.operator) for r in working]
    pairs += [(a, b) for i, a in enumerate(working) for b in working[i + 1:]]
    return pairs


class IdealLink:
    """Atomic two-way exchanges while ``eq:com`` holds (the simulator's model since the start)."""

    def __init__(self, event_gap: float, exchange_period: float):
        self.exchange_period = exchange_period
        self._last_exchange: Dict[Tuple[str, str], float] = {}
        self._in_contact: Dict[Tuple[str, str], bool] = {}
        self._contacts = ContactClock(event_gap)

    def step(self, sim: Simulation, working: List[Agent]) -> None:
        """This step's exchanges among the working robots and the operator."""
        for a, b in _pairs(sim, working):
            self._exchange(sim, a, b)

    def _exchange(self, sim: Simulation, a: Agent, b: Agent) -> None:
        t = sim.t
        key = (a.view.name, b.view.name)
        contact = comm.in_contact(sim.truth, a.view.position, b.view.position, sim.params.comm_range)
        was = self._in_contact.get(key, False)
        self._in_contact[key] = contact
        if not contact:
            return
        due = not (was and t - self._last_exchange.get(key, -math.inf) < self.exchange_period)
        if due and sim.faults.exchange_lost():
            return  # nothing got through; retried at the next step while still in contact
        a.runtime.hear(b.view.name, t)
        b.runtime.hear(a.view.name, t)
        # Radios flicker at the edge of range: a contact is a new event only after a real gap.
        new_event = self._contacts.contact(key, t)
        if not due:
            return
        self._last_exchange[key] = t
        if new_event:
            _record_event(sim, a, b)
        if b is sim.operator:
            changed = b.view.knowledge.merge_from(a.view.knowledge)  # the operator learns only from robots
            a.view.knowledge.merge_from(b.view.knowledge)
            a.view.last_operator_contact = t
            # What the operator now holds, before the robot senses more: the robot's next plan
            # may come a step or more later.
            a.view.shared_version = a.view.knowledge.version
            a.view.shared_view = a.view.knowledge.risk_view()
            a.view.operator_news = OperatorNews(t, b.view.position, b.view.plan)
            if changed:
                b.runtime.plan_now(t)  # new information: replan now
            return
        a.view.knowledge.merge_from(b.view.knowledge)
        b.view.knowledge.merge_from(a.view.knowledge)
        newest = max((n for n in (a.view.operator_news, b.view.operator_news) if n is not None),
                     key=lambda n: n.time, default=None)
        a.view.operator_news = b.view.operator_news = newest
        # last_operator_contact stays each robot's own: news relayed by a peer says nothing
        # of what the operator was given of this robot's map.
        for me, other in ((a, b), (b, a)):
            me.view.peer_plans[other.view.name] = (t, other.view.plan)
            me.view.peers[other.view.name] = PeerNews(t, other.view.position, other.view.plan,
                                                       dict(other.view.appointments))
            for name, (when, plan) in other.view.peer_plans.items():
                if name != me.view.name and when > me.view.peer_plans.get(name, (-math.inf, None))[0]:
                    me.view.peer_plans[name] = (when, plan)
        if new_event:
            a.runtime.plan_now(t)  # a meeting: both plan now, from the same knowledge
            b.runtime.plan_now(t)


class PacketLink:
    """One-way packets every ``exchange_period``, each lost or delayed, as the ROS graph sends them.

    Args:
        event_gap: [s] apart before a contact is a new event.
        latency: [s] from sending to delivery.
    """

    def __init__(self, event_gap: float, latency: float):
        self.latency = latency
        self._contacts = ContactClock(event_gap)
        self._in_flight: List[Tuple[float, Agent, Packet]] = []  # (delivery time, receiver, packet)

    def step(self, sim: Simulation, working: List[Agent]) -> None:
        """This step's events, packets sent and packets delivered."""
        t = sim.t
        for a, b in _pairs(sim, working):
            if self._linked(sim, a, b) and self._contacts.contact((a.view.name, b.view.name), t):
                _record_event(sim, a, b)
        agents = [sim.operator, *working]
        for sender in agents:
            packet = sender.runtime.outgoing(t)
            if packet is None:
                continue
            if packet.grid is not None and self.latency > 0:  # the sender's map goes on changing in flight
                packet = replace(packet, grid=packet.grid.with_data(packet.grid.data.copy()))
            for receiver in agents:
                if receiver is sender or not self._linked(sim, sender, receiver) or sim.faults.exchange_lost():
                    continue
                self._in_flight.append((t + self.latency, receiver, packet))
        due = [item for item in self._in_flight if item[0] <= t + 1e-9]
        self._in_flight = [item for item in self._in_flight if item[0] > t + 1e-9]
        for _when, receiver, packet in due:
            if receiver.failed_at is None:
                receiver.runtime.receive(packet, t)

    @staticmethod
    def _linked(sim: Simulation, a: Agent, b: Agent) -> bool:
        return comm.in_contact(sim.truth, a.view.position, b.view.position, sim.params.comm_range)


def make_link(config: SimConfig) -> Union[IdealLink, PacketLink]:
    """The link model ``config.link`` names."""
    if config.link == "packets":
        return PacketLink(config.event_gap, config.latency)
    return IdealLink(config.event_gap, config.exchange_period)
