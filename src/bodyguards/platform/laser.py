"""A planar laser range finder on the ground truth: the core's ray casting plus seeded noise.

Beam geometry is stage_ros's for a Stage ``ranger``: ``fov`` centred on the sensor's x
axis, ``angle_min = -fov/2``, ``angle_increment = fov / (samples - 1)`` (so a 360-degree
ranger's first and last beams coincide, as in Stage). A beam that hits nothing within
range reports ``range_max``; a hit reports the distance to the first occupied cell's
boundary (:func:`bodyguards.core.scan`), plus Gaussian noise when configured, clipped to
``[range_min, range_max]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Tuple

import numpy as np

from bodyguards import core

Pose = Tuple[float, float, float]

DEFAULT_FOV_DEG = 360.0
DEFAULT_SAMPLES = 720


@dataclass(frozen=True)
class LaserConfig:
    """A ranger's geometry and noise.

    Attributes:
        fov: field of view [rad], in (0, 2 pi].
        samples: beams per scan, >= 1.
        range_min: [m], >= 0.
        range_max: [m], > range_min.
        noise: standard deviation of the Gaussian range noise on hits [m], >= 0.
    """

    fov: float = math.radians(DEFAULT_FOV_DEG)
    samples: int = DEFAULT_SAMPLES
    range_min: float = 0.0
    range_max: float = 8.0
    noise: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 < self.fov <= 2.0 * math.pi + 1e-9):
            raise ValueError(f"fov: must be in (0, 360] degrees, got {math.degrees(self.fov):g}")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise ValueError(f"samples: must be a whole number >= 1, got {self.samples!r}")
        if not (math.isfinite(self.range_min) and self.range_min >= 0):
            raise ValueError(f"range_min: must be >= 0 [m], got {self.range_min}")
        if not (math.isfinite(self.range_max) and self.range_max > self.range_min):
            raise ValueError(f"range_max: must exceed range_min ({self.range_min} m), got {self.range_max}")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"noise: must be >= 0 [m], got {self.noise}")

    @property
    def angle_min(self) -> float:
        """Angle of the first beam [rad], sensor frame."""
        return -self.fov / 2.0 if self.samples > 1 else 0.0

    @property
    def angle_max(self) -> float:
        """Angle of the last beam [rad], sensor frame."""
        return self.fov / 2.0 if self.samples > 1 else 0.0

    @property
    def angle_increment(self) -> float:
        """Angle between beams [rad]."""
        return self.fov / (self.samples - 1) if self.samples > 1 else 0.0

    def beam_angles(self) -> np.ndarray:
        """Each beam's angle in the sensor frame [rad]."""
        return self.angle_min + self.angle_increment * np.arange(self.samples, dtype=np.float64)

    @classmethod
    def from_ranger(cls, entry: Optional[Mapping[str, Any]], default_range: float = 8.0,
                    noise: float = 0.0) -> LaserConfig:
        """The config of a ranger entry of :class:`bodyguards.world.stage.StageWorld` (``fov`` [deg],
        ``samples``, ``range`` ``(min, max)`` [m]); missing fields (or no entry) take 360 degrees,
        720 samples and ``(0, default_range)``."""
        entry = entry or {}
        lo, hi = entry.get("range", (0.0, default_range))
        return cls(fov=math.radians(float(entry.get("fov", DEFAULT_FOV_DEG))),
                   samples=int(entry.get("samples", DEFAULT_SAMPLES)), range_min=float(lo), range_max=float(hi),
                   noise=noise)


class Laser:
    """A laser on a grid; its noise is reproducible from ``seed``."""

    def __init__(self, config: LaserConfig, seed: int = 0):
        self.config = config
        self._angles = config.beam_angles()
        self._rng = np.random.default_rng(seed)

    def scan(self, grid: core.GridMap, pose: Pose) -> np.ndarray:
        """``float32`` ranges [m] of one scan from sensor pose ``(x, y, yaw)`` [m, m, rad] on ``grid``.

        Raises:
            ValueError: when the pose is off the grid or not finite.
        """
        x, y, yaw = pose
        cfg = self.config
        ranges = core.scan(grid, (x, y), self._angles + yaw, cfg.range_max)
        if cfg.noise > 0:
            hit = ranges < cfg.range_max
            ranges = np.where(hit, ranges + self._rng.normal(0.0, cfg.noise, ranges.shape), ranges)
            ranges = np.clip(ranges, cfg.range_min, cfg.range_max)
        return ranges.astype(np.float32)
