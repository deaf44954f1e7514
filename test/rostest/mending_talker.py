#!/usr/bin/env python3
"""rostest helper: publishes a counter on ``/chatter`` at 20 Hz until shutdown."""

import rospy
from std_msgs.msg import UInt32

if __name__ == "__main__":
    rospy.init_node("talker")
    pub = rospy.Publisher("/chatter", UInt32, queue_size=4)
    rate = rospy.Rate(20)
    n = 0
    while not rospy.is_shutdown():
        n += 1
        pub.publish(UInt32(n))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
