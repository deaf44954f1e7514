"""Messages <-> the graph's ROS-free types (:mod:`bodyguards.graph`).

Conventions on the wire (also in docs/ros.md):

- ``InfoPacket.map`` is the sender's map as it is; ``InfoPacket.cleared`` holds one byte per
  map cell, 1 where the sender checked the cell for adversaries (empty: none checked). A map of 0 x 0 cells means
  the sender knows no map yet.
- ``RobotPlan.path`` and ``InfoPacket.operator_plan`` start at the agent's position at the
  stamp; the plan's waypoints follow. An empty ``operator_plan`` means no news of the operator.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
import rospy
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, TransformStamped
from nav_msgs.msg import OccupancyGrid, Path

from bodyguards import core
from bodyguards.agent.frames import Pose2D
from bodyguards.agent.packets import Packet, PacketError
from bodyguards.agent.strategy_api import OperatorNews, Plan
from bodyguards.graph import limits
from bodyguards.graph.limits import PacketLimits
from bodyguards.msg import Adversary, AdversaryArray, Appointment, InfoPacket, RobotPlan


# ---- small pieces ------------------------------------------------------------------------
def caller(msg) -> str:
    """The node that published ``msg`` (from its connection header)."""
    return getattr(msg, "_connection_header", {}).get("callerid", "?")


def point_msg(p: core.Point) -> Point:
    """A ``geometry_msgs/Point`` at ``p`` [m] (z = 0)."""
    return Point(float(p[0]), float(p[1]), 0.0)


def xy(p) -> core.Point:
    """The (x, y) of a message with ``x`` and ``y`` fields [m]."""
    return (float(p.x), float(p.y))


def yaw_quaternion(yaw: float) -> Quaternion:
    """A rotation of ``yaw`` [rad] about z."""
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def quaternion_yaw(q) -> float:
    """The rotation about z of quaternion ``q`` [rad]."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose2d_of_transform(transform) -> Pose2D:
    """A ``geometry_msgs/Transform`` as a planar :class:`Pose2D`."""
    t = transform.translation
    return Pose2D(float(t.x), float(t.y), quaternion_yaw(transform.rotation))


