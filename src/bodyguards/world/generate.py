"""Seeded world generator: Stage worlds, their bitmaps and mission files.

``python -m bodyguards.world.generate [--out worlds] [--seed 0]`` writes, deterministically
for a seed, ``office``, ``cave``, ``tiny_corridor`` and ``tiny_rooms`` as
``<name>.world`` + ``<name>.png`` + ``<name>.yaml`` into the output folder.

Bitmaps are ``uint8`` images (255 free, 0 obstacle, row 0 at the top); checks run on a
:class:`bodyguards.core.GridMap` made from them by :func:`bitmap_grid` (row 0 at the bottom,
obstacle-preserving downsampling to the mission resolution, origin at (0, 0)).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

import cv2
import numpy as np

from bodyguards import core
from bodyguards.world.generate_cave import cave_bitmap
from bodyguards.world.generate_office import office_bitmap, office_start_goal, tiny_corridor_bitmap, tiny_rooms_bitmap

__all__ = [
    "bitmap_grid", "build_worlds", "cave_bitmap", "far_ends", "generate_worlds", "main", "office_bitmap",
    "office_start_goal", "place_adversaries", "tiny_corridor_bitmap", "tiny_rooms_bitmap", "write_mission",
    "write_stage_world",
]

Point = Tuple[float, float]

BITMAP_RESOLUTION = 0.1  # [m/pixel] of the committed bitmaps
MISSION_RESOLUTION = 0.2  # [m/cell] of the mission grid
ROBOT_CLEARANCE = 0.45  # a robot's start pose is at least this far from obstacles [m]
ADVERSARY_CLEARANCE = 0.4  # an adversary stands at least this far from obstacles [m]


def _num(v: float) -> str:
    """Shortest text of ``v`` rounded to centimetres (``3.0``, ``12.3``)."""
    r = round(float(v), 2)
    return repr(r + 0.0)  # + 0.0 turns -0.0 into 0.0


def bitmap_grid(bitmap: np.ndarray, bitmap_resolution: float = BITMAP_RESOLUTION,
                resolution: float = MISSION_RESOLUTION) -> core.GridMap:
    """The ground-truth grid of a bitmap: a cell is occupied if any of its pixels is dark.

    Args:
        bitmap: uint8 image, row 0 at the top, pixels below 128 obstacles.
        bitmap_resolution: the image's resolution [m/pixel].
        resolution: the grid's resolution [m/cell], a multiple of ``bitmap_resolution`` or coarser.

    Returns:
        A grid of FREE and OCCUPIED cells, row 0 at the bottom, origin (0, 0); partial cells
        at the top/right edges are occupied.
    """
    occupied = np.ascontiguousarray(np.asarray(bitmap)[::-1] < 128)
    factor = resolution / bitmap_resolution
    k = round(factor)
    if math.isclose(factor, k) and k >= 1:
        h, w = -(-occupied.shape[0] // k), -(-occupied.shape[1] // k)
        padded = np.ones((h * k, w * k), bool)
        padded[: occupied.shape[0], : occupied.shape[1]] = occupied
        cells = padded.reshape(h, k, w, k).any(axis=(1, 3))
    else:
        h = math.ceil(occupied.shape[0] / factor)
        w = math.ceil(occupied.shape[1] / factor)
        area = cv2.resize(occupied.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
        cells = area > 0.0
    data = np.where(cells, np.int8(core.OCCUPIED), np.int8(core.FREE)).astype(np.int8)
    return core.GridMap(np.ascontiguousarray(data), resolution, (0.0, 0.0))


def _clearance(grid: core.GridMap) -> np.ndarray:
    """Distance [m] from every cell to the nearest non-free cell."""
    free = grid.known_free().astype(np.uint8)
    return cv2.distanceTransform(free, cv2.DIST_L2, 5) * grid.resolution


def far_ends(grid: core.GridMap, min_clearance: float = 0.8) -> tuple[Point, Point]:
    """Two far-apart points of the free space (a double sweep of geodesic distance fields).

    Only cells at least ``min_clearance`` [m] from obstacles are candidates; the sweep
    starts at the most open cell, so the pair lies in its connected component.
    """
    clear = _clearance(grid)
    ok = clear >= min_clearance
    y, x = np.unravel_index(int(np.argmax(clear)), clear.shape)
    point = grid.center_of((int(x), int(y)))
    ends = []
    for _ in range(2):
        dist = core.distance_field(grid, point)
        dist = np.where(ok & np.isfinite(dist), dist, -1.0)
        y, x = np.unravel_index(int(np.argmax(dist)), dist.shape)
        point = grid.center_of((int(x), int(y)))
        ends.append(point)
    return ends[0], ends[1]


def _reaches(grid: core.GridMap, start: Point, goal: Point, blocked: np.ndarray) -> bool:
    gx, gy = grid.cell_of(goal, "goal")
    sx, sy = grid.cell_of(start, "start")
    if blocked[sy, sx] or blocked[gy, gx]:
        return False
    return bool(np.isfinite(core.distance_field(grid, start, blocked=blocked)[gy, gx]))


def _detour(grid: core.GridMap, start: Point, goal: Point, p: Point, chosen: List[Point], blocked: np.ndarray,
            risk_range: float, min_gap: float) -> float:
    """Safe start-goal distance [m] with an adversary added at ``p``; -1 if it is not allowed."""
    if any(math.hypot(p[0] - q[0], p[1] - q[1]) < min_gap for q in chosen):
        return -1.0
    more = blocked | core.los_disc(grid, p, risk_range)
    gx, gy = grid.cell_of(goal, "goal")
    length = float(core.distance_field(grid, start, blocked=more)[gy, gx])
    return length if math.isfinite(length) else -1.0


def _add_adversary(grid: core.GridMap, start: Point, goal: Point, p: Point, chosen: List[Point],
                   blocked: np.ndarray, risk_range: float, min_gap: float) -> bool:
    """Add ``p`` to ``chosen`` and its risk disc to ``blocked`` (in place) if both checks pass."""
    if any(math.hypot(p[0] - q[0], p[1] - q[1]) < min_gap for q in chosen):
        return False
    more = blocked | core.los_disc(grid, p, risk_range)
    if not _reaches(grid, start, goal, more):
        return False
    chosen.append(p)
    blocked |= more
    return True


def place_adversaries(
    grid: core.GridMap,
    start: Point,
    goal: Point,
    count: int,
    seed: int,
    risk_range: float = 3.0,
    min_gap: float = 5.0,
    clearance: float = 8.0,
    blocking: Optional[int] = None,
    attempts: int = 20,
) -> List[Point]:
    """Adversary positions that block the shortest routes but leave a safe one.

    The first ``blocking`` adversaries stand on the current shortest start-goal path (the
    first on the plain A* path, each next one on the shortest path avoiding the risk discs
    placed so far), each at the one of up to 40 random cells of that path that lengthens the
    safe route most; the rest are drawn at random from the free space. Every adversary keeps
    the goal reachable from the start outside the union of all line-of-sight risk discs
    (:func:`bodyguards.core.los_disc`, radius ``risk_range``). A failed attempt is retried
    with another seed offset.

    Args:
        grid: ground truth.
        start: operator's start [m], free.
        goal: goal [m], reachable from ``start``.
        count: adversaries to place.
        seed: random seed.
        risk_range: radius of an adversary's risk disc [m].
        min_gap: smallest distance between two adversaries [m].
        clearance: smallest distance from an adversary to the start and to the goal [m].
        blocking: adversaries placed on the shortest route; ``max(1, count // 3)`` if None.
        attempts: seed offsets tried before giving up.

    Returns:
        ``count`` positions [m], cell centres of ``grid``.

    Raises:
        ValueError: when the goal is not reachable from the start.
        RuntimeError: when no attempt places ``count`` adversaries.
    """
    if not _reaches(grid, start, goal, np.zeros(grid.shape, bool)):
        raise ValueError(f"goal: {goal} is not reachable from start {start}")
    n_block = min(count, max(1, count // 3) if blocking is None else blocking)
    reachable = np.isfinite(core.distance_field(grid, start))
    ys, xs = np.mgrid[0 : grid.height, 0 : grid.width]
    cx, cy = (xs + 0.5) * grid.resolution + grid.origin[0], (ys + 0.5) * grid.resolution + grid.origin[1]
    far = np.ones(grid.shape, bool)
    for px, py in (start, goal):
        far &= np.hypot(cx - px, cy - py) >= clearance
    candidates = reachable & far & (_clearance(grid) >= ADVERSARY_CLEARANCE)

    for attempt in range(attempts):
        rng = np.random.default_rng([seed, attempt])
        chosen: List[Point] = []
        blocked = np.zeros(grid.shape, bool)
        for _ in range(n_block):
            cells = core.astar(grid, start, goal, blocked=blocked).cells
            cells = cells[candidates[cells[:, 1], cells[:, 0]]] if len(cells) else cells
            best, best_length = None, -1.0
            for c in cells[rng.permutation(len(cells))[:40]]:
                p = grid.center_of((int(c[0]), int(c[1])))
                length = _detour(grid, start, goal, p, chosen, blocked, risk_range, min_gap)
                if length > best_length:
                    best, best_length = p, length
            if best is not None:
                _add_adversary(grid, start, goal, best, chosen, blocked, risk_range, min_gap)
        if len(chosen) < n_block:
            continue
        pool = np.argwhere(candidates)  # (row, col)
        for k in rng.permutation(len(pool))[: 50 * count]:
            if len(chosen) >= count:
                break
            p = grid.center_of((int(pool[k][1]), int(pool[k][0])))
            _add_adversary(grid, start, goal, p, chosen, blocked, risk_range, min_gap)
        if len(chosen) == count:
            return chosen
    raise RuntimeError(f"place_adversaries: could not place {count} adversaries in {attempts} attempts")


def _robot_poses(bitmap: np.ndarray, resolution: float, start: Point, count: int) -> List[Point]:
    """``count`` free poses nearest ``start`` [m] along the floor, 0.8 m from it and each other."""
    grid = bitmap_grid(bitmap, resolution, MISSION_RESOLUTION)
    dist = core.distance_field(grid, start)
    ok = np.isfinite(dist) & (dist >= 0.8) & (_clearance(grid) >= ROBOT_CLEARANCE)
    rows, cols = np.nonzero(ok)
    order = np.lexsort((cols, rows, np.round(dist[rows, cols], 6)))
    poses: List[Point] = []
    for k in order:
        x, y = grid.center_of((int(cols[k]), int(rows[k])))
        if all(math.hypot(x - px, y - py) >= 0.8 for px, py in poses):
            poses.append((x, y))
            if len(poses) == count:
                return poses
    raise ValueError(f"start: no room for {count} robots around {start}")


def write_stage_world(path: str, bitmap: np.ndarray, resolution: float, name: str,
                      start: Point = (1.0, 1.0), robots: int = 3) -> str:
    """Write the Stage world ``path`` and its bitmap ``<name>.png`` in the same folder.

    Args:
        path: the ``.world`` file to write.
        bitmap: uint8 image, 255 free, 0 obstacle, row 0 at the top.
        resolution: the bitmap's resolution [m/pixel].
        name: model and file name of the floor plan.
        start: where the robots start [m]; they stand about 0.8 m around it.
        robots: number of ``scout`` robots, named ``robot_0`` ...

    Returns:
        ``path``.
    """
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    if not cv2.imwrite(os.path.join(folder, f"{name}.png"), bitmap, [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise OSError(f"path: could not write {name}.png in {folder}")
    h, w = bitmap.shape[:2]
    wm, hm = w * resolution, h * resolution
    lines = [
        f"# {name}.world: Stage world made by bodyguards.world.generate; do not edit, regenerate with",
        "#   python -m bodyguards.world.generate [--out worlds] [--seed 0]",
        f"# {_num(wm)} m x {_num(hm)} m, bitmap {name}.png at {_num(resolution)} m/pixel, "
        "lower-left corner at (0, 0)",
        "",
        "resolution 0.02",
        "interval_sim 100",
        "",
        "define floorplan model",
        "(",
        '  color "gray30"',
        "  boundary 1",
        "  gui_nose 0",
        "  gui_grid 0",
        "  gui_outline 0",
        "  gui_move 0",
        "  laser_return 1",
        "  ranger_return 1",
        ")",
        "",
        "define ranger_sensor ranger",
        "(",
        "  sensor( range [0.0 8.0] fov 360 samples 720 )",
        ")",
        "",
        "define scout position",
        "(",
        "  size [0.6 0.5 0.3]",
        '  drive "diff"',
        "  ranger_sensor( pose [0 0 0 0] )",
        ")",
        "",
        "window( size [800 800] scale 16 )",
        "",
        f'floorplan( name "{name}" bitmap "{name}.png" size [{_num(wm)} {_num(hm)} 1.0] '
        f"pose [{_num(wm / 2)} {_num(hm / 2)} 0 0] )",
        "",
    ]
    for k, (x, y) in enumerate(_robot_poses(bitmap, resolution, start, robots)):
        lines.append(f'scout( name "robot_{k}" pose [{_num(x)} {_num(y)} 0 0] color "blue" )')
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    return path


def write_mission(path: str, world_file: str, start: Point, goal: Point, adversaries: Sequence[Point],
                  robots: int = 3, resolution: float = MISSION_RESOLUTION, risk_range: float = 3.0) -> str:
    """Write the mission YAML ``path``: world, grid resolution, start, goal, adversaries, robots.

    Args:
        path: the ``.yaml`` file to write.
        world_file: the Stage world, written as its base name (it lies next to the mission).
        start: operator's start [m].
        goal: operator's goal [m].
        adversaries: adversary positions [m].
        robots: team size.
        resolution: mission grid resolution [m/cell].
        risk_range: every adversary's risk range [m].

    Returns:
        ``path``.
    """
    lines = [
        f"world: {os.path.basename(world_file)}",
        f"resolution: {_num(resolution)}",
        f"start: [{_num(start[0])}, {_num(start[1])}]",
        f"goal: [{_num(goal[0])}, {_num(goal[1])}]",
        "adversaries:",
    ]
    lines += [f"  - {{position: [{_num(x)}, {_num(y)}], risk_range: {_num(risk_range)}}}" for x, y in adversaries]
    lines.append(f"robots: {int(robots)}")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    return path


def _cave_mission(seed: int) -> tuple[np.ndarray, Point, Point, List[Point]]:
    """The cave bitmap, far-end start and goal, and 7 adversaries (next cave seed if none fit)."""
    for k in range(10):
        bitmap = cave_bitmap(seed=seed + 1000 * k)
        grid = bitmap_grid(bitmap)
        start, goal = far_ends(grid)
        try:
            return bitmap, start, goal, place_adversaries(grid, start, goal, 7, seed, blocking=2)
        except RuntimeError:
            continue
    raise RuntimeError(f"seed: no cave of seed {seed} (+ 1000 k) fits 7 adversaries")


def build_worlds(seed: int = 0) -> Dict[str, dict]:
    """The four worlds of :func:`generate_worlds` in memory: name -> bitmap, start, goal, adversaries, robots."""
    office = office_bitmap(seed=seed)
    o_start, o_goal = office_start_goal()
    o_adv = place_adversaries(bitmap_grid(office), o_start, o_goal, 6, seed, blocking=2)
    cave, c_start, c_goal, c_adv = _cave_mission(seed)
    return {
        "office": {"bitmap": office, "start": o_start, "goal": o_goal, "adversaries": o_adv, "robots": 3},
        "cave": {"bitmap": cave, "start": c_start, "goal": c_goal, "adversaries": c_adv, "robots": 3},
        # Hand-placed: the adversary holds the corridor's middle; the side room is the detour.
        "tiny_corridor": {"bitmap": tiny_corridor_bitmap(), "start": (0.7, 1.0), "goal": (11.3, 1.0),
                          "adversaries": [(6.0, 1.0)], "robots": 1},
        # The first adversary watches the north-west room (the shorter way round), the second
        # a corner of the south-east room, away from the way through it.
        "tiny_rooms": {"bitmap": tiny_rooms_bitmap(), "start": (1.5, 1.5), "goal": (14.5, 10.5),
                       "adversaries": [(4.0, 9.0), (13.5, 1.0)], "robots": 2},
    }


def generate_worlds(out_dir: str, seed: int = 0) -> List[str]:
    """Write office, cave, tiny_corridor and tiny_rooms (``.world``, ``.png``, ``.yaml``) to ``out_dir``.

    Args:
        out_dir: output folder, created if missing.
        seed: random seed of the office and the cave; the same seed gives byte-identical files.

    Returns:
        The paths written.
    """
    written = []
    for name, w in build_worlds(seed).items():
        world = os.path.join(out_dir, f"{name}.world")
        write_stage_world(world, w["bitmap"], BITMAP_RESOLUTION, name, w["start"], w["robots"])
        mission = write_mission(os.path.join(out_dir, f"{name}.yaml"), world, w["start"], w["goal"],
                                w["adversaries"], w["robots"])
        written += [world, os.path.join(out_dir, f"{name}.png"), mission]
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line: ``python -m bodyguards.world.generate [--out worlds] [--seed 0]``."""
    parser = argparse.ArgumentParser(prog="python -m bodyguards.world.generate", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="worlds", help="output folder (default: worlds)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    args = parser.parse_args(argv)
    for path in generate_worlds(args.out, args.seed):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
