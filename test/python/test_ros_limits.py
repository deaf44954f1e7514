"""Input limits and reject counts (bodyguards.graph.limits), and their use by convert and diagnostics.

The convert and diagnostics parts need the ROS Python message packages and the package's
generated messages (the catkin devel space, which ``make build`` links into the venv).
"""

from __future__ import annotations

import math

import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from bodyguards.agent.packets import PacketError
from bodyguards.graph import limits
from bodyguards.graph.limits import PacketLimits, RejectCounter, reason_of
from bodyguards.ros import convert, diagnostics
from test_ros_convert import _broken, packet, wire


# ---- the checks, without ROS ------------------------------------------------------------
def test_limits_validate_their_fields():
    PacketLimits().validate()
    for bad in (PacketLimits(max_cells=0), PacketLimits(max_cells=2.5), PacketLimits(max_future_s=-1.0),
                PacketLimits(max_future_s=math.nan)):
        with pytest.raises(ValueError):
            bad.validate()


def test_a_map_larger_than_the_limit_is_too_large_from_its_header_alone():
    small = PacketLimits(max_cells=100)
    limits.check_map_header(10, 10, 100, 0, small)  # at the limit: fine
    limits.check_map_header(10, 10, 100, 100, small)
    with pytest.raises(PacketError, match="more than the limit 100") as err:
        limits.check_map_header(11, 10, 0, 0, small)  # no cells carried: the header decides
    assert err.value.reason == "too_large"
    with pytest.raises(PacketError) as err:
        limits.check_map_header(100_000, 100_000, 0, 0, PacketLimits())  # 1e10 cells, nothing allocated
    assert err.value.reason == "too_large"


@pytest.mark.parametrize("width, height, n_data, n_cleared", [(4, 4, 15, 0), (4, 4, 16, 15), (4, 4, 17, 16)])
def test_lengths_that_disagree_with_the_header_are_size(width, height, n_data, n_cleared):
    with pytest.raises(PacketError) as err:
        limits.check_map_header(width, height, n_data, n_cleared, PacketLimits())
    assert err.value.reason == "size"


def test_stamps_far_ahead_are_future_and_nonfinite_ones_nan():
    lim = PacketLimits(max_future_s=5.0)
    limits.check_stamp("stamp", 105.0, 100.0, lim)  # just at the limit
    limits.check_stamp("stamp", 0.0, 100.0, lim)  # old stamps are not this check's business
    with pytest.raises(PacketError, match="ahead of the receiver's clock") as err:
        limits.check_stamp("stamp", 105.5, 100.0, lim)
    assert err.value.reason == "future"
    for value in (math.nan, math.inf):
        with pytest.raises(PacketError) as err:
            limits.check_stamp("stamp", value, 100.0, lim)
        assert err.value.reason == "nan"


def test_reason_of_other_errors_is_other():
    assert reason_of(ValueError("x")) == "other"
    assert reason_of(PacketError("x")) == "other"
    assert reason_of(PacketError("x", reason="bogus")) == "other"
    assert reason_of(PacketError("x", reason="nan")) == "nan"


# ---- counting ---------------------------------------------------------------------------
def test_the_counter_counts_by_sender_and_reason_and_warns_once_per_report():
    counter = RejectCounter()
    first = counter.summary()
    assert first.level == "OK"
    assert dict(first.values)["received"] == "0"
    for _ in range(5):
        counter.receive()
    counter.reject("robot_1", "nan", "a")
    counter.reject("robot_1", "nan", "b")
    counter.reject("robot_2", "future", "c")
    assert counter.rejected() == 3
    assert counter.rejected(reason="nan") == 2
    assert counter.rejected(sender="robot_2") == 1
    summary = counter.summary()
    values = dict(summary.values)
    assert summary.level == "WARN"
    assert values["received"] == "5" and values["accepted"] == "2" and values["rejected"] == "3"
    assert values["rejected nan"] == "2" and values["rejected future"] == "1" and values["rejected size"] == "0"
    assert values["rejected from robot_1"] == "nan 2"
    assert values["rejected from robot_2"] == "future 1"
    assert values["last rejection"] == "c"
    again = counter.summary()  # nothing new since: OK, the totals stay
    assert again.level == "OK"
    assert dict(again.values)["rejected nan"] == "2"


