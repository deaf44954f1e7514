"""Robot frontier cost of ``eq:next-frontier``: ``eta = w1 * d + w2 * chi``."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bodyguards import core


@dataclass(frozen=True)
class FrontierWeights:
    """Weights of ``eq:next-frontier`` [1/m]: robot travel ``w1``, operator progress ``w2``."""

    w1: float = 1.0
    w2: float = 1.0

    def __post_init__(self) -> None:
        if not (self.w1 > 0 and self.w2 > 0):
            raise ValueError(f"weights: w1 and w2 must be > 0, got {self.w1}, {self.w2}")


@dataclass(frozen=True)
class FrontierCost:
    """A frontier with the terms of its cost.

    Attributes:
        frontier: the cluster.
        robot_distance: ``d(p_r, f, M_r)`` [m].
        via_distance: ``chi(p_h, f, p_G, M_r-bar)`` [m].
        cost: ``w1 * robot_distance + w2 * via_distance``; inf when either is.
    """

    frontier: core.Frontier
    robot_distance: float
    via_distance: float
    cost: float


def next_frontier_costs(
    robot_map: core.GridMap,
    robot_position: core.Point,
    operator_position: core.Point,
    goal: core.Point,
    adversaries: Sequence[core.Adversary] = (),
    weights: FrontierWeights = FrontierWeights(),
    risk_range: float = 3.0,
    sample_step: float = 0.4,
    min_cluster_size: int = 1,
    nav_map: core.GridMap | None = None,
) -> list[FrontierCost]:
    """Costs of every frontier of the robot's map, cheapest first.

    ``chi`` follows ``def:via-distance`` on the operator's estimated map ``M_r-bar``
    (``eq:map-update`` applied to ``M_r``): ``g`` runs from the frontier to ``p_G`` with
    unknown and potential-risk cells counted free and known risk regions blocked. ``d``
    runs from the operator through the robot's known free space outside known risk
    regions: the potential risk zones next to a robot frontier are exactly what exploring
    it would clear, so they may not cut the operator off from it.

    Costs come from three distance searches (robot, operator, goal) that stop once every
    frontier's representative is settled, not one A* per frontier.
    ``nav_map``, when given, is the map the robot drives on (its frontiers and ``chi`` still
    come from ``robot_map``, e.g. a view where uncleared space is unknown).
    """
    fronts = core.frontiers(robot_map, min_cluster_size=min_cluster_size)
    if not fronts:
        return []
    safe = core.safe_map(robot_map, adversaries, risk_range=risk_range, sample_step=sample_step,
                         min_cluster_size=min_cluster_size)
    reps = np.array([f.representative_cell for f in fronts], dtype=np.int32)
    # Only the representatives' distances count: searches that stop once they are settled.
    robot_d = core.distances_to(nav_map if nav_map is not None else robot_map, robot_position, reps)
    d_operator = core.distances_to(robot_map, operator_position, reps, blocked=safe.risk)
    g_goal = core.distances_to(safe.grid, goal, reps, core.Traversal.UNKNOWN_FREE)
    via = d_operator + g_goal
    cost = weights.w1 * robot_d + weights.w2 * via
    order = np.argsort(cost, kind="stable")
    return [FrontierCost(fronts[k], float(robot_d[k]), float(via[k]), float(cost[k])) for k in order]
