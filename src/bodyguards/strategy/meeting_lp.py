"""The LP of ``eq:sub-problem`` for one pair ``(p'_r, p_com)``: meeting time and waiting time.

Solved with OR-Tools GLOP; the model is built once per solver and re-solved with new bounds.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

from ortools.linear_solver import pywraplp

from bodyguards.strategy.validation import is_real

_T_COM = "t_com"
_T_W = "t_w"
_OPERATOR_ARRIVAL = "operator_arrival"
_ROBOT_ARRIVAL = "robot_arrival"


def _meeting_model(solver: pywraplp.Solver) -> Tuple[pywraplp.Variable, pywraplp.Variable,
                                                        pywraplp.Constraint, pywraplp.Constraint]:
    """The LP's variables and constraints in ``solver``, built when the solver is empty."""
    if solver.NumVariables() == 0 and solver.NumConstraints() == 0:
        inf = solver.infinity()
        t_com = solver.NumVar(-inf, inf, _T_COM)
        t_w = solver.NumVar(0.0, inf, _T_W)
        operator_arrival = solver.Constraint(0.0, 0.0, _OPERATOR_ARRIVAL)  # t_com - t_w = t + d / v_h
        operator_arrival.SetCoefficient(t_com, 1.0)
        operator_arrival.SetCoefficient(t_w, -1.0)
        robot_arrival = solver.Constraint(0.0, inf, _ROBOT_ARRIVAL)  # t_com >= t + chi_r / v_r
        robot_arrival.SetCoefficient(t_com, 1.0)
        solver.Objective().SetCoefficient(t_com, 1.0)
        solver.Objective().SetMinimization()
        return t_com, t_w, operator_arrival, robot_arrival
    t_com = solver.LookupVariable(_T_COM)
    t_w = solver.LookupVariable(_T_W)
    operator_arrival = solver.LookupConstraint(_OPERATOR_ARRIVAL)
    robot_arrival = solver.LookupConstraint(_ROBOT_ARRIVAL)
    if (solver.NumVariables() != 2 or solver.NumConstraints() != 2
            or any(x is None for x in (t_com, t_w, operator_arrival, robot_arrival))):
        raise ValueError("solver: expected an empty solver or one last used by solve_meeting_lp")
    return t_com, t_w, operator_arrival, robot_arrival


def solve_meeting_lp(
    t: float,
    operator_arc: float,
    v_h: float,
    robot_travel: float,
    v_r: float,
    can_wait: bool,
    solver: Optional[pywraplp.Solver] = None,
) -> Optional[Tuple[float, float]]:
    """The LP of ``eq:sub-problem`` for one pair ``(p'_r, p_com)``, solved with OR-Tools GLOP.

    Minimises ``t_com`` subject to ``t_com = t + operator_arc / v_h + t_w`` (``subeq:t_com-1``),
    ``t_com >= t + robot_travel / v_r`` (``subeq:t_com-2``), ``t_w >= 0`` (``subeq:wait-time``)
    and ``t_w = 0`` unless ``can_wait`` (``subeq:com-time``: the operator can only wait at its
    current temporary goal).

    Args:
        t: current time [s].
        operator_arc: the operator's travel to ``p_com`` along its plan [m], >= 0; inf never arrives.
        v_h: operator speed [m/s], > 0.
        robot_travel: ``chi(p_r, p'_r, p_com, M_r)``, the robot's travel to ``p_com`` [m], >= 0;
            inf never arrives.
        v_r: robot speed [m/s], > 0.
        can_wait: True when ``p_com`` is the operator's temporary goal.
        solver: a GLOP solver to reuse across calls: empty, or last used by this function. The
            model is built in it once; later calls only change bounds and re-solve. A fresh
            solver is made when None.

    Returns:
        ``(t_com, t_w)`` [s], or None when the LP is infeasible (the robot arrives after the
        operator has passed ``p_com``, or either never arrives).

    Raises:
        ValueError: naming the argument, for a non-finite ``t``, a non-positive or non-finite
            speed, a negative or NaN distance, or an unusable ``solver``.
        RuntimeError: when GLOP neither solves the LP nor proves it infeasible.
    """
    if not (is_real(t) and math.isfinite(t)):
        raise ValueError(f"t: must be a finite time [s], got {t!r}")
    for name, speed in (("v_h", v_h), ("v_r", v_r)):
        if not (is_real(speed) and math.isfinite(speed) and speed > 0):
            raise ValueError(f"{name}: must be a finite speed > 0 [m/s], got {speed!r}")
    for name, dist in (("operator_arc", operator_arc), ("robot_travel", robot_travel)):
        if not (is_real(dist) and dist >= 0):  # NaN fails too
            raise ValueError(f"{name}: must be a distance >= 0 [m], got {dist!r}")
    if math.isinf(operator_arc) or math.isinf(robot_travel):
        return None
    if solver is None:
        solver = pywraplp.Solver.CreateSolver("GLOP")
        if solver is None:
            raise RuntimeError("OR-Tools: the GLOP solver is unavailable")
    t_com, t_w, operator_arrival, robot_arrival = _meeting_model(solver)
    operator_time = float(t) + float(operator_arc) / float(v_h)
    robot_time = float(t) + float(robot_travel) / float(v_r)
    operator_arrival.SetBounds(operator_time, operator_time)
    robot_arrival.SetBounds(robot_time, solver.infinity())
    t_w.SetBounds(0.0, solver.infinity() if can_wait else 0.0)
    status = solver.Solve()
    if status == pywraplp.Solver.INFEASIBLE:
        return None
    if status != pywraplp.Solver.OPTIMAL:
        raise RuntimeError(f"GLOP: meeting LP ended with status {status}")
    wait = max(0.0, t_w.solution_value()) if can_wait else 0.0
    return t_com.solution_value(), wait
