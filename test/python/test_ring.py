"""Ring meetings: topology, eq:meeting-point and the tailing plans of eq:tailing-plan."""

from __future__ import annotations

import math

import pytest

from bodyguards.strategy.ring import is_predecessor, meeting_point, plan_ring_meeting, ring_neighbours
from conftest import ascii_grid

HALL = ascii_grid(["#" * 22, "#" + "." * 20 + "#", "#" * 22])


@pytest.mark.parametrize(
    ("index", "robots", "expected"),
    [(0, 1, ()), (0, 2, (1,)), (1, 2, (0,)), (0, 3, (1, 2)), (1, 3, (0, 2)), (2, 4, (1, 3)), (3, 4, (0, 2))],
)
def test_ring_neighbours_are_predecessor_and_successor(index, robots, expected):
    assert ring_neighbours(index, robots) == expected


def test_predecessor_order_and_bad_index():
    assert is_predecessor(0, 1, 3) and is_predecessor(2, 0, 3) and not is_predecessor(1, 0, 3)
    assert is_predecessor(0, 1, 2) and not is_predecessor(1, 0, 2)
    with pytest.raises(ValueError, match="index"):
        ring_neighbours(3, 3)


def test_meeting_point_is_where_the_later_arrival_is_earliest():
    path = [(float(k), 0.0) for k in range(11)]
    # i walks from x=0 at 1 m/s starting at t=0; j from x=10 at 1 m/s starting at t=4.
    best = meeting_point(path, lambda k: float(k), lambda k: 4.0 + (10 - k))
    assert best.point == (7.0, 0.0)
    assert best.time == pytest.approx(7.0) and best.arrival_i == 7.0 and best.arrival_j == 7.0
    assert meeting_point(path, lambda k: math.inf, lambda k: 0.0) is None


def test_ring_plan_meets_between_the_frontiers_and_tails_pass_them():
    plan = plan_ring_meeting(0.0, HALL, (10.5, 1.5), (10.5, 1.5), (2.5, 1.5), (18.5, 1.5), speed=1.0,
                             delay_j=4.0)
    assert plan is not None
    m = plan.meeting
    # i reaches its frontier at t=8, j at t=12: they meet 2 m to j's side of the middle.
    assert m.point == pytest.approx((12.5, 1.5))
    assert m.time == pytest.approx(18.0)
    assert (2.5, 1.5) in plan.tail_i and plan.tail_i[-1] == pytest.approx(m.point)
    assert (18.5, 1.5) in plan.tail_j and plan.tail_j[-1] == pytest.approx(m.point)
    assert plan_ring_meeting(0.0, HALL, (10.5, 1.5), (10.5, 1.5), (2.5, 1.5), (18.5, 1.5), speed=1.0) \
        .meeting.point == pytest.approx((10.5, 1.5))


def test_unreachable_frontier_gives_no_plan_and_speed_is_checked():
    walled = ascii_grid(["#####", "#.#.#", "#####"])
    assert plan_ring_meeting(0.0, walled, (1.5, 1.5), (1.5, 1.5), (1.5, 1.5), (3.5, 1.5), 1.0) is None
    with pytest.raises(ValueError, match="speed"):
        plan_ring_meeting(0.0, HALL, (1.5, 1.5), (1.5, 1.5), (2.5, 1.5), (3.5, 1.5), 0.0)


def _view(position, appointments):
    from bodyguards.sim.knowledge import Knowledge
    from bodyguards.sim.strategy_api import AgentView, MissionParams

    params = MissionParams(goal=(20.5, 1.5), robot_speed=1.0, turn_rate=1.5, operator_speed=0.3, sensor_range=8.0,
                           detection_range=3.0, comm_range=5.0, replan_period=2.0, robots=2)
    knowledge = Knowledge.unknown_like(HALL)
    knowledge.grid.data[:] = HALL.data
    return AgentView("robot_0", 0, position, knowledge, params, appointments=dict(appointments))


