"""Simulator rules: communication (eq:com), sensing, detection, merging, the safety monitor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent import comm
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import MissionParams, Plan
from bodyguards.sim.config import SimConfig
from bodyguards.sim.engine import Simulation
from bodyguards.sim.safety import SafetyMonitor
from bodyguards.strategy.reference import ReferenceStrategy
from conftest import ascii_grid

ROOMS = ascii_grid([
    "###########",
    "#....#....#",
    "#....#....#",
    "#.........#",
    "###########",
])


@pytest.mark.parametrize(
    ("a", "b", "comm_range", "expected"),
    [
        ((1.5, 1.5), (3.5, 1.5), 5.0, True),     # same room, in range
        ((1.5, 1.5), (8.5, 1.5), 10.0, False),   # wall between them
        ((1.5, 1.5), (8.5, 1.5), math.inf, True),  # full communication ignores walls
        ((1.5, 3.5), (9.5, 3.5), 5.0, False),    # line of sight but out of range
        ((1.5, 3.5), (9.5, 3.5), 8.0, True),
    ],
)
def test_communication_needs_range_and_line_of_sight(a, b, comm_range, expected):
    assert comm.in_contact(ROOMS, a, b, comm_range) is expected


def test_merge_known_beats_unknown_and_newer_wins():
    a = Knowledge.unknown_like(ROOMS)
    b = Knowledge.unknown_like(ROOMS)
    seen = np.zeros(ROOMS.shape, bool)
    seen[1, 1:4] = True
    a.observe(ROOMS, seen, t=1.0)
    b.grid.data[1, 3] = core.OCCUPIED  # b saw (3, 1) occupied, but later
    b.stamp[1, 3] = 5.0
    b.grid.data[2, 2] = core.FREE
    b.stamp[2, 2] = 0.5
    b.adversaries[7] = core.Adversary((2.5, 2.5), 1.0)
    a.merge_from(b)
    assert a.grid.data[1, 1] == core.FREE           # a's own, b knows nothing there
    assert a.grid.data[1, 3] == core.OCCUPIED       # b's newer observation wins
    assert a.grid.data[2, 2] == core.FREE           # unknown to a, known to b
    assert a.grid.data[3, 5] == core.UNKNOWN
    assert 7 in a.adversaries
    older = Knowledge.unknown_like(ROOMS)
    older.grid.data[1, 1] = core.OCCUPIED
    older.stamp[1, 1] = 0.1
    a.merge_from(older)
    assert a.grid.data[1, 1] == core.FREE           # older observation loses


def _params(goal, comm_range=5.0, detection_range=3.0):
    return MissionParams(goal=goal, detection_range=detection_range, comm_range=comm_range)


def test_robot_senses_only_its_room_and_detects_adversaries_in_sight():
    adversaries = [core.Adversary((3.5, 2.5), 1.0), core.Adversary((8.5, 1.5), 1.0)]
    sim = Simulation(ROOMS, (1.5, 1.5), [(1.5, 1.5)], adversaries, _params((9.5, 1.5)), ReferenceStrategy())
    sim.sense(sim.robots[0])
    grid = sim.robots[0].view.knowledge.grid
    assert grid.data[1, 3] == core.FREE and grid.data[1, 5] == core.OCCUPIED
    assert grid.data[1, 8] == core.UNKNOWN          # behind the wall
    assert set(sim.robots[0].view.knowledge.adversaries) == {0}


def test_safety_monitor_counts_entries_into_risk_and_unknown():
    adversary = core.Adversary((8.5, 3.5), 2.0)
    monitor = SafetyMonitor(ROOMS, [adversary])
    known = ROOMS.with_data(ROOMS.data.copy())
    for x in (1.5, 5.5, 6.5, 7.5, 5.5, 6.6):
        monitor.check((x, 3.5), known, dt=0.5)
    assert monitor.report.risk_entries == 2
    assert monitor.report.risk_time_s == pytest.approx(1.5)
    assert monitor.report.min_clearance_m == pytest.approx(1.0)
    unknown = ROOMS.with_data(np.full(ROOMS.shape, core.UNKNOWN, np.int8))
    monitor.check((1.5, 1.5), unknown, dt=0.5)
    assert monitor.report.unknown_entries == 1
    assert monitor.report.violations == 3


CORRIDOR = ascii_grid([
    "####################",
    "#..................#",
    "#..................#",
    "#........#.........#",
    "####################",
], resolution=0.5)


def _run(seed_offset=0.0, robots=1, time_limit=600.0):
    start = (1.0, 1.0)
    starts = [(1.0 + seed_offset, 1.0)] * robots
    sim = Simulation(CORRIDOR, start, starts, [], _params((9.25, 1.25)), ReferenceStrategy(return_period=20.0),
                     SimConfig(time_limit=time_limit))
    return sim, sim.run()


def test_reference_strategy_escorts_the_operator_to_the_goal_safely():
    sim, status = _run()
    assert status == "reached"
    assert sim.safety.report.violations == 0
    assert sim.find_time is not None and sim.find_time <= sim.reach_time
    assert sim.reach_time == pytest.approx(sim.t)
    assert sum(1 for e in sim.events if e.kind == "return") >= 1


def test_simulation_is_deterministic():
    a, _ = _run(robots=2)
    b, _ = _run(robots=2)
    assert a.t == b.t
    assert a.operator.trajectory == b.operator.trajectory
    assert a.events == b.events


def test_unreachable_goal_ends_at_once():
    walled = ascii_grid(["#######", "#..#..#", "#######"])
    sim = Simulation(walled, (1.5, 1.5), [(1.5, 1.5)], [], _params((4.5, 1.5)), ReferenceStrategy())
    assert sim.run() == "unreachable"


def test_mapped_is_not_cleared_and_detection_matches_clearing():
    long_hall = ascii_grid(["#" * 14, "#" + "." * 12 + "#", "#" * 14])
    adversaries = [core.Adversary((9.5, 1.5), 1.0), core.Adversary((3.5, 1.5), 1.0)]
    sim = Simulation(long_hall, (1.5, 1.5), [(1.5, 1.5)], adversaries, _params((12.5, 1.5)), ReferenceStrategy())
    sim.sense(sim.robots[0])
    k = sim.robots[0].view.knowledge
    assert k.grid.data[1, 9] == core.FREE          # mapped from 8 m away ...
    assert not k.cleared[1, 9]                     # ... but not cleared (detection range 3 m)
    assert k.cleared[1, 4] and set(k.adversaries) == {1}
    view = k.risk_view()
    assert view.data[1, 9] == core.UNKNOWN and view.data[1, 2] == core.FREE
    other = Knowledge.unknown_like(long_hall)
    other.merge_from(k)
    assert other.cleared[1, 4] and not other.cleared[1, 9]


class _StayPut:
    name = "stay"

    def plan_robot(self, t, robot):
        return Plan()

    def plan_operator(self, t, operator):
        return Plan((), "wait")


def test_robots_share_operator_news_but_each_keeps_its_own_operator_contact_time():
    # robot_0 is near the operator; robot_1 hears robot_0 but not the operator.
    sim = Simulation(ROOMS, (1.5, 1.5), [(2.5, 2.5), (4.5, 3.5)], [], _params((9.5, 1.5), comm_range=3.0),
                     _StayPut(), SimConfig(time_limit=60.0))
    first, second = sim.robots
    while sim.t < 4.25:
        sim.step()
    assert "operator" in first.view.contacts and "operator" not in second.view.contacts
    assert "robot_0" in second.view.contacts
    assert first.view.last_operator_contact == pytest.approx(4.0)  # exchanges every 2 s
    assert second.view.operator_news == first.view.operator_news  # the news travels on ...
    assert second.view.last_operator_contact == 0.0               # ... the contact does not
