"""Stage models in the ground truth: blocks, size boxes, nested poses, heights, zones, defines."""

from __future__ import annotations

from pathlib import Path
from typing import List

import cv2
import numpy as np
import pytest

from bodyguards import core
from bodyguards.world import WorldError, load_stage_world, parse_world
from bodyguards.world.stage_vocabulary import (
    COMMON_PROPERTIES,
    IGNORED,
    MODEL_TYPES,
    TYPE_PROPERTIES,
    USED,
    WORLD_PROPERTIES,
    unknown_properties,
)

DATA = Path(__file__).resolve().parents[1] / "data"
WILLOW = DATA / "willow_style" / "willow_style.world"
RES = 0.5


def room(folder: Path, body: str, header: str = "") -> Path:
    """An empty 8 x 8 m floorplan over [0, 8] x [0, 8] (no walls) with ``body`` after it."""
    assert cv2.imwrite(str(folder / "white.pgm"), np.full((16, 16), 255, dtype=np.uint8))
    path = folder / "w.world"
    path.write_text(f'{header}\nfloorplan( bitmap "white.pgm" size [ 8 8 1 ] pose [ 4 4 0 0 ] )\n{body}\n')
    return path


def picture(grid: core.GridMap, x0: float, y0: float, x1: float, y1: float) -> List[str]:
    """The cells of [x0, x1] x [y0, y1] as text, top row at y1: '#' occupied, '.' free."""
    c0, r0 = round((x0 - grid.origin[0]) / grid.resolution), round((y0 - grid.origin[1]) / grid.resolution)
    c1, r1 = round((x1 - grid.origin[0]) / grid.resolution), round((y1 - grid.origin[1]) / grid.resolution)
    block = grid.data[r0:r1, c0:c1][::-1]
    return ["".join("#" if v == core.OCCUPIED else "." for v in row) for row in block]


def occupied_count(grid: core.GridMap) -> int:
    return int(np.count_nonzero(grid.data == core.OCCUPIED))


def test_a_block_polygon_is_fitted_to_the_model_size(tmp_path):
    # the triangle's bounding box [0, 4]^2 is scaled to 2 x 2 m and centred on (2, 2)
    body = ("model( pose [ 2 2 0 0 ] size [ 2 2 0.5 ]\n"
            "  block( points 3 point[0] [ 0 0 ] point[1] [ 4 0 ] point[2] [ 0 4 ] z [ 0 1 ] ) )")
    grid = load_stage_world(room(tmp_path, body), RES).grid
    assert picture(grid, 0.5, 0.5, 3.5, 3.5) == [
        "......",
        ".#....",
        ".##...",
        ".###..",
        ".####.",
        "......",
    ]
    assert occupied_count(grid) == 10


def test_a_rotated_size_box(tmp_path):
    # a square of side sqrt(2) turned by 45 degrees: a diamond reaching 1 m from (4, 4)
    grid = load_stage_world(room(tmp_path, "model( pose [ 4 4 0 45 ] size [ 1.41421356 1.41421356 0.5 ] )"), RES).grid
    assert picture(grid, 2.5, 2.5, 5.5, 5.5) == [
        "......",
        "..##..",
        ".####.",
        ".####.",
        "..##..",
        "......",
    ]
    assert occupied_count(grid) == 12


def test_nested_models_compose_pose_and_origin(tmp_path):
    # the parent is no obstacle; its child sits 1 m ahead of the parent's 90-degree heading,
    # then its origin moves the box by (0.25, 0.25) in the child's frame: centre (1.75, 7.25)
    body = ("model( pose [ 2 6 0 90 ] size [ 1 1 0.3 ] obstacle_return 0\n"
            "  model( pose [ 1 0 0 0 ] origin [ 0.25 0.25 0 0 ] size [ 0.5 0.5 0.1 ] ) )")
    grid = load_stage_world(room(tmp_path, body), RES).grid
    assert picture(grid, 0.5, 5.0, 3.0, 8.0) == [
        ".....",
        "..#..",
        ".....",
        ".....",
        ".....",
        ".....",
    ]
    assert occupied_count(grid) == 1


def test_a_zone_with_obstacle_return_0_does_not_block(tmp_path):
    header = 'define zone model ( color "orange" size [ 2 2 0.01 ] obstacle_return 0 ranger_return -1 )'
    grid = load_stage_world(room(tmp_path, "zone( pose [ 6 6 0 0 ] )\nzone( pose [ 2 2 0 30 ] )", header), RES).grid
    assert occupied_count(grid) == 0
    without = load_stage_world(room(tmp_path, "zone( pose [ 6 6 0 0 ] obstacle_return 1 )", header), RES).grid
    assert occupied_count(without) == 16  # the same zone as an obstacle: 2 x 2 m


