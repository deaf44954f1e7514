"""Reference strategy for testing the simulator (not the BodyGuards method).

Robots explore the nearest frontier (robot i the i-th nearest, so a team spreads) and
return to the operator's temporary goal every ``return_period`` seconds. The operator is
the paper's (:mod:`bodyguards.strategy.operator`): it walks its known-safe shortest path to
the goal once its safe map reaches it, otherwise to the safe-map frontier with the smallest
estimated-via-distance to the goal.
"""

from __future__ import annotations

import math
from typing import List, Optional

import numpy as np

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.holes import fill_unknown_holes
from bodyguards.strategy.operator import OperatorParams, operator_step


def _nearest_frontier(grid: core.GridMap, targets: core.GridMap, position: core.Point, min_size: int, rank: int,
                      given_up: List[core.Point], near: float = 15.0) -> Optional[core.Path]:
    """A* on ``grid`` to the ``rank``-th nearest reachable frontier of ``targets`` (clamped).

    Robots spread by their index ``rank``. Frontiers whose representative lies in or next to the cell of
    a point in ``given_up`` are skipped. The distance field first stops at ``near`` metres;
    only when fewer than ``rank + 1`` frontiers lie that close does it cover the whole map.
    """
    fronts = core.frontiers(targets, min_cluster_size=min_size)
    if fronts and given_up:
        reps = np.array([f.representative for f in fronts])
        gap = np.linalg.norm(reps[:, None, :] - np.asarray(given_up)[None, :, :], axis=2).min(axis=1)
        close = gap <= 1.5 * grid.resolution  # the same cell or the next one
        fronts = [f for f, skip in zip(fronts, close) if not skip]
    if not fronts:
        return None
    reps = np.array([f.representative_cell for f in fronts])
    for limit in (near, math.inf):
        field = core.distance_field(grid, position, max_distance=limit)
        d = field[reps[:, 1], reps[:, 0]]
        reachable = [int(k) for k in np.argsort(d, kind="stable") if math.isfinite(d[k])]
        if len(reachable) > rank or (math.isinf(limit) and reachable):
            k = reachable[min(rank, len(reachable) - 1)]
            return core.astar(grid, position, fronts[k].representative)
    return None


def _still_frontier(grid: core.GridMap, point: Optional[core.Point]) -> bool:
    """True when ``point``'s cell is known free and touches an unknown cell."""
    if point is None or not grid.contains(point):
        return False
    x, y = grid.cell_of(point)
    if not 0 <= grid.data[y, x] < grid.occupied_threshold:
        return False
    window = grid.data[max(0, y - 1): y + 2, max(0, x - 1): x + 2]
    return bool((window < 0).any())


class ReferenceStrategy:
    """Greedy nearest-frontier robots with periodic returns; a known-safe operator."""

    name = "reference"

    def __init__(self, return_period: float = 60.0, min_frontier: int = 3, risk_range: float = 3.0,
                 hole_area: float = 0.3):
        self.return_period = return_period
        self.min_frontier = min_frontier
        self.risk_range = risk_range
        self.hole_area = hole_area  # [m^2] enclosed unknown pockets up to this size count as obstacles
        self.operator_params = OperatorParams(risk_range=risk_range, min_cluster_size=min_frontier,
                                              hole_area=hole_area)

    def plan_robot(self, t: float, robot: AgentView) -> Plan:
        """Explore, or head back to the operator once ``return_period`` has passed."""
        grid = robot.knowledge.grid
        news = robot.operator_news
        memory = robot.memory
        if memory.get("contact") != robot.last_operator_contact:  # a new exchange with the operator
            memory["contact"] = robot.last_operator_contact
            memory["shared_version"] = robot.knowledge.version
        given_up: List[core.Point] = memory.setdefault("given_up", [])
        plan = robot.plan
        if plan.mode == "explore" and plan.target is not None and math.dist(plan.target, robot.position) < 0.5:
            given_up.append(plan.target)  # reached, yet still a frontier: its unknown cells stay unseen
        can_return = news is not None and memory.get("stale_news") != news.time
        due = t - robot.last_operator_contact >= self.return_period
        if (plan.mode == "explore" and plan.waypoints and not (due and can_return)
                and _still_frontier(robot.knowledge.risk_view(), plan.target)):
            return plan  # keep going: the target is still worth reaching (and no flip-flopping)
        # Return when due (a contact resets the clock), or when out of frontiers with news to share.
        # Targets are frontiers of the cleared view: mapped is not enough, the operator needs
        # space cleared of adversaries (seen from within detection range).
        view = robot.knowledge.risk_view()
        path = _nearest_frontier(grid, fill_unknown_holes(view, self.hole_area), robot.position, self.min_frontier,
                                 robot.index, given_up)
        if path is None:  # the pockets open to free space (holes.pocket_zones) last
            path = _nearest_frontier(grid, fill_unknown_holes(view, self.hole_area, sealed_only=True), robot.position,
                                     self.min_frontier, robot.index, given_up)
        unshared = robot.knowledge.version != memory.get("shared_version")
        if can_return and (due or (path is None and unshared)):
            target = news.plan.target or news.position
            if math.dist(target, robot.position) < 1.0:
                memory["stale_news"] = news.time  # nobody here: the operator moved on
            else:
                back = core.astar(grid, robot.position, target) if grid.contains(target) else None
                if back is not None and back.found:
                    return Plan(back.waypoints, "return", target)
                memory["stale_news"] = news.time  # no known way there: explore until new news
        if path is None:
            return Plan((), "idle")
        return Plan(path.waypoints, "explore", tuple(path.points[-1]))

    def plan_operator(self, t: float, operator: AgentView) -> Plan:
        """The risk-aware operator of :mod:`bodyguards.strategy.operator`."""
        return operator_step(operator, self.operator_params)
