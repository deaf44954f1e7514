"""One navigation goal, as move_base pursues it: plan, follow, replan, succeed or abort with a reason.

:class:`GoalRun` is the navigator's logic without ROS: it asks a planner for a path (on
the first update, then every ``replan_period``, as the map grows), follows the latest path
with :class:`~bodyguards.platform.pure_pursuit.PurePursuit`, succeeds within the goal
tolerance, and aborts when no path has been found for ``planner_patience`` (move_base's
``planner_patience``) or the robot is stuck. A stuck robot first backs up a little and
plans again from there (a recovery behaviour, up to ``max_recoveries`` times per goal): a
robot that brushed a door frame on its way through usually gets through on a second try.
Time is an argument.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence, Tuple

from bodyguards.platform.pure_pursuit import REACHED, STUCK, PurePursuit, PursuitConfig

Point = Tuple[float, float]
Pose = Tuple[float, float, float]
# (start, goal) -> (path start..goal or None, message: why not, or a note)
Planner = Callable[[Point, Point], Tuple[Optional[Sequence[Point]], str]]
# (pose, v, w, reach [m]) -> the (v, w) to send instead (MotionGuard.command)
Guard = Callable[[Pose, float, float, float], Tuple[float, float]]

ACTIVE, SUCCEEDED, ABORTED = "active", "succeeded", "aborted"


@dataclass(frozen=True)
class NavigationConfig:
    """Navigator settings.

    Attributes:
        pursuit: the path follower's settings (speed limits, tolerance, stuck detection).
        replan_period: replanning period while following [s], > 0.
        planner_patience: abort when planning has failed for this long [s], >= 0.
        recovery_distance: a stuck robot backs up this far, then plans again [m], >= 0.
        recovery_speed: backing-up speed [m/s], > 0.
        max_recoveries: recoveries per goal before a stuck robot aborts, >= 0.
    """

    pursuit: PursuitConfig = field(default_factory=PursuitConfig)
    replan_period: float = 1.0
    planner_patience: float = 5.0
    recovery_distance: float = 0.3
    recovery_speed: float = 0.2
    max_recoveries: int = 2

    def __post_init__(self) -> None:
        if not (self.replan_period > 0 and math.isfinite(self.replan_period)):
            raise ValueError(f"replan_period: must be > 0 [s], got {self.replan_period!r}")
        if not (self.planner_patience >= 0 and math.isfinite(self.planner_patience)):
            raise ValueError(f"planner_patience: must be >= 0 [s], got {self.planner_patience!r}")
        if not (self.recovery_distance >= 0 and math.isfinite(self.recovery_distance)):
            raise ValueError(f"recovery_distance: must be >= 0 [m], got {self.recovery_distance!r}")
        if not (self.recovery_speed > 0 and math.isfinite(self.recovery_speed)):
            raise ValueError(f"recovery_speed: must be > 0 [m/s], got {self.recovery_speed!r}")
        if isinstance(self.max_recoveries, bool) or not isinstance(self.max_recoveries, int) \
                or self.max_recoveries < 0:
            raise ValueError(f"max_recoveries: must be a whole number >= 0, got {self.max_recoveries!r}")


@dataclass(frozen=True)
class NavigationStep:
    """What to do now.

    Attributes:
        v: forward velocity command [m/s].
        w: turn rate command [rad/s].
        status: ``active``, ``succeeded`` or ``aborted``.
        reason: why it ended (empty while active).
        path: the path being followed (empty before the first plan).
        replanned: a new path was planned in this step.
    """

    v: float
    w: float
    status: str
    reason: str = ""
    path: Tuple[Point, ...] = ()
    replanned: bool = False


def _fmt(p: Point) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


class GoalRun:
    """The pursuit of one goal ``goal`` [m] in the planning frame.

    ``guard``, if given, vets every command before it goes out (a footprint check on the map,
    :class:`~bodyguards.platform.motion_guard.MotionGuard`).
    """

    def __init__(self, goal: Point, planner: Planner, config: NavigationConfig = NavigationConfig(),
                 guard: Optional[Guard] = None):
        self.goal = (float(goal[0]), float(goal[1]))
        if not all(math.isfinite(v) for v in self.goal):
            raise ValueError(f"goal: must be finite, got {goal!r}")
        self.planner = planner
        self.config = config
        self.guard = guard
        self.follower: Optional[PurePursuit] = None
        self.path: Tuple[Point, ...] = ()
        self.status = ACTIVE
        self.reason = ""
        self._last_plan = -math.inf
        self._failing_since: Optional[float] = None
        self._last_failure = ""
        self.recoveries = 0
        self._backing_until: Optional[float] = None

    def _end(self, status: str, reason: str) -> NavigationStep:
        self.status, self.reason = status, reason
        return NavigationStep(0.0, 0.0, status, reason, self.path)

    def _plan(self, t: float, position: Point) -> bool:
        self._last_plan = t
        path, message = self.planner(position, self.goal)
        if path is None or len(path) == 0:
            if self._failing_since is None:
                self._failing_since = t
            self._last_failure = message or "no path"
            return False
        self._failing_since = None
        self.path = tuple((float(p[0]), float(p[1])) for p in path)
        if self.follower is None:
            self.follower = PurePursuit(self.path, self.config.pursuit)
        else:
            self.follower.set_path(self.path)
        return True

    def update(self, t: float, pose: Pose) -> NavigationStep:
        """The step for the robot at ``pose`` ``(x, y, yaw)`` [m, m, rad] at time ``t`` [s]."""
        if self.status != ACTIVE:
            return NavigationStep(0.0, 0.0, self.status, self.reason, self.path)
        position = (float(pose[0]), float(pose[1]))
        tolerance = self.config.pursuit.goal_tolerance
        if math.hypot(position[0] - self.goal[0], position[1] - self.goal[1]) <= tolerance:
            return self._end(SUCCEEDED, "")
        if self._backing_until is not None:
            if t < self._backing_until:
                return self._drive(pose, -self.config.recovery_speed, 0.0, self.config.recovery_distance)
            self._backing_until = None
            self.follower, self._last_plan = None, -math.inf  # a fresh follower on a fresh plan from here
        replanned = False
        if t - self._last_plan >= self.config.replan_period:
            replanned = self._plan(t, position)
        if self._failing_since is not None and t - self._failing_since >= self.config.planner_patience:
            return self._end(ABORTED, f"no path to the goal {_fmt(self.goal)} for "
                                      f"{t - self._failing_since:.1f} s: {self._last_failure}")
        if self.follower is None:
            return NavigationStep(0.0, 0.0, ACTIVE, "", self.path, replanned)
        command = self.follower.update(pose, t)
        if command.state == REACHED:
            # The path may end short of a goal the robot's centre cannot reach (next to a
            # wall): its end is as close as the footprint allows.
            short = math.hypot(self.follower.goal[0] - self.goal[0], self.follower.goal[1] - self.goal[1])
            note = f"stopped {short:.2f} m from the goal, as close as the footprint allows" if short > tolerance else ""
            return self._end(SUCCEEDED, note)
        if command.state == STUCK:
            cfg = self.config
            if self.recoveries < cfg.max_recoveries and cfg.recovery_distance > 0:
                self.recoveries += 1
                self._backing_until = t + cfg.recovery_distance / cfg.recovery_speed
                return self._drive(pose, -cfg.recovery_speed, 0.0, cfg.recovery_distance)
            tried = f" (after {self.recoveries} recoveries)" if self.recoveries else ""
            return self._end(ABORTED, f"stuck at {_fmt(position)}: moved less than {cfg.pursuit.stuck_distance:g} m "
                                      f"in {cfg.pursuit.stuck_time:g} s on the way to {_fmt(self.goal)}{tried}")
        return self._drive(pose, command.v, command.w, command.remaining, replanned)

    def _drive(self, pose: Pose, v: float, w: float, reach: float, replanned: bool = False) -> NavigationStep:
        if self.guard is not None:
            v, w = self.guard(pose, v, w, reach)
        return NavigationStep(v, w, ACTIVE, "", self.path, replanned)
