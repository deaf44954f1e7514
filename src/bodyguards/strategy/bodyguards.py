"""The BodyGuards method as a simulator strategy (``--method bodyguards``)."""

from __future__ import annotations

from typing import Optional

from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.operator import OperatorParams, operator_step
from bodyguards.strategy.returns import ReturnParams
from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams


class BodyGuardsStrategy:
    """Risk-aware operator and dual-mode robots with optimised return events.

    Robots that meet exchange maps, adversaries and plans whenever ``eq:com`` holds. Planned
    ring meetings (``subsubsec:ring``) are ``RobotParams.ring`` (``--method bodyguards-ring``),
    off by default: as measured (docs/strategy.md), they do not yet pay.
    """

    name = "bodyguards"

    def __init__(self, robot: Optional[RobotParams] = None, operator: Optional[OperatorParams] = None,
                 returns: Optional[ReturnParams] = None):
        self.operator_params = operator or OperatorParams()
        self.robot = BodyGuardsRobot(robot or RobotParams(), returns or ReturnParams(), self.operator_params)

    def plan_robot(self, t: float, robot: AgentView) -> Plan:
        """Exploration or a return event (``eq:next-frontier``, ``eq:sub-problem``)."""
        return self.robot.plan(t, robot)

    def plan_operator(self, t: float, operator: AgentView) -> Plan:
        """``eq:temporary-h-goal`` and ``eq:operator-plan``."""
        return operator_step(operator, self.operator_params)
