"""navigator_node: a move_base-compatible navigator over the grid planner nodelet.

Serves ``move_base`` (``move_base_msgs/MoveBaseAction``) and takes ``move_base_simple/goal``
(``geometry_msgs/PoseStamped``) like move_base. The map (``map``, e.g. the mapper's) is
inflated by the robot's footprint here (:func:`bodyguards.platform.footprint.inflate`) and
published on ``~inflated_map``; a grid planner (``grid_planner_node`` or
``bodyguards/GridPlannerNodelet``) subscribed to that plans on it through its ``plan_path``
service (``~plan_service``). The path is followed with a pure-pursuit controller within the
speed and turn-rate limits, publishing ``cmd_vel``; the robot's pose comes from tf. Goals are
replanned as the map grows; a stuck robot backs up and plans again (``max_recoveries``
times per goal); a goal ends succeeded, preempted (cancel or a newer goal), or aborted with
the reason as the result text: no path for ``planner_patience``, the robot stuck, an
unknown goal frame or no pose. docs/ros.md: "Stage-style platform".
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseGoal, MoveBaseResult
from nav_msgs.msg import OccupancyGrid
from nav_msgs.msg import Path as PathMsg

from bodyguards import core
from bodyguards.platform.diff_drive import DriveLimits
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.motion_guard import MotionGuard
from bodyguards.platform.navigation import ABORTED, SUCCEEDED, GoalRun, NavigationConfig
from bodyguards.platform.planning import InflatedPlanner
from bodyguards.platform.pure_pursuit import PursuitConfig
from bodyguards.platform.stage_setup import SCOUT_MINI
from bodyguards.ros import convert, params
from bodyguards.ros.convert import caller
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.ros.platform_util import compose, lookup_pose
from bodyguards.ros.shutdown import shutting_down, start_move_base_server
from bodyguards.srv import PlanPath, PlanPathRequest

Point = Tuple[float, float]


@dataclass(frozen=True)
class NavigatorParams:
    """The node's parameters (docs/ros.md: navigator_node)."""

    global_frame: str
    base_frame: str
    footprint: Footprint
    inflation_radius: float
    goal_snap: float
    clearance: float
    allow_unknown: bool
    simplify: bool
    plan_service: str
    controller_frequency: float
    tf_timeout: float
    guard_horizon: float
    guard_padding: float
    navigation: NavigationConfig


def read_params() -> NavigatorParams:
    """All of the node's parameters, checked."""
    namespace = rospy.get_namespace().strip("/")
    prefix = f"{namespace}/" if namespace else ""
    try:
        footprint_value = rospy.get_param("~footprint", [])
        footprint = Footprint.from_value(footprint_value) if footprint_value else SCOUT_MINI
        pursuit = params.read_config(PursuitConfig, ("lookahead", "max_speed", "max_turn_rate", "goal_tolerance",
                                                     "rotate_threshold", "stuck_time", "stuck_distance"))
        navigation = params.read_config(NavigationConfig, ("replan_period", "planner_patience", "recovery_distance",
                                                           "recovery_speed", "max_recoveries"), pursuit=pursuit)
    except params.ParamError:
        raise
    except ValueError as err:  # a config's own check, naming the parameter
        raise params.ParamError(f"~{err}") from None
    inflation = params.get("inflation_radius", -1.0, float)
    return NavigatorParams(
        global_frame=params.get("global_frame", f"{prefix}map", str),
        base_frame=params.get("base_frame", f"{prefix}base_link", str),
        footprint=footprint,
        inflation_radius=footprint.inscribed_radius if inflation < 0 else inflation,
        goal_snap=params.get("goal_snap", -1.0, float),
        clearance=params.get("clearance", -1.0, float),
        allow_unknown=params.get("allow_unknown", True, bool),
        simplify=params.get("simplify", True, bool),
        plan_service=params.get("plan_service", "~plan_path", str),
        controller_frequency=params.get("controller_frequency", 10.0, float, minimum=0.1),
        tf_timeout=params.get("tf_timeout", 2.0, float, minimum=0.0),
        guard_horizon=params.get("guard_horizon", 0.5, float, minimum=0.0),
        guard_padding=params.get("guard_padding", 0.02, float, minimum=0.0),
        navigation=navigation,
    )


def _fmt(p: Sequence[float]) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


