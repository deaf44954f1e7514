"""Where potential risk zones stop the operator: the frontier a robot should clear first.

The operator walks only its safe map (``eq:map-update``), which ends some metres short of every
frontier (``def:TEZ``). A robot that explores the frontier with the best ``eq:next-frontier``
cost may leave in place the zone that actually stops the operator: one spilling from a side
opening across the operator's way, or the one ahead of it. :func:`operator_blocker` finds
that zone on the operator's best route.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from bodyguards import core


def frontier_gap(grid: core.GridMap, frontier: core.Frontier, point: core.Point) -> float:
    """Distance [m] from ``point`` to the nearest cell of ``frontier``."""
    centers = grid.centers_of(frontier.cells)
    return float(np.min(np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1])))


def operator_blocker(view: core.GridMap, adversaries: Sequence[core.Adversary], operator: core.Point,
                     goal: core.Point, risk_range: float, sample_step: float, min_cluster_size: int
                     ) -> Optional[core.Point]:
    """Where a potential risk zone first cuts the operator's best route to ``p_G``, if one does.

    The route is the shortest way from the operator to the goal on ``view`` (the robot's map,
    which the operator holds after a return) with unknown space and potential risk zones
    counted free and known risk regions blocked: the path of ``chi`` were no zone in the way.
    Walking it from the operator, the operator's safe map (``eq:map-update``) ends where the
    route enters a potential risk zone: that of the frontier where the route goes on into
    unknown space, or that of a frontier beside the route. That first zone cell is returned:
    the operator will stop there whatever else the robots explore. None when the route is
    safe up to unknown space, or when there is no route.
    """
    safe = core.safe_map(view, adversaries, risk_range=risk_range, sample_step=sample_step,
                         min_cluster_size=min_cluster_size)
    if not view.contains(operator) or not view.contains(goal):
        return None
    route = core.astar(view, operator, goal, core.Traversal.UNKNOWN_FREE, blocked=safe.risk)
    if not route.found:
        return None
    xs, ys = route.cells[:, 0], route.cells[:, 1]
    unknown = view.data[ys, xs] < 0
    stops = np.flatnonzero(unknown | safe.zones[ys, xs])
    if not stops.size or unknown[stops[0]]:
        return None  # safe all the way, or unknown first
    x, y = route.points[stops[0]]
    return float(x), float(y)


def nearest_frontier_cell(grid: core.GridMap, frontier: core.Frontier, point: core.Point,
                  avoid: Sequence[core.Point] = (), radius: float = 0.0) -> Optional[core.Point]:
    """The centre of ``frontier``'s cell nearest to ``point`` [m], of those farther than
    ``radius`` [m] from every point of ``avoid``; None if there is none."""
    centers = grid.centers_of(frontier.cells)
    if len(avoid):
        a = np.asarray(avoid, dtype=float)
        gaps = np.hypot(centers[:, None, 0] - a[None, :, 0], centers[:, None, 1] - a[None, :, 1])
        centers = centers[(gaps > radius).all(axis=1)]
    if not len(centers):
        return None
    k = int(np.argmin(np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1])))
    return float(centers[k, 0]), float(centers[k, 1])
