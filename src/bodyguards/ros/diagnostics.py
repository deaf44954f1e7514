"""Rejected-packet counts on ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``).

Each node with a packet inbox reports one status named after the node, ``hardware_id`` the
agent's name, every ``~diagnostics_period`` seconds: packets received, accepted, rejected by
reason and by sender, and the last rejection. The level is WARN when something was rejected
since the previous report, OK otherwise (the counting is :class:`limits.RejectCounter`).
"""

from __future__ import annotations

import time
from typing import Callable

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bodyguards.agent.packets import PacketError
from bodyguards.graph.limits import DiagnosticSummary, RejectCounter, reason_of
from bodyguards.ros import convert, shutdown

TOPIC = "/diagnostics"
CLOCK_WAIT_S = 2.0  # [s] wall: how long a packet that came before the node's clock waits for it
_LEVELS = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN, "ERROR": DiagnosticStatus.ERROR}


def status_msg(summary: DiagnosticSummary, name: str, hardware_id: str) -> DiagnosticStatus:
    """The ``DiagnosticStatus`` of a summary."""
    status = DiagnosticStatus(level=_LEVELS[summary.level], name=name, message=summary.message,
                              hardware_id=hardware_id)
    status.values = [KeyValue(key=k, value=v) for k, v in summary.values]
    return status


def array_msg(summary: DiagnosticSummary, name: str, hardware_id: str, stamp: rospy.Time) -> DiagnosticArray:
    """A ``DiagnosticArray`` holding the one status of a summary."""
    msg = DiagnosticArray(status=[status_msg(summary, name, hardware_id)])
    msg.header.stamp = stamp
    return msg


class DiagnosticsReporter:
    """Publishes a counter's summary on ``/diagnostics`` every ``period`` seconds (ROS time)."""

    def __init__(self, counter: RejectCounter, hardware_id: str, period: float):
        self.counter = counter
        self.name = f"{rospy.get_name().lstrip('/')}: packets"
        self.hardware_id = hardware_id
        self.pub = rospy.Publisher(TOPIC, DiagnosticArray, queue_size=4)
        self.timer = shutdown.timer(period, self.publish)

    def publish(self, event=None) -> None:
        """One report."""
        self.pub.publish(array_msg(self.counter.summary(), self.name, self.hardware_id, rospy.Time.now()))


def started_time() -> float:
    """``rospy.get_time()``, once the node's clock has started: before its first ``/clock``
    message a simulated clock reads 0, which it waits up to ``CLOCK_WAIT_S`` [s, wall] to leave."""
    now, deadline = rospy.get_time(), time.monotonic() + CLOCK_WAIT_S
    while now == 0.0 and time.monotonic() < deadline and not rospy.is_shutdown():
        time.sleep(0.01)
        now = rospy.get_time()
    return now


def take_packet(msg, topic: str, limits, rejects: RejectCounter, deliver: Callable[[object, float], None]) -> None:
    """Converts a delivered ``InfoPacket`` and hands it to ``deliver(packet, now)``.

    A malformed packet is counted in ``rejects`` by sender and reason, logged naming the topic
    and the publishing node, and dropped; the caller keeps serving. A packet that comes before
    the node's simulated clock has started (ROS time 0, no ``/clock`` heard yet) waits up to
    ``CLOCK_WAIT_S`` for it: judged against 0, every stamp looks "from the future".
    """
    now = started_time()
    rejects.receive()
    try:
        packet = convert.packet_of(msg, limits, now)
        deliver(packet, now)
    except (PacketError, ValueError) as err:
        reject_packet(msg, topic, err, rejects)


def reject_packet(msg, topic: str, err: Exception, rejects: RejectCounter) -> None:
    """Counts a malformed ``InfoPacket`` in ``rejects`` by sender and reason and logs it,
    naming the topic and the publishing node; the packet is dropped."""
    reason = reason_of(err)
    who = convert.caller(msg)
    rejects.reject(msg.sender, reason, f"{topic} from {who}: {reason}: {err}")
    rospy.logwarn("%s: malformed packet from %s (sender %r, seq %d, %s): %s; dropped", topic, who,
                  msg.sender, msg.seq, reason, err)
