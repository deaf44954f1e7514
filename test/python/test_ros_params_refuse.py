"""A value with one source: a node given it a second time refuses to start, naming both.

Needs the ROS Python packages (rospy); the parameter server is replaced by a dict.
"""

import pytest

rospy = pytest.importorskip("rospy")

from bodyguards.ros import comm_relay, params  # noqa: E402


@pytest.fixture
def server(monkeypatch):
    values = {}
    monkeypatch.setattr(rospy, "has_param", lambda name: name in values)
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: values.get(name, default))
    return values


def test_an_unset_parameter_passes(server):
    params.refuse("comm_range", "the mission briefing")


def test_a_second_source_is_refused_with_both_named(server):
    server["~comm_range"] = 6.0
    with pytest.raises(params.ParamError, match=r"~comm_range \(6.0\).*the mission briefing"):
        params.refuse("comm_range", "the mission briefing")


def test_the_relay_takes_the_range_from_the_briefing_only(server):
    server["~comm_range"] = 6.0
    with pytest.raises(params.ParamError, match=r"~comm_range.*sim_node's ~comm_range"):
        comm_relay.read_params()
    del server["~comm_range"]
    relay = comm_relay.read_params()
    assert not hasattr(relay, "comm_range")


def test_configs_are_read_with_their_own_defaults_and_the_nodes_bounds(server):
    from bodyguards.agent.runtime import RuntimeConfig

    assert params.read_config(RuntimeConfig, ("plan_period", "event_gap")) == RuntimeConfig()
    server["~plan_period"] = 0.001
    with pytest.raises(params.ParamError, match=r"~plan_period: must be >= 0.01"):
        params.read_config(RuntimeConfig, ("plan_period",), {"plan_period": 0.01})
    server["~plan_period"] = -1.0  # the dataclass's own check, named as the parameter
    with pytest.raises(params.ParamError, match=r"~plan_period: must be > 0"):
        params.read_config(RuntimeConfig, ("plan_period",))
