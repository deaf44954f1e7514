"""Builds and runs a simulation from a mission file's contents, with seeded jitter."""

from __future__ import annotations

import math
from typing import List, Optional

import numpy as np

from bodyguards import core
from bodyguards.agent.strategy_api import MissionParams, Strategy
from bodyguards.sim.config import SimConfig
from bodyguards.sim.engine import Simulation
from bodyguards.sim.faults import FaultModel, map_error_bound
from bodyguards.world.faults import FaultSpec

JITTER_M = 1.0  # [m] adversaries and robot starts move by up to this much with the seed


def _jitter(truth: core.GridMap, point: core.Point, rng: np.random.Generator, radius: float) -> core.Point:
    """A free point within ``radius`` of ``point`` (``point`` itself if none is found)."""
    free = truth.known_free()
    for _ in range(50):
        r = radius * math.sqrt(rng.random())
        a = rng.random() * 2 * math.pi
        q = (point[0] + r * math.cos(a), point[1] + r * math.sin(a))
        if truth.contains(q):
            x, y = truth.cell_of(q)
            if free[y, x]:
                return q
    return point


def build_simulation(mission, strategy: Strategy, seed: int = 0, robots: Optional[int] = None,
                     comm_range: Optional[float] = None, operator_speed: Optional[float] = None,
                     config: Optional[SimConfig] = None, faults: Optional[FaultSpec] = None) -> Simulation:
    """A :class:`Simulation` of ``mission`` (a :class:`bodyguards.world.mission.Mission`).

    The seed jitters adversary positions within 1 m inside free space and the robots' start
    points, so that repeated runs differ the way repeated real runs do; seed 0 included. It
    also seeds the random faults (``faults``, default the mission's own), on streams of their
    own: the same seed gives the same adversaries with or without faults.

    Raises:
        ValueError: fewer than one robot, or a failure of a robot the team does not have.
    """
    rng = np.random.default_rng(seed)
    truth = mission.truth
    n = robots if robots is not None else mission.robots
    if n < 1:
        raise ValueError(f"robots: must be >= 1, got {n}")
    spec = faults if faults is not None else getattr(mission, "faults", FaultSpec())
    for failure in spec.failures:
        if failure.robot >= n:
            raise ValueError(f"faults: robot {failure.robot} cannot fail in a team of {n} (robots 0..{n - 1})")
    params = MissionParams(
        goal=tuple(mission.goal),
        robot_speed=mission.robot_speed,
        turn_rate=mission.turn_rate,
        operator_speed=operator_speed if operator_speed is not None else mission.operator_speed,
        sensor_range=mission.sensor_range,
        detection_range=mission.detection_range,
        comm_range=comm_range if comm_range is not None else mission.comm_range,
        replan_period=mission.replan_period,
        robots=n,
        pose_error=map_error_bound(spec.pose_noise, truth.resolution),
    )
    adversaries = [core.Adversary(_jitter(truth, tuple(a.position), rng, JITTER_M), a.risk_range)
                   for a in mission.adversaries]
    start = tuple(mission.start)
    robot_starts: List[core.Point] = [_jitter(truth, start, rng, 0.5) for _ in range(n)]
    cfg = config or SimConfig(time_limit=mission.time_limit)
    return Simulation(truth, start, robot_starts, adversaries, params, strategy, cfg, FaultModel(spec, seed))
