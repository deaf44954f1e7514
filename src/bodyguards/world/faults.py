"""Faults a mission injects: robot failures, lost exchanges, pose and range noise.

Mission key (all optional)::

    faults:
      fail:                      # robots that fail: they stop and fall silent for good
        - {robot: 1, time: 100}  # robot index, mission time [s]
      packet_loss: 0.2           # probability that one exchange attempt is lost [0, 1]
      pose_noise: 0.1            # bound of a robot's pose error on its local map [m]
      range_noise: 0.2           # bound of the error of a scan's sensing range [m]

``bodyguards run`` takes the same as ``--fail ROBOT@TIME`` (repeatable), ``--packet-loss P``,
``--pose-noise M`` and ``--range-noise M``. The simulator draws every random fault from the
run's seed, so a run replays exactly.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

__all__ = ["FaultSpec", "RobotFailure", "parse_failure", "parse_failures", "with_overrides"]

FAULT_KEYS = ("fail", "packet_loss", "pose_noise", "range_noise")


@dataclass(frozen=True)
class RobotFailure:
    """Robot ``robot`` fails at mission time ``time`` [s]: it stops and falls silent."""

    robot: int
    time: float


@dataclass(frozen=True)
class FaultSpec:
    """The faults of a mission (the default injects none).

    Attributes:
        failures: robots that fail, and when.
        packet_loss: probability in [0, 1] that one exchange attempt is lost; a lost exchange is
            retried at the next step while the agents stay in contact.
        pose_noise: each robot's pose error on its own map stays within this distance [m].
        range_noise: each scan's sensing and detection range is off by at most this much [m].
    """

    failures: Tuple[RobotFailure, ...] = ()
    packet_loss: float = 0.0
    pose_noise: float = 0.0
    range_noise: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.packet_loss <= 1.0:
            raise ValueError(f"packet_loss: must be in [0, 1], got {self.packet_loss!r}")
        for name in ("pose_noise", "range_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
        for failure in self.failures:
            if failure.robot < 0:
                raise ValueError(f"fail: robot index must be >= 0, got {failure.robot}")
            if not (math.isfinite(failure.time) and failure.time >= 0):
                raise ValueError(f"fail: time must be a finite number >= 0 [s], got {failure.time!r}")

    @property
    def active(self) -> bool:
        """True when any fault is injected."""
        return bool(self.failures) or self.packet_loss > 0 or self.pose_noise > 0 or self.range_noise > 0

    def failure_time(self, robot: int) -> float:
        """When robot ``robot`` fails [s] (``inf``: never); the earliest if listed twice."""
        return min((f.time for f in self.failures if f.robot == robot), default=math.inf)


def parse_failure(text: str) -> RobotFailure:
    """``"1@100"`` -> ``RobotFailure(robot=1, time=100.0)`` (the ``--fail ROBOT@TIME`` flag).

    Raises:
        ValueError: when ``text`` is not ``ROBOT@TIME`` with a robot index >= 0 and a time >= 0.
    """
    robot, sep, when = text.partition("@")
    try:
        if not sep:
            raise ValueError
        failure = RobotFailure(int(robot), float(when))
    except ValueError:
        raise ValueError(f"expected ROBOT@TIME, e.g. 1@100, got {text!r}") from None
    if failure.robot < 0 or not (math.isfinite(failure.time) and failure.time >= 0):
        raise ValueError(f"expected a robot index >= 0 and a time >= 0 [s], got {text!r}")
    return failure


def parse_failures(text: str) -> Tuple[RobotFailure, ...]:
    """``"1@100 2@250"`` (or comma-separated) -> the failures; ``""`` -> none.

    Raises:
        ValueError: naming the first item that is not ``ROBOT@TIME``.
    """
    return tuple(parse_failure(item) for item in text.replace(",", " ").split())


def with_overrides(spec: FaultSpec, failures: Optional[Sequence[RobotFailure]] = None,
                   packet_loss: Optional[float] = None, pose_noise: Optional[float] = None,
                   range_noise: Optional[float] = None) -> FaultSpec:
    """``spec`` with each given value in place of its own (None keeps the mission's).

    ``failures`` replaces the whole list of failures, as ``bodyguards run --fail`` does.

    Raises:
        ValueError: naming the value out of range.
    """
    changes = {"failures": tuple(failures)} if failures is not None else {}
    for name, value in (("packet_loss", packet_loss), ("pose_noise", pose_noise), ("range_noise", range_noise)):
        if value is not None:
            changes[name] = float(value)
    return dataclasses.replace(spec, **changes) if changes else spec
