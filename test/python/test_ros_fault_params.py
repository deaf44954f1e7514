"""The graph nodes' fault parameters: sim_node's ``~fail``/``~pose_noise``/``~range_noise`` and
comm_relay's ``~packet_loss``, as they combine with the mission's ``faults:``.

Needs the ROS Python packages (the node parameters are read with rospy).
"""

from __future__ import annotations

import pytest

from bodyguards.ros import comm_relay, params
from bodyguards.ros.sim_node_params import SimNodeParams
from bodyguards.world.faults import FaultSpec, RobotFailure

MISSION = FaultSpec(failures=(RobotFailure(0, 50.0),), packet_loss=0.1, pose_noise=0.2)


def node(fail: str = "", pose_noise: float = -1.0, range_noise: float = -1.0) -> SimNodeParams:
    return SimNodeParams(mission="tiny_rooms", worlds_dir="", platform="kinematic", robots=0, seed=0,
                         method="bodyguards", rate=1.0, dt=0.5, time_limit=0.0, map_period=1.0, comm_range=0.0,
                         out="", exit_on_done=True, world_frame="world", startup_timeout=1.0, fail=fail,
                         pose_noise=pose_noise, range_noise=range_noise)


def test_empty_or_negative_parameters_keep_the_missions_faults():
    assert node().faults(MISSION) == MISSION


def test_parameters_replace_the_missions_faults():
    spec = node(fail="1@100 2@250", pose_noise=0.0, range_noise=0.3).faults(MISSION)
    assert spec.failures == (RobotFailure(1, 100.0), RobotFailure(2, 250.0))
    assert (spec.pose_noise, spec.range_noise, spec.packet_loss) == (0.0, 0.3, 0.1)


def test_bad_fault_parameters_are_named():
    with pytest.raises(params.ParamError, match=r"~fail: .*'2-250'"):
        node(fail="1@100 2-250").faults(MISSION)
    with pytest.raises(params.ParamError, match="pose_noise"):
        node(pose_noise=float("inf")).faults(MISSION)


def test_the_relays_packet_loss_is_a_probability_or_the_missions():
    assert comm_relay.packet_loss_param(0.25) == 0.25
    assert comm_relay.packet_loss_param(-1.0) == -1.0
    with pytest.raises(params.ParamError, match="~packet_loss"):
        comm_relay.packet_loss_param(1.5)
