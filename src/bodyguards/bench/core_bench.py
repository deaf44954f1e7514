"""``bodyguards bench core``: grid-core timings against peer libraries on synthetic offices."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from bodyguards import core, memo
from bodyguards.bench.synthetic import SyntheticScene, office_scene
from bodyguards.strategy.frontier_cost import next_frontier_costs
from bodyguards.strategy.operator import OperatorParams

GRIDS: tuple[tuple[int, int], ...] = ((250, 250), (325, 285), (500, 500))
"""(width, height) [cells]: the paper's office (50 m x 50 m) and cave (65 m x 57 m) at 0.2 m, and 4x."""

LOS_RADIUS = 3.0  # [m], the paper's risk range


@dataclass(frozen=True)
class Record:
    """One timing: an operation by one implementation on one grid."""

    grid: str
    op: str
    impl: str
    p50_ms: float
    p95_ms: float


def time_call(fn: Callable[[], object], repeats: int, warmup: int = 2) -> tuple[float, float]:
    """p50 and p95 [ms] of ``fn`` over ``repeats`` calls after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    samples = np.empty(repeats)
    for k in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples[k] = time.perf_counter() - t0
    return float(np.percentile(samples, 50) * 1e3), float(np.percentile(samples, 95) * 1e3)


def _bodyguards_ops(scene: SyntheticScene) -> dict[str, Callable[[], object]]:
    known = scene.known
    zones = core.potential_risk_zones(known, LOS_RADIUS)
    adversaries = [core.Adversary(scene.far, LOS_RADIUS)]
    risk = core.risk_regions(known, adversaries)
    return {
        "frontiers": lambda: core.frontiers(known),
        "distance_field": lambda: core.distance_field(known, scene.start),
        "astar": lambda: core.astar(known, scene.start, scene.far),
        "los_disc": lambda: core.los_disc(known, scene.far, LOS_RADIUS),
        "risk_zones": lambda: core.potential_risk_zones(known, LOS_RADIUS),
        "update_safe": lambda: core.update_safe(known, zones, risk),
        "planning_cycle": lambda: next_frontier_costs(
            known, scene.far, scene.start, scene.goal, adversaries, operator=OperatorParams(risk_range=LOS_RADIUS),
        ),
    }


def _peer_ops(scene: SyntheticScene) -> list[tuple[str, str, Callable[[], object]]]:
    """Peers on the same grid and endpoints: (op, impl, call). Missing libraries are skipped."""
    known = scene.known
    free = known.known_free()
    sx, sy = known.cell_of(scene.start)
    fx, fy = known.cell_of(scene.far)
    peers: list[tuple[str, str, Callable[[], object]]] = []
    try:
        import pyastar2d

        weights = np.where(free, 1.0, np.inf).astype(np.float32)
        peers.append(("astar", "pyastar2d",
                      lambda: pyastar2d.astar_path(weights, (sy, sx), (fy, fx), allow_diagonal=True)))
    except ImportError:
        pass
    try:
        from skimage.graph import MCP_Geometric

        costs = np.where(free, 1.0, -1.0)
        peers.append(("distance_field", "skimage_mcp",
                      lambda: MCP_Geometric(costs, fully_connected=True).find_costs([(sy, sx)])))
    except ImportError:
        pass
    try:
        import cv2

        unknown_u8 = known.unknown().astype(np.uint8)
        free_u8 = free.astype(np.uint8)
        kernel = np.ones((3, 3), np.uint8)

        def opencv_frontiers() -> object:
            edge = cv2.bitwise_and(cv2.dilate(unknown_u8, kernel), free_u8)
            return cv2.connectedComponentsWithStats(edge, connectivity=8)

        peers.append(("frontiers", "opencv", opencv_frontiers))
    except ImportError:
        pass
    return peers


def run(repeats: int = 50, grids: tuple[tuple[int, int], ...] = GRIDS, seed: int = 0) -> list[Record]:
    """Times every operation and peer on every grid, with the planning memo off: the same input
    again and again would time the memo, not the core."""
    with memo.disabled():
        return _run(repeats, grids, seed)


def _run(repeats: int, grids: tuple[tuple[int, int], ...], seed: int) -> list[Record]:
    records = []
    for width, height in grids:
        scene = office_scene(width, height, seed=seed)
        name = f"{width}x{height}"
        for op, fn in _bodyguards_ops(scene).items():
            records.append(Record(name, op, "bodyguards", *time_call(fn, repeats)))
        for op, impl, fn in _peer_ops(scene):
            records.append(Record(name, op, impl, *time_call(fn, repeats)))
    return records


def _lookup(records: list[Record], grid: str, op: str, impl: str) -> Record | None:
    return next((r for r in records if (r.grid, r.op, r.impl) == (grid, op, impl)), None)


def targets(records: list[Record]) -> list[tuple[str, bool, str]]:
    """The issue's speed targets: (name, met, figures)."""
    out = []
    small, large = f"{GRIDS[0][0]}x{GRIDS[0][1]}", f"{GRIDS[2][0]}x{GRIDS[2][1]}"
    cycle = _lookup(records, small, "planning_cycle", "bodyguards")
    if cycle:
        out.append(("planning cycle p50 <= 5 ms at 250x250", cycle.p50_ms <= 5.0, f"{cycle.p50_ms:.2f} ms"))
    for op, impl, factor, text in (
        ("astar", "pyastar2d", 1.0, "A* no slower than pyastar2d"),
        ("distance_field", "skimage_mcp", 3.0, "distance field >= 3x faster than skimage MCP"),
        ("frontiers", "opencv", 1.0, "frontiers no slower than OpenCV"),
    ):
        for grid in sorted({r.grid for r in records}):
            ours, peer = _lookup(records, grid, op, "bodyguards"), _lookup(records, grid, op, impl)
            if ours and peer:
                ratio = peer.p50_ms / ours.p50_ms if ours.p50_ms > 0 else math.inf
                out.append((f"{text} at {grid}", ratio >= factor, f"{ratio:.1f}x"))
    for op in ("frontiers", "distance_field", "astar", "risk_zones", "update_safe", "planning_cycle"):
        a, b = _lookup(records, small, op, "bodyguards"), _lookup(records, large, op, "bodyguards")
        if a and b and a.p50_ms > 0:
            growth = b.p50_ms / a.p50_ms
            out.append((f"{op}: 500x500 costs <= 5x 250x250", growth <= 5.0, f"{growth:.1f}x"))
    return out


def format_table(records: list[Record]) -> str:
    """A fixed-width table of all records followed by the targets."""
    lines = [f"{'grid':<9} {'op':<15} {'impl':<12} {'p50 ms':>9} {'p95 ms':>9}"]
    for r in records:
        lines.append(f"{r.grid:<9} {r.op:<15} {r.impl:<12} {r.p50_ms:9.3f} {r.p95_ms:9.3f}")
    lines.append("")
    lines.append("targets:")
    for name, met, figure in targets(records):
        lines.append(f"  [{'met' if met else 'MISSED'}] {name}: {figure}")
    return "\n".join(lines)


def main(args) -> int:
    """Entry point of ``bodyguards bench core``."""
    records = run(repeats=args.repeats, grids=args.grids or GRIDS, seed=args.seed)
    if args.json:
        print(json.dumps([asdict(r) for r in records], indent=1))
    else:
        print(format_table(records))
    return 0
