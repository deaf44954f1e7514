"""sim_node: the embedded simulator behind ROS interfaces.

On the kinematic platform (``~platform: kinematic``, the default) it publishes ``/clock``
(``rate`` times real time), each robot's own map (``robot_<i>/map``: its sensing only, as SLAM
would give), odometry and tf, and serves each robot's ``move_base`` action by moving it along
an A* path with its speed and turn-rate limits. On the Stage-style platform
(``~platform: stage``) stage_sim, mapper_node and navigator_node do all that, and this node
follows the robots' true poses and maps instead, stepping on stage_sim's clock
(:mod:`bodyguards.ros.sim_stage`). On both it publishes the adversaries each robot's detector
has found and the operator's pose, and walks the simulated operator along the operator node's
safe path. Ground truth (the map, the adversaries) stays inside this node and the comm relay.
At the mission's end it writes ``summary.json`` (``bodyguards run``'s fields) to ``~out`` and
publishes ``/mission/done``. With ``~agents`` it is the platform of those agents only (the
field test bed: :mod:`bodyguards.ros.sim_hosting`). Each step publishes its state, then the clock.

It is also the fault injector of the simulated world (the mission's ``faults:``, or ``~fail``,
``~pose_noise`` and ``~range_noise`` in their place; the comm relay applies ``packet_loss``):
a robot that fails stops where it is (on the kinematic platform here, on the Stage-style one
stage_sim stops it), its ``move_base`` goals are aborted, and ``/mission/failed_robots``
(latched) tells stage_sim and the comm relay, which carries nothing from or to it from then on.
Pose and range noise act on the kinematic platform's sensing (on the Stage-style one
stage_sim's ``~pose_noise`` drifts each robot's odometry instead).
"""

from __future__ import annotations

import json
import math
import threading
import time
from pathlib import Path
from typing import Dict, Optional

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from nav_msgs.msg import Path as PathMsg
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, String, Time

from bodyguards import core
from bodyguards.agent.frames import Pose2D
from bodyguards.agent.names import OPERATOR, robot_index
from bodyguards.graph import briefing
from bodyguards.graph.lockstep import AgentTicks, wait_until_up
from bodyguards.graph.sim_world import PlannedElsewhere, SimWorld
from bodyguards.msg import AdversaryArray, FailedRobots
from bodyguards.record.stamps import TIME_OFFSET_S
from bodyguards.ros import convert, params
from bodyguards.ros.convert import caller
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.ros.sim_hosting import hosting_of
from bodyguards.ros.sim_move_base import MoveBaseServers
from bodyguards.ros.sim_node_params import SimNodeParams, read_params
from bodyguards.ros.sim_reports import SummaryInputs
from bodyguards.ros.sim_stage import StageRobots, robot_frames, warn_stage_faults
from bodyguards.sim.config import SimConfig
from bodyguards.sim.metrics import format_summary, summary
from bodyguards.sim.runner import build_simulation


