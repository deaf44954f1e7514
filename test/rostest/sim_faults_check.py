#!/usr/bin/env python3
"""rostest: a sim.launch mission with injected faults ends as it must, and the faults took effect.

Parameters: ``~out`` (sim.launch's), ``~expect`` (the final status), ``~failed``
(``robot_<i>@TIME``: the robot that fails and when [s]), ``~lossy`` (packet loss is on: some
delivery attempts must be lost), ``~timeout`` (wall seconds to wait for the end, 80).

Checked: the status and zero safety violations; ``/mission/failed_robots`` names the robot at
its time; its odometry stands still from then on; the relay delivers nothing from or to it
after it failed (its log); with packet loss, lost attempts are logged, and the summary counts those up to the end.
"""

import json
import math
import threading
import unittest
from pathlib import Path

import rospy
import rostest
from bodyguards.msg import FailedRobots
from mission_end import MissionEnd
from nav_msgs.msg import Odometry

from bodyguards.record.stamps import TIME_OFFSET_S  # sim_node: ROS time = mission time + this

IN_FLIGHT_S = 1.0  # simulated time the relay's latest /comm/counts may take to reach sim_node


class SimFaultsTest(unittest.TestCase):
    def test_the_mission_ends_as_expected_with_the_faults_in_effect(self):
        rospy.init_node("sim_faults_check")
        out = Path(rospy.get_param("~out"))
        expect = rospy.get_param("~expect")
        robot, when = rospy.get_param("~failed").split("@")
        when = float(when)
        lossy = rospy.get_param("~lossy", False)
        lock = threading.Lock()
        seen = {"failed": None, "odom": []}

        def failed(msg):
            with lock:
                seen["failed"] = dict(zip(msg.robots, msg.times))

        def odom(msg):
            with lock:
                p = msg.pose.pose.position
                seen["odom"].append((msg.header.stamp.to_sec() - TIME_OFFSET_S, p.x, p.y))

        end = MissionEnd()
        rospy.Subscriber("/mission/failed_robots", FailedRobots, failed)
        rospy.Subscriber(f"/{robot}/odom", Odometry, odom)
        self.assertTrue(end.wait(rospy.get_param("~timeout", 80.0)),
                        f"the mission did not end in time (status {end.status})")
        self.assertEqual(end.status, expect)
        summary = json.loads((out / "summary.json").read_text())
        self.assertEqual(summary["status"], expect)
        self.assertEqual(summary["safety_violations"], 0)
        self.assertTrue(summary["operator_known_safe"], "the operator did not end in known safe space")
        self.assertEqual(summary["failed_robots"], [{"robot": robot, "time_s": when}])
        self.assertEqual(seen["failed"], {robot: when})

        with lock:
            after = [(x, y) for t, x, y in seen["odom"] if t > when + 1.0]
        self.assertTrue(after, f"no odometry of {robot} after it failed")
        first = after[0]
        self.assertTrue(all(math.dist(first, p) < 1e-9 for p in after), f"{robot} moved after it failed")

        records = [json.loads(line) for line in (out / "relay_log.jsonl").read_text().splitlines()]
        late = [r for r in records if robot in (r["sender"], r["receiver"]) and r["t"] - TIME_OFFSET_S > when + 1.0]
        self.assertTrue(all(not r["delivered"] for r in late), f"the relay delivered {robot}'s packets after it failed")
        self.assertTrue(all(r["reason"].startswith(f"{robot} has failed") for r in late), late[:3])
        if lossy:
            # The graph keeps running after the end (exit false): only attempts up to the end
            # count, and the relay's totals of the last moment may still have been in flight.
            end = summary["sim_time_s"] + TIME_OFFSET_S
            lost = [r["t"] for r in records if r["reason"].startswith("lost")]
            until_end = sum(t <= end for t in lost)
            settled = sum(t <= end - IN_FLIGHT_S for t in lost)
            self.assertTrue(settled, "packet loss on, but no delivery attempt was lost")
            self.assertTrue(settled <= summary["lost_exchanges"] <= until_end,
                            f"the summary counts {summary['lost_exchanges']} lost attempts; the relay logged "
                            f"{until_end} up to the end, {settled} of them over {IN_FLIGHT_S:g} s before it")


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "sim_faults_check", SimFaultsTest)
