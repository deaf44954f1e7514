"""mapper_node: occupancy-grid mapping from a laser and the odometry pose, in place of gmapping.

Subscribes ``base_scan`` (``sensor_msgs/LaserScan``); looks up the scan's frame in the
map frame at the scan's stamp through tf (``map -> odom`` from this node, ``odom ->
base_link`` from the base, ``base_link -> laser`` from the robot description); integrates
the scan with :class:`bodyguards.platform.log_odds_mapper.LogOddsMapper`; publishes
``map`` (latched) and ``map_metadata`` (latched) at most every ``map_update_interval``
when the map changed, and serves ``dynamic_map``, as gmapping does. Odometry is taken as
exact (no scan matching), so ``map -> odom`` is the identity, published once on
``/tf_static``. With ``~lattice_frame`` (simulation: ``world``) the cells lie on that frame's
lattice, the ground truth's, so the map's walls are the truth's cells rather than straddling
two of them. docs/ros.md: "Stage-style platform".
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

import rospy
import tf2_ros
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap, GetMapResponse
from sensor_msgs.msg import LaserScan

from bodyguards.platform.log_odds_mapper import LogOddsMapper, MapperConfig
from bodyguards.ros import convert, params, shutdown
from bodyguards.ros.convert import caller
from bodyguards.ros.mending import mend_subscriptions
from bodyguards.ros.platform_util import lookup_pose

LATTICE_TIMEOUT_S = 10.0  # [s wall] waiting for ~lattice_frame on tf


@dataclass(frozen=True)
class MapperParams:
    """The node's parameters (docs/ros.md: mapper_node)."""

    map_frame: str
    odom_frame: str
    publish_map_to_odom: bool
    map_update_interval: float
    tf_timeout: float
    lattice_frame: str
    config: MapperConfig


def read_params() -> MapperParams:
    """All of the node's parameters, checked."""
    namespace = rospy.get_namespace().strip("/")
    prefix = f"{namespace}/" if namespace else ""
    max_range = params.get("max_usable_range", 0.0, float, minimum=0.0)
    try:
        xmin, ymin, xmax, ymax = MapperConfig.extent
        extent = (params.get("xmin", xmin, float), params.get("ymin", ymin, float),
                  params.get("xmax", xmax, float), params.get("ymax", ymax, float))
        config = params.read_config(MapperConfig, ("resolution", "p_hit", "p_miss", "p_min", "p_max", "occupied_above",
                                                   "free_below", "trinary", "grow_margin"),
                                    {"resolution": 1e-6, "grow_margin": 0.0},
                                    max_usable_range=max_range if max_range > 0 else math.inf, extent=extent)
    except params.ParamError:
        raise
    except ValueError as err:  # a config's own check, naming the parameter
        raise params.ParamError(f"~{err}") from None
    return MapperParams(
        map_frame=params.get("map_frame", f"{prefix}map", str),
        odom_frame=params.get("odom_frame", f"{prefix}odom", str),
        publish_map_to_odom=params.get("publish_map_to_odom", True, bool),
        map_update_interval=params.get("map_update_interval", 1.0, float, minimum=0.0),
        tf_timeout=params.get("tf_timeout", 0.2, float, minimum=0.0),
        lattice_frame=params.get("lattice_frame", "", str),
        config=config,
    )


