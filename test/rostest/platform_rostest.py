"""Shared pieces of the Stage-style platform's rostests (stage_rates, mapper, navigator).

Test nodes start under ``/usr/bin/python3`` (rostest runs the script); :func:`in_venv`
re-executes them in the project's venv, as the node scripts do, so that they can load the
mission's ground truth with the same code as the nodes. Times are simulated: every wait
here is on ROS time, which stage_sim drives.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from collections import defaultdict
from typing import Callable, Dict, List, Tuple


def in_venv() -> None:
    """Re-executes this script in the project's venv (no-op when already there)."""
    from pathlib import Path

    from bodyguards.ros import entry

    python = entry.venv_python()
    if not python or os.environ.get("BODYGUARDS_REEXEC"):
        return
    if Path(sys.prefix).resolve() == Path(python).parent.parent.resolve():
        return
    os.environ["BODYGUARDS_REEXEC"] = "1"
    os.execv(python, [python, *sys.argv])


def wait_for_clock(timeout_wall: float = 30.0) -> None:
    """Blocks until ``/clock`` has started (ROS time is 0 before)."""
    import rospy

    deadline = time.monotonic() + timeout_wall
    while rospy.get_time() == 0.0:
        if time.monotonic() > deadline:
            raise AssertionError(f"no /clock after {timeout_wall:g} s: is stage_sim running?")
        time.sleep(0.01)


def wait_until(predicate: Callable[[], bool], timeout_sim: float, poll: float = 0.05) -> bool:
    """Waits up to ``timeout_sim`` simulated seconds for ``predicate``; its last value."""
    import rospy

    deadline = rospy.get_time() + timeout_sim
    while not predicate():
        if rospy.get_time() > deadline or rospy.is_shutdown():
            return predicate()
        time.sleep(poll)
    return True


class Recorder:
    """Keeps every message of some topics with its stamp and its (simulated) arrival time."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.stamps: Dict[str, List[Tuple[float, float]]] = defaultdict(list)
        self.latest: Dict[str, object] = {}

    def subscribe(self, topic: str, kind) -> None:
        import rospy

        rospy.Subscriber(topic, kind, self._on, callback_args=topic, queue_size=50)

    def _on(self, msg, topic: str) -> None:
        import rospy

        with self.lock:
            stamp = msg.header.stamp.to_sec() if hasattr(msg, "header") else math.nan
            self.stamps[topic].append((stamp, rospy.get_time()))
            self.latest[topic] = msg

    def count(self, topic: str) -> int:
        with self.lock:
            return len(self.stamps[topic])

    def rates(self, topic: str, t0: float, t1: float) -> Tuple[float, float]:
        """``(rate from header stamps, rate of arrivals)`` [Hz, simulated] of messages stamped in ``[t0, t1]``."""
        with self.lock:
            inside = [(s, r) for s, r in self.stamps[topic] if t0 <= s <= t1]
        if len(inside) < 2:
            return 0.0, 0.0
        stamps = [s for s, _ in inside]
        arrivals = [r for s, r in self.stamps[topic] if t0 <= r <= t1]
        by_stamp = (len(stamps) - 1) / (max(stamps) - min(stamps))
        return by_stamp, len(arrivals) / (t1 - t0)
