"""Reading parameters, the mission briefing and frames (each node reads its own in one place)."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, Dict, Optional, Sequence

import rospy
import tf2_ros

from bodyguards.agent.frames import Pose2D
from bodyguards.agent.strategy_api import MissionParams
from bodyguards.graph import briefing
from bodyguards.graph.limits import PacketLimits
from bodyguards.ros.convert import pose2d_of_transform, transform_msg

BRIEFING_NS = "/mission"
PLANNING_TIMES_TOPIC = "/mission/planning_times"  # agent nodes -> sim_node: summary.json's planning_ms


class ParamError(ValueError):
    """A parameter with a wrong type or value; the message names it."""


def get(name: str, default: Any, kind: type = float, minimum: Optional[float] = None,
        choices: Optional[tuple] = None) -> Any:
    """The private parameter ``~name`` (``default`` if unset), checked.

    Raises:
        ParamError: naming the parameter when it has the wrong type or is out of range.
    """
    value = rospy.get_param("~" + name, default)
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError(f"~{name}: expected a number, got {value!r}")
        value = float(value)
        if math.isnan(value):
            raise ParamError(f"~{name}: NaN")
    elif kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f"~{name}: expected a whole number, got {value!r}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise ParamError(f"~{name}: expected true or false, got {value!r}")
    elif kind is str:
        if not isinstance(value, str):
            raise ParamError(f"~{name}: expected a string, got {value!r}")
    elif kind is list:
        if not isinstance(value, (list, tuple)):
            raise ParamError(f"~{name}: expected a list, got {value!r}")
        value = list(value)
    if minimum is not None and value < minimum:
        raise ParamError(f"~{name}: must be >= {minimum}, got {value!r}")
    if choices is not None and value not in choices:
        raise ParamError(f"~{name}: expected one of {', '.join(map(str, choices))}, got {value!r}")
    return value


_KINDS = {"float": float, "int": int, "bool": bool, "str": str}


def read_config(cls: type, names: Sequence[str], minimums: Optional[Dict[str, float]] = None, **given: Any) -> Any:
    """A config dataclass with each field of ``names`` read from ``~<field>``.

    Each default is the dataclass's own (declared once, next to what it configures); the
    parameter's type is the field's annotation (float, int, bool or str). Fields in ``given``
    are taken as they are; the rest keep their defaults. ``minimums`` are the node's own lower
    bounds on some of them (checked as :func:`get` checks them).

    Raises:
        ParamError: naming the parameter, for a wrong type or a value the dataclass refuses.
    """
    declared = {f.name: f for f in dataclasses.fields(cls)}
    values = dict(given)
    for name in names:
        f = declared.get(name)
        kind = _KINDS.get(f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")) if f else None
        if f is None or kind is None or f.default is dataclasses.MISSING:
            raise TypeError(f"{cls.__name__}.{name}: not a plain field with a default")
        values[name] = get(name, f.default, kind, minimum=(minimums or {}).get(name))
    try:
        return cls(**values)
    except ValueError as err:  # the dataclass's own check names the field, which is the parameter
        raise ParamError(f"~{err}") from None


def refuse(name: str, source: str) -> None:
    """Refuses the private parameter ``~name`` if it is set: its value has one source, ``source``.

    Raises:
        ParamError: naming both places.
    """
    if rospy.has_param("~" + name):
        raise ParamError(f"~{name} ({rospy.get_param('~' + name)!r}) is not read here: its one source is "
                         f"{source}; set it there")


def wait_for_briefing(timeout: float) -> MissionParams:
    """The mission briefing from ``/mission`` (goal in the world frame), waiting up to ``timeout`` [s wall]."""
    deadline = time.monotonic() + timeout
    while not rospy.is_shutdown():
        if rospy.has_param(BRIEFING_NS + "/goal"):
            values = rospy.get_param(BRIEFING_NS)
            try:
                return briefing.from_dict(values)
            except ValueError as err:
                raise ParamError(f"{BRIEFING_NS}/{err}") from None
        if time.monotonic() > deadline:
            raise ParamError(f"{BRIEFING_NS}: no mission briefing after {timeout:g} s (is sim_node or a "
                             "mission config loaded?)")
        time.sleep(0.1)
    raise rospy.ROSInterruptException("shutdown while waiting for the mission briefing")


def lookup(buffer: tf2_ros.Buffer, target: str, source: str, timeout: float = 0.0) -> Optional[Pose2D]:
    """The ``source`` frame in ``target`` as a :class:`Pose2D`, latest available; None if unknown."""
    try:
        transform = buffer.lookup_transform(target, source, rospy.Time(0), rospy.Duration(timeout))
    except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
        return None
    return pose2d_of_transform(transform.transform)


def wait_lookup(buffer: tf2_ros.Buffer, target: str, source: str, timeout: float) -> Pose2D:
    """Like :func:`lookup`, waiting up to ``timeout`` [s wall] for the transform."""
    deadline = time.monotonic() + timeout
    while not rospy.is_shutdown():
        pose = lookup(buffer, target, source)
        if pose is not None:
            return pose
        if time.monotonic() > deadline:
            raise ParamError(f"tf: no transform from {source!r} to {target!r} after {timeout:g} s")
        time.sleep(0.05)
    raise rospy.ROSInterruptException("shutdown while waiting for tf")


def initial_pose(value: list) -> list:
    """``~initial_pose``: ``[]`` or ``[x, y, yaw]`` ([m], [m], [rad]) in the world frame."""
    if not value:
        return []
    if len(value) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                  for v in value):
        raise ParamError(f"~initial_pose: expected [] or [x, y, yaw] in m, m, rad, got {value!r}")
    return [float(v) for v in value]


def publish_initial_pose(pose: list, world_frame: str, map_frame: str) -> Optional[tf2_ros.StaticTransformBroadcaster]:
    """Places ``map_frame`` in ``world_frame`` at ``pose`` on ``/tf_static`` (nothing if ``pose`` is empty).

    On hardware this is how an agent's frame is related to the others' (known initial
    poses); in simulation the sim node does it.
    """
    if not pose:
        return None
    msg = transform_msg(world_frame, map_frame, (pose[0], pose[1], pose[2]), rospy.Time.now())
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(msg)
    return broadcaster


class MissionLink:
    """What an agent node needs before it can plan: tf, its own frame placed, and the mission in that frame.

    Attributes:
        buffer: tf buffer (kept listening by ``listener``).
        listener: its listener.
        tf_static: the broadcaster of the agent's initial pose, if the node publishes it.
        mission: the mission briefing with the goal moved into the agent's map frame.
    """

    def __init__(self, initial: list, world_frame: str, map_frame: str, timeout: float):
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.tf_static = publish_initial_pose(initial, world_frame, map_frame)
        mission = wait_for_briefing(timeout)
        map_from_world = wait_lookup(self.buffer, map_frame, world_frame, timeout)
        self.mission = briefing.in_frame(mission, map_from_world.apply(mission.goal))


def packet_limits() -> PacketLimits:
    """``~max_map_cells`` [cells] and ``~max_future_s`` [s]: what a packet inbox accepts."""
    defaults = PacketLimits()
    return PacketLimits(max_cells=get("max_map_cells", defaults.max_cells, int, minimum=1),
                        max_future_s=get("max_future_s", defaults.max_future_s, float, minimum=0.0))


def diagnostics_period() -> float:
    """``~diagnostics_period`` [s]: between reports on ``/diagnostics``."""
    return get("diagnostics_period", 1.0, float, minimum=0.01)
