"""One benchmark run: a mission, a method, a team size, a seed, parameter overrides -> one CSV row.

:func:`run_task` is the unit of work of every experiment sweep. It is a pure top-level function of
plain arguments (picklable, no shared state but a per-process mission cache), so the process pool
and a Dask cluster run exactly the same code.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from functools import lru_cache
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple

WORLDS_DIR = Path(__file__).resolve().parents[3] / "worlds"

KEY_COLUMNS = ("world", "method", "robots", "seed", "overrides")
# Planner kinds the simulator times for every method; other kinds are strategy-specific.
ENGINE_TIMINGS = ("robot_cycle", "operator")
TIMING_STATS = ("p50", "p95", "calls")
# Mission fields a sweep may override (see bodyguards.world.mission.Mission).
OVERRIDABLE = ("robot_speed", "turn_rate", "operator_speed", "sensor_range", "detection_range", "comm_range",
               "replan_period", "time_limit")
# Faults a sweep may inject in place of the mission's (bodyguards.world.faults): values >= 0;
# ``fail_robot`` (an index) and ``fail_time`` [s] go together and make one robot fail.
FAULT_OVERRIDES = ("packet_loss", "pose_noise", "range_noise", "fail_robot", "fail_time")
# Simulator settings a sweep may change (bodyguards.sim.config.SimConfig): the link model by
# name ("ideal", "packets") and a packet's latency [s].
SIM_OVERRIDES = ("link", "latency")

RunKey = Tuple[str, str, int, int, str]


def world_path(world: str) -> Path:
    """The mission file of ``world``: a path to a mission YAML, or a name in the repository's ``worlds/``."""
    if world.endswith((".yaml", ".yml")):
        return Path(world).expanduser().resolve()
    return WORLDS_DIR / f"{world}.yaml"


def world_label(world: str) -> str:
    """The name a world goes by in tables and CSV files: the mission file's stem."""
    return world_path(world).stem


def overrides_text(overrides: Optional[Mapping[str, Any]]) -> str:
    """Canonical JSON of parameter overrides (``""`` for none), the ``overrides`` column.

    Values are numbers, except the link model's name (``link``), which stays a string.
    """
    if not overrides:
        return ""
    return json.dumps({k: v if isinstance(v, str) else float(v) for k, v in sorted(overrides.items())},
                      sort_keys=True)


def run_key(world: str, method: str, robots: int, seed: int, overrides: Optional[Mapping[str, float]]) -> RunKey:
    """What identifies a run in ``runs.csv`` (resume skips runs whose key is already there)."""
    return (world_label(world), method, int(robots), int(seed), overrides_text(overrides))


def row_key(row: Mapping[str, Any]) -> RunKey:
    """The :func:`run_key` of a row read back from ``runs.csv``."""
    overrides = row.get("overrides")
    text = overrides_text(overrides) if isinstance(overrides, dict) else (overrides or "")
    return (str(row["world"]), str(row["method"]), int(row["robots"]), int(row["seed"]), text)


def is_success(row: Mapping[str, Any]) -> bool:
    """A run succeeds when the operator reached the goal with zero safety violations."""
    return row.get("status") == "reached" and int(row.get("safety_violations") or 0) == 0


@lru_cache(maxsize=16)
def _mission(path: str):
    from bodyguards.world.mission import load_mission

    return load_mission(path)


def _strategy(method: str):
    from bodyguards.strategy.registry import METHODS

    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (known: {', '.join(sorted(METHODS))})")
    return METHODS[method]()


