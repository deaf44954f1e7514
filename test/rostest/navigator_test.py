#!/usr/bin/python3
"""navigator_node as move_base, on stage_sim + mapper_node + the grid planner (tiny_corridor):
it reaches a goal in the other corridor (through the opening, on a map it builds on the way),
aborts with a reason on a goal inside a wall and on one off the map, gives feedback, shrugs off a
malformed map, takes move_base_simple/goal, and stops when a goal is cancelled."""

from __future__ import annotations

import math
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from platform_rostest import Recorder, in_venv, wait_for_clock, wait_until

in_venv()

import actionlib  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Odometry  # noqa: E402
from nav_msgs.msg import Path as PathMsg  # noqa: E402
from rosgraph_msgs.msg import Log  # noqa: E402

TRUTH = "/robot_0/base_pose_ground_truth"


def goal_in(frame: str, x: float, y: float) -> MoveBaseGoal:
    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = frame
    goal.target_pose.header.stamp = rospy.Time.now()
    goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = x, y
    goal.target_pose.pose.orientation.w = 1.0
    return goal


class NavigatorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("navigator_test")
        wait_for_clock()
        cls.rec = Recorder()
        cls.rec.subscribe(TRUTH, Odometry)
        cls.rec.subscribe("/robot_0/odom", Odometry)
        cls.rec.subscribe("/robot_0/move_base/plan", PathMsg)
        cls.client = actionlib.SimpleActionClient("/robot_0/move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(20.0)), "no move_base action server"
        cls.feedback = []
        cls.logs = []
        rospy.Subscriber("/rosout", Log, cls.logs.append)

    def position(self):
        p = self.rec.latest[TRUTH].pose.pose.position
        return p.x, p.y

    def run_goal(self, goal: MoveBaseGoal, timeout: float):
        self.client.send_goal(goal, feedback_cb=self.feedback.append)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout)), "no result in time")
        return self.client.get_state(), self.client.get_goal_status_text()

    def test_1_reaches_a_goal_in_the_other_corridor(self):
        # From (1.5, 1.1) in the lower corridor, up through the opening at x = 1..2 m and along
        # the upper corridor: about 10 m, goal given in the world frame.
        state, text = self.run_goal(goal_in("world", 10.0, 3.0), 60.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        x, y = self.position()
        self.assertLess(math.hypot(x - 10.0, y - 3.0), 0.25)
        self.assertTrue(self.feedback, "no feedback")
        self.assertEqual(self.feedback[-1].base_position.header.frame_id, "robot_0/map")
        plan = self.rec.latest["/robot_0/move_base/plan"]
        self.assertEqual(plan.header.frame_id, "robot_0/map")
        self.assertGreater(len(plan.poses), 2)

    def test_2_aborts_on_a_goal_inside_a_wall(self):
        before = self.position()
        state, text = self.run_goal(goal_in("world", 6.0, 1.9), 20.0)  # the wall between the corridors
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("no path to the goal", text)
        self.assertIn("in an obstacle", text)
        self.assertLess(math.dist(before, self.position()), 0.3)  # it did not wander off

    def test_3_ignores_a_malformed_map_and_aborts_on_a_goal_off_the_map(self):
        bad_map = rospy.Publisher("/robot_0/map", OccupancyGrid, queue_size=1)
        self.assertTrue(wait_until(lambda: bad_map.get_num_connections() > 0, 5.0))
        bad = OccupancyGrid()
        bad.header.frame_id = "robot_0/map"
        bad.info.width, bad.info.height, bad.info.resolution = 10, 10, 0.2
        bad.data = [0] * 7  # not width * height cells
        bad_map.publish(bad)
        self.assertTrue(wait_until(lambda: any("/robot_0/map" in m.msg and rospy.get_name() in m.msg
                                               and m.level >= Log.WARN for m in self.logs), 5.0))
        state, text = self.run_goal(goal_in("robot_0/map", 40.0, 0.0), 20.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("outside the map", text)

    def test_4_cancel_stops_the_robot_and_simple_goals_drive_it(self):
        simple = rospy.Publisher("/robot_0/move_base_simple/goal", PoseStamped, queue_size=1)
        self.assertTrue(wait_until(lambda: simple.get_num_connections() > 0, 5.0))
        target = goal_in("world", 4.0, 3.0).target_pose
        start = self.position()
        simple.publish(target)
        self.assertTrue(wait_until(lambda: math.dist(start, self.position()) > 0.5, 15.0), "simple goal ignored")
        # A goal sent through the action replaces it; cancelling it stops the robot.
        self.client.send_goal(goal_in("world", 2.0, 1.0))
        rospy.sleep(1.0)
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(5.0)))
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertTrue(wait_until(lambda: abs(self.rec.latest["/robot_0/odom"].twist.twist.linear.x) < 1e-9
                                   and abs(self.rec.latest["/robot_0/odom"].twist.twist.angular.z) < 1e-9, 2.0))
        here = self.position()
        rospy.sleep(1.0)
        self.assertLess(math.dist(here, self.position()), 0.02)


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "navigator", NavigatorTest)
