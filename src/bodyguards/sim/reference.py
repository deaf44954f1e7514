"""Reference strategy for testing the simulator (not the BodyGuards method).

Robots explore the nearest frontier (robot i the i-th nearest, so a team spreads) and
return to the operator's temporary goal every ``return_period`` seconds. The operator walks
its known-safe shortest path: to the goal itself when its safe map reaches it, otherwise to
the safe-map frontier with the smallest estimated-via-distance to the goal.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.sim.strategy_api import AgentView, Plan


def _path_points(path: core.Path) -> Tuple[core.Point, ...]:
    return tuple((float(x), float(y)) for x, y in path.points[1:])


def _nearest_frontier(grid: core.GridMap, position: core.Point, min_size: int, rank: int) -> Optional[core.Path]:
    """A* to the ``rank``-th nearest reachable frontier (clamped): robots spread by index."""
    fronts = core.frontiers(grid, min_cluster_size=min_size)
    if not fronts:
        return None
    field = core.distance_field(grid, position)
    reps = np.array([f.representative_cell for f in fronts])
    d = field[reps[:, 1], reps[:, 0]]
    reachable = [int(k) for k in np.argsort(d, kind="stable") if math.isfinite(d[k])]
    if not reachable:
        return None
    k = reachable[min(rank, len(reachable) - 1)]
    return core.astar(grid, position, fronts[k].representative)


class ReferenceStrategy:
    """Greedy nearest-frontier robots with periodic returns; a known-safe operator."""

    name = "reference"

    def __init__(self, return_period: float = 60.0, min_frontier: int = 3, risk_range: float = 3.0):
        self.return_period = return_period
        self.min_frontier = min_frontier
        self.risk_range = risk_range

    def plan_robot(self, t: float, robot: AgentView) -> Plan:
        """Explore, or head back to the operator once ``return_period`` has passed."""
        grid = robot.knowledge.grid
        news = robot.operator_news
        # A contact with the operator resets the clock, so the robot then explores again.
        if (news is not None and t - robot.last_operator_contact >= self.return_period
                and robot.memory.get("stale_news") != news.time):
            target = news.plan.target or news.position
            if math.dist(target, robot.position) < 1.0:
                robot.memory["stale_news"] = news.time  # nobody here: the operator moved on
            elif grid.contains(target):
                path = core.astar(grid, robot.position, target)
                if path.found:
                    return Plan(_path_points(path), "return", target)
        path = _nearest_frontier(grid, robot.position, self.min_frontier, robot.index)
        if path is None:
            return Plan((), "idle")
        return Plan(_path_points(path), "explore", tuple(path.points[-1]))

    def plan_operator(self, t: float, operator: AgentView) -> Plan:
        """The shortest known-safe path to the goal, or to the best safe frontier."""
        grid = operator.knowledge.grid
        goal = operator.params.goal
        safe = core.safe_map(grid, operator.knowledge.adversary_list(), risk_range=self.risk_range,
                             min_cluster_size=self.min_frontier)
        gx, gy = grid.cell_of(goal, "goal")
        if safe.grid.known_free()[gy, gx]:
            path = core.astar(safe.grid, operator.position, goal)
            if path.found:
                return Plan(_path_points(path), "move", goal)
        fronts = core.frontiers(safe.grid, min_cluster_size=self.min_frontier)
        if not fronts:
            return Plan((), "wait", operator.position)
        d = core.distance_field(safe.grid, operator.position)
        g = core.distance_field(safe.grid, goal, core.Traversal.UNKNOWN_FREE)
        reps = np.array([f.representative_cell for f in fronts])
        chi = d[reps[:, 1], reps[:, 0]] + g[reps[:, 1], reps[:, 0]]
        k = int(np.argmin(chi))
        if not math.isfinite(chi[k]):
            return Plan((), "wait", operator.position)
        path = core.astar(safe.grid, operator.position, fronts[k].representative)
        return Plan(_path_points(path), "move", fronts[k].representative)
