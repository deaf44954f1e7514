"""The Table I baselines (tare, poi, fsmp, etc, ttc, nprz): their choices on tiny maps, whole missions."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import cli, core
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.strategy_api import AgentView, MissionParams, OperatorNews, Plan
from bodyguards.sim.metrics import format_summary
from bodyguards.strategy.baselines.exploration import Candidate
from bodyguards.strategy.baselines.fsmp import FsmpParams, FsmpRobot, best_per_cost, sample_viewpoints
from bodyguards.strategy.baselines.poi import PoiRobot, progress_scores
from bodyguards.strategy.baselines.returns_policy import EventTriggeredRobot, TimeTriggeredRobot
from bodyguards.strategy.baselines.tare import TareParams, TareRobot, exploration_tour
from bodyguards.strategy.operator import OperatorParams, plan_operator, safe_operator_map
from bodyguards.strategy.registry import METHODS
from bodyguards.strategy.robot import BodyGuardsRobot
from conftest import ascii_grid

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
BASELINE_NAMES = ("tare", "poi", "fsmp", "etc", "ttc", "nprz")


def _params(goal, robots: int = 1) -> MissionParams:
    return MissionParams(goal=goal, operator_speed=0.5, detection_range=3.0, robots=robots)


def _knowing(grid: core.GridMap) -> Knowledge:
    """Knowledge of exactly ``grid``'s known cells, all of them cleared of adversaries."""
    knowledge = Knowledge.unknown_like(grid)
    known = grid.data >= 0
    knowledge.observe(grid, known, 0.0, known)
    return knowledge


def _view(grid: core.GridMap, position, goal, index: int = 0, robots: int = 1) -> AgentView:
    return AgentView(f"robot_{index}", index, position, _knowing(grid), _params(goal, robots))


def _plus(n: int = 15) -> core.GridMap:
    """A plus of 3-cell-wide corridors around the centre, each arm ending in unknown space (1 m cells)."""
    c = n // 2
    data = np.full((n, n), core.UNKNOWN, np.int8)
    ys, xs = np.mgrid[0:n, 0:n]
    inside = (xs >= 1) & (xs <= n - 2) & (ys >= 1) & (ys <= n - 2)
    band = inside & ((abs(ys - c) <= 1) | (abs(xs - c) <= 1))
    walls = inside & ~band & ((abs(ys - c) <= 2) | (abs(xs - c) <= 2))
    data[walls] = core.OCCUPIED
    data[band] = core.FREE
    return core.GridMap(data, 1.0)


PLUS = _plus()
CENTRE = (7.5, 7.5)
ARM_ENDS = {"right": (13.5, 7.5), "left": (1.5, 7.5), "up": (7.5, 13.5), "down": (7.5, 1.5)}


# ---- poi ---------------------------------------------------------------------------------
@pytest.mark.parametrize("goal, arm", [
    ((40.0, 9.0), "right"), ((-30.0, 6.0), "left"), ((8.0, 50.0), "up"), ((5.0, -20.0), "down"),
])
def test_poi_heads_for_the_frontier_with_most_progress_toward_the_goal(goal, arm):
    view = _view(PLUS, CENTRE, goal)
    plan = PoiRobot().plan(0.0, view)
    assert plan.mode == "explore"
    assert plan.target == pytest.approx(ARM_ENDS[arm])


@pytest.mark.parametrize("travel_weight, expected", [(0.0, "far"), (0.5, "far"), (1.5, "near")])
def test_poi_weighs_progress_against_travel(travel_weight, expected):
    frontier = core.frontiers(PLUS)[0]
    far = Candidate(frontier, (10.0, 0.0), 10.0)    # progress 10 m for 10 m of travel
    near = Candidate(frontier, (4.0, 0.0), 4.0)     # progress 4 m for 4 m
    scored = progress_scores((0.0, 0.0), (20.0, 0.0), [near, far], travel_weight)
    assert scored[0][1] is {"far": far, "near": near}[expected]
    assert scored[0][0] == pytest.approx(max(10 - travel_weight * 10, 4 - travel_weight * 4))


