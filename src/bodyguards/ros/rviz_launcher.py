"""rviz_launcher: writes the mission's RViz layout to a temporary file and starts rviz with it.

The layout (``bodyguards.viz.rviz_layout``) has one display group per robot of the mission
and the view fitted to the mission's world: from a mission (a name in ``--worlds`` or a
mission YAML with a world), else from the points given with ``--fit`` and the goal of a
hardware briefing (``--briefing config/mission.yaml``, which also gives the team size), with
``--margin`` metres round them.

    rviz_launcher --mission tiny_rooms --worlds worlds --robots 2 [rviz arguments...]
    rviz_launcher --briefing config/mission.yaml --fit 0,0
    rviz_launcher --mission office --print      # write the file, print its path, no rviz

Arguments it does not know (``__name:=rviz``, ``__log:=...`` from roslaunch) go to rviz.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path
from typing import List, Optional, Sequence

import yaml

from bodyguards.viz.rviz_layout import Rect, RvizLayout, write_config


def world_rect(mission: str, worlds: Path) -> Rect:
    """The rectangle of the mission's map in the world frame [m]."""
    from bodyguards.graph.briefing import resolve_mission
    from bodyguards.world.mission import load_mission

    grid = load_mission(resolve_mission(mission, worlds)).truth
    rows, cols = grid.data.shape
    x0, y0 = grid.origin
    return x0, y0, x0 + cols * grid.resolution, y0 + rows * grid.resolution


def fit_rect(points: Sequence[Sequence[float]], margin: float) -> Rect:
    """The rectangle round ``points`` [m], ``margin`` [m] wider on each side."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin


def _point(text: str) -> tuple:
    try:
        x, y = (float(v) for v in text.replace(" ", "").strip("[]()").split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y [m], got {text!r}") from None
    return x, y


def parser() -> argparse.ArgumentParser:
    """The command line."""
    p = argparse.ArgumentParser(prog="rviz_launcher", description=__doc__.splitlines()[0])
    p.add_argument("--mission", help="mission name in --worlds, or a mission YAML")
    p.add_argument("--worlds", type=Path, default=Path(__file__).resolve().parents[3] / "worlds")
    p.add_argument("--fit", type=_point, action="append", default=[], metavar="X,Y",
                   help="without --mission: a point the view must show [m] (repeat)")
    p.add_argument("--briefing", type=Path, help="without --mission: a hardware briefing YAML (goal, robots)")
    p.add_argument("--margin", type=float, default=10.0, help="with --fit: metres round the points")
    p.add_argument("--robots", type=int, help="team size (default: the briefing's)")
    p.add_argument("--out", type=Path, help="the .rviz file to write (default: a temporary file)")
    p.add_argument("--print", action="store_true", help="write the file, print its path and stop")
    return p


def config_for(args: argparse.Namespace) -> Path:
    """Writes the layout the arguments ask for; returns its path."""
    robots, points = args.robots, list(args.fit)
    if args.briefing is not None:
        briefing = yaml.safe_load(args.briefing.read_text()) or {}
        if "goal" in briefing:
            points.append(_point(",".join(str(v) for v in briefing["goal"])))
        robots = robots if robots is not None else int(briefing.get("robots", 0))
    if robots is None:
        raise ValueError("give --robots (or a --briefing with robots)")
    if args.mission:
        rect = world_rect(args.mission, args.worlds)
    elif points:
        rect = fit_rect(points, args.margin)
    else:
        raise ValueError("give --mission, or --fit X,Y / --briefing with a goal")
    out = args.out
    if out is None:  # one file per layout, written again at each start: nothing piles up
        home = Path(os.environ.get("ROS_HOME", Path.home() / ".ros"))
        name = Path(args.mission).stem if args.mission else "hardware"
        out = home / "bodyguards" / f"{name}_{robots}_robots.rviz"
        out.parent.mkdir(parents=True, exist_ok=True)
    return write_config(RvizLayout(robots=robots, world=rect), out)


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of ``scripts/rviz_launcher``."""
    args, rest = parser().parse_known_args(sys.argv[1:] if argv is None else argv)
    try:
        path = config_for(args)
    except (ValueError, OSError) as err:
        print(f"rviz_launcher: {err}", file=sys.stderr)
        return 2
    if args.print:
        print(path)
        return 0
    rviz = shutil.which("rviz")
    if rviz is None:
        print("rviz_launcher: rviz is not installed (Debian: apt-get install rviz)", file=sys.stderr)
        return 1
    os.execv(rviz, [rviz, "-d", str(path), *rest])
    return 1  # not reached
