"""The simulated laser: beam geometry, ranges to a wall at a known distance, max range, noise."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.laser import Laser, LaserConfig
from bodyguards.world import load_stage_world

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
RES = 0.1


def wall_grid(wall_x: float = 5.0) -> core.GridMap:
    """20 m x 4 m free, a wall in the 0.1 m column starting at ``wall_x``."""
    data = np.zeros((40, 200), dtype=np.int8)
    data[:, round(wall_x / RES)] = core.OCCUPIED
    return core.GridMap(data, RES)


def test_stage_ros_beam_geometry():
    cfg = LaserConfig(fov=math.radians(270.0), samples=1081, range_min=0.1, range_max=30.0)
    angles = cfg.beam_angles()
    assert angles.size == 1081
    assert cfg.angle_min == pytest.approx(-math.radians(135.0))
    assert angles[-1] == pytest.approx(cfg.angle_max)
    assert cfg.angle_increment == pytest.approx(math.radians(0.25))


def test_ranges_to_a_wall_at_a_known_distance():
    laser = Laser(LaserConfig(fov=math.pi, samples=181, range_max=8.0))
    ranges = laser.scan(wall_grid(), (2.05, 2.05, 0.0))
    assert ranges.dtype == np.float32
    assert ranges.size == 181
    angles = laser.config.beam_angles()
    ahead = int(np.argmin(np.abs(angles)))
    assert ranges[ahead] == pytest.approx(2.95, abs=1e-5)
    # Oblique beams reach the same wall at 2.95 / cos(angle), while they stay on the grid.
    for deg in (10, -20, 30):
        k = int(np.argmin(np.abs(angles - math.radians(deg))))
        assert ranges[k] == pytest.approx(2.95 / math.cos(angles[k]), abs=1e-4)


def test_the_sensor_yaw_turns_the_beams():
    laser = Laser(LaserConfig(fov=math.pi, samples=181, range_max=8.0))
    ranges = laser.scan(wall_grid(), (2.05, 2.05, math.pi / 2))
    # The sensor faces +y; its rightmost beam (-90 degrees) points at the wall.
    assert ranges[0] == pytest.approx(2.95, abs=1e-5)
    # Straight ahead it sees the grid's top edge (1.95 m away): off the grid is no return.
    assert ranges[90] == pytest.approx(8.0)


def test_beams_that_hit_nothing_report_range_max():
    laser = Laser(LaserConfig(fov=math.radians(10.0), samples=11, range_max=2.0))
    ranges = laser.scan(wall_grid(), (2.05, 2.05, 0.0))
    assert np.all(ranges == np.float32(2.0))


def test_noise_is_seeded_unbiased_and_leaves_misses_alone():
    grid = wall_grid()
    cfg = LaserConfig(fov=math.pi, samples=181, range_max=8.0, noise=0.05)
    pose = (2.05, 2.05, 0.0)
    exact = Laser(LaserConfig(fov=math.pi, samples=181, range_max=8.0)).scan(grid, pose)
    a, b, c = Laser(cfg, seed=3), Laser(cfg, seed=3), Laser(cfg, seed=4)
    first = a.scan(grid, pose)
    assert np.array_equal(first, b.scan(grid, pose))
    assert not np.array_equal(first, c.scan(grid, pose))
    hits = exact < 8.0
    errors = np.concatenate([a.scan(grid, pose)[hits] - exact[hits] for _ in range(50)])
    assert abs(float(errors.mean())) < 0.01
    assert float(errors.std()) == pytest.approx(0.05, rel=0.15)
    assert np.all(first[~hits] == np.float32(8.0))


def test_from_a_world_files_ranger():
    world = load_stage_world(WORLDS / "tiny_corridor.world", 0.2)
    cfg = LaserConfig.from_ranger(world.rangers[0])
    assert (cfg.samples, cfg.range_min, cfg.range_max) == (720, 0.0, 8.0)
    assert cfg.fov == pytest.approx(2 * math.pi)
    default = LaserConfig.from_ranger(None, default_range=5.0)
    assert (default.samples, default.range_max) == (720, 5.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"fov": 0.0}, "fov"), ({"samples": 0}, "samples"), ({"range_max": -1.0}, "range_max"),
     ({"noise": -0.1}, "noise"), ({"range_min": 9.0}, "range_max")],
)
def test_bad_configs_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        LaserConfig(**kwargs)
