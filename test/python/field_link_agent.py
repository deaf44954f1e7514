#!/usr/bin/env python3
"""Helper of test_field_link_node.py: an agent on its own ROS master, without the rest of the stack.

    field_link_agent.py send NAME    # publishes a packet of NAME on packets_out, twice a second
    field_link_agent.py listen NAME  # prints each packet NAME receives on packets_in as a JSON line
"""

import json
import sys

import numpy as np
import rospy
from bodyguards.msg import InfoPacket

from bodyguards import core
from bodyguards.agent.packets import Packet
from bodyguards.agent.strategy_api import Plan
from bodyguards.ros import convert


def send(name: str) -> None:
    pub = rospy.Publisher(f"/{name}/packets_out", InfoPacket, queue_size=4)
    data = np.full((40, 50), -1, np.int8)
    data[:20, :30] = 0
    cleared = np.zeros(data.shape, bool)
    cleared[:10, :10] = True
    seq = 0
    rate = rospy.Rate(2)
    while not rospy.is_shutdown():
        seq += 1
        data[20, seq % 50] = 100  # the map grows a little each time: deltas
        packet = Packet(name, "", seq, rospy.get_time(), f"{name}/map", (1.0, 1.0),
                        core.GridMap(data.copy(), 0.2, (0.0, 0.0)), cleared,
                        {"adv_0": core.Adversary((2.0, 3.0), 3.0)}, plan=Plan(((2.0, 2.0),), "explore", (2.0, 2.0)))
        pub.publish(convert.packet_msg(packet))
        rate.sleep()


def listen(name: str) -> None:
    def on_packet(msg):
        packet = convert.packet_of(msg)
        print(json.dumps({"sender": packet.sender, "seq": packet.seq, "frame": packet.frame,
                          "position": packet.position, "adversaries": {k: a.position for k, a in
                                                                       packet.adversaries.items()},
                          "known": int((packet.grid.data >= 0).sum()), "plan_target": packet.plan.target}),
              flush=True)

    rospy.Subscriber(f"/{name}/packets_in", InfoPacket, on_packet, queue_size=8)
    rospy.spin()


if __name__ == "__main__":
    mode, agent = sys.argv[1], sys.argv[2]
    rospy.init_node(f"{mode}_{agent}", anonymous=True)
    (send if mode == "send" else listen)(agent)
