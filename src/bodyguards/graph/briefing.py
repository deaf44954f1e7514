"""The mission briefing every agent shares: goal, speeds, ranges, team size (no ground truth).

In simulation the sim node publishes it on the parameter server (``/mission``) once it has
loaded the mission; on hardware a config file does. Nodes read it from there.
"""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Dict, Mapping

from bodyguards import core
from bodyguards.agent.strategy_api import POSITIVE_MISSION_VALUES, MissionParams

_NUMBERS = (*POSITIVE_MISSION_VALUES, "pose_error")  # MissionParams checks each one's range
_KEYS = ("goal", *_NUMBERS, "robots")


def to_dict(params: MissionParams) -> Dict[str, Any]:
    """The briefing as plain values (``goal`` as ``[x, y]``; ``comm_range`` ``inf`` as the string "inf")."""
    out = asdict(params)
    out["goal"] = [float(params.goal[0]), float(params.goal[1])]
    if math.isinf(params.comm_range):
        out["comm_range"] = "inf"
    return out


def from_dict(values: Mapping[str, Any]) -> MissionParams:
    """A briefing from plain values, as :func:`to_dict` writes them.

    ``goal`` is required; a value left out takes :class:`MissionParams`' default.

    Raises:
        ValueError: naming the key that is missing, unknown or out of range.
    """
    unknown = sorted(set(values) - set(_KEYS))
    if unknown:
        raise ValueError(f"{unknown[0]}: unknown key (expected {', '.join(_KEYS)})")
    if "goal" not in values:
        raise ValueError("goal: missing")
    goal = values["goal"]
    if not isinstance(goal, (list, tuple)) or len(goal) != 2:
        raise ValueError(f"goal: expected [x, y] in metres, got {goal!r}")
    try:
        gx, gy = (float(v) for v in goal)
    except (TypeError, ValueError):
        raise ValueError(f"goal: expected [x, y] in metres, got {goal!r}") from None
    numbers = {}
    for key in _NUMBERS:
        if key not in values:
            continue
        raw = values[key]
        if isinstance(raw, bool):
            raise ValueError(f"{key}: expected a number, got {raw!r}")
        try:
            numbers[key] = math.inf if isinstance(raw, str) and raw.strip().lower() in ("inf", ".inf") else float(raw)
        except (TypeError, ValueError):
            raise ValueError(f"{key}: expected a number, got {raw!r}") from None
    extra = {"robots": values["robots"]} if "robots" in values else {}
    return MissionParams(goal=(gx, gy), **numbers, **extra)


def in_frame(params: MissionParams, goal: core.Point) -> MissionParams:
    """The same briefing with the goal [m] given in another agent's frame."""
    return replace(params, goal=(float(goal[0]), float(goal[1])))


def resolve_mission(mission: str, worlds: Path) -> Path:
    """A mission file: ``mission`` itself if it is a file, else ``worlds/<mission>.yaml``.

    Raises:
        FileNotFoundError: naming both places looked at.
    """
    path = Path(mission).expanduser()
    if path.is_file():
        return path
    candidate = Path(worlds) / f"{mission}.yaml"
    if candidate.is_file():
        return candidate
    raise FileNotFoundError(f"mission {mission!r}: neither a file nor {candidate}")
