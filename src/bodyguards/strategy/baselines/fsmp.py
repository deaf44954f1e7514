"""FSMP-like baseline (``--method fsmp``): sampling-based exploration.

Our re-implementation of the idea of the sampling-based exploration planner the paper cites
(FSMP), not the original system: the robot grows an RRT from its position through its known
free space, each node a candidate viewpoint; a viewpoint's information gain is the unknown
space of the cleared view in sight of it within detection range, its cost the robot's travel
to it, and the robot heads for the best gain per cost. When no sample sees anything new, it
falls back to the nearest frontier cluster (the global stage of such planners). Samples come
from a generator seeded by the robot's index and the time, so runs are deterministic. The
goal does not enter the choice. Returns follow the ETC baseline, the operator is the
BodyGuards operator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView
from bodyguards.strategy.baselines.exploration import ExplorationRobot, is_open, near_any, visible_unknown
from bodyguards.strategy.returns import ReturnParams
from bodyguards.strategy.robot_params import RobotParams


@dataclass(frozen=True)
class FsmpParams:
    """Settings of the FSMP-like sampler.

    Attributes:
        nodes: RRT nodes (viewpoints) grown per decision, >= 1.
        step: longest RRT edge [m], > 0.
        frontier_bias: chance that a sample is drawn among frontier cells instead of all
            known free cells [0, 1].
        min_gain: viewpoints seeing fewer unknown cells are worthless [cells], >= 1.
        cost_offset: added to the travel so that a viewpoint next to the robot does not
            score infinitely [m], > 0.
    """

    nodes: int = 60
    step: float = 2.0
    frontier_bias: float = 0.3
    min_gain: int = 5
    cost_offset: float = 1.0

    def __post_init__(self) -> None:
        if self.nodes < 1:
            raise ValueError(f"nodes: must be >= 1, got {self.nodes!r}")
        for name in ("step", "cost_offset"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        if not 0.0 <= self.frontier_bias <= 1.0:
            raise ValueError(f"frontier_bias: must lie in [0, 1], got {self.frontier_bias!r}")
        if self.min_gain < 1:
            raise ValueError(f"min_gain: must be >= 1, got {self.min_gain!r}")


def sample_viewpoints(nav: core.GridMap, start: core.Point, rng: np.random.Generator, nodes: int, step: float,
                      bias_cells: Optional[np.ndarray] = None, bias: float = 0.0) -> np.ndarray:
    """Grows an RRT from ``start`` through the known free space of ``nav``.

    Samples are known free cell centres, with probability ``bias`` among ``bias_cells``
    (``(N, 2)`` ``[x, y]``). Each is steered to at most ``step`` [m] from its nearest tree
    node and kept when the edge touches only known free cells.

    Returns:
        ``(M, 2)`` node positions [m] without the root, ``M <= nodes``.
    """
    free = np.argwhere(nav.known_free())[:, ::-1]  # [x, y]
    if free.shape[0] == 0:
        return np.empty((0, 2))
    use_bias = bias_cells is not None and len(bias_cells) > 0 and bias > 0
    # Up to four samples per node; drawn one by one, so the stream is the sampler's own.
    picks = np.empty((4 * nodes, 2), dtype=np.int64)
    for k in range(4 * nodes):
        pool = bias_cells if use_bias and rng.random() < bias else free
        picks[k] = pool[rng.integers(pool.shape[0])]
    return core.grow_tree(nav, start, nav.centers_of(picks), nodes, step)


def best_per_cost(gains: Sequence[float], costs: Sequence[float], cost_offset: float) -> Optional[int]:
    """Index of the largest ``gain / (cost + cost_offset)`` among finite costs and positive gains, or None."""
    best, best_ratio = None, 0.0
    for k, (gain, cost) in enumerate(zip(gains, costs)):
        if gain > 0 and math.isfinite(cost):
            ratio = gain / (cost + cost_offset)
            if ratio > best_ratio:
                best, best_ratio = k, ratio
    return best


class FsmpRobot(ExplorationRobot):
    """FSMP-like robot: the RRT viewpoint with the best information gain per travel."""

    def __init__(self, fsmp: Optional[FsmpParams] = None, params: Optional[RobotParams] = None,
                 return_params: Optional[ReturnParams] = None):
        super().__init__(params, return_params)
        self.fsmp = fsmp or FsmpParams()

    def _reach(self, robot: AgentView) -> float:
        return min(robot.params.detection_range, robot.params.sensor_range)

    def _still_open(self, robot: AgentView, targets: core.GridMap, point: core.Point) -> bool:
        return is_open(targets, point) or visible_unknown(targets, point, self._reach(robot)) >= self.fsmp.min_gain

    def _choose_target(self, t: float, robot: AgentView, targets: core.GridMap,
                       given_up: List[core.Point]) -> Optional[core.Point]:
        f = self.fsmp
        nav = robot.knowledge.grid
        rng = np.random.default_rng([robot.index + 1, round(t * 1000)])
        frontier_cells = np.argwhere(core.frontier_mask(targets))[:, ::-1]
        nodes = sample_viewpoints(nav, robot.position, rng, f.nodes, f.step, frontier_cells, f.frontier_bias)
        cells = np.array([nav.cell_of((float(x), float(y))) for x, y in nodes], dtype=np.int32).reshape(-1, 2)
        travel = core.distances_to(nav, robot.position, cells)  # stopped once every node is settled
        peers = self._peer_targets(robot)
        reach = self._reach(robot)
        points: List[core.Point] = []
        gains: List[float] = []
        costs: List[float] = []
        for (x, y), node_travel in zip(nodes, travel):
            point = (float(x), float(y))
            if near_any(point, given_up, 1.5 * nav.resolution):
                continue
            gain = visible_unknown(targets, point, reach)
            cost = float(node_travel)
            if near_any(point, peers, self.params.peer_radius):
                cost += self.params.peer_penalty
            points.append(point)
            gains.append(float(gain) if gain >= f.min_gain else 0.0)
            costs.append(cost)
        k = best_per_cost(gains, costs, f.cost_offset)
        if k is not None:
            return points[k]
        candidates = self._candidates(robot, targets, given_up)
        return candidates[0].point if candidates else None