def test_appointments_are_kept_in_time_and_given_up_after_the_timeout():
    from bodyguards.strategy.ring_robot import can_make, keep_appointments

    robot = _view((2.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)})
    assert keep_appointments(0.0, robot, timeout=10.0) is None       # 10 s away, 30 s to go: explore
    assert keep_appointments(9.0, robot, timeout=10.0) is None       # still 10 s to spare
    going = keep_appointments(11.0, robot, timeout=10.0)             # now it is time to go
    assert going.mode == "ring" and going.target == (12.5, 1.5)
    assert can_make(robot, 0.0, (5.5, 1.5)) and can_make(robot, 0.0, (1.5, 1.5 + 0.0)) is not False
    assert not can_make(robot, 25.0, (5.5, 1.5))
    at_point = _view((12.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)})
    assert keep_appointments(5.0, at_point, timeout=10.0) is None    # early: explore meanwhile
    assert keep_appointments(5.0, at_point, timeout=10.0, spare_time_explores=False).mode == "wait"
    assert keep_appointments(35.0, at_point, timeout=10.0).mode == "wait"
    assert keep_appointments(41.0, at_point, timeout=10.0) is None   # the peer never came
    assert at_point.appointments == {}


def _peer_news(t, appointments):
    from bodyguards.sim.strategy_api import PeerNews, Plan

    return PeerNews(t, (12.5, 1.5), Plan(), dict(appointments))


def test_successor_takes_on_the_meeting_time_its_predecessor_postponed():
    from bodyguards.strategy.ring_robot import adopt_postponed, next_appointment

    successor = _view((12.5, 1.5), {"robot_0": ((15.5, 1.5), 40.0)})
    successor.name, successor.index = "robot_1", 1
    successor.peers["robot_0"] = _peer_news(10.0, {"robot_1": ((15.5, 1.5), 70.0)})
    adopt_postponed(11.0, successor, robots=2)
    assert next_appointment(successor) == ("robot_0", (15.5, 1.5), 70.0)
    # Old news, another meeting point, an earlier time or news from a successor change nothing.
    for t, appointment in ((20.0, ((15.5, 1.5), 90.0)), (11.0, ((3.5, 1.5), 90.0)), (11.0, ((15.5, 1.5), 50.0))):
        successor.peers["robot_0"] = _peer_news(10.0, {"robot_1": appointment})
        adopt_postponed(t, successor, robots=2)
        assert successor.appointments["robot_0"] == ((15.5, 1.5), 70.0)
    predecessor = _view((12.5, 1.5), {"robot_1": ((15.5, 1.5), 40.0)})
    predecessor.peers["robot_1"] = _peer_news(10.0, {"robot_0": ((15.5, 1.5), 70.0)})
    adopt_postponed(11.0, predecessor, robots=2)
    assert predecessor.appointments["robot_1"] == ((15.5, 1.5), 40.0)


def test_a_return_keeps_the_next_appointment_or_the_predecessor_postpones_it():
    from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams

    planner = BodyGuardsRobot(RobotParams(ring=True))
    robot = _view((10.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)})
    # Meeting the operator at x=4.5 at t=10 leaves 8 m back: there by t=18, before 30.
    assert planner._keeps_appointment(robot, (4.5, 1.5), 10.0, postpone=None)
    # At t=25 it would be back only at t=33: not without postponing ...
    assert not planner._keeps_appointment(robot, (4.5, 1.5), 25.0, postpone=None)
    assert robot.appointments["robot_1"] == ((12.5, 1.5), 30.0)
    # ... which moves the meeting to when the robot can be there (eq:return-event).
    assert planner._keeps_appointment(robot, (4.5, 1.5), 25.0, postpone="robot_1")
    assert robot.appointments["robot_1"] == ((12.5, 1.5), pytest.approx(33.0))
