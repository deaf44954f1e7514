#!/usr/bin/python3
"""stage_sim from the outside: scan and odom rates per robot (10 +- 2 Hz in simulated time),
the scans' geometry from the world's ranger, frames, tf, velocity limits, and robustness to a
malformed command. Two robots on tiny_rooms (its world has two scouts)."""

from __future__ import annotations

import math
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from platform_rostest import Recorder, in_venv, wait_for_clock, wait_until

in_venv()

import rospy  # noqa: E402
import rostest  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Log  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402

ROBOTS = ("robot_0", "robot_1")
WINDOW = 5.0  # [s simulated] measured after a 1 s settling time


class StageRatesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("stage_rates_test")
        wait_for_clock()
        cls.rec = Recorder()
        for name in ROBOTS:
            for topic, kind in (("base_scan", LaserScan), ("odom", Odometry), ("base_pose_ground_truth", Odometry)):
                cls.rec.subscribe(f"/{name}/{topic}", kind)
        cls.logs = []
        rospy.Subscriber("/rosout", Log, cls.logs.append)
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        assert wait_until(lambda: all(cls.rec.count(f"/{n}/base_scan") for n in ROBOTS), 10.0), "no scans"
        cls.t0 = rospy.get_time() + 1.0
        assert wait_until(lambda: rospy.get_time() > cls.t0 + WINDOW + 0.5, 3 * WINDOW)

    def test_scan_and_odom_rates_are_10_hz_per_robot(self):
        for name in ROBOTS:
            for topic in ("base_scan", "odom"):
                by_stamp, arrivals = self.rec.rates(f"/{name}/{topic}", self.t0, self.t0 + WINDOW)
                print(f"rate /{name}/{topic}: {by_stamp:.2f} Hz by stamps, {arrivals:.2f} Hz arriving", flush=True)
                self.assertAlmostEqual(by_stamp, 10.0, delta=2.0, msg=f"/{name}/{topic} stamps")
                self.assertAlmostEqual(arrivals, 10.0, delta=2.0, msg=f"/{name}/{topic} arrivals")

    def test_scans_have_the_world_rangers_geometry(self):
        for name in ROBOTS:
            scan = self.rec.latest[f"/{name}/base_scan"]
            self.assertEqual(scan.header.frame_id, f"{name}/base_laser_link")
            self.assertEqual(len(scan.ranges), 720)  # tiny_rooms.world: samples 720
            self.assertAlmostEqual(scan.angle_max - scan.angle_min, 2 * math.pi, places=5)  # fov 360
            self.assertAlmostEqual(scan.angle_increment, 2 * math.pi / 719, places=7)
            self.assertEqual((scan.range_min, scan.range_max), (0.0, 8.0))
            self.assertTrue(all(0.0 < r <= 8.0 for r in scan.ranges))
            self.assertLess(min(scan.ranges), 8.0)  # the robots stand in a room: walls are seen

    def test_frames_and_tf(self):
        for name in ROBOTS:
            odom = self.rec.latest[f"/{name}/odom"]
            self.assertEqual((odom.header.frame_id, odom.child_frame_id), (f"{name}/odom", f"{name}/base_link"))
            truth = self.rec.latest[f"/{name}/base_pose_ground_truth"]
            self.assertEqual(truth.header.frame_id, "world")
            for parent, child in ((f"{name}/odom", f"{name}/base_link"), ("world", f"{name}/map"),
                                  (f"{name}/base_link", f"{name}/base_laser_link")):
                self.assertTrue(self.buffer.can_transform(parent, child, rospy.Time(0), rospy.Duration(2.0)),
                                f"tf {parent} -> {child}")
        # robot_0 starts at the world's pose [1.5 0.7 0 0]: its map frame sits there.
        tf = self.buffer.lookup_transform("world", "robot_0/map", rospy.Time(0))
        self.assertAlmostEqual(tf.transform.translation.x, 1.5)
        self.assertAlmostEqual(tf.transform.translation.y, 0.7)

    def test_velocity_commands_are_kept_within_the_limits_and_bad_ones_ignored(self):
        pub = rospy.Publisher("/robot_1/cmd_vel", Twist, queue_size=1)
        self.assertTrue(wait_until(lambda: pub.get_num_connections() > 0, 5.0))
        too_fast = Twist()
        too_fast.angular.z = 10.0  # turn in place: the room has space for that
        for _ in range(10):
            pub.publish(too_fast)
            rospy.sleep(0.1)
        twist = self.rec.latest["/robot_1/odom"].twist.twist
        self.assertAlmostEqual(twist.angular.z, 1.5, places=6)  # the mission's turn rate limit
        bad = Twist()
        bad.linear.x = float("nan")
        pub.publish(bad)
        rospy.sleep(1.0)  # the watchdog (0.5 s) stops the robot; the NaN changed nothing
        count = self.rec.count("/robot_1/odom")
        self.assertTrue(wait_until(lambda: self.rec.count("/robot_1/odom") > count + 5, 5.0), "stage_sim died")
        self.assertEqual(self.rec.latest["/robot_1/odom"].twist.twist.angular.z, 0.0)
        self.assertTrue(wait_until(lambda: any("/robot_1/cmd_vel" in m.msg and rospy.get_name() in m.msg
                                               and m.level >= Log.WARN for m in self.logs), 5.0),
                        "the malformed command was not reported with its topic and sender")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "stage_rates", StageRatesTest)
