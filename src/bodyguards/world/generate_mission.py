"""Seeded random missions in memory: an office or a cave of random size, start, goal and adversaries.

``generated_mission(seed)`` is the world of the safety bench's mission ``seed``; ``bodyguards run
generated:SEED`` runs the same mission again. The same seed always gives the same mission.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.world.generate import _clearance, bitmap_grid, place_adversaries
from bodyguards.world.generate_cave import cave_bitmap
from bodyguards.world.generate_office import office_bitmap
from bodyguards.world.mission import DEFAULTS, AdversarySpec, Mission

__all__ = ["ADVERSARIES", "describe", "generated_mission", "random_start_goal", "team_size"]

ADVERSARIES = (4, 12)  # fewest and most adversaries of a generated mission
ROBOTS = (1, 3)  # smallest and largest team
OFFICE_SIZE = (30.0, 55.0)  # [m] side lengths of a generated office
CAVE_SIZE = (30.0, 60.0)  # [m] side lengths of a generated cave
RISK_RANGE = 3.0  # [m]
# Adversaries are placed as if their risk range were this much larger, so that a safe route is
# left after the simulator's seeded jitter moves them (bodyguards.sim.runner.JITTER_M).
JITTER_MARGIN = 1.0  # [m]
START_CLEARANCE = 0.8  # [m] start and goal stand at least this far from obstacles
GOAL_SHARE = 0.6  # the goal is at least this share of the farthest walk from the start away
WORLD_TRIES = 5  # worlds drawn before giving up
START_GOAL_TRIES = 4  # starts and goals drawn per world
WORLD_SEED_STEP = 1_000_003  # world seeds of later tries: seed + k * step

Point = Tuple[float, float]


def random_start_goal(grid: core.GridMap, rng: np.random.Generator) -> Tuple[Point, Point]:
    """A random start in the largest open area and a random goal far from it along the floor [m]."""
    ok = _clearance(grid) >= START_CLEARANCE
    free = grid.known_free()
    # The largest connected free area: the sweep from its most open cell reaches all of it.
    clear = np.where(ok, _clearance(grid), 0.0)
    y, x = np.unravel_index(int(np.argmax(clear)), clear.shape)
    reach = np.isfinite(core.distance_field(grid, grid.center_of((int(x), int(y))))) & free & ok
    cells = np.argwhere(reach)  # (row, col)
    if len(cells) < 2:
        raise ValueError("the generated world has no open space for a start and a goal")
    row, col = cells[int(rng.integers(len(cells)))]
    start = grid.center_of((int(col), int(row)))
    dist = np.where(reach, core.distance_field(grid, start), -1.0)
    far = np.argwhere(dist >= GOAL_SHARE * float(dist.max()))
    row, col = far[int(rng.integers(len(far)))]
    return start, grid.center_of((int(col), int(row)))


def team_size(seed: int) -> int:
    """The number of robots of mission ``seed`` (1-3), without generating its world."""
    return int(np.random.default_rng([int(seed), 0x7EA3]).integers(ROBOTS[0], ROBOTS[1] + 1))


def _world(seed: int, rng: np.random.Generator) -> Tuple[str, np.ndarray]:
    if rng.random() < 0.5:
        w, h = (float(round(rng.uniform(*OFFICE_SIZE), 1)) for _ in range(2))
        return "office", office_bitmap(w, h, seed=seed, forest_m=float(round(rng.uniform(4.0, 7.0), 1)))
    w, h = (float(round(rng.uniform(*CAVE_SIZE), 1)) for _ in range(2))
    return "cave", cave_bitmap(w, h, seed=seed, loops=int(rng.integers(3, 9)), spurs=int(rng.integers(2, 9)))


def _adversaries(grid: core.GridMap, seed: int, wanted: int, rng: np.random.Generator
                 ) -> Optional[Tuple[Point, Point, List[Point]]]:
    """Start, goal and as many of ``wanted`` adversaries as fit (at least the fewest); None if none fit."""
    for _ in range(START_GOAL_TRIES):
        start, goal = random_start_goal(grid, rng)
        for count in range(wanted, ADVERSARIES[0] - 1, -1):
            try:
                points = place_adversaries(grid, start, goal, count, seed, risk_range=RISK_RANGE + JITTER_MARGIN,
                                           blocking=min(count, 2), attempts=3)
            except RuntimeError:
                continue
            return start, goal, points
    return None


def generated_mission(seed: int) -> Mission:
    """Mission ``seed`` of the safety bench.

    An office (in a forest) or a cave, each side 30-60 m, a random start and a goal far from it
    along the floor, 4-12 adversaries (risk range 3 m) placed by
    :func:`bodyguards.world.generate.place_adversaries` so that a safe route remains even after
    the simulator's jitter (they are placed with a risk range 1 m larger), and 1-3
    robots; speeds and ranges are the mission defaults. When the adversaries do not fit, fewer
    are placed (never fewer than 4), then another start and goal are drawn, then another world.

    Raises:
        RuntimeError: when no world of the seed fits 4 adversaries (not seen in practice).
    """
    rng = np.random.default_rng([int(seed), 0x5AFE])
    for attempt in range(WORLD_TRIES):
        # A world too small for 4 adversaries (a cave of few tunnels, say) is drawn again.
        kind, bitmap = _world(int(seed) + WORLD_SEED_STEP * attempt, rng)
        grid = bitmap_grid(bitmap)
        wanted = int(rng.integers(ADVERSARIES[0], ADVERSARIES[1] + 1))
        placed = _adversaries(grid, int(seed), wanted, rng)
        if placed is not None:
            return _mission(seed, kind, grid, *placed, team_size(seed))
    raise RuntimeError(f"seed {seed}: no world fits {ADVERSARIES[0]} adversaries in {WORLD_TRIES} tries")


def _mission(seed: int, kind: str, grid: core.GridMap, start: Point, goal: Point, points: List[Point],
             robots: int) -> Mission:
    label = Path(f"generated:{seed}")
    speeds = {key: float(DEFAULTS[key]) for key in ("robot_speed", "turn_rate", "operator_speed", "sensor_range",
                                                    "detection_range", "comm_range", "replan_period", "time_limit")}
    return Mission(
        name=f"generated_{seed}_{kind}", path=label, world_path=label, truth=grid, start=start, goal=goal,
        adversaries=tuple(AdversarySpec(p, RISK_RANGE) for p in points), robots=robots, start_poses=(), **speeds,
    )


def describe(mission: Mission) -> str:
    """One line: name, size, adversaries, team."""
    grid = mission.truth
    return (f"{mission.name}: {grid.width * grid.resolution:.0f} x {grid.height * grid.resolution:.0f} m, "
            f"{len(mission.adversaries)} adversaries, {mission.robots} robot{'s' if mission.robots > 1 else ''}, "
            f"start ({mission.start[0]:g}, {mission.start[1]:g}), goal ({mission.goal[0]:g}, {mission.goal[1]:g}), "
            f"{math.dist(mission.start, mission.goal):.0f} m apart")
