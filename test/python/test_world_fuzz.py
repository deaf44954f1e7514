"""Fuzzing: any Stage world, map_server map or mission either loads or raises WorldError at file:line.

Several thousand generated inputs in all (``max_examples`` per test below); nothing but the
project's own error may escape, and every error names a file and a line in it.
"""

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

from bodyguards.world import WorldError, load_map_yaml, load_mission, load_stage_world


def _settings(examples: int):
    return settings(max_examples=examples, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

STAGE_VOCABULARY = [
    "model", "floorplan", "position", "ranger", "sensor", "laser", "window", "robot", "define", "include",
    "(", ")", "[", "]", '"', "#", "#(", '"room.pgm"', '"x"', '""', '"fuzz.world"', '"types.inc"', "0", "1", "-2.5",
    "90", "45", "1e-3", ".5", "name", "bitmap", "size", "pose", "origin", "resolution", "boundary", "fov",
    "samples", "range", "range_max", "unit_length", '"cm"', "unit_angle", '"radians"', "spose[0]", "bot",
    'floorplan( bitmap "room.pgm" size [ 2 1 0.5 ] pose [ 0 0 0 90 ] )',
    'define bot position ( size [ 0.5 0.5 0.5 ] ranger( sensor( range [ 0 5 ] fov 180 samples 90 ) ) )',
    "bot( pose [ 0.2 0.1 0 0 ] )", 'include "types.inc"', "resolution 0.1",
    # obstacle models: blocks, heights, zones, nesting, bitmaps on models
    "block", "points", "point[0]", "point[1]", "point[2]", "z", "obstacle_return", "stack_children", "3", "1e300",
    "zone", "puck", "[ 0 0 ]", "[ 1 0 ]", "[ 0.5 2 ]",
    "model( pose [ 1 0.5 0 30 ] size [ 0.5 0.5 0.5 ] block( points 3 point[0] [ 0 0 ] point[1] [ 1 0 ] "
    "point[2] [ 0 1 ] z [ 0 1 ] ) )",
    "block( points 2 point[0] [ 0 0 ] point[1] [ 1 1 ] z [ 0.5 2 ] )",
    "define zone model ( size [ 1 1 0.01 ] obstacle_return 0 )", "zone( pose [ 1 1 0 0 ] )",
    "define puck model ( size [ 0.1 0.1 0.1 ] )", "puck( pose [ 3 1 0 0 ] )",
    'model( pose [ 2 1 0.5 45 ] size [ 1 1 1 ] stack_children 0 model( bitmap "room.pgm" size [ 1 0.5 0.2 ] ) )',
    "model( boundary 1 origin [ 0.1 0 0 90 ] size [ 2 1 0.3 ] )",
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
    """Loads ``path``, or checks that the WorldError raised names a file and a line in it."""
    try:
        loader(path)
    except WorldError as err:
        assert err.path is not None and err.line is not None and err.line >= 1, repr(str(err))
        assert str(err).startswith(f"{err.path.name}:{err.line}: "), str(err)
        with contextlib.suppress(OSError):
            data = err.path.read_bytes()
            assert err.line <= data.count(b"\n") + data.count(b"\r") + 1, str(err)  # a line of the file


VALID_FLOORPLAN = 'floorplan( bitmap "room.pgm" size [ 4 2 0.5 ] pose [ 2 1 0 0 ] )\n'
token_soup = st.tuples(
    st.sampled_from(["", VALID_FLOORPLAN]),
    st.lists(st.tuples(st.sampled_from(STAGE_VOCABULARY), SEPARATORS), max_size=40),
).map(lambda parts: parts[0] + "".join(token + sep for token, sep in parts[1]))
stage_text = st.text(alphabet=st.sampled_from(list('()[]"# \n\t.-+_eE0123456789abfmlopr\x00\u00e9\r')), max_size=120)


@_settings(1600)
@given(text=st.one_of(token_soup, stage_text))
def test_stage_text_loads_or_raises_world_error(folder, text):
    path = folder / "fuzz.world"
    path.write_text(text, encoding="utf-8")
    load_or_world_error(path, load_stage_world)


@_settings(600)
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
def mutated(draw, valid, keys):
    """``valid`` with a few keys dropped, replaced (values drawn from ``keys``) or added."""
    doc = dict(valid)
    for key in draw(st.lists(st.sampled_from(sorted(valid)), unique=True, max_size=1)):
        del doc[key]
    for key in draw(st.lists(st.sampled_from(sorted(keys)), unique=True, max_size=3)):
        doc[key] = draw(keys[key])
    if draw(st.sampled_from([False] * 9 + [True])):
        doc[draw(st.text(min_size=1, max_size=5))] = draw(values)
    return doc


def missions():
    """A valid mission with a few keys dropped, replaced or added."""
    return mutated(VALID_MISSION, KEYS)


@_settings(1000)
@given(doc=st.one_of(missions(), missions(), missions(), values))
def test_mission_mappings_load_or_raise_world_error(folder, doc):
    path = folder / "mission.yaml"
    path.write_text(yaml.safe_dump(doc))
    load_or_world_error(path, load_mission)


@_settings(800)
@given(text=st.text(alphabet=st.sampled_from(list("{}[]:-,&*!? \n\t'\"#|>abc01.~")), max_size=80))
def test_mission_text_loads_or_raises_world_error(folder, text):
    path = folder / "mission.yaml"
    path.write_text(text)
    load_or_world_error(path, load_mission)


def test_a_valid_fuzz_mission_loads(folder):
    path = folder / "ok.yaml"
    path.write_text("world: room.world\nresolution: 0.5\nstart: [0.5, 0.5]\ngoal: [3.5, 1.5]\nrobots: 1\n")
    assert load_mission(path).start_poses == ((0.5, 0.5, 0.0),)


MAP_KEYS = {
    "image": st.sampled_from(["map.png", "room.pgm", "nope.png", "fuzz.img", "", 7, None, ["map.png"]]),
    "resolution": st.one_of(st.sampled_from([0.5, 0.05, 0, -1, 1e-9, 1e300, math.inf, math.nan, "x", True]),
                            st.floats(0.01, 5.0)),
    "origin": st.one_of(st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.sampled_from([0.0, 0, 1.57]))
                        .map(list), values),
    "negate": st.sampled_from([0, 1, 2, 0.0, True, "0", None]),
    "occupied_thresh": st.one_of(st.floats(-0.5, 1.5), scalars),
    "free_thresh": st.one_of(st.floats(-0.5, 1.5), scalars),
    "mode": st.sampled_from(["trinary", "scale", "raw", "Trinary", "", 3]),
}
VALID_MAP = {"image": "map.png", "resolution": 0.5, "origin": [0.0, 0.0, 0.0], "negate": 0,
             "occupied_thresh": 0.65, "free_thresh": 0.196}


def map_docs():
    """A valid map_server YAML with a few keys dropped, replaced or added."""
    return mutated(VALID_MAP, MAP_KEYS)


@_settings(900)
@given(doc=st.one_of(map_docs(), map_docs(), values), resolution=st.sampled_from([None, None, 0.25, 1.0]))
def test_map_server_yaml_loads_or_raises_world_error(folder, doc, resolution):
    path = folder / "fuzz_map.yaml"
    path.write_text(yaml.safe_dump(doc))
    load_or_world_error(path, lambda p: load_map_yaml(p, resolution))


@_settings(500)
@given(text=st.text(alphabet=st.sampled_from(list("{}[]:-,&*!? \n\t'\"#|>abcgimnpero01.5~")), max_size=100))
def test_map_server_text_loads_or_raises_world_error(folder, text):
    path = folder / "fuzz_map.yaml"
    path.write_text("image: map.png\n" + text if text.startswith("r") else text)
    load_or_world_error(path, load_map_yaml)


PGM = b"P5\n4 2\n255\n" + bytes([0, 255, 128, 7, 255, 255, 0, 0])
PNG = cv2.imencode(".png", np.full((3, 5), 200, np.uint8))[1].tobytes()


@_settings(600)
@given(base=st.sampled_from([PGM, PNG, b"P5\n999999 999999\n255\n", b"P2\n2 2\n255\n0 1 2 3\n", b""]),
       cut=st.integers(0, 80), noise=st.binary(max_size=24), at=st.integers(0, 80))
def test_map_images_load_or_raise_world_error(folder, base, cut, noise, at):
    (folder / "fuzz.img").write_bytes(base[:cut][:at] + noise + base[:cut][at:])
    path = folder / "fuzz_img.yaml"
    path.write_text("image: fuzz.img\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                    "free_thresh: 0.196\n")
    load_or_world_error(path, load_map_yaml)


@pytest.mark.parametrize("loader", [load_mission, load_map_yaml])
def test_yaml_is_read_with_the_safe_loader_only(folder, loader):
    marker = folder / "pwned"
    path = folder / "evil.yaml"
    path.write_text(f"world: !!python/object/apply:os.system ['touch {marker}']\nimage: x\n")
    with pytest.raises(WorldError) as err:
        loader(path)
    assert err.value.line == 1 and "invalid YAML" in str(err.value)
    assert not marker.exists()


def test_missing_keys_point_at_the_document(folder):
    path = folder / "partial.yaml"
    path.write_text("# a comment\n\nworld: room.world\nresolution: 0.5\nstart: [0.5, 0.5]\ngoal: [3.5, 1.5]\n")
    with pytest.raises(WorldError, match=r"^partial.yaml:3: robots: missing$"):
        load_mission(path)
