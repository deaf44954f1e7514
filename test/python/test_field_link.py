"""The field link's endpoints over real ZeroMQ sockets on this machine (bodyguards.field.link)."""

from __future__ import annotations

import math
import socket
import time

import numpy as np
import pytest

from bodyguards.field.link import FieldLink, LinkConfig
from bodyguards.field.quality import QualityConfig
from bodyguards.field.wire import Frame, datagram, seal

KEY = b"mission-key-0123456789"
CONFIG = LinkConfig(quality=QualityConfig(heartbeat_period=0.1, window=1.0), ack_timeout=0.3, retries=2)


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def pair():
    a_at, b_at = f"tcp://127.0.0.1:{_port()}", f"tcp://127.0.0.1:{_port()}"
    links = {"a": FieldLink("robot_0", a_at, {"operator": b_at}, KEY, CONFIG),
             "b": FieldLink("operator", b_at, {"robot_0": a_at}, KEY, CONFIG)}
    yield links, a_at, b_at
    for link in links.values():
        link.close()


def _run(links, seconds: float, until=None):
    """Ticks and polls both ends; returns what each received."""
    got = {name: [] for name in links}
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for name, link in links.items():
            link.tick()
            got[name] += link.poll(0.005)
        if until is not None and until(got):
            break
    return got


def test_heartbeats_give_both_ends_a_full_quality_and_a_round_trip(pair):
    links, _, _ = pair
    _run(links, 2.0)
    assert links["a"].link_quality("operator") >= 0.8
    assert links["b"].link_quality("robot_0") >= 0.8
    assert 0.0 <= links["a"].quality["operator"].rtt < 0.2


def test_a_map_goes_whole_then_as_a_delta_and_is_acked(pair):
    links, _, _ = pair
    _run(links, 0.5)
    grid = np.full((200, 200), -1, np.int8)
    grid[:80] = np.random.default_rng(0).choice(np.array([0, 100], np.int8), (80, 200), p=[0.9, 0.1])
    links["a"].send_map("operator", grid, 1)
    got = _run(links, 2.0, until=lambda g: any(r.kind == "map" for r in g["b"]))
    np.testing.assert_array_equal(next(r.map for r in got["b"] if r.kind == "map"), grid)
    _run(links, 0.3)  # the ack
    grid2 = grid.copy()
    grid2[80:82, :30] = 100
    sent = links["a"].send_map("operator", grid2, 2)
    assert not sent.full and len(sent.body) < 200
    got = _run(links, 2.0, until=lambda g: any(r.kind == "map" for r in g["b"]))
    np.testing.assert_array_equal(next(r.map for r in got["b"] if r.kind == "map"), grid2)
    counts = links["a"].counts
    assert counts.bytes_sent["map"] < grid.size  # whole map compressed, then a delta: less than the raw cells


def test_latest_only_keeps_the_newest_and_nothing_queues_towards_a_peer_that_is_down():
    here = f"tcp://127.0.0.1:{_port()}"
    nobody = f"tcp://127.0.0.1:{_port()}"
    link = FieldLink("robot_0", here, {"operator": nobody}, KEY, CONFIG)
    try:
        for k in range(100):
            link.send_latest("operator", "pose", str(k).encode())
            link.tick()
        assert list(link._latest.values()) == [({"topic": "pose"}, b"99")]
        assert link.counts.frames_sent["latest"] == 0 and link.counts.not_sent["latest"] >= 100
    finally:
        link.close()


def test_a_peer_that_restarts_is_heard_again_without_a_restart_here_and_gets_a_whole_map(pair):
    links, _, b_at = pair
    _run(links, 0.5)
    grid = np.zeros((100, 100), np.int8)
    links["a"].send_map("operator", grid, 1)
    _run(links, 1.0, until=lambda g: any(r.kind == "map" for r in g["b"]))
    _run(links, 0.3)
    links["b"].close()  # the operator's link node dies
    del links["b"]
    _run(links, 1.5)
    assert links["a"].link_quality("operator") < 0.2
    links["b"] = FieldLink("operator", b_at, {"robot_0": links["a"].address}, KEY, CONFIG)
    _run(links, 2.0)
    assert links["a"].link_quality("operator") > 0.6  # ZeroMQ connected again by itself
    grid[0, 0] = 100
    sent = links["a"].send_map("operator", grid, 2)
    assert sent.full  # the restarted side holds nothing: a whole map, not a delta on one it lost
    got = _run(links, 2.0, until=lambda g: any(r.kind == "map" for r in g["b"]))
    np.testing.assert_array_equal(next(r.map for r in got["b"] if r.kind == "map"), grid)


def test_frames_with_another_key_from_outside_the_mission_or_too_large_are_counted_and_dropped(pair):
    import zmq

    links, _, b_at = pair
    context = zmq.Context.instance()
    intruder = context.socket(zmq.DEALER)
    intruder.setsockopt(zmq.LINGER, 0)
    intruder.setsockopt(zmq.IDENTITY, b"intruder")
    intruder.connect(b_at)
    try:
        time.sleep(0.2)
        intruder.send_multipart(seal(Frame("latest", "robot_0", "operator", 99, 0.0, {"topic": "x"}), b"w" * 32))
        intruder.send_multipart(seal(Frame("latest", "robot_9", "operator", 99, 0.0, {"topic": "x"}), KEY))
        intruder.send_multipart([b"BGF1", b"{", b"", b"short"])
        intruder.send_multipart([b"\x00" * (10 * CONFIG.max_frame_bytes)])  # ZeroMQ drops it (MAXMSGSIZE)
        got = _run({"b": links["b"]}, 1.0)
        assert got["b"] == []
        rejected = links["b"].counts.rejected
        assert rejected["auth"] >= 2 and rejected["sender"] >= 1
    finally:
        intruder.close(0)


