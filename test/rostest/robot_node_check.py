#!/usr/bin/env python3
"""rostest: robot_node logs each malformed packet (naming topic and sender) and keeps running.

After a run of broken packets it must still publish plans, and still take a good packet: an
adversary that only that packet reports shows up among the robot's known adversaries. Packets
over its input limits (a map header claiming more cells than ``~max_map_cells``, a stamp far
ahead of its clock, a NaN position) are rejected too, and counted by reason on ``/diagnostics``.
"""

import math
import threading
import time
import unittest

import rospy
import rostest
from bodyguards.msg import Adversary, AdversaryArray, InfoPacket, RobotPlan
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log

INBOX = "/robot_0/packets_in"
NODE = "/robot_0/robot_node"


def packet(seq, sender="robot_1", frame="robot_0/map", **broken):
    msg = InfoPacket(sender=sender, receiver="", seq=seq)
    msg.header.stamp = rospy.Time.now() + rospy.Duration(broken.get("ahead", 0.0))
    msg.header.frame_id = msg.map.header.frame_id = frame
    msg.map.info.resolution = 0.2
    msg.map.info.origin.orientation.w = 1.0
    if broken.get("cells"):
        msg.map.info.width, msg.map.info.height = 4, 4
        msg.map.data = broken["cells"]
    if broken.get("claimed"):
        msg.map.info.width, msg.map.info.height = broken["claimed"]  # and no cells at all
    adversary = Adversary(id="camera_7", risk_range=3.0)
    adversary.position.x, adversary.position.y = broken.get("adversary", (4.0, 0.2))
    msg.adversaries = [adversary]
    if not broken.get("no_path"):
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = broken.get("position", (2.0, 0.0))
        msg.plan.path.poses = [pose]
    return msg


class RobotNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_node_check")
        cls.lock = threading.Lock()
        cls.plans, cls.logs, cls.known, cls.diagnostics = [], [], [], []
        rospy.Subscriber("/robot_0/plan", RobotPlan, lambda m: cls._add(cls.plans, m))
        rospy.Subscriber("/rosout", Log, lambda m: cls._add(cls.logs, m))  # what each node logs
        rospy.Subscriber("/robot_0/adversaries", AdversaryArray, lambda m: cls._add(cls.known, m))
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: cls._add(cls.diagnostics, m))
        cls.inbox = rospy.Publisher(INBOX, InfoPacket, queue_size=16)

    @classmethod
    def _add(cls, box, msg):
        with cls.lock:
            box.append(msg)

    def wait_for(self, what, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if what():
                    return True
            time.sleep(0.1)
        return False

    def warnings(self, seqs):
        """The node's warnings naming the inbox, this test's node and one of ``seqs``."""
        return [m for m in self.logs if m.name == NODE and m.level == Log.WARN and INBOX in m.msg
                and "malformed" in m.msg and "/robot_node_survives_malformed_packets" in m.msg
                and any(f"seq {s}," in m.msg for s in seqs)]

    def robot_statuses(self):
        return [s for d in self.diagnostics for s in d.status if s.hardware_id == "robot_0"]

    def test_limits_reject_huge_future_and_nan_packets_and_count_them(self):
        self.assertTrue(self.wait_for(lambda: any(p.mode == "explore" for p in self.plans), 40),
                        "robot_node never published an exploring plan")
        self.assertTrue(self.wait_for(lambda: self.inbox.get_num_connections() > 0, 10))
        self.assertTrue(self.wait_for(lambda: self.robot_statuses(), 15), "no robot_0 status on /diagnostics")
        with self.lock:
            before = len(self.diagnostics)
        broken = {
            101: ("too_large", packet(101, claimed=(5000, 5000))),  # 25e6 cells > 4e6, none carried
            102: ("future", packet(102, ahead=3600.0)),              # an hour ahead of the clock
            103: ("nan", packet(103, position=(math.nan, 0.0))),     # the sender nowhere
        }
        for _, msg in broken.values():
            self.inbox.publish(msg)
            time.sleep(0.05)
        self.assertTrue(self.wait_for(lambda: len(self.warnings(broken)) >= len(broken), 15),
                        f"expected {len(broken)} warnings, got {[m.msg for m in self.warnings(broken)]}")
        with self.lock:
            for seq, (reason, _) in broken.items():
                line = [m.msg for m in self.warnings([seq])]
                self.assertTrue(line and f", {reason})" in line[0], f"seq {seq}: expected reason {reason}: {line}")

        def counted():
            statuses = [s for d in self.diagnostics[before:] for s in d.status if s.hardware_id == "robot_0"]
            if not statuses:
                return False
            values = {kv.key: kv.value for kv in statuses[-1].values}
            return all(int(values.get(f"rejected {r}", "0")) >= 1 for r in ("too_large", "future", "nan"))

        self.assertTrue(self.wait_for(counted, 15), "/diagnostics did not count the rejections by reason")
        with self.lock:
            statuses = [s for d in self.diagnostics[before:] for s in d.status if s.hardware_id == "robot_0"]
            self.assertTrue(any(s.level == DiagnosticStatus.WARN for s in statuses),
                            "no WARN status after the rejections")
            values = {kv.key: kv.value for kv in statuses[-1].values}
            self.assertIn("robot_1", " ".join(values))  # counted by sender
            self.assertGreaterEqual(int(values["received"]), len(broken))
            seen = len(self.plans)
        self.assertTrue(self.wait_for(lambda: len(self.plans) > seen + 2, 15), "robot_node stopped publishing plans")

    def test_malformed_packets_are_logged_and_the_robot_keeps_going(self):
        self.assertTrue(self.wait_for(lambda: any(p.mode == "explore" for p in self.plans), 40),
                        "robot_node never published an exploring plan")
        self.assertTrue(self.wait_for(lambda: self.inbox.get_num_connections() > 0, 10))
        broken = [
            packet(1, cells=[0] * 15),                    # 15 cells for 4 x 4
            packet(2, cells=[120] * 16),                  # not an occupancy value
            packet(3, frame="robot_9/map"),               # not the robot's frame
            packet(4, adversary=(math.nan, 1.0)),         # adversary nowhere
            packet(5, sender="robot_0"),                  # from itself
            packet(6, sender="robot one"),                # no agent's name
            packet(7, no_path=True),                      # no sender position
        ]
        for msg in broken:
            self.inbox.publish(msg)
            time.sleep(0.05)

        seqs = [m.seq for m in broken]
        self.assertTrue(self.wait_for(lambda: len(self.warnings(seqs)) >= len(broken), 15),
                        f"expected {len(broken)} warnings naming {INBOX} and the sender, got "
                        f"{[m.msg for m in self.warnings(seqs)]}")
        with self.lock:
            seen = len(self.plans)
            self.assertFalse(any(a.id == "camera_7" for k in self.known for a in k.adversaries))
        self.assertTrue(self.wait_for(lambda: len(self.plans) > seen + 2, 15), "robot_node stopped publishing plans")
        self.inbox.publish(packet(8))
        self.assertTrue(self.wait_for(lambda: any(a.id == "camera_7" for k in self.known for a in k.adversaries), 15),
                        "robot_node did not take a good packet after the malformed ones")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "robot_node_check", RobotNodeTest)
