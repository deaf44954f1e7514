"""stage_sim: a Stage-like simulator for N differential-drive robots with planar lasers.

From the outside it looks like ``stage_ros``: per robot ``robot_<i>/base_scan``
(``sensor_msgs/LaserScan`` from the core's ray casting on the ground truth),
``robot_<i>/odom`` and ``robot_<i>/base_pose_ground_truth`` (``nav_msgs/Odometry``), tf
``robot_<i>/odom -> robot_<i>/base_link`` (and a static ``base_link -> base_laser_link``),
``/clock`` at ``rate`` times real time; it drives each robot from ``robot_<i>/cmd_vel``
(``geometry_msgs/Twist``) with differential-drive kinematics within its limits, stopping
it when its footprint would enter an obstacle. It also places each robot's map frame in
the world frame at its start pose (the known initial poses map merging uses). docs/ros.md:
"Stage-style platform".

Faults: with ``~pose_noise`` each robot's odometry drifts from its true pose by the embedded
simulator's pose-error walk (:class:`bodyguards.sim.faults.FaultModel`: driven by the distance
driven, bounded by ``pose_noise``), so its SLAM map is built at the erroneous pose; a robot
named on ``/mission/failed_robots`` stops for good and its laser falls silent.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import rospy
import tf2_ros
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from bodyguards.graph import briefing
from bodyguards.msg import FailedRobots
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits, DriveState
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.laser import Laser
from bodyguards.platform.stage_setup import RobotSpec, StageSetup, load_setup
from bodyguards.record.stamps import TIME_OFFSET_S
from bodyguards.ros import convert, params
from bodyguards.ros.convert import caller
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.sim.faults import FaultModel
from bodyguards.world.faults import FaultSpec


@dataclass(frozen=True)
class StageParams:
    """The node's parameters (docs/ros.md: stage_sim)."""

    mission: str
    worlds_dir: str
    robots: int
    resolution: float
    poses: list
    footprint: Optional[Footprint]
    max_speed: float
    max_turn_rate: float
    max_accel: float
    max_turn_accel: float
    range_noise: float
    seed: int
    rate: float
    interval: float
    publish_clock: bool
    world_frame: str
    publish_map_frames: bool
    cmd_timeout: float
    pose_noise: float


def read_params() -> StageParams:
    """All of the node's parameters, checked."""
    footprint_value = rospy.get_param("~footprint", [])
    try:
        footprint = Footprint.from_value(footprint_value) if footprint_value else None
    except ValueError as err:
        raise params.ParamError(f"~{err}") from None
    poses = params.get("poses", [], list)
    for k, pose in enumerate(poses):
        if not isinstance(pose, (list, tuple)) or len(pose) != 3:
            raise params.ParamError(f"~poses[{k}]: expected [x, y, yaw] in m, m, rad, got {pose!r}")
    return StageParams(
        mission=params.get("mission", "tiny_corridor", str),
        worlds_dir=params.get("worlds_dir", str(Path(__file__).resolve().parents[3] / "worlds"), str),
        robots=params.get("robots", 0, int, minimum=0),
        resolution=params.get("resolution", 0.0, float, minimum=0.0),
        poses=poses,
        footprint=footprint,
        max_speed=params.get("max_speed", 0.0, float, minimum=0.0),
        max_turn_rate=params.get("max_turn_rate", 0.0, float, minimum=0.0),
        max_accel=params.get("max_accel", 0.0, float, minimum=0.0),
        max_turn_accel=params.get("max_turn_accel", 0.0, float, minimum=0.0),
        range_noise=params.get("range_noise", 0.0, float, minimum=0.0),
        seed=params.get("seed", 0, int),
        rate=params.get("rate", 1.0, float, minimum=1e-3),
        interval=params.get("interval", 0.0, float, minimum=0.0),
        publish_clock=params.get("publish_clock", True, bool),
        world_frame=params.get("world_frame", "world", str),
        publish_map_frames=params.get("publish_map_frames", True, bool),
        cmd_timeout=params.get("cmd_timeout", 0.5, float, minimum=0.0),
        pose_noise=params.get("pose_noise", -1.0, float),
    )


