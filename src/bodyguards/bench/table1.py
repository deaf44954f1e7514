"""``bodyguards bench table1``: the paper's Table I (tab:comparison) on the embedded simulator.

Every method runs every world with each team size (Case1: 1 robot, Case2: 2 robots) and every
seed. ``DIR/runs.csv`` holds one row per run (resumable); ``DIR/table1.md`` is laid out like
Table I: find time, reach time and operator distance per case (mean over successful runs, ``--``
where none succeeded), plus success and safety-violation columns, best per scenario in bold. A
second table tells the methods apart on paired seeds (:func:`statistics_markdown`).
"""

from __future__ import annotations

import json
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from bodyguards.bench.paired import paired_difference
from bodyguards.bench.runs import is_success, row_key, run_task, world_label
from bodyguards.bench.runs_csv import RunsFile
from bodyguards.bench.sweep import RunSpec, format_report, plural, sweep_command, sweep_status
from bodyguards.sim.config import SimConfig

DISPLAY_NAMES = {"bodyguards": "Ours", "tare": "TARE", "poi": "POI", "fsmp": "FSMP", "etc": "ETC",
                 "etc-literal": "ETC-literal", "ttc": "TTC", "nprz": "N-PRZ"}
REFERENCE_METHOD = "bodyguards"  # paired differences are taken to this method
STALL_S = 120.0  # a run stalls when the operator once stood still this long short of the goal [s]
# (summary field, column title, digits): means over successful runs, smaller is better.
METRICS = (("find_time_s", "Find T. (s)", 0), ("reach_time_s", "Reach T. (s)", 0),
           ("operator_distance_m", "Op. Dist. (m)", 0))


@dataclass(frozen=True)
class CellStats:
    """One method's runs on one world with one team size.

    Attributes:
        runs: runs recorded.
        successes: runs that reached the goal with zero safety violations.
        means: metric field -> mean over successful runs (absent when none succeeded).
        violations: mean safety violations per run (None without runs).
    """

    runs: int
    successes: int
    means: Mapping[str, float]
    violations: Optional[float]


def table1_task(world: str, method: str, robots: int, seed: int,
                overrides: Optional[Mapping[str, float]] = None) -> Dict[str, Any]:
    """:func:`~bodyguards.bench.runs.run_task` ended at the first safety violation.

    The table counts only successful runs (reached, zero violations), so a run that violated
    can no longer count and need not go on to its time limit (N-PRZ, caught, ran 3600 s).
    """
    return run_task(world, method, robots, seed, overrides, end_on_violation=True)


def table1_specs(worlds: Sequence[str], methods: Sequence[str], robots: Sequence[int], seeds: int,
                 link: str = SimConfig.link, latency: float = SimConfig.latency) -> List[RunSpec]:
    """Every run of the table: worlds x team sizes x methods x seeds ``0..seeds-1``.

    Runs on the ideal link carry no override (their keys are those of earlier ``runs.csv``
    files); any other link model is the run's ``link`` and ``latency`` overrides.
    """
    default = link == SimConfig.link and latency == SimConfig.latency
    overrides = {} if default else {"link": link, "latency": float(latency)}
    return [RunSpec.make(w, m, r, s, overrides) for w in worlds for r in robots for m in methods
            for s in range(seeds)]


def cell_stats(rows: Sequence[Mapping[str, Any]]) -> CellStats:
    """Success count, metric means over successful runs and mean violations of ``rows``."""
    good = [row for row in rows if is_success(row)]
    means = {}
    for name, _, _ in METRICS:
        values = [float(row[name]) for row in good if row.get(name) is not None]
        if values:
            means[name] = statistics.fmean(values)
    violations = statistics.fmean(float(row.get("safety_violations") or 0) for row in rows) if rows else None
    return CellStats(len(rows), len(good), means, violations)


