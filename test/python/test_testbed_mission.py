"""A whole mission on the field test bed (``bodyguards testbed``): tiny_rooms with 2 robots, every
agent on its own ROS master in its own network namespace, packets only over the field links,
with 20 % of packets lost on every link that holds, 50 ms delay each way, each host's sending
capped at 1 Mbit/s (the air: ``field/air.py``);
at 8 s every process on robot_1's host is killed (SIGKILL: master, platform, nodes, link) and
5 s later its launch starts again, its platform where the base had stopped. At 8 s the team is
still within a few metres of the start, so the restarted robot is in radio range of a peer
again; killed at 30 s, it now and then (1 run in 8) stayed out of range until the goal was
reached and never had a map to receive, which tested nothing about the restart.

The others go on and the operator reaches the goal with no violation; the restarted robot
gets maps again (whole ones: its link is a new session to its peers); every host ran its own
master and only its own agent's nodes; every host sent over the radio, maps as deltas far
smaller than whole maps, and refused nothing but the odd frame a dropped connection cut in two;
every heartbeat's round trip took at least the delay both ways; no namespace is left behind.
Needs root, network namespaces and TAP devices; where they cannot be made the test is skipped
with the reason printed (``pytest -rs``). About two minutes.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from bodyguards.field import testbed_net
from bodyguards.field.testbed import Referee
from bodyguards.field.testbed import TestbedConfig as BedConfig  # not a test class

AGENTS = ("operator", "robot_0", "robot_1")


def _bed_namespaces() -> list:
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout.split()
    return [ns for ns in listed if ns.startswith(testbed_net.PREFIX) and ns.endswith(str(os.getpid()))]


def _node_logs(folder: Path) -> set:
    """The nodes whose logs a host's roslaunch wrote (``<namespace>-<node>-<n>.log``)."""
    latest = folder / "ros" / "log" / "latest"
    return {p.name for p in latest.glob("*.log")}


def test_tiny_rooms_reaches_the_goal_with_every_agent_on_its_own_master_over_a_lossy_capped_radio(tmp_path):
    reason = testbed_net.unavailable()
    if reason:
        pytest.skip(reason)
    cfg = BedConfig(mission="tiny_rooms", robots=2, seed=0, rate=1.0, loss=0.2, rate_kbit=1000.0, delay_ms=50.0,
                    startup_s=15.0, out=str(tmp_path), restart="robot_1@8", down_s=5.0)
    try:
        result = Referee(cfg).run()
    finally:
        left = _bed_namespaces()
    assert not left, f"namespaces left behind: {left}"
    bed = result["testbed"]
    assert result["status"] == "reached", (result["status"], bed["log"])
    assert result["safety_violations"] == 0
    assert bed["hosts_reported"] == sorted(AGENTS)
    assert [line.split(" at ")[0] for line in bed["log"]] == ["robot_1: host killed", "robot_1: host started again"]
    after = json.loads((tmp_path / "robot_1" / "link_counts.json").read_text())  # its link since the restart
    assert after["frames_received"].get("map", 0) > 0 and after["frames_sent"].get("map", 0) > 0
    assert bed["control_refused"] == []
    # Nothing refused for its key, sender or receiver. Under loss ZeroMQ now and then hands a
    # ROUTER one multipart frame as two halves when a connection drops mid-frame: each half is
    # refused as malformed (and counted) and the map goes again; a few per mission, no more.
    for agent, refused in bed["link_refused"].items():
        assert set(refused) <= {"malformed"} and refused.get("malformed", 0) <= 10, (agent, refused)
    assert bed["radio_link_changes"] >= 2  # the radio opened and closed links as the agents moved
    radio = [json.loads(line) for line in (tmp_path / "radio.jsonl").read_text().splitlines()]
    assert len(radio) == bed["radio_link_changes"] and set(radio[-1]["positions"]) == set(AGENTS)
    for agent in AGENTS:
        logs = _node_logs(tmp_path / agent)
        assert "master.log" in logs, f"{agent}: no master of its own"
        others = [name for name in logs if any(name.startswith(f"{o}-") for o in AGENTS if o != agent)]
        assert not others, f"{agent}'s master ran other agents' nodes: {others}"
        assert any(name.startswith(f"{agent}-field_link") for name in logs)
        assert bed["link_frames_sent"][agent].get("map", 0) > 0, f"{agent} sent no map over the radio"
        assert bed["link_bytes_sent_by_kind"][agent]["map"] < bed["whole_map_bytes"][agent] / 5
        # each heartbeat's round trip crossed the air twice: at least the delay both ways
        rtts = [r for r in bed["link_rtt_s"][agent].values() if r == r]
        assert rtts and min(rtts) >= 2 * cfg.delay_ms / 1000.0, (agent, bed["link_rtt_s"][agent])
    assert all(bed["air"]["frames"][agent] > 0 for agent in AGENTS)
