"""What the exploration baselines (TARE-like, POI-like, FSMP-like) share.

Each picks its exploration target its own way (:meth:`ExplorationRobot._choose_target`); all
of them aim at the frontiers of the cleared view, as BodyGuards robots do (mapped but
uncleared space may hide adversaries), drive on the robot's map, keep a target until it is
reached or no longer open, yield to lower-numbered peers, and return to the operator the way
the ETC baseline does. The operator is the BodyGuards operator.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np

from bodyguards import core
from bodyguards.agent.names import robot_index
from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.baselines.returns_policy import EventTriggeredRobot
from bodyguards.strategy.drive_path import drive_path
from bodyguards.strategy.holes import fill_unknown_holes

REACHED = 0.5  # [m] a robot this close to its target has reached it


@dataclass(frozen=True)
class Candidate:
    """A frontier cluster the robot can reach.

    Attributes:
        frontier: the cluster (of the cleared view).
        point: where the robot would go: the cluster's representative [m].
        travel: geodesic distance from the robot on its own map [m].
    """

    frontier: core.Frontier
    point: core.Point
    travel: float


def is_open(targets: core.GridMap, point: core.Point) -> bool:
    """True when ``point``'s cell is known free and it or a neighbour is unknown (a frontier)."""
    if not targets.contains(point):
        return False
    x, y = targets.cell_of(point)
    if not targets.known_free()[y, x]:
        return False
    window = targets.data[max(0, y - 1): y + 2, max(0, x - 1): x + 2]
    return bool((window < 0).any())


def visible_unknown(targets: core.GridMap, point: core.Point, sensor_range: float) -> int:
    """Unknown cells of ``targets`` in sight of ``point`` within ``sensor_range`` [m]: the information gain [cells].

    Unknown cells do not block sight, so the gain is optimistic, as exploration gains are.
    """
    return core.visible_unknown_count(targets, point, sensor_range)


def near_any(point: core.Point, others: Sequence[core.Point], radius: float) -> bool:
    """True when ``point`` lies within ``radius`` [m] of one of ``others``."""
    return any(math.dist(point, q) <= radius for q in others)


class ExplorationRobot(EventTriggeredRobot, abc.ABC):
    """A robot with its own choice of exploration target and ETC returns.

    Subclasses implement :meth:`_choose_target`, and may redefine :meth:`_still_open`.
    """

    @abc.abstractmethod
    def _choose_target(self, t: float, robot: AgentView, targets: core.GridMap,
                       given_up: List[core.Point]) -> Optional[core.Point]:
        """Where to explore next [m] on the cleared view ``targets``; None when nowhere."""

    def _still_open(self, robot: AgentView, targets: core.GridMap, point: core.Point) -> bool:
        """Whether the current target is still worth reaching."""
        return is_open(targets, point)

    def _explore(self, t: float, robot: AgentView) -> Plan:
        # Holes and frontier clusters are read as the operator reads them (its OperatorParams).
        view = robot.knowledge.risk_view()
        targets = fill_unknown_holes(view, self.operator_params.hole_area)
        given_up: List[core.Point] = robot.memory.setdefault("given_up", [])
        current = robot.plan
        if current.mode == "explore" and current.target is not None:
            if math.dist(current.target, robot.position) < REACHED:
                if self._still_open(robot, targets, current.target):
                    given_up.append(current.target)  # reached, yet its unknown cells stay unseen
            elif current.waypoints and self._still_open(robot, targets, current.target):
                return current  # keep going: no flip-flopping between targets
        goal = self._choose_target(t, robot, targets, given_up)
        if goal is None:
            # Nothing else left: the pockets open to free space, where the operator fears an
            # adversary may hide (holes.pocket_zones), are explored last.
            targets = fill_unknown_holes(view, self.operator_params.hole_area, sealed_only=True)
            goal = self._choose_target(t, robot, targets, given_up)
        if goal is None:
            return Plan((), "idle")
        path = core.astar(robot.knowledge.grid, robot.position, goal)
        if not path.found:
            return Plan((), "idle")
        return Plan(drive_path(robot.knowledge.grid, robot.position, path.waypoints), "explore", goal)

    # ---- helpers for subclasses ------------------------------------------------------
    def _candidates(self, robot: AgentView, targets: core.GridMap, given_up: Sequence[core.Point]
                    ) -> List[Candidate]:
        """Reachable frontier clusters of ``targets``, nearest first, none next to a given-up point."""
        fronts = core.frontiers(targets, min_cluster_size=self.operator_params.min_cluster_size)
        if not fronts:
            return []
        reps = np.array([f.representative_cell for f in fronts], dtype=np.int32)
        distances = core.distances_to(robot.knowledge.grid, robot.position, reps)  # stopped at the last
        out = []
        for f, d in zip(fronts, distances):
            travel = float(d)
            if math.isfinite(travel) and not near_any(f.representative, given_up, 1.5 * targets.resolution):
                out.append(Candidate(f, f.representative, travel))
        out.sort(key=lambda c: c.travel)
        return out

    def _peer_targets(self, robot: AgentView) -> List[core.Point]:
        """Exploration targets of lower-numbered peers: robots yield to those, as in BodyGuards.

        Yielding one way only keeps two robots that meet from swapping targets for ever.
        """
        out = []
        for name, (_, plan) in sorted(robot.peer_plans.items()):
            if plan.mode == "explore" and plan.target is not None and robot_index(name) < robot.index:
                out.append(plan.target)
        return out
