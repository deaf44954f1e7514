"""ROS 1 bag of a simulated mission, written with ``rosbags`` (no ROS needed to write it).

Topics (frame ``map``): ``/<agent>/map`` (``nav_msgs/OccupancyGrid``, on change, at most every
``map_period``), ``/<agent>/pose`` (``geometry_msgs/PoseStamped``), ``/operator/plan``
(``nav_msgs/Path``, on change), ``/adversaries`` (``visualization_msgs/MarkerArray``: every
adversary known to any agent and its risk range, on change) and ``/events``
(``bodyguards/CommEvent``). The bag is closed, and so indexed and readable, however the run
ends: normally, by an exception, by Ctrl-C or SIGTERM (raised as ``KeyboardInterrupt``);
SIGINT and SIGTERM wait while it closes. Every ``flush_period`` of simulated time the messages
so far go to disk as a complete chunk, so that after a SIGKILL or a crash ``rosbag reindex``
recovers every message up to the last flush.
"""

from __future__ import annotations

import math
import signal
import struct
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Dict, Iterator, Optional, Tuple

import numpy as np
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bodyguards.record.stamps import TIME_OFFSET_S
from bodyguards.sim.engine import Simulation

MSG_DIR = Path(__file__).resolve().parents[3] / "msg"
FRAME = "map"
FILE_HEADER_POS = 13  # after "#ROSBAG V2.0\n"
FILE_HEADER_PADDING = 4096  # rosbag pads the file header record's data to this many bytes


def _typestore():
    store = get_typestore(Stores.ROS1_NOETIC)
    types = {}
    for name in ("Adversary", "AdversaryArray", "CommEvent"):
        text = (MSG_DIR / f"{name}.msg").read_text()
        types.update(get_types_from_msg(text, f"bodyguards/msg/{name}"))
    store.register(types)
    return store


def _ros_definition(msgtype: str) -> Tuple[Optional[str], Optional[str]]:
    """The installed ROS message's full definition text and md5, as ``rosbag record`` writes them.

    ``rosbag check`` compares the bag's definition text with the installed one, so where the
    ROS Python messages are importable their own text is used; elsewhere rosbags generates it.
    """
    package, _, name = msgtype.split("/")
    try:
        module = __import__(f"{package}.msg", fromlist=[name])
        cls = getattr(module, name)
        return cls._full_text, cls._md5sum
    except (ImportError, AttributeError):
        return None, None


class _Writer(Writer):
    """``rosbags``' writer with the file header record laid out as ``rosbag`` writes it.

    ``rosbag`` makes that record 4104 bytes long (its data padded to 4096 bytes), ``rosbags``
    4096; ``rosbag reindex`` rewrites the record in place when it is done and, on a bag from
    ``rosbags``, would overwrite the first 8 bytes of the first chunk. Here the data is padded
    as ``rosbag`` pads it, when the bag is opened and again after ``rosbags`` rewrote the record
    on closing.
    """

    def open(self) -> None:
        super().open()
        assert self.bio is not None
        self.bio.close()  # opened write-only: reopen to read the header's length back
        self.bio = self.path.open("r+b")
        self.bio.seek(0, 2)
        self.bio.write(b" " * 8)  # the 8 bytes rosbag's record is longer by
        self._pad_file_header(self.bio)

    def close(self) -> None:
        super().close()
        with self.path.open("r+b") as bio:
            self._pad_file_header(bio)

    @staticmethod
    def _pad_file_header(bio) -> None:
        end = bio.tell()
        bio.seek(FILE_HEADER_POS)
        header_length = struct.unpack("<L", _read_exactly(bio, 4))[0]
        bio.seek(FILE_HEADER_POS + 4 + header_length)
        bio.write(struct.pack("<L", FILE_HEADER_PADDING - header_length))
        bio.seek(end)


def _read_exactly(bio, size: int) -> bytes:
    data = bio.read(size)
    if len(data) != size:
        raise OSError(f"bag file header: expected {size} bytes, got {len(data)}")
    return data


