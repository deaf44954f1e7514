"""Return events of ``eq:sub-problem``: when and where a robot goes back to the operator.

The robot searches candidate pairs ``(p'_r, p_com)``: a waypoint ``p'_r`` of its own plan
``Gamma_r`` where it leaves that plan, and a point ``p_com`` of the operator's estimated plan
``Gamma_h`` where the two meet. For each pair a two-variable LP over ``(t_com, t_w)``
(``subeq:t_com-1``..``subeq:com-time``) gives the earliest meeting time, and the pair's
objective is the operator's estimated arrival time at the target ``p_G`` once it holds the
robot's map and adversaries (``chi`` of ``def:via-distance`` on ``M-bar'_h``, via the
temporary goal ``p'_g`` of ``subeq:p_g``).

Not returning is priced as what it is (an extension, see the README): the operator walks to its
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
from bodyguards.strategy.validation import is_int, is_real

Point = core.Point

@dataclass(frozen=True)
class ReturnParams:
    """Settings of the return optimisation.

    Attributes:
        risk_range: radius of the potential risk zones of ``def:TEZ`` [m], > 0.
        sample_step: boundary sampling step of the zones [m], > 0.
        min_cluster_size: frontier clusters smaller than this are ignored, both as zone
            sources and as temporary goals [cells], >= 1.
        hole_area: unknown pockets up to this area are filled before the safe maps
            (:func:`~bodyguards.strategy.holes.fill_unknown_holes`) [m^2], >= 0.
        spacing: arc spacing of the candidate points along both plans [m], > 0.
        max_robot_candidates: most candidates ``p'_r``, the robot's position and its last
            waypoint included, >= 2.
        max_meeting_candidates: most candidates ``p_com``, the operator's temporary goal
            included, >= 1.
        margin: candidates this close to the best objective are equally good; of those the
            latest departure wins [s], >= 0.
        potential_zones: the operator's safe maps have potential risk zones (off for the
            N-PRZ baseline, whose operator ignores them).
    """

    risk_range: float = 3.0
    sample_step: float = 0.4
    min_cluster_size: int = 3
    hole_area: float = 0.3
    spacing: float = 2.0
    max_robot_candidates: int = 8
    max_meeting_candidates: int = 8
    margin: float = 5.0
    potential_zones: bool = True

    def __post_init__(self) -> None:
        for name in ("risk_range", "sample_step", "spacing"):
            value = getattr(self, name)
            if not (is_real(value) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        for name in ("hole_area", "margin"):
            value = getattr(self, name)
            if not (is_real(value) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
        for name, lowest in (("min_cluster_size", 1), ("max_robot_candidates", 2), ("max_meeting_candidates", 1)):
            value = getattr(self, name)
            if not (is_int(value) and value >= lowest):
                raise ValueError(f"{name}: must be an integer >= {lowest}, got {value!r}")

    def operator_params(self) -> OperatorParams:
        """The operator strategy's parameters as the robots model them."""
        return OperatorParams(risk_range=self.risk_range, sample_step=self.sample_step,
                              min_cluster_size=self.min_cluster_size, hole_area=self.hole_area,
                              potential_zones=self.potential_zones)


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


def merge_maps(operator_map: core.GridMap, robot_map: core.GridMap) -> core.GridMap:
    """The operator's map after an exchange: the robot's known cells, the operator's elsewhere.

    Raises:
        ValueError: when the two maps differ in shape, resolution or origin.
    """
    if operator_map.shape != robot_map.shape:
        raise ValueError(f"robot_map: shape {robot_map.shape} differs from operator_map's {operator_map.shape}")
    if operator_map.resolution != robot_map.resolution or operator_map.origin != robot_map.origin:
        raise ValueError(
            f"robot_map: geometry (resolution {robot_map.resolution}, origin {robot_map.origin}) differs from "
            f"operator_map's ({operator_map.resolution}, {operator_map.origin})"
        )
    merged = np.where(robot_map.data >= 0, robot_map.data, operator_map.data).astype(np.int8)
    return operator_map.with_data(np.ascontiguousarray(merged))


