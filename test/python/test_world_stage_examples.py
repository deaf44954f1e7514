"""A world in the dialect of Stage 4's examples: it loads, `bodyguards check` shows it, a mission reaches its goal."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest

from bodyguards import cli, core
from bodyguards.world import load_mission, load_stage_world

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "stage_examples"
WORLD = EXAMPLES / "stage_examples.world"
MISSION = EXAMPLES / "stage_examples.yaml"


def value_at(grid: core.GridMap, x: float, y: float) -> int:
    cx, cy = grid.cell_of((x, y))
    return int(grid.data[cy, cx])


@pytest.fixture(scope="module")
def world():
    return load_stage_world(WORLD, 0.05)


@pytest.mark.parametrize("where, x, y, value", [
    ("outer wall", 0.02, 4.0, core.OCCUPIED),
    ("dividing wall", 6.0, 2.0, core.OCCUPIED),
    ("door, under a zone", 6.0, 4.0, core.FREE),
    ("box0, turned 30 degrees", 3.0, 6.0, core.OCCUPIED),
    ("box0's corner, turned away", 2.72, 5.72, core.FREE),
    ("box1", 9.0, 1.5, core.OCCUPIED),
    ("a puck", 2.0, 4.0, core.OCCUPIED),
    ("under the table top", 4.0, 2.0, core.FREE),
    ("a table leg", 3.42, 1.62, core.OCCUPIED),
    ("the goal area zone", 10.5, 6.5, core.FREE),
    ("robot r0", 1.0, 1.0, core.FREE),
    ("robot r1", 1.0, 2.0, core.FREE),
])
def test_the_example_world_ground_truth(world, where, x, y, value):
    assert value_at(world.grid, x, y) == value, where


def test_the_example_world_robots_and_sensors(world):
    assert [(r["name"], r["type"]) for r in world.robots] == [("r0", "pioneer2dx"), ("r1", "create")]
    assert world.start_poses == [pytest.approx((1.0, 1.0, math.pi / 4)), pytest.approx((1.0, 2.0, 0.0))]
    sensors = [(r["owner"], r["type"], r.get("fov"), r.get("samples"), r.get("range")) for r in world.rangers]
    assert sensors == [("r0", "p2dx_sonar", 15.0, 1, (0.0, 5.0))] * 4 + [
        ("r0", "sicklaser", 180.0, 361, (0.0, 8.0)),
        ("r1", "hokuyolaser", 240.0, 240, (0.02, 4.0)),
    ]
    assert world.robot_height == pytest.approx(0.22 + 0.19)  # the pioneer with its laser on top
    assert sorted(m.name or m.type for m in world.obstacles) == ["box0", "box1", "puck", "puck", "table"]


def test_zones_are_what_keeps_the_door_open(tmp_path):
    copy = tmp_path / "examples"
    shutil.copytree(EXAMPLES, copy)
    map_inc = copy / "map.inc"
    map_inc.write_text(map_inc.read_text().replace("obstacle_return 0", "obstacle_return 1"))
    grid = load_stage_world(copy / "stage_examples.world", 0.05).grid
    assert value_at(grid, 6.0, 4.0) == core.OCCUPIED
    assert value_at(grid, 10.5, 6.5) == core.OCCUPIED


def test_a_mission_on_the_example_world_reaches_the_goal(tmp_path):
    mission = load_mission(MISSION)
    assert mission.start_poses == ((1.0, 1.0, pytest.approx(math.pi / 4)), (1.0, 2.0, 0.0))
    assert cli.main(["run", str(MISSION), "--out", str(tmp_path), "--seed", "0"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "reached"
    assert summary["safety_violations"] == 0


def test_check_prints_a_bare_world_and_plots_it(tmp_path, capsys):
    png = tmp_path / "truth.png"
    assert cli.main(["check", str(WORLD), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "grid: 600 x 400 cells at 0.02 m = 12.0 x 8.0 m, origin (0, 0)" in out
    assert "obstacle models: 5 (2 box, 2 puck, 1 table)" in out
    assert "- r0 (pioneer2dx) at (1, 1) m, 45 deg, size 0.44 x 0.38 x 0.22 m" in out
    assert "sensor: p2dx_sonar (ranger), fov 15 deg, 1 samples, range 0-5 m (x4)" in out
    assert "sensor: hokuyolaser (ranger), fov 240 deg, 240 samples, range 0.02-4 m" in out
    assert "warning" not in out
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_check_warns_about_properties_stage_would_not_read(tmp_path, capsys):
    copy = tmp_path / "examples"
    shutil.copytree(EXAMPLES, copy)
    world = copy / "stage_examples.world"
    world.write_text(world.read_text().replace('  ctrl "wander"', '  ctrl "wander"\n  obstacle_retrun 0'))
    assert cli.main(["check", str(world)]) == 0
    out = capsys.readouterr().out
    line = world.read_text().splitlines().index("  obstacle_retrun 0") + 1
    assert f"warning: stage_examples.world:{line}: 'obstacle_retrun' is not a property Stage reads (ignored)" in out


@pytest.mark.parametrize("text, message", [
    ('include "pioneer.inc"\npioneer2dx( name "r0"\n  sicklazer( ) )\n', "bad.world:3: unknown model 'sicklazer'"),
    ('include "map.inc"\nfloorplan( bitmap "rooms.pgm" size [ 12 8 1 ] )\nmodel( block( points 2 ) )\n',
     "bad.world:3: block: point[0] missing (points 2)"),
])
def test_check_rejects_a_bad_world_with_one_line(tmp_path, capsys, text, message):
    for name in ("pioneer.inc", "map.inc", "rooms.pgm"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    bad = tmp_path / "bad.world"
    bad.write_text(text)
    assert cli.main(["check", str(bad), "--plot", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"error: {message}"
    assert not (tmp_path / "x.png").exists()
