"""Following a plan with a navigation stack: what is left of it, and the next goal to send.

Strategies plan polylines (A* cell centres for robots); ``move_base`` takes one goal at a
time. A robot sends the plan's next real corner (Douglas-Peucker on the remaining path) and
moves on to the one after shortly before reaching it, so it does not stop at every cell.
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core


def _segment_distance(p: core.Point, a: core.Point, b: core.Point) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    if length2 <= 0.0:
        return math.dist(p, a)
    s = max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - (ax + s * dx), p[1] - (ay + s * dy))


def remaining(waypoints: Sequence[core.Point], position: core.Point, tolerance: float,
              window: float = 2.0) -> Tuple[core.Point, ...]:
    """The waypoints still ahead of an agent at ``position`` [m].

    The agent is on the leg nearest to it among the legs that start within ``window`` [m]
    along the path (earliest on ties): a path that comes back past the agent later, as a
    return plan does, is not cut short. Waypoints before that leg are behind it; the last
    waypoint is done once within ``tolerance`` [m].
    """
    points = list(waypoints)
    if not points:
        return ()
    if len(points) == 1:
        return () if math.dist(points[0], position) <= tolerance else tuple(points)
    legs = []
    along = 0.0
    for k in range(len(points) - 1):
        if k > 0 and along > window:
            break
        legs.append(_segment_distance(position, points[k], points[k + 1]))
        along += math.dist(points[k], points[k + 1])
    nearest = min(range(len(legs)), key=lambda k: (legs[k], k))
    start_distance = math.dist(position, points[0])
    if start_distance > tolerance and start_distance <= legs[nearest] + 1e-9:
        return tuple(points)  # not yet at the start of the path
    rest = points[nearest + 1:]
    if len(rest) == 1 and math.dist(rest[0], position) <= tolerance:
        return ()
    return tuple(rest)


def corners(points: Sequence[core.Point], tolerance: float) -> List[int]:
    """Indices of the points Douglas-Peucker keeps at ``tolerance`` [m] (first and last included)."""
    n = len(points)
    if n <= 2:
        return list(range(n))
    a = np.asarray(points, dtype=np.float64)
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        worst, index = -1.0, -1
        for k in range(i + 1, j):
            d = _segment_distance(tuple(a[k]), tuple(a[i]), tuple(a[j]))
            if d > worst:
                worst, index = d, k
        if worst > tolerance:
            keep[index] = True
            stack.append((i, index))
            stack.append((index, j))
    return [int(k) for k in np.flatnonzero(keep)]


def next_goal(position: core.Point, waypoints: Sequence[core.Point], current: Optional[core.Point],
              tolerance: float, lookahead: float) -> Optional[core.Point]:
    """The goal to hand the navigation stack, or None to stop.

    Args:
        position: the agent's position [m].
        waypoints: what remains of its plan [m].
        current: the goal it is driving to, if any; kept while still ahead and farther
            than ``lookahead``.
        tolerance: Douglas-Peucker tolerance [m]: waypoints this close to a straight leg
            are not corners.
        lookahead: [m] switch to the following corner when this close to the current one.
    """
    if not waypoints:
        return None
    points = [position, *waypoints]
    keep = corners(points, tolerance)[1:]
    goals = [points[k] for k in keep]
    if current is not None and any(math.dist(current, g) < 1e-6 for g in goals):
        k = next(i for i, g in enumerate(goals) if math.dist(current, g) < 1e-6)
        if math.dist(position, current) > lookahead or k == len(goals) - 1:
            return current
        return goals[k + 1]
    goal = goals[0]
    if math.dist(position, goal) <= lookahead and len(goals) > 1:
        return goals[1]
    return goal


RESEND_AFTER_S = 5.0  # [s] an agent standing this long on a plan that walks is sent the plan again


class StandingWatch:
    """When to send a plan that walks again: its walker has stood on one spot for ``after`` [s]
    although the plan still has waypoints (it lost or could not take the path it was sent).

    A node sends a plan only when it changes; a walker that stopped (a simulated operator that
    bumped into a wall's end, a tablet that missed a message) then stands for good, while the
    node, and every robot it tells, thinks it walking.

    Args:
        after: [s], > 0.
        still: moves shorter than this [m] count as standing.
    """

    def __init__(self, after: float = RESEND_AFTER_S, still: float = 0.05):
        if not (math.isfinite(after) and after > 0):
            raise ValueError(f"after: must be a finite time > 0 [s], got {after!r}")
        self.after = after
        self.still = still
        self._spot: Optional[core.Point] = None
        self._since = 0.0

    def due(self, t: float, position: Optional[core.Point], walking: bool) -> bool:
        """True, at most once per ``after``, while the walker stands at ``position`` at time
        ``t`` [s] with a plan that walks (``walking``)."""
        if not walking or position is None:
            self._spot = None
            return False
        if self._spot is None or math.dist(position, self._spot) > self.still:
            self._spot, self._since = position, t
            return False
        if t - self._since >= self.after:
            self._since = t
            return True
        return False
