"""Pure-pursuit path following for a differential-drive robot, with a stuck detector.

The robot steers along the arc through a point ``lookahead`` ahead of its projection on
the path (curvature ``2 sin(alpha) / d``, Coulter 1992); it turns in place first when that
point is more than ``rotate_threshold`` off its heading, slows down near the goal, and
never exceeds its speed or turn-rate limit (when the arc would need more turn rate than
allowed, the speed drops so that the arc is kept). Progress along the path only moves
forward. Time is an argument: the follower never reads a clock.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Optional, Sequence, Tuple

import numpy as np

Point = Tuple[float, float]
Pose = Tuple[float, float, float]

TRACKING, REACHED, STUCK = "tracking", "reached", "stuck"


@dataclass(frozen=True)
class PursuitConfig:
    """Follower settings.

    Attributes:
        lookahead: distance of the pursued point ahead along the path [m], > 0.
        max_speed: [m/s], > 0.
        max_turn_rate: [rad/s], > 0.
        goal_tolerance: the goal is reached within this distance [m], > 0.
        rotate_threshold: turn in place while the pursued point is further off the heading [rad].
        turn_gain: turn rate per heading error when turning in place [1/s], > 0.
        approach_gain: speed limit per metre to the goal, for slowing down [1/s], > 0.
        min_speed: the slowdown never goes below this [m/s], >= 0.
        stuck_time: a robot that has not moved ``stuck_distance`` in this long is stuck [s], > 0.
        stuck_distance: [m], >= 0.
    """

    lookahead: float = 0.6
    max_speed: float = 0.8
    max_turn_rate: float = 1.5
    goal_tolerance: float = 0.2
    rotate_threshold: float = math.radians(60.0)
    turn_gain: float = 2.0
    approach_gain: float = 1.0
    min_speed: float = 0.1
    stuck_time: float = 6.0
    stuck_distance: float = 0.1

    def __post_init__(self) -> None:
        for name in ("lookahead", "max_speed", "max_turn_rate", "goal_tolerance", "turn_gain", "approach_gain",
                     "stuck_time"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        for name in ("min_speed", "stuck_distance", "rotate_threshold"):
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class PursuitCommand:
    """One control output.

    Attributes:
        v: forward velocity [m/s].
        w: turn rate [rad/s].
        state: ``tracking``, ``reached`` or ``stuck``.
        target: the pursued point [m].
        remaining: path length left from the robot's projection to the goal [m].
    """

    v: float
    w: float
    state: str
    target: Point
    remaining: float


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class PurePursuit:
    """Follows one path (replaceable with :meth:`set_path`, keeping the stuck history)."""

    def __init__(self, path: Sequence[Point], config: PursuitConfig = PursuitConfig()):
        self.config = config
        self._history: Deque[Tuple[float, float, float]] = deque()
        self.set_path(path)

    def set_path(self, path: Sequence[Point]) -> None:
        """Follows ``path`` (``(x, y)`` [m], start to goal) from now on.

        Raises:
            ValueError: for an empty path or non-finite points.
        """
        pts = np.asarray([(float(p[0]), float(p[1])) for p in path], dtype=np.float64).reshape(-1, 2)
        if pts.shape[0] == 0:
            raise ValueError("path: empty")
        if not np.isfinite(pts).all():
            raise ValueError("path: points must be finite")
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-9  # drop repeated points
        self.path = pts[keep]
        seg = np.diff(self.path, axis=0)
        self._seg_len = np.hypot(*seg.T) if len(seg) else np.zeros(0)
        self._cum = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self._progress = 0.0  # arc length of the robot's projection [m]

    @property
    def goal(self) -> Point:
        """The path's last point [m]."""
        return (float(self.path[-1, 0]), float(self.path[-1, 1]))

    def _project(self, p: np.ndarray) -> float:
        """Arc length of the point of the path nearest to ``p``, not behind the current progress."""
        if len(self._seg_len) == 0:
            return 0.0
        a, seg = self.path[:-1], np.diff(self.path, axis=0)
        t = np.clip(np.einsum("ij,ij->i", p - a, seg) / np.maximum(self._seg_len**2, 1e-18), 0.0, 1.0)
        s = self._cum[:-1] + t * self._seg_len
        d = np.hypot(*(a + t[:, None] * seg - p).T)
        ahead = s >= self._progress - 1e-9
        # Only consider what is within reach: a path folding back on itself must not make
        # the robot skip its middle.
        ahead &= s <= self._progress + 2.0 * self.config.lookahead + float(np.min(d))
        if not ahead.any():
            return self._progress
        k = int(np.argmin(np.where(ahead, d, np.inf)))
        return max(self._progress, float(s[k]))

    def _point_at(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), float(self._cum[-1]))
        k = int(np.searchsorted(self._cum, s, side="right") - 1)
        k = min(k, len(self._seg_len) - 1)
        if k < 0:
            return self.path[0]
        t = (s - self._cum[k]) / self._seg_len[k] if self._seg_len[k] > 0 else 0.0
        return self.path[k] + t * (self.path[k + 1] - self.path[k])

    def stuck(self, t: float, position: Point) -> bool:
        """Records ``position`` [m] at time ``t`` [s]; True when it has moved less than
        ``stuck_distance`` over the last ``stuck_time``."""
        cfg = self.config
        self._history.append((t, float(position[0]), float(position[1])))
        while len(self._history) >= 2 and self._history[1][0] <= t - cfg.stuck_time:
            self._history.popleft()
        t0, x0, y0 = self._history[0]
        if t - t0 < cfg.stuck_time:
            return False
        return max(math.hypot(x - x0, y - y0) for _, x, y in self._history) < cfg.stuck_distance

    def update(self, pose: Pose, t: float) -> PursuitCommand:
        """The command for the robot at ``pose`` ``(x, y, yaw)`` [m, m, rad] at time ``t`` [s]."""
        cfg = self.config
        x, y, yaw = (float(v) for v in pose)
        p = np.array([x, y])
        self._progress = self._project(p)
        total = float(self._cum[-1])
        goal = self.path[-1]
        to_goal = float(np.hypot(*(goal - p)))
        remaining = max(total - self._progress, 0.0)
        goal_pt = (float(goal[0]), float(goal[1]))
        if to_goal <= cfg.goal_tolerance:
            self._history.clear()
            return PursuitCommand(0.0, 0.0, REACHED, goal_pt, 0.0)
        if self.stuck(t, (x, y)):
            return PursuitCommand(0.0, 0.0, STUCK, goal_pt, remaining)
        target = self._point_at(self._progress + cfg.lookahead)
        if remaining <= cfg.lookahead or float(np.hypot(*(target - p))) < 1e-6:
            target = goal
        dx, dy = target - p
        alpha = _wrap(math.atan2(dy, dx) - yaw)
        target_pt = (float(target[0]), float(target[1]))
        if abs(alpha) > cfg.rotate_threshold:
            w = max(-cfg.max_turn_rate, min(cfg.max_turn_rate, cfg.turn_gain * alpha))
            return PursuitCommand(0.0, w, TRACKING, target_pt, remaining)
        dist = math.hypot(dx, dy)
        curvature = 2.0 * math.sin(alpha) / dist
        v = min(cfg.max_speed, max(cfg.min_speed, cfg.approach_gain * max(to_goal, remaining)))
        w = curvature * v
        if abs(w) > cfg.max_turn_rate:
            v = cfg.max_turn_rate / abs(curvature)
            w = math.copysign(cfg.max_turn_rate, curvature)
        return PursuitCommand(v, w, TRACKING, target_pt, remaining)


def path_length(points: Optional[Sequence[Point]]) -> float:
    """Length of a polyline [m] (0 for fewer than two points)."""
    if not points or len(points) < 2:
        return 0.0
    pts = np.asarray(points, dtype=np.float64)
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())