class SimNode:
    """The node: a :class:`SimWorld` stepped in the main thread, at ``rate`` times real time or on the clock."""

    def __init__(self, p: SimNodeParams):
        from bodyguards.world.errors import WorldError
        from bodyguards.world.mission import load_mission

        self.p = p
        self.stage = p.platform == "stage"
        try:
            path = briefing.resolve_mission(p.mission, Path(p.worlds_dir))
            mission = load_mission(path)
            config = SimConfig(dt=p.dt, time_limit=p.time_limit or mission.time_limit)
            faults = p.faults(mission.faults)
            sim = build_simulation(mission, PlannedElsewhere(p.method), seed=p.seed, robots=p.robots or None,
                                   comm_range=p.comm_range if p.comm_range > 0 else None, config=config,
                                   faults=faults)
        except (WorldError, OSError, ValueError) as err:
            raise params.ParamError(f"~mission: {err}") from None
        self.mission = mission
        self.world = SimWorld(sim, robot_frames(path, len(sim.robots)) if self.stage else None)
        self.names = [r.view.name for r in sim.robots]
        self.hosting = hosting_of(p, self.names)  # whose platform this is (the test bed: one agent)
        self.hosting.restart(self.world, p.resume)
        hosted = [n for n in self.names if self.hosting.hosts(n)]
        self.clock_offset = TIME_OFFSET_S  # ROS time of mission time 0 [s] (stage: when the mission starts)
        self.frames: Dict[str, Pose2D] = {p.world_frame: Pose2D()}
        for a in self.world.agents():
            name = a.view.name
            self.frames[f"{name}/map"] = self.world.frame(name)
            if not self.stage:
                self.frames[f"{name}/odom"] = self.world.frame(name)
        self.lock = threading.Lock()
        self._map_versions: Dict[str, int] = {}
        self._map_sent: Dict[str, float] = {}
        self._detected: Dict[str, int] = {}
        self.wall0 = time.monotonic()
        self.tf = tf2_ros.TransformBroadcaster()
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        latched = {"queue_size": 1, "latch": True}
        self.pub_status = rospy.Publisher("/mission/status", String, **latched)
        self.pub_done = rospy.Publisher("/mission/done", Bool, **latched)
        self.pub_detected = {n: rospy.Publisher(f"/{n}/detected_adversaries", AdversaryArray, **latched)
                             for n in hosted}
        self.pub_operator = rospy.Publisher("/operator/pose", PoseStamped, queue_size=2)
        self.pub_failed = rospy.Publisher("/mission/failed_robots", FailedRobots, **latched)
        if self.stage:
            warn_stage_faults(faults)
        self.pub_clock = self.pub_maps = self.pub_odom = None
        self.move_base: Optional[MoveBaseServers] = None
        self.tracker: Optional[StageRobots] = None
        if self.stage:  # stage_sim owns the clock, mapper_node the maps, navigator_node move_base
            self.tracker = StageRobots(self.world, self.names, self.lock)
            self.tracker.wait_for_starts(p.startup_timeout)
        else:
            self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=4)
            self.pub_maps = {n: rospy.Publisher(f"/{n}/map", OccupancyGrid, **latched) for n in hosted}
            self.pub_odom = {n: rospy.Publisher(f"/{n}/odom", Odometry, queue_size=2) for n in hosted}
            self.move_base = MoveBaseServers(self.names, self.to_world, hosted)
        rospy.Subscriber("/operator/safe_path", PathMsg, self.on_operator_path, queue_size=2)
        rospy.Subscriber("/operator/map", OccupancyGrid, self.on_operator_map, queue_size=1)
        self.reports = SummaryInputs(self.world, self.lock, lambda stamp: stamp - self.clock_offset, self.names)
        self.ticks = AgentTicks(p.lockstep)
        if self.stage:
            self.clock_offset = rospy.get_time()  # the robots are at their starts: the mission starts now
        else:
            self.tick_subs = {n: rospy.Subscriber(f"/{n}/tick", Time, self.on_tick, callback_args=n, queue_size=4)
                              for n in [*self.names, OPERATOR] if self.hosting.hosts(n)}
        # The briefing last: the robot and operator nodes start planning (and driving) on it.
        rospy.set_param(params.BRIEFING_NS, briefing.to_dict(sim.params))
        self._publish_clock()
        self._publish_static()
        self._publish_failed({})
        pace = "on stage_sim's clock" if self.stage else f"{p.rate:.3g} x real time"
        rospy.loginfo("sim_node: mission %s, %d robots, seed %d, %s, %s platform, %s", mission.name,
                      len(self.names), p.seed, p.method, p.platform, pace)

    # ---- time and frames ------------------------------------------------------------------
    @property
    def ros_t(self) -> float:
        """ROS time of now [s]."""
        return self.world.sim.t + self.clock_offset

    def _publish_clock(self) -> None:
        if self.pub_clock is not None:
            self.pub_clock.publish(Clock(clock=rospy.Time.from_sec(self.ros_t)))

    def _publish_static(self) -> None:
        stamp = rospy.Time.from_sec(self.ros_t)
        out = []
        for agent in self.world.agents():
            name = agent.view.name
            if (self.stage and name != OPERATOR) or not self.hosting.hosts(name):
                continue  # stage_sim places robot_i/map, the mapper robot_i/odom in it
            frame = self.world.frame(name)
            out.append(convert.transform_msg(self.p.world_frame, f"{name}/map", (frame.x, frame.y, frame.yaw), stamp))
            if name != "operator":  # perfect localisation
                out.append(convert.transform_msg(f"{name}/map", f"{name}/odom", (0.0, 0.0, 0.0), stamp))
        self.tf_static.sendTransform(out)

    def to_world(self, frame: str, point: core.Point) -> Optional[core.Point]:
        """A point [m] of one of the simulated frames in the world frame (None: unknown frame)."""
        pose = self.frames.get(frame or self.p.world_frame)
        return None if pose is None else pose.apply(point)

    # ---- callbacks ----------------------------------------------------------------------------
    def on_operator_path(self, msg: PathMsg) -> None:
        """The operator node's safe path: the simulated operator walks it."""
        frame = msg.header.frame_id or "operator/map"
        points = [self.to_world(frame, p) for p in convert.path_points(msg)]
        if any(p is None or not all(math.isfinite(v) for v in p) for p in points):
            rospy.logwarn("/operator/safe_path: malformed path from %s (frame %r); ignored", caller(msg), frame)
            return
        with self.lock:
            self.world.set_operator_path(points)

    def on_operator_map(self, msg: OccupancyGrid) -> None:
        """The operator's own map: what the safety monitor checks the operator against."""
        frame = msg.header.frame_id or "operator/map"
        try:
            grid = convert.grid_of(msg)
        except ValueError as err:
            rospy.logwarn("/operator/map: malformed map from %s: %s; ignored", caller(msg), err)
            return
        pose = self.frames.get(frame)
        if pose is None:
            rospy.logwarn("/operator/map: unknown frame %r from %s; ignored", frame, caller(msg))
            return
        with self.lock:
            self.world.set_operator_map(grid, pose)

    def on_tick(self, msg: Time, name: str) -> None:
        """An agent node finished its tick at ``msg.data`` (sim_node's lockstep)."""
        self.ticks.heard(name, msg.data.to_sec(), time.monotonic())

    def _wait_for_agents(self) -> None:
        """Holds the clock while an agent that is still reporting lags more than ``~lockstep_lead``."""
        while not rospy.is_shutdown() and self.ticks.waiting(self.ros_t, time.monotonic()):
            time.sleep(0.001)

    # ---- the loop -----------------------------------------------------------------------
    def step(self, dt: Optional[float] = None) -> None:
        """One step (``dt`` [s], default ``~dt``); state before clock, so a tick at t plans from the pose at t."""
        with self.lock:
            finished = self.move_base.apply_requests(self.world) if self.move_base else []
            report = self.world.sim.safety.report
            before = (report.risk_entries, report.unknown_entries)
            failed_before = self.world.failed()
            ended = self.world.step(dt)
            failed = self.world.failed()
            if self.move_base:
                finished += self.move_base.ended(ended)
            after = (report.risk_entries, report.unknown_entries)
            where = self.world.sim.operator.view.position
        if after != before:
            kind = "a true risk region" if after[0] != before[0] else "space its own map does not know as free"
            rospy.logwarn("sim_node: safety violation at %.1f s: the operator entered %s at (%.2f, %.2f)",
                          self.world.sim.t, kind, *where)
        if self.move_base:
            self.move_base.answer(finished)
        if failed.keys() != failed_before.keys():
            for name in sorted(failed.keys() - failed_before.keys()):
                rospy.logwarn("sim_node: %s has failed at %.1f s: it stops and falls silent", name, failed[name])
            self._publish_failed(failed)
        self._publish_state()
        self._publish_clock()
        self.hosting.report(self.world.sim.t, {a.view.name: a.view.position for a in self.world.agents()})

    def _publish_failed(self, failed: Dict[str, float]) -> None:
        """``/mission/failed_robots``: every robot that has failed so far, and when."""
        msg = FailedRobots(robots=list(failed), times=list(failed.values()))
        msg.header.stamp = rospy.Time.from_sec(self.ros_t)
        msg.header.frame_id = self.p.world_frame
        self.pub_failed.publish(msg)

    def _publish_state(self) -> None:
        stamp = rospy.Time.from_sec(self.ros_t)
        sim = self.world.sim
        transforms = []
        for i, robot in enumerate(sim.robots):
            name = robot.view.name
            if not self.hosting.hosts(name):
                continue
            if self.stage:
                self._publish_detected(name, robot)
                continue
            local = self.world.frame(name).inverse()
            x, y = local.apply(robot.view.position)
            base = (x, y, robot.heading)
            transforms.append(convert.transform_msg(f"{name}/odom", f"{name}/base_link", base, stamp))
            odom = Odometry()
            odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, f"{name}/odom", f"{name}/base_link"
            odom.pose.pose.position = convert.point_msg((x, y))
            odom.pose.pose.orientation = convert.yaw_quaternion(robot.heading)
            self.pub_odom[name].publish(odom)
            self.move_base.feedback(i, odom)
            self._publish_map(name, robot)
        if not self.hosting.hosts(OPERATOR):
            return self.tf.sendTransform(transforms)
        x, y = self.world.frame(OPERATOR).inverse().apply(sim.operator.view.position)
        transforms.append(convert.transform_msg("operator/map", "operator/base_link", (x, y, 0.0), stamp))
        self.tf.sendTransform(transforms)
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "operator/map"
        pose.pose.position = convert.point_msg((x, y))
        pose.pose.orientation.w = 1.0
        self.pub_operator.publish(pose)

    def _publish_map(self, name: str, robot) -> None:
        knowledge = robot.view.knowledge
        t = self.ros_t
        if knowledge.version != self._map_versions.get(name) and t - self._map_sent.get(name, -math.inf) >= \
                self.p.map_period:
            self._map_versions[name], self._map_sent[name] = knowledge.version, t
            self.pub_maps[name].publish(convert.grid_msg(self.world.own_map(name), f"{name}/map", t))
        self._publish_detected(name, robot)

    def _publish_detected(self, name: str, robot) -> None:
        """What the robot's detector has found, in its map frame (when that changed)."""
        knowledge = robot.view.knowledge
        if len(knowledge.detected) != self._detected.get(name):
            self._detected[name] = len(knowledge.detected)
            index = robot_index(name)
            local = self.world.frame(name).inverse()
            found = {f"adv_{k}": core.Adversary(local.apply(a.position), a.risk_range)
                     for k, a in self.world.detected(index).items()}
            self.pub_detected[name].publish(convert.adversary_array(found, f"{name}/map", self.ros_t))

    def run(self) -> str:
        """Steps until the mission ends; returns its status."""
        self.pub_status.publish(String("running"))
        self.pub_done.publish(Bool(False))
        status = self.world.start()
        if self.stage:
            return self._run_on_clock(status)
        if status is None and (late := wait_until_up(self.tick_subs, self.p.lockstep)):  # up late, they miss the start
            rospy.logwarn("sim_node: starting without %s: not up within ~lockstep_start", ", ".join(late))
        next_wall = self.hosting.schedule_start() + self.world.sim.t / self.p.rate  # one schedule on the bed
        time.sleep(max(0.0, next_wall - time.monotonic()))
        period = self.p.dt / self.p.rate
        while status is None and not rospy.is_shutdown():
            self._wait_for_agents()
            self.step()
            status = self.world.sim.status or self.hosting.poll_end()
            next_wall += period
            delay = next_wall - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif not self.hosting.on_schedule:
                next_wall = time.monotonic()  # behind: do not try to catch up in a burst
        return status or "interrupted"

    def _run_on_clock(self, status: Optional[str]) -> str:
        """Steps every ``~dt`` of the clock (stage_sim's), by the time that has really passed."""
        while status is None and not rospy.is_shutdown():
            try:
                rospy.sleep(max(0.0, self.ros_t + self.p.dt - rospy.get_time()))
            except rospy.ROSInterruptException:
                break
            self.step(max(0.0, rospy.get_time() - self.ros_t))
            status = self.world.sim.status
        return status or "interrupted"

    def finish(self, status: str) -> dict:
        """Writes ``summary.json`` (if ``~out``) and announces the end."""
        with self.lock:
            result = summary(self.world.sim, time.monotonic() - self.wall0)
        result["status"] = status
        self.hosting.announce_end(self.world.sim.t, status)
        if self.p.out:
            out = Path(self.p.out)
            out.mkdir(parents=True, exist_ok=True)
            (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
        rospy.loginfo("sim_node: mission %s\n%s", status, format_summary(result))
        self.pub_status.publish(String(status))
        self.pub_done.publish(Bool(True))
        return result

    def idle(self) -> None:
        """After the end: keep the clock going (kinematic robots stand still) until shutdown."""
        period = self.p.dt / self.p.rate
        while self.stage and not rospy.is_shutdown():  # stage_sim's clock goes on by itself
            try:
                rospy.sleep(self.p.dt)
            except rospy.ROSInterruptException:
                return
            with self.lock:
                self.world.sim.pass_time(rospy.get_time() - self.clock_offset)
            self._publish_state()
        while not rospy.is_shutdown():
            with self.lock:
                self.world.sim.pass_time(self.world.sim.t + self.p.dt)
            self._publish_state()
            self._publish_clock()
            time.sleep(period)


def main() -> int:
    """Entry point of ``scripts/sim_node``."""
    rospy.init_node("sim_node")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        node = SimNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("sim_node: %s", err)
        return 1
    status = node.run()
    node.finish(status)
    if node.p.exit_on_done:
        time.sleep(0.5)  # let the latched end messages out
        rospy.signal_shutdown(f"mission {status}")
        return 0
    node.idle()
    return 0
