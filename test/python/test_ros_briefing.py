"""The mission briefing on the parameter server (bodyguards.graph.briefing)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from bodyguards.agent.strategy_api import MissionParams
from bodyguards.graph import briefing

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
PARAMS = MissionParams(goal=(14.5, 10.5), detection_range=3.0, comm_range=math.inf, robots=3, pose_error=0.28)


def test_the_briefing_round_trips_through_plain_values():
    values = briefing.to_dict(PARAMS)
    assert values["comm_range"] == "inf" and values["goal"] == [14.5, 10.5]
    assert briefing.from_dict(values) == PARAMS


@pytest.mark.parametrize("key, value, message", [
    ("goal", [1.0], "goal"),
    ("robot_speed", 0.0, "robot_speed"),
    ("sensor_range", "far", "sensor_range"),
    ("robots", 0, "robots"),
    ("replan_period", float("inf"), "replan_period"),
    ("robot_sped", 1.0, "robot_sped: unknown key"),
    ("turn_rate", True, "turn_rate"),
    ("pose_error", -0.1, "pose_error"),
    ("pose_error", "small", "pose_error"),
])
def test_bad_values_are_named(key, value, message):
    values = {**briefing.to_dict(PARAMS), key: value}
    with pytest.raises(ValueError, match=message):
        briefing.from_dict(values)


def test_values_left_out_take_the_mission_defaults():
    assert briefing.from_dict({"goal": [1.0, 2.0]}) == MissionParams(goal=(1.0, 2.0))
    with pytest.raises(ValueError, match="goal: missing"):
        briefing.from_dict({"robots": 2})


@pytest.mark.parametrize("field, value", [("robot_speed", -1.0), ("comm_range", 0.0), ("operator_speed", math.nan),
                                          ("sensor_range", math.inf), ("robots", 1.5), ("goal", (math.nan, 0.0)),
                                          ("pose_error", math.inf), ("pose_error", True)])
def test_mission_params_check_themselves(field, value):
    with pytest.raises(ValueError, match=field):
        MissionParams(**{"goal": (0.0, 0.0), field: value})


def test_missions_resolve_by_name_or_path(tmp_path):
    assert briefing.resolve_mission("tiny_rooms", WORLDS) == WORLDS / "tiny_rooms.yaml"
    assert briefing.resolve_mission(str(WORLDS / "office.yaml"), tmp_path) == WORLDS / "office.yaml"
    with pytest.raises(FileNotFoundError, match="nowhere"):
        briefing.resolve_mission("nowhere", WORLDS)
