"""One courier per news (E9 in docs/strategy.md): of robots in contact, one goes back.

Robots in contact have merged their knowledge: what one brings the operator, another would
bring again. The paper's robots decide their returns alone, so two robots that explored
together turned back together and explored together again. Here only the lowest-index robot
on its way to the operator goes (the lower index, as exploration's yield has it); the others
explore on.
"""

from __future__ import annotations

from typing import Optional

from bodyguards.agent.names import robot_index
from bodyguards.agent.strategy_api import COMING_BACK_MODES, AgentView
from bodyguards.strategy.robot_params import RobotParams


def courier(t: float, robot: AgentView, params: RobotParams) -> Optional[str]:
    """The robot of lower index in contact now that is on its way to the operator, if any.

    Args:
        t: now [s].
        robot: the robot deciding.
        params: its parameters (``one_courier`` off: always None; ``courier_heard``: how
            recently the peer's plan must have been heard [s]).
    """
    if not params.one_courier:
        return None
    for name, (heard, plan) in robot.peer_plans.items():
        if (name in robot.contacts and robot_index(name) < robot.index and plan.mode in COMING_BACK_MODES
                and t - heard <= params.courier_heard):
            return name
    return None