def build_setup(p: StageParams) -> StageSetup:
    """The simulated platform the parameters describe.

    Raises:
        params.ParamError: naming ``~mission`` (or the parameter at fault) when it does not load.
    """
    from bodyguards.world.errors import WorldError

    path = Path(p.mission).expanduser()
    if not path.is_file():
        try:
            path = briefing.resolve_mission(p.mission, Path(p.worlds_dir))
        except FileNotFoundError as err:
            raise params.ParamError(f"~mission: {err}") from None
    try:
        setup = load_setup(path, robots=p.robots, resolution=p.resolution or None, poses=p.poses,
                           footprint=p.footprint, range_noise=p.range_noise, interval=p.interval or None)
        if p.max_speed or p.max_turn_rate or p.max_accel or p.max_turn_accel:
            base = setup.robots[0].limits
            limits = DriveLimits(p.max_speed or base.max_speed, p.max_turn_rate or base.max_turn_rate,
                                 p.max_accel or math.inf, p.max_turn_accel or math.inf)
            setup = StageSetup(setup.source, setup.truth, tuple(
                RobotSpec(r.name, r.start, r.footprint, r.laser, limits) for r in setup.robots), setup.interval)
    except (WorldError, OSError) as err:
        raise params.ParamError(f"~mission: {err}") from None
    except ValueError as err:
        raise params.ParamError(str(err)) from None
    return setup


def mission_pose_noise(source: Path) -> float:
    """A mission YAML's ``faults: pose_noise`` [m] (0 for a Stage ``.world``)."""
    if source.suffix.lower() not in (".yaml", ".yml"):
        return 0.0
    from bodyguards.world.mission import load_mission

    return load_mission(source).faults.pose_noise


def _odometry(frame: str, child: str, pose, state: DriveState, stamp: rospy.Time) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame, child
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(pose[0]), float(pose[1])
    msg.pose.pose.orientation = convert.yaw_quaternion(float(pose[2]))
    msg.twist.twist.linear.x = state.v
    msg.twist.twist.angular.z = state.w
    return msg


class _Robot:
    """One simulated robot: its base, its laser, its last command and its publishers."""

    def __init__(self, spec: RobotSpec, truth, seed: int):
        self.spec = spec
        self.name = spec.name
        self.base = DiffDrive(truth, spec.footprint, spec.limits, spec.start)
        self.laser = Laser(spec.laser, seed)
        self.cmd = (0.0, 0.0)
        self.cmd_t = -math.inf
        self.stalls = 0
        self.pose_error = (0.0, 0.0)  # [m, world] of its odometry (pose noise)
        self.pub_scan = rospy.Publisher(f"{spec.name}/base_scan", LaserScan, queue_size=2)
        self.pub_odom = rospy.Publisher(f"{spec.name}/odom", Odometry, queue_size=2)
        self.pub_truth = rospy.Publisher(f"{spec.name}/base_pose_ground_truth", Odometry, queue_size=2)

    def odom_pose(self):
        """The pose in the robot's odom frame (its start pose is the origin), as its odometry has it."""
        sx, sy, syaw = self.spec.start
        s = self.base.state
        c, n = math.cos(syaw), math.sin(syaw)
        dx, dy = s.x + self.pose_error[0] - sx, s.y + self.pose_error[1] - sy
        return (c * dx + n * dy, -n * dx + c * dy, math.atan2(math.sin(s.yaw - syaw), math.cos(s.yaw - syaw)))


