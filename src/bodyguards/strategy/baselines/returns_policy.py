"""Return policies of the ETC and TTC baselines: when a robot turns back to the operator.

Both keep BodyGuards exploration (``eq:next-frontier``) and replace the return-event
optimisation (``eq:sub-problem``) by a fixed trigger:

- ETC (event-triggered): return only when the operator is estimated to be waiting at its
  temporary goal and the robot has news for it that would move it on: by ``eq:temporary-h-goal``
  on the operator's map after an exchange (what the robot gave it last time, merged with the
  robot's map now), the operator would leave the spot. Without that test a robot whose news
  does not help the operator (coverage exploration elsewhere) comes back again and again to an
  operator that stays put; with it, news is checked at most every ``RobotParams.return_period``.
- ETC-literal: ETC as the paper describes it: return whenever the operator is estimated to be
  waiting at its temporary goal and the robot has news, without the test.
- TTC (time-triggered): return every ``period`` seconds since the last exchange with the
  operator, when the robot has news.

Either way the robot goes to the operator's temporary goal, the end of the plan it last heard,
where the operator stops and waits, and then waits there as BodyGuards robots do
(``RobotParams.meeting_timeout``).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Optional

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.drive_path import drive_path
from bodyguards.strategy.news import news_moves_operator
from bodyguards.strategy.operator import OperatorParams
from bodyguards.strategy.operator_estimate import estimate_operator, operator_waiting
from bodyguards.strategy.returns import ReturnParams
from bodyguards.strategy.robot import RETURN_BY_NEWS, BodyGuardsRobot, RobotParams

RETURN_BY_TIMER = "timer"  # ``memory["return_rule"]`` of a TTC return


def deciding_alone(params: Optional[RobotParams]) -> RobotParams:
    """``params`` for a baseline robot: it decides its returns alone, as the paper's robots do
    (BodyGuards' ``one_courier`` coordination is off)."""
    return replace(params or RobotParams(), one_courier=False)


def has_news(robot: AgentView) -> bool:
    """True when the robot may return: it heard from the operator and knows more than it told.

    News that already led to a fruitless return (nobody came, ``memory["stale_news"]``)
    does not count until newer news of the operator arrives.
    """
    news = robot.operator_news
    if news is None or robot.memory.get("stale_news") == news.time:
        return False
    return robot.knowledge.version != robot.memory.get("shared_version")


def return_to_temporary_goal(t: float, robot: AgentView, rule: str) -> Optional[Plan]:
    """A return plan to the operator's estimated temporary goal, or None without a known way.

    Records the expected arrival as ``memory["meeting_time"]``, from which the robot waits
    there for ``meeting_timeout``, and ``rule`` as ``memory["return_rule"]``.
    """
    estimate = estimate_operator(robot, t)
    if estimate is None:
        return None
    position, rest, _ = estimate
    target = rest[-1] if rest else position
    grid = robot.knowledge.grid
    if not grid.contains(target):
        return None
    leg = core.astar(grid, robot.position, target)
    if not leg.found:
        return None
    robot.memory["meeting_time"] = t + leg.length / robot.params.robot_speed
    robot.memory["return_rule"] = rule
    return Plan(drive_path(grid, robot.position, leg.waypoints), "return", target)


class EventTriggeredRobot(BodyGuardsRobot):
    """ETC: BodyGuards exploration; returns only to an operator waiting at its temporary goal.

    The operator model of the news test is ``operator`` (its potential risk zones, cluster
    size, holes), as in the BodyGuards return optimisation.

    Args:
        news_test: return only with news that would move the operator on; off, any news
            counts (``etc-literal``, the paper's ETC).
    """

    def __init__(self, params: Optional[RobotParams] = None, return_params: Optional[ReturnParams] = None,
                 news_test: bool = True, operator: Optional[OperatorParams] = None):
        super().__init__(deciding_alone(params), return_params, operator)
        self.news_test = news_test

    def _maybe_return(self, t: float, robot: AgentView, explore: Plan, postpone: Optional[str] = None) -> Plan:
        """``explore``, or a return once the operator waits and the robot has news that moves it."""
        mem = robot.memory
        if not (has_news(robot) and operator_waiting(robot, t)):
            return explore
        if not self.news_test:
            back = return_to_temporary_goal(t, robot, RETURN_BY_NEWS)
            return back if back is not None else explore
        if mem.get("etc_checked_version") == robot.knowledge.version:
            return explore  # this knowledge was found not to move the operator
        if t < mem.get("etc_next_check", -math.inf) and explore.mode != "idle":
            return explore
        mem["etc_next_check"] = t + self.params.return_period
        mem["etc_checked_version"] = robot.knowledge.version
        if not news_moves_operator(t, robot, self.operator_params, estimate_operator(robot, t)):
            return explore
        back = return_to_temporary_goal(t, robot, RETURN_BY_NEWS)
        return back if back is not None else explore


class TimeTriggeredRobot(BodyGuardsRobot):
    """TTC: BodyGuards exploration; returns every ``period`` seconds since the last operator contact.

    Args:
        period: time between returns [s], > 0; counted from the robot's own last exchange
            with the operator.
        params: robot parameters.
    """

    def __init__(self, period: float = 60.0, params: Optional[RobotParams] = None):
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period: must be a finite number > 0 [s], got {period!r}")
        super().__init__(deciding_alone(params))
        self.period = period

    def _maybe_return(self, t: float, robot: AgentView, explore: Plan, postpone: Optional[str] = None) -> Plan:
        """``explore``, or a return once ``period`` has passed since the last contact, with news."""
        if t - robot.last_operator_contact < self.period or not has_news(robot):
            return explore
        back = return_to_temporary_goal(t, robot, RETURN_BY_TIMER)
        return back if back is not None else explore
