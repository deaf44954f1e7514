"""robot_node: one robot's BodyGuards planner (``alg:online``, robot side), one per robot namespace.

Reads the robot's own map (SLAM, or the sim node), its pose from tf, its detector's
adversaries and the packets the comm relay delivers to it; runs the robot strategy (the same
code as the embedded simulator); drives ``move_base`` along the plan; publishes the plan, the
mode, the merged map, the known adversaries and markers; and hands its packets to the relay.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from dataclasses import dataclass
from typing import Optional

import actionlib
import numpy as np
import rospy
from actionlib import CommState
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid, Path
from std_msgs.msg import String, Time
from visualization_msgs.msg import MarkerArray

from bodyguards import core
from bodyguards.agent.contacts import return_rule
from bodyguards.agent.following import next_goal
from bodyguards.agent.frames import Pose2D
from bodyguards.agent.runtime import AgentRuntime, RuntimeConfig
from bodyguards.graph.limits import PacketLimits, RejectCounter
from bodyguards.graph.planning_times import TimingOutbox
from bodyguards.msg import AdversaryArray, InfoPacket, PlanningTimes, RobotPlan
from bodyguards.ros import convert, markers, params, shutdown
from bodyguards.ros.agent_tick import agent_tick
from bodyguards.ros.convert import caller
from bodyguards.ros.diagnostics import DiagnosticsReporter, take_packet
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.ros.params import PLANNING_TIMES_TOPIC
from bodyguards.strategy.registry import METHODS


@dataclass(frozen=True)
class RobotNodeParams:
    """The node's parameters (docs/ros.md: robot_node)."""

    name: str
    map_frame: str
    base_frame: str
    world_frame: str
    map_topic: str
    move_base: str
    detections_topic: str
    initial_pose: list
    method: str
    tick: float
    map_period: float
    goal_tolerance: float
    lookahead: float
    startup_timeout: float
    runtime: RuntimeConfig
    limits: PacketLimits
    diagnostics_period: float


def read_params() -> RobotNodeParams:
    """All of the node's parameters, checked."""
    namespace = rospy.get_namespace().strip("/")
    name = params.get("name", namespace.rsplit("/", 1)[-1] if namespace else "robot_0", str)
    return RobotNodeParams(
        name=name,
        map_frame=params.get("map_frame", f"{name}/map", str),
        base_frame=params.get("base_frame", f"{name}/base_link", str),
        world_frame=params.get("world_frame", "world", str),
        map_topic=params.get("map_topic", "map", str),
        move_base=params.get("move_base", "move_base", str),
        detections_topic=params.get("detections_topic", "detected_adversaries", str),
        initial_pose=params.initial_pose(params.get("initial_pose", [], list)),
        method=params.get("method", "bodyguards", str, choices=tuple(METHODS)),
        tick=params.get("tick", 0.5, float, minimum=0.01),
        map_period=params.get("map_period", 1.0, float, minimum=0.0),
        goal_tolerance=params.get("goal_tolerance", 0.15, float, minimum=0.0),
        lookahead=params.get("lookahead", 1.0, float, minimum=0.0),
        startup_timeout=params.get("startup_timeout", 60.0, float, minimum=0.0),
        runtime=params.read_config(RuntimeConfig, ("plan_period", "packet_period", "contact_timeout", "event_gap"),
                                   {"plan_period": 0.01, "packet_period": 0.01, "contact_timeout": 0.01,
                                    "event_gap": 0.0}),
        limits=params.packet_limits(),
        diagnostics_period=params.diagnostics_period(),
    )


