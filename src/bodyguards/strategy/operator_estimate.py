"""A robot's estimate of the operator: where it is now, the rest of its plan, when it stops.

The operator walks the plan of the robot's latest news at its speed, or, once a return to that
estimate found nobody, the plan the robot predicts it made on the map it was given then.
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView


def _walk(start: core.Point, waypoints: Sequence[core.Point], distance: float) -> Tuple[core.Point, List[core.Point]]:
    """Where one ends after ``distance`` [m] along ``start`` -> waypoints, and what remains."""
    x, y = start
    rest = list(waypoints)
    while rest and distance > 0:
        tx, ty = rest[0]
        seg = math.hypot(tx - x, ty - y)
        if seg <= distance:
            x, y = tx, ty
            distance -= seg
            rest.pop(0)
        else:
            x += (tx - x) / seg * distance
            y += (ty - y) / seg * distance
            distance = 0.0
    return (x, y), rest


def estimate_operator(robot: AgentView, t: float) -> Optional[Tuple[core.Point, List[core.Point], float]]:
    """The operator's estimated position, remaining path and the time it reaches its target [s].

    The operator walks the plan of its latest news, or, once a return to that estimate found
    nobody, the plan the robot predicts it made on the map it was given then
    (``memory["operator_replan"]``, see :func:`~bodyguards.strategy.operator_search.predict_replan`).
    """
    news = robot.operator_news
    if news is None:
        return None
    speed = robot.params.operator_speed
    replan = robot.memory.get("operator_replan")
    waypoints = replan[1] if replan is not None and replan[0] == news.time else news.plan.waypoints
    position, rest = _walk(news.position, waypoints, speed * max(0.0, t - news.time))
    remaining = sum(math.dist(a, b) for a, b in zip([position, *rest[:-1]], rest))
    return position, rest, t + remaining / speed


def operator_waiting(robot: AgentView, t: float) -> bool:
    """True when the operator is estimated to have reached its temporary goal by time ``t`` [s]
    (and waits there for news); False without news of it."""
    estimate = estimate_operator(robot, t)
    return estimate is not None and estimate[2] <= t
