"""Command-line options shared by the experiment sweeps, and their checks (one-line errors)."""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional, Sequence

from bodyguards.bench.runs import world_path

# The methods of Table I (tab:comparison), in the table's order; ``etc-literal`` is ours.
TABLE1_METHODS = ("bodyguards", "tare", "poi", "fsmp", "etc", "etc-literal", "ttc", "nprz")


def comma_list(text: str) -> List[str]:
    """``a,b,c`` -> ``["a", "b", "c"]`` (blanks dropped)."""
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise argparse.ArgumentTypeError("expected a comma-separated list")
    return items


def positive_int_list(text: str) -> List[int]:
    """``1,2`` -> ``[1, 2]``, each >= 1, no repeats."""
    try:
        values = [int(item) for item in comma_list(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None
    if any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"every value must be >= 1, got {text!r}")
    return list(dict.fromkeys(values))


def positive_float_list(text: str) -> List[float]:
    """``0.1,0.5,inf`` -> floats, each > 0, no repeats."""
    try:
        values = [float(item) for item in comma_list(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if any(not v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"every value must be > 0, got {text!r}")
    return list(dict.fromkeys(values))


def positive_int(text: str) -> int:
    """An integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def failure(text: str):
    """``ROBOT@TIME`` (``--fail``) as a :class:`~bodyguards.world.faults.RobotFailure`."""
    from bodyguards.world.faults import parse_failure

    try:
        return parse_failure(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def probability(text: str) -> float:
    """A number in [0, 1]."""
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1], got {text}")
    return value


def metres(text: str) -> float:
    """A finite number of metres >= 0."""
    value = float(text)
    if not (value >= 0.0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0 [m], got {text}")
    return value


def seconds(text: str) -> float:
    """A finite number of seconds >= 0."""
    value = float(text)
    if not (value >= 0.0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0 [s], got {text}")
    return value


def add_link_arguments(parser: argparse.ArgumentParser, link_help: str) -> None:
    """``--link`` (a link model, default ``SimConfig.link``) and ``--latency`` (default ``SimConfig.latency``)."""
    from bodyguards.sim.config import LINK_MODELS, SimConfig

    parser.add_argument("--link", choices=LINK_MODELS, default=SimConfig.link, help=link_help)
    parser.add_argument("--latency", type=seconds, default=SimConfig.latency, metavar="S",
                        help="with --link packets: a packet's time in flight [s]")


def add_sweep_arguments(parser: argparse.ArgumentParser, seeds: int, out: str) -> None:
    """``--seeds --workers --scheduler --out``, as every sweep takes them."""
    positive = positive_int
    parser.add_argument("--seeds", type=positive, default=seeds, help=f"seeds 0..N-1 per setting (default {seeds})")
    parser.add_argument("--workers", type=positive, default=None, help="local processes (default: all cores)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask cluster at this scheduler address instead (e.g. tcp://host:8786)")
    parser.add_argument("--out", default=out, help=f"output folder (default {out})")


def check_methods(names: Sequence[str]) -> Optional[List[str]]:
    """``names`` if all are in METHODS; else prints one line naming the unknown ones and returns None."""
    from bodyguards.strategy.registry import METHODS

    unknown = [name for name in names if name not in METHODS]
    if unknown:
        print(f"error: unknown method{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
              f"(known: {', '.join(sorted(METHODS))})", file=sys.stderr)
        return None
    return list(dict.fromkeys(names))


def check_worlds(worlds: Sequence[str]) -> Optional[List[str]]:
    """World names or mission paths (paths made absolute for remote workers); None after a one-line error."""
    resolved = []
    for world in worlds:
        path = world_path(world)
        if not path.is_file():
            print(f"error: no mission file {path} for world {world!r}", file=sys.stderr)
            return None
        resolved.append(str(path) if world.endswith((".yaml", ".yml")) else world)
    return list(dict.fromkeys(resolved))
