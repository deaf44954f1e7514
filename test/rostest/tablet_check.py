#!/usr/bin/env python3
"""rostest: the tablet page served by operator_node, in headless Chromium, follows the ROS graph.

The page loads with nothing leaving localhost, draws the operator's map, lists the robots as
their packets reported them, and its Pause button stops the simulated operator (its pose on
``/operator/pose`` stays put while the mission goes on) until Resume moves it on.
Parameters: ``~url`` (the page), ``~timeout`` (wall seconds for each wait, 60).
"""

import sys
import tempfile
import threading
import unittest
from pathlib import Path

import rospy
import rostest
from geometry_msgs.msg import PoseStamped

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from tablet_browser import browser, have_browser, map_pixels, page_state, requested_hosts, wait_for


class TabletOnGraphTest(unittest.TestCase):
    def test_the_page_shows_the_graph_and_pauses_the_operator(self):
        self.assertTrue(have_browser(), "needs Debian's chromium and chromium-driver (tools/system_packages.sh)")
        rospy.init_node("tablet_check")
        url = rospy.get_param("~url")
        timeout = rospy.get_param("~timeout", 60.0)
        lock = threading.Lock()
        poses = []

        def pose(msg):
            with lock:
                poses.append((rospy.get_time(), msg.pose.position.x, msg.pose.position.y))

        def last():
            with lock:
                return poses[-1] if poses else None

        rospy.Subscriber("/operator/pose", PoseStamped, pose)
        with tempfile.TemporaryDirectory() as profile:
            driver = browser(Path(profile))
            try:
                def loaded():
                    try:
                        driver.get(url)
                    except Exception:
                        return False
                    return True

                wait_for("the page", loaded, timeout)
                wait_for("the operator's map", lambda: map_pixels(driver)["safe"] > 200, timeout)
                state = wait_for("robots reported", lambda: (s := page_state(driver)) and len(s["robots"]) == 2
                                 and s, timeout)
                self.assertEqual(state["status"], "running")
                wait_for("the operator walking", lambda: (s := page_state(driver))["path"] and s["operator"]["mode"]
                         == "move", timeout)
                driver.find_element("id", "pause").click()
                wait_for("the pause", lambda: page_state(driver)["paused"], timeout)
                start = rospy.get_time()
                wait_for("the operator to stop", lambda: rospy.get_time() > start + 2.0, timeout)  # in flight
                held = last()
                wait_for("5 s of mission time", lambda: rospy.get_time() > held[0] + 5.0, timeout)
                now = last()
                self.assertGreater(now[0], held[0] + 4.0, "the operator's pose kept being published")
                self.assertAlmostEqual(now[1], held[1], places=6)
                self.assertAlmostEqual(now[2], held[2], places=6)
                self.assertEqual(driver.find_element("id", "pause").text, "Resume")
                driver.find_element("id", "pause").click()
                wait_for("the operator moving on", lambda: (p := last()) and (p[1], p[2]) != (held[1], held[2]),
                         timeout)
                self.assertEqual(set(requested_hosts(driver)), {"127.0.0.1"})
            finally:
                driver.quit()


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "tablet_check", TabletOnGraphTest, sys.argv)
