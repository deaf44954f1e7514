"""The baselines of Table I as simulator strategies (``bodyguards run --method NAME``).

All of them run in the same simulator with the same sensing, speeds, communication model and
safety monitor as BodyGuards; only the named part changes:

- ``tare``, ``poi``, ``fsmp``: the robots' exploration (TARE-like, POI-like, FSMP-like
  re-implementations of the ideas); BodyGuards operator; ETC returns.
- ``etc``, ``ttc``: BodyGuards exploration and operator; event- or time-triggered returns.
- ``etc-literal``: ETC as the paper describes it, returning whenever the operator waits,
  without testing whether the news would move it.
- ``nprz``: BodyGuards without potential risk zones (``def:TEZ``) in the operator's safe map
  and in the robots' model of it.
"""

from __future__ import annotations

from typing import Callable, Dict, Optional

from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.baselines.fsmp import FsmpRobot
from bodyguards.strategy.baselines.poi import PoiRobot
from bodyguards.strategy.baselines.returns_policy import EventTriggeredRobot, TimeTriggeredRobot
from bodyguards.strategy.baselines.tare import TareRobot
from bodyguards.strategy.operator import OperatorParams, operator_step
from bodyguards.strategy.robot import BodyGuardsRobot


class BaselineStrategy:
    """A robot planner and the BodyGuards operator (``operator_step``) under a method name.

    Args:
        name: the method's name (``summary.json``'s ``method``).
        robot: plans every robot.
        operator: parameters of the operator strategy; the robots must model the same.
    """

    def __init__(self, name: str, robot: BodyGuardsRobot, operator: Optional[OperatorParams] = None):
        self.name = name
        self.robot = robot
        self.operator_params = operator or OperatorParams()
        if robot.operator_params != self.operator_params:
            raise ValueError(f"{name}: the robots model an operator with {robot.operator_params}, "
                             f"but the operator runs with {self.operator_params}")

    def plan_robot(self, t: float, robot: AgentView) -> Plan:
        """The robot's next plan at time ``t`` [s]."""
        return self.robot.plan(t, robot)

    def plan_operator(self, t: float, operator: AgentView) -> Plan:
        """``eq:temporary-h-goal`` and ``eq:operator-plan`` on the operator's safe map."""
        return operator_step(operator, self.operator_params)


def nprz_strategy() -> BaselineStrategy:
    """N-PRZ: BodyGuards whose operator, and the robots' model of it, ignore potential risk zones.

    Only known risk regions are unsafe; the operator walks up to the edge of its cleared map.
    A run in which it enters a risk region is a failure (``summary.json``'s ``success``).
    """
    blind = OperatorParams(potential_zones=False)
    return BaselineStrategy("nprz", BodyGuardsRobot(operator=blind), blind)


def ttc_strategy(period: float = 60.0) -> BaselineStrategy:
    """TTC: BodyGuards exploration and operator; a return every ``period`` [s] since the last contact."""
    return BaselineStrategy("ttc", TimeTriggeredRobot(period))


BASELINES: Dict[str, Callable[[], object]] = {
    "tare": lambda: BaselineStrategy("tare", TareRobot()),
    "poi": lambda: BaselineStrategy("poi", PoiRobot()),
    "fsmp": lambda: BaselineStrategy("fsmp", FsmpRobot()),
    "etc": lambda: BaselineStrategy("etc", EventTriggeredRobot()),
    "etc-literal": lambda: BaselineStrategy("etc-literal", EventTriggeredRobot(news_test=False)),
    "ttc": ttc_strategy,
    "nprz": nprz_strategy,
}