def table1_markdown(rows: Sequence[Mapping[str, Any]], specs: Sequence[RunSpec]) -> str:
    """Table I in Markdown from the ``runs.csv`` rows of ``specs`` (other rows are ignored)."""
    wanted = {spec.key() for spec in specs}
    worlds = _unique(world_label(spec.world) for spec in specs)
    methods = _unique(spec.method for spec in specs)
    teams = sorted({spec.robots for spec in specs})
    seeds = len({spec.seed for spec in specs})
    groups: Dict[Tuple[str, str, int], List[Mapping[str, Any]]] = {}
    for row in rows:
        key = row_key(row)
        if key in wanted:
            groups.setdefault(key[:3], []).append(row)
    cases = [f"Case{i + 1}" for i in range(len(teams))]
    header = ["Scenario", "Method"]
    header += [f"{title} {case}" for _, title, _ in METRICS for case in cases]
    header += [f"Success {case}" for case in cases] + [f"Safety viol. {case}" for case in cases]
    lines = [f"# Table I: comparison of methods (mean over successful runs, {plural(seeds, 'seed')})", "",
             "| " + " | ".join(header) + " |", "|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|"]
    for world in worlds:
        stats = {(m, r): cell_stats(groups.get((world, m, r), [])) for m in methods for r in teams}
        columns = _columns(stats, methods, teams)
        for i, method in enumerate(methods):
            scenario = f"**{world.replace('_', ' ').title()}**" if i == 0 else ""
            lines.append("| " + " | ".join([scenario, DISPLAY_NAMES.get(method, method)] + [c[i] for c in columns])
                         + " |")
    legend = ", ".join(f"{case}: {plural(n, 'robot')}" for case, n in zip(cases, teams))
    lines += ["", f"{legend}. Success: successful runs / runs (the operator reached the goal with zero safety "
              "violations). Safety viol.: mean per run of entries into a true risk region or outside the "
              "operator's known free space, up to the first (a run ends at its first violation: it can no longer "
              "succeed). `--`: no successful run. Best value per scenario and column in bold."]
    return "\n".join(lines) + "\n"


def statistics_markdown(rows: Sequence[Mapping[str, Any]], specs: Sequence[RunSpec]) -> str:
    """Per world, team size and method: what it takes to tell the methods apart.

    Runs, successes, mean violations per run, mean and median reach time (successful runs), the
    paired difference of reach time to BodyGuards with its bootstrap 95 % interval (seeds both
    succeeded on), the stall rate (runs in which the operator once stood still over
    :data:`STALL_S` short of the goal), the operator's distance over the shortest safe path
    (mean ratio, successful runs), the mean find time, and the share of return events the
    return optimisation triggered.
    """
    wanted = {spec.key() for spec in specs}
    groups: Dict[Tuple[str, str, int], List[Mapping[str, Any]]] = {}
    for row in rows:
        key = row_key(row)
        if key in wanted:
            groups.setdefault(key[:3], []).append(row)
    worlds = _unique(world_label(spec.world) for spec in specs)
    methods = _unique(spec.method for spec in specs)
    teams = sorted({spec.robots for spec in specs})
    header = ["World", "Robots", "Method", "Runs", "Success", "Viol.", "Reach mean (s)", "Reach median (s)",
              f"Δ reach vs {DISPLAY_NAMES[REFERENCE_METHOD]} [95 % CI] (pairs)", "Stall rate",
              "Op. dist. / shortest", "Op. backtrack (m)", "Find mean (s)", "Returns by optimisation"]
    lines = ["## Paired statistics", "", "| " + " | ".join(header) + " |",
             "|" + "|".join(["---"] * 3 + ["---:"] * (len(header) - 3)) + "|"]
    for world in worlds:
        for r in teams:
            reference = _reach_by_seed(groups.get((world, REFERENCE_METHOD, r), []))
            for method in methods:
                group = groups.get((world, method, r), [])
                cells = [world, str(r), DISPLAY_NAMES.get(method, method), *_statistics_cells(group, method, reference)]
                lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"Δ: mean over seeds both reached of (method - {DISPLAY_NAMES[REFERENCE_METHOD]}) reach time, "
              "percentile bootstrap 95 % interval; negative is faster than "
              f"{DISPLAY_NAMES[REFERENCE_METHOD]}. Stall: the operator stood still over {STALL_S:.0f} s at once. "
              "Op. backtrack: how far the operator walked away from the goal (`operator_backtrack_m`). "
              "Returns by optimisation: return events the return optimisation sent a robot to, of all "
              "return events (the rest: other rules, or robots that came by). A run ends at its first safety "
              "violation: its stalls, returns and violations count up to it."]
    return "\n".join(lines) + "\n"


def _reach_by_seed(rows: Sequence[Mapping[str, Any]]) -> Dict[int, float]:
    return {int(row["seed"]): float(row["reach_time_s"]) for row in rows
            if is_success(row) and row.get("reach_time_s") is not None}


