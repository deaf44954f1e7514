"""Mission files: a world, where the operator starts and goes, the adversaries, the team.

Format (YAML, ``yaml.safe_load`` semantics; lengths in metres, times in seconds)::

    world: office.world          # Stage world, or a map_server map .yaml (relative to this file)
    resolution: 0.2              # grid used for planning [m]
    start: [x, y]                # operator and robots start here
    goal: [x, y]
    adversaries:                 # optional, default none
      - {position: [x, y], risk_range: 3.0}
    robots: 3
    # optional; the defaults of the speeds, ranges and period are MissionParams' own
    robot_speed: 1.0             # [m/s]
    turn_rate: 1.5               # [rad/s]
    operator_speed: 0.5          # [m/s]
    sensor_range: 6.0            # [m]
    detection_range: 6.0         # [m] adversaries in sight this close are detected
    comm_range: .inf             # [m] a number, or .inf / "inf" for unlimited
    replan_period: 1.0           # [s]
    time_limit: 1800.0           # [s] default 3600
    name: office                 # default: the file's stem
    faults:                      # default none (see bodyguards.world.faults)
      fail: [{robot: 1, time: 100}]
      packet_loss: 0.2
      pose_noise: 0.1
      range_noise: 0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Dict, Tuple

from bodyguards import core
from bodyguards.agent.strategy_api import MissionParams
from bodyguards.world import _yaml
from bodyguards.world.errors import GridSizeError, PathLike, WorldError
from bodyguards.world.faults import FAULT_KEYS, FaultSpec, RobotFailure
from bodyguards.world.map_server import load_map_yaml
from bodyguards.world.stage import load_stage_world
from bodyguards.world.stage_summary import grid_lines

__all__ = ["AdversarySpec", "Mission", "load_mission", "mission_summary"]

REQUIRED = ("world", "resolution", "start", "goal", "robots")
# The briefing's speeds and ranges default as MissionParams declares them.
_BRIEFING_DEFAULTS = {f.name: f.default for f in fields(MissionParams) if f.name not in ("goal", "robots")}
DEFAULTS: Dict[str, Any] = {
    "adversaries": [],
    **_BRIEFING_DEFAULTS,
    "time_limit": 3600.0,
    "name": None,
    "faults": None,
}
_POSITIVE = ("robot_speed", "turn_rate", "operator_speed", "sensor_range", "detection_range", "replan_period",
             "time_limit")
_STAGE_SUFFIXES = (".world",)
_MAP_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class AdversarySpec:
    """A static adversary: position [m] and risk range [m]."""

    position: core.Point
    risk_range: float

    def to_core(self) -> core.Adversary:
        """The same adversary as the grid core's type."""
        return core.Adversary(self.position, self.risk_range)


@dataclass(frozen=True)
class Mission:
    """A validated mission.

    Attributes:
        name: mission name.
        path: the mission file.
        world_path: the world file it names.
        truth: the full map at the mission resolution.
        start: operator and robot start [m].
        goal: operator goal [m].
        adversaries: the adversaries.
        robots: team size (>= 1).
        robot_speed: [m/s].
        turn_rate: [rad/s].
        operator_speed: [m/s].
        sensor_range: [m].
        detection_range: [m].
        comm_range: [m], ``inf`` for unlimited.
        replan_period: operator replanning period [s].
        time_limit: [s].
        start_poses: ``(x, y, yaw)`` of the world's robots (Stage worlds; else empty).
        faults: injected faults (none by default).
    """

    name: str
    path: Path
    world_path: Path
    truth: core.GridMap
    start: core.Point
    goal: core.Point
    adversaries: Tuple[AdversarySpec, ...]
    robots: int
    robot_speed: float
    turn_rate: float
    operator_speed: float
    sensor_range: float
    detection_range: float
    comm_range: float
    replan_period: float
    time_limit: float
    start_poses: Tuple[Tuple[float, float, float], ...]
    faults: FaultSpec = field(default_factory=FaultSpec)


