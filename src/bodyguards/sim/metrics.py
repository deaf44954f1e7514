"""Mission measurements: the fields of ``summary.json``."""

from __future__ import annotations

import math
from collections import Counter
from typing import Dict

import numpy as np

from bodyguards import core
from bodyguards.sim.engine import Simulation


def _percentiles(samples) -> Dict[str, float]:
    if not samples:
        return {"p50": 0.0, "p95": 0.0, "calls": 0}
    a = np.asarray(samples)
    return {"p50": float(np.percentile(a, 50)), "p95": float(np.percentile(a, 95)), "calls": int(a.size)}


def operator_backtrack(sim: Simulation) -> float:
    """How far the operator walked away from the goal [m]: the sum of the rises of its true safe
    distance to the goal (the ground truth's geodesic outside every true risk region) from one
    trajectory cell to the next.

    Walking ``W`` metres from a start ``D`` metres from the goal with backtrack ``B`` leaves
    ``W - D - 2 B`` for detours that never led away (bends, grid rounding). ``B`` itself holds
    a little rounding too: the 8-connected field can rise by a few centimetres from one cell to
    the next of a straight walk towards the goal at an angle. Trajectory points in cells with no
    safe way to the goal are skipped.
    """
    field = core.distance_field(sim.truth, sim.params.goal, blocked=sim.safety.risk_mask)
    points = np.array([(x, y) for _, x, y in sim.operator.trajectory], dtype=np.float64).reshape(-1, 2)
    cells = np.floor((points - np.asarray(sim.truth.origin)) / sim.truth.resolution).astype(np.intp)
    inside = ((cells >= 0) & (cells < np.array([sim.truth.width, sim.truth.height]))).all(axis=1)
    d = field[cells[inside, 1], cells[inside, 0]]
    d = d[np.isfinite(d)]
    rises = np.diff(d)
    return float(rises[rises > 0].sum())


def summary(sim: Simulation, wall_time_s: float) -> dict:
    """Everything ``summary.json`` reports about a finished (or interrupted) mission."""
    truth = sim.truth
    cell_area = truth.resolution**2
    known_any = sim.explored_mask() | (sim.operator.view.knowledge.grid.data >= 0)
    free_truth = int(np.count_nonzero(truth.known_free()))
    explored_free = int(np.count_nonzero(known_any & truth.known_free()))
    report = sim.safety.report
    clearance = report.min_clearance_m
    shortest = sim.shortest_safe_path()
    return {
        "status": sim.status or "interrupted",
        # The escort is complete when the operator reaches p_G safely (eq:safety all along).
        "success": sim.status == "reached" and report.violations == 0,
        "method": sim.strategy.name,
        "robots": len(sim.robots),
        "find_time_s": sim.find_time,
        "reach_time_s": sim.reach_time,
        "operator_distance_m": sim.operator.distance,
        "shortest_safe_path_m": shortest if math.isfinite(shortest) else None,
        # Of operator_distance_m, how far it walked away from the goal (operator_backtrack).
        "operator_backtrack_m": operator_backtrack(sim),
        # The operator's longest stand-still short of the goal (waiting for news) [s].
        "longest_stall_s": sim.longest_rest,
        "robot_distance_m": [r.distance for r in sim.robots],
        "return_events": sum(1 for e in sim.events if e.kind == "return"),
        # Why the robots came: "optimisation", "news" (a waiting operator), "timer" (TTC) or
        # "contact" (a robot that was not on its way back, e.g. at the start).
        "return_events_by_rule": dict(sorted(Counter(e.rule for e in sim.events if e.kind == "return").items())),
        "meeting_events": sum(1 for e in sim.events if e.kind == "meeting"),
        "explored_area_m2": float(np.count_nonzero(known_any)) * cell_area,
        "explored_fraction": explored_free / free_truth if free_truth else 0.0,
        "operator_received_area_m2": sim.operator.view.knowledge.known_area(),
        "min_adversary_clearance_m": clearance if math.isfinite(clearance) else None,
        "safety_violations": report.violations,
        "risk_entries": report.risk_entries,
        "risk_time_s": report.risk_time_s,
        "outside_known_entries": report.unknown_entries,
        # Faults: robots that failed (and when), exchange attempts lost, and whether the operator
        # ended in known free space outside every known risk region (e.g. when stranded).
        "failed_robots": [{"robot": r.view.name, "time_s": r.failed_at} for r in sim.robots if r.failed_at is not None],
        "lost_exchanges": sim.faults.lost_exchanges,
        "operator_known_safe": sim.operator_known_safe(),
        "planning_ms": {kind: _percentiles(v) for kind, v in sim.timings.items()},
        "sim_time_s": sim.t,
        "wall_time_s": wall_time_s,
    }


def format_summary(result: dict) -> str:
    """A two-column table of the headline figures."""
    def fmt(v) -> str:
        if v is None:
            return "--"
        return f"{v:.1f}" if isinstance(v, float) else str(v)

    rows = [
        ("status", result["status"]),
        ("success (reached safely)", "yes" if result["success"] else "no"),
        ("method", result["method"]),
        ("robots", result["robots"]),
        ("find time [s]", result["find_time_s"]),
        ("reach time [s]", result["reach_time_s"]),
        ("operator distance [m]", result["operator_distance_m"]),
        ("of it away from the goal [m]", result["operator_backtrack_m"]),
        ("return / meeting events", f"{result['return_events']} / {result['meeting_events']}"),
        ("explored area [m2]", result["explored_area_m2"]),
        ("explored fraction", f"{result['explored_fraction']:.2f}"),
        ("operator received [m2]", result["operator_received_area_m2"]),
        ("min adversary clearance [m]", result["min_adversary_clearance_m"]),
        ("safety violations", result["safety_violations"]),
        ("failed robots", ", ".join(f"{f['robot']} at {f['time_s']:g} s" for f in result["failed_robots"]) or None),
        ("lost exchanges", result["lost_exchanges"]),
        ("sim / wall time [s]", f"{result['sim_time_s']:.0f} / {result['wall_time_s']:.2f}"),
    ]
    return "\n".join(f"{k:<28} {fmt(v)}" for k, v in rows)
