"""Property tests of the grid core on random small grids, including invalid inputs."""

from __future__ import annotations

import contextlib
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bodyguards import core

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SQRT2 = math.sqrt(2.0)


@st.composite
def grids(draw, max_side: int = 14) -> core.GridMap:
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    values = draw(st.lists(st.sampled_from([-1, 0, 0, 0, 0, 20, 60, 100]), min_size=h * w, max_size=h * w))
    resolution = draw(st.sampled_from([0.05, 0.2, 1.0]))
    origin = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    return core.GridMap(np.array(values, dtype=np.int8).reshape(h, w), resolution, origin)


def cells(grid: core.GridMap):
    return st.tuples(st.integers(0, grid.width - 1), st.integers(0, grid.height - 1))


def passable(grid: core.GridMap, traversal: core.Traversal, blocked: np.ndarray) -> np.ndarray:
    ok = grid.known_free() | (grid.unknown() if traversal is core.Traversal.UNKNOWN_FREE else False)
    return ok & ~blocked


def sampled_cells(grid: core.GridMap, a, b, samples: int = 400) -> set[tuple[int, int]]:
    """Cells a dense sampling of segment a-b passes through (an independent sight check)."""
    t = np.linspace(0.0, 1.0, samples)
    xs = a[0] + (b[0] - a[0]) * t
    ys = a[1] + (b[1] - a[1]) * t
    cx = np.floor((xs - grid.origin[0]) / grid.resolution).astype(int)
    cy = np.floor((ys - grid.origin[1]) / grid.resolution).astype(int)
    return set(zip(cx.tolist(), cy.tolist()))


@SETTINGS
@given(data=st.data(), traversal=st.sampled_from(list(core.Traversal)))
def test_astar_matches_distance_field_and_uses_passable_cells(data, traversal):
    grid = data.draw(grids())
    blocked = data.draw(st.lists(st.booleans(), min_size=grid.width * grid.height,
                                 max_size=grid.width * grid.height))
    blocked = np.array(blocked, dtype=bool).reshape(grid.shape) & (np.random.default_rng(0).random(grid.shape) < 0.2)
    start = grid.center_of(data.draw(cells(grid)))
    goal = grid.center_of(data.draw(cells(grid)))
    field = core.distance_field(grid, start, traversal, blocked)
    path = core.astar(grid, start, goal, traversal, blocked)
    gx, gy = grid.cell_of(goal)
    expected = field[gy, gx]
    if math.isinf(expected):
        assert not path.found and math.isinf(path.length)
        return
    assert path.length == expected or math.isclose(path.length, expected, rel_tol=1e-12)
    ok = passable(grid, traversal, blocked)
    steps = 0.0
    for (x0, y0), (x1, y1) in zip(path.cells[:-1].tolist(), path.cells[1:].tolist()):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1
        assert ok[y1, x1]
        if dx and dy:  # no corner cutting
            assert ok[y0, x1] and ok[y1, x0]
        steps += SQRT2 if dx and dy else 1.0
    assert math.isclose(steps * grid.resolution, path.length, rel_tol=1e-9, abs_tol=1e-12)


@SETTINGS
@given(data=st.data(), radius_cells=st.floats(0.5, 6.0))
def test_los_disc_cells_are_within_range_and_in_sight(data, radius_cells):
    grid = data.draw(grids())
    center_cell = data.draw(cells(grid))
    center = grid.center_of(center_cell)
    radius = radius_cells * grid.resolution
    disc = core.los_disc(grid, center, radius)
    assert disc[center_cell[1], center_cell[0]]
    occupied = grid.occupied()
    for y, x in np.argwhere(disc):
        target = grid.center_of((int(x), int(y)))
        assert math.dist(center, target) <= radius * (1 + 1e-9)
        between = sampled_cells(grid, center, target) - {center_cell, (int(x), int(y))}
        assert not any(occupied[cy, cx] for cx, cy in between)


