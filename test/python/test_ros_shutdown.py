"""Nodes at shutdown (bodyguards.ros.shutdown): rospy closes topics before ``is_shutdown()``,
so timers skip from the moment shutdown is requested and a closed topic met then is no error."""

from __future__ import annotations

import pytest

rospy = pytest.importorskip("rospy")

from bodyguards.ros import shutdown  # noqa: E402


@pytest.fixture
def ticks(monkeypatch):
    made = []
    monkeypatch.setattr(rospy, "Timer", lambda period, tick: made.append((period, tick)) or "timer")
    monkeypatch.setattr(rospy.core, "_in_shutdown", False)
    return made


def test_a_timer_turn_skips_once_shutdown_is_requested_and_a_closed_topic_then_is_no_error(ticks, monkeypatch):
    calls = []

    def publish(event):
        calls.append(event)
        if event == "closes":
            monkeypatch.setattr(rospy.core, "_in_shutdown", True)  # shutdown begins under this turn
        raise rospy.ROSException("publish() to a closed topic")

    assert shutdown.timer(0.5, publish) == "timer"
    period, tick = ticks[0]
    assert period.to_sec() == 0.5
    with pytest.raises(rospy.ROSException):
        tick("running")  # not shutting down: a closed topic is an error, reported
    tick("closes")  # shutdown began during the turn: not reported
    assert shutdown.shutting_down() and not rospy.is_shutdown()  # requested, rospy's flag not yet set
    tick("after")  # not run at all
    assert calls == ["running", "closes"]
