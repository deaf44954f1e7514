"""rostest helper: follows a sim.launch mission's ``/mission/status`` and ``/mission/done``."""

import threading
import time

import rospy
from std_msgs.msg import Bool, String


class MissionEnd:
    """The mission's latest status and whether it has ended (subscribes on construction)."""

    def __init__(self):
        self._lock = threading.Lock()
        self.done = False
        self.status = None
        rospy.Subscriber("/mission/done", Bool, self._on_done)
        rospy.Subscriber("/mission/status", String, self._on_status)

    def _on_done(self, msg):
        with self._lock:
            self.done = msg.data

    def _on_status(self, msg):
        with self._lock:
            self.status = msg.data

    def wait(self, timeout: float) -> bool:
        """Waits up to ``timeout`` wall seconds for the end; True if it came."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self._lock:
                if self.done:
                    return True
            time.sleep(0.2)
        return self.done
