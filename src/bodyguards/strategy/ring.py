"""Ring meetings between robots (``subsubsec:ring``, ``eq:meeting-point``, ``eq:tailing-plan``).

Robots keep a ring in index order: robot ``i`` meets only its predecessor and its successor.
A robot ``k`` that a neighbour has given up on (``gone``) leaves that neighbour's ring, which
closes around it: ``k - 1`` and ``k + 1`` become each other's neighbours. When two of them meet they
plan, from their merged map, one frontier each and their next meeting: a point on the path
between the two frontiers where the later of the two arrivals is earliest. The functions here
are pure: the same knowledge gives both robots the same meeting plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Collection, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.strategy.drive_path import drive_path


def _ring(robots: int, gone: Collection[int], keep: Sequence[int]) -> List[int]:
    """The robots of the ring in index order: all but ``gone``, and ``keep`` in any case."""
    return [k for k in range(robots) if k not in gone or k in keep]


def ring_neighbours(index: int, robots: int, gone: Collection[int] = ()) -> Tuple[int, ...]:
    """The robots that ``index`` meets: predecessor and successor (one peer with two in the ring).

    Args:
        index: the robot.
        robots: robots in the team.
        gone: robots left out of the ring (``index`` itself never is).
    """
    if not 0 <= index < robots:
        raise ValueError(f"index: {index} is not a robot of {robots}")
    ring = _ring(robots, gone, (index,))
    if len(ring) < 2:
        return ()
    k = ring.index(index)
    return tuple(sorted({ring[k - 1], ring[(k + 1) % len(ring)]}))


def is_predecessor(i: int, j: int, robots: int, gone: Collection[int] = ()) -> bool:
    """True when ``i`` comes right before ``j`` in the ring without ``gone`` (``i`` and ``j`` stay in it).

    With two robots in the ring the lower index is the predecessor.
    """
    ring = _ring(robots, gone, (i, j))
    if i not in ring or j not in ring:
        raise ValueError(f"robots {i} and {j}: not both robots of {robots}")
    if len(ring) == 2:
        return i < j
    return ring[(ring.index(i) + 1) % len(ring)] == j


@dataclass(frozen=True)
class MeetingPoint:
    """``eq:meeting-point``: where and when two robots meet next.

    Attributes:
        point: ``p+_ij`` [m].
        time: ``t+_ij = max(T_i, T_j)`` [s].
        arrival_i: ``T_i(p+)`` [s].
        arrival_j: ``T_j(p+)`` [s].
        index: position of the point on the path.
    """

    point: core.Point
    time: float
    arrival_i: float
    arrival_j: float
    index: int


def meeting_point(path: Sequence[core.Point], arrival_i: Callable[[int], float],
                  arrival_j: Callable[[int], float]) -> Optional[MeetingPoint]:
    """The point of ``path`` minimising the later of two arrivals (``eq:meeting-point``).

    Args:
        path: candidate points ``p`` in order.
        arrival_i: ``T_i`` as a function of the point's index [s] (inf if unreachable).
        arrival_j: ``T_j`` likewise.

    Returns:
        the best point (earliest index on ties), or None when no point is reachable by both.
    """
    best: Optional[MeetingPoint] = None
    for k, p in enumerate(path):
        ti, tj = arrival_i(k), arrival_j(k)
        later = max(ti, tj)
        if math.isfinite(later) and (best is None or later < best.time):
            best = MeetingPoint((float(p[0]), float(p[1])), later, ti, tj, k)
    return best


@dataclass(frozen=True)
class RingPlan:
    """The joint plan of a meeting of robots ``i`` and ``j``.

    Attributes:
        frontier_i: robot ``i``'s frontier ``f_i`` [m].
        frontier_j: robot ``j``'s frontier ``f_j`` [m].
        meeting: their next meeting ``c+_ij``.
        tail_i: ``eq:tailing-plan`` of robot ``i``: waypoints via ``f_i`` to ``p+`` [m].
        tail_j: the same for robot ``j``.
    """

    frontier_i: core.Point
    frontier_j: core.Point
    meeting: MeetingPoint
    tail_i: Tuple[core.Point, ...]
    tail_j: Tuple[core.Point, ...]


def plan_ring_meeting(t: float, nav: core.GridMap, start_i: core.Point, start_j: core.Point,
                      frontier_i: core.Point, frontier_j: core.Point, speed: float,
                      delay_i: float = 0.0, delay_j: float = 0.0) -> Optional[RingPlan]:
    """Next meeting of two robots that head for ``frontier_i`` and ``frontier_j``.

    A robot's arrival at a point ``p`` of the path between the two frontiers is the time to
    reach its frontier (after ``delay`` seconds spent on its other appointments first) plus
    the distance from there to ``p`` along that path, at ``speed``.

    Args:
        t: now [s].
        nav: the merged map ``M_ij`` robots drive on.
        start_i: where robot ``i`` sets off from (its next appointment's place) [m].
        start_j: the same for robot ``j`` [m].
        frontier_i: ``f_i`` [m].
        frontier_j: ``f_j`` [m].
        speed: robot speed [m/s], > 0.
        delay_i: time robot ``i`` needs before it can set off from ``start_i`` [s].
        delay_j: the same for robot ``j`` [s].
    """
    if not speed > 0:
        raise ValueError(f"speed: must be > 0, got {speed}")
    to_fi = core.astar(nav, start_i, frontier_i)
    to_fj = core.astar(nav, start_j, frontier_j)
    between = core.astar(nav, frontier_i, frontier_j)
    if not (to_fi.found and to_fj.found and between.found):
        return None
    pts = list(between.waypoints)
    steps = np.r_[0.0, np.cumsum(np.hypot(*np.diff(np.asarray(pts), axis=0).T))] if len(pts) > 1 else np.zeros(1)
    total = float(steps[-1])
    reach_i = t + delay_i + to_fi.length / speed
    reach_j = t + delay_j + to_fj.length / speed
    best = meeting_point(pts, lambda k: reach_i + steps[k] / speed, lambda k: reach_j + (total - steps[k]) / speed)
    if best is None:
        return None
    k = best.index
    # Each leg pulled straight on its own: f_i and p+ stay waypoints of the tail.
    tail_i = drive_path(nav, start_i, to_fi.waypoints) + drive_path(nav, to_fi.waypoints[-1], pts[1:k + 1])
    tail_j = drive_path(nav, start_j, to_fj.waypoints) + drive_path(nav, to_fj.waypoints[-1], pts[k:-1][::-1])
    return RingPlan(tuple(frontier_i), tuple(frontier_j), best, tail_i, tail_j)
