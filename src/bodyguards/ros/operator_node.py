"""operator_node: the operator's side (the paper's tablet), ``alg:online`` for the operator.

Keeps the operator's map from delivered packets only (``eq:com``: the operator learns only
from robots), plans with the operator strategy (``eq:map-update``, ``eq:temporary-h-goal``,
``eq:operator-plan``) and publishes what the operator's screen shows: its map, the safe map,
the potential risk zones, the temporary goal, the safe path and markers. In simulation the
sim node walks the simulated operator along the safe path; on hardware the human follows it.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
import rospy
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from std_msgs.msg import String, Time
from visualization_msgs.msg import MarkerArray

from bodyguards.agent.following import RESEND_AFTER_S, StandingWatch
from bodyguards.agent.frames import Pose2D
from bodyguards.agent.runtime import AgentRuntime, RuntimeConfig
from bodyguards.graph.limits import PacketLimits, RejectCounter
from bodyguards.graph.planning_times import TimingOutbox
from bodyguards.msg import InfoPacket, PlanningTimes
from bodyguards.ros import convert, markers, params, shutdown
from bodyguards.ros.agent_tick import agent_tick
from bodyguards.ros.convert import caller
from bodyguards.ros.diagnostics import DiagnosticsReporter, take_packet
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.ros.params import PLANNING_TIMES_TOPIC
from bodyguards.strategy.operator import OperatorParams, safe_operator_map
from bodyguards.strategy.registry import METHODS


@dataclass(frozen=True)
class OperatorNodeParams:
    """The node's parameters (docs/ros.md: operator_node)."""

    map_frame: str
    world_frame: str
    initial_pose: list
    method: str
    tick: float
    startup_timeout: float
    runtime: RuntimeConfig
    limits: PacketLimits
    diagnostics_period: float
    tablet: str  # "[HOST:]PORT" of the tablet page; "" serves none
    resend_after: float  # [s] standing this long on a path that walks: the path goes out again


def read_params() -> OperatorNodeParams:
    """All of the node's parameters, checked."""
    return OperatorNodeParams(
        map_frame=params.get("map_frame", "operator/map", str),
        world_frame=params.get("world_frame", "world", str),
        initial_pose=params.initial_pose(params.get("initial_pose", [], list)),
        method=params.get("method", "bodyguards", str, choices=tuple(METHODS)),
        tick=params.get("tick", 0.5, float, minimum=0.01),
        startup_timeout=params.get("startup_timeout", 60.0, float, minimum=0.0),
        runtime=params.read_config(RuntimeConfig, ("packet_period", "contact_timeout"),
                                   {"packet_period": 0.01, "contact_timeout": 0.01}),
        limits=params.packet_limits(),
        diagnostics_period=params.diagnostics_period(),
        tablet=params.get("tablet", "", str),
        resend_after=params.get("resend_after", RESEND_AFTER_S, float, minimum=0.01),
    )


