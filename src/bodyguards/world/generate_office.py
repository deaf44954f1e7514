"""Seeded building bitmaps: an office in a forest, and the two tiny test worlds.

Every bitmap is a ``uint8`` image, 255 free and 0 obstacle, image row 0 at the top (max y)
as in image files. Drawing happens in a y-up array (row 0 at y = 0) that is flipped once at
the end; coordinates are metres, snapped to 0.2 m so that walls and doors keep their widths
on the mission grid.
"""

from __future__ import annotations

import math
from typing import List, Tuple

import cv2
import numpy as np

FREE_PX = 255
OBSTACLE_PX = 0
WALL = 0.2  # wall thickness [m]
DOOR = 1.0  # door width [m]
ENTRANCE = 1.4  # width of the building's entrances at the corridors' ends [m]
SNAP = 0.2  # coordinates of walls and doors are multiples of it [m]
MIN_ROOM = 3.0  # smallest room side [m]
TREE_GAP = 1.2  # smallest free gap between two trees, or a tree and a wall [m]

Rect = Tuple[float, float, float, float]  # x0, y0, x1, y1 [m]


def _snap(v: float) -> float:
    return round(v / SNAP) * SNAP


def _px(v: float, resolution: float) -> int:
    return round(v / resolution)


def fill_rect(img: np.ndarray, rect: Rect, resolution: float, value: int = OBSTACLE_PX) -> None:
    """Paint the axis-aligned ``rect`` [m] of the y-up image ``img`` with ``value``."""
    x0, y0, x1, y1 = rect
    c0, c1 = sorted((_px(x0, resolution), _px(x1, resolution)))
    r0, r1 = sorted((_px(y0, resolution), _px(y1, resolution)))
    img[max(r0, 0) : max(r1, 0), max(c0, 0) : max(c1, 0)] = value


def frame(img: np.ndarray, rect: Rect, thickness: float, resolution: float) -> None:
    """Walls of ``thickness`` [m] just inside the border of ``rect``."""
    x0, y0, x1, y1 = rect
    for side in ((x0, y0, x1, y0 + thickness), (x0, y1 - thickness, x1, y1),
                 (x0, y0, x0 + thickness, y1), (x1 - thickness, y0, x1, y1)):
        fill_rect(img, side, resolution)


def office_start_goal(width_m: float = 50.0, height_m: float = 50.0) -> tuple[tuple[float, float], tuple[float, float]]:
    """Start (near the top-left corner) and goal (near the bottom-right) of the office [m]."""
    return (2.5, height_m - 2.5), (width_m - 2.5, 2.5)


