"""``bodyguards bench faults``: the same missions with and without injected faults.

Every world runs seeds ``0 .. --seeds - 1`` with ``--robots`` robots twice, once as the mission
file has it and once with the faults given (by default robot 1 failing at 100 s and 20 % of
exchange attempts lost, the reliability issue's acceptance run), on the Table I harness's executor
(``DIR/runs.csv``, resumable). Printed per world: the runs, how many reached the goal and how
many had a safety violation, with and without the faults; the mean reach time of the successful
runs of each; and the slow-down the faults cost. Then every run with faults that did not succeed,
with its status and the ``bodyguards run`` command that replays it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import Counter
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

from bodyguards.bench.runs import is_success, row_key, world_label, world_path
from bodyguards.bench.runs_csv import RunsFile
from bodyguards.bench.sweep import RunSpec, print_figures, sweep_command
from bodyguards.world.faults import RobotFailure

DEFAULT_FAILURE = RobotFailure(1, 100.0)
DEFAULT_PACKET_LOSS = 0.2


def fault_overrides(failure: Optional[RobotFailure], packet_loss: float, pose_noise: float = 0.0
                    ) -> Dict[str, float]:
    """The run overrides (:data:`bodyguards.bench.runs.FAULT_OVERRIDES`) of these faults."""
    out: Dict[str, float] = {"packet_loss": float(packet_loss)}
    if failure is not None:
        out.update(fail_robot=float(failure.robot), fail_time=float(failure.time))
    if pose_noise > 0:
        out["pose_noise"] = float(pose_noise)
    return out


def faults_specs(worlds: Sequence[str], method: str, robots: int, seeds: int,
                 faults: Mapping[str, float]) -> List[RunSpec]:
    """Each world and seed twice: without (no overrides) and with ``faults``."""
    return [RunSpec.make(world, method, robots, seed, overrides)
            for world in worlds for seed in range(seeds) for overrides in (None, faults)]


def replay_command(world: str, method: str, robots: int, seed: int, faults: Mapping[str, float]) -> str:
    """The ``bodyguards run`` command of one run with ``faults``."""
    text = f"bodyguards run {world_path(world)} --method {method} --robots {robots} --seed {seed}"
    if "fail_robot" in faults:
        text += f" --fail {int(faults['fail_robot'])}@{faults['fail_time']:g}"
    text += f" --packet-loss {faults['packet_loss']:g}"
    if "pose_noise" in faults:
        text += f" --pose-noise {faults['pose_noise']:g}"
    return text


def _mean_reach(rows: Sequence[Mapping[str, Any]]) -> Optional[float]:
    times = [float(r["reach_time_s"]) for r in rows if is_success(r)]
    return statistics.fmean(times) if times else None


def tally(rows: Sequence[Mapping[str, Any]], specs: Sequence[RunSpec]) -> Dict[str, Dict[str, Any]]:
    """Per world: runs, reached, violations and mean reach time without and with faults, the slow-down.

    ``slowdown`` compares the mean reach times over the seeds that succeeded both ways, so that a
    seed lost to the faults does not make them look cheaper; None when there is no such seed.
    """
    wanted = {spec.key(): spec for spec in specs}
    by_key = {row_key(r): r for r in rows if row_key(r) in wanted}
    out: Dict[str, Dict[str, Any]] = {}
    for world in dict.fromkeys(spec.world for spec in specs):
        label = world_label(world)
        entry: Dict[str, Any] = {}
        paired = {}
        for case, with_faults in (("without", False), ("with", True)):
            chosen = [by_key[s.key()] for s in specs
                      if s.world == world and bool(s.overrides) == with_faults and s.key() in by_key]
            paired[case] = {int(r["seed"]): r for r in chosen}
            entry[case] = {
                "runs": len(chosen),
                "reached": sum(r.get("status") == "reached" for r in chosen),
                "violations": sum(int(r.get("safety_violations") or 0) > 0 for r in chosen),
                "mean_reach_time_s": _mean_reach(chosen),
                "failed_seeds": sorted(int(r["seed"]) for r in chosen if not is_success(r)),
                "statuses": dict(sorted(Counter(str(r.get("status")) for r in chosen).items())),
            }
        both = [s for s in paired["with"] if s in paired["without"]
                and is_success(paired["with"][s]) and is_success(paired["without"][s])]
        if both:
            slow = statistics.fmean(float(paired["with"][s]["reach_time_s"]) for s in both)
            base = statistics.fmean(float(paired["without"][s]["reach_time_s"]) for s in both)
            entry["slowdown"] = slow / base - 1.0
        else:
            entry["slowdown"] = None
        entry["paired_seeds"] = len(both)
        out[label] = entry
    return out


def format_tally(stats: Mapping[str, Mapping[str, Any]], rows: Sequence[Mapping[str, Any]], specs: Sequence[RunSpec],
                 faults: Mapping[str, float]) -> str:
    """The bench's text report: one line per world, then one per run with faults that failed."""
    def seconds(value: Optional[float]) -> str:
        return "--" if value is None else f"{value:.0f}"

    lines = [f"{'world':<10} {'runs':>5} {'reached':>15} {'violations':>15} {'reach T. [s]':>15} {'slow-down':>10}",
             f"{'':<10} {'':>5} {'w/o / with':>15} {'w/o / with':>15} {'w/o / with':>15}"]
    for world, s in stats.items():
        without, with_ = s["without"], s["with"]
        slow = "--" if s["slowdown"] is None else f"{s['slowdown']:+.0%}"
        lines.append(f"{world:<10} {with_['runs']:>5} {without['reached']:>7} / {with_['reached']:<5} "
                     f"{without['violations']:>7} / {with_['violations']:<5} "
                     f"{seconds(without['mean_reach_time_s']):>7} / {seconds(with_['mean_reach_time_s']):<5} "
                     f"{slow:>10}")
    by_key = {row_key(r): r for r in rows}
    for spec in specs:
        row = by_key.get(spec.key())
        if spec.overrides and row is not None and not is_success(row):
            lines.append(f"  {world_label(spec.world)} seed {spec.seed}: {row['status']}, "
                         f"{int(row.get('safety_violations') or 0)} violations -- "
                         f"{replay_command(spec.world, spec.method, spec.robots, spec.seed, faults)}")
    return "\n".join(lines)


