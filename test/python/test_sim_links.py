"""The embedded simulator's link models (bodyguards.sim.links): ideal exchanges and one-way packets.

The ideal link's results are pinned by ``test_same_results.py``; here: the packets link escorts
as the ROS graph does, takes its faults, delays what it carries, and matches the graph's loop.
"""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from bodyguards import cli
from bodyguards.sim.config import LINK_MODELS, SimConfig
from bodyguards.sim.faults import FaultSpec
from bodyguards.sim.links import IdealLink, PacketLink
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.bodyguards import BodyGuardsStrategy
from bodyguards.world.mission import load_mission
from test_ros_agent import _graph_run

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def _sim(link: str, seed: int = 0, robots: int = 2, mission: str = "tiny_rooms", **config):
    return build_simulation(load_mission(WORLDS / f"{mission}.yaml"), BodyGuardsStrategy(), seed=seed, robots=robots,
                            config=SimConfig(time_limit=900.0, link=link, **config))


def test_the_link_model_is_the_configs():
    assert isinstance(_sim("ideal").link, IdealLink)
    assert isinstance(_sim("packets").link, PacketLink)
    assert LINK_MODELS == ("ideal", "packets")


def test_a_link_model_or_latency_out_of_its_domain_is_refused():
    with pytest.raises(ValueError, match="link: expected one of ideal, packets, got 'radio'"):
        SimConfig(link="radio")
    with pytest.raises(ValueError, match="latency"):
        SimConfig(link="packets", latency=-1.0)
    with pytest.raises(SystemExit):
        cli.main(["run", str(WORLDS / "tiny_rooms.yaml"), "--link", "radio"])


@pytest.mark.parametrize("robots, seed", [(1, 0), (2, 0), (3, 1)])
def test_packets_escort_the_operator_to_the_goal_safely(robots, seed):
    sim = _sim("packets", seed, robots)
    assert sim.run() == "reached"
    assert sim.safety.report.violations == 0
    assert sim.operator.view.knowledge.known_area() > 0
    kinds = {e.kind for e in sim.events}
    assert "return" in kinds and (robots == 1 or "meeting" in kinds)


def test_lost_packets_are_counted_and_the_mission_still_ends_well():
    sim = build_simulation(load_mission(WORLDS / "tiny_rooms.yaml"), BodyGuardsStrategy(), seed=0, robots=2,
                           config=SimConfig(time_limit=900.0, link="packets"), faults=FaultSpec(packet_loss=0.3))
    assert sim.run() == "reached"
    assert sim.faults.lost_exchanges > 0 and sim.safety.report.violations == 0


def test_a_packet_arrives_latency_after_it_was_sent():
    sim = _sim("packets", latency=3.0)
    learnt = []
    sim.listeners.append(lambda s: learnt.append((s.t, s.operator.view.knowledge.known_area())))
    while sim.status is None and sim.t < 10.0:
        sim.step()
    first = next(t for t, area in learnt if area > 0)
    # The robots' first packets go at t = 0 (every agent starts in contact); the operator
    # merges them at the first step at or after 3 s (listeners see the time after the step).
    assert first == pytest.approx(3.0 + sim.config.dt)


def test_packets_give_the_graphs_reach_times_on_a_small_world():
    """Parity: the embedded simulator with the packets link against the graph's loop without ROS
    (robots driving move_base goal by goal on their own SLAM maps, packets through the relay's
    links in each agent's frame): mean reach time over six seeds within 15 %."""
    graph = [_graph_run("tiny_rooms", 2, seed)[0].reach_time for seed in range(6)]
    packets = []
    for seed in range(6):
        sim = _sim("packets", seed)
        assert sim.run() == "reached"
        packets.append(sim.reach_time)
    assert None not in graph
    ratio = statistics.mean(graph) / statistics.mean(packets)
    assert 0.85 <= ratio <= 1.15, (graph, packets)
