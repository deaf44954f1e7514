"""Return events of ``eq:sub-problem``: when and where a robot goes back to the operator.

The robot searches candidate pairs ``(p'_r, p_com)``: a waypoint ``p'_r`` of its own plan
``Gamma_r`` where it leaves that plan, and a point ``p_com`` of the operator's estimated plan
``Gamma_h`` where the two meet. For each pair a two-variable LP over ``(t_com, t_w)``
(``subeq:t_com-1``..``subeq:com-time``) gives the earliest meeting time, and the pair's
objective is the operator's estimated arrival time at the target ``p_G`` once it holds the
robot's map and adversaries (``chi`` of ``def:via-distance`` on ``M-bar'_h``, via the
temporary goal ``p'_g`` of ``subeq:p_g``).

Not returning is priced as what it is (an extension, E2 in docs/strategy.md): the operator walks to its
temporary goal and waits there (``subeq:com-time``) until the robot has finished its plan and
come back; that is the candidate ``p'_r`` = the plan's last waypoint, ``p_com = p_g-hat``. So the
choice is *when* to leave the plan. Candidates within ``margin`` of the best count as equally
good, and of those the robot takes the latest departure (it maps on until then), then the
latest meeting point. A return pays only when the robot's map would move the operator on from
its temporary goal; otherwise it would stand there all the same.

Meeting a point needs no clock: the operator, who knows nothing of the meeting, follows its
plan at ``v_h`` and may only wait at its temporary goal ``p_g-hat`` (``subeq:com-time``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np
from ortools.linear_solver import pywraplp

from bodyguards import core
from bodyguards.strategy.meeting_lp import solve_meeting_lp
from bodyguards.strategy.operator import OperatorParams, safe_operator_map
from bodyguards.strategy.return_candidates import arc_lengths, meeting_candidates, polyline, robot_candidates
from bodyguards.strategy.validation import is_int, is_real
from bodyguards.strategy.via_estimate import merge_adversaries, merge_maps, via_estimate

Point = core.Point

@dataclass(frozen=True)
class ReturnParams:
    """Settings of the return optimisation.

    How the operator reads a map (zones, clusters, holes) is its own
    :class:`~bodyguards.strategy.operator.OperatorParams`, given to :func:`optimize_return`.

    Attributes:
        spacing: arc spacing of the candidate points along both plans [m], > 0.
        max_robot_candidates: most candidates ``p'_r``, the robot's position and its last
            waypoint included, >= 2.
        max_meeting_candidates: most candidates ``p_com``, the operator's temporary goal
            included, >= 1.
        margin: candidates this close to the best objective are equally good; of those the
            latest departure wins [s], >= 0.
    """

    spacing: float = 2.0
    max_robot_candidates: int = 8
    max_meeting_candidates: int = 8
    margin: float = 5.0

    def __post_init__(self) -> None:
        if not (is_real(self.spacing) and math.isfinite(self.spacing) and self.spacing > 0):
            raise ValueError(f"spacing: must be a finite number > 0, got {self.spacing!r}")
        if not (is_real(self.margin) and math.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"margin: must be a finite number >= 0, got {self.margin!r}")
        for name, lowest in (("max_robot_candidates", 2), ("max_meeting_candidates", 1)):
            value = getattr(self, name)
            if not (is_int(value) and value >= lowest):
                raise ValueError(f"{name}: must be an integer >= {lowest}, got {value!r}")


@dataclass(frozen=True)
class ReturnPlan:
    """The best return event: the solution of ``eq:sub-problem``.

    The robot follows its plan up to ``robot_waypoint``, then the shortest path on its map to
    ``meeting_point`` (``eq:robot-plan``), and exchanges information there at ``meeting_time``.

    Attributes:
        robot_index: index of ``p'_r`` in ``[robot_position, *robot_path]``: 0 is the robot's
            current position, ``k >= 1`` is ``robot_path[k - 1]``.
        robot_waypoint: ``p'_r`` [m].
        meeting_point: ``p_com`` [m], on the operator's estimated plan.
        meeting_time: ``t_com`` [s].
        wait_time: ``t_w`` [s], > 0 only when ``meeting_point`` is the operator's temporary goal.
        objective: ``t_com + chi_after(p_com) / v_h``, the operator's estimated arrival time at
            ``p_G`` after the exchange [s].
    """

    robot_index: int
    robot_waypoint: Point
    meeting_point: Point
    meeting_time: float
    wait_time: float
    objective: float


@dataclass(frozen=True)
class ReturnDecision:
    """Whether returning pays, and the best return.

    Attributes:
        best: the best plan; None when no candidate pair is feasible with a finite objective.
        baseline: the operator's estimated arrival time at ``p_G`` when the robot first finishes
            its plan, then meets the operator at its temporary goal [s]; inf when that cannot be.
        lp_solves: LPs solved.
        margin: the margin the decision used [s].
        news_moves: the robot's map would move the operator on from its temporary goal
            (``eq:temporary-h-goal`` on ``M-bar'_h`` gives another goal).
        leaves_plan: the best plan leaves the robot's plan before its end (or the plan is empty).
    """

    best: Optional[ReturnPlan]
    baseline: float
    lp_solves: int
    margin: float
    news_moves: bool = True
    leaves_plan: bool = True

    @property
    def should_return(self) -> bool:
        """True when the robot's news moves the operator and the robot should commit to the best
        plan now: it leaves the plan before its end, it beats ``baseline`` by more than
        ``margin``, or the operator would wait for it. Only a plan that keeps the operator
        walking may be put off to the next decision: putting off one that makes it wait
        would, leg after leg, keep it waiting for good."""
        if self.best is None or not self.news_moves:
            return False
        return self.leaves_plan or self.best.objective < self.baseline - self.margin or self.best.wait_time > 0


def optimize_return(
    t: float,
    robot_position: Point,
    robot_path: Sequence[Point],
    robot_nav: core.GridMap,
    robot_view: core.GridMap,
    robot_adversaries: Sequence[core.Adversary],
    operator_position: Point,
    operator_path: Sequence[Point],
    operator_view: core.GridMap,
    operator_adversaries: Sequence[core.Adversary],
    goal: Point,
    v_r: float,
    v_h: float,
    params: ReturnParams = ReturnParams(),
    operator: Optional[OperatorParams] = None,
) -> ReturnDecision:
    """Solve ``eq:sub-problem`` over candidate pairs and compare with not returning.

    After the exchange the operator holds ``M'_h = merge_maps(operator_view, robot_view)`` and
    the union of both adversary lists; ``M-bar'_h`` is ``eq:map-update`` of it (small unknown
    holes filled first). ``chi_after(p)`` is the operator's estimated distance from ``p`` to
    ``p_G`` on ``M-bar'_h``: the known-free distance when ``p_G`` is known free and reachable,
    else ``min_f d(p, f) + g(f, p_G)`` over its frontiers (``def:via-distance``,
    ``eq:temporary-h-goal``). The operator cannot go past ``p_g-hat`` without news: it waits
    there. So not returning now means the robot finishes its plan and meets the operator at
    ``p_g-hat`` then (``baseline``, the candidate of the plan's last waypoint); the decision is
    whether leaving the plan earlier makes the operator arrive sooner.

    Candidates ``p_com`` lie every ``params.spacing`` metres along the operator plan (at most
    ``params.max_meeting_candidates``, ``p_g-hat`` always among them; only there may the operator
    wait). Candidates ``p'_r`` are the robot's position and the first waypoint past every
    ``params.spacing`` metres of its plan (at most ``params.max_robot_candidates``, the last
    waypoint always among them). The robot's travel is its plan's arc to ``p'_r`` plus the
    unknown-as-free distance on ``robot_nav`` from ``p'_r`` to ``p_com``. Pairs with infinite
    travel or infinite ``chi_after(p_com)`` are skipped without an LP. Pairs within
    ``params.margin`` of the best objective are equally good: the latest ``p'_r`` wins, then the
    latest ``p_com``. The robot should return (``should_return``, following ``eq:robot-plan``'s
    HybPlan) when its map would move the operator on from ``p_g-hat`` and that plan cannot wait
    for the next decision: its ``p'_r`` is before the plan's last waypoint (or the plan is
    empty), it beats the baseline by more than ``margin``, or the operator waits for it.

    Args:
        t: current time [s].
        robot_position: ``p_r`` [m].
        robot_path: the robot's remaining plan ``Gamma_r``, waypoints after ``p_r`` [m].
        robot_nav: the robot's occupancy map ``M_r``, for its own travel.
        robot_view: the robot's map as far as adversaries go (uncleared space unknown).
        robot_adversaries: adversaries the robot knows.
        operator_position: ``p_h`` [m], as the robot estimates it.
        operator_path: the operator's estimated remaining plan ``Gamma_h`` after ``p_h``; its
            last point is the temporary goal ``p_g-hat``. Empty: the operator waits at ``p_h``.
        operator_view: the robot's estimate of the operator's map (same geometry as ``robot_view``).
        operator_adversaries: the adversaries the operator knows, as the robot estimates them.
        goal: the target ``p_G`` [m].
        v_r: robot speed [m/s], > 0.
        v_h: operator speed [m/s], > 0.
        params: settings.
        operator: how the operator reads a map (the operator strategy's own parameters;
            default ``OperatorParams()``).

    Returns:
        The decision; ``should_return`` tells whether the best plan is worth it.

    Raises:
        ValueError: naming the argument, for bad speeds, points, maps or params.
    """
    if not isinstance(params, ReturnParams):
        raise ValueError(f"params: expected ReturnParams, got {type(params).__name__}")
    operator = OperatorParams() if operator is None else operator
    if not isinstance(operator, OperatorParams):
        raise ValueError(f"operator: expected OperatorParams, got {type(operator).__name__}")
    if not (is_real(t) and math.isfinite(t)):
        raise ValueError(f"t: must be a finite time [s], got {t!r}")
    for name, speed in (("v_r", v_r), ("v_h", v_h)):
        if not (is_real(speed) and math.isfinite(speed) and speed > 0):
            raise ValueError(f"{name}: must be a finite speed > 0 [m/s], got {speed!r}")
    robot_pts = polyline(robot_position, robot_path, "robot_path")
    operator_pts = polyline(operator_position, operator_path, "operator_path")
    merged = merge_maps(operator_view, robot_view)

    before = safe_operator_map(operator_view, list(operator_adversaries), operator).grid
    after = via_estimate(merged, merge_adversaries(operator_adversaries, robot_adversaries), goal,
                         operator)

    operator_arcs = arc_lengths(operator_pts)
    temporary_goal = (float(operator_pts[-1][0]), float(operator_pts[-1][1]))
    news_moves = after.moves_from(temporary_goal)

    robot_arcs = arc_lengths(robot_pts)
    robot_idx = robot_candidates(robot_arcs, params.spacing, params.max_robot_candidates)
    robot_cells = [robot_nav.cell_of((float(robot_pts[k][0]), float(robot_pts[k][1])), "robot_path")
                   for k in robot_idx]
    meetings = meeting_candidates(operator_pts, operator_arcs, params.spacing, params.max_meeting_candidates,
                                   before.known_free(), before)
    targets = np.array(robot_cells, dtype=np.int32).reshape(-1, 2)
    last_meeting = len(meetings) - 1
    last_robot = len(robot_idx) - 1

    # One chi_after and one robot distance field per distinct p_com cell.
    cache = {}
    per_meeting = []
    for point, _ in meetings:
        cell = after.safe.cell_of(point, "operator_path")
        if cell not in cache:
            chi = after.chi(point)
            travel = None
            if math.isfinite(chi):
                # Wanted at the robot's candidate cells only: a search stopped once they are settled.
                travel = core.distances_to(robot_nav, point, targets, core.Traversal.UNKNOWN_FREE)
            cache[cell] = (chi, travel)
        per_meeting.append(cache[cell])

    solver = pywraplp.Solver.CreateSolver("GLOP")
    if solver is None:
        raise RuntimeError("OR-Tools: the GLOP solver is unavailable")
    solved: List[Tuple[int, int, ReturnPlan]] = []
    baseline = math.inf
    solves = 0
    for i, k in enumerate(robot_idx):
        for j, (point, arc) in enumerate(meetings):
            chi, travel = per_meeting[j]
            if travel is None:
                continue
            robot_travel = float(robot_arcs[k]) + float(travel[i])
            if not math.isfinite(robot_travel):
                continue
            solves += 1
            solution = solve_meeting_lp(t, arc, v_h, robot_travel, v_r, j == last_meeting, solver)
            if solution is None:
                continue
            t_com, t_w = solution
            waypoint = (float(robot_pts[k][0]), float(robot_pts[k][1]))
            solved.append((i, j, ReturnPlan(k, waypoint, point, t_com, t_w, t_com + chi / v_h)))
            if i == last_robot and j == last_meeting:
                baseline = t_com + chi / v_h
    best = None
    if solved:
        # Equally good within the margin: leave the plan as late as possible, then meet as late.
        top = min(plan.objective for _, _, plan in solved)
        i, j, best = max((entry for entry in solved if entry[2].objective <= top + params.margin),
                         key=lambda entry: (entry[0], entry[1]))
    leaves_plan = best is not None and (best.robot_index < int(robot_idx[-1]) or last_robot == 0)
    return ReturnDecision(best, baseline, solves, params.margin, news_moves, leaves_plan)
