#!/usr/bin/env python3
"""Launches the whole ROS graph (sim.launch) once per seed and counts the missions that reach the goal.

    tools/graph_launches.py --mission cave --robots 3 --seeds 0-19 [--method bodyguards] [--rate 10]
                            [--platform kinematic] [--timeout 900] [--out /tmp/graph_launches] [--port P] [--bag]

Each launch runs `roslaunch bodyguards sim.launch mission:=M robots:=N seed:=S rate:=R exit:=true
out:=OUT/M_N_S` (with `--method`, also `method:=...`; with `--bag`, also `bag:=true`:
OUT/M_N_S/mission.bag holds every agent's plans, modes and poses, to read a stalled launch back)
and is judged by its summary.json (status, safety violations, reach time). One line per launch
(status, reach time, violations, the operator's longest stand-still, wall time), then the mean
reach time and longest stand-still over the launches that reached, and `reached K of N
launches` (exit status 0 only when all reached safely).
Each launch starts its own ROS master on ``--port`` (default: a free port), so that two of these
or another roslaunch on the same machine never share one. Needs the catkin setup sourced
(`source build/devel/setup.bash`).
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional


def seed_range(text: str) -> list:
    """``"0-19"`` or ``"3"`` or ``"1,4,7"`` as a list of seeds."""
    seeds = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        try:
            seeds.extend(range(int(lo), int(hi or lo) + 1))
        except ValueError:
            raise argparse.ArgumentTypeError(f"--seeds: expected e.g. 0-19 or 1,4,7, got {text!r}") from None
    return seeds


def free_port() -> int:
    """A TCP port nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def launch_command(mission: str, robots: int, seed: int, rate: float, platform: str, out: Path,
                   bag: bool = False, method: Optional[str] = None) -> list:
    """The roslaunch command line of one launch (``method`` None: the launch file's default)."""
    command = ["roslaunch", "bodyguards", "sim.launch", f"mission:={mission}", f"robots:={robots}", f"seed:={seed}",
               f"rate:={rate:g}", f"platform:={platform}", "exit:=true", f"out:={out}"]
    return command + ([f"method:={method}"] if method else []) + (["bag:=true"] if bag else [])


def launch(mission: str, robots: int, seed: int, rate: float, platform: str, out: Path, timeout: float,
           port: int, bag: bool = False, method: Optional[str] = None) -> dict:
    """One launch; its summary.json, or a status saying why there is none."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").unlink(missing_ok=True)
    command = launch_command(mission, robots, seed, rate, platform, out, bag, method)
    t0 = time.monotonic()
    try:
        env = {**os.environ, "ROS_MASTER_URI": f"http://localhost:{port}"}
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout, check=False,
                       env=env)
    except subprocess.TimeoutExpired:
        return {"status": f"no end within {timeout:g} s wall"}
    summary = out / "summary.json"
    if not summary.exists():
        return {"status": "no summary.json"}
    result = json.loads(summary.read_text())
    result["wall_s"] = time.monotonic() - t0
    return result


def reached_safely(result: dict) -> bool:
    """The launch reached the goal with no safety violation."""
    return result.get("status") == "reached" and result.get("safety_violations", 1) == 0


def launch_line(mission: str, robots: int, seed: int, result: dict) -> str:
    """One launch, as printed: status, reach time, violations, longest stand-still, wall time."""
    reach, stall = result.get("reach_time_s"), result.get("longest_stall_s")
    return (f"{mission} robots {robots} seed {seed}: {result.get('status')}"
            f"{f', reach {reach:.1f} s' if reach is not None else ''}"
            f", violations {result.get('safety_violations', '-')}"
            f"{f', longest stall {stall:.1f} s' if stall is not None else ''}"
            f", wall {result.get('wall_s', 0):.0f} s")


def totals(results: list) -> str:
    """The mean reach time and the longest stand-still of the launches that reached safely,
    and how many reached."""
    ok = [r for r in results if reached_safely(r)]
    line = f"reached {len(ok)} of {len(results)} launches"
    if ok:
        mean = sum(r["reach_time_s"] for r in ok) / len(ok)
        stall = max(r.get("longest_stall_s", 0.0) for r in ok)
        line += f": mean reach {mean:.1f} s, longest stall {stall:.1f} s"
    return line


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mission", default="cave")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--seeds", type=seed_range, default=seed_range("0-19"))
    parser.add_argument("--method", default=None, help="the strategy (default: sim.launch's, bodyguards)")
    parser.add_argument("--rate", type=float, default=10.0)
    parser.add_argument("--platform", choices=("kinematic", "stage"), default="kinematic")
    parser.add_argument("--timeout", type=float, default=900.0, help="wall seconds per launch")
    parser.add_argument("--out", type=Path, default=Path("/tmp/graph_launches"))
    parser.add_argument("--port", type=int, default=0, help="the launches' ROS master port (0: a free one)")
    parser.add_argument("--bag", action="store_true", help="record each launch's mission.bag (plans, modes, poses)")
    args = parser.parse_args(argv)
    port = args.port or free_port()
    results = []
    for seed in args.seeds:
        r = launch(args.mission, args.robots, seed, args.rate, args.platform,
                   args.out / f"{args.mission}_{args.robots}_{seed}", args.timeout, port, args.bag, args.method)
        results.append(r)
        print(launch_line(args.mission, args.robots, seed, r), flush=True)
    print(totals(results))
    reached = sum(reached_safely(r) for r in results)
    return 0 if reached == len(args.seeds) else 1


if __name__ == "__main__":
    sys.exit(main())
