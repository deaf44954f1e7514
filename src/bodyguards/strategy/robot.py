"""The dual-mode robot: frontier exploration (``eq:next-frontier``, ``eq:update_frontier``) and
optimised return events (``eq:sub-problem``, ``eq:robot-plan``).

The robot keeps an estimate of the operator: its position, advanced along the plan it last
heard for the time since at the operator's speed, and its map, what the robot gave it at that
exchange. Every call is a function of the time and the robot's own knowledge.
"""

from __future__ import annotations

import math
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.names import robot_index
from bodyguards.agent.strategy_api import COMING_BACK_MODES, AgentView, Plan
from bodyguards.strategy.courier import courier
from bodyguards.strategy.drive_path import drive_path
from bodyguards.strategy.frontier_cost import FrontierCost, next_frontier_costs
from bodyguards.strategy.holes import fill_unknown_holes
from bodyguards.strategy.operator import OperatorParams
from bodyguards.strategy.operator_estimate import estimate_operator, operator_waiting
from bodyguards.strategy.operator_search import back_to_start, predict_replan, search_plan
from bodyguards.strategy.returns import ReturnParams, optimize_return
from bodyguards.strategy.ring import is_predecessor
from bodyguards.strategy.ring_robot import (
    adopt_offered,
    adopt_postponed,
    can_make,
    drop_expired,
    keep_appointments,
    keeps_appointment,
    ring_gone,
    ring_meeting,
)
from bodyguards.strategy.robot_params import RobotParams
from bodyguards.strategy.route_blocker import (
    frontier_gap,
    nearest_frontier_cell,
    operator_blocker,
    unfill_blocking_pockets,
)


def _passed(plan: Plan, point: core.Point) -> bool:
    """True when ``point`` is no longer among the plan's remaining waypoints."""
    return all(math.dist(q, point) > 1e-6 for q in plan.waypoints)


def _appointment_points(robot: AgentView) -> List[core.Point]:
    return [point for point, _ in robot.appointments.values()]


# Why a robot set off to the operator (``memory["return_rule"]``, ``summary.json``'s
# ``return_events_by_rule``): the return optimisation, the fallback for a waiting operator, a
# robot with nothing left to explore, or a search once the estimate found nobody
# (``operator_search.SEARCH``).
RETURN_BY_OPTIMISATION = "optimisation"
RETURN_BY_NEWS = "news"
RETURN_WHEN_IDLE = "idle"


