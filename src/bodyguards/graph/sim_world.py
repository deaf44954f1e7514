"""The embedded simulator driven from outside: what the ROS sim node wraps.

Ground truth, sensing (``Simulation``'s own), kinematics with the speed and turn-rate limits,
the safety monitor and the mission's end are the embedded simulator's. What differs is who
decides where agents go: each robot follows the A* path of its latest navigation goal (as
``move_base`` would: on the robot's own map, unknown counted as free, replanned when the map
shows the path blocked), and the operator walks the path it is given. Exchanges and planning
happen outside, in the robot and operator nodes and the comm relay.

Each agent's map frame is the world frame moved to the agent's start (as SLAM starts a map
at the robot), on the same cell lattice as the ground truth.

With ``robot_frames`` the robots are *tracked* instead (the Stage-style platform): another
simulator moves them, and what it reports is set from outside (:meth:`SimWorld.set_robot_pose`
with the true pose, :meth:`SimWorld.set_robot_map` with the robot's SLAM map for the coverage
metrics). Nothing here moves a robot, routes a goal or senses a map for it then; the world
still detects adversaries from the robots' true poses, walks the operator and runs the
safety monitor and the mission's end.

Faults are the engine's (:mod:`bodyguards.sim.faults`): a robot fails at its time (it stops,
senses nothing, its navigation goal ends aborted; the comm relay stops its radio, told whom by
:meth:`SimWorld.failed`), a world-moved robot's scans carry the pose and range noise, and a
mission whose robots have all failed ends ``stranded``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.frames import GridGeometry, Pose2D, warp
from bodyguards.agent.strategy_api import Plan
from bodyguards.sim.config import UNREACHABLE, Agent, Event
from bodyguards.sim.engine import Simulation

GOAL_REACHED_M = 1e-3  # [m] the simulated base stops exactly on its goal
START_TOLERANCE = 1e-3  # [m], [rad]: a tracked robot found elsewhere at the start is not where we think


def start_mismatch(expected: Pose2D, actual: Pose2D, tolerance: float = START_TOLERANCE) -> Optional[str]:
    """Why a tracked robot's first true pose ``actual`` is not its start ``expected`` (None: it is)."""
    turn = abs((actual.yaw - expected.yaw + math.pi) % (2 * math.pi) - math.pi)
    if math.hypot(actual.x - expected.x, actual.y - expected.y) <= tolerance and turn <= tolerance:
        return None
    return (f"at ({actual.x:.3f}, {actual.y:.3f}, {actual.yaw:.3f}), expected its start "
            f"({expected.x:.3f}, {expected.y:.3f}, {expected.yaw:.3f})")


@dataclass
class Navigation:
    """A robot's navigation goal and the path the simulated ``move_base`` follows to it [m, world]."""

    goal: core.Point
    path: Tuple[core.Point, ...] = ()
    map_version: int = -1
    status: str = "active"  # "active", "succeeded", "aborted"
    reason: str = ""


class PlannedElsewhere:
    """The strategy slot of a graph's world: its agents plan in their own nodes.

    The world needs a method only to name it (``summary.json``'s ``method``); a planner call
    here would mean the world planned for an agent behind the nodes' back, so it raises.

    Args:
        name: the method the agent nodes run.
    """

    def __init__(self, name: str):
        self.name = name

    def plan_robot(self, t: float, robot) -> Plan:
        """Never: robots plan in robot_node."""
        raise RuntimeError(f"{robot.name}: the graph's world does not plan; robot_node does ({self.name})")

    def plan_operator(self, t: float, operator) -> Plan:
        """Never: the operator plans in operator_node."""
        raise RuntimeError(f"{operator.name}: the graph's world does not plan; operator_node does ({self.name})")