class MapperNode:
    """The node: scans feed a :class:`LogOddsMapper`; a timer publishes the map."""

    def __init__(self, p: MapperParams):
        self.p = p
        self.lock = threading.Lock()
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.listener = tf2_ros.TransformListener(self.buffer)
        config = p.config
        if p.lattice_frame:
            config = replace(config, lattice_origin=self._lattice_origin(p.lattice_frame, LATTICE_TIMEOUT_S))
        self.mapper = LogOddsMapper(config)
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        if p.publish_map_to_odom:
            identity = convert.transform_msg(p.map_frame, p.odom_frame, (0.0, 0.0, 0.0), rospy.Time.now())
            self.tf_static.sendTransform(identity)
        self.stamp = rospy.Time(0)
        self.published_version = -1
        self.malformed = 0
        latched = {"queue_size": 1, "latch": True}
        self.pub_map = rospy.Publisher("map", OccupancyGrid, **latched)
        self.pub_meta = rospy.Publisher("map_metadata", MapMetaData, **latched)
        self.service = rospy.Service("dynamic_map", GetMap, self.on_get_map)
        self.sub = rospy.Subscriber("base_scan", LaserScan, self.on_scan, queue_size=1)
        period = p.map_update_interval if p.map_update_interval > 0 else 0.05
        self.timer = shutdown.timer(period, lambda _event: self.publish())
        rospy.loginfo("mapper_node: %s in %s at %g m/cell (origin %.3f, %.3f), map every %g s",
                      self.sub.resolved_name, p.map_frame, p.config.resolution, *self.mapper.origin,
                      p.map_update_interval)

    def _lattice_origin(self, frame: str, timeout: float) -> tuple:
        """Where ``frame``'s origin (a corner of its cells) lies in the map frame.

        Raises:
            params.ParamError: naming ``~lattice_frame`` when tf does not relate it in time, or
                it is turned against the map frame by other than a multiple of 90 degrees.
        """
        deadline = time.monotonic() + timeout
        while True:
            pose, why = lookup_pose(self.buffer, self.p.map_frame, frame, rospy.Time(0), 0.0)
            if pose is not None or rospy.is_shutdown() or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        if pose is None:
            raise params.ParamError(f"~lattice_frame: no transform from {frame!r} to {self.p.map_frame!r} after "
                                    f"{timeout:g} s ({why})")
        quarter = math.pi / 2
        if abs(pose[2] - quarter * round(pose[2] / quarter)) > 1e-6:
            raise params.ParamError(f"~lattice_frame: {frame!r} is turned {math.degrees(pose[2]):.1f} degrees "
                                    f"against {self.p.map_frame!r}: its cells cannot line up with the map's")
        return (pose[0], pose[1])

    def _bad(self, msg: LaserScan, why: str) -> None:
        self.malformed += 1
        rospy.logwarn_throttle(5.0, "%s: malformed scan from %s: %s; ignored (%d so far)", self.sub.resolved_name,
                               caller(msg), why, self.malformed)

    def on_scan(self, msg: LaserScan) -> None:
        """One scan: find where it was taken, integrate it."""
        frame = msg.header.frame_id
        if not frame:
            self._bad(msg, "empty header.frame_id")
            return
        geometry = (msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)
        if not all(math.isfinite(v) for v in geometry) or msg.range_max <= 0 or not msg.ranges:
            self._bad(msg, f"angle_min {msg.angle_min}, angle_increment {msg.angle_increment}, range "
                           f"[{msg.range_min}, {msg.range_max}], {len(msg.ranges)} ranges")
            return
        pose, why = lookup_pose(self.buffer, self.p.map_frame, frame, msg.header.stamp, self.p.tf_timeout)
        if pose is None:
            rospy.logwarn_throttle(5.0, "%s: no pose for the scan from %s at %.3f s: %s; skipped",
                                   self.sub.resolved_name, caller(msg), msg.header.stamp.to_sec(), why)
            return
        try:
            with self.lock:
                self.mapper.integrate(pose, msg.ranges, msg.angle_min, msg.angle_increment, msg.range_min,
                                      msg.range_max)
                self.stamp = msg.header.stamp
        except (ValueError, TypeError) as err:
            self._bad(msg, str(err))
            return
        if self.p.map_update_interval <= 0:
            self.publish()

    def _map_msg(self) -> OccupancyGrid:
        grid = self.mapper.grid()
        msg = convert.grid_msg(grid, self.p.map_frame, self.stamp.to_sec())
        msg.header.stamp = msg.info.map_load_time = self.stamp
        return msg

    def publish(self) -> None:
        """Publishes ``map`` and ``map_metadata`` if the map changed since last time."""
        with self.lock:
            if self.mapper.version == self.published_version:
                return
            self.published_version = self.mapper.version
            msg = self._map_msg()
        self.pub_map.publish(msg)
        self.pub_meta.publish(msg.info)

    def on_get_map(self, _request) -> GetMapResponse:
        """``dynamic_map``: the current map."""
        with self.lock:
            return GetMapResponse(map=self._map_msg())


def main() -> int:
    """Entry point of ``scripts/mapper_node``."""
    rospy.init_node("mapper")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        MapperNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("mapper_node: %s", err)
        return 1
    rospy.spin()
    return 0