# ---- tare --------------------------------------------------------------------------------
def _line_distances(xs) -> np.ndarray:
    xs = np.asarray(xs, dtype=float)
    return np.abs(xs[:, None] - xs[None, :])


def _length(distances: np.ndarray, order) -> float:
    nodes = [0, *order]
    return float(sum(distances[a, b] for a, b in zip(nodes, nodes[1:])))


def test_tare_tour_on_a_line_goes_back_first_unlike_the_nearest_neighbour():
    # Robot at 0; clusters at 1, 2, 10 and -3. Nearest first (1, 2, 10, -3) is 23 m long;
    # the optimal open tour fetches -3 first: 3 + 4 + 1 + 8 = 16 m.
    distances = _line_distances([0, 1, 2, 10, -3])
    order = exploration_tour(distances, [100.0] * 4)
    assert order == [4, 1, 2, 3]
    assert _length(distances, order) == pytest.approx(16.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tare_tour_visits_every_cluster_worth_it_along_the_shortest_open_path(seed):
    rng = np.random.default_rng(seed)
    points = rng.random((6, 2)) * 20.0
    distances = np.linalg.norm(points[:, None] - points[None, :], axis=2)
    order = exploration_tour(distances, [1000.0] * 5)
    assert sorted(order) == [1, 2, 3, 4, 5]
    best = min(_length(distances, p) for p in itertools.permutations(range(1, 6)))
    assert _length(distances, order) == pytest.approx(best, abs=0.02)


@pytest.mark.parametrize("far_prize, visits_far", [(1.0, False), (5.0, False), (20.0, True)])
def test_tare_tour_drops_a_cluster_whose_gain_does_not_pay_the_detour(far_prize, visits_far):
    distances = _line_distances([0, 1, 2, 10])  # the far cluster costs 8 m more
    order = exploration_tour(distances, [50.0, 50.0, far_prize])
    assert order[:2] == [1, 2]
    assert (3 in order) is visits_far


def test_tare_tour_checks_its_input():
    assert exploration_tour(np.zeros((1, 1)), []) == []
    with pytest.raises(ValueError, match="distances"):
        exploration_tour(np.zeros((3, 3)), [1.0])
    with pytest.raises(ValueError, match="prizes"):
        exploration_tour(np.zeros((2, 2)), [-1.0])
    with pytest.raises(ValueError, match="gain_weight"):
        TareParams(gain_weight=0.0)


def _long_corridor() -> core.GridMap:
    """A corridor (1 m cells) open at both ends, with two doorways into unknown space above."""
    data = np.full((8, 45), core.UNKNOWN, np.int8)
    data[[1, 5], 1:41] = core.OCCUPIED
    data[2:5, 1:41] = core.FREE
    data[5, 13:15] = data[5, 19:21] = core.UNKNOWN
    return core.GridMap(data, 1.0)


LONG_CORRIDOR = _long_corridor()


@pytest.mark.parametrize("goal", [(40.0, 3.0), (-30.0, 3.0), (15.0, 50.0)])
def test_tare_ignores_the_goal_and_follows_the_tour_not_the_nearest_cluster(goal):
    # From x = 10.5 the doorways are 3 and 9 m away, the left end 9 m, the right end 30 m.
    # Nearest first is 3 + 6 + 21 + 39 = 69 m; the tour fetches the left end first: 49 m.
    view = _view(LONG_CORRIDOR, (10.5, 3.5), goal)
    nearest = min(core.frontiers(LONG_CORRIDOR, 3), key=lambda f: math.dist(f.representative, (10.5, 3.5)))
    assert nearest.representative == (13.5, 4.5)
    plan = TareRobot().plan(0.0, view)
    assert plan.mode == "explore"
    assert plan.target == (1.5, 3.5)


# ---- fsmp --------------------------------------------------------------------------------
# A hall (1 m cells) with a pillar; unknown space beyond the right wall's gap and outside.
HALL = ascii_grid([
    "????????????????????",
    "?##############?????",
    "?#............#?????",
    "?#....##......#?????",
    "?#....##.......?????",
    "?#....##.......?????",
    "?#....##.......?????",
    "?#............#?????",
    "?##############?????",
    "????????????????????",
])


@pytest.mark.parametrize("seed", [0, 7, 42])
def test_fsmp_samples_viewpoints_only_in_known_free_space_on_a_tree(seed):
    nodes = sample_viewpoints(HALL, (2.5, 2.5), np.random.default_rng(seed), nodes=40, step=2.0,
                              bias_cells=np.argwhere(core.frontier_mask(HALL))[:, ::-1], bias=0.3)
    assert 10 <= len(nodes) <= 40
    free = HALL.known_free()
    tree = [np.array([2.5, 2.5])]
    for point in nodes:
        x, y = HALL.cell_of(tuple(point))
        assert free[y, x]
        parent = min(tree, key=lambda q: math.dist(q, point))
        assert math.dist(parent, point) <= 2.0 + 1e-9  # each node is one step from the tree grown so far
        tree.append(point)
    again = sample_viewpoints(HALL, (2.5, 2.5), np.random.default_rng(seed), nodes=40, step=2.0,
                              bias_cells=np.argwhere(core.frontier_mask(HALL))[:, ::-1], bias=0.3)
    assert np.array_equal(nodes, again)


@pytest.mark.parametrize("gains, costs, expected", [
    ([10, 30, 20], [4.0, 14.0, 4.0], 2),       # 10/5, 30/15, 20/5
    ([10, 30, 20], [4.0, 5.0, 9.0], 1),        # 2, 5, 2
    ([0, 0], [1.0, 2.0], None),                # nothing to see
    ([50, 5], [math.inf, 100.0], 1),           # unreachable is no candidate
])
def test_fsmp_best_gain_per_cost(gains, costs, expected):
    assert best_per_cost(gains, costs, cost_offset=1.0) == expected


@pytest.mark.parametrize("start", [(2.5, 2.5), (2.5, 6.5), (12.5, 2.5)])
def test_fsmp_robot_heads_for_the_viewpoint_that_sees_the_unknown(start):
    view = _view(HALL, start, (40.0, 4.0))
    plan = FsmpRobot(FsmpParams(nodes=60)).plan(5.0, view)
    assert plan.mode == "explore"
    x, y = HALL.cell_of(plan.target)
    assert HALL.known_free()[y, x]
    assert plan.target[0] > 9.0  # near the gap in the right wall, the only view into the unknown
    assert FsmpRobot(FsmpParams(nodes=60)).plan(5.0, _view(HALL, start, (40.0, 4.0))) == plan  # deterministic


# ---- etc and ttc -------------------------------------------------------------------------
# A corridor, 1 m cells, walls above and below. At the exchange the robot knows x < 8; then it
# maps up to x < 16, which moves the operator's safe frontier on.
CORRIDOR = ascii_grid(["#" * 30] + ["." * 30] * 3 + ["#" * 30])
OPERATOR_START = (1.5, 2.5)
GOAL = (28.5, 2.5)
CONTACT = 10.0


def _returning_robot(strategy, news: bool = True, far_adversary_only: bool = False):
    """A robot right after an exchange with a walking operator; returns (view, its plan, arrival time)."""
    knowledge = Knowledge.unknown_like(CORRIDOR)
    xs = np.arange(CORRIDOR.width)[None, :].repeat(CORRIDOR.height, 0)
    knowledge.observe(CORRIDOR, xs < 8, CONTACT, xs < 8)
    operator_view = knowledge.risk_view()
    decision = plan_operator(OPERATOR_START, operator_view, [], GOAL, OperatorParams())
    assert decision.path and not decision.to_goal
    news_plan = Plan(decision.path, "move", decision.target)
    view = AgentView("robot_0", 0, (6.5, 2.5), knowledge, _params(GOAL), last_operator_contact=CONTACT,
                     operator_news=OperatorNews(CONTACT, OPERATOR_START, news_plan))
    view.plan = strategy.plan(CONTACT, view)  # the exchange is noted: what the operator got
    if news:
        if far_adversary_only:
            knowledge.learn_adversary(3, core.Adversary((27.5, 2.5), 1.0), CONTACT + 1)
        else:
            knowledge.observe(CORRIDOR, xs < 16, CONTACT + 1, xs < 16)
    length = sum(math.dist(a, b) for a, b in zip([OPERATOR_START, *decision.path[:-1]], decision.path))
    return view, decision.target, CONTACT + length / 0.5


def test_bodyguards_returns_to_a_waiting_operator_with_news_that_moves_it():
    robot = BodyGuardsRobot()
    view, target, arrival = _returning_robot(robot)
    plan = robot.plan(arrival + 1.0, view)
    assert plan.mode == "return"
    assert math.dist(plan.target, target) < 0.71  # where the operator waits


def test_etc_does_not_return_while_the_operator_walks_and_returns_when_it_waits():
    robot = EventTriggeredRobot()
    view, target, arrival = _returning_robot(robot)
    assert arrival > CONTACT + 3
    assert robot.plan(CONTACT + 2.0, view).mode != "return"
    plan = robot.plan(arrival + 1.0, view)
    assert plan.mode == "return"
    assert plan.target == pytest.approx(target)
    assert math.dist(plan.waypoints[-1], target) < 0.71


@pytest.mark.parametrize("news, far_adversary_only", [(False, False), (True, True)])
@pytest.mark.parametrize("make_robot", [EventTriggeredRobot, BodyGuardsRobot])
def test_no_return_to_a_waiting_operator_without_news_that_moves_it(news, far_adversary_only, make_robot):
    # The same rule in ETC and in BodyGuards' return to a waiting operator.
    robot = make_robot()
    view, _, arrival = _returning_robot(robot, news=news, far_adversary_only=far_adversary_only)
    assert robot.plan(arrival + 1.0, view).mode != "return"


@pytest.mark.parametrize("period", [30.0, 60.0])
def test_ttc_returns_once_its_period_since_the_last_contact_has_passed(period):
    robot = TimeTriggeredRobot(period)
    view, target, _ = _returning_robot(robot)
    assert robot.plan(CONTACT + period - 1.0, view).mode != "return"
    plan = robot.plan(CONTACT + period, view)
    assert plan.mode == "return" and plan.target == pytest.approx(target)


def test_ttc_without_news_keeps_exploring_and_checks_its_period():
    robot = TimeTriggeredRobot(30.0)
    view, _, _ = _returning_robot(robot, news=False)
    assert robot.plan(CONTACT + 45.0, view).mode != "return"
    with pytest.raises(ValueError, match="period"):
        TimeTriggeredRobot(0.0)


# ---- nprz --------------------------------------------------------------------------------
# A known corridor to a known goal, passing an opening into unknown space: its potential risk
# zone covers the whole corridor width.
SIDE_OPENING = ascii_grid([
    "###############",
    "#.............#",
    "#.............#",
    "#.............#",
    "#######???#####",
    "???????????????",
])
ZONES = OperatorParams(risk_range=2.0, sample_step=0.2, min_cluster_size=1)
NO_ZONES = OperatorParams(risk_range=2.0, sample_step=0.2, min_cluster_size=1, potential_zones=False)


def test_nprz_operator_walks_through_the_potential_risk_zone_that_bodyguards_avoids():
    start, goal = (1.5, 2.5), (13.5, 2.5)
    zones = safe_operator_map(SIDE_OPENING, [], ZONES).zones
    careful = plan_operator(start, SIDE_OPENING, [], goal, ZONES)
    reckless = plan_operator(start, SIDE_OPENING, [], goal, NO_ZONES)
    assert not careful.to_goal
    assert all(not zones[SIDE_OPENING.cell_of(p)[::-1]] for p in careful.path)
    assert reckless.to_goal and reckless.target == goal
    assert any(zones[SIDE_OPENING.cell_of(p)[::-1]] for p in _densify(start, reckless.path))


def test_nprz_operator_still_avoids_known_risk_regions():
    adversary = core.Adversary((8.5, 4.5), 2.0)  # in the opening, seeing the corridor
    safe = safe_operator_map(SIDE_OPENING, [adversary], NO_ZONES)
    assert not safe.zones.any() and safe.risk.any()
    plan = plan_operator((1.5, 2.5), SIDE_OPENING, [adversary], (13.5, 2.5), NO_ZONES)
    assert all(not safe.risk[SIDE_OPENING.cell_of(p)[::-1]] for p in _densify((1.5, 2.5), plan.path))


def _densify(start, path, step: float = 0.1):
    """Points every ``step`` [m] along ``start`` -> path."""
    out = []
    for a, b in zip([start, *path[:-1]], path):
        n = max(1, int(math.dist(a, b) / step))
        out += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n + 1)]
    return out


