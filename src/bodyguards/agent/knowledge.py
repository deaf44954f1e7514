"""What one agent knows: its local map with observation times, and the adversaries it has seen."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np

from bodyguards import core


def _window(mask: np.ndarray) -> Tuple[slice, slice]:
    """The bounding box of ``mask``'s set cells as a pair of slices (empty slices if none)."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if not rows.size:
        return slice(0, 0), slice(0, 0)
    return slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1)


@dataclass
class Knowledge:
    """An agent's own map (OccupancyGrid semantics) and the adversaries it knows of.

    Attributes:
        grid: the local map; cells change only by own sensing or by communication.
        stamp: time of the newest observation of each cell [s], ``-inf`` if never seen.
        adversaries: known adversaries by id.
        cleared: cells seen from within detection range: an adversary there would be known.
            Sensors map farther than they detect, so mapped is not the same as cleared.
        version: grows whenever the map or the adversaries change (for strategies' caches).
        detected: when this agent itself detected each adversary [s].
    """

    grid: core.GridMap
    stamp: np.ndarray
    cleared: np.ndarray
    adversaries: Dict[int, core.Adversary] = field(default_factory=dict)
    version: int = 0
    detected: Dict[int, float] = field(default_factory=dict)
    _risk_view: Optional[Tuple[int, core.GridMap]] = field(default=None, init=False, repr=False, compare=False)

    @classmethod
    def unknown_like(cls, truth: core.GridMap) -> Knowledge:
        """An empty map with the ground truth's geometry."""
        data = np.full(truth.shape, core.UNKNOWN, dtype=np.int8)
        return cls(truth.with_data(data), np.full(truth.shape, -np.inf), np.zeros(truth.shape, bool))

    def observe(self, truth: core.GridMap, seen: np.ndarray, t: float, cleared: Optional[np.ndarray] = None,
                window: Optional[Tuple[slice, slice]] = None) -> int:
        """Copies the ground truth into the cells of mask ``seen``; returns newly known cells.

        Args:
            truth: the ground truth.
            seen: cells in sight within sensor range.
            t: the time [s].
            cleared: cells in sight within detection range, if any.
            window: rows and columns holding every set cell of ``seen`` and ``cleared``
                (``core.reveal_window``); by default their bounding box is searched for.
        """
        # Only the window around what was seen can change (a scan is a disc of a large grid).
        win = window if window is not None else _window(seen if cleared is None else seen | cleared)
        seen = seen[win]
        data = self.grid.data[win]
        truth_data = truth.data[win]
        new = int(np.count_nonzero(seen & (data < 0)))
        differs = seen & (data != truth_data)
        np.copyto(self.stamp[win], t, where=seen)
        changed = bool(differs.any())
        if changed:
            np.copyto(data, truth_data, where=differs)
        if cleared is not None:
            cleared = cleared[win]
            mine = self.cleared[win]
            if (cleared & ~mine).any():
                mine |= cleared
                changed = True
        if changed:
            self.version += 1
        return new

    def risk_view(self) -> core.GridMap:
        """The map as far as adversaries go: known free cells not yet cleared count as unknown.

        Potential risk zones (``eq:TEZ``) computed on this view guard against adversaries that
        stand in mapped but uncleared space, as well as in unknown space.

        Kept for the current :attr:`version` (a read-only copy): every change of the map or of
        ``cleared`` must grow the version, as :meth:`observe` and :meth:`merge_from` do.
        """
        kept = self._risk_view
        if kept is not None and kept[0] == self.version:
            return kept[1]
        data = self.grid.data.copy()
        data[~self.cleared & (data >= 0) & (data < self.grid.occupied_threshold)] = core.UNKNOWN
        data.flags.writeable = False
        view = self.grid.with_data(data)
        self._risk_view = (self.version, view)
        return view

    def learn_adversary(self, key: int, adversary: core.Adversary, t: Optional[float] = None) -> None:
        """Records an adversary, detected at time ``t`` [s] (None: heard from another agent)."""
        if t is not None:
            self.detected.setdefault(key, t)
        if self.adversaries.get(key) != adversary:
            self.adversaries[key] = adversary
            self.version += 1

    def merge_from(self, other: Knowledge) -> int:
        """Takes what ``other`` knows: known beats unknown, the newer observation wins a conflict.

        Returns:
            the number of cells that changed.
        """
        take = (other.stamp > self.stamp) & (other.grid.data >= 0)
        changed = int(np.count_nonzero(take & (self.grid.data != other.grid.data)))
        np.copyto(self.grid.data, other.grid.data, where=take)  # as data[take] = ..., without gathering
        np.copyto(self.stamp, other.stamp, where=take)
        newly_cleared = int(np.count_nonzero(other.cleared & ~self.cleared))
        if newly_cleared:
            self.cleared |= other.cleared
            changed += newly_cleared
        for key, adversary in other.adversaries.items():
            if key not in self.adversaries:
                changed += 1
            self.learn_adversary(key, adversary)
        if changed:
            self.version += 1
        return changed

    def known_area(self) -> float:
        """Known cells [m^2]."""
        return float(np.count_nonzero(self.grid.data >= 0)) * self.grid.resolution**2

    def adversary_list(self) -> Tuple[core.Adversary, ...]:
        """Known adversaries in id order."""
        return tuple(self.adversaries[k] for k in sorted(self.adversaries))
