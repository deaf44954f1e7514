"""The kinematic platform's ``move_base`` actions: each robot's goals, served by moving it in the world.

actionlib calls the goal and preempt callbacks in its own threads; they only queue a request
(never taking the simulation's lock while actionlib holds its own). The simulation loop applies
the queue under its lock and answers the goals that ended after releasing it.
"""

from __future__ import annotations

from collections import deque
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import actionlib
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult

from bodyguards import core
from bodyguards.graph.sim_world import Navigation, SimWorld
from bodyguards.ros import convert
from bodyguards.ros.shutdown import start_move_base_server

ToWorld = Callable[[str, core.Point], Optional[core.Point]]
Ended = Tuple[int, int, Navigation]  # robot index, goal sequence number, how it ended


class MoveBaseServers:
    """One ``/<robot>/move_base`` action server per robot."""

    def __init__(self, names: Sequence[str], to_world: ToWorld, hosted: Optional[Sequence[str]] = None):
        """Starts the servers.

        Args:
            names: the robots' names, in index order.
            to_world: a point of a frame in the world frame (None: unknown frame).
            hosted: the robots served here (default all): a test bed's platform serves its own.
        """
        self.names = list(names)
        self.to_world = to_world
        self.requests: deque = deque()
        self.goal_seq = [0] * len(self.names)
        self.nav_seq: Dict[int, int] = {}
        self.servers: Dict[int, actionlib.SimpleActionServer] = {}
        for i, name in enumerate(self.names):
            if hosted is not None and name not in hosted:
                continue
            server = actionlib.SimpleActionServer(f"/{name}/move_base", MoveBaseAction, auto_start=False)
            server.register_goal_callback(lambda i=i: self.on_goal(i))
            server.register_preempt_callback(lambda i=i: self.on_preempt(i))
            start_move_base_server(server)
            self.servers[i] = server

    # ---- actionlib's threads --------------------------------------------------------------
    def on_goal(self, i: int) -> None:
        """A new move_base goal for robot ``i``."""
        goal = self.servers[i].accept_new_goal()
        self.goal_seq[i] += 1
        target = goal.target_pose
        self.requests.append(("goal", i, self.goal_seq[i], target.header.frame_id, convert.xy(target.pose.position)))

    def on_preempt(self, i: int) -> None:
        """A cancel request for robot ``i``'s goal."""
        self.requests.append(("cancel", i, self.goal_seq[i], "", (0.0, 0.0)))
        self.servers[i].set_preempted()

    # ---- the simulation loop, under its lock ----------------------------------------------
    def apply_requests(self, world: SimWorld) -> List[Ended]:
        """Gives the queued goals and cancels to ``world``; returns the goals that ended at once."""
        ended: List[Ended] = []
        while self.requests:
            kind, i, seq, frame, point = self.requests.popleft()
            if kind == "cancel":
                if self.nav_seq.get(i) == seq:
                    world.cancel(i)
                    self.nav_seq.pop(i, None)
                continue
            goal = self.to_world(frame or f"{self.names[i]}/map", point)
            if goal is None:
                ended.append((i, seq, Navigation(point, status="aborted", reason=f"unknown frame {frame!r}")))
                continue
            world.set_goal(i, goal)
            self.nav_seq[i] = seq
        return ended

    def ended(self, navigations: Sequence[Tuple[int, Navigation]]) -> List[Ended]:
        """The world's ended navigations with the goals they answer."""
        return [(i, self.nav_seq.pop(i, -1), nav) for i, nav in navigations]

    # ---- after the lock -------------------------------------------------------------------
    def answer(self, ended: Sequence[Ended]) -> None:
        """Tells each goal's client how it ended (only the goal that ended, not a newer one)."""
        for i, seq, nav in ended:
            server = self.servers[i]
            with server.lock:
                if seq != self.goal_seq[i] or not server.is_active():
                    continue
                if nav.status == "succeeded":
                    server.set_succeeded(MoveBaseResult())
                else:
                    server.set_aborted(MoveBaseResult(), nav.reason)

    def feedback(self, i: int, odom) -> None:
        """Robot ``i``'s pose (an ``Odometry``) as its active goal's feedback."""
        if i in self.servers and self.servers[i].is_active():
            feedback = MoveBaseFeedback()
            feedback.base_position.header = odom.header
            feedback.base_position.pose = odom.pose.pose
            self.servers[i].publish_feedback(feedback)
