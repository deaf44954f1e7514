"""The operator's motion strategy: ``eq:map-update``, ``eq:temporary-h-goal``, ``eq:operator-plan``.

From its own map and known adversaries the operator computes potential risk zones and the
safe map, picks the temporary goal among the safe map's frontiers by the estimated-via-distance
to ``p_G`` (or the goal itself once the safe map reaches it), and follows the A* safe path,
shortcut by the core's OMPL simplifier, at its speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.strategy.holes import fill_unknown_holes


@dataclass(frozen=True)
class OperatorParams:
    """Parameters of the operator strategy.

    Attributes:
        risk_range: radius of potential risk zones [m] (the adversaries' risk range).
        sample_step: boundary sampling of the zones [m].
        min_cluster_size: frontier clusters smaller than this give no zone and no goal [cells].
        hole_area: unknown pockets up to this area are obstacles [m^2].
        simplify: shortcut the A* path with OMPL (never longer, never leaving safe space).
        potential_zones: compute potential risk zones (``def:TEZ``); off, only known risk
            regions are unsafe (the N-PRZ baseline).
        tie_margin: frontiers whose ``chi`` is within this of the best are equally good, and
            the operator heads for the farthest of them (:func:`pick_frontier`) [m], >= 0.
        unknown_cost: in ``g`` of ``def:via-distance``, a step into an unknown cell costs this
            many times its length, >= 1; 1 is the paper's unknown-as-free (E12).
    """

    risk_range: float = 3.0
    sample_step: float = 0.4
    min_cluster_size: int = 3
    hole_area: float = 0.3
    simplify: bool = True
    potential_zones: bool = True
    tie_margin: float = 1.0
    unknown_cost: float = 2.0

    def __post_init__(self) -> None:
        for name in ("risk_range", "sample_step"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        if self.min_cluster_size < 1:
            raise ValueError(f"min_cluster_size: must be >= 1, got {self.min_cluster_size}")
        if not self.hole_area >= 0:
            raise ValueError(f"hole_area: must be >= 0, got {self.hole_area}")
        if not (math.isfinite(self.tie_margin) and self.tie_margin >= 0):
            raise ValueError(f"tie_margin: must be a finite number >= 0 [m], got {self.tie_margin}")
        if not (math.isfinite(self.unknown_cost) and self.unknown_cost >= 1):
            raise ValueError(f"unknown_cost: must be a finite number >= 1, got {self.unknown_cost}")


@dataclass(frozen=True)
class OperatorPlan:
    """The operator's decision.

    Attributes:
        path: waypoints from the centre of the current cell [m]; empty = stay (wait).
        target: the temporary goal ``p_g-hat``, or ``p_G`` itself [m].
        estimate: estimated remaining distance to ``p_G`` via the target [m] (inf if none).
        to_goal: True when the path ends at ``p_G``.
    """

    path: Tuple[core.Point, ...]
    target: core.Point
    estimate: float
    to_goal: bool


def safe_operator_map(view: core.GridMap, adversaries: Sequence[core.Adversary],
                      params: OperatorParams = OperatorParams()) -> core.SafeMap:
    """``eq:map-update``: the safe map of the operator's view (holes filled first).

    Small unknown pockets are filled as obstacles to walk and to give no frontier, but the known
    risk regions are judged by sight on ``view`` itself: a pocket may well be free, and an
    adversary sees through it (found by ``bench safety``: a filled 2-cell pocket hid part of a
    known adversary's disc), and one may hide in it: with ``sight`` the core adds the pockets'
    zones (:func:`~bodyguards.strategy.holes.pocket_zones`) to ``Z_h``. With
    ``params.potential_zones`` off, ``Z_h`` is empty and only known risk regions are unsafe.
    """
    grid = fill_unknown_holes(view, params.hole_area)
    if not params.potential_zones:
        risk = core.risk_regions(view, adversaries) if adversaries else np.zeros(grid.shape, bool)
        return core.SafeMap(np.zeros(grid.shape, bool), risk, core.update_safe(grid, risk=risk))
    return core.safe_map(grid, adversaries, risk_range=params.risk_range, sample_step=params.sample_step,
                         min_cluster_size=params.min_cluster_size, sight=view)


def pick_frontier(near: np.ndarray, chi: np.ndarray, tie_margin: float) -> int:
    """``eq:temporary-h-goal``: the index of the frontier to head for, by ``chi = d + g`` [m].

    ``g`` may run through known free space, so a frontier at the operator's feet is never
    worse than one farther along the same route: ``g`` from it can take the very path that
    ``d`` to the farther one takes. The plain argmin then keeps the operator standing at a
    zone's edge while a safe corridor beside it leads the same way (office, 2 robots, seed 0:
    250 s at one tree in the west street). Of the frontiers within ``tie_margin`` of the best,
    the operator heads for the farthest (largest ``near``, the known-safe distance ``d``): it
    walks what it can walk now instead of waiting for a zone to be cleared (an extension).

    Args:
        near: ``d(p, f)`` per frontier [m].
        chi: ``d + g`` per frontier [m], finite for at least one.
        tie_margin: [m], >= 0; 0 is the paper's plain argmin.
    """
    if tie_margin == 0:
        return int(np.argmin(chi))  # the paper's rule: the first best
    ties = np.flatnonzero(chi <= float(np.min(chi)) + tie_margin)
    return int(ties[np.argmax(near[ties])])


def via_estimates(safe: core.GridMap, position: core.Point, goal: core.Point, min_cluster_size: int,
                  tie_margin: float, unknown_cost: float) -> Tuple[Optional[core.Frontier], float]:
    """The frontier to head for by ``chi(p, f, p_G)`` on ``safe`` (:func:`pick_frontier`) and its value [m].

    ``d`` and ``g`` are wanted at the frontiers' representatives only: searches that stop once
    those are settled (:func:`~bodyguards.core.distances_to`).
    """
    fronts = core.frontiers(safe, min_cluster_size=min_cluster_size)
    if not fronts:
        return None, math.inf
    reps = np.array([f.representative_cell for f in fronts], dtype=np.int32)
    near = core.distances_to(safe, position, reps)
    chi = near + core.distances_to(safe, goal, reps, core.Traversal.UNKNOWN_FREE, unknown_cost=unknown_cost)
    if not np.isfinite(chi).any():
        return None, math.inf
    k = pick_frontier(near, chi, tie_margin)
    return fronts[k], float(chi[k])


def plan_operator(position: core.Point, view: core.GridMap, adversaries: Sequence[core.Adversary],
                  goal: core.Point, params: OperatorParams = OperatorParams()) -> OperatorPlan:
    """The operator's safe plan from its own knowledge (``eq:temporary-h-goal``, ``eq:operator-plan``).

    Args:
        position: where the operator stands [m].
        view: its map as far as adversaries go (uncleared space unknown).
        adversaries: the adversaries it knows of.
        goal: ``p_G`` [m].
        params: strategy parameters.
    """
    safe = safe_operator_map(view, adversaries, params).grid
    gx, gy = safe.cell_of(goal, "goal")
    target: Optional[core.Point] = None
    estimate = math.inf
    to_goal = False
    if safe.known_free()[gy, gx]:
        direct = float(core.distances_to(safe, position, np.array([[gx, gy]], dtype=np.int32))[0])
        if math.isfinite(direct):
            target, estimate, to_goal = goal, direct, True
    if target is None:
        best, estimate = via_estimates(safe, position, goal, params.min_cluster_size, params.tie_margin,
                                       params.unknown_cost)
        if best is None or not math.isfinite(estimate):
            return OperatorPlan((), position, math.inf, False)
        target = best.representative
    path = core.astar(safe, position, target)
    if not path.found:
        return OperatorPlan((), position, math.inf, False)
    waypoints = core.shortcut_waypoints(safe, path) if params.simplify else path.waypoints
    # The path starts at the centre of the operator's cell: only legs between checked points
    # are walked (the leg from the exact position into the next cell might clip a corner).
    return OperatorPlan(waypoints, target, estimate, to_goal)


def with_pose_margin(params: OperatorParams, adversaries: Sequence[core.Adversary], margin: float
                     ) -> Tuple[OperatorParams, List[core.Adversary]]:
    """E18: the zones' radius and every adversary's risk range grown by ``margin`` [m], the
    farthest the robots may misplace what they map and detect (``MissionParams.pose_error``)."""
    if margin <= 0:
        return params, list(adversaries)
    grown = [core.Adversary(a.position, a.risk_range + margin) for a in adversaries]
    return replace(params, risk_range=params.risk_range + margin), grown


def operator_step(operator, params: OperatorParams = OperatorParams()):
    """The operator's plan for the simulator's agent view (``bodyguards.agent.strategy_api``).

    Replans when its knowledge changed (``Knowledge.version``) or its plan ran out; otherwise
    keeps the rest of the plan, since the same knowledge gives the same plan (and a waiting
    operator with unchanged knowledge gets its last plan back, not a replan). Risk is judged
    on the cleared view: mapped but uncleared space may hide adversaries. With robots that may
    misplace what they map (``pose_error`` of the briefing), the operator keeps that much
    farther from adversaries and zones (E18); the robots' model of it does not.
    """
    from bodyguards.agent.strategy_api import Plan

    version = operator.knowledge.version
    if operator.memory.get("version") == version and operator.plan.waypoints:
        return operator.plan
    operator.memory["version"] = version
    # plan_operator is a function of the position, the knowledge (its version) and the goal:
    # a waiting operator asked again on unchanged knowledge gets its last plan back.
    key = (version, operator.position, operator.params.goal, params)
    last = operator.memory.get("last_decision")
    if last is not None and last[0] == key:
        return last[1]
    params, adversaries = with_pose_margin(params, operator.knowledge.adversary_list(), operator.params.pose_error)
    decision = plan_operator(operator.position, operator.knowledge.risk_view(), adversaries,
                             operator.params.goal, params)
    estimate = decision.estimate if math.isfinite(decision.estimate) else None
    moving = len(decision.path) > 1 or (decision.path and math.dist(decision.path[0], operator.position) > 1e-6)
    plan = Plan(decision.path, "move" if moving else "wait", decision.target, estimate)
    operator.memory["last_decision"] = (key, plan)
    return plan
