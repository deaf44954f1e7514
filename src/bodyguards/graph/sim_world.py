"""The embedded simulator driven from outside: what the ROS sim node wraps.

Ground truth, sensing (``Simulation``'s own), kinematics with the speed and turn-rate limits,
the safety monitor and the mission's end are the embedded simulator's. What differs is who
decides where agents go: each robot follows the A* path of its latest navigation goal (as
``move_base`` would: on the robot's own map, unknown counted as free, replanned when the map
shows the path blocked), and the operator walks the path it is given. Exchanges and planning
happen outside, in the robot and operator nodes and the comm relay.

Each agent's map frame is the world frame moved to the agent's start (as SLAM starts a map
at the robot), on the same cell lattice as the ground truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.graph.frames import GridGeometry, Pose2D, warp
from bodyguards.sim.engine import GOAL_TOLERANCE, Agent, Event, Simulation
from bodyguards.sim.strategy_api import Plan

GOAL_REACHED_M = 1e-3  # [m] the simulated base stops exactly on its goal


@dataclass
class Navigation:
    """A robot's navigation goal and the path the simulated ``move_base`` follows to it [m, world]."""

    goal: core.Point
    path: Tuple[core.Point, ...] = ()
    map_version: int = -1
    status: str = "active"  # "active", "succeeded", "aborted"
    reason: str = ""


