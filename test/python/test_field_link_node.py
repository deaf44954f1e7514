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
    if not shutil.which("rosmaster"):
        pytest.skip("needs rosmaster (ROS 1)")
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


def test_a_robots_packets_reach_the_operator_on_its_own_master(two_masters):
    (robot_master, operator_master), procs = two_masters
    robot_at, operator_at = f"tcp://127.0.0.1:{_port()}", f"tcp://127.0.0.1:{_port()}"
    script = str(ROOT / "scripts" / "field_link")
    # The robot's map frame starts at (10, 0) in the world, the operator's at (0, 0): a point at
    # (1, 1) in robot_0/map is (11, 1) in operator/map.
    links = [
        subprocess.Popen([sys.executable, script, "_name:=robot_0", f"_bind:={robot_at}",
                          f"_peers:={{operator: '{operator_at}'}}", "_world_pose:=[10.0, 0.0, 0.0]"],
                         env=_master_env(robot_master, "robot_0"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE),
        subprocess.Popen([sys.executable, script, "_name:=operator", f"_bind:={operator_at}",
                          f"_peers:={{robot_0: '{robot_at}'}}", "_world_pose:=[0.0, 0.0, 0.0]"],
                         env=_master_env(operator_master, "operator"), stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)]
    sender = subprocess.Popen([sys.executable, str(HELPER), "send", "robot_0"], env=_master_env(robot_master),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    listener = subprocess.Popen([sys.executable, str(HELPER), "listen", "operator"], env=_master_env(operator_master),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    procs += [*links, sender, listener]
    got = []
    deadline = time.monotonic() + 40
    os.set_blocking(listener.stdout.fileno(), False)
    while time.monotonic() < deadline and len(got) < 3:
        line = listener.stdout.readline()
        if line:
            got.append(json.loads(line))
        else:
            time.sleep(0.1)
    for p in links:
        assert p.poll() is None, p.stderr.read().decode()[-2000:]
    assert len(got) >= 3, f"the operator received {len(got)} packet(s)"
    first = got[0]
    assert first["sender"] == "robot_0" and first["frame"] == "operator/map"
    assert first["position"] == pytest.approx([11.0, 1.0])
    assert first["adversaries"]["adv_0"] == pytest.approx([12.0, 3.0])
    assert first["plan_target"] == pytest.approx([12.0, 2.0])
    assert first["known"] >= 20 * 30
    assert [g["seq"] for g in got] == sorted(g["seq"] for g in got)