def _statistics_cells(rows: Sequence[Mapping[str, Any]], method: str, reference: Mapping[int, float]) -> List[str]:
    if not rows:
        return ["0"] + ["--"] * 10
    good = [row for row in rows if is_success(row)]
    reach = [float(row["reach_time_s"]) for row in good if row.get("reach_time_s") is not None]
    violations = statistics.fmean(float(row.get("safety_violations") or 0) for row in rows)
    difference = None if method == REFERENCE_METHOD else paired_difference(_reach_by_seed(rows), reference)
    stalls = sum(1 for row in rows if _number(row.get("longest_stall_s")) > STALL_S)
    ratios = [_number(row.get("operator_distance_m")) / _number(row.get("shortest_safe_path_m")) for row in good
              if _number(row.get("shortest_safe_path_m")) > 0]
    backtracks = [_number(row.get("operator_backtrack_m")) for row in good
                  if row.get("operator_backtrack_m") is not None]
    finds = [_number(row.get("find_time_s")) for row in good if row.get("find_time_s") is not None]
    by_rule = [_rules(row.get("return_events_by_rule")) for row in rows]
    total = sum(sum(rules.values()) for rules in by_rule)
    optimised = sum(rules.get("optimisation", 0) for rules in by_rule)
    return [
        str(len(rows)), f"{len(good)}/{len(rows)}", f"{violations:.1f}",
        _fmt(statistics.fmean(reach) if reach else None, 0), _fmt(statistics.median(reach) if reach else None, 0),
        "--" if difference is None else f"{difference.format()} ({difference.pairs})",
        f"{stalls / len(rows):.0%}", _fmt(statistics.fmean(ratios) if ratios else None, 2),
        _fmt(statistics.fmean(backtracks) if backtracks else None, 0),
        _fmt(statistics.fmean(finds) if finds else None, 0),
        f"{optimised / total:.0%} of {total}" if total else "--",
    ]


def _number(value: Any) -> float:
    """A CSV cell as a float (nan when empty or not a number)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _rules(value: Any) -> Dict[str, int]:
    """``return_events_by_rule`` of a row: a dict, or its JSON text in ``runs.csv``."""
    if isinstance(value, dict):
        return value
    try:
        parsed = json.loads(value) if value else {}
    except (TypeError, ValueError):
        return {}
    return parsed if isinstance(parsed, dict) else {}


def _unique(items) -> List:
    return list(dict.fromkeys(items))


def _columns(stats: Mapping[Tuple[str, int], CellStats], methods: Sequence[str],
             teams: Sequence[int]) -> List[List[str]]:
    columns = []
    for name, _, digits in METRICS:
        for r in teams:
            values = [_round(stats[m, r].means.get(name), digits) for m in methods]
            columns.append(_bold_best(values, [_fmt(v, digits) for v in values], min))
    for r in teams:
        rates = [stats[m, r].successes / stats[m, r].runs if stats[m, r].runs else None for m in methods]
        texts = [f"{stats[m, r].successes}/{stats[m, r].runs}" for m in methods]
        columns.append(_bold_best(rates, texts, max))
    for r in teams:
        values = [_round(stats[m, r].violations, 1) for m in methods]
        columns.append(_bold_best(values, [_fmt(v, 1) for v in values], min))
    return columns


def _round(value: Optional[float], digits: int) -> Optional[float]:
    return None if value is None else round(value, digits)


def _fmt(value: Optional[float], digits: int) -> str:
    return "--" if value is None else f"{value:.{digits}f}"


def _bold_best(values: Sequence[Optional[float]], texts: Sequence[str], best: Callable) -> List[str]:
    """``texts``, in bold where the value equals the ``best`` of the values; ``--`` where it is None."""
    present = [v for v in values if v is not None]
    top = best(present) if present else None
    return ["--" if v is None else (f"**{t}**" if v == top else t) for v, t in zip(values, texts)]


def main(args) -> int:
    """Runs (or resumes) the Table I sweep, then writes ``runs.csv`` and ``table1.md``."""
    from bodyguards.bench.options import check_methods, check_worlds

    methods = check_methods(args.methods)
    worlds = check_worlds(args.worlds)
    if methods is None or worlds is None:
        return 2
    if args.latency and args.link == "ideal":
        print("error: --latency: only with --link packets (the ideal link has no packets to delay)", file=sys.stderr)
        return 2
    specs = table1_specs(worlds, methods, args.robots, args.seeds, args.link, args.latency)
    out = Path(args.out)
    runs = RunsFile(out / "runs.csv")
    report = sweep_command(specs, runs, args.workers, args.scheduler, task=table1_task)
    if report is None:
        return 1
    loaded = runs.load()
    table = table1_markdown(loaded, specs) + "\n" + statistics_markdown(loaded, specs)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table1.md").write_text(table)
    print(table)
    print(format_report(report))
    print(f"wrote {runs.path}\nwrote {out / 'table1.md'}")
    return sweep_status(report)
