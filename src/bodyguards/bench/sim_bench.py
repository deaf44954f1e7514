"""``bodyguards bench sim``: how much faster than real time the simulator runs a mission."""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS

DEFAULT_MISSION = Path(__file__).resolve().parents[3] / "worlds" / "office.yaml"


def main(args) -> int:
    """Runs the mission (to its end, or ``--sim-time``) with ``--method`` in the loop, ``--repeats``
    times; prints each ratio of simulated to wall time and their median."""
    from bodyguards.world.mission import load_mission

    mission = load_mission(args.mission or DEFAULT_MISSION)
    limit = args.sim_time if args.sim_time is not None else mission.time_limit
    method = getattr(args, "method", "reference")
    ratios = []
    for _ in range(getattr(args, "repeats", 1)):
        sim = build_simulation(mission, METHODS[method](), seed=args.seed, robots=args.robots,
                               config=SimConfig(time_limit=limit))
        t0 = time.perf_counter()
        sim.run()
        wall = time.perf_counter() - t0
        ratios.append(sim.t / wall if wall > 0 else float("inf"))
        record = {"mission": mission.name, "method": method, "robots": len(sim.robots), "status": sim.status,
                  "sim_time_s": sim.t, "wall_time_s": wall, "realtime_ratio": ratios[-1]}
        if args.json:
            print(json.dumps(record))
        else:
            print(f"{mission.name} ({method}): {len(sim.robots)} robots, {sim.t:.0f} s simulated in {wall:.2f} s "
                  f"wall ({ratios[-1]:.0f}x real time), status {sim.status}")
    if len(ratios) > 1 and not args.json:
        print(f"median of {len(ratios)}: {statistics.median(ratios):.0f}x real time")
    return 0
