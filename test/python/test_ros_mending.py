"""Subscriptions that mend themselves (bodyguards.ros.mending): which publishers a subscription
holds no live connection to. The whole mending, on a real master, is rostest ``mending.test``."""

from bodyguards.ros.mending import publishers_by_topic, unconnected

RELAY = "http://host:4001/"
SIM = "http://host:4002/"


def test_a_publisher_without_a_connection_is_unconnected():
    assert unconnected([RELAY], []) == [RELAY]
    assert unconnected([RELAY, SIM], [(SIM, False)]) == [RELAY]


def test_a_connection_that_is_done_counts_as_none():
    assert unconnected([RELAY], [(RELAY, True)]) == [RELAY]
    assert unconnected([RELAY], [(RELAY, True), (RELAY, False)]) == []


def test_a_live_or_still_connecting_connection_is_enough():
    assert unconnected([RELAY, SIM], [(RELAY, False), (SIM, False)]) == []
    assert unconnected([], [(RELAY, True)]) == []


def test_the_masters_system_state_gives_publishers_by_topic():
    state = ([["/robot_0/packets_out", ["/robot_0/robot_node"]], ["/clock", ["/sim_node"]]],
             [["/robot_0/packets_out", ["/comm_relay"]]], [])
    assert publishers_by_topic(state) == {"/robot_0/packets_out": ["/robot_0/robot_node"], "/clock": ["/sim_node"]}
