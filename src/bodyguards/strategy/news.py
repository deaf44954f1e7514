"""Whether a robot's news would move a waiting operator on.

An operator at its temporary goal waits for news (``eq:temporary-h-goal``); a robot's return
pays only if what it brings gives the operator a new temporary goal. The operator's map after
an exchange is modelled as what the robot gave it at their last exchange
(``memory["operator_view"]``) with the robot's known cells on top.
"""

from __future__ import annotations

import math

from bodyguards.agent.strategy_api import AgentView
from bodyguards.strategy.operator import OperatorParams, plan_operator
from bodyguards.strategy.via_estimate import merge_maps


def news_moves_operator(t: float, robot: AgentView, params: OperatorParams, estimate) -> bool:
    """True when the robot's map would send the operator, standing at its estimated position, elsewhere.

    Args:
        t: now [s].
        robot: the robot's view.
        params: the operator model.
        estimate: ``estimate_operator(robot, t)``: the operator's position, remaining path and
            arrival time; None before any news (then everything the robot knows is news).
    """
    view = robot.memory.get("operator_view")
    if estimate is None or view is None:
        return True
    position = estimate[0]
    merged = merge_maps(view, robot.knowledge.risk_view())
    decision = plan_operator(position, merged, robot.knowledge.adversary_list(), robot.params.goal, params)
    return bool(decision.path) and math.dist(decision.target, position) > 1.5 * merged.resolution
