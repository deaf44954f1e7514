"""Maps as deltas (bodyguards.field.deltas): small when little changed, whole when the receiver lost track."""

import zlib

import numpy as np
import pytest

from bodyguards.field.deltas import DeltaReceiver, DeltaSender, Encoded, NeedFullMapError


def _map(seed=0, shape=(250, 250)):
    rng = np.random.default_rng(seed)
    data = np.full(shape, -1, np.int8)
    data[:120, :] = rng.choice(np.array([0, 100], np.int8), (120, shape[1]), p=[0.9, 0.1])
    return data


def test_the_first_map_goes_whole_and_later_ones_as_small_deltas_on_the_acked_one():
    sender, receiver = DeltaSender(), DeltaReceiver()
    first = _map()
    whole = sender.encode(first, 1)
    assert whole.full
    np.testing.assert_array_equal(receiver.apply(whole), first)
    sender.acked(1)
    second = first.copy()
    second[130:135, 10:20] = 0  # 50 cells newly seen
    delta = sender.encode(second, 2)
    assert delta.base == 1 and len(delta.body) < len(whole.body) / 20
    np.testing.assert_array_equal(receiver.apply(delta), second)


def test_a_delta_on_a_version_the_receiver_lacks_asks_for_the_whole_map():
    sender, receiver = DeltaSender(), DeltaReceiver()
    first = _map()
    sender.encode(first, 1)
    sender.acked(1)
    second = first.copy()
    second[130, :5] = 0
    delta = sender.encode(second, 2)
    assert not delta.full
    with pytest.raises(NeedFullMapError):
        receiver.apply(delta)  # the receiver never got version 1 (it restarted since)
    sender.lost_track()
    assert sender.encode(second, 3).full


def test_a_body_that_unpacks_beyond_its_shape_or_outside_the_map_is_refused():
    receiver = DeltaReceiver()
    bomb = zlib.compress(b"\x00" * 10_000_000)
    with pytest.raises(ValueError, match="more than"):
        receiver.apply(Encoded(1, None, (10, 10), bomb))
    receiver.apply(Encoded(1, None, (10, 10), zlib.compress(b"\x00" * 100)))
    outside = zlib.compress(np.array([100], np.uint32).tobytes() + b"\x05")
    with pytest.raises(ValueError, match="outside"):
        receiver.apply(Encoded(2, 1, (10, 10), outside))
    with pytest.raises(ValueError, match="shape"):
        receiver.apply(Encoded(3, None, (0, 10), b""))
    assert receiver.version == 1  # nothing changed by what was refused


def test_a_missions_maps_take_far_fewer_bytes_as_deltas():
    from pathlib import Path

    from bodyguards.bench.link_bytes import measure
    from bodyguards.sim.runner import build_simulation
    from bodyguards.strategy.bodyguards import BodyGuardsStrategy
    from bodyguards.world.mission import load_mission

    mission = load_mission(Path(__file__).resolve().parents[2] / "worlds" / "tiny_rooms.yaml")
    # A slow operator makes the mission long enough that most exchanges follow earlier ones
    # (at its own speed tiny_rooms ends after about 50 exchanges, a third of them firsts).
    totals = measure(build_simulation(mission, BodyGuardsStrategy(), seed=0, robots=2, operator_speed=0.2))
    assert totals["exchanges"] > 10
    assert totals["delta"] < totals["whole"] < totals["raw"]
    assert totals["delta"] < 0.75 * totals["whole"]  # office, 3 robots: 0.65 MB against 2.84 MB
