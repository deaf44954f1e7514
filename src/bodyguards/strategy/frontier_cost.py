"""Robot frontier cost of ``eq:next-frontier``: ``eta = w1 * d + w2 * chi``."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from bodyguards import core
from bodyguards.strategy.operator import OperatorParams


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
    operator: OperatorParams | None = None,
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
    frontier's representative is settled, not one A* per frontier. A cluster whose
    representative the robot cannot reach (a cell seen through a gap, say) while other cells
    of it it can, is costed at, and represented by, its reachable cell nearest the robot:
    otherwise the whole cluster would count as out of reach.
    ``nav_map``, when given, is the map the robot drives on (its frontiers and ``chi`` still
    come from ``robot_map``, e.g. a view where uncleared space is unknown).
    The zones, the smallest frontier and the weight of ``g``'s steps into unknown cells are
    the operator's (``operator``: ``risk_range``, ``sample_step``, ``min_cluster_size``,
    ``unknown_cost``; default ``OperatorParams()``), since ``chi`` is the operator's way.
    """
    operator = operator if operator is not None else OperatorParams()
    fronts = core.frontiers(robot_map, min_cluster_size=operator.min_cluster_size)
    if not fronts:
        return []
    safe = core.safe_map(robot_map, adversaries, risk_range=operator.risk_range, sample_step=operator.sample_step,
                         min_cluster_size=operator.min_cluster_size)
    reps = np.array([f.representative_cell for f in fronts], dtype=np.int32)
    # Only the representatives' distances count: searches that stop once they are settled.
    nav = nav_map if nav_map is not None else robot_map
    robot_d = core.distances_to(nav, robot_position, reps)
    if not np.isfinite(robot_d).all():
        robot_d = robot_d.copy()  # the search's result is shared (cached) and read-only
        fronts = _reachable_representatives(nav, robot_position, fronts, robot_d)
        reps = np.array([f.representative_cell for f in fronts], dtype=np.int32)
    d_operator = core.distances_to(robot_map, operator_position, reps, blocked=safe.risk)
    g_goal = core.distances_to(safe.grid, goal, reps, core.Traversal.UNKNOWN_FREE,
                                unknown_cost=operator.unknown_cost)
    via = d_operator + g_goal
    cost = weights.w1 * robot_d + weights.w2 * via
    order = np.argsort(cost, kind="stable")
    return [FrontierCost(fronts[k], float(robot_d[k]), float(via[k]), float(cost[k])) for k in order]


def _reachable_representatives(nav: core.GridMap, robot_position: core.Point, fronts: Sequence[core.Frontier],
                               robot_d: np.ndarray) -> list[core.Frontier]:
    """``fronts``, each cluster whose representative is out of reach (``robot_d`` inf)
    represented instead by its cell nearest the robot along ``nav``; ``robot_d`` updated in place.

    The search that found an unreachable representative already expanded all the robot can
    reach, so the whole field costs about as much again.
    """
    field = core.distance_field(nav, robot_position)
    out = list(fronts)
    for k in np.flatnonzero(~np.isfinite(robot_d)):
        cells = fronts[k].cells
        d = field[cells[:, 1], cells[:, 0]]
        j = int(np.argmin(d))
        if np.isfinite(d[j]):
            cell = (int(cells[j, 0]), int(cells[j, 1]))
            out[k] = replace(fronts[k], representative=nav.center_of(cell), representative_cell=cell)
            robot_d[k] = d[j]
    return out
