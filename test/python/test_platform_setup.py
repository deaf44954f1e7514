"""The simulated robots of a mission or a world: poses, bodies, lasers, limits, step."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from bodyguards.platform.diff_drive import DiffDrive, DriveLimits
from bodyguards.platform.footprint import Footprint
from bodyguards.platform.stage_setup import SCOUT_MINI, load_setup
from bodyguards.world import WorldError

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def test_a_mission_brings_its_worlds_robots_and_its_own_limits():
    setup = load_setup(WORLDS / "tiny_rooms.yaml")
    assert setup.truth.resolution == pytest.approx(0.2)
    assert setup.interval == pytest.approx(0.1)  # interval_sim 100 [ms]
    assert [r.name for r in setup.robots] == ["robot_0", "robot_1"]
    assert [r.start for r in setup.robots] == [(1.5, 0.7, 0.0), (0.7, 1.5, 0.0)]
    robot = setup.robots[0]
    assert robot.footprint == Footprint.rectangle(0.6, 0.5)  # the world's scout size
    assert (robot.laser.samples, robot.laser.range_max) == (720, 8.0)
    assert robot.laser.fov == pytest.approx(2 * math.pi)
    assert (robot.limits.max_speed, robot.limits.max_turn_rate) == (0.8, 1.5)


def test_extra_robots_start_on_free_ground_apart():
    setup = load_setup(WORLDS / "tiny_rooms.yaml", robots=4)
    assert len(setup.robots) == 4
    for k, robot in enumerate(setup.robots):
        base = DiffDrive(setup.truth, robot.footprint, DriveLimits(), robot.start)
        assert not base.collides(robot.start)
        for other in setup.robots[:k]:
            assert math.dist(robot.start[:2], other.start[:2]) >= 0.78


def test_arguments_override_the_files():
    setup = load_setup(WORLDS / "tiny_corridor.yaml", robots=2, poses=[[2.0, 1.0, 0.5]], footprint=SCOUT_MINI,
                       limits=DriveLimits(0.5, 1.0), range_noise=0.02, interval=0.05, resolution=0.1)
    assert setup.truth.resolution == pytest.approx(0.1)
    assert setup.robots[0].start == (2.0, 1.0, 0.5)
    assert setup.robots[1].start != setup.robots[0].start
    assert all(r.footprint == SCOUT_MINI and r.limits.max_speed == 0.5 for r in setup.robots)
    assert setup.robots[1].laser.noise == 0.02 and setup.interval == 0.05


def test_a_world_file_alone():
    setup = load_setup(WORLDS / "tiny_corridor.world")
    assert setup.truth.resolution == pytest.approx(0.02)  # the world's own resolution
    assert [r.start for r in setup.robots] == [(1.5, 1.1, 0.0)]
    assert setup.robots[0].limits == DriveLimits()


def test_bad_starts_and_files_are_reported():
    with pytest.raises(ValueError, match="robot_0: start pose"):
        load_setup(WORLDS / "tiny_corridor.yaml", poses=[[6.0, 1.9, 0.0]])  # on the middle wall
    with pytest.raises(ValueError, match=r"poses\[0\]"):
        load_setup(WORLDS / "tiny_corridor.yaml", poses=[[1.0, "a", 0.0]])
    with pytest.raises(WorldError):
        load_setup(WORLDS / "README.md")
