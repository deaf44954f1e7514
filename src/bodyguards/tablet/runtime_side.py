"""The operator's runtime (``agent/runtime.py``) behind the page: what ``operator_node`` serves.

ROS-free: the node hands it each delivered packet (:meth:`RuntimeTablet.heard`) and, on each
tick, the runtime's view (:meth:`RuntimeTablet.publish`); it reads the page's pause from
:attr:`RuntimeTablet.paused`. Robots are shown as their packets last reported them (position
and plan, in the operator's frame: the relay delivers in it).
"""

from __future__ import annotations

from typing import Iterable, Optional, Sequence

from bodyguards.agent.strategy_api import AgentView
from bodyguards.strategy.operator import OperatorParams
from bodyguards.tablet.access import Access
from bodyguards.tablet.protocol import Controls
from bodyguards.tablet.server import Hub, ServerConfig, TabletServer
from bodyguards.tablet.snapshot import EventLog, OperatorPicture, RobotReports, map_layers, state_message


class RuntimeTablet:
    """Serves the page over one operator runtime.

    Args:
        host: address to listen on.
        port: port (0: any free one).
        robots: the team's robot names.
        params: the operator strategy's parameters (for its safe map).
        key: the shared key (None: none; then only a loopback ``host`` is allowed).
        event_gap: a robot heard again after this much silence is a new contact (a return) [s].
        config: server settings.

    Raises:
        ValueError: a non-loopback host without a key.
    """

    def __init__(self, host: str, port: int, robots: Sequence[str], params: Optional[OperatorParams] = None,
                 key: Optional[str] = None, event_gap: float = 3.0, config: Optional[ServerConfig] = None):
        self.hub, self.controls = Hub(), Controls()
        self.server = TabletServer(self.hub, self.controls, Access(host, key), port, config)
        self.names = list(robots)
        self.params = params or OperatorParams()
        self.event_gap = event_gap
        self.robots = RobotReports()
        self.log = EventLog()
        self._version = -1
        self._adversaries: set = set()
        self._paused = False

    def start(self) -> str:
        """Starts serving; returns the URL (``OSError`` if the address cannot be bound)."""
        return self.server.start()

    @property
    def paused(self) -> bool:
        """Whether the page paused the operator's own motion."""
        return self.controls.paused

    def heard(self, t: float, packet) -> None:
        """A packet delivered to the operator at ``t`` [s] (a ``agent.packets.Packet``)."""
        if packet.sender not in self.names:
            return
        before = self.robots.reports.get(packet.sender)
        if before is None or t - before.heard_at > self.event_gap:
            self.log.add(t, "return", f"{packet.sender} in contact with the operator", position=packet.position)
        self.robots.update(t, {packet.sender: (packet.position, packet.plan)}, [packet.sender])

    def publish(self, t: float, view: AgentView, contacts: Iterable[str], status: str = "running") -> None:
        """The runtime's view at ``t`` [s]; ``contacts``: the agents heard within the contact timeout."""
        for entry in self.controls.take_acks():
            self.log.acknowledge(entry)
        paused = self.controls.paused
        if paused != self._paused:
            self._paused = paused
            self.log.add(t, "pause" if paused else "resume",
                         "operator paused from the tablet" if paused else "operator resumed from the tablet")
        knowledge = view.knowledge
        for key, adversary in sorted(knowledge.adversaries.items()):
            if key not in self._adversaries:
                self._adversaries.add(key)
                x, y = adversary.position
                self.log.add(t, "adversary", f"new adversary at ({x:.1f}, {y:.1f}) m, risk range "
                             f"{adversary.risk_range:g} m", alert=True, position=adversary.position)
        if knowledge.version != self._version:
            self._version = knowledge.version
            self.hub.publish_map(map_layers(knowledge, self.params), knowledge.version, knowledge.grid)
        linked = set(contacts)
        for name, report in self.robots.reports.items():
            report.linked = name in linked
        picture = OperatorPicture(t, status, paused, view.position, view.plan, view.params.goal,
                                  knowledge.adversary_list(), knowledge.version)
        self.hub.publish_state(state_message(picture, self.robots, self.log, {"method": "ros graph"}))

    def close(self) -> None:
        """Stops the server."""
        self.server.stop()
