"""The simulated clock in step with the agents: sim_node advances time only as fast as they keep up.

At ``rate:=10`` one second of planning is ten seconds of mission time; on a loaded machine the
agent nodes fall behind the clock, plan on stale poses and answer late, and the same mission
takes hundreds of seconds longer than the embedded simulator says (and differs from run to
run). So each agent node reports every tick it has finished (``/<agent>/tick``, the ROS time
of that tick), and sim_node steps from ``t`` only while every agent that is still reporting has
finished a tick at ``t - lead`` or later. An agent silent for ``wait`` wall seconds (a node that
died, or one not started yet) is not waited for, so the clock never stops for good.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Tuple


@dataclass(frozen=True)
class LockstepConfig:
    """sim_node's lockstep (docs/ros.md: sim_node).

    Attributes:
        lockstep: step in lockstep with the agents (kinematic platform; stage_sim owns its clock).
        lockstep_lead: [s] of mission time the clock may run ahead of an agent's last finished tick.
            Below the agents' tick (0.5 s) and the step, so the clock steps on from ``t`` only
            once every agent has finished its tick at ``t``: every decision is applied in the
            step it was made for, as in the embedded simulator (at 1.0 s they could act two
            steps late, most of what ROS added to reach times at ``rate:=10``; docs/ros.md).
        lockstep_wait: [s] of wall time an agent may stay silent before the clock goes on without it.
        lockstep_start: [s] of wall time the mission's first step waits for every agent node to be
            up (connected on its tick topic). A node that starts a second late at ``rate:=10``
            misses ten seconds of mission: the team's first exchange, which for the operator can
            be all the news it gets until a robot runs out of frontiers (a cave launch stood 627 s).
    """

    lockstep: bool = True
    lockstep_lead: float = 0.25
    lockstep_wait: float = 2.0
    lockstep_start: float = 10.0

    def __post_init__(self) -> None:
        for name in ("lockstep_lead", "lockstep_wait", "lockstep_start"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0 [s], got {getattr(self, name)}")


def waiting_for(ticks: Dict[str, Tuple[float, float]], now: float, wall: float, config: LockstepConfig) -> List[str]:
    """The agents the clock must wait for before it steps on from ``now``.

    Args:
        ticks: per agent, (ROS time of its last finished tick [s], wall time it arrived [s]).
        now: the clock's ROS time [s].
        wall: the wall time now [s] (``time.monotonic()``).
        config: the lead and wait.
    """
    if not config.lockstep:
        return []
    return sorted(name for name, (stamp, heard) in ticks.items()
                  if stamp < now - config.lockstep_lead and wall - heard < config.lockstep_wait)


def wait_until_up(ticks: Dict[str, Any], config: LockstepConfig, clock: Callable[[], float] = time.monotonic,
                  sleep: Callable[[float], None] = time.sleep) -> List[str]:
    """Waits up to ``config.lockstep_start`` wall seconds until every agent node is up.

    Args:
        ticks: per agent, what hears its ticks (a ``rospy.Subscriber``): up once its
            ``get_num_connections()`` is positive.

    Returns:
        the agents still not up when it stopped waiting (none without lockstep).
    """
    if not config.lockstep:
        return []
    deadline = clock() + config.lockstep_start
    missing = [n for n, sub in ticks.items() if sub.get_num_connections() == 0]
    while missing and clock() < deadline:
        sleep(0.01)
        missing = [n for n in missing if ticks[n].get_num_connections() == 0]
    return missing


class AgentTicks:
    """The agents' finished ticks as sim_node hears them (thread-safe)."""

    def __init__(self, config: LockstepConfig):
        self.config = config
        self._ticks: Dict[str, Tuple[float, float]] = {}
        self._lock = threading.Lock()

    def heard(self, name: str, stamp: float, wall: float) -> None:
        """Agent ``name`` finished its tick of ROS time ``stamp`` [s]; heard at wall time ``wall`` [s]."""
        with self._lock:
            previous = self._ticks.get(name, (-math.inf, 0.0))[0]
            self._ticks[name] = (max(previous, stamp), wall)

    def waiting(self, now: float, wall: float) -> List[str]:
        """The agents the clock must wait for at ROS time ``now`` (:func:`waiting_for`)."""
        with self._lock:
            return waiting_for(self._ticks, now, wall, self.config)
