"""The seeded world generator and the committed worlds it made (worlds/*.world, .png, .yaml)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from bodyguards import core
from bodyguards.world import generate

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
NAMES = ["office", "cave", "tiny_corridor", "tiny_rooms"]


def load(name: str) -> tuple[dict, core.GridMap, str]:
    mission = yaml.safe_load((WORLDS / f"{name}.yaml").read_text())
    bitmap = cv2.imread(str(WORLDS / f"{name}.png"), cv2.IMREAD_GRAYSCALE)
    return mission, generate.bitmap_grid(bitmap), (WORLDS / f"{name}.world").read_text()


def risk_union(grid: core.GridMap, mission: dict) -> np.ndarray:
    blocked = np.zeros(grid.shape, bool)
    for adversary in mission["adversaries"]:
        blocked |= core.los_disc(grid, tuple(adversary["position"]), adversary["risk_range"])
    return blocked


@pytest.mark.parametrize("make", [generate.office_bitmap, generate.cave_bitmap])
def test_same_seed_same_bitmap_other_seed_other_bitmap(make):
    a, b, c = make(seed=5), make(seed=5), make(seed=6)
    assert a.dtype == np.uint8 and set(np.unique(a)) == {0, 255}
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_bitmap_sizes_follow_metres_and_resolution():
    assert generate.office_bitmap().shape == (500, 500)
    assert generate.cave_bitmap().shape == (570, 650)
    assert generate.office_bitmap(30.0, 40.0, resolution=0.2, seed=1).shape == (200, 150)
    assert generate.tiny_corridor_bitmap().shape == (40, 120)
    assert generate.tiny_rooms_bitmap().shape == (120, 160)


def test_bitmap_grid_flips_rows_and_keeps_one_pixel_walls():
    bitmap = np.full((10, 12), 255, np.uint8)
    bitmap[0, :] = 0  # image top row: the grid's last row
    bitmap[:, 5] = 0  # a one-pixel wall on an odd column
    grid = generate.bitmap_grid(bitmap, 0.1, 0.2)
    assert grid.shape == (5, 6) and grid.resolution == 0.2 and grid.origin == (0.0, 0.0)
    assert grid.occupied()[-1].all() and not grid.occupied()[0, 0]
    assert grid.occupied()[:, 2].all()
    coarse = generate.bitmap_grid(bitmap, 0.1, 0.3)  # not a multiple: still obstacle-preserving
    assert coarse.shape == (4, 4) and coarse.occupied()[:, 1].all() and coarse.occupied()[-1].all()


def test_committed_worlds_are_what_seed_0_generates(tmp_path):
    written = generate.generate_worlds(str(tmp_path), seed=0)
    assert sorted(Path(p).name for p in written) == sorted(f"{n}.{e}" for n in NAMES for e in ("world", "png", "yaml"))
    for name in NAMES:
        for ext in ("world", "yaml"):
            assert (tmp_path / f"{name}.{ext}").read_bytes() == (WORLDS / f"{name}.{ext}").read_bytes(), (name, ext)
        fresh = cv2.imread(str(tmp_path / f"{name}.png"), cv2.IMREAD_GRAYSCALE)
        committed = cv2.imread(str(WORLDS / f"{name}.png"), cv2.IMREAD_GRAYSCALE)
        assert np.array_equal(fresh, committed), name
        assert (WORLDS / f"{name}.png").stat().st_size < 300_000


def test_generation_is_byte_identical_per_seed_and_differs_across_seeds(tmp_path):
    assert generate.main(["--out", str(tmp_path / "a"), "--seed", "3"]) == 0
    generate.generate_worlds(str(tmp_path / "b"), seed=3)
    for path in sorted((tmp_path / "a").iterdir()):
        assert path.read_bytes() == (tmp_path / "b" / path.name).read_bytes(), path.name
    assert (tmp_path / "a" / "office.yaml").read_bytes() != (WORLDS / "office.yaml").read_bytes()
    assert (tmp_path / "a" / "cave.yaml").read_bytes() != (WORLDS / "cave.yaml").read_bytes()


@pytest.mark.parametrize("name", NAMES)
def test_mission_start_goal_free_connected_and_safely_connected(name):
    mission, grid, _ = load(name)
    assert mission["world"] == f"{name}.world" and mission["resolution"] == 0.2
    start, goal = tuple(mission["start"]), tuple(mission["goal"])
    free = grid.known_free()
    for point in (start, goal):
        x, y = grid.cell_of(point)
        assert free[y, x], point
    plain = core.astar(grid, start, goal)
    assert plain.found
    blocked = risk_union(grid, mission)
    safe = core.astar(grid, start, goal, blocked=blocked)
    assert safe.found and safe.length >= plain.length
    # Some adversary's risk disc lies across the plain shortest path: it blocks the shortest route.
    assert blocked[plain.cells[:, 1], plain.cells[:, 0]].any()
    for adversary in mission["adversaries"]:
        x, y = grid.cell_of(tuple(adversary["position"]))
        assert free[y, x] and adversary["risk_range"] == 3.0


@pytest.mark.parametrize(("name", "robots", "least"), [("office", 3, 6), ("cave", 3, 6), ("tiny_corridor", 1, 1),
                                                        ("tiny_rooms", 2, 2)])
def test_mission_sizes_and_world_file(name, robots, least):
    mission, grid, world = load(name)
    assert len(mission["adversaries"]) >= least and mission["robots"] == robots
    if least >= 6:  # the big worlds: adversaries keep ~8 m off start and goal
        for adversary in mission["adversaries"]:
            for point in (mission["start"], mission["goal"]):
                assert math.dist(adversary["position"], point) >= 8.0
    for line in ("resolution 0.02", "interval_sim 100", "window( size [800 800] scale 16 )", 'drive "diff"',
                 "sensor( range [0.0 8.0] fov 360 samples 720 )", "define scout position",
                 "define ranger_sensor ranger", "define floorplan model", "laser_return 1", "boundary 1"):
        assert line in world, line
    size = re.search(rf'floorplan\( name "{name}" bitmap "{name}.png" size \[(\S+) (\S+) 1.0\] '
                     r"pose \[(\S+) (\S+) 0 0\] \)", world)
    assert size is not None
    w, h, cx, cy = (float(v) for v in size.groups())
    assert (cx, cy) == (w / 2, h / 2)
    assert grid.width * grid.resolution == pytest.approx(w) and grid.height * grid.resolution == pytest.approx(h)
    poses = re.findall(r'scout\( name "robot_(\d+)" pose \[(\S+) (\S+) 0 0\] color "blue" \)', world)
    assert [int(p[0]) for p in poses] == list(range(robots))
    for _, x, y in poses:
        cx, cy = grid.cell_of((float(x), float(y)))
        assert grid.known_free()[cy, cx]
        assert math.dist((float(x), float(y)), mission["start"]) < 3.0


def two_routes() -> core.GridMap:
    """A 30 m x 14 m room with an 8 m wall in its middle: round it by the north or the south."""
    data = np.zeros((70, 150), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = core.OCCUPIED
    data[15:55, 74:76] = core.OCCUPIED  # x = 14.8..15.2 m, y = 3..11 m
    return core.GridMap(data, 0.2)


def test_place_adversaries_blocks_the_shortest_route_and_keeps_a_safe_one():
    grid = two_routes()
    start, goal = (2.0, 4.0), (28.0, 4.0)
    adversaries = generate.place_adversaries(grid, start, goal, 3, seed=1, min_gap=4.0)
    assert adversaries == generate.place_adversaries(grid, start, goal, 3, seed=1, min_gap=4.0)
    assert len(adversaries) == 3
    blocked = np.zeros(grid.shape, bool)
    for p in adversaries:
        assert math.dist(p, start) >= 8.0 and math.dist(p, goal) >= 8.0
        blocked |= core.los_disc(grid, p, 3.0)
    plain = core.astar(grid, start, goal)
    assert blocked[plain.cells[:, 1], plain.cells[:, 0]].any()
    assert core.astar(grid, start, goal, blocked=blocked).found
    assert all(math.dist(p, q) >= 4.0 for p in adversaries for q in adversaries if p != q)


def test_place_adversaries_refuses_an_unreachable_goal_and_an_impossible_count():
    grid = two_routes()
    walled = grid.data.copy()
    walled[:, 74:76] = core.OCCUPIED  # the wall now spans the room
    with pytest.raises(ValueError, match="goal"):
        generate.place_adversaries(grid.with_data(walled), (2.0, 4.0), (28.0, 4.0), 1, seed=0)
    with pytest.raises(RuntimeError, match="could not place"):
        generate.place_adversaries(grid, (2.0, 4.0), (28.0, 4.0), 40, seed=0, attempts=2)


def test_write_mission_is_the_documented_yaml(tmp_path):
    path = generate.write_mission(str(tmp_path / "m.yaml"), "/x/y/office.world", (1.0, 2.25), (3.5, 4.0),
                                  [(5.0, 6.1)], robots=2)
    assert Path(path).read_text() == (
        "world: office.world\nresolution: 0.2\nstart: [1.0, 2.25]\ngoal: [3.5, 4.0]\n"
        "adversaries:\n  - {position: [5.0, 6.1], risk_range: 3.0}\nrobots: 2\n"
    )