class SimWorld:
    """A :class:`Simulation` stepped without its strategy: motion comes from goals and paths.

    Args:
        sim: the simulation (``build_simulation`` of a mission, seeded); its strategy is
            never called here (sim_node gives it :class:`PlannedElsewhere`).
        robot_frames: tracked robots: each robot's map frame (its start pose) in the world
            frame, one per robot; the robots are placed there. None: the world moves them.

    Raises:
        ValueError: ``robot_frames`` not one per robot.
    """

    def __init__(self, sim: Simulation, robot_frames: Optional[Sequence[Pose2D]] = None):
        self.sim = sim
        self.tracked = robot_frames is not None
        self.frames = {a.view.name: Pose2D(*a.view.position, 0.0) for a in [*sim.robots, sim.operator]}
        if robot_frames is not None:
            if len(robot_frames) != len(sim.robots):
                raise ValueError(f"robot_frames: {len(robot_frames)} frames for {len(sim.robots)} robots")
            for robot, frame in zip(sim.robots, robot_frames):
                robot.view.position, robot.heading = (frame.x, frame.y), frame.yaw
                self.frames[robot.view.name] = frame
        self.navigation: Dict[int, Navigation] = {}
        self.operator_map_seen = False
        self._operator_map: Optional[Tuple[core.GridMap, Pose2D]] = None  # as received, and its frame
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
        """The agent's map frame in the world frame: the world moved to where it started.

        A tracked robot's frame is the one given, turned by its start heading.
        """
        return self.frames[name]

    def local_geometry(self, name: str) -> GridGeometry:
        """The ground truth's cells in the agent's frame (for frames the world is not turned in)."""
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
        """A new navigation goal [m, world] for robot ``index``; replaces any other.

        A failed robot's goal ends aborted at the next step.
        """
        nav = Navigation(goal)
        self.navigation[index] = nav
        if self.sim.robots[index].failed_at is not None:
            nav.status, nav.reason = "aborted", "the robot has failed"
            return nav
        self._route(index, nav)
        return nav

    def cancel(self, index: int) -> None:
        """Stops robot ``index``."""
        self.navigation.pop(index, None)
        robot = self.sim.robots[index]
        if robot.failed_at is None:
            robot.view.plan = Plan((), "idle")

    def set_operator_path(self, waypoints: Sequence[core.Point]) -> None:
        """The operator walks these waypoints [m, world] from where it stands. Its node planned
        them from the pose it last heard of: when the step back to the first point would cross a
        wall (the operator has just rounded a wall's end; a bump stopped it for good, the graph's
        stall, docs/ros.md), it goes straight on to the second, if that step is free on the truth
        and known free on its own map."""
        operator, ahead = self.sim.operator, tuple(waypoints)
        here, known = operator.view.position, operator.view.knowledge.grid
        if len(ahead) >= 2 and not self._walkable(here, ahead[0]) and self._walkable(here, ahead[1]) \
                and core.segment_passable(known, here, ahead[1], core.Traversal.KNOWN_FREE):
            ahead = ahead[1:]
        operator.view.plan = Plan(ahead, "move" if ahead else "wait")

    def _walkable(self, a: core.Point, b: core.Point) -> bool:
        """The straight step from ``a`` to ``b`` [m, world] touches only truly free cells."""
        return core.segment_passable(self.sim.truth, a, b, core.Traversal.KNOWN_FREE)

    def set_operator_map(self, grid: core.GridMap, world_from_map: Pose2D) -> None:
        """The operator's own map (for the safety monitor and the summary)."""
        knowledge = self.sim.operator.view.knowledge
        data = warp(grid.data, GridGeometry.of(grid), world_from_map, GridGeometry.of(knowledge.grid), core.UNKNOWN)
        if not np.array_equal(data, knowledge.grid.data):
            np.copyto(knowledge.grid.data, data)
            knowledge.version += 1  # the map changed (Knowledge.risk_view is kept per version)
        self._operator_map = (grid, world_from_map)
        self.operator_map_seen = True

    def operator_map_here(self) -> core.GridMap:
        """What the safety monitor checks: the operator's map on the truth's cells, where the
        operator stands as its own map has it.

        A map on another cell lattice than the truth's (a SLAM map starts wherever its robot
        did) moves by up to half a cell when resampled onto the truth's cells; the operator's
        position is judged on the map it planned on, not on the resampled copy.
        """
        grid = self.sim.operator.view.knowledge.grid
        if self._operator_map is None:
            return grid
        own, world_from_map = self._operator_map
        position = self.sim.operator.view.position
        local = world_from_map.inverse().apply(position)
        value = core.UNKNOWN
        if own.contains(local):
            ox, oy = own.cell_of(local)
            value = int(own.data[oy, ox])
        x, y = self.sim.truth.cell_of(position)
        if int(grid.data[y, x]) == value:
            return grid
        data = grid.data.copy()
        data[y, x] = value
        return grid.with_data(data)

    def restart_at(self, name: str, t: float, position: core.Point) -> None:
        """Robot ``name``'s platform started again mid-mission (its computer restarted where its
        base had stopped): it stands at ``position`` [m, world] at mission time ``t`` [s]."""
        robot = self.agent(name)
        if robot.view.index < 0:
            raise ValueError(f"{name}: only a robot's platform restarts (the operator's holds the safety monitor)")
        truth = self.sim.truth
        if not truth.contains(position) or not truth.known_free()[truth.cell_of(position)[::-1]]:
            raise ValueError(f"{name}: restart position {position} is not free space of the world")
        robot.view.position = (float(position[0]), float(position[1]))
        self.sim.pass_time(t)

    def add_event(self, time: float, kind: str, agents: Tuple[str, str], position: core.Point, rule: str = "") -> None:
        """A communication event the relay reported (``rule``: why a return event's robot came)."""
        self.sim.events.append(Event(time, kind, agents, position, rule))

    def set_robot_pose(self, index: int, pose: Pose2D) -> None:
        """A tracked robot's true pose [m, rad, world]; the way there counts as driven."""
        self._require_tracked("set_robot_pose")
        robot = self.sim.robots[index]
        robot.distance += math.dist(robot.view.position, (pose.x, pose.y))
        robot.view.position, robot.heading = (pose.x, pose.y), pose.yaw

    def set_robot_map(self, index: int, grid: core.GridMap, world_from_map: Pose2D) -> bool:
        """A tracked robot's own (SLAM) map, for coverage and the find time; True if it changed.

        It replaces what the world holds for the robot (a SLAM map is the whole map each time).
        """
        self._require_tracked("set_robot_map")
        sim = self.sim
        knowledge = sim.robots[index].view.knowledge
        data = warp(grid.data, GridGeometry.of(grid), world_from_map, GridGeometry.of(knowledge.grid), core.UNKNOWN)
        if np.array_equal(data, knowledge.grid.data):
            return False
        np.copyto(knowledge.stamp, sim.t, where=data != knowledge.grid.data)
        np.copyto(knowledge.grid.data, data)
        knowledge.version += 1
        sim.note_find(knowledge)
        return True

    def _require_tracked(self, what: str) -> None:
        if not self.tracked:
            raise RuntimeError(f"{what}: the robots are not tracked (SimWorld without robot_frames moves them)")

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
        # Pulled taut, as a navigation stack's smoothed global plan: the 8-direction staircase
        # of raw A* made the base turn on the spot at every stair (a quarter of the graph's
        # robots' time stood still, against an eighth in the embedded simulator).
        corners = core.shortcut_waypoints(own, path, core.Traversal.UNKNOWN_FREE)
        # Ends exactly on the goal. A moving robot is rarely at its cell's centre: it goes on
        # from where it is when it can, instead of stepping back to the centre first.
        waypoints = (*corners[:-1], nav.goal)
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
        """Moves ``agent`` one step; an agent never passes through a true obstacle (False then).
        The step is checked along the way it went, through each waypoint it passed (the chord
        from start to stop cuts the corner at a waypoint, beside a wall's end through the wall)."""
        before = agent.view.position
        heading, distance, plan = agent.heading, agent.distance, agent.view.plan
        self.sim.move(agent, dt)
        after = agent.view.position
        passed = plan.waypoints[:len(plan.waypoints) - len(agent.view.plan.waypoints)]
        walked = [before, *passed, after]
        if after != before and not all(self._walkable(a, b) for a, b in zip(walked, walked[1:])):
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

    def step(self, dt: Optional[float] = None) -> List[Tuple[int, Navigation]]:
        """Advances the world by ``dt`` [s] (default the simulation's step).

        Returns:
            the navigation goals that ended in the step (none for tracked robots).
        """
        sim = self.sim
        dt = sim.config.dt if dt is None else dt
        if not dt >= 0:
            raise ValueError(f"dt: must be >= 0 [s], got {dt}")
        if not self._started:
            self._started = True
            for agent in self.agents():
                agent.trajectory.append((0.0, *agent.view.position))
        ended = [(robot.view.index, self._fail(robot.view.index)) for robot in sim.apply_failures()]
        ended += self._step_tracked(dt) if self.tracked else self._step_robots(dt)
        operator = sim.operator
        before = operator.view.position
        if not self._move(operator, dt):
            operator.view.plan = Plan((), "wait")
        operator.trajectory.append((sim.t + dt, *operator.view.position))
        if self.operator_map_seen:  # until its first map, the operator has not been told anything
            sim.safety.check(operator.view.position, self.operator_map_here(), dt)
        sim.end_step(dt, before)
        return ended

    # ---- faults ------------------------------------------------------------------------
    def failed(self) -> Dict[str, float]:
        """The robots that have failed, by name, and when [s]."""
        return {r.view.name: r.failed_at for r in self.sim.robots if r.failed_at is not None}

    def _fail(self, index: int) -> Navigation:
        """Robot ``index`` has failed (the engine stopped it): its goal, if any, ends aborted."""
        nav = self.navigation.pop(index, None) or Navigation(self.sim.robots[index].view.position)
        nav.status, nav.reason = "aborted", "the robot has failed"
        return nav

    def _step_tracked(self, dt: float) -> List[Tuple[int, Navigation]]:
        for robot in self.sim.working_robots():
            self.sim.detect(robot)
        for robot in self.sim.robots:
            robot.trajectory.append((self.sim.t + dt, *robot.view.position))
        return []

    def _step_robots(self, dt: float) -> List[Tuple[int, Navigation]]:
        sim = self.sim
        for robot in sim.working_robots():
            sim.sense(robot)
        ended: List[Tuple[int, Navigation]] = []
        for index, nav in list(self.navigation.items()):
            robot = sim.robots[index]
            if nav.status == "active" and nav.map_version != robot.view.knowledge.version:
                nav.map_version = robot.view.knowledge.version
                if self._blocked(index, nav):
                    self._route(index, nav)
            if nav.status == "active" and math.dist(robot.view.position, nav.goal) <= GOAL_REACHED_M:
                nav.status = "succeeded"
            if nav.status != "active":
                ended.append((index, self.navigation.pop(index)))
        for index, robot in enumerate(sim.robots):
            if robot.failed_at is not None:
                robot.trajectory.append((sim.t + dt, *robot.view.position))
                continue  # it stands where it failed
            if not self._move(robot, dt) and index in self.navigation:
                self._route(index, self.navigation[index])  # hit a wall it had not seen: plan again
            robot.trajectory.append((sim.t + dt, *robot.view.position))
        return ended

    def start(self) -> Optional[str]:
        """Checks the mission can be done at all; returns "unreachable" if not."""
        if not self.sim.goal_safely_reachable():
            self.sim.status = UNREACHABLE
            return self.sim.status
        return None

    def detected(self, index: int) -> Dict[int, core.Adversary]:
        """The adversaries robot ``index`` has detected itself, by index [m, world]."""
        knowledge = self.sim.robots[index].view.knowledge
        return {k: knowledge.adversaries[k] for k in knowledge.detected}
