"""The BodyGuards strategy in the simulator: operator estimate, and whole tiny missions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bodyguards import cli
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan
from bodyguards.strategy.courier import courier
from bodyguards.strategy.operator_search import predict_replan
from bodyguards.strategy.robot import estimate_operator
from bodyguards.strategy.robot_params import RobotParams
from conftest import ascii_grid

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
PARAMS = MissionParams(goal=(9.5, 0.5), operator_speed=0.5, detection_range=3.0)


def _robot_with_news(news):
    grid = ascii_grid([".........."])
    return AgentView("robot_0", 0, (0.5, 0.5), Knowledge.unknown_like(grid), PARAMS, operator_news=news)


def test_operator_estimate_walks_the_last_plan_at_the_operator_speed():
    plan = Plan(((2.5, 0.5), (2.5, 4.5)), "move", (2.5, 4.5))
    robot = _robot_with_news(OperatorNews(time=10.0, position=(0.5, 0.5), plan=plan))
    position, rest, arrival = estimate_operator(robot, t=16.0)  # 3 m walked
    assert position == pytest.approx((2.5, 1.5))
    assert rest == [(2.5, 4.5)]
    assert arrival == pytest.approx(16.0 + 3.0 / 0.5)
    position, rest, arrival = estimate_operator(robot, t=100.0)  # long arrived: waiting
    assert position == pytest.approx((2.5, 4.5)) and rest == [] and arrival == pytest.approx(100.0)
    assert estimate_operator(_robot_with_news(None), 5.0) is None


def test_a_return_that_found_nobody_predicts_where_the_operator_went_once():
    """The operator's news predates the robot's map: with it, the operator took a new temporary goal."""
    from bodyguards.strategy.robot import BodyGuardsRobot

    corridor = ascii_grid(["........................"], resolution=0.5)  # 12 m, the goal at its end
    params = MissionParams(goal=(11.75, 0.25), operator_speed=0.5, detection_range=3.0)
    knowledge = Knowledge.unknown_like(corridor)
    knowledge.observe(corridor, np.ones(corridor.shape, bool), 0.0, np.ones(corridor.shape, bool))
    news = OperatorNews(time=10.0, position=(0.25, 0.25), plan=Plan((), "wait", (0.25, 0.25)))
    robot = AgentView("robot_0", 0, (6.0, 0.25), knowledge, params, operator_news=news)
    robot.memory.update(operator_view=knowledge.risk_view(), operator_adversaries=())
    assert estimate_operator(robot, 40.0)[0] == pytest.approx((0.25, 0.25))  # it waits where it was
    strategy = BodyGuardsRobot()
    assert predict_replan(robot, strategy.operator_params)  # with the whole corridor known, it walks to the goal
    position, rest, _ = estimate_operator(robot, 20.0)  # 5 m along its new path
    assert position == pytest.approx((5.25, 0.25), abs=0.3)
    assert rest and rest[-1] == pytest.approx(params.goal, abs=0.3)
    assert not predict_replan(robot, strategy.operator_params)  # one prediction per news: then the news is stale


def test_a_robot_whose_news_went_stale_explores_then_looks_for_the_operator():
    """E14: robots that all missed a waiting operator used to explore until the map was done."""
    from bodyguards.strategy.operator_search import SEARCH
    from bodyguards.strategy.robot import BodyGuardsRobot

    corridor = ascii_grid(["........................"] * 5, resolution=0.5)
    params = MissionParams(goal=(11.75, 0.25), operator_speed=0.5, detection_range=3.0)
    knowledge = Knowledge.unknown_like(corridor)
    seen = np.zeros(corridor.shape, bool)
    seen[:, :12] = True  # the west half known: a frontier is left
    knowledge.observe(corridor, seen, 0.0, seen)
    news = OperatorNews(time=10.0, position=(0.25, 0.25), plan=Plan((), "wait", (0.25, 0.25)))
    robot = AgentView("robot_0", 0, (5.25, 0.25), knowledge, params, operator_news=news)
    robot.memory.update(operator_view=knowledge.risk_view(), operator_adversaries=(), stale_news=10.0,
                        stale_since=50.0)
    strategy = BodyGuardsRobot()
    explore = strategy._explore(100.0, robot)
    assert explore.mode == "explore"
    assert strategy._maybe_return(100.0, robot, explore) is explore  # stale for 50 s: explores on
    timeout = strategy.params.stale_timeout
    plan = strategy._maybe_return(50.0 + timeout + 1.0, robot, explore)
    assert plan.mode == "return" and robot.memory["return_rule"] == SEARCH
    assert plan.target == pytest.approx((0.25, 0.25))  # where the news saw it waiting


def test_a_robot_back_where_nobody_waits_decides_again_on_a_peers_newer_news():
    """E15: a return goes where the news it began on put the operator; when a peer brought
    newer news on the way (bench: cave, 3 robots, seed 8), the robot must not wait there and
    call the news stale."""
    from bodyguards.strategy.robot import BodyGuardsRobot

    corridor = ascii_grid(["........................"] * 5, resolution=0.5)
    params = MissionParams(goal=(11.75, 0.25), operator_speed=0.5, detection_range=3.0)
    knowledge = Knowledge.unknown_like(corridor)
    seen = np.zeros(corridor.shape, bool)
    seen[:, :12] = True
    knowledge.observe(corridor, seen, 0.0, seen)
    old = OperatorNews(time=10.0, position=(0.25, 0.25), plan=Plan((), "wait", (0.25, 0.25)))
    arrived = Plan((), "return", (0.25, 0.25))
    robot = AgentView("robot_0", 0, (0.25, 0.25), knowledge, params, plan=arrived, operator_news=old)
    robot.memory.update(operator_view=knowledge.risk_view(), operator_adversaries=(), return_news=10.0,
                        meeting_time=30.0, contact=robot.last_operator_contact)
    strategy = BodyGuardsRobot()
    assert strategy.plan(40.0, robot).mode == "wait"  # on the news it came with: wait for the operator
    robot.operator_news = OperatorNews(time=25.0, position=(4.75, 2.25), plan=Plan((), "wait", (4.75, 2.25)))
    again = strategy.plan(40.0, robot)
    assert again.mode != "wait" and "stale_news" not in robot.memory
    if again.mode == "return":
        assert robot.memory["return_news"] == 25.0 and again.target != arrived.target


def test_a_robot_that_gave_up_on_a_clusters_representative_tries_the_rest_of_the_cluster():
    """bench safety's mission 253: the one frontier cluster of the start's chamber had its
    representative in a rock's shadow; giving up on it used to drop the whole cluster."""
    from bodyguards.strategy.robot import BodyGuardsRobot

    # The frontier: column 17 (x 8.75 m), y 0.25 .. 4.25 m; far from the operator (where the
    # robot is, without news), so the robot heads for representatives.
    world = ascii_grid(["..................??"] * 9, resolution=0.5)
    params = MissionParams(goal=(9.75, 2.25), operator_speed=0.5, detection_range=3.0)
    knowledge = Knowledge.unknown_like(world)
    knowledge.observe(world, world.data >= 0, 0.0, world.data >= 0)
    robot = AgentView("robot_0", 0, (0.25, 0.25), knowledge, params)
    strategy = BodyGuardsRobot()
    first = strategy._explore(0.0, robot)
    assert first.mode == "explore"
    robot.memory["given_up"] = [first.target]
    again = strategy._explore(1.0, robot)
    assert again.mode == "explore" and again.target[0] == pytest.approx(8.75)  # the same cluster
    assert abs(again.target[1] - first.target[1]) > 0.75  # beyond the cell given up and its neighbours
    robot.memory["given_up"] = [(8.75, 0.25 + 0.5 * k) for k in range(9)]
    assert strategy._explore(2.0, robot).mode == "idle"  # every cell given up: nothing left


