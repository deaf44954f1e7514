#!/usr/bin/python3
"""mapper_node on stage_sim (tiny_corridor): the map grows as the robot drives down the corridor
and agrees with the ground truth where seen; map_metadata and dynamic_map match it; a malformed
scan is reported (topic and sender) and mapping goes on."""

from __future__ import annotations

import math
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from platform_rostest import Recorder, in_venv, wait_for_clock, wait_until

in_venv()

import numpy as np  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import MapMetaData, OccupancyGrid, Odometry  # noqa: E402
from nav_msgs.srv import GetMap  # noqa: E402
from rosgraph_msgs.msg import Log  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402

from bodyguards import core  # noqa: E402
from bodyguards.ros import convert  # noqa: E402
from bodyguards.world import load_mission  # noqa: E402

MISSION = Path(__file__).resolve().parents[2] / "worlds" / "tiny_corridor.yaml"


def known(msg: OccupancyGrid) -> int:
    return sum(1 for v in msg.data if v >= 0)


class MapperTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("mapper_test")
        wait_for_clock()
        cls.rec = Recorder()
        cls.rec.subscribe("/robot_0/map", OccupancyGrid)
        cls.rec.subscribe("/robot_0/base_pose_ground_truth", Odometry)
        cls.meta = []
        rospy.Subscriber("/robot_0/map_metadata", MapMetaData, cls.meta.append)
        cls.logs = []
        rospy.Subscriber("/rosout", Log, cls.logs.append)
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.cmd = rospy.Publisher("/robot_0/cmd_vel", Twist, queue_size=1)
        assert wait_until(lambda: cls.rec.count("/robot_0/map") > 0, 15.0), "no map on /robot_0/map"
        cls.first = cls.rec.latest["/robot_0/map"]
        # Drive down the lower corridor at 0.5 m/s for 8 s, keeping the watchdog fed.
        forward = Twist()
        forward.linear.x = 0.5
        end = rospy.get_time() + 8.0
        while rospy.get_time() < end:
            cls.cmd.publish(forward)
            rospy.sleep(0.1)
        cls.cmd.publish(Twist())
        n = cls.rec.count("/robot_0/map")
        assert wait_until(lambda: cls.rec.count("/robot_0/map") > n, 5.0), "the map stopped updating"
        cls.last = cls.rec.latest["/robot_0/map"]

    def test_the_robot_drove_and_the_map_grew(self):
        x = self.rec.latest["/robot_0/base_pose_ground_truth"].pose.pose.position.x
        self.assertGreater(x, 1.5 + 3.0)
        print(f"known cells: {known(self.first)} at the start, {known(self.last)} after driving", flush=True)
        self.assertGreater(known(self.last), known(self.first) + 30)
        self.assertEqual(self.last.header.frame_id, "robot_0/map")
        self.assertAlmostEqual(self.last.info.resolution, 0.2, places=6)

    def test_the_map_agrees_with_the_ground_truth_where_seen(self):
        truth = load_mission(MISSION).truth
        grid = convert.grid_of(self.last)
        tf = self.buffer.lookup_transform("world", "robot_0/map", rospy.Time(0), rospy.Duration(5.0))
        ox, oy = tf.transform.translation.x, tf.transform.translation.y
        yaw = convert.quaternion_yaw(tf.transform.rotation)
        c, s = math.cos(yaw), math.sin(yaw)
        h = grid.resolution / 2 - 1e-3
        offsets = np.linspace(-h, h, 3)
        free_ok, occ_ok, checked = [], [], 0
        for cy, cx in zip(*np.nonzero(grid.data >= 0)):
            x, y = grid.center_of((int(cx), int(cy)))
            probes = [(ox + c * (x + dx) - s * (y + dy), oy + s * (x + dx) + c * (y + dy))
                      for dx in offsets for dy in offsets]
            if not all(truth.contains(p) for p in probes):
                continue
            classes = {bool(truth.data[truth.cell_of(p)[1], truth.cell_of(p)[0]] >= 50) for p in probes}
            value = int(grid.data[cy, cx])
            checked += 1
            if value == core.FREE:
                free_ok.append(classes == {False})  # a free cell lies wholly in free space...
                self.assertIn(False, classes)  # ...or at least partly: never inside a wall
            elif value == core.OCCUPIED:
                occ_ok.append(True in classes)  # an occupied cell touches a wall
        print(f"map vs truth: {checked} cells checked, free {np.mean(free_ok):.3f} of {len(free_ok)}, "
              f"occupied {np.mean(occ_ok):.3f} of {len(occ_ok)}", flush=True)
        self.assertGreater(checked, 200)
        self.assertGreater(len(occ_ok), 50)
        self.assertGreater(np.mean(free_ok), 0.97)
        self.assertGreater(np.mean(occ_ok), 0.97)

    def test_metadata_and_dynamic_map_match_the_map(self):
        self.assertTrue(wait_until(lambda: len(self.meta) > 0, 5.0))
        self.assertEqual(self.meta[-1].width * self.meta[-1].height, len(self.rec.latest["/robot_0/map"].data))
        rospy.wait_for_service("/robot_0/dynamic_map", 5.0)
        served = rospy.ServiceProxy("/robot_0/dynamic_map", GetMap)().map
        self.assertEqual(served.header.frame_id, "robot_0/map")
        self.assertGreaterEqual(known(served), known(self.last))

    def test_a_malformed_scan_is_reported_and_mapping_goes_on(self):
        pub = rospy.Publisher("/robot_0/base_scan", LaserScan, queue_size=1)
        self.assertTrue(wait_until(lambda: pub.get_num_connections() > 0, 5.0))
        bad = LaserScan()  # no frame, no beams
        bad.header.stamp = rospy.Time.now()
        for _ in range(3):
            pub.publish(bad)
            rospy.sleep(0.2)
        self.assertTrue(wait_until(lambda: any("/robot_0/base_scan" in m.msg and rospy.get_name() in m.msg
                                               and m.level >= Log.WARN for m in self.logs), 5.0))
        turn = Twist()
        turn.angular.z = 1.0
        n = self.rec.count("/robot_0/map")
        for _ in range(20):
            self.cmd.publish(turn)
            rospy.sleep(0.1)
        self.cmd.publish(Twist())
        self.assertTrue(wait_until(lambda: self.rec.count("/robot_0/map") > n, 5.0), "mapper stopped")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "mapper", MapperTest)
