"""Command line: ``bodyguards run|check|bench``."""

from __future__ import annotations

import argparse
import sys

from bodyguards import __version__
from bodyguards.bench import options

# `bodyguards bench SUITE` -> the module in bodyguards.bench whose main(args) runs it (imported on use).
BENCH_MODULES = {"core": "core_bench", "sim": "sim_bench", "table1": "table1", "safety": "safety_bench",
                 "faults": "faults_bench", "sensitivity": "sensitivity", "tablet": "tablet_bench"}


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


def _address(text: str) -> tuple[str, int]:
    from bodyguards.tablet.access import parse_address

    try:
        return parse_address(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _pace(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number (or inf), got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The ``bodyguards`` argument parser."""
    parser = argparse.ArgumentParser(prog="bodyguards", description=__doc__)
    parser.add_argument("--version", action="version", version=f"bodyguards {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    bench = commands.add_parser("bench", help="benchmarks that print figures")
    suites = bench.add_subparsers(dest="suite", required=True)
    core = suites.add_parser("core", help="grid core against pyastar2d, scikit-image and OpenCV")
    core.add_argument("--json", action="store_true", help="print records as JSON")
    core.add_argument("--repeats", type=options.positive_int, default=50, help="timed calls per figure")
    core.add_argument("--seed", type=int, default=0, help="seed of the synthetic grids")
    core.add_argument("--grids", type=_grid_list, default=None,
                      help="comma-separated WIDTHxHEIGHT list (default 250x250,325x285,500x500)")
    sim = suites.add_parser("sim", help="simulator speed: simulated seconds per wall second")
    sim.add_argument("--mission", default=None, help="mission YAML (default worlds/office.yaml)")
    sim.add_argument("--robots", type=options.positive_int, default=3)
    sim.add_argument("--seed", type=int, default=0)
    sim.add_argument("--sim-time", type=float, default=None, help="simulated time limit [s] (default: the mission's)")
    sim.add_argument("--method", default="reference", choices=sorted(_methods()),
                     help="strategy in the loop (default reference, the trivial one)")
    sim.add_argument("--repeats", type=options.positive_int, default=1,
                     help="runs of the same mission; the median ratio is reported")
    sim.add_argument("--json", action="store_true")

    _add_experiments(suites)

    from bodyguards.bench import faults_bench, safety_bench, tablet_bench

    safety_bench.add_parser(suites)
    faults_bench.add_parser(suites)
    tablet_bench.add_parser(suites)

    run = commands.add_parser("run", help="run one mission in the embedded simulator")
    run.add_argument("mission", help="mission YAML file, or generated:SEED for the safety bench's world of SEED")
    run.add_argument("--method", default="bodyguards", choices=sorted(_methods()))
    run.add_argument("--robots", type=options.positive_int, default=None, help="overrides the mission's count")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--out", default="results", help="output folder (summary.json)")
    run.add_argument("--comm-range", type=float, default=None, help="[m], inf for full communication")
    run.add_argument("--operator-speed", type=float, default=None, help="[m/s]")
    run.add_argument("--time-limit", type=float, default=None, help="simulated time limit [s] (default: the mission's)")
    run.add_argument("--end-on-violation", action="store_true",
                     help="end the mission 'violated' at the operator's first safety violation")
    options.add_link_arguments(run, "what agents in contact hear of each other: ideal (both ways at once) or "
                                    "packets (one-way packets, as the ROS graph sends them; docs/simulator.md)")
    run.add_argument("--bag", action="store_true", help="write mission.bag (ROS 1, via rosbags)")
    run.add_argument("--plot", action="store_true", help="write mission.png and timeline.png")
    run.add_argument("--gif", action="store_true", help="write mission.gif")
    tablet = run.add_argument_group("the operator's tablet (a live web page; docs/tablet.md)")
    tablet.add_argument("--serve", type=_address, default=None, metavar="[HOST:]PORT",
                        help="serve the page while the mission runs, then until Ctrl-C (HOST default 127.0.0.1; "
                             "another address needs BODYGUARDS_TABLET_KEY)")
    tablet.add_argument("--pace", type=_pace, default=None, metavar="X",
                        help="with --serve: run at X times real time (default 1; inf: as fast as it can)")
    faults = run.add_argument_group("faults (replace the mission's faults: keys)")
    faults.add_argument("--fail", action="append", type=options.failure, default=None, metavar="ROBOT@TIME",
                        help="robot ROBOT stops and falls silent at TIME [s] (repeatable)")
    faults.add_argument("--packet-loss", type=options.probability, default=None, metavar="P",
                        help="each exchange attempt is lost with probability P (retried while in range)")
    faults.add_argument("--pose-noise", type=options.metres, default=None, metavar="M",
                        help="robots' pose error on their local maps, within M [m]")
    faults.add_argument("--range-noise", type=options.metres, default=None, metavar="M",
                        help="each scan's sensing range is off by up to M [m]")

    replay = commands.add_parser("replay", help="the tablet page over a recorded mission (bodyguards run --bag)")
    replay.add_argument("bag", help="mission.bag written by bodyguards run --bag")
    replay.add_argument("--serve", type=_address, required=True, metavar="[HOST:]PORT",
                        help="where to serve the page (HOST default 127.0.0.1; another needs BODYGUARDS_TABLET_KEY)")
    replay.add_argument("--speed", type=_pace, default=1.0, metavar="X", help="playback at X times real time")
    replay.add_argument("--mission", default=None, help="the mission YAML, to show its goal (a bag does not hold it)")

    # Its own parser (bodyguards.field.testbed.main); listed here for --help.
    commands.add_parser("testbed", add_help=False,
                        help="a mission with every agent on its own ROS master in its own network namespace, "
                             "over an emulated radio (root; docs/field_link.md)")
    check = commands.add_parser("check", help="load and validate a mission or a Stage world; print what it holds")
    check.add_argument("mission", help="mission YAML file, or a Stage .world file")
    check.add_argument("--plot", nargs="?", const="", default=None, metavar="PNG",
                       help="write the ground truth as a PNG (default: <file stem>_truth.png here)")
    return parser


def _add_experiments(suites) -> None:
    table1 = suites.add_parser("table1", help="the paper's Table I: methods x worlds x team sizes x seeds")
    table1.add_argument("--methods", type=options.comma_list, default=list(options.TABLE1_METHODS),
                        help=f"comma-separated method names (default {','.join(options.TABLE1_METHODS)})")
    table1.add_argument("--worlds", type=options.comma_list, default=["office", "cave"],
                        help="world names in worlds/ or mission YAML paths (default office,cave)")
    table1.add_argument("--robots", type=options.positive_int_list, default=[1, 2],
                        help="team sizes, one per case (default 1,2: Case1, Case2)")
    options.add_link_arguments(table1, "link model of every run (default ideal: eq:com as the paper states it; "
                                       "docs/simulator.md)")
    options.add_sweep_arguments(table1, seeds=5, out="results/table1")

    sens = suites.add_parser("sensitivity", help="the paper's sensitivity study: velocity ratio or comm range")
    sens.add_argument("--param", required=True, choices=["velocity-ratio", "comm-range"])
    sens.add_argument("--values", type=options.positive_float_list, default=None,
                      help="swept values (default 0.1,0.2,...,1.0 or 1,2,5,10,20,50,100,200 [m])")
    sens.add_argument("--world", default="office", help="world name in worlds/ or mission YAML (default office)")
    sens.add_argument("--method", default="bodyguards")
    sens.add_argument("--robots", type=options.positive_int, default=1, help="team size (default 1)")
    options.add_sweep_arguments(sens, seeds=3, out="results/sensitivity")


def _methods():
    from bodyguards.strategy.registry import METHODS

    return METHODS


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["testbed"]:
        from bodyguards.field import testbed

        return testbed.main(argv[1:])
    args = build_parser().parse_args(argv)
    if args.command == "bench":
        import importlib

        return importlib.import_module(f"bodyguards.bench.{BENCH_MODULES[args.suite]}").main(args)
    if args.command == "replay":
        from bodyguards.tablet import replay

        return replay.main(args)
    from bodyguards import mission_cli as command

    if args.command == "run":
        return command.run_main(args)
    if args.command == "check":
        return command.check_main(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