class OperatorNode:
    """The node: delivered packets and the operator's pose feed an :class:`AgentRuntime`."""

    def __init__(self, p: OperatorNodeParams):
        self.p = p
        self.link = params.MissionLink(p.initial_pose, p.world_frame, p.map_frame, p.startup_timeout)
        self.buffer = self.link.buffer
        local = self.link.mission
        strategy = METHODS[p.method]()
        self.runtime = AgentRuntime("operator", local, strategy, p.runtime, frame=p.map_frame)
        self.safety_params = getattr(strategy, "operator_params", OperatorParams())
        self.lock = threading.Lock()
        self._version = -1
        # Before any subscriber: packet callbacks hand packets to the tablet.
        self.tablet = self._start_tablet(p.tablet, local.robots, p.runtime.contact_timeout)
        self._paused = False
        self.standing = StandingWatch(p.resend_after)
        latched = {"queue_size": 1, "latch": True}
        self.pub_map = rospy.Publisher("map", OccupancyGrid, **latched)
        self.pub_safe = rospy.Publisher("safe_map", OccupancyGrid, **latched)
        self.pub_zones = rospy.Publisher("potential_risk_zones", OccupancyGrid, **latched)
        self.pub_goal = rospy.Publisher("temporary_goal", PointStamped, **latched)
        self.pub_path = rospy.Publisher("safe_path", Path, **latched)
        self.pub_mode = rospy.Publisher("mode", String, **latched)
        self.pub_markers = rospy.Publisher("markers", MarkerArray, **latched)
        self.pub_packets = rospy.Publisher("packets_out", InfoPacket, queue_size=4)
        self.packet_topic = rospy.resolve_name("packets_in")
        rospy.Subscriber("pose", PoseStamped, self.on_pose, queue_size=1)
        self.rejects = RejectCounter()
        self.pub_times = rospy.Publisher(PLANNING_TIMES_TOPIC, PlanningTimes, queue_size=8)
        self.timing_outbox = TimingOutbox(self.runtime.timings)
        rospy.Subscriber("packets_in", InfoPacket, self.on_packet, queue_size=16)
        self.diagnostics = DiagnosticsReporter(self.rejects, "operator", p.diagnostics_period)
        self.pub_tick = rospy.Publisher("tick", Time, queue_size=4)  # sim_node's lockstep
        self.timer = shutdown.timer(p.tick, self.tick)
        rospy.loginfo("operator: %s strategy, map frame %s, goal (%.2f, %.2f) m in it", p.method, p.map_frame,
                      *local.goal)

    def _start_tablet(self, address: str, robots: int, contact_timeout: float):
        """The tablet page on ``address`` (docs/tablet.md), or None when ``~tablet`` is empty."""
        if not address:
            return None
        import os

        from bodyguards.agent.names import robot_name
        from bodyguards.tablet.access import KEY_ENV, parse_address
        from bodyguards.tablet.runtime_side import RuntimeTablet

        try:
            host, port = parse_address(address)
            tablet = RuntimeTablet(host, port, [robot_name(i) for i in range(robots)], self.safety_params,
                                   os.environ.get(KEY_ENV), event_gap=contact_timeout)
            url = tablet.start()
        except (ValueError, OSError) as err:
            raise params.ParamError(f"~tablet {address!r}: {err}") from None
        rospy.on_shutdown(tablet.close)
        rospy.loginfo("operator: tablet page at %s", url)
        return tablet

    def on_pose(self, msg: PoseStamped) -> None:
        """Where the operator is (the tablet's localisation, or the sim node)."""
        frame = msg.header.frame_id or self.p.map_frame
        pose = params.lookup(self.buffer, self.p.map_frame, frame) if frame != self.p.map_frame else Pose2D()
        position = convert.xy(msg.pose.position)
        if pose is None or not all(math.isfinite(v) for v in position):
            rospy.logwarn("%s: unusable pose from %s (frame %r); ignored", rospy.resolve_name("pose"), caller(msg),
                          frame)
            return
        with self.lock:
            self.runtime.set_pose(pose.apply(position))

    def on_packet(self, msg: InfoPacket) -> None:
        """A packet the relay delivered; a malformed one is logged, counted by reason and dropped."""
        take_packet(msg, self.packet_topic, self.p.limits, self.rejects, self._deliver)

    def _deliver(self, packet, now: float) -> None:
        with self.lock:
            self.runtime.receive(packet, now)
            if self.tablet is not None:
                self.tablet.heard(now, packet)

    def tick(self, event=None) -> None:
        """One turn: plan when due, publish, send (the operator's screen keeps running)."""
        agent_tick("operator", self._tick, self.pub_tick)

    def _tick(self, t: float) -> None:
        with self.lock:
            view = self.runtime.view
            if view is not None and view.knowledge.version != self._version:
                self._version = view.knowledge.version
                self._publish_maps(t)  # before the path that may lead into the new space
            new_plan = self.runtime.plan(t)
            held = self._hold_changed()
            if self.runtime.view is not None:
                # Sent on change, and again to an operator that stands on a path that walks.
                walking = bool(self.runtime.view.plan.waypoints) and not self._paused
                stuck = self.standing.due(t, self.runtime.position, walking)
                if held or stuck or (new_plan is not None and not self._paused):
                    self._publish_plan(t)
            if self.tablet is not None and self.runtime.view is not None:
                self.tablet.publish(t, self.runtime.view, self.runtime.contacts(t))
            if view is not None:
                self.pub_markers.publish(self._markers(t))
            packet = self.runtime.outgoing(t)
            kinds, ms = self.timing_outbox.take()
        if packet is not None:
            self.pub_packets.publish(convert.packet_msg(packet))
        if kinds:
            self.pub_times.publish(PlanningTimes(agent="operator", kinds=kinds, ms=ms))

    def _publish_maps(self, t: float) -> None:
        knowledge = self.runtime.view.knowledge
        frame = self.p.map_frame
        self.pub_map.publish(convert.grid_msg(knowledge.grid, frame, t))
        safe = safe_operator_map(knowledge.risk_view(), knowledge.adversary_list(), self.safety_params)
        self.pub_safe.publish(convert.grid_msg(safe.grid, frame, t))
        zones = np.where(safe.zones.astype(bool), np.int8(100), np.int8(0)).astype(np.int8)
        zones[safe.risk.astype(bool)] = 100
        self.pub_zones.publish(convert.grid_msg(knowledge.grid, frame, t, zones))

    def _hold_changed(self) -> bool:
        """Whether the tablet's pause changed since the last tick (then the path goes out again)."""
        paused = self.tablet is not None and self.tablet.paused
        changed, self._paused = paused != self._paused, paused
        return changed

    def _publish_plan(self, t: float) -> None:
        plan = self.runtime.view.plan
        frame = self.p.map_frame
        # Paused from the tablet: an empty safe path, so the operator stands where it is (it only
        # ever stops: the plan itself, and what robots are told of it, stay as planned).
        self.pub_path.publish(convert.path_msg(() if self._paused else plan.waypoints, frame, t))
        self.pub_mode.publish(String(plan.mode))
        if plan.target is not None:
            goal = PointStamped(point=convert.point_msg(plan.target))
            goal.header.frame_id = frame
            goal.header.stamp = convert.stamp_of(t)
            self.pub_goal.publish(goal)

    def _markers(self, t: float) -> MarkerArray:
        return markers.operator_markers(self.runtime.view, self.p.map_frame, t)


def main() -> int:
    """Entry point of ``scripts/operator_node``."""
    rospy.init_node("operator_node")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        OperatorNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("operator_node: %s", err)
        return 1
    except rospy.ROSInterruptException:
        return 0
    rospy.spin()
    return 0