class MissionBag:
    """Records a :class:`Simulation` into a ROS 1 bag as it runs.

    Use as a context manager around ``sim.run()``; it registers itself as a step listener.

    Args:
        path: the bag to write (replaced if it exists).
        sim: the simulation to record.
        map_period: smallest gap between two maps of one agent [s of simulated time].
        pose_period: gap between poses [s of simulated time].
        flush_period: gap between flushes to disk [s of simulated time].

    Attributes:
        flushed: messages per topic on disk as of the last flush.
        flushed_at: simulated time of the last flush [s] (None before the first).
    """

    def __init__(self, path: Path, sim: Simulation, map_period: float = 5.0, pose_period: float = 0.5,
                 flush_period: float = 1.0):
        self.path = Path(path)
        self.sim = sim
        self.map_period = map_period
        self.pose_period = pose_period
        self.flush_period = flush_period
        self.flushed: Dict[str, int] = {}
        self.flushed_at: Optional[float] = None
        self._written: Dict[str, int] = {}
        self._store = _typestore()
        self._writer: Optional[Writer] = None
        self._conns: Dict[str, object] = {}
        self._last_map: Dict[str, Tuple[float, int]] = {}
        self._last_pose = -math.inf
        self._last_plan = None
        self._adversaries_written = -1
        self._events_written = 0
        self._seq = 0

    # ---- context -------------------------------------------------------------------
    def __enter__(self) -> MissionBag:
        if self.path.exists():
            self.path.unlink()
        self._writer = _Writer(self.path)
        self._writer.open()
        self.sim.listeners.append(self.record)
        self.record(self.sim)
        return self

    def __exit__(self, *exc) -> None:
        with _signals_held():
            try:
                if self._writer is not None:
                    self.record(self.sim, final=True)
            finally:
                if self.record in self.sim.listeners:
                    self.sim.listeners.remove(self.record)
                if self._writer is not None:
                    self._writer.close()
                    self._writer = None

    def flush(self) -> None:
        """Writes the messages so far to disk as a complete chunk (``rosbag reindex`` finds it)."""
        assert self._writer is not None and self._writer.bio is not None
        with _signals_held():
            self._writer.write_chunk(self._writer.chunks[-1])
            self._writer.bio.flush()
        self.flushed = dict(self._written)
        self.flushed_at = self.sim.t

    # ---- messages ------------------------------------------------------------------
    def _t(self, name: str, **fields):
        return self._store.types[name](**fields)

    def _header(self, t: float):
        stamp = t + TIME_OFFSET_S
        sec = int(stamp)
        self._seq += 1
        return self._t("std_msgs/msg/Header", seq=self._seq,
                       stamp=self._t("builtin_interfaces/msg/Time", sec=sec, nanosec=round((stamp - sec) * 1e9)),
                       frame_id=FRAME)

    def _pose(self, x: float, y: float, yaw: float = 0.0):
        return self._t(
            "geometry_msgs/msg/Pose",
            position=self._t("geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0),
            orientation=self._t("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=math.sin(yaw / 2),
                                w=math.cos(yaw / 2)),
        )

    def _write(self, topic: str, msgtype: str, msg, t: float) -> None:
        assert self._writer is not None
        if topic not in self._conns:
            msgdef, md5 = _ros_definition(msgtype)
            self._conns[topic] = self._writer.add_connection(
                topic, msgtype, typestore=self._store, msgdef=msgdef, md5sum=md5, callerid="/bodyguards_sim")
        stamp_ns = round((t + TIME_OFFSET_S) * 1e9)
        self._writer.write(self._conns[topic], stamp_ns, self._store.serialize_ros1(msg, msgtype))
        self._written[topic] = self._written.get(topic, 0) + 1

    def _grid_msg(self, grid, t: float):
        info = self._t(
            "nav_msgs/msg/MapMetaData",
            map_load_time=self._header(t).stamp,
            resolution=float(grid.resolution), width=grid.width, height=grid.height,
            origin=self._pose(grid.origin[0], grid.origin[1]),
        )
        return self._t("nav_msgs/msg/OccupancyGrid", header=self._header(t), info=info,
                       data=np.ascontiguousarray(grid.data).reshape(-1).astype(np.int8))

    def _markers(self, t: float, adversaries):
        markers = []
        for key, a in sorted(adversaries.items()):
            for kind, ns, scale, color, z in (
                (2, "adversary", 0.5, (1.0, 0.0, 0.0, 1.0), 0.25),            # SPHERE
                (3, "risk_range", 2 * a.risk_range, (1.0, 0.0, 0.0, 0.25), 0.0),  # CYLINDER
            ):
                pose = self._pose(a.position[0], a.position[1])
                pose.position.z = z
                markers.append(self._t(
                    "visualization_msgs/msg/Marker", header=self._header(t), ns=ns, id=int(key), type=kind,
                    action=0, pose=pose,
                    scale=self._t("geometry_msgs/msg/Vector3", x=scale, y=scale, z=0.5 if kind == 2 else 0.05),
                    color=self._t("std_msgs/msg/ColorRGBA", r=color[0], g=color[1], b=color[2], a=color[3]),
                    lifetime=self._t("builtin_interfaces/msg/Duration", sec=0, nanosec=0), frame_locked=False,
                    points=[], colors=[], text="", mesh_resource="", mesh_use_embedded_materials=False,
                ))
        return self._t("visualization_msgs/msg/MarkerArray", markers=markers)

    # ---- recording -----------------------------------------------------------------
    def record(self, sim: Simulation, final: bool = False) -> None:
        """Writes what changed since the last call (a step listener)."""
        t = sim.t
        agents = [sim.operator, *sim.robots]
        for agent in agents:
            name = agent.view.name
            known = int(np.count_nonzero(agent.view.knowledge.grid.data >= 0))
            last_t, last_known = self._last_map.get(name, (-math.inf, -1))
            if known != last_known and (final or t - last_t >= self.map_period):
                msg = self._grid_msg(agent.view.knowledge.grid, t)
                self._write(f"/{name}/map", "nav_msgs/msg/OccupancyGrid", msg, t)
                self._last_map[name] = (t, known)
        if final or t - self._last_pose >= self.pose_period:
            for agent in agents:
                x, y = agent.view.position
                msg = self._t("geometry_msgs/msg/PoseStamped", header=self._header(t),
                              pose=self._pose(x, y, agent.heading))
                self._write(f"/{agent.view.name}/pose", "geometry_msgs/msg/PoseStamped", msg, t)
            self._last_pose = t
        plan = sim.operator.view.plan
        if plan.target != (self._last_plan.target if self._last_plan else None) or self._last_plan is None:
            points = [sim.operator.view.position, *plan.waypoints]
            poses = [self._t("geometry_msgs/msg/PoseStamped", header=self._header(t), pose=self._pose(x, y))
                     for x, y in points]
            self._write("/operator/plan", "nav_msgs/msg/Path",
                        self._t("nav_msgs/msg/Path", header=self._header(t), poses=poses), t)
            self._last_plan = plan
        known = {}
        for agent in agents:
            known.update(agent.view.knowledge.adversaries)
        if len(known) != self._adversaries_written:
            self._write("/adversaries", "visualization_msgs/msg/MarkerArray", self._markers(t, known), t)
            self._adversaries_written = len(known)
        for event in sim.events[self._events_written:]:
            msg = self._t("bodyguards/msg/CommEvent", header=self._header(event.time), kind=event.kind,
                          agents=list(event.agents),
                          position=self._t("geometry_msgs/msg/Point", x=float(event.position[0]),
                                           y=float(event.position[1]), z=0.0))
            self._write("/events", "bodyguards/msg/CommEvent", msg, event.time)
        self._events_written = len(sim.events)
        if not final and (self.flushed_at is None or t - self.flushed_at >= self.flush_period):
            self.flush()


@contextmanager
def _signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (a bag half closed is no bag at all)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