def _corridors(lo: float, hi: float, rng: np.random.Generator) -> list[tuple[float, float]]:
    """Spans of corridors cutting ``[lo, hi]`` into bands of rooms (8 m deep or more if there is room)."""
    n = max(1, int((hi - lo) // 14.0))
    width = _snap(float(rng.uniform(1.8, 2.4)))
    depth = min(8.0, ((hi - lo) - n * width) / (n + 1))
    spare = (hi - lo) - n * width - (n + 1) * depth
    bands = depth + rng.dirichlet(np.full(n + 1, 2.0)) * max(spare, 0.0)
    spans, x = [], lo
    for band in bands[:-1]:
        x = _snap(x + float(band))
        spans.append((x, x + width))
        x += width
    return spans


def _bands(lo: float, hi: float, corridors: list[tuple[float, float]]) -> list[tuple[float, float, bool, bool]]:
    """The bands between corridors: ``(start, end, corridor_before, corridor_after)``."""
    edges = [lo] + [v for span in corridors for v in span] + [hi]
    return [(edges[2 * k], edges[2 * k + 1], k > 0, k < len(corridors)) for k in range(len(corridors) + 1)]


def _door_at(img: np.ndarray, rect: Rect, vertical: bool, rng: np.random.Generator, resolution: float,
             width: float = DOOR) -> Rect | None:
    """Open a door of ``width`` in the wall ``rect`` (running along y when ``vertical``); the door."""
    x0, y0, x1, y1 = rect
    lo, hi = (y0, y1) if vertical else (x0, x1)
    if hi - lo < width + 0.4:
        return None
    d = _snap(float(rng.uniform(lo + 0.2, hi - width - 0.2)))
    door = (x0, d, x1, d + width) if vertical else (d, y0, d + width, y1)
    fill_rect(img, door, resolution, FREE_PX)
    return door


def _overlap(a: Rect, b: Rect, margin: float) -> bool:
    return a[0] - margin < b[2] and b[0] < a[2] + margin and a[1] - margin < b[3] and b[1] < a[3] + margin


def _split_rooms(img: np.ndarray, rect: Rect, rng: np.random.Generator, resolution: float,
                 doors: list[Rect]) -> list[Rect]:
    """Recursive binary splits of ``rect`` into rooms, a door in every new wall; the rooms.

    A new wall never ends in front of one of ``doors`` (to which its own door is added).
    """
    x0, y0, x1, y1 = rect
    w, h = x1 - x0, y1 - y0
    span = max(w, h)
    if span < 2 * MIN_ROOM + WALL or (span < 7.0 and rng.random() < 0.5):
        return [rect]
    vertical = w >= h  # the new wall runs along y
    lo, hi = (x0, x1) if vertical else (y0, y1)
    for _ in range(20):
        cut = _snap(float(rng.uniform(lo + MIN_ROOM, hi - MIN_ROOM - WALL)))
        wall = (cut, y0, cut + WALL, y1) if vertical else (x0, cut, x1, cut + WALL)
        if not any(_overlap(wall, d, 0.3) for d in doors):
            break
    else:
        return [rect]
    if vertical:
        a, b = (x0, y0, cut, y1), (cut + WALL, y0, x1, y1)
    else:
        a, b = (x0, y0, x1, cut), (x0, cut + WALL, x1, y1)
    fill_rect(img, wall, resolution)
    door = _door_at(img, wall, vertical, rng, resolution)
    if door is not None:
        doors.append(door)
    return _split_rooms(img, a, rng, resolution, doors) + _split_rooms(img, b, rng, resolution, doors)


def _block(img: np.ndarray, xb: tuple, yb: tuple, hall: bool, rng: np.random.Generator,
           resolution: float) -> list[tuple[Rect, bool]]:
    """One block of rooms (or an open hall with pillars) between corridors.

    Returns:
        The parts of the building's outer wall in front of a room, ``(rect, vertical)``.
    """
    (bx0, bx1, west, east), (by0, by1, south, north) = xb, yb
    # Walls on the corridor sides; the other sides are the building's outer wall.
    sides = []  # (wall rect, vertical)
    if west:
        sides.append(((bx0, by0, bx0 + WALL, by1), True))
    if east:
        sides.append(((bx1 - WALL, by0, bx1, by1), True))
    if south:
        sides.append(((bx0, by0, bx1, by0 + WALL), False))
    if north:
        sides.append(((bx0, by1 - WALL, bx1, by1), False))
    for wall, _ in sides:
        fill_rect(img, wall, resolution)
    inner = (bx0 + WALL * west, by0 + WALL * south, bx1 - WALL * east, by1 - WALL * north)
    if hall:
        for wall, vertical in sides:
            for _ in range(2):
                _door_at(img, wall, vertical, rng, resolution, width=1.6)
        ix0, iy0, ix1, iy1 = inner
        for px in np.arange(ix0 + 2.4, ix1 - 2.0, 4.0):
            for py in np.arange(iy0 + 2.4, iy1 - 2.0, 4.0):
                fill_rect(img, (_snap(px), _snap(py), _snap(px) + 0.4, _snap(py) + 0.4), resolution)
        rooms = [inner]
    else:
        rooms = _split_rooms(img, inner, rng, resolution, [])
    doors, outside = [], []  # parts of the corridor walls / outer wall in front of a room
    for rx0, ry0, rx1, ry1 in rooms:
        for on_edge, corridor, part, vertical in (
            (math.isclose(rx0, inner[0]), west, (bx0 - WALL * (not west), ry0, bx0 + WALL * west, ry1), True),
            (math.isclose(rx1, inner[2]), east, (bx1 - WALL * east, ry0, bx1 + WALL * (not east), ry1), True),
            (math.isclose(ry0, inner[1]), south, (rx0, by0 - WALL * (not south), rx1, by0 + WALL * south), False),
            (math.isclose(ry1, inner[3]), north, (rx0, by1 - WALL * north, rx1, by1 + WALL * (not north)), False),
        ):
            if on_edge:
                (doors if corridor else outside).append((part, vertical))
    if not hall:
        chosen = [d for d in doors if rng.random() < 0.45]
        if not chosen and doors:
            chosen = [doors[int(rng.integers(len(doors)))]]
        for wall, vertical in chosen:
            _door_at(img, wall, vertical, rng, resolution)
    return outside


def _entrances(xs: list, ys: list, building: Rect, rng: np.random.Generator) -> list[tuple[Rect, bool]]:
    """Openings in the building's outer wall at the corridors' ends: ``(rect, on a vertical wall)``."""
    x0, y0, x1, y1 = building
    out = []
    for c0, c1 in xs:  # vertical corridors end in the south and north walls
        m = _snap((c1 - c0 - ENTRANCE) / 2)
        out += [((c0 + m, y0, c1 - m, y0 + WALL), False), ((c0 + m, y1 - WALL, c1 - m, y1), False)]
    for c0, c1 in ys:  # horizontal corridors end in the west and east walls
        m = _snap((c1 - c0 - ENTRANCE) / 2)
        out += [((x0, c0 + m, x0 + WALL, c1 - m), True), ((x1 - WALL, c0 + m, x1, c1 - m), True)]
    keep = rng.random(len(out)) < 0.6
    # At least one way in from the north or west (start) and out to the south or east (goal).
    near_start = [k for k, (r, v) in enumerate(out) if (not v and r[1] > y0) or (v and r[0] == x0)]
    near_goal = [k for k in range(len(out)) if k not in near_start]
    for group in (near_start, near_goal):
        if group and not keep[group].any():
            keep[group[int(rng.integers(len(group)))]] = True
    return [o for o, k in zip(out, keep) if k]


def _forest(img: np.ndarray, area: Rect, keep_out: list[tuple[float, float, float]], building: Rect,
            rng: np.random.Generator, resolution: float) -> None:
    """Tree trunks (discs of radius 0.2-0.5 m) with walkable gaps, outside ``building``."""
    ax0, ay0, ax1, ay1 = area
    bx0, by0, bx1, by1 = building
    target = int(((ax1 - ax0) * (ay1 - ay0) - (bx1 - bx0) * (by1 - by0)) / 4.0)
    trees = np.zeros((0, 3))
    for _ in range(target * 30):
        if len(trees) >= target:
            break
        r = float(rng.uniform(0.2, 0.5))
        x = float(rng.uniform(ax0 + r + TREE_GAP, ax1 - r - TREE_GAP))
        y = float(rng.uniform(ay0 + r + TREE_GAP, ay1 - r - TREE_GAP))
        m = r + TREE_GAP
        if bx0 - m < x < bx1 + m and by0 - m < y < by1 + m:
            continue
        if any(math.hypot(x - kx, y - ky) < kr + r for kx, ky, kr in keep_out):
            continue
        if len(trees) and (np.hypot(trees[:, 0] - x, trees[:, 1] - y) < trees[:, 2] + r + TREE_GAP).any():
            continue
        trees = np.vstack((trees, (x, y, r)))
    for x, y, r in trees:
        cv2.circle(img, (_px(x, resolution), _px(y, resolution)), max(1, _px(r, resolution)), OBSTACLE_PX, -1)


def office_bitmap(width_m: float = 50.0, height_m: float = 50.0, resolution: float = 0.1, seed: int = 0,
                  forest_m: float = 7.0) -> np.ndarray:
    """An office building in the middle of a forest, inside a boundary wall.

    The building (``width_m - 2 * forest_m`` by ``height_m - 2 * forest_m``) has corridors
    about 2 m wide crossing it from wall to wall, blocks of rooms of varied sizes between
    them (one block is an open hall with pillars), 1 m doors in the room walls (0.2 m thick)
    and several entrances at the corridors' ends. Tree trunks around it leave walkable gaps;
    the corners at :func:`office_start_goal` stay clear.

    Args:
        width_m: the whole map's width [m].
        height_m: the whole map's height [m].
        resolution: image resolution [m/pixel].
        seed: random seed; the same seed gives the same image.
        forest_m: depth of the forest band between the boundary and the building [m].

    Returns:
        ``(round(height_m / resolution), round(width_m / resolution))`` uint8 image, row 0 at the top.
    """
    rng = np.random.default_rng(seed)
    img = np.full((_px(height_m, resolution), _px(width_m, resolution)), FREE_PX, np.uint8)
    frame(img, (0.0, 0.0, width_m, height_m), 0.3, resolution)
    building = (_snap(forest_m), _snap(forest_m), _snap(width_m - forest_m), _snap(height_m - forest_m))
    bx0, by0, bx1, by1 = building
    frame(img, building, WALL, resolution)
    xs = _corridors(bx0 + WALL, bx1 - WALL, rng)
    ys = _corridors(by0 + WALL, by1 - WALL, rng)
    xbands, ybands = _bands(bx0 + WALL, bx1 - WALL, xs), _bands(by0 + WALL, by1 - WALL, ys)
    hall = int(rng.integers(len(xbands) * len(ybands)))
    outside = []
    for k, (xb, yb) in enumerate((xb, yb) for xb in xbands for yb in ybands):
        outside += _block(img, xb, yb, k == hall, rng, resolution)
    keep_out = [(x, y, 2.5) for x, y in office_start_goal(width_m, height_m)]
    for (x0, y0, x1, y1), _ in _entrances(xs, ys, building, rng):
        fill_rect(img, (x0, y0, x1, y1), resolution, FREE_PX)
        keep_out.append(((x0 + x1) / 2, (y0 + y1) / 2, 3.0))
    # A few doors from rooms by the outer wall straight outside.
    for k in rng.permutation(len(outside))[:3]:
        door = _door_at(img, *outside[int(k)], rng, resolution)
        if door is not None:
            keep_out.append(((door[0] + door[2]) / 2, (door[1] + door[3]) / 2, 2.5))
    _forest(img, (0.3, 0.3, width_m - 0.3, height_m - 0.3), keep_out, building, rng, resolution)
    return np.ascontiguousarray(img[::-1])


def tiny_corridor_bitmap(resolution: float = 0.1) -> np.ndarray:
    """A 12 m x 4 m corridor with a side room that has a door at either end.

    The corridor runs along y = 0.2..1.8 m; the room (y = 2.0..3.8 m) opens onto it by 1 m
    doors at x = 1.0..2.0 m and x = 10.0..11.0 m, so it is a detour around the corridor's middle.
    """
    img = np.full((_px(4.0, resolution), _px(12.0, resolution)), FREE_PX, np.uint8)
    frame(img, (0.0, 0.0, 12.0, 4.0), WALL, resolution)
    fill_rect(img, (0.0, 1.8, 12.0, 2.0), resolution)
    for x in (1.0, 10.0):
        fill_rect(img, (x, 1.8, x + DOOR, 2.0), resolution, FREE_PX)
    return np.ascontiguousarray(img[::-1])


def tiny_rooms_bitmap(resolution: float = 0.1) -> np.ndarray:
    """A 16 m x 12 m floor of four 8 m x 6 m rooms, each with a door to both neighbours.

    Doors: south-west/south-east at x = 8, y = 1.6..2.6; south-west/north-west at
    x = 3.6..4.6, y = 6; north-west/north-east at x = 8, y = 8.6..9.6; south-east/north-east
    at x = 13.6..14.6, y = 6 [m].
    """
    img = np.full((_px(12.0, resolution), _px(16.0, resolution)), FREE_PX, np.uint8)
    frame(img, (0.0, 0.0, 16.0, 12.0), WALL, resolution)
    fill_rect(img, (7.8, 0.0, 8.0, 12.0), resolution)
    fill_rect(img, (0.0, 6.0, 16.0, 6.2), resolution)
    doors: List[Rect] = [(7.8, 1.6, 8.0, 2.6), (3.6, 6.0, 4.6, 6.2), (7.8, 8.6, 8.0, 9.6), (13.6, 6.0, 14.6, 6.2)]
    for door in doors:
        fill_rect(img, door, resolution, FREE_PX)
    return np.ascontiguousarray(img[::-1])
