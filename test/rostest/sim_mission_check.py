#!/usr/bin/env python3
"""rostest: a sim.launch mission on a tiny world reaches the goal, safely, through the relay."""

import json
import threading
import time
import unittest
from pathlib import Path

import rospy
import rostest
from bodyguards.msg import CommEvent, RobotPlan
from std_msgs.msg import Bool, String


class SimMissionTest(unittest.TestCase):
    def test_the_operator_reaches_the_goal_safely(self):
        rospy.init_node("sim_mission_check")
        out = Path(rospy.get_param("~out"))
        lock = threading.Lock()
        seen = {"done": False, "status": None, "events": [], "modes": set()}

        def keep(key):
            def callback(msg):
                with lock:
                    seen[key] = msg.data
            return callback

        def event(msg):
            with lock:
                seen["events"].append(msg.kind)

        def plan(msg):
            with lock:
                seen["modes"].add(msg.mode)

        rospy.Subscriber("/mission/done", Bool, keep("done"))
        rospy.Subscriber("/mission/status", String, keep("status"))
        rospy.Subscriber("/comm/events", CommEvent, event)
        for robot in ("robot_0", "robot_1"):
            rospy.Subscriber(f"/{robot}/plan", RobotPlan, plan)
        deadline = time.monotonic() + 55
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with lock:
                if seen["done"]:
                    break
            time.sleep(0.2)
        self.assertTrue(seen["done"], f"the mission did not end in time (status {seen['status']})")
        self.assertEqual(seen["status"], "reached")
        summary = json.loads((out / "summary.json").read_text())
        self.assertEqual(summary["status"], "reached")
        self.assertEqual(summary["robots"], 2)
        self.assertEqual(summary["safety_violations"], 0)
        self.assertLessEqual(summary["find_time_s"], summary["reach_time_s"])
        self.assertAlmostEqual(summary["reach_time_s"], summary["sim_time_s"], places=6)
        self.assertGreater(summary["operator_received_area_m2"], 0.0)
        self.assertGreaterEqual(summary["return_events"], 1)
        self.assertIn("return", seen["events"], "the relay reported no return event on /comm/events")
        self.assertIn("explore", seen["modes"])
        records = [json.loads(line) for line in (out / "relay_log.jsonl").read_text().splitlines()]
        delivered = [r for r in records if r["delivered"]]
        self.assertTrue(delivered, "the relay delivered nothing")
        self.assertTrue(all(r["distance_m"] <= 5.0 and r["line_of_sight"] for r in delivered))
        self.assertTrue(any(not r["delivered"] for r in records), "the relay never dropped a packet")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "sim_mission_check", SimMissionTest)
