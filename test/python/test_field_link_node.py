"""The field_link node between two agents, each on its own ROS master (two rosmasters on this
machine): a robot's packets reach the operator's master, moved into the operator's frame."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HELPER = Path(__file__).with_name("field_link_agent.py")


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _master_env(port: int, namespace: str = "") -> dict:
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "BODYGUARDS_LINK_KEY": "a-mission-key-for-tests"}
    env.pop("ROS_NAMESPACE", None)
    if namespace:
        env["ROS_NAMESPACE"] = namespace
    return env


@pytest.fixture
def two_masters(tmp_path):
    # `make test` installs ROS 1 (tools/system_packages.sh): a missing rosmaster is a failure.
    assert shutil.which("rosmaster"), "rosmaster is not installed (tools/system_packages.sh)"
    ports = [_port(), _port()]
    procs = []
    try:
        for port in ports:
            procs.append(subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=_master_env(port),
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        time.sleep(1.5)
        yield ports, procs
    finally:
        for p in reversed(procs):
            p.kill()
            p.wait()


def _field_link(name: str, master: int, bind: str, peer: str, peer_at: str, pose: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "field_link"), f"_name:={name}", f"_bind:={bind}",
                             f"_peers:={{{peer}: '{peer_at}'}}", f"_world_pose:={pose}"],
                            env=_master_env(master, name), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _listen(master: int) -> subprocess.Popen:
    listener = subprocess.Popen([sys.executable, str(HELPER), "listen", "operator"], env=_master_env(master),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    os.set_blocking(listener.stdout.fileno(), False)
    return listener


def _packets(listener: subprocess.Popen, count: int, timeout: float = 40.0) -> list:
    got = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and len(got) < count:
        line = listener.stdout.readline()
        if line:
            got.append(json.loads(line))
        else:
            time.sleep(0.1)
    return got


def test_a_robots_packets_reach_the_operator_on_its_own_master_also_after_it_is_killed(two_masters):
    (robot_master, operator_master), procs = two_masters
    robot_at, operator_at = f"tcp://127.0.0.1:{_port()}", f"tcp://127.0.0.1:{_port()}"
    # The robot's map frame starts at (10, 0) in the world, the operator's at (0, 0): a point at
    # (1, 1) in robot_0/map is (11, 1) in operator/map.
    robot_link = _field_link("robot_0", robot_master, robot_at, "operator", operator_at, "[10.0, 0.0, 0.0]")
    operator_link = _field_link("operator", operator_master, operator_at, "robot_0", robot_at, "[0.0, 0.0, 0.0]")
    sender = subprocess.Popen([sys.executable, str(HELPER), "send", "robot_0"], env=_master_env(robot_master),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    listener = _listen(operator_master)
    procs += [robot_link, operator_link, sender, listener]
    got = _packets(listener, 3)
    for p in (robot_link, operator_link):
        assert p.poll() is None, p.stderr.read().decode()[-2000:]
    assert len(got) >= 3, f"the operator received {len(got)} packet(s)"
    first = got[0]
    assert first["sender"] == "robot_0" and first["frame"] == "operator/map"
    assert first["position"] == pytest.approx([11.0, 1.0])
    assert first["adversaries"]["adv_0"] == pytest.approx([12.0, 3.0])
    assert first["plan_target"] == pytest.approx([12.0, 2.0])
    assert first["known"] >= 20 * 30
    assert [g["seq"] for g in got] == sorted(g["seq"] for g in got)

    # SIGKILL the operator's master, its link and its listener; start them again. The robot's
    # side is not touched: it connects again by itself and sends the restarted side a whole map.
    master = procs[1]
    for p in (listener, operator_link, master):
        p.kill()
        p.wait()
    procs[1] = subprocess.Popen(["rosmaster", "--core", "-p", str(operator_master)], env=_master_env(operator_master),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.5)
    operator_link = _field_link("operator", operator_master, operator_at, "robot_0", robot_at, "[0.0, 0.0, 0.0]")
    listener = _listen(operator_master)
    procs += [operator_link, listener]
    again = _packets(listener, 2)
    assert robot_link.poll() is None
    assert len(again) >= 2, f"after the restart the operator received {len(again)} packet(s)"
    assert again[0]["seq"] > got[-1]["seq"] and again[0]["known"] >= 20 * 30  # the whole map, at once
