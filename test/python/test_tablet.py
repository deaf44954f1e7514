"""The tablet's ROS-free core: map layers, state, deltas, the bounded outbox, access, client messages."""

from __future__ import annotations

import asyncio
import json
import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import Plan
from bodyguards.tablet import snapshot
from bodyguards.tablet.access import Access, is_loopback, parse_address
from bodyguards.tablet.deltas import MapSync, apply_map_message, decode_cells, encode_cells
from bodyguards.tablet.live import Pacer
from bodyguards.tablet.outbox import Outbox
from bodyguards.tablet.protocol import BadMessageError, Command, Controls, parse_command
from conftest import ascii_grid


def _knowledge(rows, cleared=True) -> Knowledge:
    grid = ascii_grid(rows, resolution=0.5)
    k = Knowledge(grid, np.zeros(grid.shape), np.full(grid.shape, cleared))
    return k


# ---- map layers -----------------------------------------------------------------------
def test_layers_show_unknown_free_occupied_and_a_known_risk_region():
    k = _knowledge(["." * 30,
                    "...." + "#" + "." * 25,
                    "." * 30,
                    "??" + "." * 28])
    k.learn_adversary(0, core.Adversary((14.25, 0.75), 1.0))  # cell (28, 1), a 2-cell disc
    layers = snapshot.map_layers(k)
    assert layers.dtype == np.uint8 and layers.shape == k.grid.shape
    assert layers[1, 4] == snapshot.OCCUPIED
    assert layers[3, 0] == snapshot.UNKNOWN
    assert layers[1, 27] == snapshot.RISK and layers[1, 28] == snapshot.RISK
    assert layers[1, 24] != snapshot.RISK
    assert layers[0, 14] == snapshot.SAFE        # far from the adversary and from the unknown
    assert not (layers[k.grid.occupied()] != snapshot.OCCUPIED).any()


def test_uncleared_free_space_is_free_but_not_safe():
    k = _knowledge(["......", "......", "......"], cleared=False)
    layers = snapshot.map_layers(k)
    assert set(np.unique(layers)) <= {snapshot.FREE, snapshot.ZONE}
    assert (layers == snapshot.FREE).any()
    assert not (layers == snapshot.SAFE).any()


# ---- state ----------------------------------------------------------------------------
MOVING = Plan(((1.0, 1.0), (2.0, 1.0)), "move", (2.0, 1.0), 7.5)


def _picture(t=10.0, plan=MOVING):
    return snapshot.OperatorPicture(t, "running", False, (0.5, 0.5), plan, (9.0, 9.0),
                                    (core.Adversary((3.0, 3.0), 2.0),), 4)


def test_state_message_is_json_with_path_goal_adversaries_and_estimate():
    message = snapshot.state_message(_picture(), snapshot.RobotReports(), snapshot.EventLog(), {"pace": 2.0})
    again = json.loads(json.dumps(message, allow_nan=False))
    assert again["path"] == [[1.0, 1.0], [2.0, 1.0]]
    assert again["target"] == [2.0, 1.0] and again["goal"] == [9.0, 9.0]
    assert again["adversaries"] == [{"x": 3.0, "y": 3.0, "r": 2.0}]
    assert again["estimate"] == 7.5 and again["pace"] == 2.0 and again["map_version"] == 4


def test_an_infinite_or_missing_estimate_is_null():
    for estimate in (None, math.inf):
        plan = Plan((), "wait", None, estimate)
        message = snapshot.state_message(_picture(plan=plan), snapshot.RobotReports(), snapshot.EventLog())
        assert message["estimate"] is None and message["target"] is None
        json.dumps(message, allow_nan=False)