def _merge_adversaries(*groups: Sequence[core.Adversary]) -> List[core.Adversary]:
    """The union of adversary lists, first occurrence of each position kept."""
    seen = set()
    out = []
    for group in groups:
        for adversary in group:
            key = (float(adversary.position[0]), float(adversary.position[1]))
            if key not in seen:
                seen.add(key)
                out.append(adversary)
    return out


@dataclass(frozen=True)
class _Estimate:
    """What ``chi(p, p_g, p_G, M-bar)`` minimised over frontiers needs, computed once per map."""

    safe: core.GridMap
    rows: np.ndarray
    cols: np.ndarray
    goal_via: np.ndarray  # g(f, p_G) at each frontier representative [m]
    goal_cell: Tuple[int, int]
    goal_free: bool

    def chi(self, point: Point) -> float:
        """The operator's estimated distance [m] from ``point`` to ``p_G`` (inf if none)."""
        return self.best(point)[1]

    def best(self, point: Point) -> Tuple[Optional[Tuple[int, int]], float]:
        """``eq:temporary-h-goal`` from ``point``: the goal's cell or the best frontier's, and ``chi`` [m]."""
        d = core.distance_field(self.safe, point)
        if self.goal_free:
            direct = d[self.goal_cell[1], self.goal_cell[0]]
            if math.isfinite(direct):
                return self.goal_cell, float(direct)
        if self.rows.size == 0:
            return None, math.inf
        via = d[self.rows, self.cols] + self.goal_via
        k = int(np.argmin(via))
        if not math.isfinite(via[k]):
            return None, math.inf
        return (int(self.cols[k]), int(self.rows[k])), float(via[k])

    def moves_from(self, point: Point) -> bool:
        """True when an operator standing at ``point`` would head for somewhere else."""
        cell, _ = self.best(point)
        if cell is None:
            return False
        px, py = self.safe.cell_of(point, "operator_path")
        return max(abs(cell[0] - px), abs(cell[1] - py)) > 1


def _estimate(view: core.GridMap, adversaries: Sequence[core.Adversary], goal: Point,
              params: ReturnParams) -> _Estimate:
    """``M-bar`` of ``eq:map-update`` for ``view`` and the goal-side terms of ``chi``."""
    safe = safe_operator_map(view, adversaries, params.operator_params()).grid
    gx, gy = safe.cell_of(goal, "goal")
    fronts = core.frontiers(safe, min_cluster_size=params.min_cluster_size)
    reps = np.array([f.representative_cell for f in fronts], dtype=np.intp).reshape(-1, 2)
    rows, cols = reps[:, 1], reps[:, 0]
    if fronts:
        g_goal = core.distance_field(safe, goal, core.Traversal.UNKNOWN_FREE)
        goal_via = g_goal[rows, cols]
    else:
        goal_via = np.empty(0, dtype=np.float64)
    goal_free = bool(safe.known_free()[gy, gx])
    return _Estimate(safe, rows, cols, goal_via, (gx, gy), goal_free)


def _polyline(start: Point, path: Sequence[Point], name: str) -> np.ndarray:
    """``(N + 1, 2)`` array ``[start, *path]``, checked finite."""
    try:
        pts = np.array([tuple(start), *(tuple(p) for p in path)], dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of (x, y) points in metres") from None
    if not np.isfinite(pts).all():
        raise ValueError(f"{name}: points must be finite")
    return pts


def _arcs(pts: np.ndarray) -> np.ndarray:
    """Cumulative arc length [m] at each vertex of a polyline."""
    return np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))


