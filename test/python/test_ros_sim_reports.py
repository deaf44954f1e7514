"""What sim_node hears for a ROS run's summary (bodyguards.ros.sim_reports): events take the rule of
their robot's plan, as the embedded simulator counts ``return_events_by_rule``.

Needs rospy and the package's generated messages (the catkin devel space); no ROS master.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from bodyguards.msg import CommEvent, RobotPlan

from bodyguards.graph.sim_world import PlannedElsewhere, SimWorld
from bodyguards.ros import sim_reports
from bodyguards.sim.config import SimConfig
from bodyguards.sim.metrics import summary
from bodyguards.sim.runner import build_simulation
from bodyguards.world.mission import load_mission

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.fixture
def inputs(monkeypatch):
    subscribed = []
    monkeypatch.setattr(sim_reports.rospy, "Subscriber", lambda topic, *a, **k: subscribed.append(topic))
    warnings = []
    monkeypatch.setattr(sim_reports.rospy, "logwarn_throttle", lambda period, text, *args: warnings.append(text % args))
    sim = build_simulation(load_mission(WORLDS / "tiny_rooms.yaml"), PlannedElsewhere("bodyguards"), seed=0,
                           robots=2, config=SimConfig(dt=0.5, time_limit=60.0))
    reports = sim_reports.SummaryInputs(SimWorld(sim), threading.Lock(), lambda stamp: stamp - 1.0,
                                        ["robot_0", "robot_1"])
    assert {"/comm/events", "/robot_0/plan", "/robot_1/plan"} <= set(subscribed)
    reports.warnings = warnings
    return reports


def event(kind, agents, t):
    msg = CommEvent(kind=kind, agents=list(agents))
    msg.header.stamp.secs = t
    return msg


def test_a_return_event_takes_the_rule_of_its_robots_latest_plan(inputs):
    inputs.on_plan(RobotPlan(robot="robot_0", mode="return", rule="optimisation"), "robot_0")
    inputs.on_event(event("return", ("robot_0", "operator"), 11))
    inputs.on_event(event("return", ("robot_1", "operator"), 12))  # no plan heard yet: it came by
    inputs.on_plan(RobotPlan(robot="robot_0", mode="explore", rule="contact"), "robot_0")
    inputs.on_event(event("return", ("operator", "robot_0"), 13))
    inputs.on_event(event("meeting", ("robot_0", "robot_1"), 14))
    events = inputs.world.sim.events
    assert [(e.time, e.kind, e.rule) for e in events] == [
        (10.0, "return", "optimisation"), (11.0, "return", "contact"), (12.0, "return", "contact"),
        (13.0, "meeting", "")]
    assert summary(inputs.world.sim, 0.0)["return_events_by_rule"] == {"contact": 2, "optimisation": 1}


def test_a_malformed_rule_is_ignored_and_the_last_good_one_kept(inputs):
    inputs.on_plan(RobotPlan(robot="robot_0", mode="return", rule="news"), "robot_0")
    inputs.on_plan(RobotPlan(robot="robot_0", mode="return", rule="x" * 1000), "robot_0")
    inputs.on_plan(RobotPlan(robot="robot_0", mode="return", rule="news; drop table"), "robot_0")
    inputs.on_event(event("return", ("robot_0", "operator"), 5))
    assert inputs.world.sim.events[-1].rule == "news"
    assert len(inputs.warnings) == 2 and all(w.startswith("/robot_0/plan: malformed rule") for w in inputs.warnings)