def test_heard_ago_grows_while_away_and_resets_at_contact():
    reports = snapshot.RobotReports()
    plan = Plan(((5.0, 5.0),), "explore")
    names = ["robot_0", "robot_1"]
    reports.update(0.0, {"robot_0": ((1.0, 1.0), plan), "robot_1": ((1.0, 2.0), plan)}, names)
    reports.update(8.0, {"robot_1": ((3.0, 2.0), plan)}, names)
    robot_0, robot_1 = reports.as_json(8.0)
    assert (robot_0["ago"], robot_0["link"], robot_0["x"]) == (8.0, False, 1.0)  # last report kept
    assert (robot_1["ago"], robot_1["link"], robot_1["x"]) == (0.0, True, 3.0)
    assert reports.as_json(12.0)[0]["ago"] == 12.0
    reports.update(12.0, {"robot_0": ((6.0, 6.0), plan)}, names)
    assert reports.as_json(12.0)[0]["ago"] == 0.0 and reports.as_json(12.0)[0]["path"] == [[5.0, 5.0]]


def test_alerts_wait_for_their_acknowledgement_and_only_alerts_can_be_acknowledged():
    log = snapshot.EventLog(keep=2)
    log.add(1.0, "return", "robot_0 back")
    alert = log.add(2.0, "adversary", "new adversary", alert=True, position=(1.0, 2.0))
    log.add(3.0, "meeting", "robot_0 met robot_1")
    assert [e["id"] for e in log.recent()] == [1, 2]
    assert log.open_alerts() == [alert] and alert["at"] == [1.0, 2.0]
    assert not log.acknowledge(0) and not log.acknowledge(99) and not log.acknowledge(-1)
    assert log.acknowledge(1)
    assert log.open_alerts() == []


# ---- deltas ---------------------------------------------------------------------------
def test_cells_round_trip_and_bad_payloads_are_refused():
    cells = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert (decode_cells(encode_cells(cells), (3, 4)) == cells).all()
    with pytest.raises(ValueError):
        decode_cells(encode_cells(cells), (4, 4))
    with pytest.raises(ValueError):
        decode_cells("not base64!", (3, 4))


def test_first_message_is_full_then_only_the_changed_window_and_nothing_when_unchanged():
    grid = ascii_grid(["." * 40] * 30)
    sync = MapSync()
    layers = np.zeros(grid.shape, np.uint8)
    first = sync.message(layers, 1, grid)
    assert first["full"] and (first["w"], first["h"]) == (40, 30)
    held = apply_map_message(None, first)
    changed = layers.copy()
    changed[5, 7] = 3
    changed[8, 12] = 5
    delta = sync.message(changed, 2, grid)
    assert not delta["full"] and (delta["x0"], delta["y0"], delta["w"], delta["h"]) == (7, 5, 6, 4)
    held = apply_map_message(held, delta)
    assert (held == changed).all()
    assert sync.message(changed, 3, grid) is None and sync.version == 3
    assert len(json.dumps(delta)) < len(json.dumps(first))


def test_a_client_that_missed_updates_gets_one_delta_covering_all_of_them():
    grid = ascii_grid(["." * 20] * 20)
    sync = MapSync()
    held = apply_map_message(None, sync.message(np.zeros(grid.shape, np.uint8), 0, grid))
    current = np.zeros(grid.shape, np.uint8)
    for v in range(1, 6):  # versions the client never saw
        current = current.copy()
        current[v, 2 * v] = v
    held = apply_map_message(held, sync.message(current, 5, grid))
    assert (held == current).all()


def test_a_delta_without_a_full_frame_or_outside_the_map_is_refused():
    grid = ascii_grid(["...."] * 3)
    sync = MapSync()
    sync.message(np.zeros(grid.shape, np.uint8), 0, grid)
    delta = sync.message(np.ones(grid.shape, np.uint8), 1, grid)
    with pytest.raises(ValueError, match="full frame"):
        apply_map_message(None, delta)
    with pytest.raises(ValueError, match="outside"):
        apply_map_message(np.zeros(grid.shape, np.uint8), {**delta, "x0": 2})


# ---- outbox ---------------------------------------------------------------------------
def test_a_full_outbox_drops_the_oldest_and_stays_bounded():
    async def scenario():
        box = Outbox(limit=3)
        for i in range(10):
            box.put(str(i))
        assert len(box) == 3 and box.dropped == 7
        await asyncio.wait_for(box.wait(), 1.0)
        assert [box.take() for _ in range(4)] == ["7", "8", "9", None]
        box.close()
        await asyncio.wait_for(box.wait(), 1.0)
        assert box.closed

    asyncio.run(scenario())
    with pytest.raises(ValueError):
        Outbox(limit=0)