def test_heartbeats_go_by_udp_and_forged_replayed_or_other_datagrams_are_refused(pair):
    links, _, b_at = pair
    _run(links, 0.5)
    operator = links["b"]
    heard = operator.counts.frames_received["heartbeat"]
    assert heard >= 3 and operator.counts.frames_received.get("map", 0) == 0
    assert links["a"].counts.bytes_sent["heartbeat"] > 0
    host, port = b_at[len("tcp://"):].rsplit(":", 1)
    session = links["a"].session
    beat = Frame("heartbeat", "robot_0", "operator", 10**6, 0.0, {"echo": None, "held": 0.0, "session": session})
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as intruder:
        to = (host, int(port))
        intruder.sendto(datagram(seal(beat, b"w" * 32)), to)  # another key
        intruder.sendto(datagram(seal(Frame("heartbeat", "robot_9", "operator", 1, 0.0), KEY)), to)  # not ours
        intruder.sendto(datagram(seal(Frame("map", "robot_0", "operator", 10**6, 0.0, {"session": session}), KEY)),
                        to)  # a map by UDP
        intruder.sendto(b"\x00\x00\x00\x09BGF1", to)
        replayed = datagram(seal(Frame("heartbeat", "robot_0", "operator", 1, 0.0,
                                       {"echo": None, "held": 0.0, "session": session}), KEY))
        intruder.sendto(replayed, to)  # an old seq of this session: not heard again
        old = datagram(seal(Frame("heartbeat", "robot_0", "operator", 5, 0.0,
                                  {"echo": None, "held": 0.0, "session": session + 1}), KEY))
        intruder.sendto(old, to)  # an earlier session's, played back: no restart
        time.sleep(0.1)
        before = operator.counts.frames_received["heartbeat"]
        operator.poll(0.05)
    rejected = operator.counts.rejected
    assert rejected["auth"] == 1 and rejected["sender"] == 1 and rejected["malformed"] == 2, rejected
    assert rejected["replay"] == 1, rejected
    assert operator.counts.frames_received["heartbeat"] == before  # the replay is not heard again
    assert operator.session and operator.sessions.current("robot_0") == session  # nothing forged took a new session


def test_quality_reads_the_heartbeats_that_arrive_not_a_stalled_stream(pair):
    """By UDP each heartbeat stands alone: the peer's every other heartbeat lost reads 0.5,
    where over TCP one lost segment would hold back all that follow it."""
    links, _, _ = pair
    _run(links, 1.2)
    beacon = links["a"]._beacon
    send, sent = beacon.send, []

    def every_other(peer, data):
        sent.append(data)
        return send(peer, data) if len(sent) % 2 else True  # the radio loses every second one, unnoticed

    beacon.send = every_other
    _run(links, 2.0)
    assert 0.35 <= links["b"].link_quality("robot_0") <= 0.65
    assert links["a"].link_quality("operator") >= 0.8  # the other way loses nothing


def test_a_heartbeat_port_taken_or_a_peer_that_does_not_resolve_is_a_clear_error():
    at = f"tcp://127.0.0.1:{_port()}"
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(("127.0.0.1", int(at.rsplit(":", 1)[1])))
        with pytest.raises(ValueError, match=r"heartbeats' UDP port 127\.0\.0\.1"):
            FieldLink("robot_0", at, {"operator": f"tcp://127.0.0.1:{_port()}"}, KEY, CONFIG)
    with pytest.raises(ValueError, match=r"peers: operator: cannot resolve 'no-such-host\.invalid'"):
        FieldLink("robot_0", f"tcp://127.0.0.1:{_port()}", {"operator": "tcp://no-such-host.invalid:7400"}, KEY,
                  CONFIG)


def test_a_link_whose_data_comes_but_not_its_heartbeats_says_udp_may_be_blocked():
    pytest.importorskip("rospy")  # the node module needs it
    from bodyguards.agent.frames import Pose2D
    from bodyguards.ros.field_link_node import FieldLinkParams, _why_not

    p = FieldLinkParams("robot_0", "tcp://*:7400", {}, Pose2D(), "robot_0/map", 0.5, 0.05, CONFIG)
    assert _why_not(0.9, 0.01, 0.2, p) == ""
    assert _why_not(0.0, math.nan, None, p) == "quality 0.00 below 0.5 (rtt nan s)"
    assert _why_not(0.0, math.nan, 0.3, p).endswith("its data came 0.3 s ago by TCP: is UDP blocked at its port?")
    assert "UDP" not in _why_not(0.0, math.nan, 5.0, p)  # no data lately either: out of range


def test_data_age_is_the_time_since_the_peers_last_frame_over_tcp(pair):
    links, _, _ = pair
    assert links["b"].data_age("robot_0") is None
    _run(links, 0.3)
    assert links["b"].data_age("robot_0") is None  # heartbeats alone come by UDP
    links["a"].send_latest("operator", "pose", b"1")
    _run(links, 0.5, until=lambda g: bool(g["b"]))
    assert 0.0 <= links["b"].data_age("robot_0") < 0.5


def test_counts_read_as_plain_json_with_each_refusal_counted_once():
    import json

    from bodyguards.field.counts import Counts

    counts = Counts()
    counts.bytes_sent["map"] += 120
    counts.refuse("auth", "robot_0: bad HMAC")
    counts.refuse("auth", "robot_0: bad HMAC")
    out = json.loads(json.dumps(counts.as_dict()))
    assert out["bytes_sent"] == {"map": 120} and out["rejected"] == {"auth": 2} and "last_refusal" not in out
    assert counts.last_refusal == "auth: robot_0: bad HMAC"