class BodyGuardsRobot:
    """Plans one robot: explore the frontier that helps the operator most, return when it pays."""

    def __init__(self, params: Optional[RobotParams] = None, return_params: Optional[ReturnParams] = None,
                 operator: Optional[OperatorParams] = None):
        """A planner for every robot of a team.

        Args:
            params: the robot strategy's own parameters.
            return_params: the return optimisation's.
            operator: the operator strategy's parameters: the robots model its safe map with them
                (give the strategy's own, so the model is the operator).
        """
        self.params = params or RobotParams()
        self.return_params = return_params or ReturnParams()
        self.operator_params = operator or OperatorParams()

    # ---- bookkeeping ---------------------------------------------------------------
    def _note_contact(self, robot: AgentView) -> bool:
        """Remembers what the operator was given at a new exchange; True if one happened."""
        mem = robot.memory
        if mem.get("contact") == robot.last_operator_contact:
            return False
        mem["contact"] = robot.last_operator_contact
        recorded = robot.shared_view is not None
        mem["shared_version"] = robot.shared_version if recorded else robot.knowledge.version
        if robot.last_operator_contact > 0 or robot.operator_news is not None:
            mem["operator_view"] = robot.shared_view if recorded else robot.knowledge.risk_view()
            mem["operator_adversaries"] = robot.knowledge.adversary_list()
        return True

    @staticmethod
    def _timing(robot: AgentView, kind: str, t0: float) -> None:
        robot.memory.setdefault("timings", {}).setdefault(kind, []).append((time.perf_counter() - t0) * 1e3)

    # ---- the plan ------------------------------------------------------------------
    def plan(self, t: float, robot: AgentView) -> Plan:
        """The robot's next plan at time ``t``."""
        plan = self._plan(t, robot)
        news = robot.operator_news
        if plan.mode == "return" and plan is not robot.plan:
            robot.memory["return_news"] = news.time if news is not None else None
        return plan

    def _plan(self, t: float, robot: AgentView) -> Plan:
        contacted = self._note_contact(robot)
        mem = robot.memory
        mem.setdefault("start", robot.position)
        plan = robot.plan
        news = robot.operator_news
        if plan.mode in COMING_BACK_MODES and not contacted and plan.target not in _appointment_points(robot):
            if plan.mode == "return" and courier(t, robot, self.params) is not None:
                # A peer beside it carries the same news to the operator: explore on instead.
                mem["next_return_check"] = t + self.params.return_period
                return self._explore(t, robot)
            if plan.waypoints:
                return plan
            if news is not None and mem.get("return_news", news.time) != news.time:
                # E15: nobody here, but a peer brought newer news of the operator on the way:
                # decide again on that news, rather than wait here and call it stale.
                mem["next_return_check"] = -math.inf
                mem.pop("checked_version", None)
            elif t <= mem.get("meeting_time", -math.inf) + self.params.meeting_timeout:
                return Plan((), "wait", plan.target)
            elif news is not None and not predict_replan(robot, self.operator_params):
                if mem.get("stale_news") != news.time:
                    mem["stale_since"] = t
                mem["stale_news"] = news.time  # nobody came: stop chasing this news
        if self.params.ring and robot.params.robots >= 2:
            return self._ring_plan(t, robot)
        return self._maybe_return(t, robot, self._explore(t, robot))

    def _ring_plan(self, t: float, robot: AgentView) -> Plan:
        """``subsubsec:ring``: meetings with ring neighbours, their return events, adaptation."""
        mem = robot.memory
        plan = robot.plan
        n = robot.params.robots
        adopt_offered(t, robot)
        adopt_postponed(t, robot, n)
        t0 = time.perf_counter()
        tail = ring_meeting(t, robot, n, self._choose, self.params.ring_horizon, self.params.ring_contact_slack)
        if tail is not None:
            self._timing(robot, "meeting", t0)
            peer = mem["ring_peer"]
            if is_predecessor(robot.index, robot_index(peer), n, ring_gone(robot)):
                # subsubsec:integration-return-event: the predecessor, who has the latest
                # news, decides now whether to see the operator before the next meeting.
                mem["next_return_check"] = -math.inf
                return self._maybe_return(t, robot, tail, postpone=peer)
            return tail
        p = self.params
        if p.ring_operator_first and operator_waiting(robot, t):
            # E13: the operator waits at its temporary goal for news or a cleared zone: serve it
            # as without a ring; appointments wait (a peer gives up after meeting_timeout), and
            # those already past it no longer hold a return back.
            drop_expired(t, robot, p.meeting_timeout)
            return self._maybe_return(t, robot, self._explore(t, robot))
        frontier = mem.get("ring_frontier")
        if p.ring_update_frontier and plan.mode == "ring" and plan.waypoints and frontier is not None \
                and plan.target in _appointment_points(robot):
            # eq:update_frontier during the tail: the best frontier now (eq:next-frontier), if
            # it is another than the planned one, is taken as soon as going there still makes
            # the appointment. It is not checked against the partner's frontier.
            explore = self._explore(t, robot)
            if explore.target is not None and math.dist(explore.target, frontier) > p.switch_margin \
                    and can_make(robot, t, explore.target):
                mem["ring_frontier"] = None
                return self._maybe_return(t, robot, explore)
        if plan.mode == "ring" and plan.waypoints and frontier is not None and _passed(plan, frontier):
            mem["ring_frontier"] = None  # eq:update_frontier: its frontier is behind; use the slack
        elif plan.mode == "ring" and plan.waypoints and plan.target in _appointment_points(robot):
            return self._maybe_return(t, robot, plan)  # follow the tailing plan (unless its meeting was replaced)
        going = keep_appointments(t, robot, self.params.meeting_timeout)
        if going is not None:
            return going  # no time to spare: to the meeting point, or wait there
        # eq:update_frontier: the best frontier now, taken when it still makes the appointment.
        explore = self._explore(t, robot)
        if explore.target is not None and not can_make(robot, t, explore.target):
            going = keep_appointments(t, robot, self.params.meeting_timeout, spare_time_explores=False)
            if going is not None:
                return going
        return self._maybe_return(t, robot, explore)

    def _frontier_costs(self, robot: AgentView, start: core.Point, operator_position: core.Point
                        ) -> Tuple[core.GridMap, List[FrontierCost]]:
        """The cleared view (holes filled) and ``eq:next-frontier`` costs from ``start``.

        When no frontier of it is within reach, the holes are all the unknown left: they are
        unfilled again, since a small pocket in a wall line may be a doorway the sensor only
        grazed (found on ``tiny_corridor`` once detection reached as far as the sensor).
        """
        p, op = self.params, self.operator_params
        view = robot.knowledge.risk_view()
        for hole_area in (op.hole_area, 0.0):
            targets = fill_unknown_holes(view, hole_area) if hole_area > 0 else view
            if targets is not view and p.clear_blockers:
                targets = unfill_blocking_pockets(view, targets, robot.knowledge.adversary_list(), operator_position,
                                                  robot.params.goal, op.risk_range)
            costs = next_frontier_costs(targets, start, operator_position, robot.params.goal,
                                        robot.knowledge.adversary_list(), p.weights, op, nav_map=robot.knowledge.grid)
            if any(math.isfinite(c.robot_distance) for c in costs):
                break
        return targets, costs

    def _blocker(self, robot: AgentView, targets: core.GridMap, costs: List[FrontierCost],
                 operator_position: core.Point, given_up: Sequence[core.Point] = (), radius: float = 0.0
                 ) -> Tuple[Optional[FrontierCost], Optional[core.Point]]:
        """The reachable frontier whose zone first cuts the operator's best route
        (:func:`operator_blocker`), and the cell of it nearest that cut; (None, None) if none."""
        if not self.params.clear_blockers:
            return None, None
        op = self.operator_params
        blocking = operator_blocker(targets, robot.knowledge.adversary_list(), operator_position, robot.params.goal,
                                    op.risk_range, op.sample_step, op.min_cluster_size)
        reachable = [c for c in costs if math.isfinite(c.robot_distance)]
        if blocking is None or not reachable:
            return None, None
        blocker = min(reachable, key=lambda c: frontier_gap(targets, c.frontier, blocking))
        spot = nearest_frontier_cell(targets, blocker.frontier, blocking, given_up, radius)
        return (blocker, spot) if spot is not None else (None, None)

    def _choose(self, robot: AgentView, start: core.Point, avoid: List[core.Point]) -> Optional[core.Point]:
        """``eq:next-frontier`` for a robot setting off from ``start``, away from ``avoid``; the
        frontier that frees the operator (:meth:`_blocker`) first."""
        p = self.params
        estimate = estimate_operator(robot, robot.operator_news.time if robot.operator_news else 0.0)
        operator_position = estimate[0] if estimate else start
        targets, costs = self._frontier_costs(robot, start, operator_position)
        blocker, spot = self._blocker(robot, targets, costs, operator_position)
        if blocker is not None and all(math.dist(spot, q) > p.peer_radius for q in avoid):
            return spot
        for c in costs:
            rep = c.frontier.representative
            if math.isfinite(c.robot_distance) and all(math.dist(rep, q) > p.peer_radius for q in avoid):
                return rep
        return None

    def _explore(self, t: float, robot: AgentView) -> Plan:
        p = self.params
        mem = robot.memory
        nav = robot.knowledge.grid
        estimate = estimate_operator(robot, t)
        operator_position = estimate[0] if estimate else robot.position
        targets, costs = self._frontier_costs(robot, robot.position, operator_position)
        given_up: List[core.Point] = mem.setdefault("given_up", [])
        current = robot.plan
        if current.mode == "explore" and current.target is not None and math.dist(current.target, robot.position) < 0.5:
            given_up.append(current.target)  # reached, yet still a frontier: its unknown cells stay unseen
        # Robots yield only to robots of lower index: with everyone yielding to everyone,
        # two robots that meet keep swapping frontiers.
        # Plans older than peer_plan_timeout are dropped: a failed or far robot's old target
        # must not keep others away.
        peers = [plan.target for name, (heard, plan) in robot.peer_plans.items()
                 if plan.target is not None and plan.mode == "explore" and robot_index(name) < robot.index
                 and t - heard <= p.peer_plan_timeout]

        given_up_radius = 1.5 * nav.resolution  # the same or the next cell
        avoid = list(dict.fromkeys(given_up))  # each point once: a robot near its target adds it every cycle

        def given_up_on(point: core.Point) -> bool:
            return any(math.dist(point, q) <= given_up_radius for q in avoid)
        # The same test for every representative at once (cell centres: never near the radius).
        reps = np.array([c.frontier.representative for c in costs], dtype=float).reshape(1, -1, 2)
        gone = np.asarray(avoid, dtype=float).reshape(-1, 1, 2)
        rep_given_up = (np.hypot(*(reps - gone).T) <= given_up_radius).any(axis=1)

        # The operator-freeing rules: while it walks, eq:next-frontier already serves it, and
        # clearing at its feet would keep the robot beside it instead of ahead.
        freeing = not p.free_waiting_only or estimate is None or estimate[2] <= t
        blocker, blocker_spot = (self._blocker(robot, targets, costs, operator_position, avoid, given_up_radius)
                                 if freeing else (None, None))

        best = None
        best_cost = math.inf
        current_cost = math.inf
        pinned = {}
        for c, rep_gone in zip(costs, rep_given_up):
            if not math.isfinite(c.robot_distance):
                continue
            rep = c.frontier.representative
            # Next to the operator the robot heads for the frontier's nearest cell, unless it
            # has given up on that one; then for the representative, like any other frontier.
            near = nearest_frontier_cell(targets, c.frontier, operator_position) if freeing else None
            close = freeing and math.dist(near, operator_position) <= self.operator_params.risk_range + 1.0 \
                and not given_up_on(near)
            if rep_gone and not close:
                # The representative stays unseen from where the robot got to (a shadow behind a
                # rock, say), but the rest of the cluster may hold the way on: try its cell
                # nearest the robot that it has not given up on.
                other = nearest_frontier_cell(targets, c.frontier, robot.position, avoid, given_up_radius)
                if other is None:
                    continue
                pinned[id(c)] = other
            cost = c.cost if math.isfinite(c.cost) else p.weights.w1 * c.robot_distance + 1e6
            if close:
                # Its potential risk zone reaches the operator and pins it down: clear the
                # part next to the operator first.
                cost = p.weights.w1 * c.robot_distance
                pinned[id(c)] = near
            elif c is blocker:
                # Its zone cuts the operator's best route (the operator would stop there): the
                # operator's whole remaining estimate hangs on it, so only the robot's travel counts.
                cost = p.weights.w1 * c.robot_distance
                pinned[id(c)] = blocker_spot
            if any(math.dist(rep, q) <= p.peer_radius for q in peers):
                cost += p.peer_penalty
            if current.target is not None and cost < current_cost \
                    and math.dist(nearest_frontier_cell(targets, c.frontier, current.target), current.target) <= 1.5:
                current_cost = cost  # the current frontier's cluster (its cheapest, if several)
            if cost < best_cost:
                best, best_cost = c, cost
        if best is None:
            return Plan((), "idle")
        # eq:update_frontier: keep the current frontier unless the new one is clearly better.
        if current.mode == "explore" and current.waypoints and current_cost <= best_cost + p.switch_margin:
            return current
        goal = pinned.get(id(best), best.frontier.representative)
        path = core.astar(nav, robot.position, goal)
        if not path.found:
            path = core.astar(nav, robot.position, best.frontier.representative)
            goal = best.frontier.representative
        if not path.found:
            return Plan((), "idle")
        return Plan(drive_path(nav, robot.position, path.waypoints), "explore", goal)

    def _maybe_return(self, t: float, robot: AgentView, explore: Plan, postpone: Optional[str] = None) -> Plan:
        """``explore``, or a return event (``eq:sub-problem``, ``eq:robot-plan``) when it pays.

        In a ring a return must keep the robot's next appointment; only with ``postpone`` (the
        predecessor deciding at a meeting) is the meeting with that peer moved later instead,
        as ``eq:return-event`` asks.
        """
        mem = robot.memory
        news = robot.operator_news
        if news is None and explore.mode == "idle":
            return back_to_start(robot) or explore
        if news is None or "operator_view" not in mem:
            return explore
        if robot.knowledge.version == mem.get("shared_version"):
            return explore  # nothing new to tell
        if mem.get("stale_news") == news.time:
            # Nobody where the news said: explore; with nothing left to, or once the news has
            # been stale for stale_timeout, look for the operator (E14).
            searching = explore.mode == "idle" or t - mem["stale_since"] > self.params.stale_timeout
            return (search_plan(robot) or explore) if searching else explore
        if t < mem.get("next_return_check", -math.inf) and explore.mode != "idle":
            return explore
        if explore.mode != "idle" and courier(t, robot, self.params) is not None:
            return explore  # a peer beside it is already bringing the same news
        mem["next_return_check"] = t + self.params.return_period
        estimate = estimate_operator(robot, t)
        assert estimate is not None
        op_position, op_path, op_arrival = estimate
        waiting = op_arrival <= t  # the operator is at its temporary goal, waiting for news
        if (waiting or explore.mode == "idle") and mem.get("checked_version") == robot.knowledge.version:
            return explore  # already found that this knowledge does not pay a return
        mem["checked_version"] = robot.knowledge.version
        t0 = time.perf_counter()
        decision = optimize_return(
            t, robot.position, list(explore.waypoints), robot.knowledge.grid, robot.knowledge.risk_view(),
            robot.knowledge.adversary_list(), op_position, op_path, mem["operator_view"],
            mem["operator_adversaries"], robot.params.goal, robot.params.robot_speed, robot.params.operator_speed,
            self.return_params, self.operator_params,
        )
        self._timing(robot, "return_opt", t0)
        best = decision.best
        if decision.should_return:
            prefix = list(explore.waypoints[: best.robot_index])
            start = prefix[-1] if prefix else robot.position
            leg = core.astar(robot.knowledge.grid, start, best.meeting_point)
            if leg.found and keeps_appointment(robot, best.meeting_point, best.meeting_time, postpone,
                                                      self.params.late_allowance):
                mem["meeting_time"] = best.meeting_time
                mem["return_rule"] = RETURN_BY_OPTIMISATION
                return Plan(tuple(prefix) + drive_path(robot.knowledge.grid, start, leg.waypoints), "return",
                            best.meeting_point)
        if (waiting and decision.news_moves and (best is None or decision.should_return)) or explore.mode == "idle":
            # The operator waits for news that moves it, and the optimisation found no way to
            # bring it (no feasible pair, or the leg to it or the next appointment fails).
            # Bring it straight (event-triggered, as a fallback), even if that makes the robot
            # late for its next meeting: the operator comes first, and the peer, who cannot be
            # told, gives up on the meeting after its timeout. A robot with nothing left to
            # explore gives up nothing by bringing what it has, whatever it is worth.
            target = op_path[-1] if op_path else op_position
            leg = core.astar(robot.knowledge.grid, robot.position, target)
            if leg.found:
                mem["meeting_time"] = t + leg.length / robot.params.robot_speed
                mem["return_rule"] = RETURN_BY_NEWS if waiting and decision.news_moves else RETURN_WHEN_IDLE
                return Plan(drive_path(robot.knowledge.grid, robot.position, leg.waypoints), "return", target)
        return explore