def _spread(n: int, budget: int) -> List[int]:
    """``budget`` of ``range(n)`` spread evenly (bin centres), or all of them."""
    if n <= budget:
        return list(range(n))
    return [(2 * j + 1) * n // (2 * budget) for j in range(budget)]


def _robot_candidates(arcs: np.ndarray, spacing: float, budget: int) -> List[int]:
    """Vertex indices ``p'_r``: 0, the first vertex past each multiple of ``spacing``, the last."""
    last = arcs.size - 1
    picked = []
    for k in range(1, last):
        if math.floor(arcs[k] / spacing) > math.floor(arcs[k - 1] / spacing):
            picked.append(k)
    if last == 0:
        return [0]
    return [0] + [picked[j] for j in _spread(len(picked), budget - 2)] + [last]


def _meeting_candidates(pts: np.ndarray, arcs: np.ndarray, spacing: float, budget: int,
                        free: np.ndarray, grid: core.GridMap) -> List[Tuple[Point, float]]:
    """``(p_com, arc)`` every ``spacing`` metres along the operator plan, its end last.

    A point interpolated onto a cell the operator's safe map does not hold free (a segment
    grazing a corner) moves to the nearer end of its segment.
    """
    total = float(arcs[-1])
    samples = []
    m = 1
    while m * spacing < total - 1e-9:
        s = m * spacing
        k = int(np.searchsorted(arcs, s, side="right")) - 1
        k = min(max(k, 0), arcs.size - 2)
        seg = arcs[k + 1] - arcs[k]
        u = (s - arcs[k]) / seg if seg > 0 else 0.0
        point = pts[k] + u * (pts[k + 1] - pts[k])
        xy = (float(point[0]), float(point[1]))
        on_free = False
        if grid.contains(xy):
            cx, cy = grid.cell_of(xy)
            on_free = bool(free[cy, cx])
        if not on_free:
            j = k if u < 0.5 else k + 1
            point, s = pts[j], float(arcs[j])
        samples.append(((float(point[0]), float(point[1])), float(s)))
        m += 1
    goal = (float(pts[-1][0]), float(pts[-1][1]))
    return [samples[j] for j in _spread(len(samples), budget - 1)] + [(goal, total)]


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

    Returns:
        The decision; ``should_return`` tells whether the best plan is worth it.

    Raises:
        ValueError: naming the argument, for bad speeds, points, maps or params.
    """
    if not isinstance(params, ReturnParams):
        raise ValueError(f"params: expected ReturnParams, got {type(params).__name__}")
    if not (is_real(t) and math.isfinite(t)):
        raise ValueError(f"t: must be a finite time [s], got {t!r}")
    for name, speed in (("v_r", v_r), ("v_h", v_h)):
        if not (is_real(speed) and math.isfinite(speed) and speed > 0):
            raise ValueError(f"{name}: must be a finite speed > 0 [m/s], got {speed!r}")
    robot_pts = _polyline(robot_position, robot_path, "robot_path")
    operator_pts = _polyline(operator_position, operator_path, "operator_path")
    merged = merge_maps(operator_view, robot_view)

    before = safe_operator_map(operator_view, list(operator_adversaries), params.operator_params()).grid
    after = _estimate(merged, _merge_adversaries(operator_adversaries, robot_adversaries), goal, params)

    operator_arcs = _arcs(operator_pts)
    temporary_goal = (float(operator_pts[-1][0]), float(operator_pts[-1][1]))
    news_moves = after.moves_from(temporary_goal)

    robot_arcs = _arcs(robot_pts)
    robot_idx = _robot_candidates(robot_arcs, params.spacing, params.max_robot_candidates)
    robot_cells = [robot_nav.cell_of((float(robot_pts[k][0]), float(robot_pts[k][1])), "robot_path")
                   for k in robot_idx]
    meetings = _meeting_candidates(operator_pts, operator_arcs, params.spacing, params.max_meeting_candidates,
                                   before.known_free(), before)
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
                field = core.distance_field(robot_nav, point, core.Traversal.UNKNOWN_FREE)
                travel = np.array([field[cy, cx] for cx, cy in robot_cells], dtype=np.float64)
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
