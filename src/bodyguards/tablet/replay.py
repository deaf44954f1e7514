"""The tablet over a recorded mission: ``bodyguards replay mission.bag --serve [HOST:]PORT``.

Reads the bag that ``bodyguards run --bag`` writes (``bodyguards.record.bag``) and shows the
mission as it was at any time of a slider. What a bag holds limits what a replay can show:

- the operator's map is the one recorded on ``/operator/map`` (at most every 5 s); a bag has no
  record of which known cells were cleared of adversaries, so all known cells count as cleared;
- adversaries are those on ``/adversaries``: every adversary known to any agent then;
- a robot is shown where it was at its last contact with the operator (its ``return`` events on
  ``/events``), as last heard at that time.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import Plan
from bodyguards.record.stamps import TIME_OFFSET_S
from bodyguards.tablet.snapshot import EventLog, OperatorPicture, RobotReport, RobotReports, map_layers, state_message

Timed = List[Tuple[float, object]]


@dataclass
class Recording:
    """A recorded mission, each topic as a time-sorted list of (mission time [s], value)."""

    maps: Timed = field(default_factory=list)           # GridMap
    poses: Dict[str, Timed] = field(default_factory=dict)  # agent -> (x, y)
    plans: Timed = field(default_factory=list)          # tuple of points, the first the operator's position
    adversaries: Timed = field(default_factory=list)    # tuple of core.Adversary
    events: List[Tuple[float, str, Tuple[str, ...], core.Point]] = field(default_factory=list)
    goal: Optional[core.Point] = None

    @property
    def start(self) -> float:
        """The first recorded time [s]."""
        return min(t for t, _ in self.poses["operator"])

    @property
    def end(self) -> float:
        """The last recorded time [s]."""
        return max(t for t, _ in self.poses["operator"])


def _latest(series: Sequence[Tuple[float, object]], t: float):
    """The value at ``t``: the last one recorded at or before it (None before the first)."""
    k = bisect.bisect_right([s for s, _ in series], t) - 1
    return (k, series[k][1]) if k >= 0 else (-1, None)


def load_bag(path: Path) -> Recording:
    """The recording in a mission bag.

    Raises:
        ValueError: not a readable ROS 1 bag, or one without the operator's pose.
    """
    from rosbags.rosbag1 import Reader

    from bodyguards.record.bag import _typestore

    store = _typestore()
    rec = Recording()
    try:
        with Reader(Path(path)) as reader:
            for conn, stamp, raw in reader.messages():
                t = stamp * 1e-9 - TIME_OFFSET_S
                msg = store.deserialize_ros1(raw, conn.msgtype)
                _take(rec, conn.topic, t, msg)
    except Exception as err:  # rosbags raises its own error types for every way a bag is bad
        if isinstance(err, ValueError):
            raise
        raise ValueError(f"{path}: not a readable mission bag ({type(err).__name__}: {err})") from None
    if not rec.poses.get("operator"):
        raise ValueError(f"{path}: no /operator/pose messages: not a bag of `bodyguards run --bag`")
    for series in (rec.maps, rec.plans, rec.adversaries, *rec.poses.values()):
        series.sort(key=lambda item: item[0])
    rec.events.sort(key=lambda e: e[0])
    return rec


def _take(rec: Recording, topic: str, t: float, msg) -> None:
    if topic == "/operator/map":
        info = msg.info
        data = np.asarray(msg.data, np.int8).reshape(info.height, info.width).copy()
        rec.maps.append((t, core.GridMap(data, float(info.resolution),
                                         (float(info.origin.position.x), float(info.origin.position.y)))))
    elif topic.endswith("/pose") and topic.count("/") == 2:
        rec.poses.setdefault(topic.split("/")[1], []).append((t, (msg.pose.position.x, msg.pose.position.y)))
    elif topic == "/operator/plan":
        rec.plans.append((t, tuple((p.pose.position.x, p.pose.position.y) for p in msg.poses)))
    elif topic == "/adversaries":
        rec.adversaries.append((t, tuple(core.Adversary((m.pose.position.x, m.pose.position.y), m.scale.x / 2)
                                         for m in msg.markers if m.ns == "risk_range")))
    elif topic == "/events":
        rec.events.append((t, msg.kind, tuple(msg.agents), (msg.position.x, msg.position.y)))


class Replayer:
    """Pictures of a :class:`Recording` at any time, with the map layers of each map cached."""

    def __init__(self, rec: Recording):
        self.rec = rec
        self._layers: Dict[int, np.ndarray] = {}
        self.robots = sorted(name for name in rec.poses if name != "operator")

    def layers(self, t: float) -> Tuple[Optional[np.ndarray], int]:
        """The map layers at ``t`` and their version (the map's index; -1 before the first map)."""
        k, grid = _latest(self.rec.maps, t)
        if grid is None:
            return None, -1
        if k not in self._layers:
            known = grid.data >= 0
            self._layers[k] = map_layers(Knowledge(grid, np.zeros(grid.shape), known, self._adversary_dict(t)))
        return self._layers[k], k

    def _adversary_dict(self, t: float) -> dict:
        _, adversaries = _latest(self.rec.adversaries, t)
        return dict(enumerate(adversaries or ()))

    def state(self, t: float, paused: bool, speed: float) -> dict:
        """The state message at ``t`` [s]."""
        rec = self.rec
        _, position = _latest(rec.poses["operator"], t)
        position = position or rec.poses["operator"][0][1]
        _, points = _latest(rec.plans, t)
        waypoints = tuple(points[1:]) if points else ()
        target = waypoints[-1] if waypoints else None
        _, adversaries = _latest(rec.adversaries, t)
        _, version = self.layers(t)
        log, reports = EventLog(), RobotReports()
        for when, kind, agents, at in rec.events:
            if when > t:
                break
            text = f"{agents[0]} back with the operator" if kind == "return" else f"{agents[0]} met {agents[1]}"
            log.add(when, kind, text, position=at)
            if kind == "return":
                _, pose = _latest(rec.poses.get(agents[0], []), when)
                reports.reports[agents[0]] = RobotReport(agents[0], pose or at, Plan(), when, False)
        picture = OperatorPicture(t, "replay", paused, position, Plan(waypoints, "move" if waypoints else "wait",
                                                                       target), rec.goal,
                                  adversaries or (), version)
        return state_message(picture, reports, log, {"pace": speed, "method": "replay",
                                                      "replay": {"start": rec.start, "end": rec.end}})


def clamp_time(rec: Recording, t: float) -> float:
    """``t`` within the recording (a seek past either end stops there)."""
    if not math.isfinite(t):
        return rec.start
    return min(max(t, rec.start), rec.end)


class ReplaySession:
    """Serves a recording: plays it at ``speed`` times real time; the page pauses, resumes and seeks.

    Args:
        rec: the recording.
        host: address to listen on.
        port: port (0: any free one).
        speed: playback speed, a real-time multiple (> 0).
        key: the shared key (None: none; then only a loopback ``host`` is allowed).
    """

    def __init__(self, rec: Recording, host: str, port: int, speed: float = 1.0, key: Optional[str] = None):
        from bodyguards.tablet.access import Access
        from bodyguards.tablet.protocol import REPLAY_COMMANDS, Controls
        from bodyguards.tablet.server import Hub, TabletServer

        if not speed > 0 or not math.isfinite(speed):
            raise ValueError(f"speed: must be a finite number > 0, got {speed}")
        self.rec, self.speed = rec, speed
        self.replayer = Replayer(rec)
        self.controls = Controls()
        first = rec.maps[0][1] if rec.maps else None
        if first is None:
            raise ValueError("the recording has no /operator/map: nothing to draw")
        self.hub = Hub(first)
        self.server = TabletServer(self.hub, self.controls, Access(host, key), port, commands=REPLAY_COMMANDS)
        self.t = rec.start
        self._version = -2

    def start(self) -> str:
        """Starts serving; returns the URL."""
        return self.server.start()

    def advance(self, elapsed: float) -> None:
        """Applies the page's commands, moves playback on by ``elapsed`` wall seconds, publishes."""
        seek = self.controls.take_seek()
        if seek is not None:
            self.t = clamp_time(self.rec, seek)
        elif not self.controls.paused:
            self.t = clamp_time(self.rec, self.t + elapsed * self.speed)
        layers, version = self.replayer.layers(self.t)
        if layers is not None and version != self._version:
            self._version = version
            self.hub.publish_map(layers, version)
        self.hub.publish_state(self.replayer.state(self.t, self.controls.paused, self.speed))

    def close(self) -> None:
        """Stops the server."""
        self.server.stop()


def main(args) -> int:
    """``bodyguards replay BAG --serve [HOST:]PORT [--speed X] [--mission YAML]``; runs until Ctrl-C."""
    import os
    import sys
    import time

    from bodyguards.signals import StopOnSignal
    from bodyguards.tablet.access import KEY_ENV

    try:
        rec = load_bag(Path(args.bag))
        if args.mission:
            from bodyguards.world.mission import load_mission

            rec.goal = tuple(load_mission(args.mission).goal)
        session = ReplaySession(rec, args.serve[0], args.serve[1], args.speed, os.environ.get(KEY_ENV))
        url = session.start()
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(f"tablet: replaying {args.bag} ({rec.start:.0f}..{rec.end:.0f} s) at {url}"
          f"{'?key=...' if session.server.access.key else ''}; Ctrl-C stops", flush=True)
    tick = 1.0 / session.server.config.state_rate
    with StopOnSignal() as stop:
        last = time.monotonic()
        while stop.signum is None:
            now = time.monotonic()
            session.advance(now - last)
            last = now
            time.sleep(tick)
    stats = session.server.stats()
    session.close()
    print(f"tablet: {stats['connections']} connections, rejected {stats['rejected'] or 'nothing'}")
    return 0
