#!/usr/bin/env python3
"""rostest: the comm relay's packet loss (seeded, retried while in range) and failed robots.

With ``~packet_loss`` 0.5 about half of all delivery attempts are lost, yet every packet sent
while the two robots stay in contact gets through on a later attempt. Once
``/mission/failed_robots`` names robot_0, nothing of it is delivered and the pair's link is down.
"""

import time

import rospy
import rostest
from bodyguards.msg import FailedRobots, LinkState
from comm_relay_check import RelayHarness
from platform_rostest import wait_until

PACKETS = 12


class RelayFaultsTest(RelayHarness):
    def test_1_lost_deliveries_are_retried_while_in_range(self):
        self.place((6.0, 2.0), (10.0, 2.0))  # 4 m apart, through the door: in contact
        for seq in range(1, PACKETS + 1):
            got, _ = self.send_and_wait(seq, wait=15.0)
            self.assertIsNotNone(got, f"packet {seq} never got through on a link that held")

        def connected():
            with self.lock:
                return sum(1 for d in self.deliveries if d.connected)

        # The delivery records come on their own topic, and under load the last may follow the
        # packet it records.
        wait_until(lambda: connected() >= PACKETS, 5.0)
        with self.lock:
            lost = [d for d in self.deliveries if d.reason.startswith("lost")]
            through = [d for d in self.deliveries if d.connected]
        self.assertGreater(len(lost), 0, "packet loss 0.5 lost no attempt")
        self.assertGreaterEqual(len(through), PACKETS)
        self.assertTrue(all(d.a == "robot_0" and d.b == "robot_1" for d in lost))
        totals = self.totals(lambda c: c.lost >= len(lost) and c.delivered >= len(through))
        self.assertEqual((totals.lost, totals.delivered), (len(lost), len(through)), "/comm/counts")

    def test_2_a_failed_robot_falls_silent(self):
        self.place((6.0, 2.0), (10.0, 2.0))
        links = []
        rospy.Subscriber("/comm/links", LinkState, lambda m: self._add(links, m))
        failed = rospy.Publisher("/mission/failed_robots", FailedRobots, queue_size=1, latch=True)
        failed.publish(FailedRobots(robots=["robot_0"], times=[42.0]))
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            with self.lock:
                if any(m.reason.startswith("robot_0 has failed") for m in links):
                    break
            time.sleep(0.1)
        with self.lock:
            self.assertTrue(any(not m.connected and m.reason == "robot_0 has failed at 42 s" for m in links),
                            "the link to a failed robot is not reported down")
            count = len(self.inbox)
        got, record = self.send_and_wait(100, wait=3.0)
        self.assertIsNone(got, "a failed robot's packet was delivered")
        self.assertEqual(record.reason, "robot_0 has failed at 42 s")
        with self.lock:
            self.assertEqual(len(self.inbox), count)


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "comm_relay_faults_check", RelayFaultsTest)
