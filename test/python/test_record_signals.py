"""Nothing lost: bags are finalized on SIGTERM and Ctrl-C, and survive SIGKILL up to the last flush."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rosbags.rosbag1 import Reader

from test_record import _ros_tool

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "worlds"
BODYGUARDS = Path(sys.executable).with_name("bodyguards")
POSE_PERIOD_NS = 500_000_000  # MissionBag's default pose period
OFFSET_NS = 1_000_000_000  # mission time 0 is stamped 1 s

KILL_SELF = """
import json, os, signal, sys
from bodyguards.record.bag import MissionBag
from bodyguards.strategy.reference import ReferenceStrategy
from bodyguards.sim.runner import build_simulation
from bodyguards.world import load_mission

sim = build_simulation(load_mission(sys.argv[1]), ReferenceStrategy(), seed=0)
bag = MissionBag(sys.argv[2], sim)

def kill(s):
    if s.t >= float(sys.argv[3]):
        print(json.dumps({"flushed": bag.flushed, "flushed_at": bag.flushed_at}), flush=True)
        os.kill(os.getpid(), signal.SIGKILL)

with bag:
    sim.listeners.append(kill)
    sim.run()
"""


def _messages(path: Path) -> dict:
    with Reader(path) as reader:
        stamps: dict = {}
        for connection, stamp, _ in reader.messages():
            stamps.setdefault(connection.topic, []).append(stamp)
    return stamps


def _reindex(bag: Path) -> None:
    result = _ros_tool("rosbag", "reindex", str(bag))
    assert result.returncode == 0, result.stderr


def _start_run(tmp_path: Path) -> subprocess.Popen:
    """``bodyguards run`` of the office with a bag, once the bag has had a few flushes."""
    process = subprocess.Popen([str(BODYGUARDS), "run", str(WORLDS / "office.yaml"), "--bag", "--out", str(tmp_path)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    bag = tmp_path / "mission.bag"
    deadline = time.monotonic() + 120
    while not (bag.exists() and bag.stat().st_size > 1_500_000):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the bag never grew"
        time.sleep(0.2)
    return process


def test_after_sigkill_reindex_recovers_every_message_up_to_the_last_flush(tmp_path):
    bag = tmp_path / "mission.bag"
    run = subprocess.run([sys.executable, "-c", KILL_SELF, str(WORLDS / "tiny_rooms.yaml"), str(bag), "20.3"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == -signal.SIGKILL, run.stderr
    report = json.loads(run.stdout)
    assert 19.0 <= report["flushed_at"] <= 20.5  # flushed at least every second of simulated time
    with pytest.raises(Exception):  # noqa: B017 - the killed bag has no index: unreadable as it is
        _messages(bag)
    _reindex(bag)
    stamps = _messages(bag)
    for topic, count in report["flushed"].items():
        assert len(stamps.get(topic, [])) >= count, topic
    poses = stamps["/robot_0/pose"]
    last_flush_ns = OFFSET_NS + round(report["flushed_at"] * 1e9)
    expected = list(range(OFFSET_NS, last_flush_ns + 1, POSE_PERIOD_NS))
    assert [s for s in poses if s <= last_flush_ns] == expected  # every pose up to the flush, in order


def test_cli_bag_survives_sigkill_up_to_the_last_flush(tmp_path):
    process = _start_run(tmp_path)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=60)
    bag = tmp_path / "mission.bag"
    _reindex(bag)
    poses = _messages(bag)["/operator/pose"]
    assert len(poses) >= 10
    assert poses == list(range(OFFSET_NS, poses[-1] + 1, POSE_PERIOD_NS))  # nothing missing before the end


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_cli_closes_the_bag_and_writes_the_summary_on_sigterm_and_ctrl_c(tmp_path, signum):
    process = _start_run(tmp_path)
    process.send_signal(signum)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 1, err  # interrupted: not a mission outcome
    assert "interrupted" in err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    stamps = _messages(tmp_path / "mission.bag")  # indexed: readable without reindex
    assert len(stamps["/operator/pose"]) >= 10
    last = max(max(v) for v in stamps.values())
    assert last == pytest.approx(OFFSET_NS + summary["sim_time_s"] * 1e9, abs=1e6)  # recorded up to the end
    assert not os.path.exists(tmp_path / "mission.orig.bag")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_stop_signal_is_noted_even_where_an_exception_would_be_lost(signum):
    from bodyguards.signals import StopOnSignal

    before = signal.getsignal(signum)

    class Finalized:
        def __del__(self):  # a handler raising here would be ignored by Python
            os.kill(os.getpid(), signum)

    with StopOnSignal() as stop:
        stop.check()  # nothing asked yet
        Finalized()  # the signal lands inside a finalizer
        with pytest.raises(KeyboardInterrupt):
            stop.check()
    assert signal.getsignal(signum) is before
