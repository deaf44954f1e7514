#!/usr/bin/env python3
"""Where the operator walked away from the goal, and whether the team already knew better.

    tools/backtrack_causes.py --mission cave --robots 2 --seeds 0-3 [--method bodyguards]

Runs each mission in the embedded simulator. At every step where the operator's true safe
distance to the goal rises (``operator_backtrack_m`` of ``summary.json``), it plans the operator's
move on the union of every agent's knowledge and follows that plan 2 m: if it leads towards the
goal, the team knew better than the operator (news too late); if not, nobody had seen the dead
end yet (exploration too late). One line per seed (metres of each kind and the time spans of
the backtracks, ``k`` known, ``u`` unknown to all), then the totals. Needs the catkin setup sourced.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from graph_launches import seed_range  # the sibling tool's --seeds, in this script's folder

from bodyguards import core
from bodyguards.bench.runs import world_path
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.operator import OperatorParams, plan_operator
from bodyguards.strategy.registry import METHODS
from bodyguards.strategy.via_estimate import merge_adversaries, merge_maps
from bodyguards.world.mission import load_mission

LOOK_AHEAD_M = 2.0  # how far the pooled plan is followed [m]
RISE_M = 0.05  # a step's rise of the true distance that counts [m]


def point_along(start, path, length):
    """The point ``length`` [m] along ``start`` then ``path`` (its end if shorter)."""
    q = start
    for w in path:
        seg = math.dist(q, w)
        if seg >= length:
            return (q[0] + (w[0] - q[0]) * length / seg, q[1] + (w[1] - q[1]) * length / seg)
        length -= seg
        q = w
    return q


def pooled_plan(sim, position):
    """The operator's plan on everything the operator and the robots know."""
    view = sim.operator.view.knowledge.risk_view()
    adversaries = list(sim.operator.view.knowledge.adversary_list())
    for robot in sim.robots:
        view = merge_maps(view, robot.view.knowledge.risk_view())
        adversaries = merge_adversaries(adversaries, robot.view.knowledge.adversary_list())
    return plan_operator(position, view, adversaries, sim.params.goal, OperatorParams())


def one_mission(mission, method: str, robots: int, seed: int) -> dict:
    sim = build_simulation(mission, METHODS[method](), seed=seed, robots=robots,
                           config=SimConfig(time_limit=mission.time_limit))
    field = core.distance_field(sim.truth, sim.params.goal, blocked=sim.safety.risk_mask)

    def true_distance(point):
        x, y = sim.truth.cell_of(point)
        return float(field[y, x])

    state = {"last": None, "known": 0.0, "unknown": 0.0, "spans": []}

    def listen(s):
        here = s.operator.view.position
        d = true_distance(here)
        last, state["last"] = state["last"], d
        if last is None or d - last <= RISE_M:
            return
        plan = pooled_plan(s, here)
        ahead = true_distance(point_along(here, plan.path, LOOK_AHEAD_M))
        kind = "known" if ahead < d - 0.5 else "unknown"
        state[kind] += d - last
        spans = state["spans"]
        t = round(s.t)
        if spans and spans[-1][1] == kind[0] and t - spans[-1][2] <= 2:
            spans[-1][2] = t
        else:
            spans.append([t, kind[0], t])

    sim.listeners.append(listen)
    status = sim.run()
    return {"status": status, "known": state["known"], "unknown": state["unknown"],
            "spans": [tuple(span) for span in state["spans"]]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mission", default="cave", help="world name in worlds/ or a mission YAML")
    parser.add_argument("--robots", type=int, default=2)
    parser.add_argument("--seeds", type=seed_range, default=seed_range("0-3"), help="e.g. 0-3 or 0,2,5")
    parser.add_argument("--method", default="bodyguards", choices=sorted(METHODS))
    args = parser.parse_args(argv)
    try:
        mission = load_mission(world_path(args.mission))
    except (OSError, ValueError) as error:
        print(f"backtrack_causes: {error}", file=sys.stderr)
        return 2
    total = {"known": 0.0, "unknown": 0.0}
    for seed in args.seeds:
        row = one_mission(mission, args.method, args.robots, seed)
        total["known"] += row["known"]
        total["unknown"] += row["unknown"]
        print(f"{Path(args.mission).stem} {args.robots} robots seed {seed}: {row['status']}, walked away "
              f"{row['known'] + row['unknown']:.1f} m, {row['known']:.1f} m of it while the team knew better; "
              f"spans {row['spans']}", flush=True)
    away = total["known"] + total["unknown"]
    share = total["known"] / away if away else 0.0
    print(f"total: walked away {away:.1f} m, the team knew better for {total['known']:.1f} m ({share:.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