class _Checker:
    """Type checks that raise WorldError naming the file, the key and its line."""

    def __init__(self, path: Path, lines: Dict[_yaml.KeyPath, int]) -> None:
        self.path = path
        self.lines = lines

    def fail(self, key: _yaml.KeyPath, message: str) -> WorldError:
        name = "".join(f"[{k}]" if isinstance(k, int) else (f".{k}" if i else str(k)) for i, k in enumerate(key))
        line = None
        for n in range(len(key), -1, -1):  # the key's own line, else its parents', else the document's
            line = self.lines.get(key[:n])
            if line is not None:
                break
        return WorldError(f"{name}: {message}", self.path, line)

    def number(self, key: _yaml.KeyPath, value: Any, positive: bool = True, allow_inf: bool = False) -> float:
        if allow_inf and isinstance(value, str) and value.strip().lower() in ("inf", "+inf", ".inf", "infinity"):
            return math.inf
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"expected a number, got {value!r}")
        try:
            number = float(value)
        except OverflowError:
            raise self.fail(key, f"expected a finite number, got {value!r}") from None
        if math.isnan(number) or (math.isinf(number) and not (allow_inf and number > 0)):
            raise self.fail(key, f"expected a finite number, got {value!r}")
        if positive and not number > 0:
            raise self.fail(key, f"must be > 0, got {value!r}")
        return number

    def point(self, key: _yaml.KeyPath, value: Any) -> core.Point:
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.fail(key, f"expected [x, y] in metres, got {value!r}")
        x = self.number((*key, 0), value[0], positive=False)
        y = self.number((*key, 1), value[1], positive=False)
        return (x, y)


def load_mission(path: PathLike) -> Mission:
    """Load and validate a mission file.

    Args:
        path: the mission YAML; ``world`` resolves against it. A ``.world`` world is
            read with :func:`~bodyguards.world.stage.load_stage_world`, a ``.yaml`` /
            ``.yml`` one with :func:`~bodyguards.world.map_server.load_map_yaml`, both at
            the mission ``resolution``.

    Returns:
        The mission.

    Raises:
        WorldError: naming the file, the key and its line for unknown or missing keys,
            wrong types, non-positive speeds, ranges or periods, ``robots < 1``, a
            missing world file, or a start, goal or adversary off the map or inside an
            obstacle (start and goal must also be known free); errors in the world file
            itself name that file.
    """
    path = Path(path)
    doc, lines = _yaml.load_mapping(path)
    check = _Checker(path, lines)
    for key in doc:
        if key not in REQUIRED and key not in DEFAULTS:
            raise check.fail((key,), f"unknown key (expected one of {', '.join((*REQUIRED, *DEFAULTS))})")
    for key in REQUIRED:
        if key not in doc:
            raise check.fail((key,), "missing")
    values = {**DEFAULTS, **doc}

    world = values["world"]
    if not isinstance(world, str) or not world.strip():
        raise check.fail(("world",), f"expected a file name, got {world!r}")
    world_path = Path(world).expanduser()
    world_path = world_path if world_path.is_absolute() else path.parent / world_path
    suffix = world_path.suffix.lower()
    if suffix not in _STAGE_SUFFIXES + _MAP_SUFFIXES:
        raise check.fail(("world",), f"expected a Stage .world or a map_server .yaml file, got '{world}'")
    if not world_path.is_file():
        raise check.fail(("world",), f"file '{world}' not found")
    resolution = check.number(("resolution",), values["resolution"])
    robots = values["robots"]
    if isinstance(robots, bool) or not isinstance(robots, int):
        raise check.fail(("robots",), f"expected a whole number, got {robots!r}")
    if robots < 1:
        raise check.fail(("robots",), f"must be >= 1, got {robots}")
    speeds = {key: check.number((key,), values[key]) for key in _POSITIVE}
    comm_range = check.number(("comm_range",), values["comm_range"], allow_inf=True)
    name = values["name"] if values["name"] is not None else path.stem
    if not isinstance(name, str) or not name:
        raise check.fail(("name",), f"expected a non-empty string, got {name!r}")
    start = check.point(("start",), values["start"])
    goal = check.point(("goal",), values["goal"])
    adversaries = _adversaries(check, values["adversaries"])
    faults = _faults(check, values["faults"], robots)

    try:
        if suffix in _STAGE_SUFFIXES:
            stage_world = load_stage_world(world_path, resolution)
            truth, start_poses = stage_world.grid, tuple(stage_world.start_poses)
        else:
            truth, start_poses = load_map_yaml(world_path, resolution), ()
    except GridSizeError as err:  # the mission asked for this resolution
        message = f"{resolution:g} m is too fine for {world_path.name}: {err.message}"
        raise check.fail(("resolution",), message) from None
    _check_free(check, truth, ("start",), start, known=True)
    _check_free(check, truth, ("goal",), goal, known=True)
    for k, adversary in enumerate(adversaries):
        _check_free(check, truth, ("adversaries", k, "position"), adversary.position, known=False)
    return Mission(
        name=name, path=path, world_path=world_path, truth=truth, start=start, goal=goal,
        adversaries=adversaries, robots=robots, comm_range=comm_range, start_poses=start_poses, faults=faults,
        **speeds,
    )