def test_models_above_the_robots_or_below_the_floor_do_not_block(tmp_path):
    body = "\n".join([
        "position( name \"bot\" pose [ 1 1 0 0 ] size [ 0.4 0.4 0.3 ] )",  # robots are 0.3 m tall
        "model( name \"shelf\" pose [ 3 3 0.5 0 ] size [ 1 1 0.05 ] )",  # entirely above them
        "model( name \"pit\" pose [ 3 6 -1 0 ] size [ 1 1 0.5 ] )",  # entirely below the floor
        # a table: top slab from 0.8 m to 1 m, one leg under its min-x/min-y corner
        "model( name \"table\" pose [ 6 2 0 0 ] size [ 1 1 1 ]",
        "  block( points 4 point[0] [ 0 0 ] point[1] [ 1 0 ] point[2] [ 1 1 ] point[3] [ 0 1 ] z [ 0.8 1 ] )",
        "  block( points 4 point[0] [ 0 0 ] point[1] [ 0.2 0 ] point[2] [ 0.2 0.2 ] point[3] [ 0 0.2 ] z [ 0 0.8 ] ) )",
    ])
    world = load_stage_world(room(tmp_path, body), RES)
    assert world.robot_height == pytest.approx(0.3)
    grid = world.grid
    assert picture(grid, 5.0, 1.0, 7.0, 3.0) == ["....", "....", ".#..", "...."]
    assert occupied_count(grid) == 1  # the leg; not the robot, the shelf, the pit or the table top
    tall = load_stage_world(room(tmp_path, body), RES, robot_height=0.6).grid
    assert occupied_count(tall) == 1 + 4  # the shelf now blocks too
    assert picture(tall, 2.0, 2.0, 4.0, 4.0) == ["....", ".##.", ".##.", "...."]
    for bad in (0, -1, float("nan"), "tall"):
        with pytest.raises(WorldError, match=r"^w\.world: robot_height: expected a positive number"):
            load_stage_world(room(tmp_path, body), RES, robot_height=bad)


def test_stacked_children_sit_on_their_parent(tmp_path):
    # the child's base is its parent's top (stack_children 1) unless the parent says 0
    body = ("position( pose [ 1 1 0 0 ] size [ 0.4 0.4 0.4 ] )\n"
            "model( pose [ 3 3 0 0 ] size [ 1 1 0.5 ] obstacle_return 0 model( size [ 1 1 0.1 ] ) )\n"
            "model( pose [ 6 6 0 0 ] size [ 1 1 0.5 ] obstacle_return 0 stack_children 0 model( size [ 1 1 0.1 ] ) )")
    grid = load_stage_world(room(tmp_path, body), RES).grid
    assert picture(grid, 2.5, 2.5, 3.5, 3.5) == ["..", ".."]
    assert picture(grid, 5.5, 5.5, 6.5, 6.5) == ["##", "##"]


def test_a_define_chain_three_deep(tmp_path):
    header = ("define crate model ( size [ 1 1 0.5 ] color \"brown\" )\n"
              "define big_crate crate ( size [ 1 2 0.5 ] )\n"
              "define offset_crate big_crate ( origin [ 0.5 0 0 0 ] )")
    path = room(tmp_path, "offset_crate( name \"c\" pose [ 4 6 0 0 ] )", header)
    assert parse_world(path).models[-1].types == ("offset_crate", "big_crate", "crate", "model")
    grid = load_stage_world(path, RES).grid
    assert picture(grid, 3.5, 4.5, 5.5, 7.5) == [
        "....",
        ".##.",
        ".##.",
        ".##.",
        ".##.",
        "....",
    ]
    assert occupied_count(grid) == 8


def test_a_bitmap_on_a_model_is_fitted_by_its_dark_pixels(tmp_path):
    """A bitmap model that is no floorplan (as furniture in Stage's examples) is an obstacle."""
    img = np.full((8, 8), 255, dtype=np.uint8)
    img[2:6, 2] = 0  # an L of dark pixels in the middle of the image ...
    img[5, 2:6] = 0
    assert cv2.imwrite(str(tmp_path / "ell.png"), img)
    grid = load_stage_world(room(tmp_path, 'model( bitmap "ell.png" pose [ 5 5 0 0 ] size [ 2 2 0.5 ] )'), RES).grid
    # ... its dark bounding box (4 x 4 pixels) is scaled to the 2 x 2 m size: one pixel per cell
    assert picture(grid, 3.5, 3.5, 6.5, 6.5) == [
        "......",
        ".#....",
        ".#....",
        ".#....",
        ".####.",
        "......",
    ]


