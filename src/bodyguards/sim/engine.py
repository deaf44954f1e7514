"""The simulation loop (``alg:online`` in the embedded simulator): a world, one agent runtime per
agent, and a link model between them.

The world is this module: ground truth, sensing and detection, motion, failures, safety and
the mission's end. Each agent plans in its own :class:`~bodyguards.agent.runtime.AgentRuntime`
(the ROS nodes run the same one); what agents in contact hear of each other is the link
model's (:mod:`bodyguards.sim.links`: ``ideal`` or ``packets``).
"""

from __future__ import annotations

import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.knowledge import Knowledge
from bodyguards.agent.names import OPERATOR, robot_name
from bodyguards.agent.runtime import AgentRuntime, RuntimeConfig
from bodyguards.agent.strategy_api import MissionParams, Plan, Strategy
from bodyguards.sim.config import (
    GOAL_TOLERANCE,
    REACHED,
    STRANDED,
    TIMEOUT,
    UNREACHABLE,
    VIOLATED,
    Agent,
    Event,
    SimConfig,
)
from bodyguards.sim.faults import FaultModel, cell_shift, registered_scan
from bodyguards.sim.links import make_link
from bodyguards.sim.safety import SafetyMonitor


class Simulation:
    """Runs one mission: ground truth, sensing, communication, motion, safety, strategy calls.

    Args:
        truth: ground-truth map (fully known).
        start: where the operator and robots start [m].
        robot_starts: one start point per robot [m].
        adversaries: the static adversaries (unknown to every agent at start).
        params: speeds and ranges.
        strategy: the method under test.
        config: simulation settings.
        faults: injected faults (none by default).

    A run ends ``reached`` (the operator at the goal), ``unreachable`` (no safe way to the goal
    exists at all), ``stranded`` (every robot has failed and the operator, whose knowledge can no
    longer grow, has stopped short of the goal), ``timeout``, or, with ``config.end_on_violation``,
    ``violated`` (the operator entered a risk region or left its known free space: a mission that
    counts only whether that ever happens need not run on, caught, until its time limit).
    """

    def __init__(self, truth: core.GridMap, start: core.Point, robot_starts: Sequence[core.Point],
                 adversaries: Sequence[core.Adversary], params: MissionParams, strategy: Strategy,
                 config: Optional[SimConfig] = None, faults: Optional[FaultModel] = None):
        self.truth = truth
        self.params = params
        self.strategy = strategy
        self.config = config or SimConfig()
        self.faults = faults or FaultModel()
        self.adversaries = list(adversaries)
        # Cells of the static adversaries and the goal: looked up at every scan.
        self._adversary_cells = [truth.cell_of(a.position) for a in self.adversaries]
        self._goal_cell = truth.cell_of(params.goal)
        self.start = start
        self.safety = SafetyMonitor(truth, self.adversaries, start)
        self.t = 0.0
        self.events: List[Event] = []
        self.timings: Dict[str, List[float]] = {"robot_cycle": [], "operator": []}
        self.find_time: Optional[float] = None
        self.reach_time: Optional[float] = None
        self.status: Optional[str] = None
        self.operator = Agent(self._runtime(OPERATOR, start), params.operator_speed)
        self.robots = [Agent(self._runtime(robot_name(i), p), params.robot_speed, turn_rate=params.turn_rate)
                       for i, p in enumerate(robot_starts)]
        self.link = make_link(self.config)
        self.listeners: List[Callable[[Simulation], None]] = []
        # (t, explored area by robots [m2], area known to the operator [m2])
        self.history: List[Tuple[float, float, float]] = []
        self._next_history = 0.0
        self._resting_since: Optional[float] = None  # the operator has not moved since [s]
        # The operator's own pause (the tablet's pause button): while True it does not move.
        # Planning, sensing, exchanges and every safety rule go on; pausing only stops it.
        self.operator_held = False
        self.longest_rest = 0.0  # the operator's longest time at rest short of the goal [s]

    def _runtime(self, name: str, position: core.Point) -> AgentRuntime:
        """An agent's runtime, on a map of the whole world (all unknown) at ``position``."""
        config = self.config
        # The ideal link hears every step: in contact means heard at this very step.
        timing = RuntimeConfig(plan_period=config.robot_plan_period, packet_period=config.exchange_period,
                               contact_timeout=0.0 if config.link == "ideal" else RuntimeConfig.contact_timeout,
                               event_gap=config.event_gap)
        runtime = AgentRuntime(name, self.params, self.strategy, timing)
        runtime.begin(position, Knowledge.unknown_like(self.truth))
        return runtime

    @property
    def estimates(self) -> List[Tuple[float, float]]:
        """(t, the operator's estimated remaining distance to the goal [m]) at each of its plans."""
        return self.operator.runtime.estimates

    # ---- sensing -----------------------------------------------------------------------
    def sense(self, robot: Agent) -> None:
        """``robot``'s sensing at its pose: the cells it sees, the adversaries it detects."""
        view = robot.view
        if robot.sensed_at == view.position:
            return  # a 360-degree sensor at the same spot on a static world sees nothing new
        travelled = 0.0 if robot.sensed_at is None else math.dist(robot.sensed_at, view.position)
        robot.sensed_at = view.position
        sensor_range, detection_range = self.faults.scan_ranges(self.params.sensor_range,
                                                                self.params.detection_range)
        seen = core.reveal(self.truth, view.position, sensor_range)
        reach = min(detection_range, sensor_range)
        # Detection as far as the sensor (the default): the same cells, not a second scan.
        cleared = seen if reach == sensor_range else core.reveal(self.truth, view.position, reach)
        shift = cell_shift(self.faults.pose_error(view.index, travelled), self.truth.resolution)
        values, seen_on_map, cleared_on_map = registered_scan(self.truth, seen, cleared, shift)
        window = core.reveal_window(self.truth, view.position, sensor_range, shift)
        view.knowledge.observe(values, seen_on_map, self.t, cleared_on_map, window)
        self._learn_in_sight(robot, cleared, shift)
        self.note_find(view.knowledge)

    def detect(self, robot: Agent) -> None:
        """Only ``robot``'s detector, at its pose: for a robot whose map comes from elsewhere (a
        SLAM platform). The same rule, ranges and range noise as :meth:`sense`."""
        view = robot.view
        if robot.sensed_at == view.position:
            return
        robot.sensed_at = view.position
        sensor_range, detection_range = self.faults.scan_ranges(self.params.sensor_range,
                                                                self.params.detection_range)
        self._learn_in_sight(robot, core.reveal(self.truth, view.position, min(detection_range, sensor_range)))

    def _learn_in_sight(self, robot: Agent, cleared: np.ndarray, shift: Tuple[int, int] = (0, 0)) -> None:
        """Detection: an adversary is seen iff its cell is in sight within detection range, the
        same sight rule that marks cells cleared, so a cleared cell never hides one."""
        knowledge = robot.view.knowledge
        for k, (a, (ax, ay)) in enumerate(zip(self.adversaries, self._adversary_cells)):
            if cleared[ay, ax] and k not in knowledge.adversaries:
                knowledge.learn_adversary(k, self._registered(a, shift), self.t)

    def note_find(self, knowledge: Knowledge) -> None:
        """The find time: the first time any robot's map holds the goal's cell."""
        if self.find_time is None:
            gx, gy = self._goal_cell
            if knowledge.grid.data[gy, gx] >= 0:
                self.find_time = self.t

    def _registered(self, adversary: core.Adversary, shift: Tuple[int, int]) -> core.Adversary:
        """Where a robot whose map is off by ``shift`` cells places ``adversary``."""
        if shift == (0, 0):
            return adversary
        x, y = adversary.position
        res = self.truth.resolution
        return core.Adversary((x + shift[0] * res, y + shift[1] * res), adversary.risk_range)

    # ---- motion --------------------------------------------------------------------
    def move(self, agent: Agent, dt: float) -> None:
        """Moves ``agent`` along its plan for ``dt`` [s] at its speed and turn-rate limits."""
        view = agent.view
        budget = agent.speed * dt
        turn_budget = agent.turn_rate * dt
        waypoints = list(view.plan.waypoints)
        x, y = view.position
        while waypoints and budget > 1e-9:
            tx, ty = waypoints[0]
            dx, dy = tx - x, ty - y
            dist = math.hypot(dx, dy)
            if dist < 1e-9:
                waypoints.pop(0)
                continue
            if math.isfinite(agent.turn_rate):
                want = math.atan2(dy, dx)
                err = (want - agent.heading + math.pi) % (2 * math.pi) - math.pi
                if abs(err) > 1e-6:
                    turn = max(-turn_budget, min(turn_budget, err))
                    agent.heading += turn
                    turn_budget -= abs(turn)
                    if abs(err - turn) > 1e-6:
                        break  # still turning in place
            step = min(budget, dist)
            x += dx / dist * step
            y += dy / dist * step
            budget -= step
            agent.distance += step
            if step >= dist - 1e-9:
                waypoints.pop(0)
        agent.runtime.position = (x, y)
        view.plan = Plan(tuple(waypoints), view.plan.mode, view.plan.target)

    # ---- planning ------------------------------------------------------------------
    def _plan(self, agent: Agent) -> None:
        """The agent's runtime plans if due; its planning times join the mission's."""
        runtime = agent.runtime
        runtime.plan(self.t)
        for kind, samples in runtime.timings.items():
            self.timings.setdefault(kind, []).extend(samples)
        runtime.timings.clear()

    # ---- the loop ------------------------------------------------------------------
    def step(self) -> None:
        """Advances the mission by one step."""
        dt = self.config.dt
        self.apply_failures()
        working = self.working_robots()
        for r in working:
            self.sense(r)
        self.link.step(self, working)
        for agent in [self.operator, *self.robots]:  # who each hears now (the tablet shows it)
            agent.view.contacts = agent.runtime.contacts(self.t)
        for agent in [*working, self.operator]:
            self._plan(agent)
        before = self.operator.view.position
        for agent in [*working, *([] if self.operator_held else [self.operator])]:
            self.move(agent, dt)
        for agent in [*self.robots, self.operator]:
            agent.trajectory.append((self.t + dt, *agent.view.position))
        self.safety.check(self.operator.view.position, self.operator.view.knowledge.grid, dt)
        self.end_step(dt, before)
        for listener in self.listeners:
            listener(self)

    def end_step(self, dt: float, operator_before: core.Point) -> None:
        """Closes a step of ``dt`` [s]: the timeline sample if due, the clock, the mission's end.

        Args:
            dt: the step [s].
            operator_before: where the operator stood before the step [m].
        """
        self.record_history_if_due()
        self.t += dt
        self.conclude_step(operator_before)

    def conclude_step(self, operator_before: core.Point) -> None:
        """After a step (``self.t`` advanced): whether the mission has ended, and how.

        Args:
            operator_before: where the operator stood before the step [m].
        """
        moved = math.dist(operator_before, self.operator.view.position) > 1e-9
        self._resting_since = None if moved else (self.t if self._resting_since is None else self._resting_since)
        if self._resting_since is not None:
            self.longest_rest = max(self.longest_rest, self.t - self._resting_since)
        if self.config.end_on_violation and self.safety.report.violations:
            self.status = VIOLATED
        elif math.dist(self.operator.view.position, self.params.goal) <= GOAL_TOLERANCE:
            self.reach_time = self.t
            self.status = REACHED
        elif self._stranded():
            self.status = STRANDED
        elif self.t >= self.config.time_limit:
            self.status = TIMEOUT

    def apply_failures(self) -> List[Agent]:
        """Fails every robot whose failure time has come; returns those that failed now."""
        failed = [r for r in self.robots if r.failed_at is None and self.t >= self.faults.failure_time(r.view.index)]
        for r in failed:
            self._fail(r)
        return failed

    def working_robots(self) -> List[Agent]:
        """The robots that have not failed."""
        return [r for r in self.robots if r.failed_at is None]

    def _fail(self, robot: Agent) -> None:
        """Robot ``robot`` fails now: it stops where it is and falls silent for good."""
        robot.failed_at = self.t
        robot.runtime.fail(self.t)

    def _stranded(self) -> bool:
        """Every robot has failed and the operator has been at rest for ``stranded_after``.

        With no robot left nobody tells the operator anything: its knowledge is frozen, and
        with it its plan, so once it stands still short of the goal it will not get further.
        """
        if not self.robots or self.working_robots() or self._resting_since is None:
            return False
        last_failure = max(r.failed_at for r in self.robots if r.failed_at is not None)
        return self.t - max(self._resting_since, last_failure) >= self.config.stranded_after

    def operator_known_safe(self) -> bool:
        """Whether the operator stands in known free space outside the risk regions of the adversaries it knows.

        As for the safety monitor, the start cell counts as known free.
        """
        knowledge = self.operator.view.knowledge
        grid = knowledge.grid
        x, y = grid.cell_of(self.operator.view.position)
        if not 0 <= int(grid.data[y, x]) < grid.occupied_threshold and (x, y) != grid.cell_of(self.start):
            return False
        adversaries = knowledge.adversary_list()
        return not (adversaries and core.risk_regions(grid, list(adversaries))[y, x])

    def explored_mask(self) -> np.ndarray:
        """Cells known to any robot."""
        known = np.zeros(self.truth.shape, bool)
        for r in self.robots:
            known |= r.view.knowledge.grid.data >= 0
        return known

    def record_history_if_due(self) -> None:
        """Samples the explored-area timeline when ``history_period`` has passed since the last sample."""
        if self.t >= self._next_history:
            self._record_history()

    def pass_time(self, t: float) -> None:
        """Time goes on to ``t`` [s] with nothing happening (after the mission's end)."""
        self.t = max(self.t, float(t))

    def _record_history(self) -> None:
        cell = self.truth.resolution**2
        explored = float(np.count_nonzero(self.explored_mask())) * cell
        self.history.append((self.t, explored, self.operator.view.knowledge.known_area()))
        self._next_history = self.t + self.config.history_period

    def goal_safely_reachable(self) -> bool:
        """Whether any path from the operator's start to the goal avoids every true risk region."""
        return math.isfinite(self.shortest_safe_path(self.operator.view.position))

    def shortest_safe_path(self, start: Optional[core.Point] = None) -> float:
        """Length [m] of the shortest path on the ground truth from ``start`` (default: the
        mission's start) to the goal that avoids every true risk region; inf if none."""
        field = core.distance_field(self.truth, start or self.start, blocked=self.safety.risk_mask)
        gx, gy = self.truth.cell_of(self.params.goal)
        return float(field[gy, gx])

    def run(self, progress: Optional[Callable[[float], None]] = None) -> str:
        """Runs to the end; returns the status ("reached", "unreachable", "stranded", "timeout" or "violated")."""
        for agent in [self.operator, *self.robots]:
            agent.trajectory.append((0.0, *agent.view.position))
        if not self.goal_safely_reachable():
            self.status = UNREACHABLE
            return self.status
        while self.status is None:
            self.step()
            if progress is not None:
                progress(self.t)
        self._record_history()
        return self.status
