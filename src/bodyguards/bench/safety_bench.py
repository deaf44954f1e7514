"""``bodyguards bench safety``: the safety invariant (``eq:safety``) over many generated missions.

Mission ``seed`` is :func:`bodyguards.world.generate_mission.generated_mission` of that seed
(an office or a cave of random size, random start and goal, 4-12 adversaries, 1-3 robots),
run with jitter seed ``seed``. Every method runs missions ``--first-seed`` ..
``--first-seed + --missions - 1`` on the Table I harness's executor (a local process pool or a
Dask cluster); ``DIR/runs.csv`` holds one row per run and a repeated command resumes. A
mission ends ``violated`` at the operator's first safety violation (``SimConfig.end_on_violation``):
the bench counts missions with any violation, and a caught operator running on to the time limit
would change no figure but cost most of the bench's time. The
command prints, per method, the missions run, those that reached the goal, those with any
safety violation, the count of each final status, and every mission that did not succeed with
its status and the ``bodyguards run`` command that replays it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections import Counter
from functools import lru_cache
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

from bodyguards.bench.runs import flatten_summary, is_success, row_key, run_key
from bodyguards.bench.runs_csv import RunsFile
from bodyguards.bench.sweep import RunSpec, print_figures, sweep_command

DEFAULT_METHODS = ("bodyguards", "nprz")
WORLD_PREFIX = "generated:"


def mission_world(seed: int) -> str:
    """The ``world`` of mission ``seed`` (also the mission argument of ``bodyguards run``)."""
    return f"{WORLD_PREFIX}{int(seed)}"


@lru_cache(maxsize=8)
def _mission(seed: int):
    from bodyguards.world.generate_mission import generated_mission

    return generated_mission(seed)


def safety_task(world: str, method: str, robots: int, seed: int,
                overrides: Optional[Mapping[str, float]] = None) -> Dict[str, Any]:
    """Runs generated mission ``seed`` with ``method`` and ``robots`` robots; returns its row.

    The signature is :func:`bodyguards.bench.runs.run_task`'s, so that the sweep runs it on a
    process pool or a Dask cluster alike.

    Args:
        world: ``generated:<seed>``, naming the same seed as ``seed``.
        method: a name in :data:`bodyguards.strategy.registry.METHODS`.
        robots: team size.
        seed: mission and jitter seed.
        overrides: at most ``{"time_limit": seconds}``, a shorter simulated time limit.

    Returns:
        Key columns, ``success``, the mission's description and every ``summary.json`` field.

    Raises:
        ValueError: ``world`` does not match ``seed``, an override other than ``time_limit``, or an
            unknown method.
    """
    from bodyguards.sim.config import SimConfig
    from bodyguards.sim.metrics import summary
    from bodyguards.sim.runner import build_simulation
    from bodyguards.strategy.registry import METHODS
    from bodyguards.world.generate_mission import describe

    if world != mission_world(seed):
        raise ValueError(f"world {world!r} is not {mission_world(seed)!r}")
    overrides = dict(overrides or {})
    if set(overrides) - {"time_limit"}:
        raise ValueError(f"generated missions take only a time_limit override, got {sorted(overrides)}")
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (known: {', '.join(sorted(METHODS))})")
    mission = _mission(int(seed))
    if overrides:
        mission = dataclasses.replace(mission, time_limit=float(overrides["time_limit"]))
    config = SimConfig(time_limit=mission.time_limit, end_on_violation=True)
    sim = build_simulation(mission, METHODS[method](), seed=int(seed), robots=int(robots), config=config)
    t0 = time.perf_counter()
    sim.run()
    result = summary(sim, time.perf_counter() - t0)
    row: Dict[str, Any] = dict(zip(("world", "method", "robots", "seed", "overrides"),
                                   run_key(world, method, robots, seed, overrides)))
    row["success"] = int(is_success(result))
    row["mission"] = describe(mission)
    row["adversaries"] = len(mission.adversaries)
    row.update(flatten_summary(result))
    return row


def safety_specs(missions: int, methods: Sequence[str], first_seed: int = 0,
                 robots: Optional[int] = None, time_limit: Optional[float] = None) -> List[RunSpec]:
    """The runs of the bench: every method on missions ``first_seed`` .. ``first_seed + missions - 1``.

    Args:
        missions: how many missions.
        methods: method names.
        first_seed: seed of the first mission.
        robots: team size of every mission (default: each mission's own, 1-3).
        time_limit: simulated time limit of every mission [s] (default the missions' own).
    """
    from bodyguards.world.generate_mission import team_size

    seeds = range(first_seed, first_seed + missions)
    overrides = {"time_limit": float(time_limit)} if time_limit is not None else None
    return [RunSpec.make(mission_world(s), m, robots if robots is not None else team_size(s), s, overrides)
            for s in seeds for m in methods]


def replay_command(row: Mapping[str, Any], robots_given: bool = False) -> str:
    """The ``bodyguards run`` command that runs ``row``'s mission again."""
    seed = int(row["seed"])
    text = f"bodyguards run {mission_world(seed)} --seed {seed} --method {row['method']} --end-on-violation"
    overrides = row.get("overrides")
    overrides = json.loads(overrides) if isinstance(overrides, str) and overrides else (overrides or {})
    if "time_limit" in overrides:
        text += f" --time-limit {overrides['time_limit']:g}"
    return text + (f" --robots {int(row['robots'])}" if robots_given else "")


def tally(rows: Sequence[Mapping[str, Any]], specs: Sequence[RunSpec]) -> Dict[str, Dict[str, Any]]:
    """Per method: missions, reached, missions with any violation, failed seeds, status counts.

    Only the rows of ``specs`` count. A mission failed when it did not reach the goal or had a
    safety violation; ``violation_seeds`` are those with a violation.
    """
    wanted = {spec.key(): spec for spec in specs}
    out: Dict[str, Dict[str, Any]] = {}
    for method in dict.fromkeys(spec.method for spec in specs):
        out[method] = {"missions": 0, "reached": 0, "violations": 0, "failed_seeds": [], "violation_seeds": [],
                       "statuses": {}}
    statuses: Dict[str, Counter] = {method: Counter() for method in out}
    for row in sorted(rows, key=lambda r: int(r["seed"])):
        if row_key(row) not in wanted:
            continue
        entry = out[str(row["method"])]
        entry["missions"] += 1
        entry["reached"] += row.get("status") == "reached"
        violated = int(row.get("safety_violations") or 0) > 0
        entry["violations"] += violated
        if violated:
            entry["violation_seeds"].append(int(row["seed"]))
        if not is_success(row):
            entry["failed_seeds"].append(int(row["seed"]))
        statuses[str(row["method"])][str(row.get("status"))] += 1
    for method, counts in statuses.items():
        out[method]["statuses"] = dict(sorted(counts.items()))
    return out


def format_tally(stats: Mapping[str, Mapping[str, Any]], rows: Sequence[Mapping[str, Any]],
                 robots_given: bool = False) -> str:
    """The bench's text report: one line per method, then one per failed mission."""
    lines = [f"{'method':<14} {'missions':>8} {'reached':>8} {'success':>8} {'violations':>10}  statuses"]
    for method, s in stats.items():
        rate = f"{s['reached'] / s['missions']:.1%}" if s["missions"] else "--"
        counts = ", ".join(f"{k} {v}" for k, v in s["statuses"].items())
        lines.append(f"{method:<14} {s['missions']:>8} {s['reached']:>8} {rate:>8} {s['violations']:>10}  {counts}")
    by_key = {(str(r["method"]), int(r["seed"])): r for r in rows}
    for method, s in stats.items():
        for seed in s["failed_seeds"]:
            row = by_key[(method, seed)]
            lines.append(f"  {method} seed {seed}: {row['status']}, {int(row.get('safety_violations') or 0)} "
                         f"violations{_progress(row)}, {row.get('mission')} -- {replay_command(row, robots_given)}")
    return "\n".join(lines)


def _progress(row: Mapping[str, Any]) -> str:
    """How far a mission that did not succeed got: what the robots explored, what the operator knew."""
    try:
        explored = float(row["explored_fraction"])
        known = float(row["operator_received_area_m2"])
    except (KeyError, TypeError, ValueError):
        return ""
    return f", robots explored {explored:.0%}, the operator knew {known:.0f} m2 at {float(row['sim_time_s']):.0f} s"


def add_parser(suites) -> argparse.ArgumentParser:
    """Adds ``bench safety`` to the ``bench`` sub-commands."""
    from bodyguards.bench.options import comma_list
    from bodyguards.bench.options import positive_int as positive

    p = suites.add_parser("safety", help="the safety invariant over N generated missions (offices and caves)")
    p.add_argument("--missions", type=positive, default=100, help="missions to run per method (default 100)")
    p.add_argument("--first-seed", type=int, default=0, help="seed of the first mission (default 0)")
    p.add_argument("--methods", type=comma_list, default=list(DEFAULT_METHODS),
                   help=f"comma-separated method names (default {','.join(DEFAULT_METHODS)})")
    p.add_argument("--robots", type=positive, default=None, help="team size of every mission (default: 1-3 by seed)")
    p.add_argument("--time-limit", type=float, default=None,
                   help="simulated time limit of every mission [s] (default: the missions' 3600 s)")
    p.add_argument("--workers", type=positive, default=None, help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask cluster at this scheduler address instead (e.g. tcp://host:8786)")
    p.add_argument("--out", default="results/safety", help="output folder of runs.csv (default results/safety)")
    p.add_argument("--json", action="store_true",
                   help='print {"<method>": {"missions", "reached", "violations", "failed_seeds", ...}}')
    return p


def main(args) -> int:
    """Runs (or resumes) the bench and prints its figures; the exit status is the sweep's."""
    from bodyguards.bench.options import check_methods

    methods = check_methods(args.methods)
    if methods is None:
        return 2
    if args.time_limit is not None and not args.time_limit > 0:
        print(f"error: --time-limit: must be > 0, got {args.time_limit:g}", file=sys.stderr)
        return 2
    specs = safety_specs(args.missions, methods, args.first_seed, args.robots, args.time_limit)
    runs = RunsFile(Path(args.out) / "runs.csv")
    report = sweep_command(specs, runs, args.workers, args.scheduler, task=safety_task, progress=not args.json)
    if report is None:
        return 1
    rows = runs.load()
    stats = tally(rows, specs)
    return print_figures(stats, lambda: format_tally(stats, rows, args.robots is not None), report, runs, args.json)
