"""What the tablet shows, built from what the operator knows (never from ground truth).

The map goes as one layer code per cell (:func:`map_layers`, sent by
:mod:`bodyguards.tablet.deltas`); everything else goes in one small ``state`` message
(:func:`state_message`): poses, the safe path, the temporary goal, the goal, known adversaries,
each robot's last report with how long ago it was heard, mission status and time, the estimated
remaining distance, the event log and the alerts to acknowledge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import Plan
from bodyguards.strategy.operator import OperatorParams, safe_operator_map

# Layer codes, one per cell; the page's legend (static/tablet.js LAYERS) uses the same numbers.
UNKNOWN = 0   # never seen
FREE = 1      # known free, but not (yet) safe to walk: uncleared, or cut off by the safe map
SAFE = 2      # the safe map's free space: where the operator may walk now
OCCUPIED = 3  # known obstacle
ZONE = 4      # potential risk zone (def:TEZ) outside obstacles
RISK = 5      # known risk region (def:dangerous-region) outside obstacles
LAYER_NAMES = ("unknown", "free", "safe", "occupied", "zone", "risk")


def map_layers(knowledge: Knowledge, params: Optional[OperatorParams] = None) -> np.ndarray:
    """The operator's map as layer codes (``uint8``, the grid's shape, row 0 at the origin).

    Args:
        knowledge: the operator's knowledge.
        params: the operator strategy's parameters (the same safe map the operator plans on;
            default ``OperatorParams()``).
    """
    grid = knowledge.grid
    safe = safe_operator_map(knowledge.risk_view(), knowledge.adversary_list(), params or OperatorParams())
    layers = np.full(grid.shape, UNKNOWN, np.uint8)
    occupied = grid.occupied()
    layers[grid.known_free()] = FREE
    layers[safe.grid.known_free() & ~occupied] = SAFE
    layers[occupied] = OCCUPIED
    layers[safe.zones & ~occupied] = ZONE
    layers[safe.risk & ~occupied] = RISK
    return layers


@dataclass
class RobotReport:
    """What the operator last heard from one robot.

    Attributes:
        name: the robot's name.
        position: where it said it was [m].
        plan: the plan it said it follows.
        heard_at: when [s].
        linked: whether it is in contact right now.
    """

    name: str
    position: core.Point
    plan: Plan
    heard_at: float
    linked: bool = True


@dataclass
class RobotReports:
    """Each robot's last report to the operator, updated from the operator's contacts."""

    reports: Dict[str, RobotReport] = field(default_factory=dict)

    def update(self, t: float, heard: Mapping[str, Tuple[core.Point, Plan]], names: Iterable[str]) -> None:
        """Records what was heard at ``t`` [s].

        Args:
            t: the time [s].
            heard: robots in contact now: name -> (position [m], plan).
            names: every robot of the team (those not heard keep their last report, unlinked).
        """
        for name in names:
            if name in heard:
                position, plan = heard[name]
                self.reports[name] = RobotReport(name, tuple(position), plan, t, True)
            elif name in self.reports:
                self.reports[name].linked = False

    def as_json(self, t: float) -> List[dict]:
        """The reports in name order, with ``ago`` = seconds since heard at ``t``."""
        return [{"name": r.name, "x": r.position[0], "y": r.position[1], "path": _points(r.plan.waypoints),
                 "mode": r.plan.mode, "heard_at": r.heard_at, "ago": max(0.0, t - r.heard_at), "link": r.linked}
                for r in sorted(self.reports.values(), key=lambda r: r.name)]


@dataclass
class EventLog:
    """The events the tablet lists, numbered; those with ``alert`` wait for an acknowledgement.

    Attributes:
        keep: how many of the newest entries go in each state message.
    """

    keep: int = 50
    entries: List[dict] = field(default_factory=list)
    acked: set = field(default_factory=set)

    def add(self, t: float, kind: str, text: str, alert: bool = False,
            position: Optional[core.Point] = None) -> dict:
        """Appends an entry (``position`` [m]: where it happened, if anywhere); returns it."""
        entry = {"id": len(self.entries), "t": t, "kind": kind, "text": text, "alert": alert,
                 "at": None if position is None else [float(position[0]), float(position[1])]}
        self.entries.append(entry)
        return entry

    def acknowledge(self, entry_id: int) -> bool:
        """Marks alert ``entry_id`` acknowledged; False when there is no such alert."""
        if not 0 <= entry_id < len(self.entries) or not self.entries[entry_id]["alert"]:
            return False
        self.acked.add(entry_id)
        return True

    def open_alerts(self) -> List[dict]:
        """Alerts not yet acknowledged, oldest first."""
        return [e for e in self.entries if e["alert"] and e["id"] not in self.acked]

    def recent(self) -> List[dict]:
        """The newest ``keep`` entries, oldest first."""
        return self.entries[-self.keep:] if self.keep > 0 else []


@dataclass(frozen=True)
class OperatorPicture:
    """What the operator's side knows at one instant, as plain values.

    Attributes:
        t: mission time [s].
        status: "running", or the mission's outcome ("reached", "timeout", ...).
        paused: whether the operator's own motion is paused.
        position: the operator's position [m].
        plan: its plan (safe path, temporary goal, estimate).
        goal: the mission goal ``p_G`` [m] (None: not known, as in a replay without its mission).
        adversaries: the adversaries it knows.
        map_version: ``Knowledge.version`` of its map.
    """

    t: float
    status: str
    paused: bool
    position: core.Point
    plan: Plan
    goal: Optional[core.Point]
    adversaries: Sequence[core.Adversary]
    map_version: int


def state_message(picture: OperatorPicture, robots: RobotReports, log: EventLog,
                  extra: Optional[dict] = None) -> dict:
    """The ``state`` message (JSON-ready) for one instant.

    Args:
        picture: the operator's side.
        robots: the robots' last reports.
        log: the event log.
        extra: more keys for the page (e.g. ``pace``), copied in as they are.
    """
    plan = picture.plan
    estimate = plan.estimate if plan.estimate is not None and math.isfinite(plan.estimate) else None
    message = {
        "type": "state",
        "t": picture.t,
        "status": picture.status,
        "paused": picture.paused,
        "operator": {"x": picture.position[0], "y": picture.position[1], "mode": plan.mode},
        "path": _points(plan.waypoints),
        "target": None if plan.target is None else list(plan.target),
        "goal": None if picture.goal is None else list(picture.goal),
        "estimate": estimate,
        "adversaries": [{"x": a.position[0], "y": a.position[1], "r": a.risk_range} for a in picture.adversaries],
        "robots": robots.as_json(picture.t),
        "events": log.recent(),
        "event_count": len(log.entries),
        "alerts": log.open_alerts(),
        "map_version": picture.map_version,
    }
    if extra:
        message.update(extra)
    return message


def _points(points: Sequence[core.Point]) -> List[List[float]]:
    return [[float(x), float(y)] for x, y in points]
