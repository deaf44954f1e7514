"""What sim_node hears for a ROS run's ``summary.json`` besides the world it steps.

The comm relay's communication events (``/comm/events``) and running totals (``/comm/counts``),
the agent nodes' planner call durations (``/mission/planning_times``), and each robot's plan
(``/robot_<i>/plan``), whose ``rule`` says why a robot that meets the operator came: the
summary's ``return_events_by_rule``, as the embedded simulator counts it
(:func:`bodyguards.agent.contacts.return_rule`).
"""

from __future__ import annotations

import threading
from typing import Callable, Dict, Sequence

import rospy

from bodyguards.agent.contacts import CONTACT, RETURN
from bodyguards.agent.names import OPERATOR
from bodyguards.graph.planning_times import add_report, check_report
from bodyguards.graph.sim_world import SimWorld
from bodyguards.msg import CommEvent, LinkCounts, PlanningTimes, RobotPlan
from bodyguards.ros import convert
from bodyguards.ros.convert import caller
from bodyguards.ros.params import PLANNING_TIMES_TOPIC

MAX_RULE_CHARS = 32  # a return rule is a word ("optimisation", "news", ...), not a text


class SummaryInputs:
    """Subscribes to the summary's inputs and hands them to ``world`` under ``lock``.

    Args:
        world: the world sim_node steps.
        lock: sim_node's lock around the world.
        mission_time: the mission time [s] of a ROS time [s].
        robots: the team's robot names.
    """

    def __init__(self, world: SimWorld, lock: threading.Lock, mission_time: Callable[[float], float],
                 robots: Sequence[str]):
        self.world, self.lock, self.mission_time = world, lock, mission_time
        self.rules: Dict[str, str] = {}  # each robot's latest plan's rule
        rospy.Subscriber("/comm/events", CommEvent, self.on_event, queue_size=16)
        rospy.Subscriber("/comm/counts", LinkCounts, self.on_counts, queue_size=4)
        rospy.Subscriber(PLANNING_TIMES_TOPIC, PlanningTimes, self.on_planning_times, queue_size=32)
        for name in robots:
            rospy.Subscriber(f"/{name}/plan", RobotPlan, self.on_plan, callback_args=name, queue_size=4)

    def on_plan(self, msg: RobotPlan, name: str) -> None:
        """A robot's plan: why it would come, were it to meet the operator now. A rule that is not
        a short word (the strategies' rules are) is logged and ignored."""
        rule = msg.rule or CONTACT
        if len(rule) > MAX_RULE_CHARS or not rule.replace("_", "").isalnum():
            rospy.logwarn_throttle(10.0, "/%s/plan: malformed rule %r from %s; ignored", name,
                                   rule[:MAX_RULE_CHARS], caller(msg))
            return
        with self.lock:
            self.rules[name] = rule

    def on_event(self, msg: CommEvent) -> None:
        """A communication event the relay saw; a return event takes its robot's rule."""
        agents = (*msg.agents, "", "")[:2]
        with self.lock:
            robot = next((a for a in agents if a != OPERATOR), "")
            rule = self.rules.get(robot, CONTACT) if msg.kind == RETURN else ""
            self.world.add_event(self.mission_time(msg.header.stamp.to_sec()), msg.kind, agents,
                                 convert.xy(msg.position), rule)

    def on_counts(self, msg: LinkCounts) -> None:
        """The relay's running totals: its lost delivery attempts are the lost exchanges."""
        with self.lock:
            self.world.sim.faults.count_lost(msg.lost)

    def on_planning_times(self, msg: PlanningTimes) -> None:
        """An agent node's planner call durations: the summary's ``planning_ms``."""
        why = check_report(msg.agent, msg.kinds, msg.ms)
        if why:
            rospy.logwarn_throttle(10.0, "%s: malformed report from %s: %s; ignored", PLANNING_TIMES_TOPIC,
                                   caller(msg), why)
            return
        with self.lock:
            add_report(self.world.sim.timings, msg.kinds, msg.ms)
