"""Occupancy-grid mapping from laser scans at known poses (log-odds, as in Thrun et al.).

Inverse sensor model, per scan: along each beam, the cells the beam crosses before its
endpoint are evidence of free space (``log_odds(p_miss)``), the cell holding the endpoint
of a beam that hit something is evidence of an obstacle (``log_odds(p_hit)``); a cell gets
at most one update of each kind per scan and a hit wins over a miss. Beams at
``range_max`` (or ``+inf``, REP 117) hit nothing and only clear space; NaN beams and
beams below ``range_min`` are ignored; beams are used up to ``max_usable_range`` (gmapping's
``maxUrange``). Log-odds are clamped, so a cell can change its mind.

The map grows like gmapping's: it starts with the configured extent and, when a scan
reaches beyond it, extends by whole cells (plus a margin), keeping its cells aligned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from bodyguards import core

Pose = Tuple[float, float, float]

_ENDPOINT_EPS = 1e-3  # [m] a hit at a cell boundary belongs to the cell beyond it


def log_odds(p: float) -> float:
    """``log(p / (1 - p))``."""
    return math.log(p / (1.0 - p))


@dataclass(frozen=True)
class MapperConfig:
    """Mapper settings.

    Attributes:
        resolution: cell edge [m/cell], > 0 (the mission resolution).
        p_hit: occupancy probability after one hit, in (0.5, 1).
        p_miss: occupancy probability after one miss, in (0, 0.5).
        p_min: lower clamp of the occupancy probability, in (0, p_miss].
        p_max: upper clamp, in [p_hit, 1).
        occupied_above: cells more likely than this are occupied (100), in (0.5, 1).
        free_below: observed cells less likely than this are free (0), in (0, 0.5).
        trinary: publish 0 / 100 / -1 like gmapping; else the probability in percent
            for observed cells (-1 unobserved).
        max_usable_range: beams are used up to this range [m], > 0; ``inf``: all of it.
        extent: initial ``(xmin, ymin, xmax, ymax)`` of the map [m], map frame.
        grow_margin: extra space added when the map grows [m], >= 0.
        lattice_origin: a corner of the cells [m], map frame: cells lie on the lattice through
            it (the map frame's own origin by default; another grid's cells to share them).
    """

    resolution: float = 0.2
    p_hit: float = 0.7
    p_miss: float = 0.4
    p_min: float = 0.12
    p_max: float = 0.97
    occupied_above: float = 0.6
    free_below: float = 0.45
    trinary: bool = True
    max_usable_range: float = math.inf
    extent: Tuple[float, float, float, float] = (-10.0, -10.0, 10.0, 10.0)
    grow_margin: float = 2.0
    lattice_origin: Tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        checks = [
            ("resolution", self.resolution > 0 and math.isfinite(self.resolution), "> 0 [m/cell]"),
            ("p_hit", 0.5 < self.p_hit < 1.0, "in (0.5, 1)"),
            ("p_miss", 0.0 < self.p_miss < 0.5, "in (0, 0.5)"),
            ("p_min", 0.0 < self.p_min <= self.p_miss, "in (0, p_miss]"),
            ("p_max", self.p_hit <= self.p_max < 1.0, "in [p_hit, 1)"),
            ("occupied_above", 0.5 <= self.occupied_above < 1.0, "in [0.5, 1)"),
            ("free_below", 0.0 < self.free_below <= 0.5, "in (0, 0.5]"),
            ("max_usable_range", self.max_usable_range > 0, "> 0 [m]"),
            ("grow_margin", self.grow_margin >= 0 and math.isfinite(self.grow_margin), ">= 0 [m]"),
        ]
        for name, ok, rule in checks:
            if not ok:
                raise ValueError(f"{name}: must be {rule}, got {getattr(self, name)!r}")
        xmin, ymin, xmax, ymax = (float(v) for v in self.extent)
        if not (all(math.isfinite(v) for v in self.extent) and xmax > xmin and ymax > ymin):
            raise ValueError(f"extent: expected (xmin, ymin, xmax, ymax) with max > min [m], got {self.extent!r}")
        if len(self.lattice_origin) != 2 or not all(math.isfinite(float(v)) for v in self.lattice_origin):
            raise ValueError(f"lattice_origin: expected a finite (x, y) [m], got {self.lattice_origin!r}")


class LogOddsMapper:
    """An occupancy grid built from scans."""

    def __init__(self, config: MapperConfig = MapperConfig()):
        self.config = config
        res = config.resolution
        xmin, ymin, xmax, ymax = config.extent
        lx, ly = (float(v) for v in config.lattice_origin)
        self.origin = (lx + math.floor((xmin - lx) / res + 1e-9) * res, ly + math.floor((ymin - ly) / res + 1e-9) * res)
        width = max(1, math.ceil((xmax - self.origin[0]) / res - 1e-9))
        height = max(1, math.ceil((ymax - self.origin[1]) / res - 1e-9))
        self.log_odds = np.zeros((height, width), dtype=np.float32)
        self.observed = np.zeros((height, width), dtype=bool)
        self.scans = 0
        self.version = 0
        self._l_hit = log_odds(config.p_hit)
        self._l_miss = log_odds(config.p_miss)
        self._l_min = log_odds(config.p_min)
        self._l_max = log_odds(config.p_max)

    @property
    def shape(self) -> Tuple[int, int]:
        """``(height, width)`` [cells]."""
        return self.log_odds.shape  # type: ignore[return-value]

    def integrate(self, pose: Pose, ranges: np.ndarray, angle_min: float, angle_increment: float,
                  range_min: float, range_max: float) -> int:
        """Adds one scan taken from sensor pose ``(x, y, yaw)`` [m, m, rad] in the map frame.

        Returns:
            The number of cells updated.

        Raises:
            ValueError: for a non-finite pose or scan geometry.
        """
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw, angle_min, angle_increment, range_max)):
            raise ValueError(f"scan: pose ({x}, {y}, {yaw}) or beam geometry is not finite")
        if not range_max > 0:
            raise ValueError(f"scan: range_max must be > 0 [m], got {range_max}")
        r = np.asarray(ranges, dtype=np.float64).ravel()
        angles = yaw + angle_min + angle_increment * np.arange(r.size)
        valid = ~np.isnan(r) & (r >= max(range_min, 0.0))
        r, angles = r[valid], angles[valid]
        usable = min(range_max, self.config.max_usable_range)
        if r.size == 0:
            return 0
        hit = (r < range_max) & (r <= usable)
        reach = np.minimum(r, usable)
        cos, sin = np.cos(angles), np.sin(angles)
        ends = np.column_stack([x + cos * (reach + _ENDPOINT_EPS), y + sin * (reach + _ENDPOINT_EPS)])
        self._grow_to(np.vstack([ends, [[x, y]]]))

        res = self.config.resolution
        step = res / 3.0
        t = np.arange(math.ceil(float(reach.max()) / step) + 1) * step
        along = t[None, :] < reach[:, None]
        free = self._flat(x + cos[:, None] * t[None, :], y + sin[:, None] * t[None, :])[along]
        occ = self._flat(ends[hit, 0], ends[hit, 1])
        free_cells = np.setdiff1d(np.unique(free), occ, assume_unique=False)
        occ_cells = np.unique(occ)
        flat_l = self.log_odds.reshape(-1)
        flat_seen = self.observed.reshape(-1)
        flat_l[free_cells] = np.maximum(flat_l[free_cells] + self._l_miss, self._l_min)
        flat_l[occ_cells] = np.minimum(flat_l[occ_cells] + self._l_hit, self._l_max)
        flat_seen[free_cells] = True
        flat_seen[occ_cells] = True
        self.scans += 1
        self.version += 1
        return int(free_cells.size + occ_cells.size)

    def probability(self) -> np.ndarray:
        """Occupancy probability of each cell (0.5 where nothing was observed)."""
        return 1.0 - 1.0 / (1.0 + np.exp(self.log_odds.astype(np.float64)))

    def values(self) -> np.ndarray:
        """``int8`` OccupancyGrid values: -1 unknown, 0..100 (see ``MapperConfig.trinary``)."""
        p = self.probability()
        cfg = self.config
        if cfg.trinary:
            out = np.full(self.shape, core.UNKNOWN, dtype=np.int8)
            out[self.observed & (p > cfg.occupied_above)] = core.OCCUPIED
            out[self.observed & (p < cfg.free_below)] = core.FREE
            return out
        out = np.rint(p * 100.0).astype(np.int8)
        out[~self.observed] = core.UNKNOWN
        return out

    def grid(self) -> core.GridMap:
        """The map as a :class:`bodyguards.core.GridMap` (map frame)."""
        return core.GridMap(self.values(), self.config.resolution, self.origin)

    # ---- internals ---------------------------------------------------------------------
    def _flat(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        res = self.config.resolution
        cx = np.floor((px - self.origin[0]) / res).astype(np.int64)
        cy = np.floor((py - self.origin[1]) / res).astype(np.int64)
        h, w = self.shape
        np.clip(cx, 0, w - 1, out=cx)
        np.clip(cy, 0, h - 1, out=cy)
        return cy * w + cx

    def _grow_to(self, points: np.ndarray) -> None:
        res = self.config.resolution
        h, w = self.shape
        lo = np.floor((points.min(axis=0) - self.origin) / res).astype(np.int64)
        hi = np.floor((points.max(axis=0) - self.origin) / res).astype(np.int64)
        if lo[0] >= 0 and lo[1] >= 0 and hi[0] < w and hi[1] < h:
            return
        margin = math.ceil(self.config.grow_margin / res)
        left = int(max(0, -lo[0] + margin)) if lo[0] < 0 else 0
        bottom = int(max(0, -lo[1] + margin)) if lo[1] < 0 else 0
        right = int(hi[0] - w + 1 + margin) if hi[0] >= w else 0
        top = int(hi[1] - h + 1 + margin) if hi[1] >= h else 0
        pad = ((bottom, top), (left, right))
        self.log_odds = np.pad(self.log_odds, pad)
        self.observed = np.pad(self.observed, pad)
        self.origin = (self.origin[0] - left * res, self.origin[1] - bottom * res)
