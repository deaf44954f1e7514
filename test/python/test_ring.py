"""Ring meetings: topology (closing around gone robots), eq:meeting-point and the tailing plans of eq:tailing-plan."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from bodyguards.strategy.ring import is_predecessor, meeting_point, plan_ring_meeting, ring_neighbours
from conftest import ascii_grid

HALL = ascii_grid(["#" * 22, "#" + "." * 20 + "#", "#" * 22])
WORLDS = Path(__file__).resolve().parents[2] / "worlds"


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


@pytest.mark.parametrize(
    ("index", "robots", "gone", "expected"),
    [(0, 4, {1}, (2, 3)), (2, 4, {1}, (0, 3)), (3, 4, {1}, (0, 2)), (1, 4, {1}, (0, 2)),  # never gone itself
     (0, 5, {1, 2}, (3, 4)), (3, 5, {1, 2}, (0, 4)), (4, 5, {2}, (0, 3)), (1, 5, {0, 4}, (2, 3)),
     (0, 4, {1, 2}, (3,)), (3, 5, {0, 1, 2}, (4,)), (0, 4, {1, 2, 3}, ())],
)
def test_the_ring_closes_around_gone_robots(index, robots, gone, expected):
    assert ring_neighbours(index, robots, gone) == expected


def test_predecessor_in_a_ring_without_gone_robots():
    assert is_predecessor(0, 2, 4, {1}) and not is_predecessor(2, 0, 4, {1}) and is_predecessor(3, 0, 4, {1})
    assert is_predecessor(0, 3, 5, {1, 2}) and is_predecessor(4, 0, 5, {1, 2}) and not is_predecessor(3, 0, 5, {1, 2})
    assert is_predecessor(0, 1, 4, {1}) and is_predecessor(1, 2, 4, {1})  # i and j themselves stay in the ring
    # Two left: the lower index comes first, as for a team of two.
    assert is_predecessor(0, 3, 4, {1, 2}) and not is_predecessor(3, 0, 4, {1, 2})
    assert is_predecessor(1, 4, 5, {0, 2, 3}) and not is_predecessor(4, 1, 5, {0, 2, 3})
    # Without gone robots: the fixed ring i -> i + 1.
    for robots in range(2, 7):
        for i in range(robots):
            for j in range(robots):
                expected = i < j if robots == 2 else (i + 1) % robots == j
                assert is_predecessor(i, j, robots) == is_predecessor(i, j, robots, ()) == expected
    with pytest.raises(ValueError, match="robots 0 and 4"):
        is_predecessor(0, 4, 4)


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


def _view(position, appointments, index=0, robots=2):
    from bodyguards.agent.knowledge import Knowledge
    from bodyguards.agent.strategy_api import AgentView, MissionParams

    params = MissionParams(goal=(20.5, 1.5), robot_speed=1.0, detection_range=3.0, robots=robots)
    knowledge = Knowledge.unknown_like(HALL)
    knowledge.grid.data[:] = HALL.data
    return AgentView(f"robot_{index}", index, position, knowledge, params, appointments=dict(appointments))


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


def _peer_news(t, appointments, position=(12.5, 1.5)):
    from bodyguards.agent.strategy_api import PeerNews, Plan

    return PeerNews(t, position, Plan(), dict(appointments))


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
    from bodyguards.strategy.ring_robot import keeps_appointment
    from bodyguards.strategy.robot import RobotParams

    late = RobotParams().late_allowance
    robot = _view((10.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)})
    # Meeting the operator at x=4.5 at t=10 leaves 8 m back: there by t=18, before 30.
    assert keeps_appointment(robot, (4.5, 1.5), 10.0, None, late)
    # At t=45 it would be back only at t=53, later than the peer waits: not without postponing ...
    assert 30.0 + late < 53.0
    assert not keeps_appointment(robot, (4.5, 1.5), 45.0, None, late)
    assert robot.appointments["robot_1"] == ((12.5, 1.5), 30.0)
    # ... which moves the meeting to when the robot can be there (eq:return-event).
    assert keeps_appointment(robot, (4.5, 1.5), 45.0, "robot_1", late)
    assert robot.appointments["robot_1"] == ((12.5, 1.5), pytest.approx(53.0))
    # Back at t=33, within what the peer waits: the return goes ahead, the robot a little late.
    robot = _view((10.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)})
    assert keeps_appointment(robot, (4.5, 1.5), 25.0, None, late)
    assert robot.appointments["robot_1"] == ((12.5, 1.5), pytest.approx(33.0))


def _choose(view, start, avoid):
    """A fixed frontier chooser: the hall's west end first, then its east end."""
    return (18.5, 1.5) if avoid else (2.5, 1.5)


