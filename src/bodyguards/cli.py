"""Command line: ``bodyguards run|check|bench``."""

from __future__ import annotations

import argparse
import sys

from bodyguards import __version__


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _grid_list(text: str) -> tuple[tuple[int, int], ...]:
    grids = []
    for item in text.split(","):
        try:
            w, h = (int(v) for v in item.lower().split("x"))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {item!r}") from None
        if w < 8 or h < 8:
            raise argparse.ArgumentTypeError(f"grid {item!r} is smaller than 8x8")
        grids.append((w, h))
    return tuple(grids)


def build_parser() -> argparse.ArgumentParser:
    """The ``bodyguards`` argument parser."""
    parser = argparse.ArgumentParser(prog="bodyguards", description=__doc__)
    parser.add_argument("--version", action="version", version=f"bodyguards {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    bench = commands.add_parser("bench", help="benchmarks that print figures")
    suites = bench.add_subparsers(dest="suite", required=True)
    core = suites.add_parser("core", help="grid core against pyastar2d, scikit-image and OpenCV")
    core.add_argument("--json", action="store_true", help="print records as JSON")
    core.add_argument("--repeats", type=_positive_int, default=50, help="timed calls per figure")
    core.add_argument("--seed", type=int, default=0, help="seed of the synthetic grids")
    core.add_argument("--grids", type=_grid_list, default=None,
                      help="comma-separated WIDTHxHEIGHT list (default 250x250,325x285,500x500)")
    sim = suites.add_parser("sim", help="simulator speed: simulated seconds per wall second")
    sim.add_argument("--mission", default=None, help="mission YAML (default worlds/office.yaml)")
    sim.add_argument("--robots", type=_positive_int, default=3)
    sim.add_argument("--seed", type=int, default=0)
    sim.add_argument("--sim-time", type=float, default=None, help="simulated time limit [s] (default: the mission's)")
    sim.add_argument("--json", action="store_true")

    run = commands.add_parser("run", help="run one mission in the embedded simulator")
    run.add_argument("mission", help="mission YAML file")
    run.add_argument("--method", default="bodyguards", choices=sorted(_methods()))
    run.add_argument("--robots", type=_positive_int, default=None, help="overrides the mission's count")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--out", default="results", help="output folder (summary.json)")
    run.add_argument("--comm-range", type=float, default=None, help="[m], inf for full communication")
    run.add_argument("--operator-speed", type=float, default=None, help="[m/s]")
    run.add_argument("--bag", action="store_true", help="write mission.bag (ROS 1, via rosbags)")
    run.add_argument("--plot", action="store_true", help="write mission.png and timeline.png")
    run.add_argument("--gif", action="store_true", help="write mission.gif")

    check = commands.add_parser("check", help="load and validate a mission; print what it holds")
    check.add_argument("mission", help="mission YAML file")
    return parser


def _methods():
    from bodyguards.sim.command import METHODS

    return METHODS


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    if args.command == "bench" and args.suite == "core":
        from bodyguards.bench import core_bench

        return core_bench.main(args)
    if args.command == "bench" and args.suite == "sim":
        from bodyguards.bench import sim_bench

        return sim_bench.main(args)
    from bodyguards.sim import command

    if args.command == "run":
        return command.run_main(args)
    if args.command == "check":
        return command.check_main(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
