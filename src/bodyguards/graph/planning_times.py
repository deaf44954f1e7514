"""Planner call durations of the agent nodes, for a ROS run's ``summary.json`` (``planning_ms``).

The embedded simulator times every planner call itself. In the graph the calls happen in the
robot and operator nodes: each sends what it timed since its last report (:class:`TimingOutbox`),
and the simulator node adds the reports it accepts (:func:`check_report`) to the simulation's
timings, from which the summary takes its percentiles.
"""

from __future__ import annotations

import math
import re
from typing import Dict, List, Sequence, Tuple

from bodyguards.agent.names import is_agent

_KIND = re.compile(r"^[a-z][a-z0-9_]{0,31}$")
MAX_SAMPLES = 10_000  # a report with more calls than this is malformed


class TimingOutbox:
    """The samples of ``timings`` (kind -> durations [ms], growing) not yet reported."""

    def __init__(self, timings: Dict[str, List[float]]):
        self._timings = timings
        self._sent: Dict[str, int] = {}

    def take(self) -> Tuple[List[str], List[float]]:
        """``(kinds, ms)``, one entry per call timed since the last take."""
        kinds: List[str] = []
        ms: List[float] = []
        for kind, samples in self._timings.items():
            new = samples[self._sent.get(kind, 0):]
            self._sent[kind] = len(samples)
            kinds.extend([kind] * len(new))
            ms.extend(new)
        return kinds, ms


def check_report(agent: str, kinds: Sequence[str], ms: Sequence[float]) -> str:
    """Why a report is malformed ("" when it is not)."""
    if not is_agent(agent):
        return f"agent: expected 'operator' or 'robot_<i>', got {agent!r}"
    if len(kinds) != len(ms):
        return f"kinds: {len(kinds)} entries but {len(ms)} durations"
    if len(ms) > MAX_SAMPLES:
        return f"ms: {len(ms)} calls in one report, at most {MAX_SAMPLES}"
    bad = next((k for k in kinds if not _KIND.match(k)), None)
    if bad is not None:
        return f"kinds: {bad!r} is not a planner kind (lower case, digits, '_')"
    if not all(math.isfinite(v) and v >= 0 for v in ms):
        return "ms: durations must be finite and >= 0"
    return ""


def add_report(timings: Dict[str, List[float]], kinds: Sequence[str], ms: Sequence[float]) -> None:
    """Adds a checked report to a simulation's timings."""
    for kind, value in zip(kinds, ms):
        timings.setdefault(kind, []).append(float(value))
