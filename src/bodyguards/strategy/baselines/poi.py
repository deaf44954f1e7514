"""POI-like baseline (``--method poi``): points of interest toward the target guide exploration.

Our re-implementation of the idea of POI-guided exploration that the paper cites, not the
original system: the frontier clusters are the candidate points of interest, ranked by the
straight-line progress each makes toward the goal ``p_G`` against the robot's travel to it,

    score(f) = |p_r - p_G| - |f - p_G| - travel_weight * d(p_r, f),

and the robot heads for the best. Unlike BodyGuards (``eq:next-frontier``) it ignores the
operator and the map between the frontier and the goal. Returns follow the ETC baseline, the
operator is the BodyGuards operator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView
from bodyguards.strategy.baselines.exploration import Candidate, ExplorationRobot, near_any
from bodyguards.strategy.returns import ReturnParams
from bodyguards.strategy.robot_params import RobotParams


@dataclass(frozen=True)
class PoiParams:
    """Settings of the POI-like ranking.

    Attributes:
        travel_weight: metres of progress toward the goal one metre of robot travel is worth
            [1], >= 0.
    """

    travel_weight: float = 0.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.travel_weight) and self.travel_weight >= 0):
            raise ValueError(f"travel_weight: must be a finite number >= 0, got {self.travel_weight!r}")


def progress_scores(position: core.Point, goal: core.Point, candidates: Sequence[Candidate],
                    travel_weight: float) -> List[Tuple[float, Candidate]]:
    """``(score, candidate)`` pairs, best first: straight-line progress toward ``goal`` less weighted travel [m]."""
    here = math.dist(position, goal)
    scored = [(here - math.dist(c.point, goal) - travel_weight * c.travel, c) for c in candidates]
    return sorted(scored, key=lambda sc: -sc[0])


class PoiRobot(ExplorationRobot):
    """POI-like robot: the frontier with the most straight-line progress toward ``p_G`` per travel."""

    def __init__(self, poi: Optional[PoiParams] = None, params: Optional[RobotParams] = None,
                 return_params: Optional[ReturnParams] = None):
        super().__init__(params, return_params)
        self.poi = poi or PoiParams()

    def _choose_target(self, t: float, robot: AgentView, targets: core.GridMap,
                       given_up: List[core.Point]) -> Optional[core.Point]:
        scored = progress_scores(robot.position, robot.params.goal, self._candidates(robot, targets, given_up),
                                 self.poi.travel_weight)
        if not scored:
            return None
        peers = self._peer_targets(robot)
        penalty = self.params.peer_penalty
        best = max(scored, key=lambda sc: sc[0] - (penalty if near_any(sc[1].point, peers, self.params.peer_radius)
                                                   else 0.0))
        return best[1].point
