"""Subscriptions that mend themselves: every subscription of a node holds a live connection to
every publisher the master lists for its topic, or rospy is asked to make one.

rospy can lose a subscription's connection for good, and nothing in it retries:

- a connection made while publisher and subscriber come up at the same moment can end
  ``done`` before it ever connected (``tcpros_pubsub.robust_connect_subscriber`` gives up when
  the master does not list the publisher *yet*, or on an error it deems fatal); the dead
  connection stays in the subscription's list, so rospy believes it connected and never asks
  again (ros_comm #533 describes the same loop from its other side);
- a ``requestTopic`` refused once (the publisher's XML-RPC server busy at start-up) is not
  retried;
- the master tells a subscriber about a publisher once (``publisherUpdate``); a connection
  that is lost after that is made again only if the master has news.

Seen in the graph: ``comm_relay`` never connected to ``/robot_0/packets_out``, so nothing robot 0
sent reached anyone; a node whose ``/tf`` or ``/clock`` subscription is dead never learns where
anybody is, or what time it is. :class:`Mender` checks every subscription of its node, the ones
libraries make (tf2's ``/tf``, ``/tf_static``, rospy's ``/clock``) as well as the node's own, on
the wall clock (a node without ``/clock`` has no ROS time), and hands rospy the master's list of
publishers again (``publisherUpdate`` on the node's own XML-RPC server: rospy's own code then
connects to each publisher it holds no live connection to).
"""

from __future__ import annotations

import threading
import xmlrpc.client
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import rospy
from rosgraph.masterapi import Error as MasterError
from rosgraph.masterapi import Master
from rospy.impl.registration import get_topic_manager

# Checks in a row a publisher must go without a live connection before rospy is asked again: a
# connection that is merely being made is not yet counted at one check.
MISSES_BEFORE_MENDING = 2
CHECK_PERIOD_S = 1.0  # wall seconds between checks


def publishers_by_topic(system_state: Tuple[Sequence[Any], ...]) -> Dict[str, List[str]]:
    """The publishers of each topic in the master's ``getSystemState`` answer."""
    return {topic: list(nodes) for topic, nodes in system_state[0]}


def unconnected(publisher_uris: Iterable[str], connections: Iterable[Tuple[str, bool]]) -> List[str]:
    """The publishers a subscription holds no live connection to.

    Args:
        publisher_uris: the XML-RPC URIs of the topic's publishers (other nodes only).
        connections: the subscription's connections as (publisher URI, done); a connection that
            is done is dead, one that is still connecting counts as live.
    """
    live = {uri for uri, done in connections if not done}
    return [uri for uri in publisher_uris if uri not in live]


class Mender:
    """Checks this node's subscriptions every ``period`` wall seconds, in a daemon thread.

    Args:
        period: [s] of wall time between checks.
        start: start the thread (tests call :meth:`check` themselves).
    """

    def __init__(self, period: float = CHECK_PERIOD_S, start: bool = True):
        if not period > 0:
            raise ValueError(f"period: must be > 0 [s], got {period}")
        self.period = period
        self.mended = 0  # how many times rospy was asked to connect again
        self._misses: Dict[Tuple[str, str], int] = {}
        self._uris: Dict[str, str] = {}  # node name -> XML-RPC URI
        self._master: Optional[Master] = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="subscription_mender", daemon=True)
        if start:
            self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self.period) and not rospy.is_shutdown():
            try:
                self.check()
            except Exception as err:  # never let the checks stop the node
                rospy.logwarn_throttle(30.0, "%s: subscription check failed: %s", rospy.get_name(), err)

    def _uri(self, node: str) -> Optional[str]:
        if node not in self._uris:
            try:
                self._uris[node] = self._master.lookupNode(node)
            except (MasterError, OSError):
                return None
        return self._uris[node]

    def check(self) -> int:
        """One check of every subscription; returns how many were handed to rospy again."""
        me = rospy.get_name()
        if self._master is None:
            self._master = Master(me)
        try:
            publishers = publishers_by_topic(self._master.getSystemState())
        except (MasterError, OSError) as err:  # the master unreachable for a moment: check again later
            rospy.logwarn_throttle(30.0, "%s: cannot ask the master for publishers (%s)", me, err)
            return 0
        manager = get_topic_manager()
        mended = 0
        for topic, _type in manager.get_subscriptions():
            subscription = manager.get_subscriber_impl(topic)
            if subscription is None:
                continue
            nodes = [node for node in publishers.get(topic, []) if node != me]
            uris = [uri for uri in (self._uri(node) for node in nodes) if uri]
            connections = list(subscription.connections)
            missing = set(unconnected(uris, [(c.endpoint_id, c.done) for c in connections]))
            for uri in uris:
                key = (topic, uri)
                self._misses[key] = self._misses.get(key, 0) + 1 if uri in missing else 0
            due = [uri for uri in missing if self._misses[(topic, uri)] >= MISSES_BEFORE_MENDING]
            if not due:
                continue
            for connection in connections:
                if connection.done and connection.endpoint_id in due:
                    subscription.remove_connection(connection)  # a dead connection rospy would count as made
            for uri in due:
                self._misses[(topic, uri)] = 0
            # The node's own publisherUpdate: rospy connects to every listed publisher it holds
            # no connection to (the master's notice, given again).
            xmlrpc.client.ServerProxy(rospy.get_node_uri()).publisherUpdate("/master", topic, uris)
            self._uris = {n: u for n, u in self._uris.items() if u not in due}  # a node may have restarted
            mended += 1
            self.mended += 1
            rospy.logwarn("%s: %s had no live connection to %s: connecting again (%d time(s) in this node)", me,
                          topic, ", ".join(sorted(due)), self.mended)
        return mended

    def stop(self) -> None:
        """Stops the checks."""
        self._stop.set()


_MENDER: Optional[Mender] = None


def mend_subscriptions() -> Mender:
    """Starts this node's :class:`Mender` (once per process; call after ``rospy.init_node``)."""
    global _MENDER
    if _MENDER is None:
        _MENDER = Mender()
    return _MENDER
