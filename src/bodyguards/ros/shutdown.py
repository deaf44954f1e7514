"""What a node must know as rospy shuts down.

rospy closes every topic in a *pre*-shutdown hook (its registration cleanup), before
``rospy.is_shutdown()`` turns true: a timer thread that checks ``is_shutdown()`` and then
publishes can still meet a closed topic. :func:`shutting_down` is true from the moment shutdown
is requested, before any of that.
"""

from __future__ import annotations

import rospy


def shutting_down() -> bool:
    """True once rospy has been asked to shut down (topics may be closed already)."""
    return rospy.core.is_shutdown_requested() or rospy.is_shutdown()


def start_move_base_server(server) -> None:
    """Starts an ``actionlib.SimpleActionServer`` whose status timer stops before rospy closes
    its topics; actionlib's own timer would otherwise publish to a closed topic at shutdown and
    print a traceback from its thread (seen in make test's Stage mission)."""
    def quiet() -> None:
        inner = server.action_server
        with inner.lock:
            inner.started = False  # its timer's callback publishes only while started
            if inner.status_timer is not None:
                inner.status_timer.shutdown()

    server.start()
    rospy.core.add_client_shutdown_hook(quiet)  # run before any of rospy's own shutdown


def timer(period: float, callback) -> rospy.Timer:
    """A ``rospy.Timer`` calling ``callback(event)`` every ``period`` [s] that does not run once
    shutdown is requested, and does not report a closed topic met as shutdown began."""
    def tick(event) -> None:
        if shutting_down():
            return
        try:
            callback(event)
        except rospy.ROSException:
            if not shutting_down():
                raise

    return rospy.Timer(rospy.Duration(period), tick)