def transform_msg(parent: str, child: str, pose: Tuple[float, float, float], stamp: rospy.Time) -> TransformStamped:
    """A planar ``TransformStamped``: ``child`` at ``pose`` ``(x, y, yaw)`` [m, m, rad] in ``parent``."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y = float(pose[0]), float(pose[1])
    msg.transform.rotation = yaw_quaternion(float(pose[2]))
    return msg


def stamp_of(t: float) -> rospy.Time:
    """ROS time of ``t`` [s]."""
    return rospy.Time.from_sec(max(0.0, t))


def path_msg(points: Sequence[core.Point], frame: str, t: float) -> Path:
    """A ``nav_msgs/Path`` through ``points`` [m]."""
    msg = Path()
    msg.header.frame_id = frame
    msg.header.stamp = stamp_of(t)
    for p in points:
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose.position = point_msg(p)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def path_points(msg: Path) -> Tuple[core.Point, ...]:
    """The (x, y) of each pose of a ``nav_msgs/Path`` [m]."""
    return tuple(xy(p.pose.position) for p in msg.poses)


# ---- grids -------------------------------------------------------------------------------
def grid_msg(grid: core.GridMap, frame: str, t: float, data: Optional[np.ndarray] = None) -> OccupancyGrid:
    """A ``nav_msgs/OccupancyGrid`` of ``grid`` (or of other cells ``data`` on its geometry)."""
    msg = OccupancyGrid()
    msg.header.frame_id = frame
    msg.header.stamp = stamp_of(t)
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution = grid.resolution
    msg.info.width = grid.width
    msg.info.height = grid.height
    msg.info.origin = Pose(position=point_msg(grid.origin), orientation=Quaternion(0.0, 0.0, 0.0, 1.0))
    cells = grid.data if data is None else data
    msg.data = np.ascontiguousarray(cells, dtype=np.int8).ravel().tolist()
    return msg


def grid_of(msg: OccupancyGrid) -> core.GridMap:
    """A :class:`core.GridMap` of an axis-aligned ``OccupancyGrid``.

    Raises:
        ValueError: for a bad resolution, size, origin, rotation or cell value.
    """
    info = msg.info
    width, height = int(info.width), int(info.height)
    if len(msg.data) != width * height:
        raise ValueError(f"map: {len(msg.data)} cells for {width} x {height}")
    # The message carries a float32: read it as the shortest decimal that rounds to it (0.2,
    # not 0.200000003), as the grid planner does, so risk discs keep their cells.
    resolution = float(str(np.float32(info.resolution)))
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"map: resolution must be > 0 [m/cell], got {resolution}")
    q = info.origin.orientation
    if abs(quaternion_yaw(q)) > 1e-6 or abs(q.x) > 1e-6 or abs(q.y) > 1e-6:
        raise ValueError("map: rotated origins are not supported (the relay aligns maps)")
    data = np.asarray(msg.data, dtype=np.int16).reshape(height, width)
    if data.size and (data.min() < -1 or data.max() > 100):
        raise ValueError(f"map: cell values must be -1..100, got {int(data.min())}..{int(data.max())}")
    origin = xy(info.origin.position)
    if not all(math.isfinite(v) for v in origin):
        raise ValueError(f"map: origin not finite {origin}")
    return core.GridMap(data.astype(np.int8), resolution, origin)


# ---- adversaries ---------------------------------------------------------------------------
def adversary_msgs(adversaries: Dict[str, core.Adversary]) -> list:
    """``bodyguards/Adversary`` messages, by name."""
    return [Adversary(id=name, position=point_msg(a.position), risk_range=float(a.risk_range))
            for name, a in sorted(adversaries.items())]


def adversaries_of(items) -> Dict[str, core.Adversary]:
    """``bodyguards/Adversary`` messages as adversaries by name (unnamed ones get ``unnamed_<k>``)."""
    return {(a.id or f"unnamed_{k}"): core.Adversary(xy(a.position), float(a.risk_range)) for k, a in enumerate(items)}


def adversary_array(adversaries: Dict[str, core.Adversary], frame: str, t: float) -> AdversaryArray:
    """An ``AdversaryArray`` in ``frame``."""
    msg = AdversaryArray(adversaries=adversary_msgs(adversaries))
    msg.header.frame_id = frame
    msg.header.stamp = stamp_of(t)
    return msg


# ---- plans ---------------------------------------------------------------------------------
def robot_plan_msg(name: str, plan: Plan, position: core.Point, frame: str, t: float, rule: str = "") -> RobotPlan:
    """A ``RobotPlan`` (``robot`` empty for the operator); its path starts at ``position``;
    ``rule``: why a robot comes back (:func:`bodyguards.agent.contacts.return_rule`)."""
    msg = RobotPlan(robot="" if name == "operator" else name, mode=plan.mode, rule=rule)
    msg.header.frame_id = frame
    msg.header.stamp = stamp_of(t)
    msg.has_target = plan.target is not None
    if plan.target is not None:
        msg.target = point_msg(plan.target)
    msg.path = path_msg([position, *plan.waypoints], frame, t)
    return msg


def plan_of(msg: RobotPlan) -> Tuple[Optional[core.Point], Plan]:
    """``(position, plan)`` of a ``RobotPlan`` (position None when its path is empty)."""
    points = path_points(msg.path)
    target = xy(msg.target) if msg.has_target else None
    if not points:
        return None, Plan((), msg.mode or "idle", target)
    return points[0], Plan(points[1:], msg.mode or "idle", target)


# ---- packets -------------------------------------------------------------------------------
def packet_msg(packet: Packet) -> InfoPacket:
    """The ``InfoPacket`` of a packet."""
    msg = InfoPacket(sender=packet.sender, receiver=packet.receiver, seq=packet.seq)
    msg.header.frame_id = packet.frame
    msg.header.stamp = stamp_of(packet.stamp)
    if packet.grid is not None:
        msg.map = grid_msg(packet.grid, packet.frame, packet.stamp, packet.grid.data)
        msg.cleared = np.ascontiguousarray(packet.cleared, dtype=np.uint8).tobytes()
    else:
        msg.map.header.frame_id = packet.frame
        msg.map.info.resolution = 1.0
        msg.map.info.origin.orientation.w = 1.0
    msg.adversaries = adversary_msgs(packet.adversaries)
    news = packet.operator_news
    if news is not None:
        msg.operator_stamp = stamp_of(news.time)
        msg.operator_plan = path_msg([news.position, *news.plan.waypoints], packet.frame, news.time)
        msg.has_temporary_goal = news.plan.target is not None
        if news.plan.target is not None:
            msg.temporary_goal = point_msg(news.plan.target)
    msg.plan = robot_plan_msg(packet.sender, packet.plan, packet.position, packet.frame, packet.stamp)
    msg.appointments = [Appointment(peer=peer, point=point_msg(point), stamp=stamp_of(when))
                        for peer, (point, when) in sorted(packet.appointments.items())]
    msg.acked = sorted(packet.acks)
    msg.acked_seq = [packet.acks[agent] for agent in msg.acked]
    return msg


def _acks_of(msg: InfoPacket) -> dict:
    if len(msg.acked) != len(msg.acked_seq):
        raise PacketError(f"acked: {len(msg.acked)} agents but {len(msg.acked_seq)} seq numbers", reason="size")
    return {str(agent): int(seq) for agent, seq in zip(msg.acked, msg.acked_seq)}


def packet_of(msg: InfoPacket, packet_limits: Optional[PacketLimits] = None, now: Optional[float] = None) -> Packet:
    """The packet of an ``InfoPacket``.

    Args:
        msg: the message as received.
        packet_limits: the receiver's input limits (defaults: :class:`PacketLimits`); the map's
            header is checked against them before any cell is converted.
        now: the receiver's clock [s]; None: stamps are not checked against it.

    Raises:
        PacketError: naming what is malformed; its ``reason`` is one of ``limits.REASONS``.
    """
    packet_limits = packet_limits if packet_limits is not None else PacketLimits()
    try:
        if now is not None:
            limits.check_stamp("stamp", msg.header.stamp.to_sec(), now, packet_limits)
        grid = cleared = None
        info = msg.map.info
        if info.width or info.height or msg.map.data:
            if msg.map.header.frame_id and msg.map.header.frame_id != msg.header.frame_id:
                raise PacketError(f"map: frame {msg.map.header.frame_id!r} differs from the packet's "
                                  f"{msg.header.frame_id!r}")
            limits.check_map_header(info.width, info.height, len(msg.map.data), len(msg.cleared), packet_limits)
            limits.check_number("map.info.resolution", float(info.resolution))
            limits.check_number("map.info.origin.position.x", float(info.origin.position.x))
            limits.check_number("map.info.origin.position.y", float(info.origin.position.y))
            grid = grid_of(msg.map)
            cleared_bytes = np.frombuffer(bytes(msg.cleared), dtype=np.uint8)
            if cleared_bytes.size == 0:
                cleared_bytes = np.zeros(grid.data.size, dtype=np.uint8)  # a sender that checks nothing
            cleared = cleared_bytes.reshape(grid.shape) != 0
        position, plan = plan_of(msg.plan)
        if position is None:
            raise PacketError("plan.path: empty (it starts at the sender's position)")
        news = None
        operator_points = path_points(msg.operator_plan)
        if operator_points:
            if now is not None:
                limits.check_stamp("operator_stamp", msg.operator_stamp.to_sec(), now, packet_limits)
            target = xy(msg.temporary_goal) if msg.has_temporary_goal else None
            mode = "move" if len(operator_points) > 1 else "wait"
            news = OperatorNews(msg.operator_stamp.to_sec(), operator_points[0],
                                Plan(operator_points[1:], mode, target))
        packet = Packet(
            sender=msg.sender, receiver=msg.receiver, seq=int(msg.seq), stamp=msg.header.stamp.to_sec(),
            frame=msg.header.frame_id, position=position, grid=grid, cleared=cleared,
            adversaries=adversaries_of(msg.adversaries), operator_news=news, plan=plan,
            appointments={a.peer: (xy(a.point), a.stamp.to_sec()) for a in msg.appointments},
            acks=_acks_of(msg),
        )
    except PacketError:
        raise
    except (ValueError, TypeError, AttributeError) as err:
        raise PacketError(str(err)) from None
    packet.validate()
    return packet
