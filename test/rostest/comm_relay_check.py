#!/usr/bin/env python3
"""rostest: the comm relay delivers a packet only in range and in sight, moved into the receiver's frame.

tiny_rooms has a wall at x = 7.8-8.0 m with a door at y = 1.6-2.6 m. The receiver's frame is
turned a quarter turn against the sender's, so the delivered map must be rotated. Packets
over the relay's input limits (too many cells, a stamp far ahead, a NaN position) are not
delivered, and ``/diagnostics`` counts them by reason.
"""

import math
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from bodyguards.msg import Adversary, InfoPacket, LinkCounts, LinkState
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TransformStamped
from platform_rostest import wait_until

FRAMES = {"robot_0": (1.0, 0.4, 0.0), "robot_1": (2.0, -0.4, math.pi / 2)}  # x, y, yaw in world
RES = 0.2
WALL_CELL = (3, 4)  # occupied cell of the sender's 10 x 10 map


def to_frame(name, point):
    x, y, yaw = FRAMES[name]
    dx, dy = point[0] - x, point[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * dx + s * dy, -s * dx + c * dy)


def to_world(name, point):
    x, y, yaw = FRAMES[name]
    c, s = math.cos(yaw), math.sin(yaw)
    return (x + c * point[0] - s * point[1], y + s * point[0] + c * point[1])


def transform(parent, child, x, y, yaw):
    msg = TransformStamped()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id, msg.child_frame_id = parent, child
    msg.transform.translation.x, msg.transform.translation.y = x, y
    msg.transform.rotation.z, msg.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


class RelayHarness(unittest.TestCase):
    """Plays two robots to the relay: their frames and poses on tf, robot_0's packets, robot_1's inbox."""

    @classmethod
    def setUpClass(cls):
        rospy.init_node("comm_relay_check")
        cls.static = tf2_ros.StaticTransformBroadcaster()
        cls.static.sendTransform([transform("world", f"{n}/map", *f) for n, f in FRAMES.items()])
        cls.dynamic = tf2_ros.TransformBroadcaster()
        cls.positions = {"robot_0": (6.0, 2.0), "robot_1": (10.0, 2.0)}
        cls.lock = threading.Lock()
        cls.inbox, cls.deliveries, cls.diagnostics, cls.counts = [], [], [], []
        rospy.Subscriber("/comm/counts", LinkCounts, lambda m: cls._add(cls.counts, m))
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: cls._add(cls.diagnostics, m))
        rospy.Subscriber("/robot_1/packets_in", InfoPacket, lambda m: cls._add(cls.inbox, m))
        rospy.Subscriber("/comm/deliveries", LinkState, lambda m: cls._add(cls.deliveries, m))
        cls.outbox = rospy.Publisher("/robot_0/packets_out", InfoPacket, queue_size=4)
        rospy.Timer(rospy.Duration(0.05), cls._poses)
        deadline = time.monotonic() + 30
        while cls.outbox.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.0)

    @classmethod
    def _add(cls, box, msg):
        with cls.lock:
            box.append(msg)

    @classmethod
    def _poses(cls, event):
        with cls.lock:
            positions = dict(cls.positions)
        cls.dynamic.sendTransform([transform(f"{n}/map", f"{n}/base_link", *to_frame(n, p), 0.0)
                                   for n, p in positions.items()])

    def place(self, robot_0, robot_1):
        with self.lock:
            self.positions = {"robot_0": robot_0, "robot_1": robot_1}
            type(self).positions = self.positions
        time.sleep(0.5)  # let the poses reach the relay

    def packet(self, seq, sender="robot_0"):
        msg = InfoPacket(sender=sender, receiver="", seq=seq)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = msg.map.header.frame_id = "robot_0/map"
        info = msg.map.info
        info.resolution, info.width, info.height = RES, 10, 10
        info.origin.orientation.w = 1.0
        data = [0] * 100
        data[WALL_CELL[1] * 10 + WALL_CELL[0]] = 100
        msg.map.data = data
        msg.adversaries = [Adversary(id="adv_5", risk_range=3.0)]
        msg.adversaries[0].position.x, msg.adversaries[0].position.y = 1.0, 1.0
        pose = PoseStamped()
        pose.header.frame_id = "robot_0/map"
        pose.pose.position.x, pose.pose.position.y = to_frame("robot_0", self.positions["robot_0"])
        msg.plan.path.header.frame_id = "robot_0/map"
        msg.plan.path.poses = [pose]
        return msg

    def totals(self, until=lambda c: True, wait=5.0):
        """The relay's latest running totals (``/comm/counts``), waiting up to ``wait`` s for ``until``."""
        def latest():
            with self.lock:
                return self.counts[-1] if self.counts else None

        wait_until(lambda: latest() is not None and until(latest()), wait)
        return latest()

    def send_and_wait(self, seq, sender="robot_0", wait=3.0, msg=None):
        """Publishes a packet; returns (delivered message or None, the relay's record or None)."""
        self.outbox.publish(msg if msg is not None else self.packet(seq, sender))
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            with self.lock:
                got = [m for m in self.inbox if m.seq == seq]
                records = [d for d in self.deliveries if d.header.stamp.to_sec() > 0]
            if got:
                return got[0], records[-1] if records else None
            time.sleep(0.05)
        with self.lock:
            return None, self.deliveries[-1] if self.deliveries else None