def run_task(world: str, method: str, robots: int, seed: int,
             overrides: Optional[Mapping[str, Any]] = None, end_on_violation: bool = False) -> Dict[str, Any]:
    """Runs one mission to its end (goal, unreachable, or the mission's own ``time_limit``).

    Args:
        world: a mission YAML path, or the name of one in ``worlds/`` (``office``, ``cave``, ...).
        method: a name in :data:`bodyguards.strategy.registry.METHODS`.
        robots: team size.
        seed: jitter seed of adversaries and robot starts.
        overrides: mission fields to replace (``robot_speed``, ``operator_speed``, ``comm_range``, ...),
            faults to inject in place of the mission's (:data:`FAULT_OVERRIDES`), and the
            link model with its latency (:data:`SIM_OVERRIDES`; default the ideal link).
        end_on_violation: end the run ``violated`` at the operator's first safety violation
            (``SimConfig.end_on_violation``): it can no longer succeed.

    Returns:
        The run's row: key columns, ``success``, then every ``summary.json`` field, flattened.

    Raises:
        ValueError: unknown method or override, or a mission the simulator rejects.
    """
    from bodyguards.sim.metrics import summary
    from bodyguards.sim.runner import build_simulation

    given = dict(overrides or {})
    overrides = {k: v for k, v in given.items() if k not in FAULT_OVERRIDES + SIM_OVERRIDES}
    faults = {k: float(v) for k, v in given.items() if k in FAULT_OVERRIDES}
    link = {k: v for k, v in given.items() if k in SIM_OVERRIDES}
    unknown = sorted(set(overrides) - set(OVERRIDABLE))
    if unknown:
        raise ValueError(f"cannot override {', '.join(unknown)} "
                         f"(allowed: {', '.join(OVERRIDABLE + FAULT_OVERRIDES + SIM_OVERRIDES)})")
    bad = sorted(k for k, v in overrides.items() if not float(v) > 0)
    if bad:
        raise ValueError(f"overrides must be > 0: {', '.join(f'{k}={overrides[k]}' for k in bad)}")
    mission = _mission(str(world_path(world)))
    if overrides:
        mission = dataclasses.replace(mission, **{k: float(v) for k, v in overrides.items()})
    from bodyguards.sim.config import SimConfig

    config = None
    if end_on_violation or link:
        config = SimConfig(time_limit=mission.time_limit, end_on_violation=end_on_violation,
                           link=str(link.get("link", SimConfig.link)),
                           latency=float(link.get("latency", SimConfig.latency)))
    sim = build_simulation(mission, _strategy(method), seed=seed, robots=robots, config=config,
                           faults=fault_spec(mission.faults, faults) if faults else None)
    t0 = time.perf_counter()
    sim.run()
    result = summary(sim, time.perf_counter() - t0)
    row: Dict[str, Any] = dict(zip(KEY_COLUMNS, run_key(world, method, robots, seed, given)))
    row["success"] = int(is_success(result))
    row.update(flatten_summary(result))
    return row


def fault_spec(mission_faults, faults: Mapping[str, float]):
    """The mission's :class:`~bodyguards.world.faults.FaultSpec` with fault overrides in place.

    Raises:
        ValueError: ``fail_robot`` without ``fail_time`` (or the reverse), or a value out of range.
    """
    from bodyguards.world.faults import RobotFailure, with_overrides

    if ("fail_robot" in faults) != ("fail_time" in faults):
        raise ValueError("fail_robot and fail_time: give both or neither")
    failures = None
    if "fail_robot" in faults:
        robot = faults["fail_robot"]
        if robot != int(robot):
            raise ValueError(f"fail_robot: expected a robot index, got {robot:g}")
        failures = (RobotFailure(int(robot), faults["fail_time"]),)
    return with_overrides(mission_faults, failures, faults.get("packet_loss"), faults.get("pose_noise"),
                          faults.get("range_noise"))


def flatten_summary(result: Mapping[str, Any]) -> Dict[str, Any]:
    """``summary.json`` as flat CSV cells.

    ``method`` (the strategy's own name) becomes ``strategy`` and ``robots`` is dropped (the key
    columns hold both). ``planning_ms`` becomes ``planning_ms_<kind>_<p50|p95|calls>`` for the
    planner kinds the simulator times for every method, and JSON in ``planning_ms_other`` for the
    strategy-specific kinds, so every method has the same columns. Other lists and dicts are JSON.
    """
    flat: Dict[str, Any] = {}
    for name, value in result.items():
        if name == "robots":
            continue
        if name == "method":
            flat["strategy"] = value
        elif name == "planning_ms":
            flat.update(_flatten_timings(value))
        elif isinstance(value, (list, tuple, dict)):
            flat[name] = json.dumps(value, sort_keys=True)
        elif isinstance(value, float) and not math.isfinite(value):
            flat[name] = repr(value)
        else:
            flat[name] = value
    return flat


def _flatten_timings(timings: Mapping[str, Mapping[str, float]]) -> Dict[str, Any]:
    flat: Dict[str, Any] = {}
    for kind in ENGINE_TIMINGS:
        stats = timings.get(kind, {})
        for stat in TIMING_STATS:
            flat[f"planning_ms_{kind}_{stat}"] = stats.get(stat)
    other = {k: v for k, v in timings.items() if k not in ENGINE_TIMINGS}
    flat["planning_ms_other"] = json.dumps(other, sort_keys=True)
    return flat
