"""What the operator would do with a map: ``chi`` of ``def:via-distance`` on its safe map.

The return optimisation prices a meeting by the operator's estimated arrival once it holds the
robot's map (``M-bar'_h``); :class:`ViaEstimate` computes the goal-side terms once per map, so
that ``chi`` from many meeting points costs one distance field each.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.strategy.operator import OperatorParams, pick_frontier, safe_operator_map

Point = core.Point


def merge_maps(operator_map: core.GridMap, robot_map: core.GridMap) -> core.GridMap:
    """The operator's map after an exchange: the robot's known cells, the operator's elsewhere.

    Raises:
        ValueError: when the two maps differ in shape, resolution or origin.
    """
    if operator_map.shape != robot_map.shape:
        raise ValueError(f"robot_map: shape {robot_map.shape} differs from operator_map's {operator_map.shape}")
    if operator_map.resolution != robot_map.resolution or operator_map.origin != robot_map.origin:
        raise ValueError(
            f"robot_map: geometry (resolution {robot_map.resolution}, origin {robot_map.origin}) differs from "
            f"operator_map's ({operator_map.resolution}, {operator_map.origin})"
        )
    merged = np.where(robot_map.data >= 0, robot_map.data, operator_map.data).astype(np.int8)
    return operator_map.with_data(np.ascontiguousarray(merged))


def merge_adversaries(*groups: Sequence[core.Adversary]) -> List[core.Adversary]:
    """The union of adversary lists, first occurrence of each position kept."""
    seen = set()
    out = []
    for group in groups:
        for adversary in group:
            key = (float(adversary.position[0]), float(adversary.position[1]))
            if key not in seen:
                seen.add(key)
                out.append(adversary)
    return out


@dataclass(frozen=True)
class ViaEstimate:
    """What ``chi(p, p_g, p_G, M-bar)`` minimised over frontiers needs, computed once per map."""

    safe: core.GridMap
    rows: np.ndarray
    cols: np.ndarray
    goal_via: np.ndarray  # g(f, p_G) at each frontier representative [m]
    goal_cell: Tuple[int, int]
    goal_free: bool
    tie_margin: float  # OperatorParams.tie_margin [m]

    def chi(self, point: Point) -> float:
        """The operator's estimated distance [m] from ``point`` to ``p_G`` (inf if none)."""
        return self.best(point)[1]

    def best(self, point: Point) -> Tuple[Optional[Tuple[int, int]], float]:
        """``eq:temporary-h-goal`` from ``point``: the goal's cell or the best frontier's, and ``chi`` [m]."""
        # Distances at the goal, else at the representatives, from searches stopped there.
        if self.goal_free:
            direct = core.distances_to(self.safe, point, np.array([self.goal_cell], dtype=np.int32))[0]
            if math.isfinite(direct):
                return self.goal_cell, float(direct)
        if self.rows.size == 0:
            return None, math.inf
        reps = np.stack([self.cols, self.rows], axis=1).astype(np.int32)
        near = core.distances_to(self.safe, point, reps)
        via = near + self.goal_via
        if not np.isfinite(via).any():
            return None, math.inf
        k = pick_frontier(near, via, self.tie_margin)
        return (int(self.cols[k]), int(self.rows[k])), float(via[k])

    def moves_from(self, point: Point) -> bool:
        """True when an operator standing at ``point`` would head for somewhere else."""
        cell, _ = self.best(point)
        if cell is None:
            return False
        px, py = self.safe.cell_of(point, "operator_path")
        return max(abs(cell[0] - px), abs(cell[1] - py)) > 1


def via_estimate(view: core.GridMap, adversaries: Sequence[core.Adversary], goal: Point,
                 params: OperatorParams) -> ViaEstimate:
    """``M-bar`` of ``eq:map-update`` for ``view`` and the goal-side terms of ``chi``."""
    safe = safe_operator_map(view, adversaries, params).grid
    gx, gy = safe.cell_of(goal, "goal")
    fronts = core.frontiers(safe, min_cluster_size=params.min_cluster_size)
    reps = np.array([f.representative_cell for f in fronts], dtype=np.intp).reshape(-1, 2)
    rows, cols = reps[:, 1], reps[:, 0]
    if fronts:
        goal_via = core.distances_to(safe, goal, reps, core.Traversal.UNKNOWN_FREE,
                                     unknown_cost=params.unknown_cost)
    else:
        goal_via = np.empty(0, dtype=np.float64)
    goal_free = bool(safe.known_free()[gy, gx])
    return ViaEstimate(safe, rows, cols, goal_via, (gx, gy), goal_free, params.tie_margin)
