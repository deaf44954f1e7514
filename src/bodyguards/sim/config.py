"""The simulator's settings and records: SimConfig, how a mission ends, each agent and event it keeps."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, List, Optional, Tuple

from bodyguards import core
from bodyguards.agent.schedule import EVENT_GAP_S, EXCHANGE_PERIOD_S, ROBOT_PLAN_PERIOD_S
from bodyguards.agent.strategy_api import AgentView

if TYPE_CHECKING:
    from bodyguards.agent.runtime import AgentRuntime

GOAL_TOLERANCE = 0.5  # [m] the operator has reached p_G within this distance


@dataclass
class Agent:
    """A simulated robot or the operator: its runtime (knowledge, plan, planning schedule) and its body."""

    runtime: AgentRuntime
    speed: float
    heading: float = 0.0
    turn_rate: float = math.inf
    trajectory: List[Tuple[float, float, float]] = field(default_factory=list)
    distance: float = 0.0
    sensed_at: Optional[core.Point] = None
    failed_at: Optional[float] = None  # when the robot failed [s]; None while it works

    @property
    def view(self) -> AgentView:
        """What the agent knows and plans (its runtime's view)."""
        return self.runtime.view

    @property
    def modes(self) -> List[Tuple[float, str]]:
        """(t, mode) at each change of its plan's mode."""
        return self.runtime.modes


@dataclass(frozen=True)
class Event:
    """A communication event: who, where, when; kind "meeting" (robots) or "return" (operator).

    ``rule`` says why a robot met the operator: the rule that sent it back
    (``memory["return_rule"]``: "optimisation", "news", "idle", "search", "timer"), or "contact" when it was not
    on its way back (it came by while exploring, or at the start).
    """

    time: float
    kind: str
    agents: Tuple[str, str]
    position: core.Point
    rule: str = ""


# How a mission ends (``Simulation.status``, ``summary.json``'s ``status``); a run stopped before
# any of these (interrupted) has no outcome.
REACHED, UNREACHABLE, STRANDED, TIMEOUT, VIOLATED = "reached", "unreachable", "stranded", "timeout", "violated"
OUTCOMES = (REACHED, UNREACHABLE, STRANDED, TIMEOUT, VIOLATED)


# The link models between agents (``SimConfig.link``): "ideal" exchanges both agents' knowledge
# at once while eq:com holds, every ``exchange_period``; "packets" sends one-way packets every
# ``exchange_period`` (the ROS graph's ``packet_period``), each lost with the mission's
# ``packet_loss`` and delivered ``latency`` later, as the graph's comm relay does.
LINK_MODELS = ("ideal", "packets")


@dataclass
class SimConfig:
    """Simulation settings."""

    dt: float = 0.5                 # [s] step
    robot_plan_period: float = ROBOT_PLAN_PERIOD_S  # [s]
    exchange_period: float = EXCHANGE_PERIOD_S      # [s] between repeated exchanges of agents still in contact
    time_limit: float = 3600.0      # [s]
    history_period: float = 5.0     # [s] between samples of the explored-area timeline
    event_gap: float = EVENT_GAP_S  # [s] out of contact this long before a new contact is a new event
    stranded_after: float = 10.0    # [s] at rest with no robot left working before the mission is stranded
    end_on_violation: bool = False  # end the mission ``violated`` at the operator's first safety violation
    link: str = "ideal"             # the link model: "ideal" or "packets" (sim/links.py)
    latency: float = 0.0            # [s] a packet's time in flight (link "packets")

    def __post_init__(self) -> None:
        if self.link not in LINK_MODELS:
            raise ValueError(f"link: expected one of {', '.join(LINK_MODELS)}, got {self.link!r}")
        for name in ("dt", "robot_plan_period", "exchange_period", "history_period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0 [s], got {getattr(self, name)}")
        for name in ("event_gap", "stranded_after", "latency", "time_limit"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: must be >= 0 [s], got {getattr(self, name)}")
