"""The simulator's fault model: robot failures, lost exchanges, pose and range noise, all seeded.

Every random fault comes from its own numpy ``Generator`` seeded by the run's seed, so a run
replays exactly and turning one fault on does not change the draws of another; with no faults
nothing is drawn at all and a run is the same as one without a fault model.

- A robot that fails stops where it is, senses nothing, exchanges nothing and is not planned
  for again.
- Each exchange attempt between two agents in contact is lost with ``packet_loss``; a lost
  exchange is retried at the next step while the two stay in contact.
- Pose noise: each robot's pose error is a random walk driven by the distance it travels
  (``POSE_DRIFT`` of the bound per square root of a metre), kept within ``pose_noise`` [m] of
  the truth. A scan, and every adversary seen in it, is registered on the robot's own map at
  the erroneous pose, rounded to whole cells.
- Range noise: each scan's sensing and detection ranges are off by the same amount, uniform
  within ``range_noise`` [m], so that a cell marked cleared is still one where an adversary
  would have been detected.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.world.faults import FaultSpec

POSE_DRIFT = 1.0 / math.sqrt(10.0)  # [1/sqrt(m)] std of the pose walk per sqrt(m) travelled, as a share of the bound
_STREAMS = ("packet_loss", "pose_noise", "range_noise")


class FaultModel:
    """The faults of one run, drawn from ``seed``.

    Args:
        spec: what to inject (default nothing).
        seed: the run's seed.

    Attributes:
        spec: the faults injected.
        lost_exchanges: exchange attempts lost so far.
    """

    def __init__(self, spec: Optional[FaultSpec] = None, seed: int = 0):
        self.spec = spec if spec is not None else FaultSpec()
        children = np.random.SeedSequence([int(seed), 0xFA17]).spawn(len(_STREAMS))
        self._rng: Dict[str, np.random.Generator] = {
            name: np.random.default_rng(child) for name, child in zip(_STREAMS, children)
        }
        self._pose_error: Dict[int, np.ndarray] = {}
        self.lost_exchanges = 0

    def failure_time(self, robot: int) -> float:
        """When robot ``robot`` fails [s] (``inf``: never)."""
        return self.spec.failure_time(robot)

    def exchange_lost(self) -> bool:
        """Whether the exchange attempt now is lost (counted in ``lost_exchanges``)."""
        p = self.spec.packet_loss
        if p <= 0.0:
            return False
        lost = p >= 1.0 or bool(self._rng["packet_loss"].random() < p)
        self.lost_exchanges += lost
        return lost

    def count_lost(self, total: int) -> None:
        """Exchange attempts lost elsewhere (the ROS graph's relay): its running ``total``.

        Totals only grow; an older total that arrives late does not count.
        """
        self.lost_exchanges = max(self.lost_exchanges, int(total))

    def scan_ranges(self, sensor_range: float, detection_range: float) -> Tuple[float, float]:
        """This scan's sensing and detection ranges [m] (the nominal ones without range noise)."""
        m = self.spec.range_noise
        if m <= 0.0:
            return sensor_range, detection_range
        offset = float(self._rng["range_noise"].uniform(-m, m))
        return max(0.0, sensor_range + offset), max(0.0, detection_range + offset)

    def pose_error(self, robot: int, travelled: float) -> Tuple[float, float]:
        """Robot ``robot``'s pose error [m] after it travelled ``travelled`` [m] since its last scan."""
        m = self.spec.pose_noise
        if m <= 0.0:
            return (0.0, 0.0)
        error = self._pose_error.setdefault(robot, np.zeros(2))
        if travelled > 0:
            error += self._rng["pose_noise"].normal(0.0, POSE_DRIFT * m * math.sqrt(travelled), 2)
            norm = float(np.hypot(*error))
            if norm > m:
                error *= m / norm
        return (float(error[0]), float(error[1]))


def cell_shift(error: Tuple[float, float], resolution: float) -> Tuple[int, int]:
    """A pose error [m] in whole cells ``(dx, dy)``."""
    return round(error[0] / resolution), round(error[1] / resolution)


def map_error_bound(pose_noise: float, resolution: float) -> float:
    """How far [m] a robot whose pose error stays within ``pose_noise`` [m] may misplace what it
    maps and detects: its scans land whole cells off (:func:`cell_shift`), up to that many on
    each axis."""
    return round(pose_noise / resolution) * resolution * math.sqrt(2.0)


def shifted(array: np.ndarray, dx: int, dy: int, fill) -> np.ndarray:
    """``array`` moved by ``dx`` columns and ``dy`` rows (no wrap-around; vacated cells ``fill``)."""
    if dx == 0 and dy == 0:
        return array
    out = np.full_like(array, fill)
    h, w = array.shape
    if abs(dx) >= w or abs(dy) >= h:
        return out
    src_y, dst_y = slice(max(0, -dy), h - max(0, dy)), slice(max(0, dy), h - max(0, -dy))
    src_x, dst_x = slice(max(0, -dx), w - max(0, dx)), slice(max(0, dx), w - max(0, -dx))
    out[dst_y, dst_x] = array[src_y, src_x]
    return out


def registered_scan(truth: core.GridMap, seen: np.ndarray, cleared: np.ndarray, shift: Tuple[int, int]
                    ) -> Tuple[core.GridMap, np.ndarray, np.ndarray]:
    """A scan as a robot with a pose error of ``shift`` cells records it: map values and masks, moved."""
    dx, dy = shift
    if dx == 0 and dy == 0:
        return truth, seen, cleared
    values = truth.with_data(shifted(truth.data, dx, dy, np.int8(core.UNKNOWN)))
    return values, shifted(seen, dx, dy, False), shifted(cleared, dx, dy, False)
