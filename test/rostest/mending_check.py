#!/usr/bin/env python3
"""rostest: a subscription whose connection rospy lost for good hears its publisher again.

rospy makes a subscription's connection once, when the master announces the publisher. Two
ways it then stays without one, both seen in the graph and both made here on purpose:

- **lost**: the connection closes (a socket error) and is removed; the master has no news,
  so rospy never connects again;
- **dead**: the connection ends ``done`` but stays in the subscription's list (rospy's
  ``robust_connect_subscriber`` giving up), so rospy counts it as made.

With :func:`bodyguards.ros.mending.mend_subscriptions` running, messages must come again
within ``RECOVERY_S``; without it they never do (the test fails).
"""

import threading
import time
import unittest

import rospy
import rostest
from rospy.impl.registration import get_topic_manager
from std_msgs.msg import UInt32

from bodyguards.ros.mending import mend_subscriptions

RECOVERY_S = 8.0  # wall seconds: two missed checks at 1 s, the reconnection, some slack


class MendingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("mending_check")
        cls.mender = mend_subscriptions()
        cls.lock = threading.Lock()
        cls.heard = []
        rospy.Subscriber("/chatter", UInt32, cls.on_message, queue_size=8)

    @classmethod
    def on_message(cls, msg):
        with cls.lock:
            cls.heard.append(time.monotonic())

    def wait_for_message(self, after: float, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if self.heard and self.heard[-1] > after:
                    return True
            time.sleep(0.05)
        return False

    def connections(self):
        return list(get_topic_manager().get_subscriber_impl("/chatter").connections)

    def break_and_wait(self, how: str):
        self.assertTrue(self.wait_for_message(0.0, 20.0), "the talker was never heard")
        for connection in self.connections():
            if how == "dead":
                connection.cleanup_cb = None  # closed, yet left in the subscription's list
            connection.close()
        time.sleep(0.5)  # what was in flight
        broken = time.monotonic()
        self.assertTrue(all(c.done for c in self.connections()))
        self.assertTrue(self.wait_for_message(broken, RECOVERY_S),
                        f"/chatter not heard again within {RECOVERY_S:g} s of its connection being {how}")
        self.assertTrue(any(not c.done for c in self.connections()))

    def test_1_a_lost_connection_is_made_again(self):
        self.break_and_wait("lost")

    def test_2_a_dead_connection_left_in_the_list_is_replaced(self):
        self.break_and_wait("dead")
        self.assertGreaterEqual(self.mender.mended, 2)


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "mending_check", MendingTest)
