"""Statistics for comparing methods on paired seeds.

Every method of a sweep runs the same seeds (the same adversary and start jitter), so two methods
are compared seed by seed: the difference of their reach times on each seed both succeeded on.
Its mean comes with a percentile bootstrap interval, resampled with a fixed seed so that a table
is the same every time it is written from the same runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class PairedDifference:
    """The mean of ``a - b`` over paired samples, with its bootstrap interval.

    Attributes:
        pairs: samples present in both.
        mean: mean difference.
        low: lower end of the interval.
        high: upper end of the interval.
    """

    pairs: int
    mean: float
    low: float
    high: float

    def format(self, digits: int = 0) -> str:
        """``+12 [-3, +30]``, the signs shown."""
        return f"{self.mean:+.{digits}f} [{self.low:+.{digits}f}, {self.high:+.{digits}f}]"


def bootstrap_mean_interval(values: Sequence[float], level: float = 0.95,
                            resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED) -> tuple:
    """Percentile bootstrap interval ``(low, high)`` of the mean of ``values``.

    Raises:
        ValueError: for no values, a level outside (0, 1) or fewer than 1 resample.
    """
    data = np.asarray(values, dtype=np.float64)
    if data.size == 0:
        raise ValueError("values: need at least one value")
    if not 0 < level < 1:
        raise ValueError(f"level: must lie in (0, 1), got {level}")
    if resamples < 1:
        raise ValueError(f"resamples: must be >= 1, got {resamples}")
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, data.size, size=(resamples, data.size))].mean(axis=1)
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail])
    return float(low), float(high)


def paired_difference(a: Mapping[int, float], b: Mapping[int, float],
                      level: float = 0.95) -> Optional[PairedDifference]:
    """``a - b`` over the keys (seeds) both have finite values for; None without any."""
    keys = sorted(k for k in a.keys() & b.keys() if math.isfinite(a[k]) and math.isfinite(b[k]))
    if not keys:
        return None
    diffs = [a[k] - b[k] for k in keys]
    low, high = bootstrap_mean_interval(diffs, level)
    return PairedDifference(len(keys), float(np.mean(diffs)), low, high)