# ---- whole missions ----------------------------------------------------------------------
def test_every_baseline_is_a_method_next_to_the_existing_ones():
    assert {"bodyguards", "bodyguards-ring", "reference", *BASELINE_NAMES} <= set(METHODS)
    for name in BASELINE_NAMES:
        assert METHODS[name]().name == name


@pytest.mark.parametrize("method, world", [
    ("tare", "tiny_rooms"), ("poi", "tiny_corridor"), ("fsmp", "tiny_rooms"),
    ("etc", "tiny_corridor"), ("ttc", "tiny_rooms"),
])
def test_baseline_escorts_the_operator_to_the_goal(tmp_path, method, world):
    assert cli.main(["run", str(WORLDS / f"{world}.yaml"), "--method", method, "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["method"] == method
    assert summary["status"] == "reached" and summary["success"]
    assert summary["safety_violations"] == 0
    assert summary["return_events"] >= 1


def test_nprz_operator_enters_a_risk_region_and_the_run_is_a_failure(tmp_path):
    # bench safety's mission 123 (1 robot): an operator that ignores potential zones walks
    # into an adversary's sight before a robot has seen it (2.3 m from it at the closest).
    cli.main(["run", "generated:123", "--seed", "123", "--method", "nprz", "--time-limit", "400",
              "--out", str(tmp_path)])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["risk_entries"] >= 1 and summary["safety_violations"] >= 1
    assert not summary["success"]
    assert "success (reached safely)     no" in format_summary(summary)


class _StraightToGoal:
    """Walks the operator straight at the goal, whatever it knows; robots stay put."""

    name = "straight"

    def plan_robot(self, t, robot):
        return Plan()

    def plan_operator(self, t, operator):
        return Plan((operator.params.goal,), "move", operator.params.goal)


def test_a_run_that_reaches_the_goal_through_a_risk_region_is_no_success():
    from bodyguards.sim.config import SimConfig
    from bodyguards.sim.engine import Simulation
    from bodyguards.sim.metrics import summary

    room = ascii_grid(["#" * 20] + ["#" + "." * 18 + "#"] * 10 + ["#" * 20], resolution=0.5)
    adversary = core.Adversary((5.0, 1.5), 1.5)  # next to the straight line, far from the top of the room
    sim = Simulation(room, (1.0, 1.0), [(1.0, 1.0)], [adversary], _params((9.0, 1.0)), _StraightToGoal(),
                     SimConfig(time_limit=100))
    assert sim.run() == "reached"
    result = summary(sim, 0.0)
    assert result["risk_entries"] == 1
    assert result["status"] == "reached" and result["success"] is False
