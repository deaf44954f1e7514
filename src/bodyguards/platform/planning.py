"""The navigator's planner: the footprint-inflated map, a search on it, and the path made followable.

:class:`InflatedPlanner` keeps the latest map and its inflation by the footprint
(:func:`~bodyguards.platform.footprint.inflate`) and answers ``(start, goal)`` requests
as :class:`~bodyguards.platform.navigation.GoalRun` asks them: a start inside the
inflation (the robot brushed a wall) moves to the nearest cell it may plan from, a goal
within the inflation of a wall snaps to the nearest reachable cell within ``goal_snap`` (a
goal inside an obstacle is refused), the search runs (the grid planner's ``plan_path`` in the
ROS node, the core's A* in tests), and the path is moved away from walls where there is room
(:func:`~bodyguards.platform.clearance.clear_path`), then starts at the robot and ends at
the goal itself when that lies in the path's last cell.
"""

from __future__ import annotations

import math
from typing import Callable, List, Optional, Sequence, Tuple

from bodyguards import core
from bodyguards.platform.clearance import clear_path
from bodyguards.platform.footprint import Footprint, inflate, nearest_passable

Point = Tuple[float, float]
# (start, goal) on the inflated map -> (path or None, why not)
Search = Callable[[Point, Point], Tuple[Optional[Sequence[Point]], str]]

CLEARANCE_MARGIN = 0.05  # [m] wanted beyond the footprint's circumscribed radius


def _fmt(p: Sequence[float]) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


class InflatedPlanner:
    """Plans for one robot on the latest map.

    Args:
        footprint: the robot's footprint.
        search: the search on the inflated map (:attr:`inflated`).
        inflation_radius: [m]; default the footprint's inscribed radius.
        goal_snap: how far a goal may move out of the inflation [m]; default the inflation
            radius plus one cell.
        traversal: ``UNKNOWN_FREE`` (move_base's ``allow_unknown``) or ``KNOWN_FREE``.
        clearance: wanted distance of the path from walls [m]; default the circumscribed
            radius plus 5 cm; 0: leave the path as searched.
    """

    def __init__(self, footprint: Footprint, search: Search, inflation_radius: Optional[float] = None,
                 goal_snap: Optional[float] = None, traversal: core.Traversal = core.Traversal.UNKNOWN_FREE,
                 clearance: Optional[float] = None):
        self.footprint = footprint
        self.search = search
        self.inflation_radius = footprint.inscribed_radius if inflation_radius is None else float(inflation_radius)
        if not (self.inflation_radius >= 0 and math.isfinite(self.inflation_radius)):
            raise ValueError(f"inflation_radius: must be >= 0 [m], got {inflation_radius!r}")
        self.goal_snap = goal_snap
        self.traversal = traversal
        self.clearance = footprint.circumscribed_radius + CLEARANCE_MARGIN if clearance is None else clearance
        self.raw: Optional[core.GridMap] = None
        self.inflated: Optional[core.GridMap] = None

    def set_map(self, raw: core.GridMap) -> core.GridMap:
        """Takes a new map; returns its inflation (what the search must plan on)."""
        inflated = inflate(raw, self.inflation_radius)
        self.raw, self.inflated = raw, inflated
        return inflated

    def __call__(self, start: Point, goal: Point) -> Tuple[Optional[List[Point]], str]:
        """A path from ``start`` to ``goal`` [m], or ``(None, why)``."""
        raw, inflated = self.raw, self.inflated
        if raw is None or inflated is None:
            return None, "no map yet"
        res = raw.resolution
        s = nearest_passable(raw, inflated, start, self.footprint.circumscribed_radius + res, self.traversal) or start
        g = goal
        if raw.contains(goal):
            gx, gy = raw.cell_of(goal)
            if raw.data[gy, gx] >= raw.occupied_threshold:
                return None, f"the goal {_fmt(goal)} is in an obstacle"
            snap = self.inflation_radius + res if self.goal_snap is None else self.goal_snap
            snapped = nearest_passable(raw, inflated, goal, snap, self.traversal)
            if snapped is None:
                return None, (f"the goal {_fmt(goal)} is within {self.inflation_radius:.2f} m of an obstacle, "
                              f"with no cell the robot fits in within {snap:.2f} m")
            g = snapped
        path, message = self.search(s, g)
        if path is None or len(path) == 0:
            return None, message or "no path"
        points = [(float(p[0]), float(p[1])) for p in path]
        if raw.contains(points[-1]) and raw.contains(g) and raw.cell_of(points[-1]) == raw.cell_of(g):
            points[-1] = g
        if s != start:
            points.insert(0, (float(start[0]), float(start[1])))
        else:
            points[0] = (float(start[0]), float(start[1]))
        if self.clearance > 0:
            points = clear_path(raw, inflated, points, self.clearance, self.traversal)
        return points, ""
