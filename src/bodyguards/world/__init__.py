"""Worlds, maps and missions: Stage ``.world`` files, ``map_server`` maps, mission YAML.

Every loading problem raises :class:`WorldError`, whose message starts with
``file:line:``.
"""

from bodyguards.world.errors import WorldError
from bodyguards.world.map_server import load_map_yaml, resample_grid
from bodyguards.world.mission import AdversarySpec, Mission, load_mission, mission_summary
from bodyguards.world.stage import StageFile, StageModel, StageWorld, load_stage_world, parse_world

__all__ = [
    "AdversarySpec",
    "Mission",
    "StageFile",
    "StageModel",
    "StageWorld",
    "WorldError",
    "load_map_yaml",
    "load_mission",
    "load_stage_world",
    "mission_summary",
    "parse_world",
    "resample_grid",
]
