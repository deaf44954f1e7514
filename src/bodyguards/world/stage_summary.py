"""What a loaded Stage world holds, in a few lines: what ``bodyguards check WORLD`` prints."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Tuple

import numpy as np

from bodyguards.world.stage import StageWorld, parse_world
from bodyguards.world.stage_vocabulary import unknown_properties

__all__ = ["grid_lines", "world_summary"]


def grid_lines(grid) -> List[str]:
    """The grid's size and its free area, as :func:`~bodyguards.world.mission.mission_summary` prints them."""
    free_area = float(np.count_nonzero(grid.known_free())) * grid.resolution**2
    return [
        f"grid: {grid.width} x {grid.height} cells at {grid.resolution:g} m "
        f"= {grid.width * grid.resolution:.1f} x {grid.height * grid.resolution:.1f} m, "
        f"origin ({grid.origin[0]:g}, {grid.origin[1]:g})",
        f"free area: {free_area:.1f} m2",
    ]


def _sensor(entry: Dict[str, Any]) -> str:
    parts = [f"{entry['type']} ({entry['kind']})"]
    if "fov" in entry:
        parts.append(f"fov {entry['fov']:g} deg")
    if "samples" in entry:
        parts.append(f"{entry['samples']} samples")
    if "range" in entry:
        parts.append(f"range {entry['range'][0]:g}-{entry['range'][1]:g} m")
    return ", ".join(parts)


def _runs(items: List[str]) -> List[Tuple[str, int]]:
    """Consecutive equal items as ``(item, count)``."""
    runs: List[Tuple[str, int]] = []
    for item in items:
        if runs and runs[-1][0] == item:
            runs[-1] = (item, runs[-1][1] + 1)
        else:
            runs.append((item, 1))
    return runs


def world_summary(world: StageWorld) -> str:
    """Grid, free area, obstacle models, robots with their sensors, and Stage's unused-property warnings.

    Args:
        world: a world from :func:`~bodyguards.world.stage.load_stage_world`.

    Returns:
        Lines of text; warnings name ``file:line``.
    """
    lines = [f"world: {world.path}", *grid_lines(world.grid)]
    kinds: Dict[str, int] = {}
    for model in world.obstacles:
        kinds[model.type] = kinds.get(model.type, 0) + 1
    listed = ", ".join(f"{n} {t}" for t, n in sorted(kinds.items())) or "none"
    lines.append(f"obstacle models: {len(world.obstacles)} ({listed}); "
                 f"solids at or above {world.robot_height:g} m do not block")
    lines.append(f"robots: {len(world.robots)} (start poses in file order)")
    for robot in world.robots:
        x, y, yaw = robot["pose"]
        sx, sy, sz = robot["size"]
        lines.append(f"  - {robot['name']} ({robot['type']}) at ({x:g}, {y:g}) m, {math.degrees(yaw):g} deg, "
                     f"size {sx:g} x {sy:g} x {sz:g} m")
        sensors = [_sensor(r) for r in world.rangers if r.get("owner") == robot["name"]]
        lines += [f"      sensor: {text}" + (f" (x{n})" if n > 1 else "") for text, n in _runs(sensors)]
        lines += [] if sensors else ["      sensor: none"]
    loose = [r for r in world.rangers if r.get("owner") is None]
    lines += [f"  sensor on no robot: {_sensor(r)}" for r in loose]
    for name, prop in unknown_properties(parse_world(world.path)):
        lines.append(f"warning: {prop.path.name}:{prop.line}: '{name}' is not a property Stage reads (ignored)")
    return "\n".join(lines)
