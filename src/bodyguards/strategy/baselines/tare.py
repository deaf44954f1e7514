"""TARE-like baseline (``--method tare``): coverage-driven exploration that ignores the target.

Our re-implementation of the idea of TARE (Cao et al. 2023), not the original system: no
hierarchical local/global planning and no viewpoint sampling over a 3-D surface. What it keeps
is the core of TARE's exploration: the robot plans a tour over the open frontier clusters,
solved as a routing problem (OR-Tools ``pywrapcp`` routing), trading each cluster's
information gain against the travel to reach it, and heads for the tour's first cluster. Neither
the goal ``p_G`` nor the operator enters the choice. Returns follow the ETC baseline, the
operator is the BodyGuards operator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np
from ortools.constraint_solver import pywrapcp, routing_enums_pb2

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView
from bodyguards.strategy.baselines.exploration import ExplorationRobot, near_any, visible_unknown
from bodyguards.strategy.returns import ReturnParams
from bodyguards.strategy.robot_params import RobotParams

_SCALE = 100.0  # routing costs are integers: centimetres


@dataclass(frozen=True)
class TareParams:
    """Settings of the TARE-like tour.

    Attributes:
        gain_weight: travel one square metre of information gain is worth [m/m^2]; a cluster
            whose detour costs more than its gain times this is left out of the tour.
        max_clusters: the tour covers at most this many clusters, the nearest ones (bounds
            the routing problem's size), >= 1.
    """

    gain_weight: float = 5.0
    max_clusters: int = 12

    def __post_init__(self) -> None:
        if not (math.isfinite(self.gain_weight) and self.gain_weight > 0):
            raise ValueError(f"gain_weight: must be a finite number > 0, got {self.gain_weight!r}")
        if self.max_clusters < 1:
            raise ValueError(f"max_clusters: must be >= 1, got {self.max_clusters!r}")


def exploration_tour(distances: np.ndarray, prizes: Sequence[float]) -> List[int]:
    """An open tour from node 0 over nodes ``1..n``, each visited or dropped for its prize.

    A prize-collecting routing problem: minimise the travel of the path from node 0 plus the
    prizes of the nodes left out, solved by OR-Tools routing (cheapest-arc start, then greedy
    descent: deterministic). The path may end anywhere.

    Args:
        distances: ``(n + 1, n + 1)`` travel costs [m], node 0 the robot; inf = no way.
        prizes: ``n`` values [m] of nodes ``1..n``: dropping node ``k`` costs ``prizes[k - 1]``.

    Returns:
        the visited nodes (from 1..n) in tour order.
    """
    distances = np.asarray(distances, dtype=np.float64)
    n = len(prizes)
    if distances.shape != (n + 1, n + 1):
        raise ValueError(f"distances: expected shape {(n + 1, n + 1)}, got {distances.shape}")
    if n == 0:
        return []
    if not all(math.isfinite(p) and p >= 0 for p in prizes):
        raise ValueError(f"prizes: must be finite numbers >= 0, got {list(prizes)}")
    prize_cost = [round(float(p) * _SCALE) for p in prizes]
    finite = distances[np.isfinite(distances)]
    unreachable = round(float(finite.max() if finite.size else 0.0) * _SCALE * (n + 2) + sum(prize_cost) + 1)
    end = n + 1  # a free dummy end: the tour is a path, not a cycle
    matrix = np.zeros((n + 2, n + 2), dtype=np.int64)
    scaled = np.where(np.isfinite(distances), np.round(distances * _SCALE), unreachable)
    matrix[: n + 1, : n + 1] = scaled.astype(np.int64)
    manager = pywrapcp.RoutingIndexManager(n + 2, 1, [0], [end])
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix(matrix.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    for node in range(1, n + 1):
        routing.AddDisjunction([manager.NodeToIndex(node)], prize_cost[node - 1])
    search = pywrapcp.DefaultRoutingSearchParameters()
    search.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    search.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GREEDY_DESCENT
    solution = routing.SolveWithParameters(search)
    if solution is None:
        raise RuntimeError("routing: no tour found")
    order = []
    index = solution.Value(routing.NextVar(routing.Start(0)))
    while not routing.IsEnd(index):
        order.append(manager.IndexToNode(index))
        index = solution.Value(routing.NextVar(index))
    return order


class TareRobot(ExplorationRobot):
    """TARE-like robot: the first cluster of a gain-versus-travel tour over the frontier clusters."""

    def __init__(self, tare: Optional[TareParams] = None, params: Optional[RobotParams] = None,
                 return_params: Optional[ReturnParams] = None):
        super().__init__(params, return_params)
        self.tare = tare or TareParams()

    def _choose_target(self, t: float, robot: AgentView, targets: core.GridMap,
                       given_up: List[core.Point]) -> Optional[core.Point]:
        candidates = self._candidates(robot, targets, given_up)
        peers = self._peer_targets(robot)
        free = [c for c in candidates if not near_any(c.point, peers, self.params.peer_radius)]
        candidates = (free or candidates)[: self.tare.max_clusters]
        if not candidates:
            return None
        nav = robot.knowledge.grid
        points = [robot.position, *(c.point for c in candidates)]
        cells = np.array([nav.cell_of(q) for q in points], dtype=np.int32)
        # Each row: the distance field from one point at the others, settled and stopped there.
        distances = np.array([core.distances_to(nav, p, cells) for p in points])
        np.fill_diagonal(distances, 0.0)
        reach = min(robot.params.detection_range, robot.params.sensor_range)
        cell_area = targets.resolution**2
        prizes = [self.tare.gain_weight * visible_unknown(targets, c.point, reach) * cell_area for c in candidates]
        tour = exploration_tour(distances, prizes)
        # Every cluster dropped (all too far for their gain): coverage goes on, nearest first.
        first = tour[0] - 1 if tour else 0
        return candidates[first].point