@SETTINGS
@given(data=st.data(), range_cells=st.floats(0.5, 20.0), shift=st.tuples(st.integers(-3, 3), st.integers(-3, 3)))
def test_reveal_window_holds_every_cell_a_scan_marks(data, range_cells, shift):
    # The simulator hands a scan's observation only this window (Knowledge.observe).
    grid = data.draw(grids())
    position = grid.center_of(data.draw(cells(grid)))
    sensor_range = range_cells * grid.resolution
    rows, cols = core.reveal_window(grid, position, sensor_range, shift)
    seen = np.roll(core.reveal(grid, position, sensor_range), (shift[1], shift[0]), axis=(0, 1))
    ys, xs = np.nonzero(seen)
    moved = (ys - shift[1] >= 0) & (ys - shift[1] < grid.height) & (xs - shift[0] >= 0) & (xs - shift[0] < grid.width)
    ys, xs = ys[moved], xs[moved]  # np.roll wraps; a shifted scan drops what falls off the map
    assert ((ys >= rows.start) & (ys < rows.stop) & (xs >= cols.start) & (xs < cols.stop)).all()


@SETTINGS
@given(data=st.data())
def test_potential_risk_zones_lie_in_known_free_space_near_the_boundary(data):
    grid = data.draw(grids())
    step = data.draw(st.sampled_from([grid.resolution, 2 * grid.resolution]))
    risk_range = 3 * grid.resolution
    zones = core.potential_risk_zones(grid, risk_range, step)
    samples = core.sample_boundary(grid, step)
    assert not (zones & ~grid.known_free()).any()
    boundary = core.frontier_mask(grid, ignore_border=True)
    for x, y in samples.tolist():
        assert boundary[y, x]
    for y, x in np.argwhere(zones):
        p = np.array(grid.center_of((int(x), int(y))))
        centers = grid.centers_of(samples)
        assert (np.linalg.norm(centers - p, axis=1) <= risk_range * (1 + 1e-9)).any()
    safe = core.update_safe(grid, zones, None)
    assert (safe.data[zones] == core.UNKNOWN).all()
    assert (safe.data[~zones] == grid.data[~zones]).all()


@SETTINGS
@given(data=st.data())
def test_simplified_paths_are_passable_and_never_longer(data):
    grid = data.draw(grids())
    start = grid.center_of(data.draw(cells(grid)))
    goal = grid.center_of(data.draw(cells(grid)))
    path = core.astar(grid, start, goal)
    if not path.found or not grid.known_free()[grid.cell_of(start)[1], grid.cell_of(start)[0]]:
        return
    points, length = core.simplify_path(grid, path.cells, seed=data.draw(st.integers(0, 2**31)))
    assert length <= path.length + 1e-9
    np.testing.assert_allclose(points[0], start)
    np.testing.assert_allclose(points[-1], goal)
    free = grid.known_free()
    for a, b in zip(points[:-1], points[1:]):
        assert core.segment_passable(grid, a, b)
        assert all(free[cy, cx] for cx, cy in sampled_cells(grid, a, b))


@settings(max_examples=300, deadline=None)
@given(
    shape=st.lists(st.integers(0, 4), min_size=0, max_size=3),
    dtype=st.sampled_from([np.int8, np.uint8, np.int16, np.float32, np.float64, np.bool_]),
    resolution=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 3)),
    point=st.tuples(st.floats(allow_nan=True, allow_infinity=True), st.floats(allow_nan=True, allow_infinity=True)),
    radius=st.floats(allow_nan=True, allow_infinity=True),
)
def test_invalid_inputs_raise_value_error_and_never_crash(shape, dtype, resolution, point, radius):
    try:
        grid = core.GridMap(np.zeros(shape, dtype=dtype), resolution)
    except ValueError:
        return
    for call in (
        lambda: core.distance_field(grid, point),
        lambda: core.astar(grid, point, (0.0, 0.0)),
        lambda: core.los_disc(grid, point, radius),
        lambda: core.potential_risk_zones(grid, radius, radius),
        lambda: core.reveal(grid, point, radius),
        lambda: core.scan(grid, point, [radius], 5.0),
        lambda: core.frontiers(grid),
    ):
        with contextlib.suppress(ValueError):
            call()
