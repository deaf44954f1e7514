"""Bytes a mission's maps take on the field link: whole maps against acked deltas.

    python -m bodyguards.bench.link_bytes worlds/office.yaml [--robots 3] [--seed 0] [--method bodyguards]

Runs the mission in the embedded simulator and, every ``exchange_period``, sends each robot's
map and cleared mask to every agent it is in contact with, as the field link would
(:class:`~bodyguards.field.deltas.DeltaSender`, each exchange acked). Prints the exchanges and the
bytes of their cells three ways: whole and raw (what an ``InfoPacket`` carries), whole and
compressed, and as deltas on the last acked map.
"""

from __future__ import annotations

import argparse
import sys
from typing import Dict, Tuple

import numpy as np

from bodyguards.agent import comm
from bodyguards.field.deltas import DeltaSender, whole_bytes


def measure(sim) -> Dict[str, int]:
    """Runs ``sim`` to its end; the exchanges and their bytes."""
    senders: Dict[Tuple[str, str], DeltaSender] = {}
    totals = {"exchanges": 0, "raw": 0, "whole": 0, "delta": 0}
    state = {"next": 0.0}

    def exchange(s) -> None:
        if s.t < state["next"]:
            return
        state["next"] = s.t + s.config.exchange_period
        agents = [s.operator, *s.working_robots()]
        for robot in s.working_robots():
            knowledge = robot.view.knowledge
            layers = np.concatenate([knowledge.grid.data, knowledge.cleared.astype(np.int8)])
            for other in agents:
                if other is robot or not comm.in_contact(s.truth, robot.view.position, other.view.position,
                                                         s.params.comm_range):
                    continue
                sender = senders.setdefault((robot.view.name, other.view.name), DeltaSender())
                encoded = sender.encode(layers, knowledge.version)
                sender.acked(knowledge.version)
                totals["exchanges"] += 1
                totals["raw"] += layers.size
                totals["whole"] += len(whole_bytes(layers))
                totals["delta"] += len(encoded.body)

    sim.listeners.append(exchange)
    sim.run()
    return totals


def main(argv=None) -> int:
    from bodyguards.sim.runner import build_simulation
    from bodyguards.strategy.registry import METHODS
    from bodyguards.world.mission import load_mission

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mission")
    parser.add_argument("--robots", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--method", default="bodyguards", choices=sorted(METHODS))
    args = parser.parse_args(argv)
    try:
        mission = load_mission(args.mission)
    except (OSError, ValueError) as err:
        print(f"error: {args.mission}: {err}", file=sys.stderr)
        return 1
    sim = build_simulation(mission, METHODS[args.method](), seed=args.seed, robots=args.robots)
    t = measure(sim)
    print(f"{mission.name}, {len(sim.robots)} robots, seed {args.seed}: {sim.status} at {sim.t:.0f} s; "
          f"{t['exchanges']} map exchanges")
    for label, key in (("whole, raw (InfoPacket)", "raw"), ("whole, compressed", "whole"), ("acked deltas", "delta")):
        print(f"  {label:26s} {t[key] / 1e6:9.2f} MB  ({t[key] / max(1, t['exchanges']) / 1e3:7.1f} kB per exchange)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