def test_neighbours_of_a_robot_that_did_not_come_give_up_on_it_and_meet_each_other():
    from bodyguards.strategy.ring_robot import keep_appointments, ring_gone, ring_meeting

    # Four robots; robot 1 failed. Robots 0 and 2 each wait for it at their meeting point.
    left = _view((8.5, 1.5), {"robot_1": ((8.5, 1.5), 30.0)}, index=0, robots=4)
    right = _view((12.5, 1.5), {"robot_1": ((12.5, 1.5), 30.0)}, index=2, robots=4)
    for robot, other in ((left, right), (right, left)):
        robot.contacts = {other.name}
        robot.peers[other.name] = _peer_news(45.0, other.appointments, other.position)
        robot.peers["robot_1"] = _peer_news(20.0, {robot.name: robot.appointments["robot_1"]}, (10.5, 1.5))
    assert keep_appointments(39.0, left, timeout=10.0).mode == "wait"  # within the timeout: still waiting
    assert ring_gone(left) == frozenset() and ring_meeting(39.0, left, 4, _choose) is None  # 2 is no neighbour yet
    for robot in (left, right):
        assert keep_appointments(45.0, robot, timeout=10.0) is None     # robot 1 did not come: given up on
        assert robot.appointments == {} and robot.memory["ring_gone"] == {"robot_1": 45.0}
        assert ring_gone(robot) == {1}
    assert ring_neighbours(0, 4, ring_gone(left)) == (2, 3) and ring_neighbours(2, 4, ring_gone(right)) == (0, 3)
    # In contact, 0 and 2 now plan their meeting as neighbours (0 is 2's predecessor), the same on both sides.
    plans = [ring_meeting(45.5, robot, 4, _choose) for robot in (left, right)]
    assert all(plan is not None and plan.mode == "ring" for plan in plans)
    assert left.appointments["robot_2"] == right.appointments["robot_0"]
    assert left.memory["ring_frontier"] == (2.5, 1.5) and right.memory["ring_frontier"] == (18.5, 1.5)
    # Planned again with an exploration horizon, the meeting is as far ahead, at the same point;
    # the time the tailing plans leave is spare, and the two no longer replan while in contact.
    tight = left.appointments["robot_2"]
    for robot in (left, right):
        robot.appointments.pop("robot_0" if robot is right else "robot_2")
    for robot in (left, right):
        ring_meeting(45.5, robot, 4, _choose, horizon=120.0)
    assert left.appointments["robot_2"] == right.appointments["robot_0"] == (tight[0], 165.5)
    assert tight[1] < 165.5
    assert ring_meeting(60.0, left, 4, _choose, horizon=120.0) is None  # not due: no new plan


def test_fresh_news_of_a_gone_robot_brings_it_back_into_the_ring():
    from bodyguards.strategy.ring_robot import keep_appointments, ring_gone

    robot = _view((8.5, 1.5), {"robot_1": ((8.5, 1.5), 30.0)}, index=0, robots=4)
    robot.peers["robot_1"] = _peer_news(20.0, {})
    keep_appointments(45.0, robot, timeout=10.0)
    robot.peers["robot_1"] = _peer_news(45.0, {})                         # not later than the mark
    assert ring_gone(robot) == {1} and ring_neighbours(0, 4, ring_gone(robot)) == (2, 3)
    robot.peers["robot_1"] = _peer_news(52.0, {})                         # late, not dead
    assert ring_gone(robot) == frozenset() and robot.memory["ring_gone"] == {}
    assert ring_neighbours(0, 4, ring_gone(robot)) == (1, 3)


