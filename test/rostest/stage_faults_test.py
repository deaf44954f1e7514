#!/usr/bin/python3
"""stage_sim's faults from the outside: odometry drift within ``~pose_noise`` (0.5 m) for a robot
that drives and none for one that stands, then a failed robot that ignores its commands and
publishes no more scans."""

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
from bodyguards.msg import FailedRobots  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402

ROBOTS = ("robot_0", "robot_1")
START = {"robot_0": (1.5, 0.7)}  # tiny_rooms.world: robot_0 at [1.5 0.7 0 0], facing +x
POSE_NOISE = 0.5


def odom_error(rec: Recorder, name: str) -> float:
    """How far the robot's odometry is from its true pose [m] (its start frame is not turned)."""
    odom = rec.latest[f"/{name}/odom"].pose.pose.position
    truth = rec.latest[f"/{name}/base_pose_ground_truth"].pose.pose.position
    sx, sy = START.get(name, (0.0, 0.0))
    if name not in START:  # a robot that never moved: its odometry is its start
        return math.hypot(odom.x, odom.y)
    return math.hypot(odom.x - (truth.x - sx), odom.y - (truth.y - sy))


class StageFaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("stage_faults_test")
        wait_for_clock()
        cls.rec = Recorder()
        for name in ROBOTS:
            for topic, kind in (("base_scan", LaserScan), ("odom", Odometry), ("base_pose_ground_truth", Odometry)):
                cls.rec.subscribe(f"/{name}/{topic}", kind)
        assert wait_until(lambda: all(cls.rec.count(f"/{n}/odom") for n in ROBOTS), 10.0), "no odometry"

    def drive(self, name: str, v: float, w: float, seconds: float) -> None:
        pub = rospy.Publisher(f"/{name}/cmd_vel", Twist, queue_size=1)
        self.assertTrue(wait_until(lambda: pub.get_num_connections() > 0, 5.0))
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = v, w
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            pub.publish(cmd)
            rospy.sleep(0.1)

    def test_1_odometry_drifts_within_the_bound_while_driving(self):
        self.assertAlmostEqual(odom_error(self.rec, "robot_0"), 0.0, places=9)  # not driven yet
        errors = []
        for _ in range(4):  # 2 m along the room's bottom, in steps
            self.drive("robot_0", 0.5, 0.0, 1.0)
            errors.append(odom_error(self.rec, "robot_0"))
        print(f"odometry error of robot_0 while driving: {[round(e, 3) for e in errors]} m", flush=True)
        self.assertGreater(max(errors), 0.01, "pose_noise 0.5 m, yet the odometry did not drift")
        self.assertLessEqual(max(errors), POSE_NOISE + 1e-6)
        self.assertAlmostEqual(odom_error(self.rec, "robot_1"), 0.0, places=9)  # it stood still

    def test_2_a_failed_robot_stops_and_its_laser_falls_silent(self):
        failed = rospy.Publisher("/mission/failed_robots", FailedRobots, queue_size=1, latch=True)
        self.assertTrue(wait_until(lambda: failed.get_num_connections() > 0, 5.0))
        failed.publish(FailedRobots(robots=["robot_1"], times=[3.0]))
        rospy.sleep(0.5)
        scans = self.rec.count("/robot_1/base_scan")
        self.drive("robot_1", 0.0, 1.0, 1.5)  # turn in place: a working robot would
        self.assertEqual(self.rec.latest["/robot_1/odom"].twist.twist.angular.z, 0.0)
        self.assertAlmostEqual(odom_error(self.rec, "robot_1"), 0.0, places=9)
        self.assertLessEqual(self.rec.count("/robot_1/base_scan") - scans, 1, "a failed robot's laser kept publishing")
        self.assertGreater(self.rec.count("/robot_0/base_scan"), 0)


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "stage_faults", StageFaultsTest)
