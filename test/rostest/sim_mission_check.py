#!/usr/bin/env python3
"""rostest: a sim.launch mission on a tiny world reaches the goal, safely, through the relay.

Parameters: ``~out`` (sim.launch's), ``~robots`` (2), ``~timeout`` (wall seconds to wait for
the end, 55), ``~platform`` (``kinematic`` or ``stage``: who must own the clock, the robots'
maps, their move_base and each link of their tf chains).
"""

import json
import math
import threading
import unittest
from pathlib import Path

import rosgraph
import rospy
import rostest
from bodyguards.msg import CommEvent, RobotPlan
from mission_end import MissionEnd
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from tf2_msgs.msg import TFMessage


class SimMissionTest(unittest.TestCase):
    def test_the_operator_reaches_the_goal_safely(self):
        rospy.init_node("sim_mission_check")
        out = Path(rospy.get_param("~out"))
        robots = [f"robot_{i}" for i in range(rospy.get_param("~robots", 2))]
        platform = rospy.get_param("~platform", "kinematic")
        lock = threading.Lock()
        seen = {"events": [], "modes": set(), "tf": {}}

        def event(msg):
            with lock:
                seen["events"].append(msg.kind)

        def plan(msg):
            with lock:
                seen["modes"].add(msg.mode)

        def tf(msg):
            who = msg._connection_header["callerid"]
            with lock:
                for t in msg.transforms:
                    seen["tf"].setdefault((t.header.frame_id, t.child_frame_id), set()).add(who)

        def odom(msg, robot):
            p = msg.pose.pose.position
            with lock:
                seen["odom"][(robot, msg.header.stamp.to_nsec())] = (p.x, p.y)

        def planned_from(msg, robot):
            if msg.poses:
                p = msg.poses[0].pose.position
                with lock:
                    seen["planned_from"].append((robot, msg.header.stamp.to_nsec(), (p.x, p.y)))

        seen.update(odom={}, planned_from=[])
        end = MissionEnd()
        rospy.Subscriber("/comm/events", CommEvent, event)
        rospy.Subscriber("/tf", TFMessage, tf)
        rospy.Subscriber("/tf_static", TFMessage, tf)
        for robot in robots:
            rospy.Subscriber(f"/{robot}/plan", RobotPlan, plan)
            rospy.Subscriber(f"/{robot}/odom", Odometry, odom, callback_args=robot)
            rospy.Subscriber(f"/{robot}/plan_path", PathMsg, planned_from, callback_args=robot)
        self.assertTrue(end.wait(rospy.get_param("~timeout", 55.0)),
                        f"the mission did not end in time (status {end.status})")
        self.assertEqual(end.status, "reached")
        summary = json.loads((out / "summary.json").read_text())
        self.assertEqual(summary["status"], "reached")
        self.assertEqual(summary["robots"], len(robots))
        self.assertEqual(summary["safety_violations"], 0)
        self.assertLessEqual(summary["find_time_s"], summary["reach_time_s"])
        self.assertAlmostEqual(summary["reach_time_s"], summary["sim_time_s"], places=6)
        self.assertGreater(summary["operator_received_area_m2"], 0.0)
        self.assertGreater(summary["explored_area_m2"], 0.0)
        self.assertGreaterEqual(summary["return_events"], 1)
        # Why each robot came, from its plan's rule, as the embedded summary counts them.
        by_rule = summary["return_events_by_rule"]
        self.assertEqual(sum(by_rule.values()), summary["return_events"])
        self.assertNotIn("", by_rule)
        # The agent nodes report their planner calls: the summary has them as the embedded one does.
        self.assertGreater(summary["planning_ms"]["robot_cycle"]["calls"], 0)
        self.assertGreater(summary["planning_ms"]["operator"]["calls"], 0)
        self.assertIn("return", seen["events"], "the relay reported no return event on /comm/events")
        self.assertIn("explore", seen["modes"])
        records = [json.loads(line) for line in (out / "relay_log.jsonl").read_text().splitlines()]
        delivered = [r for r in records if r["delivered"]]
        self.assertTrue(delivered, "the relay delivered nothing")
        self.assertTrue(all(r["distance_m"] <= 5.0 and r["line_of_sight"] for r in delivered))
        self.assertTrue(any(not r["delivered"] for r in records), "the relay never dropped a packet")
        with lock:
            links = dict(seen["tf"])
        state = rosgraph.Master(rospy.get_name()).getSystemState()[0]  # the graph is still up (exit:=false)
        publishers = {topic: set(nodes) for topic, nodes in state}
        self.check_owners(platform, robots, publishers, links)
        if platform == "kinematic":
            with lock:
                self.check_ticks_plan_from_their_own_time(seen["odom"], seen["planned_from"])

    def check_ticks_plan_from_their_own_time(self, odom, planned_from):
        """A robot's tick at t plans from its pose at t: sim_node publishes a step's state before
        its clock (with the clock first, 85 % of a cave launch's ticks used the pose of the step
        before, 0.5 s old). ``plan_path`` starts at the pose the tick planned from."""
        judged = [(math.dist(at, odom[(robot, stamp)]) < 1e-6) for robot, stamp, at in planned_from
                  if (robot, stamp) in odom]
        self.assertGreater(len(judged), 20, "too few robot ticks with the odometry of their time")
        share = sum(judged) / len(judged)
        self.assertGreater(share, 0.8, f"only {share:.0%} of {len(judged)} robot ticks planned from their pose")

    def check_owners(self, platform, robots, publishers, links):
        """One clock, one map and one move_base per robot, each tf link from exactly one node."""
        stage = platform == "stage"
        self.assertEqual(publishers.get("/clock"), {"/stage_sim" if stage else "/sim_node"})
        for robot in robots:
            self.assertEqual(publishers.get(f"/{robot}/map"), {f"/{robot}/mapper" if stage else "/sim_node"})
            self.assertEqual(publishers.get(f"/{robot}/move_base/result"),
                             {f"/{robot}/move_base" if stage else "/sim_node"})
            self.assertEqual(publishers.get(f"/{robot}/detected_adversaries"), {"/sim_node"})
        owners = {
            ("world", "operator/map"): "/sim_node",
            ("operator/map", "operator/base_link"): "/sim_node",
        }
        for robot in robots:
            owners[("world", f"{robot}/map")] = "/stage_sim" if stage else "/sim_node"
            owners[(f"{robot}/map", f"{robot}/odom")] = f"/{robot}/mapper" if stage else "/sim_node"
            owners[(f"{robot}/odom", f"{robot}/base_link")] = "/stage_sim" if stage else "/sim_node"
        for link, owner in owners.items():
            self.assertEqual(links.get(link), {owner}, f"tf {link[0]} -> {link[1]}")
        children = {}
        for parent, child in links:
            children.setdefault(child, set()).add(parent)
        twice = {child: parents for child, parents in children.items() if len(parents) > 1}
        self.assertFalse(twice, f"frames with more than one parent: {twice}")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "sim_mission_check", SimMissionTest)
