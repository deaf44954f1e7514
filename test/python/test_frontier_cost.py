"""eq:next-frontier: the robot's frontier cost trades its own travel against the operator's."""

from __future__ import annotations

import math

import pytest

from bodyguards import core
from bodyguards.strategy.frontier_cost import FrontierWeights, next_frontier_costs
from bodyguards.strategy.operator import OperatorParams
from conftest import ascii_grid

# Small zones, every frontier cell a cluster, unknown space as free as known (the paper's g).
ZONES = OperatorParams(risk_range=2.0, sample_step=1.0, min_cluster_size=1, unknown_cost=1.0)

# A corridor with unexplored ends: west (near the robot) and east (towards the goal).
GRID_ROWS = [
    "######################",
    "??..................??",
    "??..................??",
    "??..................??",
    "######################",
]


def corridor() -> core.GridMap:
    return ascii_grid(GRID_ROWS)


ROBOT = (3.5, 2.5)
OPERATOR = (8.5, 2.5)
GOAL = (21.5, 2.5)


def test_costs_combine_robot_distance_and_via_distance():
    costs = next_frontier_costs(corridor(), ROBOT, OPERATOR, GOAL, weights=FrontierWeights(1.0, 1.0),
                                operator=ZONES)
    assert len(costs) >= 2
    for c in costs:
        assert c.cost == pytest.approx(c.robot_distance + c.via_distance)
    assert costs == sorted(costs, key=lambda c: c.cost)


def test_operator_progress_dominates_when_w2_is_large():
    best = next_frontier_costs(corridor(), ROBOT, OPERATOR, GOAL, weights=FrontierWeights(0.01, 1.0),
                               operator=ZONES)[0]
    assert best.frontier.centroid[0] > 15  # the east end, towards the goal


def test_robot_travel_dominates_when_w1_is_large():
    best = next_frontier_costs(corridor(), ROBOT, OPERATOR, GOAL, weights=FrontierWeights(1.0, 0.01),
                               operator=ZONES)[0]
    assert best.frontier.centroid[0] < 8  # the near, west end


def test_frontier_behind_a_known_risk_region_is_unreachable_for_the_operator():
    adversary = core.Adversary((12.5, 2.5), 3.0)
    costs = next_frontier_costs(corridor(), ROBOT, OPERATOR, GOAL, [adversary], operator=ZONES)
    east = [c for c in costs if c.frontier.centroid[0] > 15]
    assert east and all(math.isinf(c.via_distance) for c in east)


def test_weights_must_be_positive():
    with pytest.raises(ValueError, match="weights"):
        FrontierWeights(0.0, 1.0)


# Most of a frontier cluster lies in a strip the robot cannot enter: it touches the rest of the
# cluster only across a corner between two walls, which no path may cut (a strip seen through a gap).
STRIP_ROWS = [
    "############",
    "#?????????##",
    "#........###",
    "#########.?#",
    "#.........##",
    "############",
]


def test_a_cluster_whose_representative_is_out_of_reach_is_costed_at_its_reachable_cell():
    grid = ascii_grid(STRIP_ROWS)
    robot = (2.5, 4.5)
    (cluster,) = core.frontiers(grid)
    assert math.isinf(core.distances_to(grid, robot, [cluster.representative_cell])[0])  # the strip's
    (cost,) = next_frontier_costs(grid, robot, robot, (9.5, 4.5), operator=ZONES)
    path = core.astar(grid, robot, cost.frontier.representative)
    assert path.found and cost.robot_distance == pytest.approx(path.length)
    assert cost.frontier.representative_cell in {tuple(c) for c in cluster.cells}
    assert cost.frontier.representative_cell[1] >= 3  # not in the strip
    assert math.isfinite(cost.cost)
