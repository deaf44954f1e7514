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
from bodyguards.strategy.holes import pocket_zones


def frontier_gap(grid: core.GridMap, frontier: core.Frontier, point: core.Point) -> float:
    """Distance [m] from ``point`` to the nearest cell of ``frontier``."""
    centers = frontier.centers(grid)
    return float(np.min(np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1])))


def operator_blocker(view: core.GridMap, adversaries: Sequence[core.Adversary], operator: core.Point,
                     goal: core.Point, risk_range: float, sample_step: float, min_cluster_size: int
                     ) -> Optional[core.Point]:
    """Where a potential risk zone first cuts the operator's best route to ``p_G``, if one does.

    The route is the shortest way from the operator to the goal on ``view`` (the robot's map,
    which the operator holds after a return) with unknown space and potential risk zones
    counted free and known risk regions blocked: the path of ``chi`` were no zone in the way,
    except that unknown cells cost as much as free ones here (A* takes no
    ``OperatorParams.unknown_cost``), so with a weight above 1 the operator may prefer another.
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


def unfill_blocking_pockets(view: core.GridMap, targets: core.GridMap, adversaries: Sequence[core.Adversary],
                            operator: core.Point, goal: core.Point, risk_range: float) -> core.GridMap:
    """``targets`` (``view`` with its pockets filled) with the pockets that stop the operator unfilled.

    The operator treats a filled pocket as a place an adversary may hide
    (:func:`~bodyguards.strategy.holes.pocket_zones`). Where such a zone cuts the operator's
    best route (as in :func:`operator_blocker`, before the route goes on into open unknown
    space), the pocket must be seen: it becomes a frontier to explore again. Other pockets stay
    filled, so that robots do not chase every corner their sensor grazed.
    """
    pockets = targets.data != view.data
    if not pockets.any() or not view.contains(operator) or not view.contains(goal):
        return targets
    risk = core.risk_regions(view, adversaries) if adversaries else None
    route = core.astar(view, operator, goal, core.Traversal.UNKNOWN_FREE, blocked=risk)
    if not route.found:
        return targets
    xs, ys = route.cells[:, 0], route.cells[:, 1]
    open_unknown = np.flatnonzero((view.data[ys, xs] < 0) & ~pockets[ys, xs])
    end = int(open_unknown[0]) if open_unknown.size else len(xs)
    if end == 0:
        return targets
    walked = route.points[:end]
    cells = np.argwhere(pockets)[:, ::-1]  # (x, y)
    centers = view.centers_of(cells)
    gaps = np.hypot(centers[:, None, 0] - walked[None, :, 0], centers[:, None, 1] - walked[None, :, 1])
    near = cells[(gaps <= risk_range).any(axis=1)]
    if not len(near):
        return targets
    candidate = targets.data.copy()
    candidate[near[:, 1], near[:, 0]] = view.data[near[:, 1], near[:, 0]]
    zones = pocket_zones(view, targets.with_data(candidate), risk_range)
    hit = zones[ys[:end], xs[:end]]
    if not hit.any():
        return targets
    cut = walked[hit]
    gaps = np.hypot(centers[:, None, 0] - cut[None, :, 0], centers[:, None, 1] - cut[None, :, 1])
    seen = cells[(gaps <= risk_range).any(axis=1)]
    data = targets.data.copy()
    data[seen[:, 1], seen[:, 0]] = view.data[seen[:, 1], seen[:, 0]]
    return targets.with_data(data)


def nearest_frontier_cell(grid: core.GridMap, frontier: core.Frontier, point: core.Point,
                  avoid: Sequence[core.Point] = (), radius: float = 0.0) -> Optional[core.Point]:
    """The centre of ``frontier``'s cell nearest to ``point`` [m], of those farther than
    ``radius`` [m] from every point of ``avoid``; None if there is none."""
    centers = frontier.centers(grid)
    if len(avoid):
        a = np.asarray(avoid, dtype=float)
        gaps = np.hypot(centers[:, None, 0] - a[None, :, 0], centers[:, None, 1] - a[None, :, 1])
        centers = centers[(gaps > radius).all(axis=1)]
    if not len(centers):
        return None
    k = int(np.argmin(np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1])))
    return float(centers[k, 0]), float(centers[k, 1])