def test_an_appointment_a_peer_in_contact_holds_is_taken_on():
    from bodyguards.strategy.ring_robot import adopt_offered

    offered = ((10.5, 1.5), 70.0)
    robot = _view((8.5, 1.5), {"robot_1": ((5.5, 1.5), 60.0)}, index=2, robots=4)
    robot.peers["robot_0"] = _peer_news(40.0, {"robot_2": offered, "robot_3": ((1.5, 1.5), 80.0)})
    # Not in contact, old news, or an appointment already past: nothing is taken on.
    for t, contacts, news in ((41.0, set(), 40.0), (45.0, {"robot_0"}, 40.0), (75.0, {"robot_0"}, 74.0)):
        robot.contacts = contacts
        robot.peers["robot_0"] = _peer_news(news, {"robot_2": offered})
        adopt_offered(t, robot)
        assert "robot_0" not in robot.appointments
    # Robot 2 has not given up on robot 1 yet, so 0 is no neighbour of its: it takes on 0's meeting all the same.
    robot.contacts = {"robot_0", "operator"}
    robot.peers["robot_0"] = _peer_news(40.0, {"robot_2": offered, "robot_3": ((1.5, 1.5), 80.0)})
    adopt_offered(41.0, robot)
    assert robot.appointments == {"robot_1": ((5.5, 1.5), 60.0), "robot_0": offered}
    # Two different appointments: both sides keep the later one, so neither side switches back.
    robot.peers["robot_0"] = _peer_news(42.0, {"robot_2": ((3.5, 1.5), 65.0)})
    adopt_offered(43.0, robot)
    assert robot.appointments["robot_0"] == offered
    other = _view((10.5, 1.5), {"robot_2": ((3.5, 1.5), 65.0)}, index=0, robots=4)
    other.contacts = {"robot_2"}
    other.peers["robot_2"] = _peer_news(42.0, dict(robot.appointments, robot_0=offered))
    adopt_offered(43.0, other)
    assert other.appointments["robot_2"] == robot.appointments["robot_0"] == offered


def test_a_four_robot_ring_closes_around_a_robot_that_fails():
    from bodyguards.sim.config import SimConfig
    from bodyguards.sim.runner import build_simulation
    from bodyguards.strategy.registry import METHODS
    from bodyguards.strategy.robot import RobotParams
    from bodyguards.world import load_mission
    from bodyguards.world.faults import FaultSpec, RobotFailure

    # The office, not tiny_rooms: four robots explore tiny_rooms before the gap is found, and
    # with nothing left to explore there is no next meeting to plan. 300 s: the meetings
    # planned with robot_1 before it fails lie a ring_horizon (120 s) ahead.
    failure, timeout = 20.0, RobotParams().meeting_timeout
    sim = build_simulation(load_mission(WORLDS / "office.yaml"), METHODS["bodyguards-ring"](), seed=0, robots=4,
                           config=SimConfig(time_limit=300.0), faults=FaultSpec(failures=(RobotFailure(1, failure),)))
    gone_at = {}    # survivor -> when it first marked robot_1 gone
    closed_at = {}  # survivor -> when it first held an appointment with the other side of the gap

    def record(s):
        for me, other in (("robot_0", "robot_2"), ("robot_2", "robot_0")):
            view = s.robots[int(me[-1])].view
            if "robot_1" in view.memory.get("ring_gone", {}):
                gone_at.setdefault(me, s.t)
            if other in view.appointments:
                closed_at.setdefault(me, s.t)
    sim.listeners.append(record)
    assert sim.run() in ("reached", "timeout") and sim.safety.report.violations == 0
    assert set(gone_at) == {"robot_0", "robot_2"} and min(gone_at.values()) >= failure + timeout
    # With a fixed ring 0 and 2 are never neighbours; here they plan meetings with each other.
    assert set(closed_at) == {"robot_0", "robot_2"} and min(closed_at.values()) > failure



def _tailing_robot(operator_plan):
    """robot_0 on its tailing plan to a meeting at x=8.5 (t=100) in a room whose east part is unknown."""
    from bodyguards.agent.knowledge import Knowledge
    from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan

    room = ascii_grid(["#" * 22] + ["#" + "." * 11 + "?" * 9 + "#"] * 3 + ["#" * 22])
    params = MissionParams(goal=(20.5, 2.5), robot_speed=1.0, detection_range=3.0, robots=2)
    knowledge = Knowledge.unknown_like(room)
    knowledge.grid.data[:] = room.data
    knowledge.cleared[:] = room.data >= 0
    robot = AgentView("robot_0", 0, (5.5, 2.5), knowledge, params, appointments={"robot_1": ((8.5, 2.5), 100.0)})
    robot.operator_news = OperatorNews(0.0, (2.5, 2.5), operator_plan)
    robot.plan = Plan(((6.5, 2.5), (7.5, 2.5), (8.5, 2.5)), "ring", (8.5, 2.5))
    robot.memory["ring_frontier"] = (8.5, 2.5)
    return robot


