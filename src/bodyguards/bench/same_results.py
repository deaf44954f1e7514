"""Records or checks the figures of a spread of missions: the same seed must give the same summary.

    python -m bodyguards.bench.same_results record DIR [NAME_PART]  # at the base commit
    python -m bodyguards.bench.same_results check DIR [NAME_PART]   # after a change: all equal?

``SPREAD`` is the spread of office, cave and generated missions re-checked after each speed-up
(about 5 minutes); ``PINNED``, tiny missions, is what ``test/python/test_same_results.py``
compares with the summaries stored in ``test/data/same_results``.

Every ``summary.json`` field counts except the wall clock (``wall_time_s``) and the planning
times (``planning_ms``, whose call counts still count).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import List, Tuple

from bodyguards.sim.config import SimConfig
from bodyguards.sim.metrics import summary
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS

ROOT = Path(__file__).resolve().parents[3]
# (mission, method, robots, seed)
PINNED: List[Tuple[str, str, int, int]] = [
    *[("tiny_rooms", m, 2, 0) for m in ("bodyguards", "bodyguards-ring", "etc", "ttc", "tare", "poi", "fsmp", "nprz")],
    ("tiny_rooms", "bodyguards", 3, 1),
    *[("tiny_corridor", m, 1, 0) for m in ("bodyguards", "tare", "nprz")],
    ("tiny_corridor", "bodyguards", 2, 2),
]
SPREAD: List[Tuple[str, str, int, int]] = [
    *[("office", "bodyguards", n, s) for n in (1, 2, 3) for s in (0, 1)],
    *[("cave", m, 1, 0) for m in ("bodyguards", "etc", "ttc", "tare", "poi", "fsmp", "nprz")],
    *[("office", m, 2, 0) for m in ("etc", "ttc", "tare", "poi", "fsmp", "nprz", "bodyguards-ring")],
    ("cave", "bodyguards", 2, 1),
    ("office", "bodyguards-ring", 3, 1),
    ("generated:3", "bodyguards", 2, 0),
    ("generated:11", "bodyguards", 2, 0),
]


def comparable(result: dict) -> dict:
    """``result`` without what may differ between equal runs (wall clock, planning times)."""
    out = {k: v for k, v in result.items() if k not in ("wall_time_s", "planning_ms")}
    out["planning_calls"] = {k: v["calls"] for k, v in sorted(result["planning_ms"].items())}
    return out


def run_one(mission_name: str, method: str, robots: int, seed: int) -> Tuple[dict, float]:
    """The comparable summary of one run and its wall time [s]."""
    from bodyguards.world.generate_mission import generated_mission
    from bodyguards.world.mission import load_mission

    if mission_name.startswith("generated:"):
        mission = generated_mission(int(mission_name.split(":")[1]))
    else:
        mission = load_mission(ROOT / "worlds" / f"{mission_name}.yaml")
    sim = build_simulation(mission, METHODS[method](), seed=seed, robots=robots,
                           config=SimConfig(time_limit=mission.time_limit))
    t0 = time.perf_counter()
    sim.run()
    wall = time.perf_counter() - t0
    return comparable(summary(sim, wall)), wall


def run_name(spec: Tuple[str, str, int, int]) -> str:
    """The file stem of a run's stored summary: ``mission_method_robots_seed``."""
    return "_".join(str(v) for v in spec).replace(":", "")


def main(argv: List[str]) -> int:
    """``record|check DIR [NAME_PART] [--pinned]``; returns 1 when a run differs."""
    pinned = "--pinned" in argv
    argv = [a for a in argv if a != "--pinned"]
    mode, folder = argv[0], Path(argv[1])
    only = argv[2] if len(argv) > 2 else ""
    folder.mkdir(parents=True, exist_ok=True)
    bad = 0
    total = 0.0
    runs = 0
    for spec in PINNED if pinned else SPREAD:
        name = run_name(spec)
        if only and only not in name:
            continue
        result, wall = run_one(*spec)
        total += wall
        runs += 1
        path = folder / f"{name}.json"
        if mode == "record":
            path.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
            print(f"{name}: {result['status']} {wall:.1f} s", flush=True)
        else:
            want = json.loads(path.read_text())
            got = json.loads(json.dumps(result, sort_keys=True))
            diff = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
            bad += bool(diff)
            print(f"{name}: {'SAME' if not diff else 'DIFFERS ' + str(diff)} {wall:.1f} s", flush=True)
    # Nothing else is written: a check must not change the stored summaries' folder.
    print(f"{runs} runs, {total:.1f} s wall, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
