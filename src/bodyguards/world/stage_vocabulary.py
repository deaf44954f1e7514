"""Stage 4's world-file vocabulary: which words BodyGuards uses and which it ignores on purpose.

One table for the whole language. :data:`MODEL_TYPES` lists the entity types Stage
builds in (a world file may only instantiate these, or ``define``\\ d names built on
them: any other type is an error at ``file:line``, as in Stage). :data:`WORLD_PROPERTIES`
holds the top-level settings, :data:`COMMON_PROPERTIES` what every model reads and
:data:`TYPE_PROPERTIES` what each type adds. Every entry says whether it shapes what
BodyGuards loads (``used``) or is accepted and deliberately ignored (``ignored``), and why.

Stage itself does not reject a property it does not know; it warns that the property is
unused. :func:`unknown_properties` does the same, so ``bodyguards check`` can point at a
typo such as ``obstacle_retrun`` with its ``file:line``.

``floorplan`` and ``zone`` are not Stage built-ins: Stage's ``map.inc`` defines them on
``model``. ``floorplan`` is still accepted bare (worlds written for this project rely on
it); ``zone`` must be defined, as in Stage.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Dict, List, Tuple

from bodyguards.world._stage_parser import Property, StageFile, StageModel

__all__ = [
    "COMMON_PROPERTIES",
    "IGNORED",
    "MODEL_TYPES",
    "TYPE_PROPERTIES",
    "USED",
    "WORLD_PROPERTIES",
    "Word",
    "unknown_properties",
]

USED = "used"
IGNORED = "ignored"


@dataclass(frozen=True)
class Word:
    """One word of the vocabulary: ``use`` is :data:`USED` or :data:`IGNORED`; ``why`` says why."""

    use: str
    why: str


def _u(why: str) -> Word:
    return Word(USED, why)


def _i(why: str) -> Word:
    return Word(IGNORED, why)


_GUI = "Stage's GUI only; BodyGuards draws its own figures"
_SENSOR_DATA = "BodyGuards' sensing is its range scan; this sensor's data is not simulated"
_ENERGY = "power packs are not simulated; missions end on time, not battery"

MODEL_TYPES: Dict[str, Word] = {
    "model": _u("an obstacle when obstacle_return is 1 (Stage's default): blocks, bitmap or size box"),
    "floorplan": _u("a top-level bitmap model sets the map's extent and walls (map.inc's define, accepted bare)"),
    "position": _u("a robot: its pose is a start pose, in file order; never an obstacle"),
    "ranger": _u("a robot's range sensor: its sensor children give fov, samples and range"),
    "sensor": _u("one beam fan of a ranger (Stage 4): fov, samples, range"),
    "laser": _u("Stage 3's laser: read like a ranger with one sensor"),
    "block": _u("a polygon of its model's shape, extruded between z limits"),
    "camera": _i(_SENSOR_DATA),
    "fiducial": _i(_SENSOR_DATA),
    "blobfinder": _i(_SENSOR_DATA),
    "bumper": _i(_SENSOR_DATA),
    "gripper": _i("robots do not carry objects in an escort mission"),
    "actuator": _i("linear/rotary joints are not simulated; a robot's parts move with it"),
    "blinkenlight": _i("a light's blinking does not change the map or sensing"),
    "lightindicator": _i("a light's state does not change the map or sensing"),
    "wifi": _i("the mission's comm_range and link model decide communication"),
    "window": _i(_GUI),
}

WORLD_PROPERTIES: Dict[str, Word] = {
    "resolution": _u("the grid cell size when the caller gives none"),
    "unit_length": _u("scales every length"),
    "unit_angle": _u("scales every angle"),
    "interval_sim": _u("the platform simulator's step [ms]"),
    "name": _i("a label only"),
    "quit_time": _i("the mission's time_limit decides when a run ends"),
    "interval_real": _i("the embedded simulator runs as fast as it can"),
    "speedup": _i("the embedded simulator runs as fast as it can"),
    "threads": _i("Stage's worker threads; BodyGuards schedules its own work"),
    "show_clock": _i(_GUI),
    "show_clock_interval": _i(_GUI),
    "paused": _i("a run starts when it is asked to"),
    "log": _i("BodyGuards writes its own bag and metrics"),
}

COMMON_PROPERTIES: Dict[str, Word] = {
    "name": _u("names the robot or obstacle in messages and in `bodyguards check`"),
    "pose": _u("place in the parent's frame; nested poses are composed"),
    "size": _u("the box the shape (blocks, bitmap or default square) is fitted to"),
    "origin": _u("offset of the shape from the pose"),
    "bitmap": _u("the shape: dark pixels become blocks (a top-level one is a floorplan)"),
    "boundary": _u("1 adds a wall around the shape's bounding box"),
    "obstacle_return": _u("0 makes a model a non-obstacle (zones, markers)"),
    "stack_children": _u("1 (default) stacks children on top of the model, which sets their height"),
    "color": _i("appearance only"),
    "color_rgba": _i("appearance only"),
    "ranger_return": _i("one grid serves collisions and sensing, and obstacle_return decides it"),
    "laser_return": _i("one grid serves collisions and sensing, and obstacle_return decides it"),
    "blob_return": _i(_SENSOR_DATA),
    "fiducial_return": _i(_SENSOR_DATA),
    "fiducial_key": _i(_SENSOR_DATA),
    "gripper_return": _i("nothing is gripped"),
    "ctrl": _i("BodyGuards' strategy drives the robots, not Stage controller plugins"),
    "update_interval": _i("sensing runs at the simulator's own period"),
    "velocity": _i("obstacles are static; robots move by the strategy"),
    "mass": _i("no dynamics are simulated"),
    "friction": _i("no dynamics are simulated"),
    "map_resolution": _i("the grid resolution is the mission's"),
    "say": _i("speech bubbles are Stage's GUI only"),
    "alwayson": _i("every robot's sensing is always on"),
    "debug": _i("Stage's own debugging"),
    "gui_nose": _i(_GUI), "gui_grid": _i(_GUI), "gui_outline": _i(_GUI), "gui_move": _i(_GUI),
    "gui_movemask": _i(_GUI), "gui_boundary": _i(_GUI),
    "watts": _i(_ENERGY), "watts_give": _i(_ENERGY), "watts_take": _i(_ENERGY), "kjoules": _i(_ENERGY),
    "joules": _i(_ENERGY), "joules_capacity": _i(_ENERGY), "give": _i(_ENERGY), "take": _i(_ENERGY),
}

_RANGE = {
    "range": _u("[min max] distances [m]"),
    "fov": _u("field of view"),
    "samples": _u("beams per scan"),
    "resolution": _i("Stage's ray interpolation; the core ray-casts cell by cell"),
    "noise": _i("range noise comes from the mission's faults: range_noise"),
}

TYPE_PROPERTIES: Dict[str, Dict[str, Word]] = {
    "position": {
        "drive": _i("the platform's drive model moves the robots"),
        "velocity_bounds": _i("the mission's robot_speed and turn_rate bound motion"),
        "acceleration_bounds": _i("the mission's robot_speed and turn_rate bound motion"),
        "localization": _i("robots know their pose; pose error comes from faults: pose_noise"),
        "localization_origin": _i("robots know their pose; pose error comes from faults: pose_noise"),
        "odom_error": _i("robots know their pose; pose error comes from faults: pose_noise"),
        "wheelbase": _i("the platform's drive model moves the robots"),
    },
    "ranger": {
        **_RANGE,
        # Stage 3 sonar arrays
        "scount": _i("Stage 3 sonar: only the laser-like ranger is read"),
        "spose": _i("Stage 3 sonar: only the laser-like ranger is read"),
        "ssize": _i("Stage 3 sonar: only the laser-like ranger is read"),
        "sview": _i("Stage 3 sonar: only the laser-like ranger is read"),
    },
    "sensor": {
        **_RANGE,
        **{k: _i("a sensor's scan is taken from its robot's centre") for k in ("pose", "size")},
        "color": _i("appearance only"),
        "color_rgba": _i("appearance only"),
    },
    "laser": {
        **_RANGE,
        "range_min": _u("Stage 3's nearest range [m]"),
        "range_max": _u("Stage 3's farthest range [m]"),
    },
    "block": {
        "points": _u("how many point[i] follow"),
        "point": _u("the polygon's corners in the model's frame (before fitting to size)"),
        "z": _u("[lo hi]: the block blocks only where it overlaps the robots' height"),
        "ragged": _i("Stage's random wall edges are left straight"),
        "color": _i("appearance only"),
    },
    "camera": {k: _i(_SENSOR_DATA) for k in ("resolution", "range", "fov", "pantilt", "watts")},
    "fiducial": {k: _i(_SENSOR_DATA) for k in ("range_min", "range_max", "range_max_id", "fov", "ignore_zloc")},
    "blobfinder": {k: _i(_SENSOR_DATA) for k in ("colors_count", "colors", "image", "range", "fov", "pan")},
    "bumper": {k: _i(_SENSOR_DATA) for k in ("bcount", "bpose", "blength")},
    "gripper": {k: _i("nothing is gripped") for k in ("paddle_size", "paddle_state", "autosnatch",
                                                       "paddle_position", "lift_position")},
    "actuator": {k: _i("joints are not simulated") for k in ("type", "axis", "max_speed", "min_position",
                                                              "max_position", "start_position")},
    "blinkenlight": {k: _i("lights do not change the map") for k in ("dutycycle", "enabled", "period")},
    "lightindicator": {"state": _i("lights do not change the map")},
    "wifi": {k: _i("the link model decides communication") for k in (
        "model", "range", "ip", "mac", "essid", "power", "sensitivity", "netmask", "range_db", "plc_exponent",
        "sigma", "link_success_rate", "frequency", "sensitivity_db")},
    "window": {k: _i(_GUI) for k in (
        "size", "center", "rotate", "scale", "interval", "show_data", "show_flags", "show_blocks", "show_clock",
        "show_footprints", "show_grid", "show_status", "show_trailarrows", "show_trailrise", "show_trailfast",
        "show_occupancy", "show_tree", "show_boundary", "show_ray", "show_screenshots", "screenshots", "pcam_on",
        "pcam_loc", "pcam_angle", "perspective", "fullscreen")},
}

_INDEX = re.compile(r"\[\d+\]$")


def _base_name(name: str) -> str:
    """``point[3]`` -> ``point``."""
    return _INDEX.sub("", name)


def known_properties(model: StageModel) -> Dict[str, Word]:
    """Every property a model of ``model``'s built-in kind may carry."""
    if model.kind in ("block", "sensor", "window"):
        return dict(TYPE_PROPERTIES[model.kind])
    words = dict(COMMON_PROPERTIES)
    words.update(TYPE_PROPERTIES.get(model.kind, {}))
    return words


def unknown_properties(world_file: StageFile) -> List[Tuple[str, Property]]:
    """Properties Stage would warn are unused: ``(name, property)`` in file order.

    Args:
        world_file: a parsed world.

    Returns:
        The top-level settings and model properties that no entry of this module's
        tables names (index suffixes such as ``point[2]`` are read as ``point``),
        each once, sorted by file and line.
    """
    found = [(name, prop) for name, prop in world_file.settings.items()
             if _base_name(name) not in WORLD_PROPERTIES]
    for model in world_file.walk():
        words = known_properties(model)
        found += [(name, prop) for name, prop in model.props.items() if _base_name(name) not in words]
    unique = {(str(prop.path), prop.line, name): (name, prop) for name, prop in found}
    return [unique[key] for key in sorted(unique)]
