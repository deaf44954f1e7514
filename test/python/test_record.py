"""Mission records: the ROS 1 bag (complete after interrupts and failures) and the figures."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import matplotlib.image
import pytest
from rosbags.rosbag1 import Reader

from bodyguards import core
from bodyguards.record.bag import MissionBag
from bodyguards.sim.config import SimConfig
from bodyguards.sim.engine import Simulation
from bodyguards.strategy.reference import ReferenceStrategy
from bodyguards.viz import figures
from test_sim_rules import CORRIDOR, _params

ROOT = Path(__file__).resolve().parents[2]
SETUP = ROOT / "build" / "devel" / "setup.bash"
TOPICS = {"/operator/map", "/robot_0/map", "/operator/pose", "/robot_0/pose", "/operator/plan",
          "/adversaries", "/events"}


def _sim():
    return Simulation(CORRIDOR, (1.0, 1.0), [(1.0, 1.0)], [core.Adversary((8.0, 0.75), 0.4)],
                      _params((9.25, 1.25)), ReferenceStrategy(return_period=20.0), SimConfig(time_limit=600))


def _stop_at(t_stop: float, error: type):
    def listener(sim):
        if sim.t > t_stop:
            raise error("stop")
    return listener


def _counts(path: Path) -> dict:
    with Reader(path) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def _ros_tool(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", f'source "{SETUP}" && ' + " ".join(args)], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
def test_bag_is_complete_and_readable_after_an_interrupt_or_failure(tmp_path, error):
    sim = _sim()
    sim.listeners.append(_stop_at(15.0, error))
    bag = tmp_path / "mission.bag"
    with pytest.raises(error), MissionBag(bag, sim):
        sim.run()
    counts = _counts(bag)
    assert set(counts) == TOPICS
    assert counts["/robot_0/pose"] >= 30  # every 0.5 s up to the interrupt at 15 s
    assert all(n > 0 for n in counts.values())


def test_bag_passes_rosbag_info_and_check(tmp_path):
    # `make test` installs the rosbag tools and builds the workspace: both must be there.
    assert shutil.which("rosbag") is not None, "rosbag is not installed (tools/system_packages.sh)"
    assert SETUP.exists(), f"{SETUP} is missing: run make build"
    sim = _sim()
    bag = tmp_path / "mission.bag"
    with MissionBag(bag, sim):
        assert sim.run() == "reached"
    info = _ros_tool("rosbag", "info", str(bag))
    assert info.returncode == 0, info.stderr
    assert "bodyguards/CommEvent" in info.stdout and "nav_msgs/OccupancyGrid" in info.stdout
    check = _ros_tool("rosbag", "check", str(bag))
    assert check.returncode == 0, check.stderr
    assert "does not need any migrations" in check.stdout


def test_figures_are_written(tmp_path):
    sim = _sim()
    sim.run()
    for fn, name in ((figures.mission_figure, "mission.png"), (figures.timeline_figure, "timeline.png")):
        image = matplotlib.image.imread(fn(sim, tmp_path / name))
        assert image.shape[0] > 400 and image.shape[1] > 400
        assert image[..., :3].std() > 0.05  # not a blank canvas
    gif = figures.mission_gif(sim, tmp_path / "mission.gif", frames=4)
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