def test_a_bitmap_or_blocks_without_solid_leave_no_body(tmp_path):
    assert cv2.imwrite(str(tmp_path / "blank.png"), np.full((4, 4), 255, dtype=np.uint8))
    body = ('model( name "plain" pose [ 2 2 0 0 ] size [ 1 1 0.5 ] )\n'
            'model( name "blank" bitmap "blank.png" pose [ 6 6 0 0 ] size [ 1 1 0.5 ] )\n'
            'model( name "empty" pose [ 6 2 0 0 ] size [ 1 1 0.5 ] block( points 0 ) )')
    grid = load_stage_world(room(tmp_path, body), RES).grid
    assert occupied_count(grid) == 4  # only the plain model's default square


def test_an_older_map_floorplan_with_furniture_bitmaps(tmp_path):
    """Stage 3's ``map`` define is a floorplan; a bitmap model beside it is furniture, not more map."""
    img = np.full((16, 24), 255, dtype=np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = 0
    assert cv2.imwrite(str(tmp_path / "hall.png"), img)
    assert cv2.imwrite(str(tmp_path / "sofa.png"), np.zeros((2, 4), dtype=np.uint8))
    path = tmp_path / "old.world"
    path.write_text(
        'define map model ( color "black" boundary 1 gui_nose 1 gui_movemask 0 laser_return 1 )\n'
        'map( bitmap "hall.png" size [ 12 8 ] pose [ 6 4 90 ] name "hall" )\n'  # Stage 3: [x y a]
        'model( bitmap "sofa.png" size [ 2 1 0.6 ] pose [ 3 4 0 0 ] )\n')
    world = load_stage_world(path, RES)
    grid = world.grid
    assert grid.shape == (24, 16) and grid.origin == pytest.approx((2.0, -2.0))  # the hall, turned
    # the hall's rim wall at x in [2, 2.5], the 2 x 1 m sofa over [2, 4] x [3.5, 4.5]
    assert picture(grid, 2.0, 3.0, 4.5, 5.0) == ["#....", "####.", "####.", "#...."]
    assert [m.name or m.type for m in world.obstacles] == ["model"]


def test_boundary_on_a_model_adds_a_wall_round_its_shape(tmp_path):
    body = ("model( pose [ 4 4 0 0 ] size [ 2 2 0.5 ] boundary 1\n"
            "  block( points 3 point[0] [ 0 0 ] point[1] [ 0.1 0 ] point[2] [ 0 0.1 ] )\n"
            "  block( points 3 point[0] [ 1 1 ] point[1] [ 0.9 1 ] point[2] [ 1 0.9 ] ) )")
    grid = load_stage_world(room(tmp_path, body), RES).grid
    assert picture(grid, 2.5, 2.5, 5.5, 5.5) == [
        "......",
        ".####.",
        ".#..#.",
        ".#..#.",
        ".####.",
        "......",
    ]


def test_robots_and_what_they_carry_are_not_obstacles(tmp_path):
    header = ("define box model ( size [ 0.3 0.3 0.3 ] )\n"
              "define bot position ( size [ 0.5 0.5 0.4 ]\n"
              "  box( pose [ 0.2 0 0 0 ] ) ranger( sensor( range [ 0 4 ] ) ) )")
    bots = 'bot( name "a" pose [ 2 2 0 0 ] )\nbot( name "b" pose [ 6 6 0 90 ] )'
    world = load_stage_world(room(tmp_path, bots, header), RES)
    assert occupied_count(world.grid) == 0
    assert [r["name"] for r in world.robots] == ["a", "b"]
    assert world.start_poses == [pytest.approx((2, 2, 0)), pytest.approx((6, 6, np.pi / 2))]
    assert [(r["owner"], r["range"]) for r in world.rangers] == [("a", (0.0, 4.0)), ("b", (0.0, 4.0))]


def test_the_willow_style_world_loads_cell_for_cell_as_before_plus_its_box():
    """The floorplan raster is the one this loader made before obstacle models (commit 5c92dbf);
    the only new cells are the 0.5 m ``box`` at (4, 8), which Stage shows as an obstacle."""
    reference = np.load(DATA / "willow_style" / "willow_style_grid.npz")
    shape = tuple(int(v) for v in reference["shape"])
    before = np.unpackbits(reference["occupied"])[: shape[0] * shape[1]].reshape(shape).astype(bool)
    grid = load_stage_world(WILLOW).grid
    box = np.zeros(shape, dtype=bool)
    xs = grid.origin[0] + (np.arange(shape[1]) + 0.5) * grid.resolution
    ys = grid.origin[1] + (np.arange(shape[0]) + 0.5) * grid.resolution
    half = 0.25 + grid.resolution / 2  # cells overlapping [3.75, 4.25] x [7.75, 8.25]
    box[np.ix_(np.abs(ys - 8.0) < half, np.abs(xs - 4.0) < half)] = True
    np.testing.assert_array_equal(grid.data == core.OCCUPIED, before | box)
    assert (box & ~before).sum() > 600  # the box really is new, on free floor


BAD_MODELS = [
    ("block without points", "model(\n  block( point[0] [ 0 0 ] ) )", 4, "block: missing 'points N'"),
    ("missing corner", "model(\n  block( points 3 point[0] [ 0 0 ]\n point[1] [ 1 0 ] ) )", 4, "point[2] missing"),
    ("bad corner", "model( block( points 1\n point[0] [ 0 ] ) )", 4, "point[0]: expected a vector of 2"),
    ("bad z", "model( block( points 1 point[0] [ 0 0 ]\n z 3 ) )", 4, "z: expected a vector of 2"),
    ("fractional points", "model( block(\n points 2.5 ) )", 4, "points: expected a whole number"),
    ("top-level block", "\nblock( points 1 point[0] [ 0 0 ] )", 4, "block: only allowed inside a model"),
    ("zone without map.inc", "zone( pose [ 1 1 0 0 ] )", 3, "unknown model 'zone'"),
    ("a word Stage rejects", "model( size [ 1 1 1 ]\n  blok( points 1 ) )", 4, "unknown model 'blok'"),
    ("bad nested size", "model(\n size [ 1 -1 1 ] )", 4, "size: expected positive"),
]


@pytest.mark.parametrize("body, line, message", [c[1:] for c in BAD_MODELS], ids=[c[0] for c in BAD_MODELS])
def test_bad_models_name_file_and_line(tmp_path, body, line, message):
    with pytest.raises(WorldError) as info:
        load_stage_world(room(tmp_path, body), RES)
    assert str(info.value).startswith(f"w.world:{line}: ") and message in str(info.value)


def test_every_built_in_type_loads_and_every_word_says_why(tmp_path):
    instances = "\n".join(f"{name}( )" for name in MODEL_TYPES if name not in ("block", "floorplan"))
    world = load_stage_world(room(tmp_path, f"{instances}\nmodel( block( points 1 point[0] [ 0 0 ] ) )"), RES)
    kinds = {m.kind for top in world.models for m in top.walk()}
    assert kinds == set(MODEL_TYPES)
    tables = [MODEL_TYPES, WORLD_PROPERTIES, COMMON_PROPERTIES, *TYPE_PROPERTIES.values()]
    assert all(w.use in (USED, IGNORED) and len(w.why) > 10 for table in tables for w in table.values())
    assert set(TYPE_PROPERTIES) <= set(MODEL_TYPES)


def test_unknown_properties_are_reported_like_stage_warns(tmp_path):
    header = "quit_time 60\nspeedup -1\nthreads 2\nshow_clock 0\npaused 1\nwindow( size [ 600 600 ] scale 30 )"
    body = ("define bot position ( drive \"diff\" localization \"gps\" ctrl \"wander\" )\n"
            "bot( pose [ 1 1 0 0 ] obstacle_retrun 0\n"
            "  gripper( paddle_size [ 0.6 0.1 0.4 ] ) bumper( bcount 1 bpose[0] [ 0 0 0 ] ) wifi( ip \"10.0.0.1\" ) )\n"
            "model( pose [ 5 5 0 0 ] block( points 1 point[0] [ 0 0 ] colour \"red\" ) )")
    path = room(tmp_path, body, header)
    found = [(name, prop.line) for name, prop in unknown_properties(parse_world(path))]
    assert found == [("obstacle_retrun", 9), ("colour", 11)]
    assert load_stage_world(path, RES).grid.shape == (16, 16)  # Stage only warns, and so do we
