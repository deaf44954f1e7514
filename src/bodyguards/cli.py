"""Command line: ``bodyguards bench core [--json]``."""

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
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    if args.command == "bench" and args.suite == "core":
        from bodyguards.bench import core_bench

        return core_bench.main(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
