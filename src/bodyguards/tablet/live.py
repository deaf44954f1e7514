"""The embedded simulator behind the tablet: paced steps, the operator's pause, and what it publishes.

:class:`SimTablet` is called after every simulator step (from the simulator's own thread). It
takes the operator's side of the simulation only: the operator's knowledge, pose and plan, the
robots as far as the operator heard them, and the events; it publishes those to the
:class:`~bodyguards.tablet.server.Hub`, applies the page's pause to the operator, and sleeps so
that the mission runs at ``pace`` times real time.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

from bodyguards.strategy.operator import OperatorParams
from bodyguards.tablet.protocol import Controls
from bodyguards.tablet.server import Hub
from bodyguards.tablet.snapshot import EventLog, OperatorPicture, RobotReports, map_layers, state_message


@dataclass
class Pacer:
    """Holds a loop to ``pace`` times real time: simulated ``t`` is reached no sooner than ``t / pace`` wall seconds.

    Args:
        pace: real-time multiple (> 0; ``inf``: as fast as it can).
        clock: monotonic wall clock [s].
        sleep: waits for a number of seconds.
    """

    pace: float = 1.0
    clock: Callable[[], float] = time.monotonic
    sleep: Callable[[float], None] = time.sleep
    _start: Optional[float] = field(default=None, init=False)

    def __post_init__(self) -> None:
        if not self.pace > 0:
            raise ValueError(f"pace: must be > 0 (inf: as fast as it can), got {self.pace}")

    def wait_until(self, t: float) -> float:
        """Sleeps until simulated time ``t`` [s] is due; returns how long it slept [s]."""
        now = self.clock()
        if self._start is None:
            self._start = now
        if math.isinf(self.pace):
            return 0.0
        delay = self._start + t / self.pace - now
        if delay > 0:
            self.sleep(delay)
            return delay
        return 0.0


class SimTablet:
    """Publishes a :class:`~bodyguards.sim.engine.Simulation`'s operator side after each step.

    Args:
        hub: where to publish.
        controls: the page's commands (pause, resume, acknowledge).
        pacer: real-time pacing.
        params: the operator strategy's parameters (for the safe map it plans on).
    """

    def __init__(self, hub: Hub, controls: Controls, pacer: Pacer, params: Optional[OperatorParams] = None):
        self.hub, self.controls, self.pacer = hub, controls, pacer
        self.params = params or OperatorParams()
        self.robots = RobotReports()
        self.log = EventLog()
        self._version = -1
        self._events_seen = 0
        self._failed: set = set()
        self._adversaries: set = set()
        self._paused = False

    def after_step(self, sim) -> None:
        """Reads the step's outcome, publishes it, applies pause, then paces."""
        self._apply_controls(sim)
        self._note(sim)
        knowledge = sim.operator.view.knowledge
        if knowledge.version != self._version:
            self._version = knowledge.version
            self.hub.publish_map(map_layers(knowledge, self.params), knowledge.version)
        self.hub.publish_state(self.state(sim))
        if sim.status is None:
            self.pacer.wait_until(sim.t)

    def state(self, sim) -> dict:
        """The state message for the simulation as it is."""
        view = sim.operator.view
        # The engine keeps a plan's estimate only in sim.estimates (walking rebuilds the plan without it).
        estimate = sim.estimates[-1][1] if sim.estimates else None
        plan = dataclasses.replace(view.plan, estimate=estimate)
        picture = OperatorPicture(sim.t, sim.status or "running", sim.operator_held, view.position, plan,
                                  sim.params.goal, view.knowledge.adversary_list(), view.knowledge.version)
        return state_message(picture, self.robots, self.log, {"pace": _json_pace(self.pacer.pace),
                                                              "method": sim.strategy.name})

    def _apply_controls(self, sim) -> None:
        paused = self.controls.paused
        if paused != self._paused:
            self._paused = paused
            self.log.add(sim.t, "pause" if paused else "resume",
                         "operator paused from the tablet" if paused else "operator resumed from the tablet")
        sim.operator_held = paused
        for alert in self.controls.take_acks():
            self.log.acknowledge(alert)

    def _note(self, sim) -> None:
        """The robots heard, and new log entries: events, failures, newly known adversaries."""
        view = sim.operator.view
        heard = {r.view.name: (r.view.position, r.view.plan) for r in sim.robots if r.view.name in view.contacts}
        self.robots.update(sim.t, heard, [r.view.name for r in sim.robots])
        for event in sim.events[self._events_seen:]:
            robot, other = event.agents
            if event.kind == "return":
                text = f"{robot} back with the operator ({event.rule or 'contact'})"
            else:
                text = f"{robot} met {other}"
            self.log.add(event.time, event.kind, text, position=event.position)
        self._events_seen = len(sim.events)
        for r in sim.robots:
            if r.failed_at is not None and r.view.name not in self._failed:
                self._failed.add(r.view.name)
                self.log.add(r.failed_at, "failure", f"{r.view.name} failed (simulated fault)", alert=True,
                             position=r.view.position)
        for key, adversary in sorted(view.knowledge.adversaries.items()):
            if key not in self._adversaries:
                self._adversaries.add(key)
                x, y = adversary.position
                self.log.add(sim.t, "adversary", f"new adversary at ({x:.1f}, {y:.1f}) m, "
                             f"risk range {adversary.risk_range:g} m", alert=True, position=adversary.position)


def _json_pace(pace: float) -> Optional[float]:
    return None if math.isinf(pace) else pace


class TabletSession:
    """``bodyguards run --serve``: the server, the hub and the simulator bridge for one mission.

    Args:
        sim: the simulation to serve.
        host: address to listen on.
        port: port (0: any free one).
        pace: real-time multiple.
        key: the shared key (None: none; then only a loopback ``host`` is allowed).
        config: server settings (default ``ServerConfig()``).

    Raises:
        ValueError: a non-loopback host without a key, or a bad pace.
    """

    def __init__(self, sim, host: str, port: int, pace: float = 1.0, key: Optional[str] = None, config=None):
        from bodyguards.tablet.access import Access
        from bodyguards.tablet.server import TabletServer

        self.access = Access(host, key)
        self.hub = Hub(sim.operator.view.knowledge.grid)
        self.controls = Controls()
        self.bridge = SimTablet(self.hub, self.controls, Pacer(pace),
                                getattr(sim.strategy, "operator_params", None))
        self.server = TabletServer(self.hub, self.controls, self.access, port, config)

    def start(self) -> str:
        """Starts serving; returns the URL (raises ``OSError`` if the address cannot be bound)."""
        return self.server.start()

    def after_step(self, sim) -> None:
        """Publishes the step, applies the page's commands, paces."""
        self.bridge.after_step(sim)

    def close(self) -> None:
        """Stops the server."""
        self.server.stop()
