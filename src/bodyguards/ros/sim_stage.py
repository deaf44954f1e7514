"""sim_node on the Stage-style platform (``~platform: stage``): the robots are tracked, not moved.

stage_sim moves the robots and owns ``/clock``, each robot's mapper_node publishes its map and
its navigator_node serves its ``move_base``; sim_node only follows them: each robot's true pose
from ``robot_<i>/base_pose_ground_truth`` (where its detector looks from), each robot's SLAM map
from ``robot_<i>/map`` (coverage and the find time). The robots' map frames are stage_sim's
start poses, from the same function of the same mission (:func:`start_poses`); before the
mission starts, each robot's first ground-truth pose is checked against them.
"""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path
from typing import Dict, List, Sequence

import rospy
from nav_msgs.msg import OccupancyGrid, Odometry

from bodyguards.agent.frames import Pose2D
from bodyguards.graph.sim_world import SimWorld, start_mismatch
from bodyguards.platform.stage_setup import start_poses
from bodyguards.ros import convert, params
from bodyguards.ros.convert import caller


def robot_frames(mission_path: Path, robots: int) -> List[Pose2D]:
    """Each robot's map frame in the world frame: where stage_sim starts it.

    Raises:
        params.ParamError: naming ``~mission`` when stage_sim could not place the robots.
    """
    from bodyguards.world.errors import WorldError

    try:
        return [Pose2D(*pose) for pose in start_poses(mission_path, robots=robots)]
    except (WorldError, OSError, ValueError) as err:
        raise params.ParamError(f"~mission: {err}") from None


def warn_stage_faults(faults) -> None:
    """Says where the mission's noise acts when stage_sim moves and senses the robots."""
    if faults.range_noise > 0:
        rospy.logwarn("sim_node: range_noise acts on the kinematic platform only; on platform:=stage "
                      "stage_sim's ~range_noise is the laser's noise")
    if faults.pose_noise > 0:
        rospy.loginfo("sim_node: on platform:=stage, stage_sim's ~pose_noise drifts the robots' odometry")


class StageRobots:
    """The robots' side of sim_node on the Stage-style platform: subscriptions into a tracked world.

    Args:
        world: the tracked :class:`SimWorld` (``robot_frames`` given).
        names: the robots, ``robot_<i>`` in index order.
        lock: the node's lock around ``world``.
    """

    def __init__(self, world: SimWorld, names: Sequence[str], lock: threading.Lock):
        self.world = world
        self.names = list(names)
        self.lock = lock
        self.first: Dict[int, Pose2D] = {}
        self._subscribers = []
        for i, name in enumerate(self.names):
            self._subscribers.append(rospy.Subscriber(f"/{name}/base_pose_ground_truth", Odometry, self.on_truth,
                                                      callback_args=i, queue_size=4))
            self._subscribers.append(rospy.Subscriber(f"/{name}/map", OccupancyGrid, self.on_map,
                                                      callback_args=i, queue_size=1))

    def on_truth(self, msg: Odometry, i: int) -> None:
        """Robot ``i``'s true pose (stage_sim, world frame)."""
        p = msg.pose.pose
        pose = Pose2D(float(p.position.x), float(p.position.y), convert.quaternion_yaw(p.orientation))
        if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.yaw)):
            rospy.logwarn_throttle(5.0, "/%s/base_pose_ground_truth: non-finite pose from %s; ignored",
                                   self.names[i], caller(msg))
            return
        with self.lock:
            self.first.setdefault(i, pose)
            if self.world.sim.status is None:
                self.world.set_robot_pose(i, pose)

    def on_map(self, msg: OccupancyGrid, i: int) -> None:
        """Robot ``i``'s own map (mapper_node, in ``robot_<i>/map``): coverage and the find time."""
        name = self.names[i]
        try:
            if msg.header.frame_id and msg.header.frame_id != f"{name}/map":
                raise ValueError(f"frame {msg.header.frame_id!r}, expected {name}/map")
            grid = convert.grid_of(msg)
        except ValueError as err:
            rospy.logwarn("/%s/map: malformed map from %s: %s; ignored", name, caller(msg), err)
            return
        with self.lock:
            if self.world.sim.status is None:
                self.world.set_robot_map(i, grid, self.world.frame(name))

    def wait_for_starts(self, timeout: float) -> None:
        """Waits up to ``timeout`` [s wall] for every robot's first true pose; checks it is its start.

        Raises:
            params.ParamError: a robot not heard from, or not where this node expects it.
        """
        deadline = time.monotonic() + timeout
        while not rospy.is_shutdown():
            with self.lock:
                heard = dict(self.first)
            if len(heard) == len(self.names) and rospy.get_time() > 0:
                break
            if time.monotonic() > deadline:
                missing = ", ".join(f"/{n}/base_pose_ground_truth" for i, n in enumerate(self.names) if i not in heard)
                raise params.ParamError(f"~platform: stage: nothing on {missing} after {timeout:g} s "
                                        "(is stage_sim running with the same mission and robots?)")
            time.sleep(0.05)
        for i, name in enumerate(self.names):
            why = start_mismatch(self.world.frame(name), heard.get(i, self.world.frame(name)))
            if why is not None:
                raise params.ParamError(f"~platform: stage: stage_sim's {name} is {why}: give stage_sim and "
                                        "sim_node the same mission and robots")
