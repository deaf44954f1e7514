"""The core benchmark command and its synthetic scenes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bodyguards import cli
from bodyguards.bench.synthetic import office_scene

OPS = {"frontiers", "distance_field", "astar", "los_disc", "risk_zones", "update_safe", "planning_cycle"}


@pytest.mark.parametrize(("width", "height"), [(60, 50), (90, 70)])
def test_office_scene_is_seeded_and_about_forty_percent_unknown(width, height):
    a = office_scene(width, height, seed=3)
    b = office_scene(width, height, seed=3)
    np.testing.assert_array_equal(a.known.data, b.known.data)
    unknown = a.known.unknown().mean()
    assert 0.25 <= unknown <= 0.55
    for point in (a.start, a.far):
        x, y = a.known.cell_of(point)
        assert a.known.known_free()[y, x]
    gx, gy = a.known.cell_of(a.goal)
    assert a.known.unknown()[gy, gx] and a.truth.known_free()[gy, gx]
    assert not np.array_equal(office_scene(width, height, seed=4).truth.data, a.truth.data)


def test_bench_core_json_lists_every_op_for_bodyguards_and_peers(capsys):
    assert cli.main(["bench", "core", "--json", "--repeats", "2", "--grids", "40x30"]) == 0
    records = json.loads(capsys.readouterr().out)
    ours = {r["op"] for r in records if r["impl"] == "bodyguards"}
    assert ours == OPS
    peers = {(r["op"], r["impl"]) for r in records if r["impl"] != "bodyguards"}
    assert peers == {("astar", "pyastar2d"), ("distance_field", "skimage_mcp"), ("frontiers", "opencv")}
    for r in records:
        assert r["grid"] == "40x30"
        assert 0 < r["p50_ms"] <= r["p95_ms"]


def test_bench_core_table_prints_targets(capsys):
    assert cli.main(["bench", "core", "--repeats", "2", "--grids", "40x30"]) == 0
    out = capsys.readouterr().out
    assert "planning_cycle" in out and "targets:" in out


@pytest.mark.parametrize("grids", ["40", "4x4", "axb"])
def test_bench_core_rejects_bad_grid_lists(grids, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["bench", "core", "--grids", grids])
    assert exit_info.value.code == 2
    assert "--grids" in capsys.readouterr().err
