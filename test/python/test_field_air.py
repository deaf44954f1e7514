"""The test bed's air (``field/air.py``): every frame waits its turn at its sender's rate,
travels the delay, and goes to the host its destination was learnt at (to all others while
unknown, and for broadcasts); a sender's queue holds a bounded time of frames. Tested on the
medium's own clock, without devices; test_testbed_mission carries a mission over it.
"""

from __future__ import annotations

import pytest

from bodyguards.field.air import Air

A, B, C = (bytes([0x02, 0, 0, 0, 0, k]) for k in (1, 2, 3))
BROADCAST = b"\xff" * 6


def frame(dst: bytes, src: bytes, size: int = 125) -> bytes:
    return dst + src + b"\x08\x00" + bytes(size - 14)


def medium(**kw) -> Air:
    air = Air(**kw)
    air._ports = {"a": -1, "b": -1, "c": -1}  # hosts without devices: only the queueing is exercised
    return air


def arrivals(air: Air):
    return sorted((round(t, 6), to) for t, _, to, _ in air._in_flight)


def test_unknown_destinations_and_broadcasts_reach_every_other_host_after_the_delay():
    air = medium(delay_s=0.05)
    assert air.send("a", frame(BROADCAST, A), now=10.0)
    assert arrivals(air) == [(10.05, "b"), (10.05, "c")]


def test_a_learnt_destination_gets_the_frame_alone():
    air = medium(delay_s=0.05)
    air.send("b", frame(BROADCAST, B), now=0.0)  # b's address is learnt from its frame
    air._in_flight.clear()
    air.send("a", frame(B, A), now=1.0)
    assert arrivals(air) == [(1.05, "b")]
    air._in_flight.clear()
    air.send("b", frame(B, B), now=2.0)  # to itself: nobody
    assert arrivals(air) == []


def test_frames_leave_a_sender_at_its_rate_and_a_full_queue_drops():
    air = medium(delay_s=0.0, rate_bps=1e6, queue_s=0.0035)  # 125 bytes = 1 ms at 1 Mbit/s
    for _ in range(4):
        assert air.send("a", frame(BROADCAST, A), now=0.0)
    assert [t for t, to in arrivals(air) if to == "b"] == [0.001, 0.002, 0.003, 0.004]
    assert not air.send("a", frame(BROADCAST, A), now=0.0)  # it would wait 4 ms, over 3.5 ms
    assert air.counts.dropped_full["a"] == 1 and air.counts.frames["a"] == 4 and air.counts.bytes["a"] == 500
    assert air.send("c", frame(BROADCAST, C), now=0.0)  # another sender has a queue of its own
    assert air.send("a", frame(BROADCAST, A), now=0.01)  # and a's has drained by then


def test_bad_settings_and_runt_frames_are_refused():
    with pytest.raises(ValueError):
        Air(delay_s=-1.0)
    with pytest.raises(ValueError):
        Air(queue_s=0.0)
    assert not medium().send("a", b"\x00" * 10, now=0.0)


def test_a_port_whose_device_is_gone_is_given_up_not_a_crash():
    import os

    air = medium()
    read_end, write_end = os.pipe()
    os.close(read_end)
    os.close(write_end)
    assert air._read("a", read_end) is False  # EBADF, as a TAP port answers once its namespace is deleted
