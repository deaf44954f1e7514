"""``bodyguards run`` and ``bodyguards check``: missions from the command line."""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from contextlib import ExitStack
from pathlib import Path

from bodyguards.signals import StopOnSignal
from bodyguards.sim.config import OUTCOMES, SimConfig
from bodyguards.sim.metrics import format_summary, summary
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS

GENERATED = "generated:"  # `bodyguards run generated:SEED`: the safety bench's world of that seed


def _load(path: str):
    from bodyguards.world.errors import WorldError
    from bodyguards.world.mission import load_mission

    try:
        if path.startswith(GENERATED):
            return _generated(path[len(GENERATED):])
        return load_mission(path)
    except (WorldError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return None


def _generated(seed: str):
    from bodyguards.world.errors import WorldError
    from bodyguards.world.generate_mission import generated_mission

    try:
        return generated_mission(int(seed))
    except ValueError:
        raise WorldError(f"expected {GENERATED}SEED with a whole number SEED, got {GENERATED}{seed}") from None


def mission_faults(mission, args):
    """The mission's faults with those given on the command line in their place.

    ``--fail`` (repeatable) replaces the mission's list of failures; ``--packet-loss``,
    ``--pose-noise`` and ``--range-noise`` replace the mission's values.
    """
    from bodyguards.world.faults import with_overrides

    return with_overrides(mission.faults, getattr(args, "fail", None) or None, getattr(args, "packet_loss", None),
                          getattr(args, "pose_noise", None), getattr(args, "range_noise", None))


def check_main(args) -> int:
    """Loads and validates a mission or a bare Stage world; prints what it holds, plots it on ``--plot``."""
    from bodyguards.world.mission import mission_summary

    if Path(args.mission).suffix.lower() == ".world":
        return _check_world(args)
    mission = _load(args.mission)
    if mission is None:
        return 1
    print(mission_summary(mission))
    plot = getattr(args, "plot", None)
    if plot is not None:
        from bodyguards.viz.world_figure import truth_figure

        robots = [(f"robot {i}", pose) for i, pose in enumerate(mission.start_poses)]
        written = truth_figure(mission.truth, _plot_path(plot, mission.path), f"mission {mission.name}", robots,
                               {"start": mission.start, "goal": mission.goal})
        print(f"wrote {written}")
    return 0


def _plot_path(plot: str, source: Path) -> Path:
    return Path(plot) if plot else Path(f"{source.stem}_truth.png")


def _check_world(args) -> int:
    """``bodyguards check WORLD.world [--plot [PNG]]``."""
    from bodyguards.world.errors import WorldError
    from bodyguards.world.stage import load_stage_world
    from bodyguards.world.stage_summary import world_summary

    try:
        world = load_stage_world(args.mission)
    except (WorldError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(world_summary(world))
    plot = getattr(args, "plot", None)
    if plot is not None:
        from bodyguards.viz.world_figure import truth_figure

        robots = [(r["name"], r["pose"]) for r in world.robots]
        written = truth_figure(world.grid, _plot_path(plot, world.path), f"{world.path.name}: ground truth", robots)
        print(f"wrote {written}")
    return 0


def _progress(limit: float):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is in requirements.txt
        return None, None
    bar = tqdm(total=round(limit), unit="s sim", file=sys.stderr, leave=False, disable=not sys.stderr.isatty())
    state = {"done": 0}

    def update(t: float) -> None:
        step = int(t) - state["done"]
        if step > 0:
            bar.update(step)
            state["done"] += step

    return update, bar


def run_main(args) -> int:
    """Runs one mission and writes ``summary.json``."""
    mission = _load(args.mission)
    if mission is None:
        return 1
    strategy = METHODS[args.method]()
    if getattr(args, "time_limit", None) is not None:
        if not args.time_limit > 0:
            print(f"error: --time-limit: must be > 0, got {args.time_limit:g}", file=sys.stderr)
            return 1
        mission = dataclasses.replace(mission, time_limit=float(args.time_limit))
    config = SimConfig(time_limit=mission.time_limit, end_on_violation=bool(getattr(args, "end_on_violation", False)),
                       link=getattr(args, "link", SimConfig.link), latency=getattr(args, "latency", SimConfig.latency))
    try:
        sim = build_simulation(mission, strategy, seed=args.seed, robots=args.robots,
                               comm_range=args.comm_range, operator_speed=args.operator_speed,
                               config=config, faults=mission_faults(mission, args))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    tablet = _tablet(args, sim)
    if tablet is False:
        return 1
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    update, bar = _progress(sim.config.time_limit)
    written = [out / "summary.json"]
    t0 = time.perf_counter()
    stop = StopOnSignal()
    interrupted = False

    def step_done(t: float) -> None:
        stop.check()
        if tablet is not None:
            tablet.after_step(sim)
        if update is not None:
            update(t)

    try:
        with stop, ExitStack() as records:
            if args.bag:
                from bodyguards.record.bag import MissionBag

                records.enter_context(MissionBag(out / "mission.bag", sim))
                written.append(out / "mission.bag")
            if tablet is not None:
                tablet.after_step(sim)  # the page shows the start at once
            sim.run(progress=step_done)
    except KeyboardInterrupt:
        interrupted = True
        print("interrupted: writing what was measured so far", file=sys.stderr)
    finally:
        if bar is not None:
            bar.close()
        result = summary(sim, time.perf_counter() - t0)
        (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    written += _figures(sim, out, args.plot, args.gif)
    print(format_summary(result))
    for path in written:
        print(f"wrote {path}")
    if tablet is not None:
        _linger(tablet, interrupted)
    return 0 if result["status"] in OUTCOMES else 1


def _tablet(args, sim):
    """The tablet session of ``--serve`` (None without it; False after printing an error)."""
    import os

    serve = getattr(args, "serve", None)
    pace = getattr(args, "pace", None)
    if serve is None:
        if pace is not None:
            print("error: --pace: needs --serve (without it the mission runs as fast as it can)", file=sys.stderr)
            return False
        return None
    from bodyguards.tablet.access import KEY_ENV
    from bodyguards.tablet.live import TabletSession

    try:
        session = TabletSession(sim, serve[0], serve[1], 1.0 if pace is None else pace, os.environ.get(KEY_ENV))
        url = session.start()
    except (ValueError, OSError) as err:
        print(f"error: --serve {serve[0]}:{serve[1]}: {err}", file=sys.stderr)
        return False
    print(f"tablet: serving {url}{'?key=...' if session.access.key else ''}", flush=True)
    return session


def _linger(tablet, interrupted: bool) -> None:
    """After the mission the page stays up, showing how it ended, until Ctrl-C or SIGTERM."""
    try:
        if not interrupted:
            print("tablet: mission over; serving until Ctrl-C", flush=True)
            with StopOnSignal() as stop:
                while stop.signum is None:
                    time.sleep(0.2)
    finally:
        stats = tablet.server.stats()
        tablet.close()
        print(f"tablet: {stats['connections']} connections, {stats['dropped']} messages dropped for slow pages, "
              f"rejected {stats['rejected'] or 'nothing'}")


def _figures(sim, out: Path, plot: bool, gif: bool) -> list:
    if not (plot or gif):
        return []
    from bodyguards.viz import figures

    paths = []
    if plot:
        paths.append(figures.mission_figure(sim, out / "mission.png"))
        paths.append(figures.timeline_figure(sim, out / "timeline.png"))
    if gif:
        paths.append(figures.mission_gif(sim, out / "mission.gif"))
    return paths
