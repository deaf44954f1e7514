"""The strategy interface: what a strategy sees of one agent, and the plan it returns.

Strategies never see ground truth. They are called on each agent's own planning period with
the time as an argument, and never sleep or read clocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Protocol, Set, Tuple

from bodyguards import core
from bodyguards.agent.knowledge import Knowledge


@dataclass(frozen=True)
class Plan:
    """Where an agent goes next.

    Attributes:
        waypoints: polyline to follow from the current position [m]; empty = stay.
        mode: what the agent is doing (one of :data:`PLAN_MODES`): a robot "explore", "return",
            "ring" (to a ring meeting), "wait", "idle" or "failed" (set by the simulator); the
            operator "move" or "wait".
        target: the plan's goal point [m] (the operator's temporary goal), if any.
        estimate: the operator's estimated remaining distance to the goal [m], if known.
    """

    waypoints: Tuple[core.Point, ...] = ()
    mode: str = "idle"
    target: Optional[core.Point] = None
    estimate: Optional[float] = None

    def __post_init__(self) -> None:
        if self.mode not in PLAN_MODES:
            raise ValueError(f"mode: expected one of {', '.join(PLAN_MODES)}, got {self.mode!r}")


# What a plan can say an agent is doing (Plan.mode).
PLAN_MODES = ("explore", "return", "ring", "wait", "idle", "failed", "move")
# The modes of a robot on its way back to the operator, or waiting for it at the meeting point.
COMING_BACK_MODES = ("return", "wait")


@dataclass(frozen=True)
class OperatorNews:
    """What a robot last heard from the operator: its plan, when, and where it was."""

    time: float
    position: core.Point
    plan: Plan


@dataclass(frozen=True)
class PeerNews:
    """What a robot last heard from another robot."""

    time: float
    position: core.Point
    plan: Plan
    appointments: Dict[str, Tuple[core.Point, float]]


@dataclass(frozen=True)
class MissionParams:
    """The mission's speeds and ranges, known to every agent (the mission briefing).

    The defaults are the mission file's (``world/mission.py`` takes them from here).

    Attributes:
        goal: the target ``p_G`` [m].
        robot_speed: [m/s] (Scout-mini, as in the paper), > 0.
        turn_rate: [rad/s], > 0.
        operator_speed: [m/s], > 0.
        sensor_range: ``r_s`` [m], > 0.
        detection_range: adversaries in sight this close are detected [m] (``sec:problem``: the
            sensor range), > 0.
        comm_range: the range of ``eq:com`` [m], > 0; ``inf`` for unlimited.
        replan_period: the operator's replanning period [s], > 0.
        robots: team size, >= 1.
        pose_error: how far [m] a robot may misplace what it maps and detects (its localisation
            error bound on the map), >= 0: the operator keeps this much farther from adversaries
            and from the space they may stand in (E18).
    """

    goal: core.Point
    robot_speed: float = 0.8
    turn_rate: float = 1.5
    operator_speed: float = 0.3
    sensor_range: float = 8.0
    detection_range: float = 8.0
    comm_range: float = 5.0
    replan_period: float = 2.0
    robots: int = 1
    pose_error: float = 0.0

    def __post_init__(self) -> None:
        try:
            gx, gy = (float(v) for v in self.goal)
        except (TypeError, ValueError):
            raise ValueError(f"goal: expected (x, y) in metres, got {self.goal!r}") from None
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ValueError(f"goal: not finite ({gx}, {gy})")
        for name in POSITIVE_MISSION_VALUES:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
                    or (math.isinf(value) and name != "comm_range"):
                unit = "inf or " if name == "comm_range" else ""
                raise ValueError(f"{name}: must be {unit}a positive number, got {value!r}")
        if isinstance(self.robots, bool) or not isinstance(self.robots, int) or self.robots < 1:
            raise ValueError(f"robots: expected a whole number >= 1, got {self.robots!r}")
        if isinstance(self.pose_error, bool) or not isinstance(self.pose_error, (int, float)) \
                or not (math.isfinite(self.pose_error) and self.pose_error >= 0):
            raise ValueError(f"pose_error: must be a finite number >= 0 [m], got {self.pose_error!r}")


# MissionParams' numbers, each > 0 (comm_range may be inf).
POSITIVE_MISSION_VALUES = ("robot_speed", "turn_rate", "operator_speed", "sensor_range", "detection_range",
                           "comm_range", "replan_period")


@dataclass
class AgentView:
    """One agent's own view: its knowledge, pose and, for robots, news of the operator.

    Attributes:
        name: "operator" or "robot_<i>".
        index: robot index, -1 for the operator.
        position: [m].
        knowledge: the agent's own map and adversaries (read only for strategies).
        params: mission parameters.
        plan: the plan it is following.
        operator_news: a robot's latest news of the operator (None before any).
        last_operator_contact: time of the robot's last exchange with the operator [s].
        shared_version: ``knowledge.version`` right after that exchange (-1: not recorded).
        shared_view: ``knowledge.risk_view()`` right after that exchange: what the operator
            holds of the robot's map (None: not recorded; strategies then take the map as it
            is when they first plan after the exchange).
        peer_plans: the latest plan heard from each other robot, with its time, by name.
        peers: the latest news of each other robot (position, plan, appointments), by name.
        contacts: the agents in contact right now.
        appointments: a robot's planned meetings: peer name -> (point [m], time [s]); the
            strategy keeps it, the simulator passes it on in exchanges.
        memory: free storage for the strategy, kept between calls. A strategy may leave
            ``memory["timings"] = {kind: [ms, ...]}``; the simulator collects and clears it.
    """

    name: str
    index: int
    position: core.Point
    knowledge: Knowledge
    params: MissionParams
    plan: Plan = Plan()
    operator_news: Optional[OperatorNews] = None
    last_operator_contact: float = 0.0
    shared_version: int = -1
    shared_view: Optional[core.GridMap] = None
    peer_plans: Dict[str, Tuple[float, Plan]] = field(default_factory=dict)
    peers: Dict[str, PeerNews] = field(default_factory=dict)
    contacts: Set[str] = field(default_factory=set)
    appointments: Dict[str, Tuple[core.Point, float]] = field(default_factory=dict)
    memory: dict = field(default_factory=dict)


class Strategy(Protocol):
    """A method: plans for robots and for the operator from their own knowledge."""

    name: str

    def plan_robot(self, t: float, robot: AgentView) -> Plan:
        """The robot's next plan at time ``t`` [s]."""
        ...

    def plan_operator(self, t: float, operator: AgentView) -> Plan:
        """The operator's next plan at time ``t`` [s]."""
        ...
