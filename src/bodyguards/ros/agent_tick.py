"""One timer turn of an agent node (robot_node, operator_node), the same for both.

A turn that raises is logged and the node goes on with the next one, unless the node is shutting
down: its topics close under the timer thread then (before ``rospy.is_shutdown()``), and a closed
topic is no error. The nodes' timers are :func:`bodyguards.ros.shutdown.timer`, which runs no turn
once shutdown is requested and lets the lockstep's closed topic pass then.
"""

from __future__ import annotations

import traceback
from typing import Callable

import rospy
from std_msgs.msg import Time

from bodyguards.ros.shutdown import shutting_down


def agent_tick(label: str, turn: Callable[[float], None], done: rospy.Publisher) -> None:
    """Runs ``turn(t)`` at ROS time ``t`` and publishes ``t`` on ``done`` (sim_node's lockstep)."""
    t = rospy.get_time()
    try:
        turn(t)
    except Exception:  # one bad turn must not stop the node
        if shutting_down():
            return
        rospy.logerr("%s: error in the planning loop:\n%s", label, traceback.format_exc())
    done.publish(Time(rospy.Time.from_sec(t)))  # done with this tick
