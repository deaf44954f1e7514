"""The simulated robots of a mission or a Stage world: ground truth, start poses, bodies, lasers.

What Stage would take from the world file is taken from it: each ``position`` model's
pose (in file order) and ``size`` (the collision footprint), its ranger's ``fov``,
``samples`` and ``range``, and ``interval_sim`` (the simulation step). A mission YAML adds
the grid resolution, the team size, the speed limits and the sensor range; explicit
arguments override both. Robots beyond the world's ``position`` models start near the
mission start (or the first one), on free ground, apart from each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

from bodyguards import core
from bodyguards.agent.names import robot_name
from bodyguards.platform.diff_drive import DiffDrive, DriveLimits
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.laser import LaserConfig
from bodyguards.world.errors import PathLike, WorldError
from bodyguards.world.map_server import load_map_yaml
from bodyguards.world.mission import load_mission
from bodyguards.world.stage import StageModel, StageWorld, load_stage_world

Pose = Tuple[float, float, float]

# Scout-mini: 612 mm x 580 mm (AgileX / Weston Robot specifications); config/scout_mini.yaml.
SCOUT_MINI = Footprint.rectangle(0.612, 0.580)
DEFAULT_INTERVAL = 0.1  # [s] Stage's default interval_sim (100 ms)
_SPACING = 0.8  # [m] between the centres of robots placed automatically


@dataclass(frozen=True)
class RobotSpec:
    """One simulated robot.

    Attributes:
        name: ``robot_<i>``: its namespace and frame prefix.
        start: start pose ``(x, y, yaw)`` in the world frame [m, m, rad].
        footprint: collision outline in its base frame.
        laser: its ranger.
        limits: velocity limits.
    """

    name: str
    start: Pose
    footprint: Footprint
    laser: LaserConfig
    limits: DriveLimits


@dataclass(frozen=True)
class StageSetup:
    """Everything the platform simulates.

    Attributes:
        source: the mission or world file.
        truth: the ground-truth grid (world frame).
        robots: the robots.
        interval: simulation step [s] (Stage's ``interval_sim``).
    """

    source: Path
    truth: core.GridMap
    robots: Tuple[RobotSpec, ...]
    interval: float


@dataclass(frozen=True)
class _WorldRobot:
    name: str
    pose: Pose
    size: Optional[Tuple[float, float]]
    ranger: Optional[Dict]


def load_setup(
    path: PathLike,
    robots: int = 0,
    resolution: Optional[float] = None,
    poses: Sequence[Sequence[float]] = (),
    footprint: Optional[Footprint] = None,
    limits: Optional[DriveLimits] = None,
    range_noise: float = 0.0,
    interval: Optional[float] = None,
) -> StageSetup:
    """The platform of a mission YAML or a Stage ``.world``.

    Args:
        path: a mission ``.yaml`` (its world a ``.world`` or a map_server map) or a ``.world``.
        robots: team size; 0: the mission's, else the world's number of ``position`` models.
        resolution: ground-truth cell size [m]; default the mission's, else the world's.
        poses: start poses ``[x, y, yaw]`` of the first robots, overriding the world's.
        footprint: every robot's footprint, overriding the world's ``size``.
        limits: velocity limits; default the mission's speeds, else 0.8 m/s and 1.5 rad/s.
        range_noise: laser noise standard deviation [m].
        interval: simulation step [s]; default the world's ``interval_sim``, else 0.1 s.

    Raises:
        WorldError: for a file that does not load.
        ValueError: for arguments out of range or a start pose in an obstacle.
    """
    path = Path(path)
    sensor_range = 8.0
    anchor: Optional[core.Point] = None
    world: Optional[StageWorld] = None
    if path.suffix.lower() in (".yaml", ".yml"):
        mission = load_mission(path)
        truth = mission.truth
        if mission.world_path.suffix.lower() == ".world":
            world = load_stage_world(mission.world_path, resolution or mission.truth.resolution)
            truth = world.grid
        elif resolution:
            truth = load_map_yaml(mission.world_path, resolution)
        robots = robots or mission.robots
        sensor_range = mission.sensor_range
        limits = limits or DriveLimits(mission.robot_speed, mission.turn_rate)
        anchor = mission.start
    elif path.suffix.lower() == ".world":
        world = load_stage_world(path, resolution)
        truth = world.grid
    else:
        raise WorldError("expected a mission .yaml or a Stage .world file", path)
    limits = limits or DriveLimits()
    listed = _world_robots(world) if world is not None else []
    robots = robots or len(listed) or 1
    if robots < 1:
        raise ValueError(f"robots: must be >= 1, got {robots}")
    step = interval if interval is not None else _interval(world)
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"interval: must be > 0 [s], got {step}")

    specs: List[RobotSpec] = []
    for i in range(robots):
        info = listed[i] if i < len(listed) else None
        body = footprint or (Footprint.rectangle(*info.size) if info and info.size else SCOUT_MINI)
        ranger = info.ranger if info else (listed[0].ranger if listed else None)
        laser = LaserConfig.from_ranger(ranger, sensor_range, range_noise)
        if i < len(poses):
            start = _pose(poses[i], f"poses[{i}]")
        elif info is not None:
            start = info.pose
        else:
            start = _free_pose(truth, body, anchor or (specs[0].start[:2] if specs else None), specs)
        name = robot_name(i)
        if DiffDrive(truth, body, limits, start).collides(start):
            raise ValueError(f"{name}: start pose ({start[0]:g}, {start[1]:g}) puts its footprint in an obstacle")
        specs.append(RobotSpec(name, start, body, laser, limits))
    return StageSetup(path, truth, tuple(specs), step)


def start_poses(path: PathLike, robots: int = 0, poses: Sequence[Sequence[float]] = ()) -> Tuple[Pose, ...]:
    """Where the platform's robots start ``(x, y, yaw)`` [m, m, rad, world frame].

    The starts of :func:`load_setup` with the same arguments: what stage_sim places its
    robots at (and each ``robot_<i>/map`` frame), for anyone else who must agree with it
    (sim_node with ``~platform: stage``).
    """
    return tuple(r.start for r in load_setup(path, robots=robots, poses=poses).robots)


def _pose(value: Sequence[float], name: str) -> Pose:
    try:
        x, y, yaw = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected [x, y, yaw] in m, m, rad, got {value!r}") from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise ValueError(f"{name}: not finite ({x}, {y}, {yaw})")
    return (x, y, yaw)


def _interval(world: Optional[StageWorld]) -> float:
    if world is None or "interval_sim" not in world.settings:
        return DEFAULT_INTERVAL
    value = world.settings["interval_sim"]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise WorldError(f"interval_sim: expected a positive number of milliseconds, got {value!r}", world.path)
    return float(value) / 1000.0


def _positions(models: Sequence[StageModel]) -> Iterator[StageModel]:
    for model in models:
        if model.is_a("position") and "pose" in model.props:
            yield model
        yield from _positions(model.children)


def _world_robots(world: StageWorld) -> List[_WorldRobot]:
    """The world's ``position`` models with their poses (as the loader found them), sizes and rangers."""
    unit = {"m": 1.0, "cm": 0.01, "mm": 0.001}.get(str(world.settings.get("unit_length", "m")), 1.0)
    out = []
    for model, pose in zip(_positions(world.models), world.start_poses):
        size = None
        prop = model.props.get("size")
        if prop is not None and isinstance(prop.value, tuple) and len(prop.value) >= 2:
            sx, sy = (float(v) * unit for v in prop.value[:2])
            size = (sx, sy) if sx > 0 and sy > 0 else None
        owner = model.name or model.type
        ranger = next((r for r in world.rangers if r.get("owner") == owner), None)
        out.append(_WorldRobot(owner, pose, size, ranger))
    return out


def _free_pose(truth: core.GridMap, body: Footprint, anchor: Optional[core.Point],
               placed: Sequence[RobotSpec]) -> Pose:
    """A start on free ground near ``anchor`` (else the map's first free cell), apart from ``placed``."""
    if anchor is None:
        free = truth.known_free()
        if not free.any():
            raise ValueError("robots: the world has no free cell to place a robot on")
        cy, cx = divmod(int(free.argmax()), truth.width)
        anchor = truth.center_of((cx, cy))
    probe = DiffDrive(truth, body, DriveLimits(), (anchor[0], anchor[1], 0.0))
    apart = max(_SPACING, 2.0 * body.circumscribed_radius)
    for ring in range(0, 40):
        n = max(1, 6 * ring)
        for k in range(n):
            a = 2.0 * math.pi * k / n
            pose = (anchor[0] + ring * _SPACING * math.cos(a), anchor[1] + ring * _SPACING * math.sin(a), 0.0)
            if not truth.contains(pose[:2]) or probe.collides(pose):
                continue
            if all(math.hypot(pose[0] - r.start[0], pose[1] - r.start[1]) >= apart for r in placed):
                return pose
    raise ValueError(f"robots: no free start within {40 * _SPACING:g} m of ({anchor[0]:g}, {anchor[1]:g})")