class NavigatorNode:
    """The node: map callbacks keep the inflated map; the action server's thread drives each goal."""

    def __init__(self, p: NavigatorParams):
        self.p = p
        self.lock = threading.Lock()
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.traversal = core.Traversal.UNKNOWN_FREE if p.allow_unknown else core.Traversal.KNOWN_FREE
        self.mode = PlanPathRequest.UNKNOWN_FREE if p.allow_unknown else PlanPathRequest.KNOWN_ONLY
        self.service_name = rospy.resolve_name(p.plan_service)
        self.service = rospy.ServiceProxy(self.service_name, PlanPath, persistent=False)
        self.planner = InflatedPlanner(p.footprint, self.search, p.inflation_radius,
                                       p.goal_snap if p.goal_snap >= 0 else None, self.traversal,
                                       p.clearance if p.clearance >= 0 else None)
        pursuit = p.navigation.pursuit
        self.guard = MotionGuard(p.footprint, DriveLimits(pursuit.max_speed, pursuit.max_turn_rate),
                                 p.guard_horizon, p.guard_padding) if p.guard_horizon > 0 else None
        latched = {"queue_size": 1, "latch": True}
        self.pub_cmd = rospy.Publisher("cmd_vel", Twist, queue_size=2)
        self.pub_inflated = rospy.Publisher("~inflated_map", OccupancyGrid, **latched)
        self.pub_plan = rospy.Publisher("~plan", PathMsg, **latched)
        self.sub_map = rospy.Subscriber("map", OccupancyGrid, self.on_map, queue_size=1)
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction, execute_cb=self.execute,
                                                   auto_start=False)
        start_move_base_server(self.server)
        self.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.sub_simple = rospy.Subscriber("move_base_simple/goal", PoseStamped, self.on_simple_goal, queue_size=1)
        rospy.loginfo("navigator: %s in %s, footprint inflation %.2f m, planner %s", self.server.action_server.ns,
                      p.global_frame, p.inflation_radius, self.service_name)

    # ---- inputs --------------------------------------------------------------------------
    def on_map(self, msg: OccupancyGrid) -> None:
        """A new map: inflate it and hand it to the planner."""
        try:
            raw = convert.grid_of(msg)
        except ValueError as err:
            rospy.logwarn_throttle(5.0, "%s: malformed map from %s: %s; ignored", self.sub_map.resolved_name,
                                   caller(msg), err)
            return
        frame = msg.header.frame_id or self.p.global_frame
        if frame != self.p.global_frame:
            rospy.logwarn_throttle(5.0, "%s: map from %s in frame %r, expected %r; ignored",
                                   self.sub_map.resolved_name, caller(msg), frame, self.p.global_frame)
            return
        with self.lock:
            inflated = self.planner.set_map(raw)
            if self.guard is not None:
                self.guard.set_map(raw)
        out = convert.grid_msg(inflated, frame, msg.header.stamp.to_sec())
        out.header.stamp = msg.header.stamp
        if shutting_down():
            return  # a map that came in as the node shuts down: its topic may be closed already
        self.pub_inflated.publish(out)

    def on_simple_goal(self, msg: PoseStamped) -> None:
        """``move_base_simple/goal``: forwarded to the action server, as move_base does."""
        p = msg.pose.position
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            rospy.logwarn("%s: non-finite goal from %s; ignored", self.sub_simple.resolved_name, caller(msg))
            return
        self.client.send_goal(MoveBaseGoal(target_pose=msg))

    # ---- planning ------------------------------------------------------------------------
    def plan(self, start: Point, goal: Point) -> Tuple[Optional[Sequence[Point]], str]:
        """A path from ``start`` to ``goal`` [m, global frame], or ``(None, why)`` (GoalRun's planner)."""
        with self.lock:
            if self.planner.raw is None:
                return None, f"no map received yet on {self.sub_map.resolved_name}"
            return self.planner(start, goal)

    def search(self, start: Point, goal: Point) -> Tuple[Optional[Sequence[Point]], str]:
        """The grid planner's ``plan_path`` on the inflated map it was given."""
        request = PlanPathRequest(start=convert.point_msg(start), goal=convert.point_msg(goal), mode=self.mode,
                                  simplify=self.p.simplify, avoid_risk=False)
        try:
            response = self.service(request)
        except (rospy.ServiceException, rospy.ROSException) as err:
            return None, f"planner {self.service_name} unavailable: {err}"
        if not response.found:
            return None, response.message or "no path"
        points = list(convert.path_points(response.path))
        return (points, "") if points else (None, "the planner returned an empty path")

    def guarded(self, pose, v: float, w: float, reach: float) -> Tuple[float, float]:
        """The command, kept off the map's obstacles (GoalRun's guard)."""
        with self.lock:
            return self.guard.command(pose, v, w, reach)

    # ---- the action ----------------------------------------------------------------------
    def _goal_in_global(self, goal: MoveBaseGoal) -> Tuple[Optional[Point], str]:
        target = goal.target_pose
        p = target.pose.position
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            return None, f"goal position ({p.x}, {p.y}) is not finite"
        frame = target.header.frame_id or self.p.global_frame
        if frame == self.p.global_frame:
            return (p.x, p.y), ""
        pose, why = lookup_pose(self.buffer, self.p.global_frame, frame, rospy.Time(0), self.p.tf_timeout)
        if pose is None:
            return None, f"goal frame {frame!r}: no transform to {self.p.global_frame!r} ({why})"
        x, y, _ = compose(pose, (p.x, p.y, 0.0))
        return (x, y), ""

    def _stop(self) -> None:
        self.pub_cmd.publish(Twist())

    def _feedback(self, pose) -> None:
        fb = MoveBaseFeedback()
        fb.base_position.header.frame_id = self.p.global_frame
        fb.base_position.header.stamp = rospy.Time.now()
        fb.base_position.pose.position = convert.point_msg(pose[:2])
        fb.base_position.pose.orientation = convert.yaw_quaternion(pose[2])
        self.server.publish_feedback(fb)

    def execute(self, goal: MoveBaseGoal) -> None:
        """Drives one goal to its end (the action server's thread)."""
        target, why = self._goal_in_global(goal)
        if target is None:
            self._stop()
            self.server.set_aborted(MoveBaseResult(), why)
            return
        run = GoalRun(target, self.plan, self.p.navigation, self.guarded if self.guard is not None else None)
        rate = rospy.Rate(self.p.controller_frequency)
        no_pose_since: Optional[float] = None
        rospy.logdebug("navigator: goal %s in %s", _fmt(target), self.p.global_frame)
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                if not self.server.is_new_goal_available():
                    self._stop()  # a newer goal takes over without a stop
                self.server.set_preempted(MoveBaseResult(), "preempted")
                return
            now = rospy.get_time()
            pose, why = lookup_pose(self.buffer, self.p.global_frame, self.p.base_frame, rospy.Time(0), 0.0)
            if pose is None:
                no_pose_since = now if no_pose_since is None else no_pose_since
                if now - no_pose_since > self.p.tf_timeout:
                    self._stop()
                    reason = f"no pose of {self.p.base_frame} in {self.p.global_frame} for {self.p.tf_timeout:g} s"
                    self.server.set_aborted(MoveBaseResult(), f"{reason}: {why}")
                    return
                self._sleep(rate)
                continue
            no_pose_since = None
            step = run.update(now, pose)
            if step.replanned:
                self.pub_plan.publish(convert.path_msg(step.path, self.p.global_frame, now))
            if step.status == SUCCEEDED:
                self._stop()
                self.server.set_succeeded(MoveBaseResult(), step.reason or "reached")
                rospy.logdebug("navigator: reached %s", _fmt(target))
                return
            if step.status == ABORTED:
                self._stop()
                self.server.set_aborted(MoveBaseResult(), step.reason)
                rospy.logwarn("navigator: aborted: %s", step.reason)
                return
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = step.v, step.w
            self.pub_cmd.publish(cmd)
            self._feedback(pose)
            self._sleep(rate)
        self._stop()
        if self.server.is_active():
            self.server.set_aborted(MoveBaseResult(), "navigator shutting down")

    @staticmethod
    def _sleep(rate: rospy.Rate) -> None:
        try:
            rate.sleep()
        except rospy.ROSTimeMovedBackwardsException:
            pass
        except rospy.ROSInterruptException:
            pass


def main() -> int:
    """Entry point of ``scripts/navigator_node``."""
    rospy.init_node("move_base")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        NavigatorNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("navigator_node: %s", err)
        return 1
    rospy.spin()
    return 0
