"""sim_node's parameters (docs/ros.md: sim_node), read and checked in one place."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from bodyguards.agent.names import is_agent
from bodyguards.graph.lockstep import LockstepConfig
from bodyguards.ros import params
from bodyguards.strategy.registry import METHODS
from bodyguards.world.faults import FaultSpec, parse_failures, with_overrides

PLATFORMS = ("kinematic", "stage")


@dataclass(frozen=True)
class SimNodeParams:
    """The node's parameters (docs/ros.md: sim_node)."""

    mission: str
    worlds_dir: str
    platform: str
    robots: int
    seed: int
    method: str
    rate: float
    dt: float
    time_limit: float
    map_period: float
    comm_range: float
    out: str
    exit_on_done: bool
    world_frame: str
    startup_timeout: float
    fail: str
    pose_noise: float
    range_noise: float
    lockstep: LockstepConfig = field(default_factory=LockstepConfig)
    agents: tuple = ()  # hosted agents (sim_hosting.py); empty: all
    control_dir: str = ""
    start_wall: float = 0.0
    resume: tuple = ()  # [t, x, y]: a restarted platform (sim_hosting.Hosting.restart)

    def faults(self, mission_faults: FaultSpec) -> FaultSpec:
        """The mission's faults with the parameters given in their place."""
        try:
            failures = parse_failures(self.fail) if self.fail.strip() else None
        except ValueError as err:
            raise params.ParamError(f"~fail: {err}") from None
        try:
            return with_overrides(mission_faults, failures, None, self.pose_noise if self.pose_noise >= 0 else None,
                                  self.range_noise if self.range_noise >= 0 else None)
        except ValueError as err:
            raise params.ParamError(f"~{err}") from None


def read_params() -> SimNodeParams:
    """All of the node's parameters, checked."""
    return SimNodeParams(
        mission=params.get("mission", "tiny_rooms", str),
        worlds_dir=params.get("worlds_dir", str(Path(__file__).resolve().parents[3] / "worlds"), str),
        platform=params.get("platform", "kinematic", str, choices=PLATFORMS),
        robots=params.get("robots", 0, int, minimum=0),
        seed=params.get("seed", 0, int),
        method=params.get("method", "bodyguards", str, choices=tuple(METHODS)),
        rate=params.get("rate", 1.0, float, minimum=1e-3),
        dt=params.get("dt", 0.5, float, minimum=1e-3),
        time_limit=params.get("time_limit", 0.0, float, minimum=0.0),
        map_period=params.get("map_period", 1.0, float, minimum=0.0),
        comm_range=params.get("comm_range", 0.0, float),
        out=params.get("out", "", str),
        exit_on_done=params.get("exit_on_done", True, bool),
        world_frame=params.get("world_frame", "world", str),
        startup_timeout=params.get("startup_timeout", 60.0, float, minimum=0.0),
        fail=params.get("fail", "", str),
        pose_noise=params.get("pose_noise", -1.0, float),
        range_noise=params.get("range_noise", -1.0, float),
        lockstep=params.read_config(LockstepConfig, ("lockstep", "lockstep_lead", "lockstep_wait", "lockstep_start")),
        agents=_names(params.get("agents", [], list)),
        control_dir=params.get("control_dir", "", str),
        start_wall=params.get("start_wall", 0.0, float, minimum=0.0),
        resume=_numbers("resume", params.get("resume", [], list)),
    )


def _numbers(name: str, value: list) -> tuple:
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        raise params.ParamError(f"~{name}: expected numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _names(value: list) -> tuple:
    if not all(isinstance(v, str) and is_agent(v) for v in value):
        raise params.ParamError(f"~agents: expected agent names (operator, robot_<i>), got {value!r}")
    return tuple(value)