def add_parser(suites) -> argparse.ArgumentParser:
    """Adds ``bench faults`` to the ``bench`` sub-commands."""
    from bodyguards.bench.options import add_sweep_arguments, comma_list, failure, metres, positive_int, probability

    p = suites.add_parser("faults", help="the same missions with and without injected faults: success, slow-down")
    p.add_argument("--worlds", type=comma_list, default=["office", "cave"],
                   help="world names in worlds/ or mission YAML paths (default office,cave)")
    p.add_argument("--method", default="bodyguards", help="method name (default bodyguards)")
    p.add_argument("--robots", type=positive_int, default=3, help="team size (default 3)")
    p.add_argument("--fail", type=failure, default=DEFAULT_FAILURE, metavar="ROBOT@TIME",
                   help="the robot that fails and when [s] (default 1@100)")
    p.add_argument("--no-failure", action="store_true", help="no robot fails (packet loss and pose noise only)")
    p.add_argument("--packet-loss", type=probability, default=DEFAULT_PACKET_LOSS, metavar="P",
                   help=f"probability that one exchange attempt is lost (default {DEFAULT_PACKET_LOSS:g})")
    p.add_argument("--pose-noise", type=metres, default=0.0, metavar="M", help="pose error bound [m] (default 0)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    add_sweep_arguments(p, seeds=10, out="results/faults")
    return p


def main(args) -> int:
    """Runs (or resumes) the bench and prints its figures; the exit status is the sweep's."""
    from bodyguards.bench.options import check_methods, check_worlds

    methods = check_methods([args.method])
    worlds = check_worlds(args.worlds)
    if methods is None or worlds is None:
        return 2
    failure = None if args.no_failure else args.fail
    if failure is not None and failure.robot >= args.robots:
        print(f"error: --fail: robot {failure.robot} is not in a team of {args.robots} (robots 0..{args.robots - 1})",
              file=sys.stderr)
        return 2
    faults = fault_overrides(failure, args.packet_loss, args.pose_noise)
    specs = faults_specs(worlds, methods[0], args.robots, args.seeds, faults)
    runs = RunsFile(Path(args.out) / "runs.csv")
    report = sweep_command(specs, runs, args.workers, args.scheduler, progress=not args.json)
    if report is None:
        return 1
    rows = runs.load()
    stats = tally(rows, specs)
    return print_figures(stats, lambda: format_tally(stats, rows, specs, faults), report, runs, args.json)
