"""Stage .world parsing and floorplan rasterisation."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from bodyguards import core
from bodyguards.world import WorldError, load_stage_world, parse_world

DATA = Path(__file__).resolve().parents[1] / "data"
WILLOW = DATA / "willow_style" / "willow_style.world"


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def room_image(height: int = 40, width: int = 60) -> np.ndarray:
    """White image with a one-pixel dark frame; row 0 at the top."""
    img = np.full((height, width), 255, dtype=np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = 0
    return img


def floorplan_world(folder: Path, img: np.ndarray, size=(6.0, 4.0), pose=(0.0, 0.0, 0.0, 0.0),
                    extra: str = "", name: str = "map.pgm") -> Path:
    assert cv2.imwrite(str(folder / name), img)
    return write(folder, "w.world", (
        f"{extra}\nfloorplan( bitmap \"{name}\" size [ {size[0]} {size[1]} 0.5 ] "
        f"pose [ {' '.join(str(v) for v in pose)} ] )\n"
    ))


def value_at(grid: core.GridMap, x: float, y: float) -> int:
    cx, cy = grid.cell_of((x, y))
    return int(grid.data[cy, cx])


# --- parser features ----------------------------------------------------------------------------

PARSE_CASES = [
    ("comments and strings",
     '# a comment\nname "a # not a comment" # trailing comment\n',
     lambda f: f.settings["name"].value == "a # not a comment"),
    ("numbers",
     "a 3\nb -2.5\nc +.5\nd 1e-3\ne 7.\n",
     lambda f: [f.settings[k].value for k in "abcde"] == [3, -2.5, 0.5, 0.001, 7.0]
     and isinstance(f.settings["a"].value, int)),
    ("vectors, also across lines and empty",
     'v [ 1 2.5 "x" ]\nw [\n  1\n  2\n]\ne [ ]\n',
     lambda f: (f.settings["v"].value, f.settings["w"].value, f.settings["e"].value) == ((1, 2.5, "x"), (1, 2), ())),
    ("nested blocks",
     'model( name "a" model( name "b" model( name "c" ) ) )\n',
     lambda f: [m.name for m in f.walk()] == ["a", "b", "c"]),
    ("define chain and overrides",
     'define a model ( color "red" size [1 1 1] )\ndefine b a ( color "blue" )\nb( color "green" )\n',
     lambda f: f.models[0].types == ("b", "a", "model") and f.models[0].get("color") == "green"
     and f.models[0].get("size") == (1, 1, 1)),
    ("define children are inherited, the instance adds its own",
     'define r ranger ( sensor( fov 90 ) )\ndefine p position ( r() )\np( laser( fov 180 ) )\n',
     lambda f: [c.type for c in f.models[0].children] == ["r", "laser"]
     and f.models[0].children[0].children[0].get("fov") == 90),
    ("a define may shadow a built-in",
     "define floorplan model ( boundary 1 )\nfloorplan( )\n",
     lambda f: f.models[0].types == ("floorplan", "model") and f.models[0].get("boundary") == 1),
    ("a redefinition builds on the previous one",
     "define a model ( x 1 )\ndefine a a ( y 2 )\na( )\n",
     lambda f: (f.models[0].get("x"), f.models[0].get("y")) == (1, 2)),
    ("indexed property names (Stage 3 sonar)",
     "ranger( scount 1 spose[0] [ 0.1 0.2 90 ] )\n",
     lambda f: f.models[0].get("spose[0]") == (0.1, 0.2, 90)),
    ("top-level settings and window",
     "resolution 0.02\ninterval_sim 100\nwindow( size [ 745.000 448.000 ] rotate [ 0.000 -1.560 ] scale 28.806 )\n",
     lambda f: f.settings["resolution"].value == 0.02 and f.models[0].kind == "window"
     and f.models[0].get("scale") == 28.806),
    ("CRLF line endings keep line numbers",
     "a 1\r\nb 2\r\nc 3\r\n",
     lambda f: f.settings["c"].line == 3),
]


@pytest.mark.parametrize("text, check", [c[1:] for c in PARSE_CASES], ids=[c[0] for c in PARSE_CASES])
def test_parser_features(tmp_path, text, check):
    assert check(parse_world(write(tmp_path, "t.world", text)))


def test_include_resolves_relative_to_the_including_file(tmp_path):
    write(tmp_path, "sub/types.inc", 'include "more.inc"\ndefine bot position ( size [1 1 1] )\n')
    write(tmp_path, "sub/more.inc", "define thing model ( )\n")
    world = write(tmp_path, "main.world", 'include "sub/types.inc"\nbot( pose [ 1 2 0 90 ] )\nthing( )\n')
    parsed = parse_world(world)
    assert [p.name for p in parsed.includes] == ["types.inc", "more.inc"]
    assert parsed.defines == {"thing": ("thing", "model"), "bot": ("bot", "position")}
    assert parsed.models[0].props["size"].path.name == "types.inc"


def test_include_cycle_is_an_error(tmp_path):
    write(tmp_path, "a.inc", 'include "b.inc"\n')
    write(tmp_path, "b.inc", 'include "a.inc"\n')
    with pytest.raises(WorldError, match=r"^b\.inc:1: include cycle"):
        parse_world(write(tmp_path, "w.world", 'include "a.inc"\n'))


ERROR_CASES = [
    ("unknown model", 'resolution 0.02\n\nflooorplan( name "x" )\n', 3, "unknown model 'flooorplan'"),
    ("use before define", "bot( )\ndefine bot position ( )\n", 1, "unknown model 'bot'"),
    ("unknown child", "define bot position (\n  lazer( )\n)\nbot( )\n", 2, "unknown model 'lazer'"),
    ("unknown define base", "define bot robot ( )\n", 1, "unknown model 'robot'"),
    ("unterminated block", 'a 1\nfloorplan(\n  name "x"\n', 2, "unterminated block 'floorplan'"),
    ("unterminated nested block", "model(\n model(\n)\n", 1, "unterminated block 'model'"),
    ("unterminated string", 'a 1\nname "abc\n', 2, "unterminated string"),
    ("bad character", "size [ 1 2 3 ]\n@\n", 2, "unexpected text '@'"),
    ("bad number", "a 1.2.3\n", 1, "unexpected text '1.2.3'"),
    ("unmatched paren", "model( )\n)\n", 2, "unmatched ')'"),
    ("define inside a block", "model(\n define a model ( )\n)\n", 2, "define is only allowed at the top level"),
    ("incomplete define", "define a (\n)\n", 1, "define: expected"),
    ("property without value", "model(\n  name\n)\n", 2, "'name' needs a value"),
    ("unterminated vector", "a 1\nb [ 1 2\n  3\n", 2, "unterminated vector"),
    ("vector running into a property", "a [ 1 2\nb 3\n", 2, "unexpected word 'b' in vector 'a' (missing ']'?)"),
    ("word in vector", "a [ 1 b ]\n", 1, "unexpected word 'b' in vector"),
    ("number at statement start", "\n\n42\n", 3, "expected a setting, a model or 'define'"),
    ("missing include", '\ninclude "nope.inc"\n', 2, "include file 'nope.inc' not found"),
    ("include without a file name", "include 3\n", 1, "include: expected a quoted file name"),
    ("recursive define", "define a model ( a( ) )\na( )\n", 1, "nested deeper than"),
]


@pytest.mark.parametrize("text, line, message", [c[1:] for c in ERROR_CASES], ids=[c[0] for c in ERROR_CASES])
def test_malformed_files_name_file_and_line(tmp_path, text, line, message):
    with pytest.raises(WorldError) as info:
        parse_world(write(tmp_path, "bad.world", text))
    assert info.value.line == line
    assert str(info.value).startswith(f"bad.world:{line}: ")
    assert message in str(info.value)


def test_error_inside_an_include_names_the_include(tmp_path):
    write(tmp_path, "robots.inc", "define bot position (\n  size [ 1 1 1 ]\n  bad 1 2\n)\n")
    with pytest.raises(WorldError, match=r"^robots\.inc:3: "):
        parse_world(write(tmp_path, "w.world", 'include "robots.inc"\n'))


def test_missing_world_file(tmp_path):
    with pytest.raises(WorldError, match=r"^nope\.world: cannot read"):
        parse_world(tmp_path / "nope.world")


# --- the willow-style fixture -------------------------------------------------------------------

def test_willow_style_fixture_loads():
    world = load_stage_world(WILLOW)
    grid = world.grid
    # 16 x 12 m bitmap turned by 90 degrees about (1, 2): x in [-5, 7], y in [-6, 10]
    assert grid.resolution == pytest.approx(0.02)
    assert grid.shape == (800, 600)
    assert grid.origin == pytest.approx((-5.0, -6.0))
    assert world.settings["interval_sim"] == 100
    np.testing.assert_allclose(world.start_poses, [(-2.0, -3.0, math.pi), (3.0, 6.5, -math.pi / 2)])
    rangers = [(r["type"], r["kind"], r["owner"], r.get("fov"), r.get("samples"), r.get("range"))
               for r in world.rangers]
    assert rangers == [
        ("hokuyo", "ranger", "era", 240.0, 683, (0.02, 5.6)),
        ("hokuyo", "ranger", "scout1", 240.0, 683, (0.02, 5.6)),
        ("sicklaser", "laser", "scout1", 180.0, 361, (0.0, 8.0)),
    ]
    for x, y, _ in world.start_poses:
        assert value_at(grid, x, y) == core.FREE
    # the image's top-left marker (1 m square, 1 m in) is turned to the min-x/min-y corner
    assert value_at(grid, -3.5, -4.5) == core.OCCUPIED
    assert value_at(grid, 5.5, -4.5) == core.FREE
    # the door through the wall between the rooms (image columns 80-81, rows 50-69)
    assert value_at(grid, 1.0, 2.1) == core.FREE
    assert value_at(grid, -3.0, 2.1) == core.OCCUPIED
    # map_server's "unknown" grey (205) is not dark, so Stage sees free space
    assert value_at(grid, 2.5, -4.5) == core.FREE
    # boundary 1 and the image's own frame: the rim is occupied
    assert (grid.data[0] == core.OCCUPIED).all() and (grid.data[:, -1] == core.OCCUPIED).all()


@pytest.mark.parametrize("resolution, shape", [(0.5, (32, 24)), (0.1, (160, 120)), (0.37, (44, 33))])
def test_willow_style_resolution_override_keeps_the_thin_wall(resolution, shape):
    grid = load_stage_world(WILLOW, resolution=resolution).grid
    assert grid.shape == shape
    # the 0.1 m wall (image row 30, columns 82-139) turns to x = 1 - 2.95, y in [2.2, 8.0]
    x = 1.0 - 2.95
    cells = {grid.cell_of((x, y)) for y in np.arange(2.3, 7.9, 0.05)}
    assert all(grid.data[cy, cx] == core.OCCUPIED for cx, cy in cells)


# --- rasterisation ------------------------------------------------------------------------------

@pytest.mark.parametrize("yaw, corner", [
    (0, (-1, 1)), (90, (-1, -1)), (180, (1, -1)), (270, (1, 1)), (-90, (1, 1)), (450, (-1, -1)),
])
def test_orientation_of_the_image_top_left(tmp_path, yaw, corner):
    img = np.full((40, 40), 255, dtype=np.uint8)
    img[2:8, 2:8] = 0  # near the image's top-left corner
    grid = load_stage_world(floorplan_world(tmp_path, img, (4.0, 4.0), (10, 20, 0, yaw)), 0.1).grid
    assert grid.origin == pytest.approx((8.0, 18.0))
    occupied = grid.occupied()
    ys, xs = np.nonzero(occupied)
    assert occupied.sum() == 36
    cx, cy = grid.centers_of(np.stack([xs, ys], axis=1)).mean(axis=0)
    assert (np.sign(cx - 10), np.sign(cy - 20)) == corner
    assert abs(cx - 10) == pytest.approx(1.5) and abs(cy - 20) == pytest.approx(1.5)


@pytest.mark.parametrize("pixels_per_cell", [2, 5, 7.3, 10, 33])
def test_thin_walls_survive_downsampling(tmp_path, pixels_per_cell):
    img = np.full((100, 200), 255, dtype=np.uint8)
    img[:, 123] = 0  # one-pixel vertical wall
    img[61, :] = 0  # one-pixel horizontal wall
    grid = load_stage_world(floorplan_world(tmp_path, img, (20.0, 10.0)), 0.1 * pixels_per_cell).grid
    x_wall, y_wall = -10.0 + 12.35, 5.0 - 6.15
    for y in np.linspace(-4.95, 4.95, 50):
        assert value_at(grid, x_wall, y) == core.OCCUPIED
    for x in np.linspace(-9.95, 9.95, 50):
        assert value_at(grid, x, y_wall) == core.OCCUPIED
    assert grid.known_free().any()


def test_upsampling_takes_the_nearest_pixel(tmp_path):
    img = np.array([[0, 255], [255, 255]], dtype=np.uint8)
    grid = load_stage_world(floorplan_world(tmp_path, img, (2.0, 2.0)), 0.25).grid
    assert grid.shape == (8, 8)
    expected = np.zeros((8, 8), dtype=np.int8)
    expected[4:, :4] = core.OCCUPIED  # top-left pixel = min x, max y quadrant
    np.testing.assert_array_equal(grid.data, expected)


def test_cells_outside_every_floorplan_are_occupied(tmp_path):
    white = np.full((10, 10), 255, dtype=np.uint8)
    assert cv2.imwrite(str(tmp_path / "a.png"), white)
    world = write(tmp_path, "w.world", (
        'floorplan( bitmap "a.png" size [ 1 1 0.5 ] pose [ 0.5 0.5 0 0 ] )\n'
        'floorplan( bitmap "a.png" size [ 1 1 0.5 ] pose [ 3.5 1.5 0 0 ] )\n'
    ))
    grid = load_stage_world(world, 0.5).grid
    assert grid.origin == pytest.approx((0.0, 0.0)) and grid.shape == (4, 8)
    expected = np.full((4, 8), core.OCCUPIED, dtype=np.int8)
    expected[0:2, 0:2] = core.FREE
    expected[2:4, 6:8] = core.FREE
    np.testing.assert_array_equal(grid.data, expected)


def test_boundary_and_alpha_and_defaults(tmp_path):
    img = np.zeros((20, 20, 4), dtype=np.uint8)  # all black ...
    img[:, :10, 3] = 255  # ... but only the left half opaque
    img[:, 10:, 3] = 0
    path = floorplan_world(tmp_path, img, (2.0, 2.0), name="map.png")
    grid = load_stage_world(path).grid  # no resolution setting: 0.05
    assert grid.resolution == pytest.approx(0.05) and grid.shape == (40, 40)
    assert (grid.data[:, :20] == core.OCCUPIED).all() and (grid.data[1:-1, 20:-1] == core.FREE).all()
    bounded = floorplan_world(tmp_path, img, (2.0, 2.0), extra="resolution 0.1\ndefine floorplan model ( boundary 1 )",
                              name="map.png")
    data = load_stage_world(bounded).grid.data
    assert data.shape == (20, 20) and (data[:, -1] == core.OCCUPIED).all() and (data[1:-1, 10:-1] == core.FREE).all()


def test_unit_length_and_legacy_pose(tmp_path):
    img = room_image()
    path = floorplan_world(tmp_path, img, (600, 400), (100, 0, 0), extra='unit_length "cm"')
    world = load_stage_world(path, 0.1)
    assert world.grid.origin == pytest.approx((-2.0, -2.0)) and world.grid.shape == (40, 60)


LOAD_ERRORS = [
    ("non-axis-aligned", 'floorplan(\n bitmap "map.pgm"\n size [ 6 4 1 ]\n pose [ 0 0 0 45 ]\n)\n', 4,
     "only axis-aligned floorplans are supported"),
    ("bad bitmap path", 'floorplan(\n size [ 6 4 1 ]\n bitmap "missing.pgm"\n)\n', 3, "bitmap"),
    ("not an image", 'floorplan( bitmap "w.world" size [ 6 4 1 ] )\n', 1, "not an image"),
    ("no size", 'floorplan( name "f" bitmap "map.pgm" )\n', 1, "floorplan 'f' has a bitmap but no size"),
    ("bad size", 'floorplan( bitmap "map.pgm"\n size [ 6 "x" 1 ] )\n', 2, "size: expected a vector"),
    ("negative size", 'floorplan( bitmap "map.pgm"\n size [ -6 4 1 ] )\n', 2, "size: expected positive"),
    ("bad pose", 'floorplan( bitmap "map.pgm" size [ 6 4 1 ]\n pose [ 1 ] )\n', 2, "pose: expected a vector"),
    ("bad resolution", 'resolution -1\nfloorplan( bitmap "map.pgm" size [ 6 4 1 ] )\n', 1, "resolution"),
    ("bad unit", 'unit_length "km"\n', 1, "unit_length"),
    ("bad fov", 'floorplan( bitmap "map.pgm" size [ 6 4 1 ] )\nlaser(\n fov "wide" )\n', 3, "fov"),
]


@pytest.mark.parametrize("text, line, message", [c[1:] for c in LOAD_ERRORS], ids=[c[0] for c in LOAD_ERRORS])
def test_load_errors_name_file_and_line(tmp_path, text, line, message):
    assert cv2.imwrite(str(tmp_path / "map.pgm"), room_image())
    with pytest.raises(WorldError) as info:
        load_stage_world(write(tmp_path, "w.world", text))
    assert str(info.value).startswith(f"w.world:{line}: ") and message in str(info.value)


def test_world_without_floorplan_and_bad_resolution_argument(tmp_path):
    with pytest.raises(WorldError, match=r"^w\.world:1: no floorplan"):
        load_stage_world(write(tmp_path, "w.world", "position( pose [ 0 0 0 0 ] )\n"))
    path = floorplan_world(tmp_path, room_image())
    for bad in (0, -0.1, float("nan"), "x"):
        with pytest.raises(WorldError, match="resolution"):
            load_stage_world(path, bad)
