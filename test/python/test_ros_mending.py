"""Subscriptions that mend themselves (bodyguards.ros.mending): when a subscription is short of the
publishers the master lists."""

from bodyguards.ros.mending import publishers_by_topic, short_of_publishers


def test_a_subscription_with_fewer_connections_than_listed_publishers_is_short():
    assert short_of_publishers(["/robot_0/robot_node"], 0, "/comm_relay")
    assert not short_of_publishers(["/robot_0/robot_node"], 1, "/comm_relay")
    assert short_of_publishers(["/a", "/b"], 1, "/me")


def test_no_publisher_or_only_this_node_itself_is_not_short():
    assert not short_of_publishers([], 0, "/comm_relay")
    assert not short_of_publishers(["/comm_relay"], 0, "/comm_relay")


def test_the_masters_system_state_gives_publishers_by_topic():
    state = ([["/robot_0/packets_out", ["/robot_0/robot_node"]], ["/clock", ["/sim_node"]]],
             [["/robot_0/packets_out", ["/comm_relay"]]], [])
    assert publishers_by_topic(state) == {"/robot_0/packets_out": ["/robot_0/robot_node"], "/clock": ["/sim_node"]}