@pytest.mark.parametrize("operator_first", [True, False])
def test_appointments_wait_while_the_operator_waits_at_its_temporary_goal(operator_first):
    """E13: with the operator standing at its temporary goal the robot explores for it; a walking
    operator leaves the robot on its tailing plan."""
    from bodyguards.agent.strategy_api import Plan
    from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams

    planner = BodyGuardsRobot(RobotParams(ring=True, ring_operator_first=operator_first, ring_update_frontier=False))
    waiting = planner.plan(10.0, _tailing_robot(Plan()))
    assert waiting.mode == ("explore" if operator_first else "ring")
    walking = planner.plan(1.0, _tailing_robot(Plan(((2.5, 2.5), (11.5, 2.5)), "move", (11.5, 2.5))))
    assert walking.mode == "ring"


@pytest.mark.parametrize("update", [True, False])
def test_a_better_frontier_replaces_the_tails_while_the_appointment_still_holds(update):
    """eq:update_frontier during the tail: the room's frontier (x=11.5) instead of the planned
    one, since going there (6 s) and on to the meeting (3 s) keeps the appointment at t=100."""
    from bodyguards.agent.strategy_api import Plan
    from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams

    planner = BodyGuardsRobot(RobotParams(ring=True, ring_update_frontier=update))
    robot = _tailing_robot(Plan(((2.5, 2.5), (11.5, 2.5)), "move", (11.5, 2.5)))
    plan = planner.plan(1.0, robot)
    assert plan.mode == ("explore" if update else "ring")
    late = _tailing_robot(Plan(((2.5, 2.5), (11.5, 2.5)), "move", (11.5, 2.5)))
    late.appointments["robot_1"] = ((8.5, 2.5), 5.0)  # no time for the detour: the tail holds
    assert planner.plan(1.0, late).mode == "ring"


def test_an_appointment_past_its_timeout_is_dropped_while_the_robot_serves_a_waiting_operator():
    """E13 skips the appointments' own planning; expired ones must still go, or they would hold
    back the robot's returns (``ring_robot.keeps_appointment``) for good."""
    from bodyguards.agent.strategy_api import Plan
    from bodyguards.strategy.ring_robot import ring_gone
    from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams

    params = RobotParams(ring=True)
    robot = _tailing_robot(Plan())
    robot.appointments["robot_1"] = ((8.5, 2.5), 10.0)
    planner = BodyGuardsRobot(params)
    assert planner.plan(10.0 + params.meeting_timeout - 1.0, robot).mode == "explore"
    assert "robot_1" in robot.appointments  # within the peer's patience: it still holds
    planner.plan(10.0 + params.meeting_timeout + 1.0, robot)
    assert robot.appointments == {} and ring_gone(robot) == {1}


def test_a_contact_within_the_slack_of_the_appointment_holds_the_meeting():
    from bodyguards.strategy.ring_robot import ring_meeting

    # E16: two ring neighbours in contact before their meeting have just exchanged: within
    # contact_slack of the appointment that contact is the meeting, and the next is planned.
    meeting = ((10.5, 1.5), 100.0)
    left = _view((8.5, 1.5), {"robot_1": meeting}, index=0, robots=2)
    right = _view((12.5, 1.5), {"robot_0": meeting}, index=1, robots=2)

    def in_contact(t):
        for robot, other in ((left, right), (right, left)):
            robot.contacts = {other.name}
            robot.peers[other.name] = _peer_news(t, other.appointments, other.position)

    in_contact(10.0)
    assert ring_meeting(10.0, left, 2, _choose, horizon=120.0, contact_slack=80.0) is None  # 90 s early: not due
    assert left.appointments == {"robot_1": meeting}
    in_contact(25.0)
    plans = [ring_meeting(25.0, robot, 2, _choose, horizon=120.0, contact_slack=80.0) for robot in (left, right)]
    assert all(plan is not None and plan.mode == "ring" for plan in plans)
    assert left.appointments["robot_1"] == right.appointments["robot_0"]
    assert left.appointments["robot_1"][1] == 145.0  # a horizon after the contact, not after the old meeting


def test_the_contact_slack_must_stay_below_the_horizon():
    from bodyguards.strategy.robot_params import RobotParams

    assert RobotParams().ring_contact_slack < RobotParams().ring_horizon
    for slack in (120.0, -1.0):
        with pytest.raises(ValueError, match="ring_contact_slack"):
            RobotParams(ring_horizon=120.0, ring_contact_slack=slack)
