"""Communication events: when a contact is a new one, and what kind it is.

Radios flicker at the edge of range, so a contact counts as a new event only after the pair
has been apart for longer than the event gap. The embedded simulator and the ROS graph's relay
both count events by this one rule.
"""

from __future__ import annotations

import math
from typing import Dict, Sequence, Tuple

from bodyguards.agent.names import OPERATOR
from bodyguards.agent.schedule import EVENT_GAP_S
from bodyguards.agent.strategy_api import COMING_BACK_MODES

MEETING = "meeting"  # two robots
RETURN = "return"  # a robot and the operator
CONTACT = "contact"  # the rule of a return event whose robot was not on its way back
EVENT_KINDS = (MEETING, RETURN)


def event_kind(agents: Sequence[str]) -> str:
    """``"return"`` when the operator is one of ``agents``, else ``"meeting"``."""
    return RETURN if OPERATOR in agents else MEETING


def return_rule(mode: str, memory: Dict) -> str:
    """Why a robot in plan ``mode`` that meets the operator came (``return_events_by_rule``):
    its strategy's ``memory["return_rule"]`` while returning or waiting for it, else
    ``"contact"`` (it came by while exploring, or at the start)."""
    return memory.get("return_rule", CONTACT) if mode in COMING_BACK_MODES else CONTACT


class ContactClock:
    """The last contact of each pair of agents, and whether a contact now starts a new event."""

    def __init__(self, gap: float = EVENT_GAP_S):
        """Args: gap: [s] apart before a contact is a new event, >= 0."""
        if not gap >= 0:
            raise ValueError(f"event_gap: must be >= 0 [s], got {gap!r}")
        self.gap = gap
        self._last: Dict[Tuple[str, str], float] = {}

    def contact(self, pair: Tuple[str, str], t: float) -> bool:
        """Records that ``pair`` is in contact at ``t`` [s]; True when that starts a new event."""
        new = t - self._last.get(pair, -math.inf) > self.gap
        self._last[pair] = t
        return new