class StagePlatform:
    """The node: robots stepped in the main thread every ``interval`` of simulated time."""

    def __init__(self, setup: StageSetup, p: StageParams):
        self.setup = setup
        self.p = p
        self.t = TIME_OFFSET_S
        self.lock = threading.Lock()
        self.robots: List[_Robot] = [_Robot(spec, setup.truth, p.seed + i) for i, spec in enumerate(setup.robots)]
        pose_noise = p.pose_noise if p.pose_noise >= 0 else mission_pose_noise(setup.source)
        self.faults = FaultModel(FaultSpec(pose_noise=pose_noise), p.seed)
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=4) if p.publish_clock else None
        self.tf = tf2_ros.TransformBroadcaster()
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self.failed: set = set()  # robots that have failed: no motion, no scans
        rospy.Subscriber("/mission/failed_robots", FailedRobots, self.on_failed, queue_size=4)
        self.cmd_topics = [rospy.Subscriber(f"{robot.name}/cmd_vel", Twist, self.on_cmd_vel, callback_args=i,
                                            queue_size=4).resolved_name for i, robot in enumerate(self.robots)]
        self._publish_clock()
        self._publish_static()
        rospy.loginfo("stage_sim: %s, %d robots, grid %d x %d at %g m, step %g s, %.3g x real time%s",
                      setup.source.name, len(self.robots), setup.truth.width, setup.truth.height,
                      setup.truth.resolution, setup.interval, p.rate,
                      f", odometry drift within {pose_noise:g} m" if pose_noise > 0 else "")

    def stamp(self) -> rospy.Time:
        """The stamp of what is published now (simulated time, or wall time without a clock)."""
        return rospy.Time.from_sec(self.t) if self.p.publish_clock else rospy.Time.now()

    def _publish_clock(self) -> None:
        if self.pub_clock is not None:
            self.pub_clock.publish(Clock(clock=rospy.Time.from_sec(self.t)))

    def _publish_static(self) -> None:
        stamp = self.stamp()
        out = []
        for robot in self.robots:
            laser = (0.0, 0.0, 0.0)  # the rangers sit on the base's origin (the worlds' pose [0 0 0 0])
            out.append(convert.transform_msg(f"{robot.name}/base_link", f"{robot.name}/base_laser_link", laser, stamp))
            if self.p.publish_map_frames:
                out.append(convert.transform_msg(self.p.world_frame, f"{robot.name}/map", robot.spec.start, stamp))
        self.tf_static.sendTransform(out)

    def on_cmd_vel(self, msg: Twist, i: int) -> None:
        """A velocity command for robot ``i`` (forward ``linear.x`` [m/s], turn ``angular.z`` [rad/s])."""
        v, w = msg.linear.x, msg.angular.z
        if not (math.isfinite(v) and math.isfinite(w)):
            rospy.logwarn_throttle(5.0, "%s: non-finite command (%r, %r) from %s; ignored", self.cmd_topics[i], v, w,
                                   caller(msg))
            return
        with self.lock:
            self.robots[i].cmd = (float(v), float(w))
            self.robots[i].cmd_t = self.t

    def on_failed(self, msg: FailedRobots) -> None:
        """Robots that have failed (sim_node's fault injector): they stop and their lasers fall silent."""
        names = {robot.name for robot in self.robots}
        with self.lock:
            new = (set(msg.robots) & names) - self.failed
            self.failed |= new
        for name in sorted(new):
            rospy.logwarn("stage_sim: %s has failed: it stops and its laser falls silent", name)

    def step(self) -> None:
        """Advances every robot by one interval and publishes tf, odometry and scans, then the clock."""
        dt = self.setup.interval
        with self.lock:
            self.t += dt
            for i, robot in enumerate(self.robots):
                fresh = self.p.cmd_timeout <= 0 or self.t - robot.cmd_t <= self.p.cmd_timeout + 1e-9
                v, w = robot.cmd if fresh and robot.name not in self.failed else (0.0, 0.0)
                before = robot.base.state
                state = robot.base.step(v, w, dt)
                robot.pose_error = self.faults.pose_error(i, math.hypot(state.x - before.x, state.y - before.y))
                if state.stalled:
                    robot.stalls += 1
                    rospy.logwarn_throttle(5.0, "%s: stalled against an obstacle at (%.2f, %.2f)", robot.name,
                                           state.x, state.y)
        stamp = self.stamp()
        transforms = []
        for robot in self.robots:
            name, state = robot.name, robot.base.state
            odom = robot.odom_pose()
            transforms.append(convert.transform_msg(f"{name}/odom", f"{name}/base_link", odom, stamp))
            robot.pub_odom.publish(_odometry(f"{name}/odom", f"{name}/base_link", odom, state, stamp))
            robot.pub_truth.publish(_odometry(self.p.world_frame, f"{name}/base_link", state.pose, state, stamp))
        self.tf.sendTransform(transforms)
        for robot in self.robots:
            if robot.name not in self.failed:
                robot.pub_scan.publish(self._scan(robot, stamp))
        self._publish_clock()  # last: a node that ticks at the new time finds that time's poses and scans

    def _scan(self, robot: _Robot, stamp: rospy.Time) -> LaserScan:
        cfg = robot.laser.config
        msg = LaserScan()
        msg.header.stamp = stamp
        msg.header.frame_id = f"{robot.name}/base_laser_link"
        msg.angle_min, msg.angle_max, msg.angle_increment = cfg.angle_min, cfg.angle_max, cfg.angle_increment
        msg.time_increment = 0.0
        msg.scan_time = self.setup.interval
        msg.range_min, msg.range_max = cfg.range_min, cfg.range_max
        msg.ranges = robot.laser.scan(self.setup.truth, robot.base.state.pose).tolist()
        return msg

    def run(self) -> None:
        """Steps at ``rate`` times real time until shutdown (never catching up in a burst)."""
        period = self.setup.interval / self.p.rate
        next_wall = time.monotonic()
        while not rospy.is_shutdown():
            self.step()
            next_wall += period
            delay = next_wall - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_wall = time.monotonic()


def main() -> int:
    """Entry point of ``scripts/stage_sim``."""
    rospy.init_node("stage_sim")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        p = read_params()
        node = StagePlatform(build_setup(p), p)
    except params.ParamError as err:
        rospy.logfatal("stage_sim: %s", err)
        return 1
    node.run()
    return 0
