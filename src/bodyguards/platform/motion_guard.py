"""A footprint check on the navigator's velocity commands: the safety of a local planner, not its search.

move_base's local planner only drives trajectories whose footprint stays off the obstacles of
its costmap. The navigator's pure pursuit steers by geometry alone, so it can cut a door frame
or swing a corner of the base into a wall while turning in place, and the base then stalls
there. :class:`MotionGuard` rolls a command out for ``horizon`` seconds on the robot's own map;
when the footprint (grown by ``padding``) would run into a known obstacle it picks, among a
few nearby commands (slower, turning more or less, turning in place), the admissible one
closest to what was asked, and stops the robot when there is none. A robot that starts
overlapping an obstacle (it brushed one) may make any move that does not deepen the overlap,
as the simulated base allows. Unknown cells do not block.

A rectangular base can turn in place only where its circumscribed circle is clear. The guard
keeps that room where it can: of the admissible commands it prefers those that do not bring
the centre closer than that to a wall (cutting a corner does). And a robot asked to turn
where it cannot, or with no way on at all, creeps along the gentle arc, forward or back, that
takes it furthest from the walls, until it can.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits, integrate
from bodyguards.platform.footprint import Footprint

Pose = Tuple[float, float, float]

_SPEED_SCALES = (1.0, 0.5, 0.25, 0.0)
_TURN_OFFSETS = (0.0, -0.5, 0.5, -1.0, 1.0)  # [share of the turn-rate limit] added to the asked turn
_STEP_CELLS = 0.5  # [cells] of travel, and _STEP_YAW [rad] of turn, per check along a roll-out
_STEP_YAW = 0.1
_CREEP_TURNS = (0.0, 0.125, -0.125, 0.25, -0.25, 0.5, -0.5)  # [share of the turn-rate limit] of escape arcs
_GAIN_M = 1e-3  # [m] an escape arc must win at least this much room
_ESCAPE_CALLS = 10  # an escape goes on for up to this many commands, until there is room to turn


def padded(footprint: Footprint, padding: float) -> Footprint:
    """``footprint`` with each vertex moved ``padding`` [m] further from the base frame origin."""
    if not (padding >= 0 and math.isfinite(padding)):
        raise ValueError(f"padding: must be >= 0 [m], got {padding!r}")
    out = []
    for x, y in footprint.polygon:
        r = math.hypot(x, y)
        k = (r + padding) / r if r > 0 else 1.0
        out.append((x * k, y * k))
    return Footprint(tuple(out))


class MotionGuard:
    """Keeps velocity commands off the known obstacles of the latest map.

    Args:
        footprint: the robot's outline.
        limits: its velocity limits (the alternatives stay within them).
        horizon: how far ahead a command is rolled out [s], > 0.
        padding: extra margin around the footprint [m], >= 0 (the map's walls are only as
            exact as its cells).
    """

    def __init__(self, footprint: Footprint, limits: DriveLimits, horizon: float = 0.5, padding: float = 0.02,
                 creep_speed: float = 0.2):
        if not (horizon > 0 and math.isfinite(horizon)):
            raise ValueError(f"horizon: must be > 0 [s], got {horizon!r}")
        if not (creep_speed > 0 and math.isfinite(creep_speed)):
            raise ValueError(f"creep_speed: must be > 0 [m/s], got {creep_speed!r}")
        self.body = footprint
        self.footprint = padded(footprint, padding)
        self.limits = limits
        self.horizon = float(horizon)
        self.creep_speed = min(float(creep_speed), limits.max_speed)
        self.turn_room = self.footprint.circumscribed_radius  # [m] clear around the centre to turn in place
        self._probe: Optional[DiffDrive] = None
        self._body: Optional[DiffDrive] = None
        self._occupied: Optional[np.ndarray] = None
        self._escaping: Optional[Tuple[float, float]] = None
        self._escape_left = 0

    def set_map(self, grid: core.GridMap) -> None:
        """The map to check against (cells at or above its occupied threshold block)."""
        self._probe = DiffDrive(grid, self.footprint, self.limits, (*grid.origin, 0.0))
        self._body = DiffDrive(grid, self.body, self.limits, (*grid.origin, 0.0))
        self._occupied = grid.occupied()

    def clearance(self, point: Tuple[float, float], reach: float = 1.0) -> float:
        """Distance [m] from ``point`` to the nearest known obstacle (cell square), up to ``reach``."""
        probe = self._probe
        if probe is None or self._occupied is None:
            return reach
        grid = probe.grid
        res = grid.resolution
        cx = (point[0] - grid.origin[0]) / res
        cy = (point[1] - grid.origin[1]) / res
        k = math.ceil(reach / res) + 1
        x0, y0 = max(0, math.floor(cx) - k), max(0, math.floor(cy) - k)
        x1, y1 = min(grid.width, math.floor(cx) + k + 1), min(grid.height, math.floor(cy) + k + 1)
        if x0 >= x1 or y0 >= y1:
            return reach
        ys, xs = np.nonzero(self._occupied[y0:y1, x0:x1])
        if xs.size == 0:
            return reach
        dx = np.maximum(np.maximum((xs + x0) - cx, cx - (xs + x0 + 1)), 0.0)
        dy = np.maximum(np.maximum((ys + y0) - cy, cy - (ys + y0 + 1)), 0.0)
        return float(min(reach, np.min(np.hypot(dx, dy)) * res))

    def _end(self, pose: Pose, v: float, w: float, reach: float) -> Pose:
        duration = self.horizon
        if abs(v) > 1e-9 and math.isfinite(reach):
            duration = min(duration, max(reach, 0.0) / abs(v))
        return integrate(pose, v, w, duration)

    def _tight(self, pose: Pose, v: float, w: float, reach: float, room: float) -> bool:
        """The command leaves less room to turn than there is now, and less than turning needs."""
        if abs(v) < 1e-9:
            return False
        after = self.clearance(self._end(pose, v, w, reach)[:2])
        return after < self.turn_room and after < room - 1e-9

    def admissible(self, pose: Pose, v: float, w: float, reach: float = math.inf) -> bool:
        """Whether driving ``(v, w)`` [m/s, rad/s] from ``pose`` keeps the footprint off known obstacles.

        The roll-out lasts ``horizon``, or until ``reach`` [m] of travel (the rest of the path).
        Once the padded footprint touches a wall its margin is used up: the base's own footprint
        is checked then, as the base checks it.
        """
        probe = self._probe
        if probe is None:
            return True
        if probe.overlap(pose) > 0:
            probe = self._body
        duration = self.horizon
        if abs(v) > 1e-9 and math.isfinite(reach):
            duration = min(duration, max(reach, 0.0) / abs(v))
        res = probe.grid.resolution
        n = max(1, math.ceil(max(abs(v) * duration / (_STEP_CELLS * res), abs(w) * duration / _STEP_YAW)))
        depth = probe.overlap(pose)
        p = pose
        for _ in range(n):
            p = integrate(p, v, w, duration / n)
            hit = probe.overlap(p)
            if hit > depth or (hit > 0 and depth == 0):
                return False
            depth = hit
        return True

    def command(self, pose: Pose, v: float, w: float, reach: float = math.inf) -> Tuple[float, float]:
        """``(v, w)`` itself when admissible and it keeps room to turn, else the nearest admissible
        alternative (one that keeps that room first), else a creep to more room for a turn in
        place, else a stop."""
        if v == 0.0 and w == 0.0:
            self._escape_left = 0
            return (v, w)
        room = self.clearance(pose[:2])
        if self._escape_left > 0 and room < self.turn_room and self.admissible(pose, *self._escaping):
            self._escape_left -= 1  # keep escaping: back and forth between two commands gets nowhere
            return self._escaping
        self._escape_left = 0
        ok = self.admissible(pose, v, w, reach)
        if ok and not self._tight(pose, v, w, reach, room):
            return (v, w)
        options = [c for c in self._alternatives(v, w) if self.admissible(pose, c[0], c[1], reach)]
        moving = abs(v) > 1e-9  # a moving robot keeps moving: stopping to turn wins no room
        roomy = [c for c in options
                 if (abs(c[0]) > 1e-9 or not moving) and not self._tight(pose, c[0], c[1], reach, room)]
        if roomy:
            return roomy[0]
        if ok:
            return (v, w)  # tight, but nothing nearby is better
        if abs(v) < 1e-9 or not options:  # cannot turn here, or cannot move on at all
            escape = self._escape(pose, room)
            if escape is not None:
                self._escaping, self._escape_left = escape, _ESCAPE_CALLS
                return escape
        return options[0] if options else (0.0, 0.0)

    def _escape(self, pose: Pose, room: float) -> Optional[Tuple[float, float]]:
        """The gentle arc, forward or back at creep speed, that wins the most room (None: none does)."""
        best, gain = None, _GAIN_M
        lim = self.limits.max_turn_rate
        for sign in (1.0, -1.0):
            for share in _CREEP_TURNS:
                cv, cw = sign * self.creep_speed, share * lim
                if not self.admissible(pose, cv, cw):
                    continue
                won = self.clearance(self._end(pose, cv, cw, math.inf)[:2]) - room
                if won > gain:
                    best, gain = (cv, cw), won
        return best

    def _alternatives(self, v: float, w: float) -> Sequence[Tuple[float, float]]:
        lim = self.limits.max_turn_rate
        options = set()
        for scale in _SPEED_SCALES:
            for offset in _TURN_OFFSETS:
                cv, cw = v * scale, max(-lim, min(lim, w + offset * lim))
                if (cv, cw) != (v, w) and (abs(cv) > 1e-9 or abs(cw) > 1e-9):
                    options.add((cv, cw))
        # Nearest to the asked command first: the robot keeps to the path wherever it can.
        speed = max(self.limits.max_speed, 1e-9)
        return sorted(options, key=lambda c: (abs(c[0] - v) / speed + abs(c[1] - w) / lim, -c[0], abs(c[1])))