class SimWorld:
    """A :class:`Simulation` stepped without its strategy: motion comes from goals and paths.

    Args:
        sim: the simulation (``build_simulation`` of a mission, seeded); its strategy is
            never called here.
    """

    def __init__(self, sim: Simulation):
        self.sim = sim
        self.starts = {a.view.name: a.view.position for a in [*sim.robots, sim.operator]}
        self.navigation: Dict[int, Navigation] = {}
        self.operator_map_seen = False
        self._started = False

    # ---- frames ------------------------------------------------------------------------
    def agents(self) -> List[Agent]:
        """The robots, then the operator."""
        return [*self.sim.robots, self.sim.operator]

    def agent(self, name: str) -> Agent:
        """The agent called ``name``."""
        for a in self.agents():
            if a.view.name == name:
                return a
        raise KeyError(name)

    def frame(self, name: str) -> Pose2D:
        """The agent's map frame in the world frame: the world moved to where it started."""
        x, y = self.starts[name]
        return Pose2D(x, y, 0.0)

    def local_geometry(self, name: str) -> GridGeometry:
        """The ground truth's cells in the agent's frame."""
        truth = self.sim.truth
        origin = self.frame(name).inverse().apply(truth.origin)
        return GridGeometry(truth.resolution, origin, truth.width, truth.height)

    def own_map(self, name: str) -> core.GridMap:
        """A robot's map from its own sensing only (what SLAM would give it), in its frame."""
        grid = self.agent(name).view.knowledge.grid
        geometry = self.local_geometry(name)
        return core.GridMap(grid.data.copy(), geometry.resolution, geometry.origin, grid.occupied_threshold)

    # ---- inputs ------------------------------------------------------------------------
    def set_goal(self, index: int, goal: core.Point) -> Navigation:
        """A new navigation goal [m, world] for robot ``index``; replaces any other."""
        nav = Navigation(goal)
        self.navigation[index] = nav
        self._route(index, nav)
        return nav

    def cancel(self, index: int) -> None:
        """Stops robot ``index``."""
        self.navigation.pop(index, None)
        robot = self.sim.robots[index]
        robot.view.plan = Plan((), "idle")

    def set_operator_path(self, waypoints: Sequence[core.Point]) -> None:
        """The operator walks these waypoints [m, world] from where it stands."""
        operator = self.sim.operator
        operator.view.plan = Plan(tuple(waypoints), "move" if waypoints else "wait")

    def set_operator_map(self, grid: core.GridMap, world_from_map: Pose2D) -> None:
        """The operator's own map (for the safety monitor and the summary)."""
        knowledge = self.sim.operator.view.knowledge
        data = warp(grid.data, GridGeometry.of(grid), world_from_map, GridGeometry.of(knowledge.grid), core.UNKNOWN)
        np.copyto(knowledge.grid.data, data)
        self.operator_map_seen = True

    def add_event(self, time: float, kind: str, agents: Tuple[str, str], position: core.Point) -> None:
        """A communication event the relay reported."""
        self.sim.events.append(Event(time, kind, agents, position))

    # ---- motion ------------------------------------------------------------------------
    def _route(self, index: int, nav: Navigation) -> None:
        """A* on the robot's own map, unknown as free (``move_base`` with ``allow_unknown``)."""
        robot = self.sim.robots[index]
        own = robot.view.knowledge.grid
        nav.map_version = robot.view.knowledge.version
        if not own.contains(nav.goal):
            nav.status, nav.reason = "aborted", "goal off the map"
            robot.view.plan = Plan((), "idle")
            return
        path = core.astar(own, robot.view.position, nav.goal, core.Traversal.UNKNOWN_FREE)
        if not path.found:
            nav.status, nav.reason = "aborted", "no path to the goal"
            robot.view.plan = Plan((), "idle")
            return
        # Ends exactly on the goal. A moving robot is rarely at its cell's centre: it goes on
        # from where it is when it can, instead of stepping back to the centre first.
        waypoints = (*path.waypoints[:-1], nav.goal)
        if len(waypoints) >= 2 and core.segment_passable(own, robot.view.position, waypoints[1],
                                                         core.Traversal.UNKNOWN_FREE):
            waypoints = waypoints[1:]
        nav.path = waypoints
        robot.view.plan = Plan(nav.path, "move", nav.goal)

    def _blocked(self, index: int, nav: Navigation) -> bool:
        robot = self.sim.robots[index]
        own = robot.view.knowledge.grid
        points = [robot.view.position, *robot.view.plan.waypoints]
        return any(not core.segment_passable(own, a, b, core.Traversal.UNKNOWN_FREE)
                   for a, b in zip(points, points[1:]))

    def _move(self, agent: Agent, dt: float) -> bool:
        """Moves ``agent`` one step; an agent never passes through a true obstacle (False then)."""
        before = agent.view.position
        heading, distance, plan = agent.heading, agent.distance, agent.view.plan
        self.sim._move(agent, dt)
        after = agent.view.position
        if after != before and not core.segment_passable(self.sim.truth, before, after, core.Traversal.KNOWN_FREE):
            agent.view.position, agent.heading, agent.distance, agent.view.plan = before, heading, distance, plan
            if agent.view.index >= 0:
                self._bump(agent)
            return False
        return True

    def _bump(self, robot: Agent) -> None:
        """A robot that runs into something learns the cells right around it (a bumper)."""
        truth = self.sim.truth
        x, y = truth.cell_of(robot.view.position)
        near = np.zeros(truth.shape, bool)
        near[max(0, y - 1):y + 2, max(0, x - 1):x + 2] = True
        robot.view.knowledge.observe(truth, near, self.sim.t)

    def step(self) -> List[Tuple[int, Navigation]]:
        """Advances the world by one step; returns the navigation goals that ended in it."""
        sim = self.sim
        dt = sim.config.dt
        if not self._started:
            self._started = True
            for agent in self.agents():
                agent.trajectory.append((0.0, *agent.view.position))
        for robot in sim.robots:
            sim._sense(robot)
        ended: List[Tuple[int, Navigation]] = []
        for index, nav in list(self.navigation.items()):
            robot = sim.robots[index]
            if nav.map_version != robot.view.knowledge.version:
                nav.map_version = robot.view.knowledge.version
                if self._blocked(index, nav):
                    self._route(index, nav)
            if nav.status == "active" and math.dist(robot.view.position, nav.goal) <= GOAL_REACHED_M:
                nav.status = "succeeded"
            if nav.status != "active":
                ended.append((index, self.navigation.pop(index)))
        for index, robot in enumerate(sim.robots):
            if not self._move(robot, dt) and index in self.navigation:
                self._route(index, self.navigation[index])  # hit a wall it had not seen: plan again
            robot.trajectory.append((sim.t + dt, *robot.view.position))
        operator = sim.operator
        if not self._move(operator, dt):
            operator.view.plan = Plan((), "wait")
        operator.trajectory.append((sim.t + dt, *operator.view.position))
        if self.operator_map_seen:  # until its first map, the operator has not been told anything
            sim.safety.check(operator.view.position, operator.view.knowledge.grid, dt)
        if sim.t >= sim._next_history:
            sim._record_history()
        sim.t += dt
        if math.dist(operator.view.position, sim.params.goal) <= GOAL_TOLERANCE:
            sim.reach_time = sim.t
            sim.status = "reached"
        elif sim.t >= sim.config.time_limit:
            sim.status = "timeout"
        return ended

    def start(self) -> Optional[str]:
        """Checks the mission can be done at all; returns "unreachable" if not."""
        if not self.sim.goal_safely_reachable():
            self.sim.status = "unreachable"
            return self.sim.status
        return None

    def detected(self, index: int) -> Dict[int, core.Adversary]:
        """The adversaries robot ``index`` has detected itself, by index [m, world]."""
        knowledge = self.sim.robots[index].view.knowledge
        return {k: knowledge.adversaries[k] for k in knowledge.detected}
