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
from bodyguards.agent.strategy_api import MissionParams

_POSITIVE = ("robot_speed", "turn_rate", "operator_speed", "sensor_range", "detection_range", "comm_range",
             "replan_period")


def to_dict(params: MissionParams) -> Dict[str, Any]:
    """The briefing as plain values (``goal`` as ``[x, y]``; ``comm_range`` ``inf`` as the string "inf")."""
    out = asdict(params)
    out["goal"] = [float(params.goal[0]), float(params.goal[1])]
    if math.isinf(params.comm_range):
        out["comm_range"] = "inf"
    return out


def from_dict(values: Mapping[str, Any]) -> MissionParams:
    """A briefing from plain values, as :func:`to_dict` writes them.

    Raises:
        ValueError: naming the key that is missing or out of range.
    """
    try:
        goal = values["goal"]
        gx, gy = (float(v) for v in goal)
    except KeyError:
        raise ValueError("goal: missing") from None
    except (TypeError, ValueError):
        raise ValueError(f"goal: expected [x, y] in metres, got {values.get('goal')!r}") from None
    numbers = {}
    for key in _POSITIVE:
        if key not in values:
            raise ValueError(f"{key}: missing")
        raw = values[key]
        try:
            number = math.inf if isinstance(raw, str) and raw.strip().lower() in ("inf", ".inf") else float(raw)
        except (TypeError, ValueError):
            raise ValueError(f"{key}: expected a number, got {raw!r}") from None
        if not number > 0 or math.isnan(number) or (math.isinf(number) and key != "comm_range"):
            raise ValueError(f"{key}: must be a positive number, got {raw!r}")
        numbers[key] = number
    robots = values.get("robots", 1)
    if isinstance(robots, bool) or not isinstance(robots, int) or robots < 1:
        raise ValueError(f"robots: expected a whole number >= 1, got {robots!r}")
    if not (math.isfinite(gx) and math.isfinite(gy)):
        raise ValueError(f"goal: not finite ({gx}, {gy})")
    return MissionParams(goal=(gx, gy), robots=robots, **numbers)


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