def test_the_counter_refuses_unknown_reasons_and_bounds_its_senders():
    counter = RejectCounter()
    with pytest.raises(ValueError):
        counter.reject("robot_1", "weird", "x")
    for k in range(limits.MAX_SENDERS + 10):
        counter.reject(f"forged_{k}" + "x" * 500, "other", "x")
    senders = {s for s, _ in counter.counts}
    assert len(senders) == limits.MAX_SENDERS + 1
    assert limits.OTHER_SENDERS in senders
    assert counter.rejected(sender=limits.OTHER_SENDERS) == 10
    assert all(len(s) <= 64 for s in senders)


# ---- convert and diagnostics ------------------------------------------------------------
def _set_origin_x(m, value):
    m.map.info.origin.position.x = value


def _set_plan_x(m, k, value):
    m.plan.path.poses[k].pose.position.x = value


def _set_operator_x(m, k, value):
    m.operator_plan.poses[k].pose.position.y = value


@pytest.mark.parametrize("change, reason", [
    (lambda m: setattr(m.map, "data", list(m.map.data)[:-1]), "size"),
    (lambda m: setattr(m, "cleared", bytes(m.cleared)[:-1]), "size"),
    (lambda m: setattr(m.map.info, "width", 2_000_000), "too_large"),
    (lambda m: setattr(m.map.info, "resolution", math.nan), "nan"),
    (lambda m: _set_origin_x(m, math.inf), "nan"),
    (lambda m: _set_plan_x(m, 0, math.nan), "nan"),  # the sender's position
    (lambda m: _set_plan_x(m, 1, math.nan), "nan"),  # a plan point
    (lambda m: setattr(m.plan.target, "x", math.nan), "nan"),
    (lambda m: _set_operator_x(m, 0, math.nan), "nan"),  # the operator's position
    (lambda m: _set_operator_x(m, 1, math.inf), "nan"),  # its plan
    (lambda m: setattr(m.temporary_goal, "x", math.nan), "nan"),
    (lambda m: setattr(m.adversaries[0].position, "y", math.nan), "nan"),
    (lambda m: setattr(m.adversaries[0], "risk_range", math.nan), "nan"),
    (lambda m: setattr(m.appointments[0].point, "x", -math.inf), "nan"),
    (lambda m: setattr(m.map.info, "resolution", 0.0), "other"),
    (lambda m: setattr(m, "sender", "robot one"), "other"),
])
def test_convert_gives_each_rejection_its_reason(change, reason):
    with pytest.raises(PacketError) as err:
        convert.packet_of(wire(_broken(change)), PacketLimits(), now=4.0)
    assert reason_of(err.value) == reason, str(err.value)


def test_convert_checks_stamps_against_the_receivers_clock():
    msg = wire(convert.packet_msg(packet()))  # stamp 4.25 s, operator news 3.5 s
    convert.packet_of(msg, PacketLimits(max_future_s=1.0), now=4.0)
    convert.packet_of(msg)  # no clock given: no check
    with pytest.raises(PacketError, match=r"^stamp") as err:
        convert.packet_of(msg, PacketLimits(max_future_s=1.0), now=3.0)
    assert err.value.reason == "future"
    msg.header.stamp = convert.stamp_of(3.0)
    msg.operator_stamp = convert.stamp_of(100.0)
    with pytest.raises(PacketError, match="operator_stamp") as err:
        convert.packet_of(msg, PacketLimits(max_future_s=1.0), now=3.0)
    assert err.value.reason == "future"


def test_convert_applies_the_cell_limit():
    msg = wire(convert.packet_msg(packet()))  # 4 x 3 cells
    convert.packet_of(msg, PacketLimits(max_cells=12))
    with pytest.raises(PacketError) as err:
        convert.packet_of(msg, PacketLimits(max_cells=11))
    assert err.value.reason == "too_large"


def test_a_diagnostic_status_carries_the_summary():
    counter = RejectCounter()
    counter.receive()
    counter.reject("robot_1", "size", "/robot_0/packets_in from /x: size: map: 3 cells for 2 x 2")
    status = diagnostics.status_msg(counter.summary(), "robot_node: packets", "robot_0")
    assert status.level == DiagnosticStatus.WARN
    assert (status.name, status.hardware_id) == ("robot_node: packets", "robot_0")
    values = {kv.key: kv.value for kv in status.values}
    assert values["rejected size"] == "1" and values["received"] == "1"
    assert "2 x 2" in values["last rejection"]
    assert diagnostics.status_msg(counter.summary(), "n", "robot_0").level == DiagnosticStatus.OK
