"""One agent's loop, without ROS: its knowledge, planning schedule, plan and packets.

Every agent runs in one :class:`AgentRuntime`: each simulated agent of the embedded simulator
(``sim/engine.py``, which feeds it its sensing and, through its link model, what it hears),
and each robot node and the operator node of the ROS graph (fed its own SLAM map and
detections, its pose and the packets the relay delivered). The runtime keeps the planning
schedule, calls the strategy on its :class:`AgentView` with the time as an argument, records
the modes, estimates and planning times, takes packets in and says which packet to send when.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Dict, List, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.following import remaining
from bodyguards.agent.frames import GridGeometry, Pose2D, union_geometry, warp
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.names import OPERATOR, robot_index
from bodyguards.agent.packets import (
    AdversaryIds,
    Packet,
    PacketError,
    apply_packet,
    incoming_knowledge,
    packet_of,
    reframe_knowledge,
)
from bodyguards.agent.schedule import EVENT_GAP_S, EXCHANGE_PERIOD_S, ROBOT_PLAN_PERIOD_S
from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan, Strategy

MAX_UNACKED = 16  # a robot's packets kept for the operator's ack (at 2 s apart: the last 32 s)


@dataclass(frozen=True)
class RuntimeConfig:
    """Timing of an agent's loop.

    Attributes:
        plan_period: a robot's planning period [s] (the operator replans every
            ``MissionParams.replan_period``); a robot without waypoints plans at every tick.
        packet_period: [s] between the agent's packets to whoever is in contact.
        contact_timeout: an agent heard from within this [s] is in contact (0: heard at this
            very time, the embedded simulator's ideal link, which hears every step).
        event_gap: a contact after this long [s] apart is a new meeting: both robots replan.
        waypoint_tolerance: a plan's last waypoint is done within this [m].
        sense_step: recompute the cleared cells after moving this far [m].
    """

    plan_period: float = ROBOT_PLAN_PERIOD_S
    packet_period: float = EXCHANGE_PERIOD_S
    contact_timeout: float = 3.0
    event_gap: float = EVENT_GAP_S
    waypoint_tolerance: float = 0.05
    sense_step: float = 0.05

    def __post_init__(self) -> None:
        for name in ("plan_period", "packet_period", "waypoint_tolerance", "sense_step"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        for name in ("contact_timeout", "event_gap"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: must be >= 0, got {getattr(self, name)}")


def _unknown(geometry: GridGeometry, occupied_threshold: int) -> Knowledge:
    data = np.full(geometry.shape, core.UNKNOWN, dtype=np.int8)
    grid = core.GridMap(data, geometry.resolution, geometry.origin, occupied_threshold)
    return Knowledge(grid, np.full(geometry.shape, -np.inf), np.zeros(geometry.shape, bool))


class AgentRuntime:
    """An agent's state between messages.

    Args:
        name: "robot_<i>" or "operator".
        params: mission parameters, with the goal in this agent's frame.
        strategy: the method (the same object the embedded simulator calls).
        config: loop timing.
        frame: the agent's map frame; packets in any other frame are malformed.
    """

    def __init__(self, name: str, params: MissionParams, strategy: Strategy,
                 config: Optional[RuntimeConfig] = None, frame: str = ""):
        self.name = name
        self.index = robot_index(name)
        self.params = params
        self.strategy = strategy
        self.config = config or RuntimeConfig()
        self.frame = frame
        self.view: Optional[AgentView] = None
        self._position: Optional[core.Point] = None
        self.ids = AdversaryIds()
        self.timings: Dict[str, List[float]] = {}
        self.modes: List[Tuple[float, str]] = []  # (t, mode) at each change of the plan's mode
        self.estimates: List[Tuple[float, float]] = []  # (t, the plan's estimated distance to go [m])
        self._seq = 0
        self._next_plan = -math.inf
        self._next_packet = -math.inf
        self._heard: Dict[str, float] = {}
        self._received: Dict[str, int] = {}  # the latest seq heard from each agent: our acks
        # A robot's packets the operator may still ack: seq -> (knowledge version, risk view).
        self._sent: Dict[int, Tuple[int, core.GridMap]] = {}
        self._cleared_at: Optional[core.Point] = None
        self._since_map: List[core.Point] = []  # poses since the last own map: cleared again with it

    @property
    def is_operator(self) -> bool:
        """True for the operator."""
        return self.index < 0

    @property
    def position(self) -> Optional[core.Point]:
        """The agent's position [m] in its frame (its view's, once it has one); None before any pose."""
        return self.view.position if self.view is not None else self._position

    @position.setter
    def position(self, position: core.Point) -> None:
        self._position = position
        if self.view is not None:
            self.view.position = position

    def begin(self, position: core.Point, knowledge: Knowledge) -> AgentView:
        """Starts the agent at ``position`` [m] with ``knowledge`` (the embedded simulator's
        agents start with a map of the whole world, all unknown); returns its view."""
        self._position = position
        self.view = AgentView(self.name, self.index, position, knowledge, self.params)
        return self.view

    def hear(self, name: str, t: float) -> None:
        """Agent ``name`` is in contact at time ``t`` [s] (the ideal link's exchange)."""
        self._heard[name] = t

    def plan_now(self, t: float) -> None:
        """Plans at the next :meth:`plan` call at ``t`` [s] or later (new information)."""
        self._next_plan = t

    def fail(self, t: float) -> None:
        """The robot fails at ``t`` [s]: it stops for good, plans no more, and falls silent."""
        if self.view is not None:
            self.view.plan = Plan((), "failed")
        self.modes.append((t, "failed"))
        self._next_plan = self._next_packet = math.inf

    # ---- geometry ---------------------------------------------------------------------
    def _ensure(self, geometry: GridGeometry, occupied_threshold: int = 50) -> None:
        """Makes the knowledge cover ``geometry`` and the goal (created on first use, grown on need).

        The strategies measure distances from the goal across unknown space, so the goal must be
        on the map even before any map reaches it (a SLAM map grows from the robot's start).
        """
        geometry = union_geometry(geometry, self._goal_box(geometry.resolution))
        if self.view is None:
            position = self.position if self.position is not None else tuple(geometry.corners().mean(axis=0))
            self.view = AgentView(self.name, self.index, position, _unknown(geometry, occupied_threshold),
                                  self.params)
            return
        current = GridGeometry.of(self.view.knowledge.grid)
        grown = union_geometry(current, geometry)
        if grown.same_as(current):
            return
        self.view.knowledge = reframe_knowledge(self.view.knowledge, grown)

        def follow(grid: core.GridMap) -> core.GridMap:
            data = warp(grid.data, GridGeometry.of(grid), Pose2D(), grown, core.UNKNOWN)
            return core.GridMap(data, grown.resolution, grown.origin, grid.occupied_threshold)

        # What the operator holds and the strategies' cached views follow the map: a robot that
        # took a record of the old shape for the operator's map could not plan a return with it.
        if self.view.shared_view is not None:
            self.view.shared_view = follow(self.view.shared_view)
        for key, value in list(self.view.memory.items()):
            if isinstance(value, core.GridMap):
                self.view.memory[key] = follow(value)

    def _goal_box(self, resolution: float) -> GridGeometry:
        """A cell's square centred on the goal: a map holding it holds the goal's cell."""
        gx, gy = self.params.goal
        return GridGeometry(resolution, (gx - 0.5 * resolution, gy - 0.5 * resolution), 1, 1)

    # ---- inputs -------------------------------------------------------------------------
    def set_pose(self, position: core.Point) -> None:
        """The agent's position [m] in its frame: trims the plan, and a robot clears what it sees."""
        self.position = position
        view = self.view
        if view is None:
            return
        view.position = position
        rest = remaining(view.plan.waypoints, position, self.config.waypoint_tolerance)
        if len(rest) != len(view.plan.waypoints):
            view.plan = replace(view.plan, waypoints=rest)
        if not self.is_operator:
            self._clear()

    def _clear(self, force: bool = False) -> None:
        """Marks the cells in sight within detection range of the robot's own map as cleared.

        Unknown cells block sight here, so only cells the robot's own sensor could see count.
        """
        view = self.view
        position = self.position
        if view is None or position is None or not view.knowledge.grid.contains(position):
            return
        moved = math.inf if self._cleared_at is None else math.dist(self._cleared_at, position)
        if not force and moved < self.config.sense_step:
            return
        self._cleared_at = position
        self._since_map.append(position)
        self._clear_from([position])

    def _clear_from(self, positions: List[core.Point]) -> None:
        knowledge = self.view.knowledge
        grid = knowledge.grid
        blocking = grid.data.copy()
        blocking[blocking < 0] = core.OCCUPIED
        blocking_grid = grid.with_data(blocking)
        radius = min(self.params.detection_range, self.params.sensor_range)
        seen = np.zeros(grid.shape, bool)
        for p in positions:
            if grid.contains(p):
                seen |= core.reveal(blocking_grid, p, radius)
        seen &= grid.data >= 0
        if (seen & ~knowledge.cleared).any():
            knowledge.cleared |= seen
            knowledge.version += 1

    def own_map(self, grid: core.GridMap, t: float) -> int:
        """A robot's own map (its SLAM output) at time ``t`` [s]; returns newly known cells."""
        self._ensure(GridGeometry.of(grid), grid.occupied_threshold)
        knowledge = self.view.knowledge
        geometry = GridGeometry.of(knowledge.grid)
        data = warp(grid.data, GridGeometry.of(grid), Pose2D(), geometry, core.UNKNOWN)
        new = knowledge.observe(knowledge.grid.with_data(data), data >= 0, t)
        # The map may lag the pose: what the robot passed since the last map is seen in this one.
        recent, self._since_map = self._since_map[-8:], []
        if self.position is not None:
            recent.append(self.position)
        self._clear_from(recent)
        return new

    def detections(self, adversaries: Dict[str, core.Adversary], t: float) -> None:
        """Adversaries the robot's own detector reports at time ``t`` [s], by name."""
        if self.view is None:
            return
        for name, adversary in adversaries.items():
            self.view.knowledge.learn_adversary(self.ids.key(name), adversary, t)

    def receive(self, packet: Packet, t: float) -> int:
        """A packet the relay delivered at time ``t`` [s]; returns how much the knowledge changed.

        Raises:
            PacketError: when the packet is malformed or not meant for this agent; nothing
                is changed then.
        """
        packet.validate()
        if packet.sender == self.name:
            raise PacketError(f"sender: {packet.sender!r} is this agent itself")
        if packet.receiver and packet.receiver != self.name:
            raise PacketError(f"receiver: {packet.receiver!r}, not {self.name!r}")
        if self.frame and packet.frame != self.frame:
            raise PacketError(f"frame: {packet.frame!r}, expected {self.frame!r} (the relay delivers in mine)")
        if packet.grid is not None:
            self._ensure(GridGeometry.of(packet.grid), packet.grid.occupied_threshold)
        if self.view is None:
            return 0  # no map anywhere yet: nothing to merge into
        previous = self._heard.get(packet.sender, -math.inf)
        self._heard[packet.sender] = t
        self._received[packet.sender] = max(self._received.get(packet.sender, 0), packet.seq)
        version = self.view.knowledge.version
        changed = apply_packet(self.view, packet, self.ids)
        if packet.sender == OPERATOR and not self.is_operator:
            self._note_shared(packet, version)
        if t - previous > self.config.contact_timeout:
            self._next_packet = min(self._next_packet, t)  # a new contact: answer at once
        if self.is_operator and changed:
            self._next_plan = t  # new information: replan now
        elif not self.is_operator and packet.sender != OPERATOR and t - previous > self.config.event_gap:
            self._next_plan = t  # a meeting: both plan now, from the same knowledge
        return changed

    def _note_shared(self, packet: Packet, version: int) -> None:
        """What the operator holds, by its packet and its ack of ours (``AgentView.shared_view``).

        The operator holds its own map (the packet) and what this robot's acked packet carried;
        it holds all this robot knows only if the robot learnt nothing since it sent that packet
        (``version``: the knowledge's version before the operator's packet was merged).
        """
        view = self.view
        knowledge = view.knowledge
        geometry = GridGeometry.of(knowledge.grid)
        held = incoming_knowledge(packet, geometry, self.ids).risk_view().data >= 0
        acked = packet.acks.get(self.name)
        sent = self._sent.get(acked) if acked is not None else None
        if acked is not None:
            self._sent = {seq: v for seq, v in self._sent.items() if seq > acked}
        if sent is not None:
            sent_view = sent[1]
            held |= warp(sent_view.data, GridGeometry.of(sent_view), Pose2D(), geometry, core.UNKNOWN) >= 0
        current = knowledge.risk_view()
        view.shared_view = current.with_data(np.where(held, current.data, core.UNKNOWN).astype(current.data.dtype))
        view.shared_version = knowledge.version if sent is not None and sent[0] == version else -1

    def navigation_reached(self, goal: core.Point) -> None:
        """The navigation stack reports ``goal``, a waypoint of the plan, reached: the plan goes on after it.

        A base stops within its own goal tolerance, or short of a goal next to a wall; without
        this a waypoint it cannot get any closer to would be sent again and again.
        """
        view = self.view
        if view is None:
            return
        waypoints = view.plan.waypoints
        for k, point in enumerate(waypoints):
            if math.dist(point, goal) < 1e-6:
                view.plan = replace(view.plan, waypoints=waypoints[k + 1:])
                return

    def navigation_failed(self) -> None:
        """The navigation stack gave up on the current plan: plan again at the next tick."""
        if self.view is not None:
            self.view.plan = replace(self.view.plan, waypoints=())
            self._next_plan = -math.inf

    # ---- outputs ------------------------------------------------------------------------
    def contacts(self, t: float) -> set:
        """Agents heard from within ``contact_timeout`` of ``t``."""
        return {name for name, when in self._heard.items() if t - when <= self.config.contact_timeout}

    def plan(self, t: float) -> Optional[Plan]:
        """Runs the strategy if due at time ``t`` [s]; returns the plan if it changed."""
        view = self.view
        if view is None or self.position is None or not view.knowledge.grid.contains(self.position):
            return None
        due = t >= self._next_plan or (not self.is_operator and not view.plan.waypoints)
        if not due:
            return None
        view.position = self.position
        view.contacts = self.contacts(t)
        t0 = time.perf_counter()
        planner = self.strategy.plan_operator if self.is_operator else self.strategy.plan_robot
        plan = planner(t, view)
        kind = "operator" if self.is_operator else "robot_cycle"
        self.timings.setdefault(kind, []).append((time.perf_counter() - t0) * 1e3)
        for name, samples in view.memory.pop("timings", {}).items():
            self.timings.setdefault(name, []).extend(samples)
        self._next_plan = t + (self.params.replan_period if self.is_operator else self.config.plan_period)
        changed = plan != view.plan
        view.plan = plan
        if self.is_operator and plan.estimate is not None:
            self.estimates.append((t, plan.estimate))
        if not self.modes or self.modes[-1][1] != plan.mode:
            self.modes.append((t, plan.mode))
        return plan if changed else None

    def outgoing(self, t: float) -> Optional[Packet]:
        """The packet to send at time ``t`` [s], if one is due."""
        if t < self._next_packet or self.position is None:
            return None
        self._next_packet = t + self.config.packet_period
        self._seq += 1
        acks = dict(self._received)
        if self.view is None:
            news = OperatorNews(t, self.position, Plan((), "wait")) if self.is_operator else None
            return Packet(self.name, "", self._seq, t, self.frame, self.position, operator_news=news, acks=acks)
        self.view.position = self.position
        if not self.is_operator:
            self._sent[self._seq] = (self.view.knowledge.version, self.view.knowledge.risk_view())
            while len(self._sent) > MAX_UNACKED:
                del self._sent[min(self._sent)]
        return replace(packet_of(self.view, t, self._seq, self.frame, self.ids), acks=acks)
