"""map_server map loading and grid resampling."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from bodyguards import core
from bodyguards.world import WorldError, load_map_yaml, resample_grid
from conftest import ascii_grid

VALID = {
    "image": "map.png",
    "resolution": 0.5,
    "origin": [-1.0, 2.0, 0.0],
    "negate": 0,
    "occupied_thresh": 0.65,
    "free_thresh": 0.196,
}


def write_map(folder: Path, img: np.ndarray, **overrides) -> Path:
    keys = {**VALID, **overrides}
    assert cv2.imwrite(str(folder / "map.png"), img)
    lines = [f"{k}: {v}" for k, v in keys.items() if v is not None]
    path = folder / "map.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


# one row of pixel values, the occupancy map_server gives them (free 0, occupied 100, else -1);
# p = (255 - v) / 255 (v / 255 negated) against occupied_thresh 0.65 and free_thresh 0.196:
# 205, map_saver's unknown grey, gives p = 0.19608 and stays unknown
PIXELS = np.array([[0, 50, 89, 90, 180, 204, 205, 206, 254, 255]], dtype=np.uint8)
TRINARY = [
    (0, [100, 100, 100, -1, -1, -1, -1, 0, 0, 0]),
    (1, [0, -1, -1, -1, 100, 100, 100, 100, 100, 100]),
]


@pytest.mark.parametrize("negate, expected", TRINARY)
def test_trinary_thresholds_and_negate(tmp_path, negate, expected):
    grid = load_map_yaml(write_map(tmp_path, PIXELS, negate=negate))
    np.testing.assert_array_equal(grid.data[0], expected)


def test_geometry_and_orientation(tmp_path):
    img = np.full((4, 6), 254, dtype=np.uint8)
    img[0, 0] = 0  # image top-left: max y, min x
    grid = load_map_yaml(write_map(tmp_path, img))
    assert grid.shape == (4, 6) and grid.resolution == 0.5 and grid.origin == (-1.0, 2.0)
    assert grid.data[3, 0] == core.OCCUPIED and grid.occupied().sum() == 1
    assert grid.cell_of((-0.9, 3.9)) == (0, 3)
    assert grid.data.flags["C_CONTIGUOUS"]


def test_relative_and_absolute_image_paths(tmp_path):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_map(sub, np.zeros((2, 2), np.uint8))
    assert load_map_yaml(sub / "map.yaml").shape == (2, 2)
    moved = tmp_path / "elsewhere.yaml"
    moved.write_text((sub / "map.yaml").read_text().replace("map.png", str(sub / "map.png")))
    assert load_map_yaml(moved).occupied().all()


def test_scale_and_raw_modes(tmp_path):
    scale = load_map_yaml(write_map(tmp_path, PIXELS, mode="scale")).data[0]
    assert list(scale[[0, 7, 9]]) == [100, 0, 0]
    band = scale[3:7]
    assert ((band >= 1) & (band <= 99)).all() and list(band) == sorted(band, reverse=True)
    raw = load_map_yaml(write_map(tmp_path, PIXELS, mode="raw")).data[0]
    assert list(raw[:4]) == [0, 50, 89, 90] and (raw[4:] == -1).all()


def test_alpha_makes_scale_mode_unknown(tmp_path):
    img = np.zeros((1, 2, 4), np.uint8)
    img[0, :, 3] = [255, 0]
    assert list(load_map_yaml(write_map(tmp_path, img, mode="scale")).data[0]) == [100, -1]


KEY_ERRORS = [
    ("image", {"image": None}, "image: missing"),
    ("image", {"image": "nope.png"}, "nope.png' not found"),
    ("resolution", {"resolution": None}, "resolution: missing"),
    ("resolution", {"resolution": 0}, "resolution: must be > 0"),
    ("resolution", {"resolution": "fine"}, "resolution: expected a number"),
    ("origin", {"origin": None}, "origin: missing"),
    ("origin", {"origin": "[1, 2]"}, "origin: expected [x, y, yaw]"),
    ("origin", {"origin": "[1, 2, 0.3]"}, "origin: yaw must be 0"),
    ("negate", {"negate": None}, "negate: missing"),
    ("negate", {"negate": 2}, "negate: expected 0 or 1"),
    ("occupied_thresh", {"occupied_thresh": 1.5}, "occupied_thresh: must be in [0, 1]"),
    ("free_thresh", {"free_thresh": None}, "free_thresh: missing"),
    ("free_thresh", {"free_thresh": 0.9}, "free_thresh: must not exceed occupied_thresh"),
    ("mode", {"mode": "fancy"}, "mode: expected one of"),
]


@pytest.mark.parametrize("key, overrides, message", KEY_ERRORS, ids=[m for _, _, m in KEY_ERRORS])
def test_invalid_keys_name_the_file_and_the_key(tmp_path, key, overrides, message):
    path = write_map(tmp_path, PIXELS, **overrides)
    with pytest.raises(WorldError) as info:
        load_map_yaml(path)
    assert message in str(info.value) and str(info.value).startswith("map.yaml")
    lines = path.read_text().splitlines()
    if key in overrides and overrides[key] is not None and key != "image":
        line = next(i for i, text in enumerate(lines, 1) if text.startswith(f"{key}:"))
        assert info.value.line == line


@pytest.mark.parametrize("text, line", [("image: map.png\nresolution: [0.5\n", 3), ("- 1\n- 2\n", 1),
                                        ("a: 1\na: 2\n", 2)])
def test_bad_yaml(tmp_path, text, line):
    path = tmp_path / "map.yaml"
    path.write_text(text)
    with pytest.raises(WorldError) as info:
        load_map_yaml(path)
    assert info.value.line == line


def test_resample_keeps_obstacles_then_unknown():
    grid = ascii_grid([
        "......",
        "...?..",
        "......",
        "#.....",
    ], resolution=0.5, origin=(1.0, 1.0))
    coarse = resample_grid(grid, 1.0)
    assert coarse.shape == (2, 3) and coarse.origin == (1.0, 1.0)
    np.testing.assert_array_equal(coarse.data, [[0, -1, 0], [100, 0, 0]])
    odd = resample_grid(grid, 0.8)  # 3 m x 2 m -> 4 x 3 cells
    assert odd.shape == (3, 4) and odd.data[2, 0] == core.OCCUPIED
    fine = resample_grid(grid, 0.25)
    assert fine.shape == (8, 12) and fine.occupied().sum() == 4 and fine.unknown().sum() == 4
    assert resample_grid(grid, 0.5) is grid
    with pytest.raises(WorldError, match="resolution"):
        resample_grid(grid, -1.0)


def test_load_with_resolution_resamples(tmp_path):
    img = np.full((20, 20), 254, np.uint8)
    img[:, 7] = 0
    grid = load_map_yaml(write_map(tmp_path, img, resolution=0.05), resolution=0.2)
    assert grid.shape == (5, 5) and (grid.data[:, 1] == core.OCCUPIED).all() and grid.occupied().sum() == 5
