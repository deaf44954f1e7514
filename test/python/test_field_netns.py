"""The field link between two hosts: two network namespaces joined by a veth pair that loses
packets, is cut, and comes back. Each end measures its link and gets it back by itself.

The loss comes from nftables (``numgen random``), which works where ``tc netem`` does not: this
machine's kernel has no netem ("Specified qdisc kind is unknown"), so no delay is added. Packets
are dropped as they arrive (the input hook), so the sender learns nothing, as over a radio (a
drop on the output hook fails the send, and TCP resends at once). Heartbeats go by UDP, so under
30 % random loss the quality reads what the radio delivers, about 0.7; the data (latest-only
messages over ZeroMQ's TCP) still gets through, late. A cut link loses everything: the quality
falls to 0 within a window and no data comes; back, both come back by themselves, also after
a cut of a minute (within two of the link's own 5 s windows). Needs ``ip``
and ``nft`` (tools/system_packages.sh installs them; missing, the tests fail) and root; where
network namespaces cannot be made (not root, or a sandbox that forbids them) the tests are
skipped with the reason printed (``pytest -rs``).
Every namespace and link it made is removed, also on failure.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time

import pytest

LOSS = 0.3
WINDOW_S = 1.0
HEARTBEAT_S = 0.05  # twenty to a window: the lossy phase's mean quality is over about 150 heartbeats
# A link that holds reads at least this; on a loaded machine the probes themselves send some late.
# A cut link reads below 0.1.
HOLDS = 0.7
# A link losing LOSS reads 1 - LOSS, within this (about four standard deviations of the mean
# over the lossy phase's heartbeats, each lost at random).
LOSS_READ_WITHIN = 0.15
# [s] a clean start (both ends start up and connect), then loss, a cut, the link back.
CLEAN_S, LOSSY_S, CUT_S, RESTORED_S = 4.0, 8.0, 4.0, 6.0
# After the link is back: a window to fill with heartbeats again, with room for a loaded machine.
RECOVERY_S = 2 * WINDOW_S + 1.0


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check)


def _nft(ns: str, rules: str) -> None:
    subprocess.run(["ip", "netns", "exec", ns, "nft", rules], check=True, capture_output=True, text=True)


def _drop(ns: str, dev: str, percent: int) -> None:
    """``dev`` in ``ns`` loses ``percent`` % of what arrives on it from now on (nftables, on input:
    the sender learns nothing, as over a radio)."""
    _nft(ns, "flush chain inet bg in")
    if percent >= 100:
        _nft(ns, f"add rule inet bg in iifname {dev} drop")
    elif percent > 0:
        _nft(ns, f"add rule inet bg in iifname {dev} numgen random mod 100 < {percent} drop")


def _netns_or_reason() -> str:
    """Why network namespaces cannot be made here ("" when they can): the only reasons to skip."""
    if os.geteuid() != 0:
        return "needs root to make network namespaces"
    probe = f"bgprobe{os.getpid()}"
    made = _ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"cannot make a network namespace here: {made.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    return ""


@pytest.fixture
def two_hosts():
    # `make test` installs iproute2 and nftables (tools/system_packages.sh): their absence fails.
    missing = [tool for tool in ("ip", "nft") if not shutil.which(tool)]
    assert not missing, f"not installed: {', '.join(missing)} (tools/system_packages.sh)"
    reason = _netns_or_reason()
    if reason:
        pytest.skip(reason)
    tag = str(os.getpid())
    hosts = [(f"bga{tag}", f"bgva{tag}"[:15], "10.231.7.1"), (f"bgb{tag}", f"bgvb{tag}"[:15], "10.231.7.2")]
    try:
        for ns, _, _ in hosts:
            _ip("netns", "add", ns)
            _ip("-n", ns, "link", "set", "lo", "up")
        _ip("link", "add", hosts[0][1], "type", "veth", "peer", "name", hosts[1][1])
        for ns, dev, addr in hosts:
            _ip("link", "set", dev, "netns", ns)
            _ip("-n", ns, "addr", "add", f"{addr}/24", "dev", dev)
            _ip("-n", ns, "link", "set", dev, "up")
            _nft(ns, "add table inet bg; add chain inet bg in { type filter hook input priority 0; }")
        yield hosts
    finally:
        for ns, _, _ in hosts:
            _ip("netns", "del", ns, check=False)  # takes its end of the veth pair and its rules with it
        assert not [ns for ns in _ip("netns", "list").stdout.split() if ns in {h[0] for h in hosts}]


def test_each_end_measures_its_link_through_loss_and_a_cut_and_gets_it_back(two_hosts):
    (a, va, a_ip), (b, vb, b_ip) = two_hosts
    env = {**os.environ, "BODYGUARDS_LINK_KEY": "test-mission-key-0123"}
    seconds = CLEAN_S + LOSSY_S + CUT_S + RESTORED_S
    common = ["--seconds", f"{seconds - 1:g}", "--heartbeat", f"{HEARTBEAT_S:g}", "--window", f"{WINDOW_S:g}",
              "--report", "0.25"]
    t0 = time.monotonic()
    ends = [subprocess.Popen(["ip", "netns", "exec", ns, sys.executable, "-m", "bodyguards.field.probe", "--me", me,
                              "--bind", f"tcp://{here}:7400", "--peer", f"{peer}=tcp://{there}:7400", *common],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
            for ns, me, here, peer, there in ((a, "robot_0", a_ip, "operator", b_ip),
                                              (b, "operator", b_ip, "robot_0", a_ip))]
    try:
        for percent, lasting in ((round(LOSS * 100), CLEAN_S), (100, LOSSY_S), (0, CUT_S)):
            time.sleep(lasting)
            for ns, dev in ((a, va), (b, vb)):
                _drop(ns, dev, percent)  # 100: out of range, nothing gets through
        outputs = [end.communicate(timeout=60) for end in ends]
    finally:
        for end in ends:
            end.kill()
    for end, (out, err) in zip(ends, outputs):
        assert end.returncode == 0, err
        lines = [json.loads(line) for line in out.splitlines()]
        at = [(r["t"] - t0, r) for r in lines]

        def during(lo, hi, what="quality", at=at):
            return [r[what] for t, r in at if lo <= t <= hi]

        clean = during(CLEAN_S - 0.8, CLEAN_S)
        assert clean and min(clean) >= HOLDS, clean
        lossy = during(CLEAN_S + WINDOW_S, CLEAN_S + LOSSY_S - 0.1)
        assert lossy and abs(sum(lossy) / len(lossy) - (1 - LOSS)) <= LOSS_READ_WITHIN, lossy
        data_ages = during(CLEAN_S + 0.5, CLEAN_S + LOSSY_S, "data_age_s")
        assert min(data_ages) < 0.5, data_ages  # TCP resends what is lost: the data comes, late
        cut_at = CLEAN_S + LOSSY_S
        cut = during(cut_at + WINDOW_S + 0.8, cut_at + CUT_S)  # the rules take a moment on a loaded machine
        assert cut and max(cut) < 0.1, cut
        data_ages = during(cut_at + WINDOW_S + 0.8, cut_at + CUT_S, "data_age_s")
        assert data_ages and min(data_ages) >= WINDOW_S, data_ages  # nothing comes through a cut
        back = during(cut_at + CUT_S + RECOVERY_S, seconds)
        assert back and sum(back) / len(back) >= HOLDS, back  # heard again by itself, no restart
        # ... and ZeroMQ made a new connection by itself: the data flows again.
        assert lines[-1]["final"] and lines[-1]["data_age_s"] < 1.0, lines[-1]
        assert lines[-1]["rejected"] == {} and lines[-1]["rtt_s"] < 0.2


def test_the_radio_opens_and_closes_the_link_from_eq_com_on_the_ground_truth(two_hosts):
    """Two agents walk apart behind a wall and back: the radio (field/radio.py) cuts their link
    while eq:com does not hold on the true map, and each end's measured quality follows."""
    from bodyguards.field.radio import NftRadio
    from conftest import ascii_grid

    (a, _, a_ip), (b, _, b_ip) = two_hosts
    hall = ascii_grid(["##########", "#........#", "#...#....#", "#...#....#", "##########"])
    radio = NftRadio({"robot_0": (a, a_ip), "operator": (b, b_ip)}, hall, comm_range=5.0)
    near = {"robot_0": (1.5, 2.5), "operator": (2.5, 2.5)}
    behind_the_wall = {"robot_0": (6.5, 2.5), "operator": (2.5, 2.5)}
    env = {**os.environ, "BODYGUARDS_LINK_KEY": "test-mission-key-0123"}
    phases = ((near, 4.0), (behind_the_wall, 4.0), (near, 6.0))
    seconds = sum(d for _, d in phases)
    assert radio.update(near)
    ends = [subprocess.Popen(["ip", "netns", "exec", ns, sys.executable, "-m", "bodyguards.field.probe", "--me", me,
                              "--bind", f"tcp://{here}:7400", "--peer", f"{peer}=tcp://{there}:7400", "--seconds",
                              f"{seconds - 0.5:g}", "--heartbeat", "0.1", "--window", f"{WINDOW_S:g}", "--report",
                              "0.25"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
            for ns, me, here, peer, there in ((a, "robot_0", a_ip, "operator", b_ip),
                                              (b, "operator", b_ip, "robot_0", a_ip))]
    t0 = time.monotonic()
    try:
        for positions, lasting in phases:
            radio.update(positions)
            time.sleep(lasting)
        outputs = [end.communicate(timeout=60) for end in ends]
    finally:
        for end in ends:
            end.kill()
    assert radio.changes == 3
    for end, (out, err) in zip(ends, outputs):
        assert end.returncode == 0, err
        lines = [json.loads(line) for line in out.splitlines()]
        at = [(r["t"] - t0, r["quality"]) for r in lines]
        assert min(q for t, q in at if 3.0 <= t <= 4.0) >= HOLDS
        assert max(q for t, q in at if 4.0 + WINDOW_S + 0.8 <= t <= 8.0) < 0.1
        back = [q for t, q in at if t >= 8.0 + RECOVERY_S]
        assert back and sum(back) / len(back) >= HOLDS, back
        assert lines[-1]["data_age_s"] < 1.0, lines[-1]  # the data flows again, over a new connection


def test_a_link_cut_for_a_minute_comes_back_within_two_windows_without_a_restart(two_hosts):
    """With the field link's own heartbeat period and window (0.5 s, 5 s): a 60 s cut, then both
    ends hear each other again, eq:com's quality back above one half and the data flowing,
    within two windows of the link's return; nothing was restarted."""
    (a, va, a_ip), (b, vb, b_ip) = two_hosts
    env = {**os.environ, "BODYGUARDS_LINK_KEY": "test-mission-key-0123"}
    clean_s, cut_s, back_s, window_s = 6.0, 60.0, 14.0, 5.0
    seconds = clean_s + cut_s + back_s
    ends = [subprocess.Popen(["ip", "netns", "exec", ns, sys.executable, "-m", "bodyguards.field.probe", "--me", me,
                              "--bind", f"tcp://{here}:7400", "--peer", f"{peer}=tcp://{there}:7400", "--seconds",
                              f"{seconds - 1:g}", "--heartbeat", "0.5", "--window", f"{window_s:g}", "--report", "0.5"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
            for ns, me, here, peer, there in ((a, "robot_0", a_ip, "operator", b_ip),
                                              (b, "operator", b_ip, "robot_0", a_ip))]
    t0 = time.monotonic()
    try:
        time.sleep(clean_s)
        for ns, dev in ((a, va), (b, vb)):
            _drop(ns, dev, 100)
        time.sleep(cut_s)
        back_at = time.monotonic() - t0
        for ns, dev in ((a, va), (b, vb)):
            _drop(ns, dev, 0)
        outputs = [end.communicate(timeout=60) for end in ends]  # about 160 lines each: the pipe holds them
    finally:
        for end in ends:
            end.kill()
    for end, (out, err) in zip(ends, outputs):
        assert end.returncode == 0, err
        at = [(r["t"] - t0, r) for r in map(json.loads, out.splitlines())]
        assert max(r["quality"] for t, r in at if clean_s + window_s + 1.0 <= t <= back_at) < 0.1  # cut
        holds = next((t for t, r in at if t > back_at and r["quality"] >= 0.5), None)
        flows = next((t for t, r in at if t > back_at + 0.5 and (r["data_age_s"] or 99) < 1.0), None)
        assert holds is not None and holds - back_at <= 2 * window_s, (holds, back_at)
        assert flows is not None and flows - back_at <= 2 * window_s, (flows, back_at)
        assert at[-1][1]["final"] and at[-1][1]["data_age_s"] < 1.0 and at[-1][1]["rejected"] == {}
