"""``bodyguards bench sensitivity``: the paper's sensitivity study (subsec:parameter, fig:sensitivity).

``velocity-ratio``: the robots' speed is fixed at 0.8 m/s and the operator's speed is the ratio
times that (0.1 to 1.0). ``comm-range``: the communication range goes from 1 m to 200 m. Writes
``DIR/<param>_runs.csv`` (one row per run, resumable), ``DIR/<param>.csv`` (per value: runs,
successes, mission time, area received by the operator, return and meeting events) and
``DIR/<param>.png`` (mission time against the parameter; for the communication range also the
area received by the operator and the number of return events).
"""

from __future__ import annotations

import csv
import math
import os
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from bodyguards.bench.runs import RunKey, is_success, row_key
from bodyguards.bench.runs_csv import RunsFile
from bodyguards.bench.sweep import RunSpec, format_report, plural, sweep_command, sweep_status

ROBOT_SPEED = 0.8  # [m/s] fixed while the velocity ratio is swept


@dataclass(frozen=True)
class SweptParam:
    """A parameter of the sensitivity study.

    Attributes:
        name: file stem and CSV ``param`` value.
        axis: axis label.
        values: default sweep.
        overrides: value -> mission overrides.
        log_axis: plot the parameter on a log axis.
        panels: summary fields plotted against it, in order.
    """

    name: str
    axis: str
    values: Tuple[float, ...]
    overrides: Callable[[float], Dict[str, float]]
    log_axis: bool
    panels: Tuple[str, ...]


PARAMS: Dict[str, SweptParam] = {
    "velocity-ratio": SweptParam(
        "velocity_ratio", "operator / robot velocity ratio", tuple(round(0.1 * i, 1) for i in range(1, 11)),
        lambda v: {"robot_speed": ROBOT_SPEED, "operator_speed": v * ROBOT_SPEED}, False, ("mission_time_s",)),
    "comm-range": SweptParam(
        "comm_range", "communication range [m]", (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0),
        lambda v: {"comm_range": v}, True, ("mission_time_s", "operator_received_area_m2", "return_events")),
}
# aggregated column -> (runs.csv field, over successful runs only)
MEASURES: Dict[str, Tuple[str, bool]] = {
    "mission_time_s": ("reach_time_s", True),
    "find_time_s": ("find_time_s", True),
    "operator_distance_m": ("operator_distance_m", True),
    "operator_received_area_m2": ("operator_received_area_m2", False),
    "return_events": ("return_events", False),
    "meeting_events": ("meeting_events", False),
}
LABELS = {"mission_time_s": "mission time [s]", "operator_received_area_m2": "area received by operator [m²]",
          "return_events": "return events"}


def sensitivity_specs(param: SweptParam, values: Sequence[float], world: str, method: str, robots: int,
                      seeds: int) -> List[Tuple[float, RunSpec]]:
    """``(value, spec)`` for every value and seed ``0..seeds-1``."""
    return [(v, RunSpec.make(world, method, robots, s, param.overrides(v))) for v in values for s in range(seeds)]


def aggregate(param: SweptParam, rows: Sequence[Mapping[str, Any]],
              specs: Sequence[Tuple[float, RunSpec]]) -> List[Dict[str, Any]]:
    """One record per swept value: run and success counts, mean and standard deviation of each measure.

    Mission time, find time and operator distance are over successful runs (None without one);
    area received and event counts are over every run.
    """
    value_of: Dict[RunKey, float] = {spec.key(): v for v, spec in specs}
    groups: Dict[float, List[Mapping[str, Any]]] = {v: [] for v, _ in specs}
    for row in rows:
        value = value_of.get(row_key(row))
        if value is not None:
            groups[value].append(row)
    records = []
    for value, group in groups.items():
        good = [row for row in group if is_success(row)]
        record: Dict[str, Any] = {"param": param.name, "value": value, "runs": len(group), "successes": len(good)}
        for column, (field, success_only) in MEASURES.items():
            samples = [float(r[field]) for r in (good if success_only else group) if r.get(field) is not None]
            record[f"{column}_mean"] = statistics.fmean(samples) if samples else None
            record[f"{column}_std"] = statistics.pstdev(samples) if samples else None
        records.append(record)
    return records


def write_csv(path: Path, records: Sequence[Mapping[str, Any]]) -> None:
    """Writes ``records`` as CSV (replacing the file atomically)."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(records[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: ("" if v is None else v) for k, v in r.items()} for r in records)
    os.replace(tmp, path)


def plot(param: SweptParam, records: Sequence[Mapping[str, Any]], path: Path, title: str) -> Path:
    """One panel per measure of ``param.panels`` against the parameter, mean with std error bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(param.panels), figsize=(4.2 * len(param.panels), 3.4), squeeze=False)
    x = [r["value"] for r in records]
    for ax, column in zip(axes[0], param.panels):
        mean = [_nan(r[f"{column}_mean"]) for r in records]
        std = [_nan(r[f"{column}_std"]) for r in records]
        ax.errorbar(x, mean, yerr=std, marker="o", capsize=3)
        ax.set_xlabel(param.axis)
        ax.set_ylabel(LABELS.get(column, column))
        if param.log_axis:
            ax.set_xscale("log")
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _nan(value: Optional[float]) -> float:
    return math.nan if value is None else float(value)


def format_records(records: Sequence[Mapping[str, Any]]) -> str:
    """A small text table: value, successes, mission time, area received, return events."""
    def fmt(v: Optional[float], digits: int = 0) -> str:
        return "--" if v is None else f"{v:.{digits}f}"

    lines = [f"{'value':>8} {'success':>8} {'mission [s]':>12} {'received [m2]':>14} {'returns':>8}"]
    for r in records:
        lines.append(f"{r['value']:>8g} {r['successes']:>4}/{r['runs']:<3} {fmt(r['mission_time_s_mean']):>12} "
                     f"{fmt(r['operator_received_area_m2_mean']):>14} {fmt(r['return_events_mean'], 1):>8}")
    return "\n".join(lines)


def main(args) -> int:
    """Runs (or resumes) one sensitivity sweep; writes its runs, aggregate CSV and plot."""
    from bodyguards.bench.options import check_methods, check_worlds

    methods = check_methods([args.method])
    worlds = check_worlds([args.world])
    if methods is None or worlds is None:
        return 2
    param = PARAMS[args.param]
    values = args.values or list(param.values)
    specs = sensitivity_specs(param, values, worlds[0], methods[0], args.robots, args.seeds)
    out = Path(args.out)
    runs = RunsFile(out / f"{param.name}_runs.csv")
    report = sweep_command([spec for _, spec in specs], runs, args.workers, args.scheduler)
    if report is None:
        return 1
    records = aggregate(param, runs.load(), specs)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = out / f"{param.name}.csv", out / f"{param.name}.png"
    write_csv(csv_path, records)
    title = f"{Path(worlds[0]).stem}, {methods[0]}, {plural(args.robots, 'robot')}, {plural(args.seeds, 'seed')}"
    plot(param, records, png_path, title)
    print(format_records(records))
    print(format_report(report, runs.path.name))
    print(f"wrote {runs.path}\nwrote {csv_path}\nwrote {png_path}")
    return sweep_status(report)
