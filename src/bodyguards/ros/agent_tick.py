"""One timer turn of an agent node (robot_node, operator_node), the same for both.

A turn that raises is logged and the node goes on with the next one. As the node shuts down,
its topics close under the timer thread: a turn then neither runs nor reports a closed topic
as an error.
"""

from __future__ import annotations

import traceback
from typing import Callable

import rospy
from std_msgs.msg import Time


def agent_tick(label: str, turn: Callable[[float], None], done: rospy.Publisher) -> None:
    """Runs ``turn(t)`` at ROS time ``t`` and publishes ``t`` on ``done`` (sim_node's lockstep)."""
    if rospy.is_shutdown():
        return
    t = rospy.get_time()
    try:
        turn(t)
    except Exception:  # one bad turn must not stop the node
        if rospy.is_shutdown():
            return
        rospy.logerr("%s: error in the planning loop:\n%s", label, traceback.format_exc())
    try:
        done.publish(Time(rospy.Time.from_sec(t)))  # done with this tick
    except rospy.ROSException:
        if not rospy.is_shutdown():
            raise
