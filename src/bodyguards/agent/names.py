"""Agents' names: ``operator`` and ``robot_<i>``, made and read in this one place."""

from __future__ import annotations

import re

OPERATOR = "operator"
_AGENT = re.compile(r"^(operator|robot_[0-9]+)$")


def robot_name(index: int) -> str:
    """``robot_<index>``."""
    return f"robot_{int(index)}"


def is_agent(name: str) -> bool:
    """True for ``operator`` and ``robot_<i>``."""
    return bool(_AGENT.match(name))


def robot_index(name: str) -> int:
    """The ``i`` of ``robot_<i>``; -1 for the operator.

    Raises:
        ValueError: naming the name when it is neither.
    """
    if name == OPERATOR:
        return -1
    if not is_agent(name):
        raise ValueError(f"name: expected 'operator' or 'robot_<i>', got {name!r}")
    return int(name.rsplit("_", 1)[1])
