"""Small helpers shared by the Stage-style platform nodes (stage_sim, mapper_node, navigator_node)."""

from __future__ import annotations

import math
from typing import Optional, Tuple

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped

from bodyguards.ros import convert

Pose = Tuple[float, float, float]


def transform_msg(parent: str, child: str, pose: Pose, stamp: rospy.Time) -> TransformStamped:
    """A planar ``TransformStamped``: ``child`` at ``pose`` ``(x, y, yaw)`` [m, m, rad] in ``parent``."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y = float(pose[0]), float(pose[1])
    msg.transform.rotation = convert.yaw_quaternion(float(pose[2]))
    return msg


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
