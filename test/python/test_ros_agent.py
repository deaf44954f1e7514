"""An agent's side of the graph (bodyguards.agent.runtime), and the whole graph in one process.

The last test wires sim world, agent runtimes and the relay's decision together the way the
ROS nodes do (each agent in its own frame, packets only while eq:com holds, robots driven
goal by goal), without ROS, and runs a mission to the goal.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.following import next_goal
from bodyguards.agent.frames import GridGeometry
from bodyguards.agent.packets import AdversaryIds, Packet, PacketError, packet_of, transform_packet
from bodyguards.agent.runtime import AgentRuntime, RuntimeConfig
from bodyguards.agent.strategy_api import MissionParams
from bodyguards.graph import briefing
from bodyguards.graph.links import SimulatedLinks
from bodyguards.graph.sim_world import SimWorld
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.bodyguards import BodyGuardsStrategy
from bodyguards.world.mission import load_mission
from conftest import ascii_grid

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
ROWS = ["..........", "..........", "....##....", "..........", ".........."]
PARAMS = MissionParams(goal=(9.5, 4.5), detection_range=3.0)


def robot(frame: str = "robot_0/map") -> AgentRuntime:
    runtime = AgentRuntime("robot_0", PARAMS, BodyGuardsStrategy(), frame=frame)
    runtime.set_pose((0.5, 0.5))
    truth = ascii_grid(ROWS)
    half = truth.data.copy()
    half[:, 6:] = core.UNKNOWN
    runtime.own_map(truth.with_data(half), 1.0)
    return runtime


def test_a_robot_clears_only_what_its_own_map_lets_it_see():
    runtime = robot()
    knowledge = runtime.view.knowledge
    assert knowledge.cleared[0, 0] and knowledge.cleared[0, 3]
    assert not knowledge.cleared[0, 4]  # beyond detection range (3 m)
    assert not knowledge.cleared[:, 6:].any()  # unknown is never cleared


def test_a_robot_plans_on_its_map_and_trims_the_plan_as_it_moves():
    runtime = robot()
    plan = runtime.plan(2.0)
    assert plan is not None and plan.mode == "explore" and plan.waypoints
    assert runtime.plan(2.5) is None  # not due, and it has waypoints
    runtime.set_pose(plan.waypoints[1])
    assert len(runtime.view.plan.waypoints) < len(plan.waypoints)


def test_a_malformed_or_misaddressed_packet_changes_nothing():
    runtime = robot()
    before = (runtime.view.knowledge.version, runtime.view.knowledge.grid.data.copy())
    peer = robot("robot_1/map").view
    peer.name, peer.index = "robot_1", 1
    peer.knowledge.learn_adversary(0, core.Adversary((7.5, 3.5), 3.0), t=2.0)
    good = packet_of(peer, 3.0, 1, "robot_0/map", AdversaryIds())
    for bad, message in [
        (Packet(**{**good.__dict__, "frame": "robot_1/map"}), "frame"),
        (Packet(**{**good.__dict__, "receiver": "robot_2"}), "receiver"),
        (Packet(**{**good.__dict__, "sender": "robot_0"}), "sender"),
        (Packet(**{**good.__dict__, "position": (math.nan, 0.0)}), "position"),
    ]:
        with pytest.raises(PacketError, match=message):
            runtime.receive(bad, 3.0)
    assert runtime.view.knowledge.version == before[0]
    np.testing.assert_array_equal(runtime.view.knowledge.grid.data, before[1])
    assert runtime.receive(good, 3.0) > 0  # and still takes a good one
    assert runtime.view.knowledge.adversary_list() == (core.Adversary((7.5, 3.5), 3.0),)


def test_the_operator_knows_only_what_packets_bring_and_replans_on_news():
    operator = AgentRuntime("operator", PARAMS, BodyGuardsStrategy(), frame="robot_0/map")
    operator.set_pose((0.5, 0.5))
    assert operator.view is None and operator.plan(1.0) is None
    first = operator.outgoing(1.0)
    assert first.grid is None and first.operator_news.position == (0.5, 0.5)
    runtime = robot()
    packet = runtime.outgoing(1.5)
    assert operator.receive(packet, 1.5) > 0
    assert operator.view.knowledge.known_area() == pytest.approx(runtime.view.knowledge.known_area())
    assert operator.plan(1.5) is not None
    assert operator.outgoing(1.6) is not None  # a new contact is answered at once


def test_the_operator_acks_what_it_received_and_the_robot_knows_what_the_operator_holds():
    operator = AgentRuntime("operator", PARAMS, BodyGuardsStrategy(), frame="robot_0/map")
    operator.set_pose((0.5, 0.5))
    runtime = robot()
    first = runtime.outgoing(1.5)
    operator.receive(first, 1.5)
    reply = operator.outgoing(1.6)
    assert reply.acks == {"robot_0": first.seq}
    runtime.receive(reply, 1.6)
    view = runtime.view
    assert view.shared_version == view.knowledge.version  # nothing learnt since: it holds all
    np.testing.assert_array_equal(view.shared_view.data, view.knowledge.risk_view().data)
    # The robot maps more; the operator's next packet still acks the old one: it lacks the news.
    runtime.set_pose((5.5, 0.5))
    runtime.own_map(ascii_grid(ROWS), 2.0)
    later = operator.outgoing(4.0)
    runtime.receive(later, 4.0)
    assert view.shared_version == -1 and view.knowledge.version != -1
    held = view.shared_view.data >= 0
    assert held.sum() < (view.knowledge.risk_view().data >= 0).sum()
    assert not held[:, 7:].any()  # the right side came after the acked packet


def test_knowledge_grows_to_hold_a_larger_map():
    runtime = robot()
    geometry = GridGeometry.of(runtime.view.knowledge.grid)
    bigger = core.GridMap(np.zeros((5, 14), np.int8), 1.0, (-2.0, 0.0))
    runtime.own_map(bigger, 2.0)
    grown = GridGeometry.of(runtime.view.knowledge.grid)
    assert grown.width == 14 and grown.origin == pytest.approx((-2.0, 0.0))
    assert geometry.width == 10
    x, y = runtime.view.knowledge.grid.cell_of((0.5, 0.5))
    assert runtime.view.knowledge.cleared[y, x]  # old knowledge kept in place


def test_what_the_operator_holds_follows_a_growing_map():
    # Found by the Stage rostest: a SLAM map grew after an exchange, and the robot's record of
    # what the operator holds kept the old shape, so every return optimisation failed on it.
    operator = AgentRuntime("operator", PARAMS, BodyGuardsStrategy(), frame="robot_0/map")  # one frame
    operator.set_pose((0.5, 0.5))
    runtime = robot()
    first = runtime.outgoing(1.5)
    operator.receive(first, 1.5)
    runtime.receive(operator.outgoing(1.6), 1.6)
    held = runtime.view.shared_view
    assert held is not None and held.shape == runtime.view.knowledge.grid.shape
    runtime.own_map(core.GridMap(np.zeros((5, 14), np.int8), 1.0, (-2.0, 0.0)), 2.0)
    grid = runtime.view.knowledge.grid
    assert runtime.view.shared_view.shape == grid.shape and runtime.view.shared_view.origin == grid.origin
    x, y = grid.cell_of((0.5, 0.5))
    assert runtime.view.shared_view.data[y, x] == held.data[held.cell_of((0.5, 0.5))[::-1]]  # kept in place
    assert runtime.plan(2.5) is not None  # the return optimisation runs on the grown map


def test_a_map_that_has_not_reached_the_goal_yet_still_holds_it():
    runtime = AgentRuntime("robot_0", PARAMS, BodyGuardsStrategy(), frame="robot_0/map")
    runtime.set_pose((0.5, 0.5))
    slam = core.GridMap(np.zeros((3, 4), np.int8), 1.0, (0.0, 0.0))  # a SLAM map just around the start
    runtime.own_map(slam, 1.0)
    grid = runtime.view.knowledge.grid
    assert grid.contains(PARAMS.goal)
    assert grid.origin == pytest.approx((0.0, 0.0)) and grid.resolution == 1.0  # on the map's own cells
    x, y = grid.cell_of(PARAMS.goal)
    assert grid.data[y, x] == core.UNKNOWN
    plan = runtime.plan(2.0)  # the strategy measures from the goal: it needs it on the map
    assert plan is not None and plan.waypoints


def test_a_waypoint_the_base_reports_reached_is_done_however_close_it_got():
    runtime = robot()
    plan = runtime.plan(2.0)
    goal = next_goal(runtime.position, plan.waypoints, None, 0.15, 1.0)
    k = plan.waypoints.index(goal)
    runtime.navigation_reached(goal)  # e.g. 0.3 m short of a waypoint next to a wall
    assert runtime.view.plan.waypoints == plan.waypoints[k + 1:]
    runtime.navigation_reached((-5.0, -5.0))  # not a waypoint (the plan changed since): nothing
    assert runtime.view.plan.waypoints == plan.waypoints[k + 1:]


def test_runtime_config_checks_its_values():
    with pytest.raises(ValueError, match="packet_period"):
        RuntimeConfig(packet_period=0.0)


def _local(world: SimWorld, name: str, point: core.Point) -> core.Point:
    return world.frame(name).inverse().apply(point)


# tiny_rooms seed 7: the operator's path turns round a wall's end at a waypoint; the world once
# took that for a bump and stopped the operator for good.
def _graph_run(mission: str, robots: int, seed: int):
    """The ROS graph's loop without ROS: SimWorld, one AgentRuntime per node, the relay's links.

    Returns the simulation, and the packets delivered and dropped."""
    sim = build_simulation(load_mission(WORLDS / f"{mission}.yaml"), BodyGuardsStrategy(), seed=seed, robots=robots,
                           config=SimConfig(dt=0.5, time_limit=900.0))
    world = SimWorld(sim)
    names = [r.view.name for r in sim.robots] + ["operator"]
    frames = {n: world.frame(n) for n in names}
    agents = {n: AgentRuntime(n, briefing.in_frame(sim.params, frames[n].inverse().apply(sim.params.goal)),
                              BodyGuardsStrategy(), frame=f"{n}/map") for n in names}
    links = SimulatedLinks(sim.truth, sim.params.comm_range)
    goals = {}
    delivered = dropped = 0
    assert world.start() is None
    while sim.status is None:
        for index, nav in world.step():
            goals.pop(index, None)
            if nav.status == "aborted":
                agents[f"robot_{index}"].navigation_failed()
        t = sim.t + 1.0
        for index, r in enumerate(sim.robots):
            me = agents[r.view.name]
            me.own_map(world.own_map(r.view.name), t)
            me.detections({f"adv_{k}": core.Adversary(_local(world, r.view.name, a.position), a.risk_range)
                           for k, a in world.detected(index).items()}, t)
            me.set_pose(_local(world, r.view.name, r.view.position))
        agents["operator"].set_pose(_local(world, "operator", sim.operator.view.position))
        for sender in names:
            packet = agents[sender].outgoing(t)
            if packet is None:
                continue
            for receiver in names:
                if receiver == sender:
                    continue
                link = links.link(sender, receiver, world.agent(sender).view.position,
                                  world.agent(receiver).view.position)
                if not link.connected:
                    dropped += 1
                    continue
                delivered += 1
                moved = transform_packet(packet, frames[receiver].inverse().compose(frames[sender]),
                                         f"{receiver}/map", None)
                agents[receiver].receive(moved, t)
        for index, r in enumerate(sim.robots):
            me = agents[r.view.name]
            me.plan(t)
            goal = next_goal(me.position, me.view.plan.waypoints, goals.get(index), 0.15, 1.0)
            if goal is None:
                if goals.pop(index, None) is not None:
                    world.cancel(index)
            elif goals.get(index) != goal:
                goals[index] = goal
                world.set_goal(index, frames[r.view.name].apply(goal))
        operator = agents["operator"]
        if operator.plan(t) is not None:
            world.set_operator_path([frames["operator"].apply(p) for p in operator.view.plan.waypoints])
        if operator.view is not None:
            world.set_operator_map(operator.view.knowledge.grid, frames["operator"])
    return sim, delivered, dropped


@pytest.mark.parametrize("mission, robots, seed", [("tiny_corridor", 1, 0), ("tiny_rooms", 2, 0), ("tiny_rooms", 2, 7)])
def test_the_graph_without_ros_escorts_the_operator_to_the_goal(mission, robots, seed):
    sim, delivered, dropped = _graph_run(mission, robots, seed)
    assert sim.status == "reached"
    assert sim.safety.report.violations == 0
    assert delivered > 0 and (robots == 1 or dropped > 0)
    assert sim.find_time is not None and sim.find_time <= sim.reach_time
