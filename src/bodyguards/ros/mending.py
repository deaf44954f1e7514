"""Subscriptions that mend themselves: one the master knows a publisher for, but that is not
connected to it, subscribes again.

rospy can miss a connection when a publisher and a subscriber come up at the same moment: the
subscription is registered, the master lists the publisher, and no TCPROS connection is ever
made (seen in the graph: ``comm_relay`` never connected to ``/robot_0/packets_out``, so nothing
robot 0 sent reached anyone, and the operator waited for good). Nothing in ROS retries, so a
node that must hear a topic checks the master now and then (:class:`Mender`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import rospy
from rosgraph.masterapi import Error as MasterError
from rosgraph.masterapi import Master

# Checks in a row a subscription must be short of its publishers before it subscribes again: a
# connection that is merely being made is not yet counted at one check.
MISSES_BEFORE_RESUBSCRIBING = 2


def short_of_publishers(publishers: Sequence[str], connected: int, me: str) -> bool:
    """True when a subscription of node ``me`` holds fewer than ``publishers`` connections.

    Args:
        publishers: the nodes the master lists as publishing the topic.
        connected: the subscription's connections (``Subscriber.get_num_connections()``).
        me: this node's name (its own publisher on the topic, if any, does not count).
    """
    return connected < len([node for node in publishers if node != me])


def publishers_by_topic(system_state: Tuple[Sequence[Any], ...]) -> Dict[str, List[str]]:
    """The publishers of each topic in the master's ``getSystemState`` answer."""
    return {topic: list(nodes) for topic, nodes in system_state[0]}


@dataclass
class _Watched:
    topic: str
    args: Tuple[Any, ...]
    kwargs: Dict[str, Any]
    subscriber: rospy.Subscriber
    misses: int = 0
    resubscribed: int = 0


class Mender:
    """Subscribes, then checks every ``period`` [s] that each subscription holds its publishers.

    Args:
        period: [s] between checks of the master (ROS time: the simulated clock in simulation).
    """

    def __init__(self, period: float = 2.0):
        if not period > 0:
            raise ValueError(f"period: must be > 0 [s], got {period}")
        self._watched: List[_Watched] = []
        self._master: Optional[Master] = None
        self._timer = rospy.Timer(rospy.Duration(period), self.check)

    def subscribe(self, topic: str, *args: Any, **kwargs: Any) -> rospy.Subscriber:
        """``rospy.Subscriber(topic, *args, **kwargs)``, watched."""
        subscriber = rospy.Subscriber(topic, *args, **kwargs)
        self._watched.append(_Watched(topic, args, kwargs, subscriber))
        return subscriber

    def check(self, _event: Any = None) -> int:
        """One check; returns how many subscriptions subscribed again."""
        if self._master is None:
            self._master = Master(rospy.get_name())
        try:
            publishers = publishers_by_topic(self._master.getSystemState())
        except (MasterError, OSError) as err:  # the master unreachable for a moment: check again later
            rospy.logwarn_throttle(30.0, "%s: cannot ask the master for publishers (%s)", rospy.get_name(), err)
            return 0
        me = rospy.get_name()
        mended = 0
        for watched in self._watched:
            name = watched.subscriber.resolved_name
            connected = watched.subscriber.get_num_connections()
            if not short_of_publishers(publishers.get(name, []), connected, me):
                watched.misses = 0
                continue
            watched.misses += 1
            if watched.misses < MISSES_BEFORE_RESUBSCRIBING:
                continue
            watched.subscriber.unregister()
            watched.subscriber = rospy.Subscriber(watched.topic, *watched.args, **watched.kwargs)
            watched.misses = 0
            watched.resubscribed += 1
            mended += 1
            rospy.logwarn("%s: %s had %d connection(s) for publishers %s: subscribed again (%d time(s))", me, name,
                          connected, ", ".join(publishers.get(name, [])), watched.resubscribed)
        return mended

    def shutdown(self) -> None:
        """Stops the checks."""
        self._timer.shutdown()

