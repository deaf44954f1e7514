"""Packets between agents (bodyguards.agent.packets): made, moved between frames, merged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.frames import GridGeometry, Pose2D
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.packets import (
    AdversaryIds,
    Packet,
    PacketError,
    apply_packet,
    packet_of,
    transform_packet,
)
from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan
from conftest import ascii_grid

PARAMS = MissionParams(goal=(5.5, 1.5), detection_range=3.0, robots=2)
ROWS = ["......", ".##...", "......"]


def view(name: str, index: int, rows=ROWS, origin=(0.0, 0.0), known=None) -> AgentView:
    truth = ascii_grid(rows, origin=origin)
    knowledge = Knowledge.unknown_like(truth)
    if known is not None:
        seen = np.zeros(truth.shape, bool)
        seen[:, known] = True
        knowledge.observe(truth, seen, 1.0, cleared=seen)
    return AgentView(name, index, (0.5, 0.5), knowledge, PARAMS)


def test_a_robot_merges_a_peer_packet_like_the_simulator_exchange():
    a = view("robot_0", 0, known=slice(0, 3))
    b = view("robot_1", 1, known=slice(3, 6))
    a.knowledge.learn_adversary(4, core.Adversary((2.5, 2.5), 3.0), t=1.0)
    a.plan = Plan(((1.5, 0.5), (2.5, 0.5)), "explore", (2.5, 0.5))
    a.operator_news = OperatorNews(1.5, (0.5, 0.5), Plan(((0.5, 1.5),), "move", (0.5, 1.5)))
    a.appointments["robot_1"] = ((4.5, 0.5), 30.0)
    expected = Knowledge(b.knowledge.grid.with_data(b.knowledge.grid.data.copy()), b.knowledge.stamp.copy(),
                         b.knowledge.cleared.copy())
    expected.merge_from(a.knowledge)
    ids = AdversaryIds()
    packet = packet_of(a, 2.0, seq=7, frame="map", ids=ids)
    changed = apply_packet(b, packet, AdversaryIds())
    assert changed > 0
    np.testing.assert_array_equal(b.knowledge.grid.data, expected.grid.data)
    np.testing.assert_array_equal(b.knowledge.cleared, expected.cleared)
    assert list(b.knowledge.adversaries.values()) == [core.Adversary((2.5, 2.5), 3.0)]
    assert b.operator_news == a.operator_news
    assert b.last_operator_contact == 0.0  # relayed news is no exchange of its own with the operator
    assert b.peer_plans["robot_0"] == (2.0, a.plan)
    assert b.peers["robot_0"].position == a.position
    assert b.peers["robot_0"].appointments == {"robot_1": ((4.5, 0.5), 30.0)}  # ring meetings travel too


def test_the_operator_sends_its_own_plan_as_news_and_learns_only_maps():
    operator = view("operator", -1, known=slice(0, 2))
    operator.plan = Plan(((1.5, 0.5),), "move", (1.5, 0.5))
    packet = packet_of(operator, 3.0, 1, "map", AdversaryIds())
    assert packet.operator_news == OperatorNews(3.0, operator.position, operator.plan)
    robot = view("robot_0", 0)
    apply_packet(robot, packet, AdversaryIds())
    assert robot.operator_news.time == 3.0 and robot.last_operator_contact == 3.0
    before = (operator.operator_news, dict(operator.peer_plans))
    apply_packet(operator, packet_of(view("robot_0", 0, known=slice(2, 6)), 4.0, 1, "map", AdversaryIds()),
                 AdversaryIds())
    assert (operator.operator_news, operator.peer_plans) == before
    assert operator.knowledge.known_area() == pytest.approx(18.0)


def test_a_packet_moved_to_another_frame_puts_every_cell_and_point_at_the_same_world_place():
    # Sender's frame: world moved by (1, 1); receiver's: world moved by (3, 0).
    world_from_sender, world_from_receiver = Pose2D(1.0, 1.0, 0.0), Pose2D(3.0, 0.0, 0.0)
    receiver_from_sender = world_from_receiver.inverse().compose(world_from_sender)
    sender = view("robot_0", 0, origin=(-1.0, -1.0), known=slice(0, 6))
    sender.knowledge.learn_adversary(0, core.Adversary((2.0, 0.0), 3.0))
    sender.plan = Plan(((3.0, 1.0),), "explore", (3.0, 1.0))
    sender.appointments["robot_1"] = ((2.0, 2.0), 40.0)
    packet = packet_of(sender, 1.0, 1, "robot_0/map", AdversaryIds())
    target = GridGeometry(1.0, (-3.0, 0.0), 8, 4)  # the receiver's map
    moved = transform_packet(packet, receiver_from_sender, "robot_1/map", target)
    assert moved.frame == "robot_1/map" and GridGeometry.of(moved.grid).same_as(target)
    for wx, wy in [(1.5, 1.5), (1.5, 2.5), (3.5, 1.5)]:  # world points of sender cells
        sx, sy = packet.grid.cell_of(world_from_sender.inverse().apply((wx, wy)))
        rx, ry = moved.grid.cell_of(world_from_receiver.inverse().apply((wx, wy)))
        assert moved.grid.data[ry, rx] == packet.grid.data[sy, sx]
    assert world_from_receiver.apply(moved.adversaries["adv_0"].position) == pytest.approx((3.0, 1.0))
    assert world_from_receiver.apply(moved.plan.target) == pytest.approx((4.0, 2.0))
    point, when = moved.appointments["robot_1"]
    assert world_from_receiver.apply(point) == pytest.approx((3.0, 3.0)) and when == 40.0
    assert world_from_receiver.apply(moved.position) == pytest.approx(world_from_sender.apply(packet.position))


@pytest.mark.parametrize("change, field", [
    ({"sender": "robot-0"}, "sender"),
    ({"receiver": "everyone"}, "receiver"),
    ({"stamp": math.nan}, "stamp"),
    ({"position": (math.inf, 0.0)}, "position"),
    ({"adversaries": {"a": core.Adversary((0.0, 0.0), -1.0)}}, "risk_range"),
    ({"plan": Plan(((0.0, math.nan),), "explore")}, r"plan.path\[0\]"),
    ({"cleared": np.zeros((1, 1), bool)}, "map"),
    ({"appointments": {"operator": ((0.0, 0.0), 1.0)}}, "appointments"),
    ({"appointments": {"robot_1": ((0.0, 0.0), math.inf)}}, r"appointments\[robot_1\].stamp"),
])
def test_malformed_packets_name_what_is_wrong(change, field):
    good = packet_of(view("robot_0", 0, known=slice(0, 2)), 1.0, 1, "map", AdversaryIds())
    good.validate()
    bad = Packet(**{**good.__dict__, **change})
    with pytest.raises(PacketError, match=field):
        bad.validate()


def test_adversary_names_map_to_stable_keys():
    ids = AdversaryIds()
    assert ids.key("adv_3") == 3 and ids.name(3) == "adv_3"
    other = ids.key("camera/17")
    assert other not in (3,) and ids.key("camera/17") == other and ids.name(other) == "camera/17"
