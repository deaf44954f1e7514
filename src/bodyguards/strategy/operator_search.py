"""Looking for the operator: what a robot with news does once its estimate found nobody.

A return goes to where the robot expects the operator (``operator_estimate``); when nobody is
there the news is *stale* and the robot explores again. With nothing left to explore, a robot
that still holds what the operator lacks would stand idle for good, and the operator, waiting
for that news, with it (seen in the ROS graph with one robot left: 700 s, 2 m apart behind a
wall). So an idle robot with news searches: it visits, in turn, the places the operator may
be waiting at (the predicted replan's end, the temporary goal of its news, where the news saw
it, the corners of its path), then sweeps the known free space the operator can have walked
to since (``sweep_places``), and begins again when all were visited. The sweep is what makes
the search end: the operator may have moved on news of another robot that this one never
heard of, and then none of the likely places is where it waits.
"""

from __future__ import annotations

import math
from typing import Iterator, List, Optional

import numpy as np

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.drive_path import drive_path
from bodyguards.strategy.operator import OperatorParams, plan_operator

SEARCH = "search"  # ``memory["return_rule"]`` of a return that is a search
SEEN_M = 1.0  # a place within this distance [m] of one already searched counts as searched
SWEEP_MAX_M = 4.0  # [m] the sweep's places are at most this far apart (the radio's range if shorter)


def search_places(robot: AgentView) -> List[core.Point]:
    """Where the operator may be waiting, most likely first, by its latest news."""
    news = robot.operator_news
    if news is None:
        return []
    places: List[core.Point] = []
    replan = robot.memory.get("operator_replan")
    if replan is not None and replan[0] == news.time and replan[1]:
        places.append(tuple(replan[1][-1]))
    if news.plan.target is not None:
        places.append(tuple(news.plan.target))
    places.append(tuple(news.position))
    places.extend(tuple(p) for p in reversed(news.plan.waypoints))
    unique: List[core.Point] = []
    for p in places:
        if all(math.dist(p, q) > SEEN_M for q in unique):
            unique.append(p)
    return unique


def predict_replan(robot: AgentView, operator: OperatorParams) -> bool:
    """After a return found nobody: the operator's plan on the map it was given, if new.

    The operator's news was sent before it heard the robot's, so it tells the plan the
    operator had before; with the robot's map it may well have gone elsewhere (a new
    temporary goal), and waits there for news. The operator's map is modelled as
    ``memory["operator_view"]``, its planning by ``operator`` (the operator strategy's
    parameters). Each news gets one such prediction: True when the robot should try again on
    it (``memory["operator_replan"]``), False when the news is stale.
    """
    mem, news = robot.memory, robot.operator_news
    if news is None or "operator_view" not in mem or mem.get("operator_replan", (None,))[0] == news.time:
        return False
    decision = plan_operator(news.position, mem["operator_view"], mem["operator_adversaries"], robot.params.goal,
                             operator)
    before = news.plan.target if news.plan.target is not None else news.position
    if not decision.path or math.dist(decision.target, before) <= 1.5 * robot.knowledge.grid.resolution:
        return False
    mem["operator_replan"] = (news.time, tuple(decision.path))
    mem["next_return_check"] = -math.inf  # look again now, with the new estimate
    mem.pop("checked_version", None)
    return True


def sweep_places(robot: AgentView) -> List[core.Point]:
    """Places that cover the known free space of the robot's map reachable from where the news
    saw the operator: the map cut into squares as wide as the radio's range (at most
    ``SWEEP_MAX_M``), in each the reachable cell nearest to where the news saw the operator,
    the nearest squares first. Empty when that point is off the map or not known free.

    The operator only walks known free space, so wherever it waits is in one of the squares,
    and a robot at its place is within the radio's range of most of it.
    """
    news = robot.operator_news
    grid = robot.knowledge.grid
    if news is None or not grid.contains(news.position):
        return []
    field = core.distance_field(grid, news.position)
    ys, xs = np.nonzero(np.isfinite(field))
    if xs.size == 0:
        return []
    side = max(1, int(min(robot.params.comm_range, SWEEP_MAX_M) / grid.resolution))
    square = (ys // side) * (grid.width // side + 1) + xs // side
    order = np.lexsort((field[ys, xs], square))  # by square, nearest first within each
    first = order[np.r_[True, square[order][1:] != square[order][:-1]]]
    first = first[np.argsort(field[ys[first], xs[first]], kind="stable")]
    return [grid.center_of((int(xs[k]), int(ys[k]))) for k in first]


def _places(robot: AgentView) -> Iterator[core.Point]:
    """The likely places, then the sweep's that are not one of them: the sweep's field is
    computed only once a search gets past the likely places."""
    likely = search_places(robot)
    yield from likely
    yield from (p for p in sweep_places(robot) if all(math.dist(p, q) > SEEN_M for q in likely))


def search_plan(robot: AgentView) -> Optional[Plan]:
    """A return to the next place not yet searched for this news; None when none is reachable.

    The places searched are ``memory["searched"]`` (with the news they were searched for); a
    newer news starts the search again.
    """
    news = robot.operator_news
    if news is None:
        return None
    mem = robot.memory
    searched = mem.get("searched")
    if searched is None or searched[0] != news.time:
        searched = mem["searched"] = (news.time, [])
    for _ in range(2):  # the second round begins again once every place was searched
        for place in _places(robot):
            if any(math.dist(place, q) <= SEEN_M for q in searched[1]):
                continue
            searched[1].append(place)
            if not robot.knowledge.grid.contains(place):
                continue
            path = core.astar(robot.knowledge.grid, robot.position, place)
            if path.found:
                mem["meeting_time"] = -math.inf  # no appointment: on arrival, give up at once
                mem["return_rule"] = SEARCH
                return Plan(drive_path(robot.knowledge.grid, robot.position, path.waypoints), "return", place)
        searched[1].clear()
    return None


def back_to_start(robot: AgentView) -> Optional[Plan]:
    """A robot that never heard the operator and has nothing left to explore goes back to
    where it started (``memory["start"]``), beside the operator's start, where an operator
    without news waits; None when it is there or cannot get there.

    Over a lossy radio the first exchanges can all be lost before the robot drives off
    (the ROS graph: the relay's clock not started yet, 30 % loss); without news the robot
    would never come back, and the operator would wait at the start for good.
    """
    start = robot.memory.get("start")
    if start is None or math.dist(start, robot.position) < 1.0:
        return None
    path = core.astar(robot.knowledge.grid, robot.position, start)
    if not path.found:
        return None
    robot.memory["meeting_time"] = -math.inf  # no appointment: on arrival, give up at once
    robot.memory["return_rule"] = SEARCH
    return Plan(drive_path(robot.knowledge.grid, robot.position, path.waypoints), "return", start)