def test_bench_safety_mission_253_is_no_longer_a_timeout():
    from bodyguards.bench.safety_bench import mission_world, safety_task
    from bodyguards.world.generate_mission import team_size

    row = safety_task(mission_world(253), "bodyguards", team_size(253), 253)
    assert row["status"] == "reached" and row["safety_violations"] == 0


def test_bench_safety_mission_15_is_no_longer_a_timeout():
    """Both robots' returns found nobody, marked the news stale and never came back."""
    from bodyguards.bench.safety_bench import mission_world, safety_task
    from bodyguards.world.generate_mission import team_size

    row = safety_task(mission_world(15), "bodyguards", team_size(15), 15)
    assert row["status"] == "reached" and row["safety_violations"] == 0


@pytest.mark.parametrize("world", ["tiny_corridor", "tiny_rooms"])
def test_bodyguards_escorts_the_operator_safely_on_tiny_worlds(tmp_path, world):
    assert cli.main(["run", str(WORLDS / f"{world}.yaml"), "--method", "bodyguards", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "reached"
    assert summary["safety_violations"] == 0
    assert summary["return_events"] >= 1
    assert "return_opt" in summary["planning_ms"]
    # Every return event has its rule; the escort is at least as long as the shortest safe path.
    rules = summary["return_events_by_rule"]
    assert sum(rules.values()) == summary["return_events"] and set(rules) <= {"optimisation", "news", "contact"}
    assert rules["contact"] >= 1  # at the start, all together
    assert summary["operator_distance_m"] >= summary["shortest_safe_path_m"] - 0.5
    assert 0.0 <= summary["longest_stall_s"] < summary["reach_time_s"]


@pytest.mark.parametrize("method, rule, world",
                         [("ttc", "timer", "tiny_corridor"), ("etc-literal", "news", "tiny_rooms")])
def test_a_baseline_names_the_rule_its_returns_follow(tmp_path, method, rule, world):
    assert cli.main(["run", str(WORLDS / f"{world}.yaml"), "--method", method, "--out", str(tmp_path)]) == 0
    rules = json.loads((tmp_path / "summary.json").read_text())["return_events_by_rule"]
    assert set(rules) <= {rule, "contact"} and rules.get(rule, 0) >= 1


# The short way (bottom corridor) is held by an adversary nobody knows of; the long way
# round the top is safe.
_LAYOUT = ascii_grid(list(reversed([
    "########################",
    "#......................#",
    "#.####################.#",
    "#.####################.#",
    "#.####################.#",
    "#.####################.#",
    "#......................#",
    "########################",
])))
# Each layout cell is 3 x 3 cells of 0.2 m: corridors 0.6 m wide, the map 14.4 m x 4.8 m.
TWO_WAYS = _LAYOUT.with_data(np.kron(_LAYOUT.data, np.ones((3, 3), np.int8)).astype(np.int8))
TWO_WAYS = type(TWO_WAYS)(TWO_WAYS.data, 0.2)


def test_robot_that_finds_the_short_corridor_blocked_returns_and_the_operator_goes_round():
    from bodyguards import core
    from bodyguards.sim.config import SimConfig
    from bodyguards.sim.engine import Simulation
    from bodyguards.strategy.bodyguards import BodyGuardsStrategy

    params = MissionParams(goal=(13.5, 0.9), detection_range=3.0)
    adversary = core.Adversary((7.2, 0.9), 3.0)
    sim = Simulation(TWO_WAYS, (0.9, 0.9), [(0.9, 0.9)], [adversary], params, BodyGuardsStrategy(),
                     SimConfig(time_limit=1500))
    assert sim.run() == "reached"
    assert sim.safety.report.violations == 0
    detected = sim.robots[0].view.knowledge.detected[0]
    returns = [e.time for e in sim.events if e.kind == "return" and e.time > detected]
    assert returns, "the robot did not come back to tell the operator"
    ys = [y for _, _, y in sim.operator.trajectory]
    assert max(ys) > 3.6  # the operator went round the top


# A corridor to the goal, known free all the way; a side room opens on unknown space half-way.
# The potential risk zone of that opening covers the corridor: the operator would stop there.
BLOCKED_CORRIDOR = [
    "######################",
    "#....................#",
    "#....................#",
    "#....................#",
    "#########...##########",
    "#########???##########",
    "######################",
]


def test_the_zone_that_first_cuts_the_operators_route_is_found():
    from bodyguards.strategy.route_blocker import operator_blocker

    params = (2.0, 1.0, 3)  # risk range [m], sample step [m], min cluster size
    grid = ascii_grid(BLOCKED_CORRIDOR)
    spot = operator_blocker(grid, (), (1.5, 2.5), (20.5, 2.5), *params)
    assert spot is not None
    # On the corridor, at most the risk range from the opening's frontier (row 4, x 9..11).
    assert 1.5 <= spot[1] <= 3.5 and 7.0 <= spot[0] <= 10.5
    assert min(abs(spot[0] - x) for x in (9.5, 10.5, 11.5)) <= params[0] + 1.0
    # Without the opening, nothing stands in the way.
    closed = ascii_grid([row.replace("?", "#").replace("...#", "####") if i >= 4 else row
                         for i, row in enumerate(BLOCKED_CORRIDOR)])
    assert operator_blocker(closed, (), (1.5, 2.5), (20.5, 2.5), *params) is None


def test_the_zone_of_the_frontier_ahead_stops_the_operator_too():
    from bodyguards.strategy.route_blocker import operator_blocker

    # The corridor's east half unknown: the operator stops short of the frontier ahead, at
    # the edge of its zone, the first zone cell on its route.
    params = (2.0, 1.0, 3)  # risk range [m], sample step [m], min cluster size
    rows = [row[:6] + "?" * 15 + row[-1] if 1 <= i <= 3 else row for i, row in enumerate(BLOCKED_CORRIDOR)]
    rows[4] = rows[5] = "#" * len(rows[0])
    spot = operator_blocker(ascii_grid(rows), (), (1.5, 2.5), (20.5, 2.5), *params)
    assert spot is not None and 6.0 - params[0] - 1.0 <= spot[0] < 6.0
    # Standing in unknown-free space past every zone, or with no way at all: nothing to clear.
    walled = ascii_grid(["#" * len(rows[0])] * len(rows))
    walled.data[2, 1] = walled.data[2, 20] = 0
    assert operator_blocker(walled, (), (1.5, 2.5), (20.5, 2.5), *params) is None


def _courier_view(name, peer, peer_mode, contacts):
    """Parameters with one courier per news, and ``name``'s view: ``peer``'s plan heard at 10 s."""
    grid = ascii_grid([".........."])
    view = AgentView(name, int(name[-1]), (0.5, 0.5), Knowledge.unknown_like(grid), PARAMS,
                     peer_plans={peer: (10.0, Plan(((2.5, 0.5),), peer_mode, (2.5, 0.5)))}, contacts=contacts)
    return RobotParams(one_courier=True), view


def test_of_two_robots_in_contact_only_the_lower_index_carries_the_news_back():
    params, view = _courier_view("robot_1", "robot_0", "return", {"robot_0", "operator"})
    assert courier(11.0, view, params) == "robot_0"  # robot_0 is on its way: robot_1 explores on
    params, view = _courier_view("robot_1", "robot_0", "explore", {"robot_0"})
    assert courier(11.0, view, params) is None  # robot_0 is not going back
    params, view = _courier_view("robot_1", "robot_0", "return", set())
    assert courier(11.0, view, params) is None  # out of contact: their news may differ
    params, view = _courier_view("robot_1", "robot_0", "return", {"robot_0"})
    assert courier(20.0, view, params) is None  # heard too long ago
    params, view = _courier_view("robot_0", "robot_1", "return", {"robot_1"})
    assert courier(11.0, view, params) is None  # a higher index never holds the lower one back
    _, view = _courier_view("robot_1", "robot_0", "return", {"robot_0"})
    assert courier(11.0, view, RobotParams(one_courier=False)) is None  # each decides alone


# A hall: an opening above the operator's end (west), the way on to the goal at the east end.
HALL_WITH_OPENING = [
    "####?????###########",
    "#..................?",
    "#..................?",
    "#..................?",
    "####################",
]


@pytest.mark.parametrize("waiting, free_waiting_only, expected_x", [
    (False, True, 9.25),   # it walks: eq:next-frontier alone, the way on to the goal
    (False, False, 1.75),  # the rule as it was: the zone at its feet first, whatever it does
    (True, True, 1.75),    # it waits at its temporary goal: free it
])
def test_a_robot_clears_at_the_operators_feet_only_while_the_operator_waits(waiting, free_waiting_only, expected_x):
    from bodyguards.strategy.robot import BodyGuardsRobot

    world = ascii_grid(HALL_WITH_OPENING, resolution=0.5)
    knowledge = Knowledge.unknown_like(world)
    knowledge.observe(world, world.data >= 0, 0.0, world.data >= 0)
    at = (1.25, 1.25)
    plan = Plan((), "wait", at) if waiting else Plan((at, (2.25, 1.25)), "move", (2.25, 1.25))
    params = MissionParams(goal=(9.75, 1.25), operator_speed=0.5, detection_range=3.0)
    robot = AgentView("robot_0", 0, (7.75, 1.25), knowledge, params, operator_news=OperatorNews(10.0, at, plan))
    explore = BodyGuardsRobot(RobotParams(free_waiting_only=free_waiting_only))._explore(10.0, robot)
    assert explore.mode == "explore" and explore.target[0] == pytest.approx(expected_x)