def _adversaries(check: _Checker, value: Any) -> Tuple[AdversarySpec, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise check.fail(("adversaries",), f"expected a list of {{position: [x, y], risk_range: r}}, got {value!r}")
    out = []
    for k, item in enumerate(value):
        key = ("adversaries", k)
        if not isinstance(item, dict):
            raise check.fail(key, f"expected {{position: [x, y], risk_range: r}}, got {item!r}")
        for field_name in item:
            if field_name not in ("position", "risk_range"):
                raise check.fail((*key, str(field_name)), "unknown key (expected position, risk_range)")
        for field_name in ("position", "risk_range"):
            if field_name not in item:
                raise check.fail(key, f"missing {field_name}")
        position = check.point((*key, "position"), item["position"])
        out.append(AdversarySpec(position, check.number((*key, "risk_range"), item["risk_range"])))
    return tuple(out)


def _faults(check: _Checker, value: Any, robots: int) -> FaultSpec:
    if value is None:
        return FaultSpec()
    if not isinstance(value, dict):
        raise check.fail(("faults",), f"expected a mapping of {', '.join(FAULT_KEYS)}, got {value!r}")
    for name in value:
        if name not in FAULT_KEYS:
            raise check.fail(("faults", str(name)), f"unknown key (expected {', '.join(FAULT_KEYS)})")
    fail = value.get("fail")
    fail = [] if fail is None else fail
    if not isinstance(fail, list):
        raise check.fail(("faults", "fail"), f"expected a list of {{robot: index, time: s}}, got {fail!r}")
    failures = []
    for k, item in enumerate(fail):
        key = ("faults", "fail", k)
        if not isinstance(item, dict) or set(item) != {"robot", "time"}:
            raise check.fail(key, f"expected {{robot: index, time: s}}, got {item!r}")
        robot = item["robot"]
        if isinstance(robot, bool) or not isinstance(robot, int) or not 0 <= robot < robots:
            raise check.fail((*key, "robot"), f"expected a robot index in 0..{robots - 1}, got {robot!r}")
        when = check.number((*key, "time"), item["time"], positive=False)
        if when < 0:
            raise check.fail((*key, "time"), f"must be >= 0, got {item['time']!r}")
        failures.append(RobotFailure(robot, when))
    numbers = {}
    for name in ("packet_loss", "pose_noise", "range_noise"):
        raw = value.get(name)
        number = 0.0 if raw is None else check.number(("faults", name), raw, positive=False)
        if number < 0 or (name == "packet_loss" and number > 1):
            bounds = "in [0, 1]" if name == "packet_loss" else ">= 0 [m]"
            raise check.fail(("faults", name), f"must be {bounds}, got {raw!r}")
        numbers[name] = number
    return FaultSpec(tuple(failures), **numbers)


def _check_free(check: _Checker, grid: core.GridMap, key: _yaml.KeyPath, point: core.Point, known: bool) -> None:
    where = f"({point[0]:g}, {point[1]:g})"
    x0, y0 = grid.origin
    x1 = x0 + grid.width * grid.resolution
    y1 = y0 + grid.height * grid.resolution
    if not (x0 <= point[0] < x1 and y0 <= point[1] < y1 and grid.contains(point)):
        raise check.fail(
            key,
            f"{where} is outside the map [{grid.origin[0]:g}, {x1:g}] x [{grid.origin[1]:g}, {y1:g}] m",
        )
    cx, cy = grid.cell_of(point)
    value = int(grid.data[cy, cx])
    if value >= grid.occupied_threshold:
        raise check.fail(key, f"{where} is inside an obstacle")
    if known and value < 0:
        raise check.fail(key, f"{where} is in unknown space")


def mission_summary(mission: Mission) -> str:
    """A few lines describing ``mission``: name, grid, free area, start, goal, adversaries."""
    lines = [
        f"mission {mission.name} ({mission.path})",
        f"world: {mission.world_path}",
        *grid_lines(mission.truth),
        f"start: ({mission.start[0]:g}, {mission.start[1]:g}) m",
        f"goal: ({mission.goal[0]:g}, {mission.goal[1]:g}) m",
        f"robots: {mission.robots}, comm range {mission.comm_range:g} m, sensor range {mission.sensor_range:g} m",
        f"adversaries: {len(mission.adversaries)}",
    ]
    lines += [
        f"  - ({a.position[0]:g}, {a.position[1]:g}) m, risk range {a.risk_range:g} m" for a in mission.adversaries
    ]
    faults = mission.faults
    if faults.active:
        failing = ", ".join(f"robot {f.robot} at {f.time:g} s" for f in faults.failures) or "none"
        lines.append(f"faults: failing {failing}; packet loss {faults.packet_loss:g}; "
                     f"pose noise {faults.pose_noise:g} m; range noise {faults.range_noise:g} m")
    return "\n".join(lines)
