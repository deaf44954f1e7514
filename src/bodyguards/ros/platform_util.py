"""Small helpers shared by the Stage-style platform nodes (stage_sim, mapper_node, navigator_node)."""

from __future__ import annotations

import math
from typing import Optional, Tuple

import rospy
import tf2_ros

from bodyguards.ros import convert

Pose = Tuple[float, float, float]


def lookup_pose(buffer: tf2_ros.Buffer, target: str, source: str, stamp: rospy.Time,
                timeout: float) -> Tuple[Optional[Pose], str]:
    """``(pose of frame source in frame target at stamp, "")`` or ``(None, why not)``."""
    try:
        tf = buffer.lookup_transform(target, source, stamp, rospy.Duration(timeout))
    except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as err:
        return None, str(err)
    t = tf.transform.translation
    yaw = convert.quaternion_yaw(tf.transform.rotation)
    pose = (float(t.x), float(t.y), float(yaw))
    if not all(math.isfinite(v) for v in pose):
        return None, f"non-finite transform {target} <- {source}"
    return pose, ""


def compose(a: Pose, b: Pose) -> Pose:
    """``a * b``: pose ``b`` given in frame ``a``, expressed in ``a``'s parent."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])