# ---- access ---------------------------------------------------------------------------
@pytest.mark.parametrize("text, expected", [
    ("8080", ("127.0.0.1", 8080)), ("0.0.0.0:9000", ("0.0.0.0", 9000)), ("[::1]:80", ("::1", 80)),
    ("localhost:0", ("localhost", 0)),
])
def test_addresses(text, expected):
    assert parse_address(text) == expected


@pytest.mark.parametrize("text", ["", "http", ":80", "1.2.3.4:99999", "host:-1", "host:port"])
def test_bad_addresses_are_refused(text):
    with pytest.raises(ValueError):
        parse_address(text)


def test_loopback_is_open_another_address_needs_the_key():
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("10.1.2.3") and not is_loopback("tablet.local")
    assert Access("127.0.0.1").allows(None)
    with pytest.raises(ValueError, match="shared key"):
        Access("0.0.0.0")
    with pytest.raises(ValueError, match="empty"):
        Access("0.0.0.0", "")
    access = Access("0.0.0.0", "s3cret")
    assert access.allows("s3cret")
    assert not access.allows(None) and not access.allows("s3cre") and not access.allows("S3CRET")
    assert not access.allows("s3cret\udcff")  # undecodable bytes from a URL: refused, not a crash
    assert not Access("127.0.0.1", "k").allows(None)  # a key, once given, is required everywhere


# ---- client messages ------------------------------------------------------------------
@pytest.mark.parametrize("text, reason", [
    (b"\x00", "not_text"), ("x" * 2000, "too_long"), ("{not json", "not_json"), ("[1, 2]", "not_object"),
    ('{"type": "goto", "x": 1}', "unknown_type"), ('{"type": "ack"}', "bad_id"),
    ('{"type": "ack", "id": -1}', "bad_id"), ('{"type": "ack", "id": true}', "bad_id"),
    ('{"type": "ack", "id": "3"}', "bad_id"), ("[" * 500 + "]" * 500, "not_object"),
    ('{"type": "seek"}', "bad_time"), ('{"type": "seek", "t": "5"}', "bad_time"),
    ('{"type": "seek", "t": NaN}', "bad_time"), ('{"type": "seek", "t": 1e999}', "bad_time"),
])
def test_malformed_messages_are_refused_with_a_reason(text, reason):
    with pytest.raises(BadMessageError) as err:
        parse_command(text)
    assert err.value.reason == reason


def test_commands_pause_resume_and_acknowledge():
    controls = Controls()
    assert not controls.paused
    controls.apply(parse_command('{"type": "pause"}'))
    assert controls.paused
    controls.apply(parse_command('{"type": "ack", "id": 4}'))
    controls.apply(parse_command('{"type": "resume"}'))
    assert not controls.paused
    assert controls.take_acks() == [4] and controls.take_acks() == []
    assert parse_command('{"type": "ack", "id": 2}') == Command("ack", 2)
    controls.apply(parse_command('{"type": "seek", "t": 12}'))
    controls.apply(parse_command('{"type": "seek", "t": 14.5}'))
    assert controls.take_seek() == 14.5 and controls.take_seek() is None


# ---- pacing ---------------------------------------------------------------------------
def test_pacer_holds_simulated_time_to_a_multiple_of_wall_time():
    now = [100.0]
    slept = []

    def sleep(s):
        slept.append(s)
        now[0] += s

    pacer = Pacer(4.0, clock=lambda: now[0], sleep=sleep)
    assert pacer.wait_until(0.0) == 0.0
    assert pacer.wait_until(2.0) == pytest.approx(0.5)
    now[0] += 3.0  # the loop fell behind: no sleep to make up
    assert pacer.wait_until(4.0) == 0.0
    assert Pacer(math.inf, clock=lambda: now[0], sleep=sleep).wait_until(1e6) == 0.0
    with pytest.raises(ValueError):
        Pacer(0.0)
