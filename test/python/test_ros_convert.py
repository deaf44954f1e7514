"""Messages <-> graph types (bodyguards.ros.convert): what goes on the wire comes back.

Needs the ROS Python message packages and the package's generated messages (the catkin
devel space, which ``make build`` links into the venv).
"""

from __future__ import annotations

import dataclasses
import io
import math

import numpy as np
import pytest
from bodyguards.msg import InfoPacket

from bodyguards import core
from bodyguards.agent.packets import Packet, PacketError
from bodyguards.agent.strategy_api import OperatorNews, Plan
from bodyguards.ros import convert


def wire(msg):
    """The message after serialising and parsing it, as a subscriber gets it."""
    buffer = io.BytesIO()
    msg.serialize(buffer)
    out = type(msg)()
    out.deserialize(buffer.getvalue())
    return out


def packet() -> Packet:
    data = np.array([[0, 0, 100, -1], [0, 0, 0, -1], [-1, 0, 0, 0]], np.int8)
    cleared = np.array([[True, False, True, False], [True, True, False, False], [False, False, False, True]])
    grid = core.GridMap(data, 0.2, (-1.0, 2.0))
    news = OperatorNews(3.5, (0.1, 2.1), Plan(((0.3, 2.1), (0.5, 2.3)), "move", (0.5, 2.3)))
    return Packet("robot_1", "", 12, 4.25, "robot_0/map", (0.2, 2.4), grid, cleared,
                  {"adv_2": core.Adversary((0.4, 2.2), 3.0)}, news,
                  Plan(((0.3, 2.5), (0.5, 2.5)), "return", (0.5, 2.5)), {"robot_2": ((0.7, 2.9), 61.5)},
                  {"operator": 7, "robot_0": 11})


def test_a_packet_survives_the_wire():
    sent = packet()
    got = convert.packet_of(wire(convert.packet_msg(sent)))
    assert (got.sender, got.receiver, got.seq, got.frame) == (sent.sender, sent.receiver, sent.seq, sent.frame)
    assert got.stamp == pytest.approx(sent.stamp)
    np.testing.assert_array_equal(got.grid.data, sent.grid.data)  # the map travels as it is
    np.testing.assert_array_equal(got.cleared, sent.cleared)
    assert got.grid.resolution == 0.2  # the decimal, not float32's 0.200000003
    assert got.grid.origin == pytest.approx((-1.0, 2.0))
    assert got.adversaries == sent.adversaries
    assert got.position == pytest.approx(sent.position)
    np.testing.assert_allclose(got.plan.waypoints, sent.plan.waypoints)
    assert got.plan.mode == "return"
    assert got.plan.target == pytest.approx(sent.plan.target)
    news = got.operator_news
    assert news.time == pytest.approx(3.5) and news.position == pytest.approx((0.1, 2.1))
    np.testing.assert_allclose(news.plan.waypoints, sent.operator_news.plan.waypoints)
    assert news.plan.target == pytest.approx((0.5, 2.3))
    assert got.appointments.keys() == {"robot_2"}
    assert got.appointments["robot_2"][0] == pytest.approx((0.7, 2.9))
    assert got.appointments["robot_2"][1] == pytest.approx(61.5)
    assert got.acks == {"operator": 7, "robot_0": 11}


def test_a_packet_without_map_or_news_stays_without():
    sent = Packet("operator", "robot_0", 1, 2.0, "operator/map", (1.0, 1.0))
    got = convert.packet_of(wire(convert.packet_msg(sent)))
    assert got.grid is None and got.cleared is None and got.operator_news is None
    assert got.receiver == "robot_0"


def _broken(change) -> InfoPacket:
    msg = wire(convert.packet_msg(packet()))
    change(msg)
    return msg


@pytest.mark.parametrize("change, message", [
    (lambda m: setattr(m.map, "data", list(m.map.data)[:-1]), "cells for"),
    (lambda m: setattr(m.map, "data", [120] * len(m.map.data)), "-1..100"),
    (lambda m: setattr(m, "cleared", bytes(m.cleared)[:-1]), "cleared: 11 cells, expected 12"),
    (lambda m: setattr(m.map.info, "resolution", 0.0), "resolution"),
    (lambda m: setattr(m.map.info.origin.orientation, "z", 1.0), "rotated"),
    (lambda m: setattr(m.map.header, "frame_id", "elsewhere"), "frame"),
    (lambda m: setattr(m.plan.path, "poses", []), "plan.path"),
    (lambda m: setattr(m.adversaries[0], "risk_range", math.nan), "risk_range"),
    (lambda m: setattr(m, "sender", "robot one"), "sender"),
    (lambda m: setattr(m, "acked_seq", [7]), "acked: 2 agents but 1 seq"),
    (lambda m: setattr(m, "acked", ["operator", "the relay"]), "acked: expected"),
    (lambda m: setattr(m.plan, "mode", "wander"), "mode: expected one of explore"),
])
def test_malformed_messages_raise_packet_errors_naming_the_field(change, message):
    with pytest.raises(PacketError, match=message):
        convert.packet_of(_broken(change))


def test_grids_and_poses_convert_both_ways():
    grid = core.GridMap(np.array([[0, 100], [-1, 0]], np.int8), 0.5, (2.0, -1.0))
    back = convert.grid_of(wire(convert.grid_msg(grid, "map", 1.0)))
    np.testing.assert_array_equal(back.data, grid.data)
    assert back.origin == pytest.approx(grid.origin)
    assert convert.quaternion_yaw(convert.yaw_quaternion(2.5)) == pytest.approx(2.5)


def test_a_packet_that_comes_before_the_nodes_clock_waits_for_it(monkeypatch):
    # A node that has not heard /clock yet reads ROS time 0; judged against it, the robots' first
    # packets (stamped 5-10 s) were all "from the future", and an operator that came up late
    # lost the team's first exchange (docs/ros.md: the second stall).
    from bodyguards.graph.limits import PacketLimits, RejectCounter
    from bodyguards.ros import diagnostics
    reads = iter([0.0, 0.0, 0.0, 11.0])
    monkeypatch.setattr(diagnostics.rospy, "get_time", lambda: next(reads, 11.0))
    sent = dataclasses.replace(packet(), stamp=10.5)
    got, rejects = [], RejectCounter()
    diagnostics.take_packet(wire(convert.packet_msg(sent)), "/operator/packets_in", PacketLimits(), rejects,
                            lambda p, now: got.append((p.seq, now)))
    assert got == [(12, 11.0)]
    assert rejects.summary().level == "OK"


def test_a_robot_plan_carries_its_path_target_and_why_it_comes_back():
    plan = Plan(((1.0, 2.0), (3.0, 2.0)), "return", (3.0, 2.0))
    msg = wire(convert.robot_plan_msg("robot_1", plan, (0.5, 2.0), "robot_1/map", 12.5, "optimisation"))
    assert (msg.robot, msg.mode, msg.rule, msg.header.frame_id) == ("robot_1", "return", "optimisation", "robot_1/map")
    assert convert.plan_of(msg) == ((0.5, 2.0), plan)
    assert wire(convert.robot_plan_msg("robot_1", plan, (0.5, 2.0), "robot_1/map", 12.5)).rule == ""