class RelayTest(RelayHarness):
    def test_1_in_range_and_sight_it_delivers_in_the_receivers_frame(self):
        self.place((6.0, 2.0), (10.0, 2.0))  # 4 m apart, through the door
        got, record = self.send_and_wait(1)
        self.assertIsNotNone(got, "a packet in range and in sight was not delivered")
        self.assertEqual(got.header.frame_id, "robot_1/map")
        self.assertTrue(record.connected and record.line_of_sight)
        # The sender's occupied cell lies at the same world point in the receiver's map.
        wx, wy = to_world("robot_0", ((WALL_CELL[0] + 0.5) * RES, (WALL_CELL[1] + 0.5) * RES))
        rx, ry = to_frame("robot_1", (wx, wy))
        info = got.map.info
        col = math.floor((rx - info.origin.position.x) / info.resolution)
        row = math.floor((ry - info.origin.position.y) / info.resolution)
        self.assertEqual(got.map.data[row * info.width + col], 100)
        self.assertEqual(sum(1 for v in got.map.data if v == 100), 1)
        adversary = got.adversaries[0].position
        ax, ay = to_frame("robot_1", to_world("robot_0", (1.0, 1.0)))
        self.assertAlmostEqual(adversary.x, ax, places=6)
        self.assertAlmostEqual(adversary.y, ay, places=6)

    def test_2_out_of_range_it_drops(self):
        self.place((1.0, 2.0), (10.0, 2.0))  # 9 m apart, in sight through the door
        got, record = self.send_and_wait(2)
        self.assertIsNone(got, "a packet between agents 9 m apart was delivered")
        self.assertFalse(record.connected)
        self.assertAlmostEqual(record.distance, 9.0, places=3)
        self.assertTrue(record.line_of_sight)

    def test_3_out_of_sight_it_drops(self):
        self.place((6.0, 4.0), (10.0, 4.0))  # 4 m apart, the wall between
        got, record = self.send_and_wait(3)
        self.assertIsNone(got, "a packet through a wall was delivered")
        self.assertFalse(record.connected or record.line_of_sight)
        self.assertAlmostEqual(record.distance, 4.0, places=3)

    def test_4_a_forged_sender_is_dropped_and_the_relay_goes_on(self):
        self.place((6.0, 2.0), (10.0, 2.0))
        got, _ = self.send_and_wait(4, sender="robot_1")  # robot_1's name on robot_0's outbox
        self.assertIsNone(got)
        got, _ = self.send_and_wait(5)
        self.assertIsNotNone(got, "the relay stopped delivering after a malformed packet")

    def test_5_packets_over_the_limits_are_dropped_and_counted_by_reason(self):
        self.place((6.0, 2.0), (10.0, 2.0))  # in contact: only the limits stop these
        before = self.totals()
        huge = self.packet(6)
        huge.map.info.width = huge.map.info.height = 5000  # 25e6 cells claimed, 100 carried
        ahead = self.packet(7)
        ahead.header.stamp = rospy.Time.now() + rospy.Duration(3600.0)
        nowhere = self.packet(8)
        nowhere.plan.path.poses[0].pose.position.y = math.nan
        for seq, msg in ((6, huge), (7, ahead), (8, nowhere)):
            got, _ = self.send_and_wait(seq, msg=msg, wait=1.5)
            self.assertIsNone(got, f"packet {seq} over the limits was delivered")
        got, _ = self.send_and_wait(9)
        self.assertIsNotNone(got, "the relay stopped delivering after packets over its limits")

        def values():
            with self.lock:
                statuses = [s for d in self.diagnostics for s in d.status if s.hardware_id == "comm_relay"]
            return {kv.key: kv.value for kv in statuses[-1].values} if statuses else {}

        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not all(
                int(values().get(f"rejected {r}", "0")) >= 1 for r in ("too_large", "future", "nan")):
            time.sleep(0.1)
        counts = values()
        for reason in ("too_large", "future", "nan"):
            self.assertEqual(counts.get(f"rejected {reason}"), "1", f"{reason}: {counts}")
        self.assertEqual(counts.get("rejected from robot_0"), "nan 1, too_large 1, future 1")  # by sender
        # Totals come on their own topic: wait until they show packet 9 as well (under load the
        # latest ones may still be from before its delivery).
        after = self.totals(lambda c: c.malformed >= before.malformed + 3 and c.delivered >= before.delivered + 1)
        self.assertEqual((after.malformed - before.malformed, after.delivered - before.delivered), (3, 1))


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "comm_relay_check", RelayTest)
