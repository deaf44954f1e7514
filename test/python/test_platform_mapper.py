"""Log-odds mapping: the inverse sensor model, clamping, growth, and agreement with the ground truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.platform.laser import Laser, LaserConfig
from bodyguards.platform.log_odds_mapper import LogOddsMapper, MapperConfig, log_odds

RES = 0.1


def one_beam(mapper: LogOddsMapper, r: float, x: float = 0.05, y: float = 0.05, range_max: float = 5.0,
             range_min: float = 0.0) -> int:
    return mapper.integrate((x, y, 0.0), np.array([r]), 0.0, 0.0, range_min, range_max)


def value_at(mapper: LogOddsMapper, x: float, y: float) -> int:
    grid = mapper.grid()
    cx, cy = grid.cell_of((x, y))
    return int(grid.data[cy, cx])


def test_a_hit_marks_the_endpoint_occupied_and_the_way_free():
    mapper = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0)))
    one_beam(mapper, 1.05)  # from (0.05, 0.05) to the boundary x = 1.1
    for x in np.arange(0.05, 1.0, RES):
        assert value_at(mapper, x, 0.05) == core.FREE
    assert value_at(mapper, 1.15, 0.05) == core.OCCUPIED
    assert value_at(mapper, 1.25, 0.05) == core.UNKNOWN  # beyond the hit: not seen
    assert value_at(mapper, 0.05, 0.25) == core.UNKNOWN  # beside the beam: not seen


def test_misses_and_bad_beams():
    mapper = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0)))
    one_beam(mapper, 2.0, range_max=2.0)  # at range_max: nothing hit
    assert value_at(mapper, 1.95, 0.05) == core.FREE
    assert value_at(mapper, 2.15, 0.05) == core.UNKNOWN
    assert np.count_nonzero(mapper.grid().occupied()) == 0
    inf = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0)))
    one_beam(inf, math.inf, range_max=2.0)  # REP 117: +inf is no return
    assert np.array_equal(inf.values(), mapper.values())
    ignored = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0)))
    assert one_beam(ignored, math.nan) == 0
    assert one_beam(ignored, 0.05, range_min=0.1) == 0
    assert not ignored.observed.any()


def test_max_usable_range_truncates_beams():
    mapper = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 5.0, 1.0), max_usable_range=1.0))
    one_beam(mapper, 3.0)
    assert value_at(mapper, 0.95, 0.05) == core.FREE
    assert value_at(mapper, 1.55, 0.05) == core.UNKNOWN
    assert np.count_nonzero(mapper.grid().occupied()) == 0


def test_evidence_accumulates_and_is_clamped():
    cfg = MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0))
    mapper = LogOddsMapper(cfg)
    for _ in range(50):
        one_beam(mapper, 1.05)
    cx, cy = mapper.grid().cell_of((1.15, 0.05))
    assert mapper.log_odds[cy, cx] == pytest.approx(log_odds(cfg.p_max), rel=1e-6)
    fx, fy = mapper.grid().cell_of((0.55, 0.05))
    assert mapper.log_odds[fy, fx] == pytest.approx(log_odds(cfg.p_min), rel=1e-6)
    # A cell clamped at p_max becomes free again after a few passes through it.
    for _ in range(12):
        one_beam(mapper, 2.0, range_max=2.0)
    assert value_at(mapper, 1.15, 0.05) == core.FREE


def test_probability_output():
    cfg = MapperConfig(resolution=RES, extent=(-1.0, -1.0, 3.0, 1.0), trinary=False)
    mapper = LogOddsMapper(cfg)
    one_beam(mapper, 1.05)
    assert value_at(mapper, 1.15, 0.05) == round(100 * cfg.p_hit)
    assert value_at(mapper, 0.55, 0.05) == round(100 * cfg.p_miss)
    assert value_at(mapper, 0.05, 0.55) == core.UNKNOWN


def test_the_map_grows_and_keeps_what_it_knew():
    mapper = LogOddsMapper(MapperConfig(resolution=RES, extent=(-1.0, -1.0, 1.0, 1.0), grow_margin=0.5))
    one_beam(mapper, 0.55)
    before = mapper.grid()
    known = {(round(x, 2), round(y, 2)): v for (x, y), v in _known_cells(before)}
    one_beam(mapper, 4.0, x=-0.55, y=0.65, range_max=5.0)  # ends at x = 3.45, far off the map
    after = mapper.grid()
    assert after.width > before.width
    assert after.origin[1] == before.origin[1]
    assert after.contains((3.4, 0.65))
    assert value_at(mapper, 3.35, 0.65) == core.FREE
    for (x, y), v in known.items():
        assert value_at(mapper, x, y) == v


def _known_cells(grid: core.GridMap):
    ys, xs = np.nonzero(grid.data >= 0)
    for cx, cy in zip(xs, ys):
        yield grid.center_of((int(cx), int(cy))), int(grid.data[cy, cx])


# ---- agreement with the ground truth ----------------------------------------------------------
def two_rooms() -> core.GridMap:
    """12 m x 6 m at 0.1 m: outer walls, a wall at x = 6 m with a 1 m door at y = 2.5..3.5 m, a pillar."""
    data = np.zeros((60, 120), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = core.OCCUPIED
    data[:, 60] = core.OCCUPIED
    data[25:35, 60] = core.FREE
    data[10:14, 20:24] = core.OCCUPIED
    return core.GridMap(data, RES)


def truth_classes(mapper_grid: core.GridMap, truth: core.GridMap, grow: float = 0.0):
    """For each known map cell: (map value, set of truth classes under its area grown by ``grow`` [m])."""
    out = []
    h = mapper_grid.resolution / 2 - 1e-3 + grow
    for (x, y), v in _known_cells(mapper_grid):
        offsets = np.linspace(-h, h, math.ceil(2 * h / truth.resolution) + 1)  # every truth cell under it
        probes = [(x + dx, y + dy) for dx in offsets for dy in offsets]
        if all(truth.contains(p) for p in probes):
            out.append((v, {bool(truth.data[truth.cell_of(p)[1], truth.cell_of(p)[0]] >= 50) for p in probes}))
    return out


@pytest.mark.parametrize(("resolution", "noise", "origin"), [(0.2, 0.0, 0.0), (0.2, 0.03, 0.0), (0.1, 0.0, 0.0),
                                                              (0.2, 0.0, 0.1)])
def test_the_map_agrees_with_the_ground_truth_where_seen(resolution, noise, origin):
    truth = two_rooms()
    laser = Laser(LaserConfig(range_max=8.0, noise=noise), seed=1)
    # origin 0.1 puts the map's cell boundaries half a cell off the truth's, as a robot's
    # map frame usually is.
    mapper = LogOddsMapper(MapperConfig(resolution=resolution, extent=(origin, origin, 4.0, 4.0)))
    known = []
    for pose in [(2.0, 3.0, 0.0), (3.5, 4.5, 1.0), (5.0, 3.0, 0.0), (7.5, 3.0, 3.0), (10.0, 1.5, -2.0)]:
        for _ in range(3):
            cfg = laser.config
            mapper.integrate(pose, laser.scan(truth, pose), cfg.angle_min, cfg.angle_increment, cfg.range_min,
                             cfg.range_max)
        known.append(int(np.count_nonzero(mapper.grid().data >= 0)))
    assert all(b >= a for a, b in zip(known, known[1:]))  # what was seen stays known
    assert known[0] < known[1] < known[2] < known[3]  # each new place shows more
    cells = truth_classes(mapper.grid(), truth)
    free = [classes for v, classes in cells if v == core.FREE]
    occupied = [classes for v, classes in cells if v == core.OCCUPIED]
    # Free cells lie in free space (a cell straddling a wall face may be either).
    assert len(free) > 0.8 * np.count_nonzero(truth.known_free()) * (RES / resolution) ** 2
    assert np.mean([classes == {False} for classes in free]) > (0.99 if noise == 0 else 0.97)
    assert np.mean([False in classes for classes in free]) == 1.0
    # Occupied cells touch a true obstacle; the walls facing the robot were found.
    assert len(occupied) * resolution > 30.0  # [m] of the 43 m of walls
    assert np.mean([True in classes for classes in occupied]) > (0.99 if noise == 0 else 0.8)
    if noise:  # noise puts hits short of a wall: walls grow by up to a cell, no more
        near = [classes for v, classes in truth_classes(mapper.grid(), truth, resolution) if v == core.OCCUPIED]
        assert np.mean([True in classes for classes in near]) > 0.99
    # Cells entirely inside free space or entirely inside an obstacle are never the other thing.
    assert not any(v == core.OCCUPIED and classes == {False} for v, classes in cells if noise == 0)
    assert not any(v == core.FREE and classes == {True} for v, classes in cells)


@pytest.mark.parametrize(("lattice", "origin"), [((0.0, 0.0), (-1.0, -1.0)), ((0.1, -0.05), (-1.1, -1.05)),
                                                 ((7.3, 2.0), (-1.1, -1.0))])
def test_the_cells_lie_on_the_lattice_asked_for(lattice, origin):
    mapper = LogOddsMapper(MapperConfig(resolution=0.2, extent=(-1.0, -1.0, 1.0, 1.0), lattice_origin=lattice))
    assert mapper.origin == pytest.approx(origin)  # the lattice through it, holding the extent
    assert mapper.shape[1] * 0.2 >= 2.0 - 1e-9
    mapper.integrate((0.0, 0.0, 0.0), np.full(90, 3.0), -math.pi, 2 * math.pi / 90, 0.1, 5.0)  # grows
    off = (np.asarray(mapper.origin) - np.asarray(lattice)) / 0.2
    assert off == pytest.approx(np.round(off))  # still on it


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"lattice_origin": (math.nan, 0.0)}, "lattice_origin"), ({"resolution": 0.0}, "resolution"),
     ({"p_hit": 0.4}, "p_hit"), ({"p_miss": 0.6}, "p_miss"),
     ({"extent": (1.0, 0.0, 0.0, 1.0)}, "extent"), ({"free_below": 0.0}, "free_below")],
)
def test_bad_configs_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        MapperConfig(**kwargs)
