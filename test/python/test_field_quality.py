"""A link's quality from its heartbeats (bodyguards.field.quality)."""

import math

import pytest

from bodyguards.field.quality import LinkQuality, QualityConfig

CONFIG = QualityConfig(heartbeat_period=0.5, window=5.0)


def test_every_heartbeat_heard_is_quality_one_and_silence_drops_it_to_zero():
    q = LinkQuality(CONFIG)
    for k in range(40):
        q.heard(k * 0.5, k * 0.5)
    assert q.quality(19.5) == pytest.approx(1.0)
    assert q.quality(22.0) == pytest.approx(0.5)  # 2.5 s of silence: half the window still holds heartbeats
    assert q.quality(25.0) == 0.0


def test_lost_heartbeats_lower_the_quality_in_proportion():
    q = LinkQuality(CONFIG)
    for k in range(40):
        if k % 10 >= 3:  # 3 of every 10 lost
            q.heard(k * 0.5, k * 0.5)
    assert q.quality(19.9) == pytest.approx(0.7)


def test_the_round_trip_comes_from_the_echo_without_synchronised_clocks():
    q = LinkQuality(CONFIG)
    assert math.isnan(q.rtt) and q.echo(0.0) == (None, 0.0)
    # Ours sent at 10.0 (our clock); the peer held it 0.2 s; its reply arrives at 10.5: 0.3 s on the wire.
    q.heard(10.5, stamp=1000.0, echo=10.0, held=0.2)
    assert q.rtt == pytest.approx(0.3)
    assert q.echo(10.7) == (1000.0, pytest.approx(0.2))


def test_the_window_must_hold_a_heartbeat():
    with pytest.raises(ValueError, match="window"):
        QualityConfig(heartbeat_period=1.0, window=0.5)
