"""Planner call durations of the agent nodes for a ROS run's summary (bodyguards.graph.planning_times)."""

from __future__ import annotations

import math

import pytest

from bodyguards.graph.planning_times import MAX_SAMPLES, TimingOutbox, add_report, check_report


def test_the_outbox_reports_each_call_once():
    timings = {"robot_cycle": [1.0, 2.0]}
    outbox = TimingOutbox(timings)
    assert outbox.take() == (["robot_cycle", "robot_cycle"], [1.0, 2.0])
    assert outbox.take() == ([], [])
    timings["robot_cycle"].append(3.0)
    timings["return_opt"] = [4.0]
    assert outbox.take() == (["robot_cycle", "return_opt"], [3.0, 4.0])


def test_accepted_reports_add_up_in_the_simulations_timings():
    timings = {"robot_cycle": [], "operator": []}
    kinds, ms = ["robot_cycle", "operator", "robot_cycle"], [1.5, 0.2, 2.5]
    assert check_report("robot_1", kinds, ms) == ""
    add_report(timings, kinds, ms)
    add_report(timings, ["meeting"], [7.0])
    assert timings == {"robot_cycle": [1.5, 2.5], "operator": [0.2], "meeting": [7.0]}


@pytest.mark.parametrize("agent, kinds, ms, why", [
    ("the relay", ["operator"], [1.0], "agent"),
    ("operator", ["operator", "operator"], [1.0], "2 entries but 1"),
    ("operator", ["Operator cycle"], [1.0], "not a planner kind"),
    ("operator", ["operator"], [math.nan], "finite"),
    ("operator", ["operator"], [-1.0], ">= 0"),
    ("operator", ["operator"] * (MAX_SAMPLES + 1), [1.0] * (MAX_SAMPLES + 1), "at most"),
])
def test_malformed_reports_say_why(agent, kinds, ms, why):
    assert why in check_report(agent, kinds, ms)
