"""Frames on the field link (bodyguards.field.wire): only whole frames of the mission's agents open."""

import pytest

from bodyguards.field.wire import (
    MAX_DATAGRAM_BYTES,
    MAX_FRAME_BYTES,
    Frame,
    WireError,
    check_key,
    datagram,
    datagram_parts,
    open_frame,
    seal,
)

KEY = b"k" * 32
AGENTS = {"operator", "robot_0", "robot_1"}


def _parts(**kw):
    frame = Frame(**{"kind": "latest", "sender": "robot_0", "receiver": "operator", "seq": 3, "stamp": 12.5,
                     "header": {"topic": "pose"}, "body": b"\x00\x01", **kw})
    return frame, seal(frame, KEY)


def _reason(parts, key=KEY, me="operator", **kw):
    with pytest.raises(WireError) as err:
        open_frame(parts, key, AGENTS, me, **kw)
    return err.value.reason


def test_a_sealed_frame_opens_as_it_was_sent():
    frame, parts = _parts()
    assert open_frame(parts, KEY, AGENTS, "operator") == frame


def test_a_frame_sealed_with_another_key_or_changed_on_the_way_is_refused():
    _, parts = _parts()
    assert _reason(parts, key=b"x" * 32) == "auth"
    changed = list(parts)
    changed[2] = b"\x00\x02"
    assert _reason(changed) == "auth"


def test_a_truncated_frame_is_refused():
    _, parts = _parts()
    assert _reason(parts[:3]) == "malformed"
    cut = list(parts)
    cut[1] = cut[1][:-5]
    assert _reason(cut) == "auth"
    assert _reason([b"BGF0", *parts[1:]]) == "malformed"  # another version's magic


def test_a_frame_over_the_size_bound_is_refused_before_it_is_read():
    _, parts = _parts(body=b"\x00" * (10 * 1000))
    assert _reason(parts, max_bytes=1000) == "size"
    assert _reason([b"\x00" * (10 * MAX_FRAME_BYTES)]) == "size"


def test_a_frame_from_outside_the_mission_from_itself_or_for_another_is_refused():
    assert _reason(_parts(sender="robot_7")[1]) == "sender"
    assert _reason(_parts(sender="operator")[1]) == "sender"
    assert _reason(_parts(receiver="robot_1")[1]) == "receiver"
    assert open_frame(_parts(receiver="")[1], KEY, AGENTS, "operator").receiver == ""


def test_a_well_sealed_frame_with_a_bad_header_is_malformed():
    assert _reason(_parts(seq=-1)[1]) == "malformed"
    with pytest.raises(ValueError, match="kind"):
        seal(Frame("exec", "robot_0", "", 1, 0.0), KEY)


def test_the_key_must_be_long_enough_to_be_a_secret():
    with pytest.raises(ValueError, match="16 bytes"):
        check_key(b"short")
    assert check_key(KEY) == KEY


def test_a_heartbeat_datagram_opens_as_it_was_sent_and_a_cut_or_padded_one_is_malformed():
    frame, parts = _parts(kind="heartbeat", header={"echo": None, "held": 0.0}, body=b"")
    data = datagram(parts)
    assert open_frame(datagram_parts(data), KEY, AGENTS, "operator") == frame
    for broken in (data[:-3], data + b"\x00", data[:2], b"\xff\xff\xff\xff" + data[4:]):
        with pytest.raises(WireError) as err:
            datagram_parts(broken)
        assert err.value.reason == "malformed"
    with pytest.raises(WireError) as err:
        datagram_parts(b"\x00" * (MAX_DATAGRAM_BYTES + 1))
    assert err.value.reason == "size"
