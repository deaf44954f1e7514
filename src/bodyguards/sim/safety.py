"""Safety monitor on ground truth: the operator's exposure to adversaries (``eq:safety``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from bodyguards import core


@dataclass
class SafetyReport:
    """What the monitor saw over a mission.

    Attributes:
        risk_entries: times the operator entered any adversary's risk region.
        risk_time_s: time spent inside risk regions [s].
        unknown_entries: times the operator stepped outside its own known free space.
        unknown_time_s: time spent there [s].
        min_clearance_m: smallest distance to an adversary in line of sight [m] (inf if none).
    """

    risk_entries: int = 0
    risk_time_s: float = 0.0
    unknown_entries: int = 0
    unknown_time_s: float = 0.0
    min_clearance_m: float = math.inf

    @property
    def violations(self) -> int:
        """Entries into a risk region or outside known free space."""
        return self.risk_entries + self.unknown_entries


class SafetyMonitor:
    """Checks the operator against the true risk regions at every step.

    Args:
        truth: the ground truth.
        adversaries: the true adversaries.
        start: the operator's start [m]. Its cell counts as known free: the operator stands
            there before anyone has told it anything (e.g. while the first exchanges are lost),
            and standing still is not stepping into unknown space.
    """

    def __init__(self, truth: core.GridMap, adversaries: Sequence[core.Adversary],
                 start: Optional[core.Point] = None):
        self._truth = truth
        self._adversaries = list(adversaries)
        self._start_cell = truth.cell_of(start, "operator start") if start is not None else None
        self._risk = core.risk_regions(truth, self._adversaries) if self._adversaries else np.zeros(truth.shape, bool)
        self._in_risk = False
        self._in_unknown = False
        self.report = SafetyReport()

    @property
    def risk_mask(self) -> np.ndarray:
        """Union of all true risk regions."""
        return self._risk

    def check(self, position: core.Point, operator_map: core.GridMap, dt: float) -> None:
        """Records the operator's state at ``position`` for a step of ``dt`` [s]."""
        x, y = self._truth.cell_of(position, "operator position")
        in_risk = bool(self._risk[y, x])
        value = int(operator_map.data[y, x])
        in_unknown = not (0 <= value < operator_map.occupied_threshold) and (x, y) != self._start_cell
        if in_risk:
            self.report.risk_time_s += dt
            if not self._in_risk:
                self.report.risk_entries += 1
        if in_unknown:
            self.report.unknown_time_s += dt
            if not self._in_unknown:
                self.report.unknown_entries += 1
        self._in_risk, self._in_unknown = in_risk, in_unknown
        for a in self._adversaries:
            d = math.dist(position, a.position)
            if d < self.report.min_clearance_m and core.segment_passable(
                self._truth, position, a.position, core.Traversal.UNKNOWN_FREE
            ):
                self.report.min_clearance_m = d
