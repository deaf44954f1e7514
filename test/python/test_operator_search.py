"""A robot with news and nothing left to explore looks for the operator (strategy.operator_search)."""

from __future__ import annotations

import math

import numpy as np

from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan
from bodyguards.strategy.operator_search import SEARCH, search_places, search_plan, sweep_places
from conftest import ascii_grid

PARAMS = MissionParams(goal=(9.5, 0.5))


def robot_with_news() -> AgentView:
    grid = ascii_grid(["..........", "..........", ".........."])
    knowledge = Knowledge(grid, np.zeros(grid.shape), np.ones(grid.shape, bool))
    view = AgentView("robot_0", 0, (9.5, 2.5), knowledge, PARAMS)
    view.operator_news = OperatorNews(10.0, (0.5, 0.5), Plan(((2.5, 0.5), (5.5, 1.5)), "move", (5.5, 1.5)))
    return view


def test_the_places_are_the_predicted_goal_the_temporary_goal_where_it_was_and_its_path():
    view = robot_with_news()
    view.memory["operator_replan"] = (10.0, ((3.5, 2.5), (7.5, 2.5)))
    assert search_places(view) == [(7.5, 2.5), (5.5, 1.5), (0.5, 0.5), (2.5, 0.5)]
    view.memory["operator_replan"] = (9.0, ((7.5, 2.5),))  # a prediction for older news
    assert search_places(view)[0] == (5.5, 1.5)


def test_each_place_is_searched_in_turn_then_the_sweep_and_then_all_again():
    view = robot_with_news()
    targets = []
    for _ in range(6):
        plan = search_plan(view)
        assert plan.mode == "return" and math.dist(plan.waypoints[-1], plan.target) < 1e-9
        targets.append(plan.target)
    # The likely places, then the sweep's squares 4 m wide (the one at the news's position is
    # a likely place already), then all again.
    assert targets == [(5.5, 1.5), (0.5, 0.5), (2.5, 0.5), (4.5, 0.5), (8.5, 0.5), (5.5, 1.5)]
    assert view.memory["return_rule"] == SEARCH
    view.operator_news = OperatorNews(20.0, (4.5, 2.5), Plan((), "wait"))  # newer news: a new search
    assert search_plan(view).target == (4.5, 2.5)


def test_the_sweep_covers_the_free_space_reachable_from_the_news_nearest_first():
    rows = ["." * 12 + "#" + "." * 7] * 6
    grid = ascii_grid(rows)  # a wall at x = 12 m: the right part cannot be reached from the news
    knowledge = Knowledge(grid, np.zeros(grid.shape), np.ones(grid.shape, bool))
    view = AgentView("robot_0", 0, (0.5, 0.5), knowledge, MissionParams(goal=(19.5, 0.5), comm_range=3.0))
    view.operator_news = OperatorNews(10.0, (0.5, 0.5), Plan())
    places = sweep_places(view)
    assert len(places) == 8  # squares 3 m wide over 12 x 6 m, none beyond the wall
    assert places[0] == (0.5, 0.5) and all(p[0] < 12.0 for p in places)
    field = [abs(p[0] - 0.5) + abs(p[1] - 0.5) for p in places]
    assert field == sorted(field)
    for x in range(12):  # every free cell is within a square's reach of its place
        for y in range(6):
            assert min(max(abs(x + 0.5 - p[0]), abs(y + 0.5 - p[1])) for p in places) < 3.0


def test_a_search_ends_even_when_the_operator_moved_on_news_the_robot_never_heard():
    """The ROS graph's ring stall (docs/strategy.md, Known problem): the operator waits where
    none of the likely places is; a search over those alone went round them for good."""
    hall = ascii_grid(["." * 30] * 5)
    knowledge = Knowledge(hall, np.zeros(hall.shape), np.ones(hall.shape, bool))
    view = AgentView("robot_0", 0, (6.5, 2.5), knowledge, MissionParams(goal=(29.5, 0.5)))
    view.operator_news = OperatorNews(10.0, (0.5, 0.5), Plan(((2.5, 0.5), (5.5, 1.5)), "move", (5.5, 1.5)))
    operator = (27.5, 3.5)  # moved on since, on another robot's news
    likely = search_places(view)
    for k in range(40):
        plan = search_plan(view)
        if k < len(likely):
            assert plan.target == likely[k]
        view.position = plan.target
        if math.dist(view.position, operator) <= view.params.comm_range:
            break
    else:
        raise AssertionError("the search never came within radio range of the operator")
    assert k > len(likely)


def test_a_robot_that_never_heard_the_operator_goes_back_to_its_start_once_nothing_is_left():
    """Over a lossy radio every first exchange can be lost before the robots drive off (the ROS
    graph's sim_mission_faults once: the operator waited at the start for 700 s)."""
    from bodyguards.strategy.robot import BodyGuardsRobot, RobotParams

    hall = ascii_grid(["#" * 22, "#" + "." * 20 + "#", "#" * 22])
    knowledge = Knowledge.unknown_like(hall)
    knowledge.grid.data[:] = hall.data
    knowledge.cleared[:] = True
    robot = AgentView("robot_0", 0, (2.5, 1.5), knowledge, MissionParams(goal=(20.5, 1.5), robot_speed=1.0))
    planner = BodyGuardsRobot(RobotParams())
    assert planner.plan(0.0, robot).mode == "idle"  # nothing to explore, already at the start
    robot.position = (15.5, 1.5)
    back = planner.plan(5.0, robot)
    assert back.mode == "return" and back.target == (2.5, 1.5)
    assert robot.memory["return_rule"] == SEARCH
    robot.operator_news = OperatorNews(5.0, (2.5, 1.5), Plan())
    robot.plan = Plan()
    assert planner.plan(6.0, robot).mode != "return" or robot.memory["return_rule"] != SEARCH
