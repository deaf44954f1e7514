"""Fuzzing: any Stage world text or mission mapping either loads or raises WorldError."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bodyguards.world import WorldError, load_mission, load_stage_world

SETTINGS = settings(max_examples=75, deadline=None, suppress_health_check=[HealthCheck.too_slow])

STAGE_VOCABULARY = [
    "model", "floorplan", "position", "ranger", "sensor", "laser", "window", "robot", "define", "include",
    "(", ")", "[", "]", '"', "#", "#(", '"room.pgm"', '"x"', '""', '"fuzz.world"', '"types.inc"', "0", "1", "-2.5",
    "90", "45", "1e-3", ".5", "name", "bitmap", "size", "pose", "origin", "resolution", "boundary", "fov",
    "samples", "range", "range_max", "unit_length", '"cm"', "unit_angle", '"radians"', "spose[0]", "bot",
    'floorplan( bitmap "room.pgm" size [ 2 1 0.5 ] pose [ 0 0 0 90 ] )',
    'define bot position ( size [ 0.5 0.5 0.5 ] ranger( sensor( range [ 0 5 ] fov 180 samples 90 ) ) )',
    "bot( pose [ 0.2 0.1 0 0 ] )", 'include "types.inc"', "resolution 0.1",
]
SEPARATORS = st.sampled_from([" ", " ", "\n", "\t", "", "\r\n"])


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fuzz")
    img = np.full((10, 20), 255, dtype=np.uint8)
    img[4, :] = 0
    assert cv2.imwrite(str(path / "room.pgm"), img)
    (path / "types.inc").write_text("define thing model ( size [ 1 1 1 ] )\n")
    (path / "room.world").write_text('floorplan( bitmap "room.pgm" size [ 4 2 0.5 ] pose [ 2 1 0 0 ] )\n'
                                     "position( pose [ 0.5 0.5 0 0 ] )\n")
    (path / "map.png").write_bytes(cv2.imencode(".png", np.full((8, 8), 254, np.uint8))[1].tobytes())
    (path / "map.yaml").write_text("image: map.png\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return path


def load_or_world_error(path: Path, loader) -> None:
    with contextlib.suppress(WorldError):
        loader(path)


VALID_FLOORPLAN = 'floorplan( bitmap "room.pgm" size [ 4 2 0.5 ] pose [ 2 1 0 0 ] )\n'
token_soup = st.tuples(
    st.sampled_from(["", VALID_FLOORPLAN]),
    st.lists(st.tuples(st.sampled_from(STAGE_VOCABULARY), SEPARATORS), max_size=40),
).map(lambda parts: parts[0] + "".join(token + sep for token, sep in parts[1]))
stage_text = st.text(alphabet=st.sampled_from(list('()[]"# \n\t.-+_eE0123456789abfmlopr\x00\u00e9\r')), max_size=120)


@SETTINGS
@given(text=st.one_of(token_soup, stage_text))
def test_stage_text_loads_or_raises_world_error(folder, text):
    path = folder / "fuzz.world"
    path.write_text(text, encoding="utf-8")
    load_or_world_error(path, load_stage_world)


@settings(max_examples=40, deadline=None)
@given(data=st.binary(max_size=160))
def test_stage_bytes_load_or_raise_world_error(folder, data):
    path = folder / "fuzz.world"
    path.write_bytes(data)
    load_or_world_error(path, load_stage_world)


scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 10), st.integers(), st.floats(allow_nan=True, allow_infinity=True),
    st.floats(0.1, 20.0), st.text(max_size=6), st.sampled_from(["inf", ".inf", "map.yaml", "room.world"]),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(
    st.sampled_from(["position", "risk_range", "x"]), inner, max_size=3), max_leaves=8)
points = st.one_of(st.tuples(st.floats(-1, 5), st.floats(-1, 5)).map(list), values)
KEYS = {
    "world": st.sampled_from(["map.yaml", "room.world", "nope.world", "map.png", "", 3]),
    "resolution": st.one_of(st.sampled_from([0.5, 0.25, 1.0, 0, -1, 1e-300, math.nan, "x", [0.5]]), st.floats(0.2, 2)),
    "start": points,
    "goal": points,
    "adversaries": st.one_of(st.lists(st.fixed_dictionaries({"position": points, "risk_range": scalars}),
                                      max_size=2), values),
    "robots": scalars,
    "robot_speed": scalars,
    "comm_range": scalars,
    "time_limit": scalars,
    "name": scalars,
}


VALID_MISSION = {"world": "room.world", "resolution": 0.5, "start": [0.5, 0.5], "goal": [3.5, 1.5], "robots": 2}


@st.composite
def missions(draw):
    """A valid mission with a few keys dropped, replaced or added."""
    doc = dict(VALID_MISSION)
    for key in draw(st.lists(st.sampled_from(sorted(VALID_MISSION)), unique=True, max_size=1)):
        del doc[key]
    for key in draw(st.lists(st.sampled_from(sorted(KEYS)), unique=True, max_size=3)):
        doc[key] = draw(KEYS[key])
    if draw(st.sampled_from([False] * 9 + [True])):
        doc[draw(st.text(min_size=1, max_size=5))] = draw(values)
    return doc


@SETTINGS
@given(doc=st.one_of(missions(), missions(), missions(), values))
def test_mission_mappings_load_or_raise_world_error(folder, doc):
    path = folder / "mission.yaml"
    path.write_text(yaml.safe_dump(doc))
    load_or_world_error(path, load_mission)


@settings(max_examples=40, deadline=None)
@given(text=st.text(alphabet=st.sampled_from(list("{}[]:-,&*!? \n\t'\"#|>abc01.~")), max_size=80))
def test_mission_text_loads_or_raises_world_error(folder, text):
    path = folder / "mission.yaml"
    path.write_text(text)
    load_or_world_error(path, load_mission)


def test_a_valid_fuzz_mission_loads(folder):
    path = folder / "ok.yaml"
    path.write_text("world: room.world\nresolution: 0.5\nstart: [0.5, 0.5]\ngoal: [3.5, 1.5]\nrobots: 1\n")
    assert load_mission(path).start_poses == ((0.5, 0.5, 0.0),)
