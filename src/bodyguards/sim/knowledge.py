"""What one agent knows: its local map with observation times, and the adversaries it has seen."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Tuple

import numpy as np

from bodyguards import core


@dataclass
class Knowledge:
    """An agent's own map (OccupancyGrid semantics) and the adversaries it knows of.

    Attributes:
        grid: the local map; cells change only by own sensing or by communication.
        stamp: time of the newest observation of each cell [s], ``-inf`` if never seen.
        adversaries: known adversaries by id.
    """

    grid: core.GridMap
    stamp: np.ndarray
    adversaries: Dict[int, core.Adversary] = field(default_factory=dict)

    @classmethod
    def unknown_like(cls, truth: core.GridMap) -> Knowledge:
        """An empty map with the ground truth's geometry."""
        data = np.full(truth.shape, core.UNKNOWN, dtype=np.int8)
        return cls(truth.with_data(data), np.full(truth.shape, -np.inf))

    def observe(self, truth: core.GridMap, seen: np.ndarray, t: float) -> int:
        """Copies the ground truth into the cells of mask ``seen``; returns newly known cells."""
        new = int(np.count_nonzero(seen & (self.grid.data < 0)))
        self.grid.data[seen] = truth.data[seen]
        self.stamp[seen] = t
        return new

    def merge_from(self, other: Knowledge) -> int:
        """Takes what ``other`` knows: known beats unknown, the newer observation wins a conflict.

        Returns:
            the number of cells that changed.
        """
        take = (other.stamp > self.stamp) & (other.grid.data >= 0)
        changed = int(np.count_nonzero(take & (self.grid.data != other.grid.data)))
        self.grid.data[take] = other.grid.data[take]
        self.stamp[take] = other.stamp[take]
        self.adversaries.update(other.adversaries)
        return changed

    def known_area(self) -> float:
        """Known cells [m^2]."""
        return float(np.count_nonzero(self.grid.data >= 0)) * self.grid.resolution**2

    def adversary_list(self) -> Tuple[core.Adversary, ...]:
        """Known adversaries in id order."""
        return tuple(self.adversaries[k] for k in sorted(self.adversaries))
