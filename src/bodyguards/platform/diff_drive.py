"""Differential-drive (unicycle) kinematics with velocity limits and a stop on collision.

What Stage's ``position`` model with ``drive "diff"`` does: the commanded forward and
turn velocities are clipped to the robot's limits (and, optionally, reached no faster
than its acceleration limits), the pose follows the exact arc, and a move that would make
the footprint overlap an occupied cell of the ground truth is not made: the robot stays
where it was, its velocity drops to zero and it reports a stall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from bodyguards import core
from bodyguards.platform.footprint import Footprint

Pose = Tuple[float, float, float]

# Sub-steps keep a move from tunnelling through a thin wall: at most this share of a cell
# of travel, and this turn [rad], per collision check.
_STEP_CELLS = 0.5
_STEP_YAW = 0.1


@dataclass(frozen=True)
class DriveLimits:
    """Velocity and acceleration limits of a differential-drive base.

    Attributes:
        max_speed: forward and backward speed limit [m/s], > 0.
        max_turn_rate: turn rate limit [rad/s], > 0.
        max_accel: forward acceleration limit [m/s^2], > 0; ``inf``: none (Stage's default).
        max_turn_accel: turn acceleration limit [rad/s^2], > 0; ``inf``: none.
    """

    max_speed: float = 0.8
    max_turn_rate: float = 1.5
    max_accel: float = math.inf
    max_turn_accel: float = math.inf

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_turn_rate", "max_accel", "max_turn_accel"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and not math.isnan(value)):
                raise ValueError(f"{name}: must be > 0, got {value!r}")
        for name in ("max_speed", "max_turn_rate"):
            if math.isinf(getattr(self, name)):
                raise ValueError(f"{name}: must be finite")


@dataclass(frozen=True)
class DriveState:
    """Where a robot is and how it moves.

    Attributes:
        x: [m].
        y: [m].
        yaw: [rad], in (-pi, pi].
        v: forward velocity [m/s].
        w: turn rate [rad/s].
        stalled: the last step was cut short by a collision.
    """

    x: float
    y: float
    yaw: float
    v: float = 0.0
    w: float = 0.0
    stalled: bool = False

    @property
    def pose(self) -> Pose:
        """``(x, y, yaw)``."""
        return (self.x, self.y, self.yaw)


def wrap_angle(a: float) -> float:
    """``a`` [rad] in (-pi, pi]."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def integrate(pose: Pose, v: float, w: float, dt: float) -> Pose:
    """The pose after driving forward at ``v`` [m/s] turning at ``w`` [rad/s] for ``dt`` [s] (exact arc)."""
    x, y, yaw = pose
    if abs(w) < 1e-9:
        return (x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), wrap_angle(yaw))
    yaw1 = yaw + w * dt
    r = v / w
    return (x + r * (math.sin(yaw1) - math.sin(yaw)), y - r * (math.cos(yaw1) - math.cos(yaw)), wrap_angle(yaw1))


def _toward(current: float, target: float, max_change: float) -> float:
    return current + max(-max_change, min(max_change, target - current))


class DiffDrive:
    """One simulated base on a ground-truth grid.

    Args:
        grid: the ground truth; cells at or above its occupied threshold block, cells off
            the grid block, unknown cells do not.
        footprint: the robot's outline in its base frame.
        limits: velocity and acceleration limits.
        pose: the start ``(x, y, yaw)`` [m, m, rad].
    """

    def __init__(self, grid: core.GridMap, footprint: Footprint, limits: DriveLimits, pose: Pose):
        self.grid = grid
        self.footprint = footprint
        self.limits = limits
        self._samples = footprint.sample_points(grid.resolution / 2.0)
        self._blocked = np.pad(grid.occupied(), 1, constant_values=True)  # the outside blocks
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"pose: must be finite, got {pose!r}")
        self.state = DriveState(x, y, wrap_angle(yaw))

    def overlap(self, pose: Pose) -> int:
        """How many footprint sample points at ``pose`` fall in blocking cells."""
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        px = x + c * self._samples[:, 0] - s * self._samples[:, 1]
        py = y + s * self._samples[:, 0] + c * self._samples[:, 1]
        res = self.grid.resolution
        cx = np.floor((px - self.grid.origin[0]) / res).astype(np.int64) + 1
        cy = np.floor((py - self.grid.origin[1]) / res).astype(np.int64) + 1
        h, w = self._blocked.shape
        cx = np.clip(cx, 0, w - 1)
        cy = np.clip(cy, 0, h - 1)
        return int(np.count_nonzero(self._blocked[cy, cx]))

    def collides(self, pose: Pose) -> bool:
        """True when the footprint at ``pose`` overlaps a blocking cell."""
        return self.overlap(pose) > 0

    def step(self, v_cmd: float, w_cmd: float, dt: float) -> DriveState:
        """Drives for ``dt`` [s] toward the commanded velocities; returns the new state.

        Non-finite commands count as zero. A robot that starts a step overlapping an
        obstacle (placed there) may make any move that does not deepen the overlap.
        """
        if not dt > 0:
            raise ValueError(f"dt: must be > 0 [s], got {dt}")
        lim = self.limits
        v_cmd = v_cmd if math.isfinite(v_cmd) else 0.0
        w_cmd = w_cmd if math.isfinite(w_cmd) else 0.0
        v_target = max(-lim.max_speed, min(lim.max_speed, v_cmd))
        w_target = max(-lim.max_turn_rate, min(lim.max_turn_rate, w_cmd))
        v = _toward(self.state.v, v_target, lim.max_accel * dt)
        w = _toward(self.state.w, w_target, lim.max_turn_accel * dt)
        n = max(1, math.ceil(max(abs(v) * dt / (_STEP_CELLS * self.grid.resolution), abs(w) * dt / _STEP_YAW)))
        pose = self.state.pose
        depth = self.overlap(pose)
        for _ in range(n):
            nxt = integrate(pose, v, w, dt / n)
            hit = self.overlap(nxt)
            if hit > depth or (hit > 0 and depth == 0):
                self.state = DriveState(*pose, 0.0, 0.0, True)
                return self.state
            pose, depth = nxt, hit
        self.state = DriveState(*pose, v, w, False)
        return self.state
