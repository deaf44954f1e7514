"""Every launch file passes roslaunch's own check (what ``roslaunch_add_file_check`` runs).

Launch files meant to be included get the arguments their includer gives; the Scout-mini
launch file is checked with this package's own mapper and navigator, since gmapping, move_base
and the Scout-mini driver are not packaged for this platform.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import roslaunch.rlutil

LAUNCH = Path(__file__).resolve().parents[2] / "launch"
ARGS = {
    "platform_nav.launch": ["name:=robot_0"],
    "sim_robot.launch": ["index:=0"],
    "testbed_agent.launch": ["agent:=robot_0", f"peers:={LAUNCH.parent / 'config' / 'field_peers.yaml'}"],
    "scout_mini.launch": ["slam:=bodyguards", "nav:=bodyguards", "base:=false", "static_laser_tf:=false"],
}


def test_every_launch_file_is_listed():
    assert {p.name for p in LAUNCH.glob("*.launch")} >= set(ARGS)


@pytest.mark.parametrize("name", sorted(p.name for p in LAUNCH.glob("*.launch")))
def test_launch_file_passes_roslaunch_check(name, monkeypatch):
    # roslaunch reads `name:=value` arguments from the command line.
    monkeypatch.setattr(sys, "argv", ["roslaunch-check", str(LAUNCH / name), *ARGS.get(name, [])])
    error = roslaunch.rlutil.check_roslaunch(str(LAUNCH / name))
    assert error is None, f"{name}: {error}"