class RobotNode:
    """The node: callbacks feed an :class:`AgentRuntime`, a timer runs the loop."""

    def __init__(self, p: RobotNodeParams):
        self.p = p
        self.link = params.MissionLink(p.initial_pose, p.world_frame, p.map_frame, p.startup_timeout)
        self.buffer = self.link.buffer
        local = self.link.mission
        self.runtime = AgentRuntime(p.name, local, METHODS[p.method](), p.runtime, frame=p.map_frame)
        self.lock = threading.Lock()
        self.goal: Optional[core.Point] = None
        self.goal_id = 0
        self.server_ready = False
        self.rejects = RejectCounter()
        self._map_version = -1
        self._map_sent = -math.inf
        self._markers_sent = -math.inf
        self._adversaries_sent = -1
        latched = {"queue_size": 1, "latch": True}
        self.pub_plan = rospy.Publisher("plan", RobotPlan, **latched)
        self.pub_mode = rospy.Publisher("mode", String, **latched)
        self.pub_path = rospy.Publisher("plan_path", Path, **latched)
        self.pub_markers = rospy.Publisher("markers", MarkerArray, **latched)
        self.pub_map = rospy.Publisher("merged_map", OccupancyGrid, **latched)
        self.pub_adversaries = rospy.Publisher("adversaries", AdversaryArray, **latched)
        self.pub_packets = rospy.Publisher("packets_out", InfoPacket, queue_size=4)
        self.pub_times = rospy.Publisher(PLANNING_TIMES_TOPIC, PlanningTimes, queue_size=8)
        self.timing_outbox = TimingOutbox(self.runtime.timings)
        self.move_base = actionlib.ActionClient(p.move_base, MoveBaseAction)
        self.handle = None
        self.outcomes: deque = deque()
        rospy.Subscriber(p.map_topic, OccupancyGrid, self.on_map, queue_size=1)
        rospy.Subscriber(p.detections_topic, AdversaryArray, self.on_detections, queue_size=4)
        self.packet_topic = rospy.resolve_name("packets_in")
        rospy.Subscriber("packets_in", InfoPacket, self.on_packet, queue_size=16)
        self.diagnostics = DiagnosticsReporter(self.rejects, p.name, p.diagnostics_period)
        self.pub_tick = rospy.Publisher("tick", Time, queue_size=4)  # sim_node's lockstep
        self.timer = shutdown.timer(p.tick, self.tick)
        rospy.loginfo("%s: %s strategy, map frame %s, goal (%.2f, %.2f) m in it", p.name, p.method, p.map_frame,
                      *local.goal)

    # ---- inputs -------------------------------------------------------------------------
    def on_map(self, msg: OccupancyGrid) -> None:
        """The robot's own map."""
        try:
            if msg.header.frame_id and msg.header.frame_id != self.p.map_frame:
                raise ValueError(f"frame {msg.header.frame_id!r}, expected {self.p.map_frame!r}")
            grid = convert.grid_of(msg)
        except ValueError as err:
            rospy.logwarn("%s: malformed map from %s: %s; ignored", rospy.resolve_name(self.p.map_topic), caller(msg),
                          err)
            return
        with self.lock:
            self.runtime.own_map(grid, msg.header.stamp.to_sec() or rospy.get_time())

    def on_detections(self, msg: AdversaryArray) -> None:
        """Adversaries the robot's detector reports (in any frame tf knows)."""
        frame = msg.header.frame_id or self.p.map_frame
        pose = params.lookup(self.buffer, self.p.map_frame, frame) if frame != self.p.map_frame else Pose2D()
        if pose is None:
            rospy.logwarn("%s: no transform from %s to %s; detections from %s dropped",
                          rospy.resolve_name(self.p.detections_topic), frame, self.p.map_frame, caller(msg))
            return
        found = {}
        for name, a in convert.adversaries_of(msg.adversaries).items():
            if not (all(math.isfinite(v) for v in a.position) and math.isfinite(a.risk_range) and a.risk_range > 0):
                rospy.logwarn("%s: malformed adversary %r from %s; ignored",
                              rospy.resolve_name(self.p.detections_topic), name, caller(msg))
                continue
            found[name] = core.Adversary(pose.apply(a.position), a.risk_range)
        with self.lock:
            self.runtime.detections(found, rospy.get_time())

    def on_packet(self, msg: InfoPacket) -> None:
        """A packet the relay delivered; a malformed one is logged, counted by reason and dropped."""
        take_packet(msg, self.packet_topic, self.p.limits, self.rejects, self._deliver)

    def _deliver(self, packet, now: float) -> None:
        with self.lock:
            self.runtime.receive(packet, now)

    # ---- navigation ---------------------------------------------------------------------
    def _transition(self, goal_id: int, handle) -> None:
        """actionlib's callback (its own lock held): only queue the outcome, never wait here."""
        if handle.get_comm_state() == CommState.DONE:
            self.outcomes.append((goal_id, handle.get_goal_status()))

    def _outcomes(self) -> None:
        while self.outcomes:
            goal_id, status = self.outcomes.popleft()
            if goal_id != self.goal_id:
                continue  # an earlier goal, replaced since
            if status == GoalStatus.SUCCEEDED and self.goal is not None:
                self.runtime.navigation_reached(self.goal)  # however close the base got: go on from there
            self.goal = self.handle = None
            if status in (GoalStatus.ABORTED, GoalStatus.REJECTED, GoalStatus.LOST):
                rospy.logwarn("%s: move_base gave up on its goal (status %d); planning again", self.p.name, status)
                self.runtime.navigation_failed()

    def _drive(self) -> None:
        view = self.runtime.view
        position = self.runtime.position
        if view is None or position is None:
            return
        if not self.server_ready:
            self.server_ready = self.move_base.wait_for_server(rospy.Duration(0.01))
            if not self.server_ready:
                return
        self._outcomes()
        goal = next_goal(position, view.plan.waypoints, self.goal, self.p.goal_tolerance, self.p.lookahead)
        if goal is None:
            if self.handle is not None:
                self.handle.cancel()
            self.goal = self.handle = None
            return
        if self.goal is not None and math.dist(goal, self.goal) < 1e-6:
            return
        self.goal = goal
        self.goal_id += 1
        target = MoveBaseGoal()
        target.target_pose.header.frame_id = self.p.map_frame
        target.target_pose.header.stamp = rospy.Time.now()
        target.target_pose.pose.position = convert.point_msg(goal)
        heading = math.atan2(goal[1] - position[1], goal[0] - position[0])
        target.target_pose.pose.orientation = convert.yaw_quaternion(heading)
        goal_id = self.goal_id
        # Dropping the old handle stops its callbacks; move_base preempts the old goal itself.
        self.handle = self.move_base.send_goal(target, transition_cb=lambda h: self._transition(goal_id, h))

    # ---- the loop -----------------------------------------------------------------------
    def tick(self, event=None) -> None:
        """One turn of ``alg:online``: pose, plan, drive, publish, send."""
        agent_tick(self.p.name, self._tick, self.pub_tick)

    def _tick(self, t: float) -> None:
        pose = params.lookup(self.buffer, self.p.map_frame, self.p.base_frame)
        with self.lock:
            if pose is not None:
                self.runtime.set_pose((pose.x, pose.y))
            # move_base's answers first: a goal reached or given up on is planned past in this
            # tick, as the embedded simulator's robot drives on within its step (not a tick later).
            self._outcomes()
            self.runtime.plan(t)
            self._drive()
            self._publish(t)
            packet = self.runtime.outgoing(t)
            kinds, ms = self.timing_outbox.take()
        if packet is not None:
            self.pub_packets.publish(convert.packet_msg(packet))
        if kinds:
            self.pub_times.publish(PlanningTimes(agent=self.p.name, kinds=kinds, ms=ms))

    def _publish(self, t: float) -> None:
        view = self.runtime.view
        position = self.runtime.position
        if view is None or position is None:
            return
        frame = self.p.map_frame
        plan = view.plan
        rule = return_rule(plan.mode, view.memory)
        self.pub_plan.publish(convert.robot_plan_msg(self.p.name, plan, position, frame, t, rule))
        self.pub_mode.publish(String(plan.mode))
        self.pub_path.publish(convert.path_msg([position, *plan.waypoints], frame, t))
        knowledge = view.knowledge
        if knowledge.version != self._map_version and t - self._map_sent >= self.p.map_period:
            self._map_version, self._map_sent = knowledge.version, t
            self.pub_map.publish(convert.grid_msg(knowledge.grid, frame, t))
        if len(knowledge.adversaries) != self._adversaries_sent:
            self._adversaries_sent = len(knowledge.adversaries)
            named = {self.runtime.ids.name(k): a for k, a in knowledge.adversaries.items()}
            self.pub_adversaries.publish(convert.adversary_array(named, frame, t))
        if t - self._markers_sent >= self.p.map_period:  # frontiers for the screen cost a pass over the map
            self._markers_sent = t
            self.pub_markers.publish(self._markers(t))

    def _markers(self, t: float) -> MarkerArray:
        return markers.robot_markers(self.p.name, self.runtime.view, self.p.map_frame, t)

    def report(self) -> None:
        """Planning times at shutdown."""
        for kind, samples in sorted(self.runtime.timings.items()):
            if samples:
                rospy.loginfo("%s: %s p50 %.1f ms over %d calls", self.p.name, kind, float(np.median(samples)),
                              len(samples))


def main() -> int:
    """Entry point of ``scripts/robot_node``."""
    rospy.init_node("robot_node")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        node = RobotNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("robot_node: %s", err)
        return 1
    except rospy.ROSInterruptException:
        return 0
    rospy.on_shutdown(node.report)
    rospy.spin()
    return 0
