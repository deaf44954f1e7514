#!/usr/bin/env python3
"""rostest: a sim.launch mission in RViz 1.14 under Xvfb, every display without error.

Starts Xvfb, writes the mission's layout (``bodyguards.viz.rviz_layout``, as
``rviz_launcher`` does), opens it in rviz's own main window (``rviz_host.py``, librviz's
VisualizationFrame), waits until the operator has a plan (a safe path of two poses or more),
each robot has published its plan markers and ``~min_time`` of mission time has passed, lets
rviz draw for ``~settle`` seconds, takes a screenshot of the X screen (ImageMagick ``import``)
to ``~screenshot``, and fails if rviz's global status or any enabled display's status is not
Ok, if a marker display received nothing, if rviz logged an error about a marker or a display,
or if the map view is not most of the window.

Parameters: ``~mission`` (tiny_rooms), ``~robots`` (2), ``~screenshot`` (PNG path),
``~min_time`` (mission seconds, 0), ``~settle`` (3 s), ``~timeout`` (wall seconds, 90).
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest
from pathlib import Path

import rospy
import rostest
from nav_msgs.msg import Path as PathMsg
from visualization_msgs.msg import MarkerArray

from bodyguards.record.stamps import TIME_OFFSET_S
from bodyguards.ros.rviz_launcher import world_rect
from bodyguards.viz.rviz_layout import RvizLayout, write_config

HERE = Path(__file__).resolve().parent
WORLDS = HERE.parents[1] / "worlds"
# rviz's log lines at ERROR (or FATAL) that name a marker or a display; others (Mesa's GLSL
# linker notes on llvmpipe) are printed, not failed on.
ERROR_LINE = re.compile(r"\[\s*(ERROR|FATAL)\s*\]")
ABOUT_DISPLAYS = re.compile(r"marker|display|transform|topic", re.IGNORECASE)


def start_xvfb(width, height):
    """An Xvfb server on a free display: (process, ':N')."""
    read, write = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", f"{width}x{height}x24",
                             "-nolisten", "tcp"], pass_fds=(write,), stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as pipe:
        number = pipe.readline().strip()
    if not number:
        proc.kill()
        raise RuntimeError("Xvfb did not start")
    return proc, f":{number}"


def stop(proc):
    if proc is not None and proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()


class RvizCheck(unittest.TestCase):
    def test_every_display_is_ok_with_the_mission_running(self):
        rospy.init_node("rviz_check")
        mission = rospy.get_param("~mission", "tiny_rooms")
        robots = [f"robot_{i}" for i in range(rospy.get_param("~robots", 2))]
        shot = Path(rospy.get_param("~screenshot", "/tmp/rviz_check.png"))
        min_time = rospy.get_param("~min_time", 0.0)
        work = Path(tempfile.mkdtemp(prefix="rviz_check_"))
        layout = RvizLayout(robots=len(robots), world=world_rect(mission, WORLDS), frame_rate=10)
        config = write_config(layout, work / "layout.rviz")
        lock = threading.Lock()
        seen = {"path": 0, "plans": set()}

        def safe_path(msg):
            with lock:
                seen["path"] = max(seen["path"], len(msg.poses))

        def robot_markers(msg, name):
            if any(m.ns == "plan" for m in msg.markers):
                with lock:
                    seen["plans"].add(name)

        rospy.Subscriber("/operator/safe_path", PathMsg, safe_path)
        for name in robots:
            rospy.Subscriber(f"/{name}/markers", MarkerArray, robot_markers, callback_args=name)
        xvfb, host = None, None
        log_path, report_path, trigger = work / "rviz.log", work / "report.json", work / "trigger"
        try:
            xvfb, display = start_xvfb(layout.width, layout.height)
            env = {**os.environ, "DISPLAY": display}
            with open(log_path, "w") as log:
                host = subprocess.Popen([sys.executable, str(HERE / "rviz_host.py"), str(config), str(report_path),
                                         str(trigger)], env=env, stdout=log, stderr=subprocess.STDOUT)
            deadline = time.monotonic() + rospy.get_param("~timeout", 90.0)

            def ready():
                with lock:
                    planned = seen["path"] >= 2 and seen["plans"] >= set(robots)
                return planned and rospy.get_time() - TIME_OFFSET_S >= min_time

            while not ready() and time.monotonic() < deadline and host.poll() is None and not rospy.is_shutdown():
                time.sleep(0.2)
            self.assertIsNone(host.poll(), f"rviz exited early:\n{log_path.read_text()}")
            self.assertTrue(ready(), f"no plan in time: operator path {seen['path']} poses, robots with plans "
                                     f"{sorted(seen['plans'])}")
            time.sleep(rospy.get_param("~settle", 3.0))
            shot.parent.mkdir(parents=True, exist_ok=True)
            subprocess.run(["import", "-display", display, "-window", "root", str(shot)], check=True, timeout=30)
            print(f"rviz_check: screenshot {shot}")
            trigger.touch()
            host.wait(30)
            self.assertEqual(host.returncode, 0, f"rviz gave no report:\n{log_path.read_text()}")
            report = json.loads(report_path.read_text())
        finally:
            stop(host)
            stop(xvfb)
        log = log_path.read_text()
        errors = [line for line in log.splitlines() if ERROR_LINE.search(line)]
        print("rviz_check: rviz logged", len(errors), "error line(s)\n" + "\n".join(errors))
        about = [line for line in errors if ABOUT_DISPLAYS.search(line)]
        self.assertEqual(about, [], "rviz logged errors about markers or displays")
        self.assertEqual(report["global"], "Ok", report)
        bad = [d for d in report["displays"] if d["enabled"] and d["level"] != "Ok"]
        self.assertEqual(bad, [], "displays not Ok:\n" + json.dumps(bad, indent=1))
        markers = [d for d in report["displays"] if d["enabled"] and d["display"].endswith("markers")]
        self.assertEqual(len(markers), 1 + len(robots), report["displays"])
        drawn = {d["display"]: set(d["namespaces"]) for d in markers}  # a namespace shows once a marker of it came
        self.assertLessEqual({"operator", "goal", "safe_path", "mode"}, drawn.get("operator/markers", set()), drawn)
        for name in robots:
            self.assertLessEqual({"robot", "mode", "plan"}, drawn.get(f"{name}/markers", set()), drawn)
        render_w, window_w = report["render"][0], report["window"][0]
        self.assertGreater(render_w, 0.6 * window_w, f"map view {render_w} px of a {window_w} px window")
        self.assertGreater(shot.stat().st_size, 10000)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "rviz_check", RvizCheck)
