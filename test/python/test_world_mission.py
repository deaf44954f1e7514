"""Mission files: loading, defaults, validation errors naming the key and line, summary."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict

import cv2
import numpy as np
import pytest

from bodyguards import core
from bodyguards.world import AdversarySpec, WorldError, load_mission, mission_summary

WILLOW = Path(__file__).resolve().parents[1] / "data" / "willow_style" / "willow_style.world"

# 20 x 10 m at 0.5 m/pixel: a wall block at x 5..7.5, y 7.5..10 and unknown grey at x 15..17.5, y 0..2.5
MAP_YAML = "image: map.png\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n" \
           "free_thresh: 0.196\n"

BASE: Dict[str, str] = {
    "world": "world: map.yaml",
    "resolution": "resolution: 0.5",
    "start": "start: [1.0, 1.0]",
    "goal": "goal: [18.0, 8.0]",
    "adversaries": "adversaries:\n  - {position: [10.0, 5.0], risk_range: 3.0}\n  - position: [12.0, 5.0]\n"
                   "    risk_range: 2.0",
    "robots": "robots: 3",
}


def make_map(folder: Path) -> None:
    img = np.full((20, 40), 254, dtype=np.uint8)
    img[0:5, 10:15] = 0
    img[15:20, 30:35] = 205
    assert cv2.imwrite(str(folder / "map.png"), img)
    (folder / "map.yaml").write_text(MAP_YAML)


def mission_file(folder: Path, name: str = "m.yaml", **edits: str) -> Path:
    make_map(folder)
    entries = {**BASE, **edits}
    text = "\n".join(v for v in entries.values() if v) + "\n"
    path = folder / name
    path.write_text(text)
    return path


def line_of(path: Path, prefix: str) -> int:
    return next(i for i, text in enumerate(path.read_text().splitlines(), 1) if text.lstrip().startswith(prefix))


def test_valid_mission_with_defaults(tmp_path):
    mission = load_mission(mission_file(tmp_path, "office_run.yaml"))
    assert mission.name == "office_run"
    assert mission.world_path == tmp_path / "map.yaml"
    assert mission.truth.shape == (20, 40) and mission.truth.resolution == 0.5
    assert mission.start == (1.0, 1.0) and mission.goal == (18.0, 8.0)
    assert mission.adversaries == (AdversarySpec((10.0, 5.0), 3.0), AdversarySpec((12.0, 5.0), 2.0))
    assert mission.adversaries[0].to_core() == core.Adversary((10.0, 5.0), 3.0)
    assert mission.robots == 3
    assert (mission.robot_speed, mission.turn_rate, mission.operator_speed) == (0.8, 1.5, 0.3)
    assert (mission.sensor_range, mission.detection_range, mission.comm_range) == (8.0, 8.0, 5.0)
    assert (mission.replan_period, mission.time_limit, mission.start_poses) == (2.0, 3600.0, ())
    with pytest.raises(AttributeError):
        mission.robots = 4  # frozen


@pytest.mark.parametrize("text, expected", [
    ("comm_range: .inf", math.inf), ('comm_range: "inf"', math.inf), ("comm_range: inf", math.inf),
    ("comm_range: 12", 12.0),
])
def test_comm_range_may_be_unlimited(tmp_path, text, expected):
    assert load_mission(mission_file(tmp_path, extra=text)).comm_range == expected


def test_optional_keys_and_resampling(tmp_path):
    path = mission_file(tmp_path, resolution="resolution: 1.0", adversaries="",
                        extra="name: drill\nrobot_speed: 1.2\ntime_limit: 60\nreplan_period: 0.5")
    mission = load_mission(path)
    assert (mission.name, mission.robot_speed, mission.time_limit, mission.replan_period) == ("drill", 1.2, 60.0, 0.5)
    assert mission.adversaries == () and mission.truth.shape == (10, 20) and mission.truth.resolution == 1.0


def test_stage_world_mission(tmp_path):
    path = tmp_path / "willow.yaml"
    path.write_text(f"world: {WILLOW}\nresolution: 0.1\nstart: [-2.0, -3.0]\ngoal: [3.0, 6.5]\nrobots: 2\n"
                    "adversaries: [{position: [5.5, -4.5], risk_range: 1.5}]\n")
    mission = load_mission(path)
    assert mission.truth.shape == (160, 120) and mission.truth.origin == pytest.approx((-5.0, -6.0))
    np.testing.assert_allclose(mission.start_poses, [(-2.0, -3.0, math.pi), (3.0, 6.5, -math.pi / 2)])
    summary = mission_summary(mission)
    assert "willow" in summary and "120 x 160 cells" in summary and "12.0 x 16.0 m" in summary
    assert "free area:" in summary and "m2" in summary and "(5.5, -4.5) m, risk range 1.5 m" in summary
    free = float(summary.split("free area: ")[1].split(" m2")[0])
    assert free == pytest.approx(mission.truth.known_free().sum() * 0.01, abs=0.1)


# (edits, key named in the message, text expected, line prefix or explicit line or None)
ERRORS = [
    ({"extra": "speed: 1.0"}, "speed", "unknown key", "speed:"),
    ({"robots": "robots: 0"}, "robots", "must be >= 1", "robots:"),
    ({"robots": "robots: 2.5"}, "robots", "expected a whole number", "robots:"),
    ({"robots": "robots: true"}, "robots", "expected a whole number", "robots:"),
    ({"robots": ""}, "robots", "missing", None),
    ({"world": ""}, "world", "missing", None),
    ({"world": "world: nowhere.world"}, "world", "file 'nowhere.world' not found", "world:"),
    ({"world": "world: map.png"}, "world", "expected a Stage .world or a map_server .yaml", "world:"),
    ({"world": "world: [1]"}, "world", "expected a file name", "world:"),
    ({"resolution": "resolution: 0"}, "resolution", "must be > 0", "resolution:"),
    ({"resolution": "resolution: fine"}, "resolution", "expected a number", "resolution:"),
    ({"extra": "robot_speed: -0.1"}, "robot_speed", "must be > 0", "robot_speed:"),
    ({"extra": "operator_speed: 0"}, "operator_speed", "must be > 0", "operator_speed:"),
    ({"extra": "sensor_range: .nan"}, "sensor_range", "expected a finite number", "sensor_range:"),
    ({"extra": "detection_range: .inf"}, "detection_range", "expected a finite number", "detection_range:"),
    ({"extra": "comm_range: -.inf"}, "comm_range", "expected a finite number", "comm_range:"),
    ({"extra": "turn_rate: [1]"}, "turn_rate", "expected a number", "turn_rate:"),
    ({"extra": "name: 7"}, "name", "expected a non-empty string", "name:"),
    ({"start": "start: [1.0]"}, "start", "expected [x, y]", "start:"),
    ({"start": "start: [1.0, x]"}, "start[1]", "expected a number", "start:"),
    ({"start": "start: [-1.0, 1.0]"}, "start", "(-1, 1) is outside the map", "start:"),
    ({"start": "start: [6.0, 9.0]"}, "start", "start: (6, 9) is inside an obstacle", "start:"),
    ({"goal": "goal: [16.0, 1.0]"}, "goal", "(16, 1) is in unknown space", "goal:"),
    ({"goal": "goal: [20.0, 5.0]"}, "goal", "outside the map", "goal:"),
    ({"adversaries": "adversaries: 3"}, "adversaries", "expected a list", "adversaries:"),
    ({"adversaries": "adversaries:\n  - [1, 2]"}, "adversaries[0]", "expected {position", 6),
    ({"adversaries": "adversaries:\n  - {position: [1, 2], risk_range: 3, power: 9}"}, "adversaries[0].power",
     "unknown key", 6),
    ({"adversaries": "adversaries:\n  - {position: [1, 2]}"}, "adversaries[0]", "missing risk_range", 6),
    ({"adversaries": "adversaries:\n  - {position: [1, 2], risk_range: 1}\n  - position: [1, 2]\n"
      "    risk_range: 0"}, "adversaries[1].risk_range", "must be > 0", 8),
    ({"adversaries": "adversaries:\n  - {position: [6.0, 9.0], risk_range: 3}"}, "adversaries[0].position",
     "(6, 9) is inside an obstacle", 6),
    ({"adversaries": "adversaries:\n  - {position: [30.0, 9.0], risk_range: 3}"}, "adversaries[0].position",
     "outside the map", 6),
    ({"extra": "robots: 4"}, "robots", "duplicate key", "robots: 4"),
]


@pytest.mark.parametrize("edits, key, message, where", ERRORS, ids=[f"{k}: {m}" for _, k, m, _ in ERRORS])
def test_validation_errors_name_the_key(tmp_path, edits, key, message, where):
    path = mission_file(tmp_path, **edits)
    with pytest.raises(WorldError) as info:
        load_mission(path)
    err = info.value
    assert str(err).startswith("m.yaml") and f"{key}: " in str(err) and message in str(err), str(err)
    if isinstance(where, str):
        assert err.line == line_of(path, where), str(err)
    elif where is not None:
        assert err.line == where, str(err)


@pytest.mark.parametrize("text, line", [("world: [a\n", 2), ("- world: x\n", 1), ("", 1), ("a: b\n---\nc: d\n", 2)])
def test_malformed_yaml(tmp_path, text, line):
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(WorldError) as info:
        load_mission(path)
    assert info.value.line == line and str(info.value).startswith(f"m.yaml:{line}: ")


def test_errors_in_the_world_name_the_world_file(tmp_path):
    (tmp_path / "w.world").write_text("floorplan(\n  bitmap 3\n")
    path = tmp_path / "m.yaml"
    path.write_text("world: w.world\nresolution: 0.5\nstart: [0, 0]\ngoal: [1, 1]\nrobots: 1\n")
    with pytest.raises(WorldError, match=r"^w\.world:1: unterminated block 'floorplan'"):
        load_mission(path)
