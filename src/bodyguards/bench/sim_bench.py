"""``bodyguards bench sim``: how much faster than real time the simulator runs a mission."""

from __future__ import annotations

import json
import time
from pathlib import Path

from bodyguards.sim.engine import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.reference import ReferenceStrategy

DEFAULT_MISSION = Path(__file__).resolve().parents[3] / "worlds" / "office.yaml"


def main(args) -> int:
    """Runs the mission (to its end, or ``--sim-time``) with the reference strategy; prints the ratio."""
    from bodyguards.world.mission import load_mission

    mission = load_mission(args.mission or DEFAULT_MISSION)
    limit = args.sim_time if args.sim_time is not None else mission.time_limit
    sim = build_simulation(mission, ReferenceStrategy(), seed=args.seed, robots=args.robots,
                           config=SimConfig(time_limit=limit))
    t0 = time.perf_counter()
    sim.run()
    wall = time.perf_counter() - t0
    record = {"mission": mission.name, "robots": len(sim.robots), "status": sim.status,
              "sim_time_s": sim.t, "wall_time_s": wall, "realtime_ratio": sim.t / wall if wall > 0 else None}
    if args.json:
        print(json.dumps(record))
    else:
        print(f"{mission.name}: {len(sim.robots)} robots, {sim.t:.0f} s simulated in {wall:.2f} s wall "
              f"({record['realtime_ratio']:.0f}x real time), status {sim.status}")
    return 0
