"""A robot's side of the ring protocol: planned meetings with its two ring neighbours.

When a robot is in contact with a ring neighbour whose appointment is due, that is within
``contact_slack`` of its time (E16: the contact is the meeting), or who has none with it yet,
both plan the same next meeting from the same merged knowledge: one frontier
each by ``eq:next-frontier`` (robot ``i`` first, from the place of its other appointment,
then ``j`` avoiding ``i``'s), and the meeting point of ``eq:meeting-point`` on the path
between them; each then follows its tailing plan (``eq:tailing-plan``). A robot waits at a
meeting point until the planned time plus a timeout; a neighbour that does not come is given
up on and marked gone (``memory["ring_gone"]``), and the robot's ring closes around it: the
gone robot's other neighbour becomes its neighbour. Fresh news of a gone robot brings it
back: a late robot is not a dead one. The two neighbours of a failed robot give up on it at
different times; a robot in contact with a peer that holds an appointment with it takes it on
(``adopt_offered``), so that a meeting one side planned is never one the other side ignores.
"""

from __future__ import annotations

import math
from typing import Callable, FrozenSet, List, Optional, Tuple

from bodyguards import core
from bodyguards.agent.names import robot_index, robot_name
from bodyguards.agent.strategy_api import AgentView, Plan
from bodyguards.strategy.drive_path import drive_path
from bodyguards.strategy.ring import is_predecessor, plan_ring_meeting, ring_neighbours

Chooser = Callable[[AgentView, core.Point, List[core.Point]], Optional[core.Point]]
Appointment = Tuple[core.Point, float]

RECENT = 2.5  # [s] news this fresh means the two are meeting now
SPARE = 10.0  # [s] a robot this far ahead of its appointment explores meanwhile
GONE = "ring_gone"  # memory key: peer name -> time it was given up on [s]


def ring_gone(robot: AgentView) -> FrozenSet[int]:
    """The robots left out of this robot's ring: those it gave up on and has not heard from since.

    Marks (``memory["ring_gone"]``, set by ``keep_appointments``) are dropped here as soon as
    news of the robot is later than the mark.
    """
    marks = robot.memory.get(GONE)
    if not marks:
        return frozenset()
    for name in [n for n, when in marks.items() if n in robot.peers and robot.peers[n].time > when]:
        del marks[name]
    return frozenset(robot_index(name) for name in marks)


def _leg_time(robot: AgentView, start: core.Point, goal: core.Point) -> float:
    path = core.astar(robot.knowledge.grid, start, goal)
    return path.length / robot.params.robot_speed if path.found else math.inf


def _start_of(appointments: dict, exclude: str, position: core.Point, t: float) -> Tuple[core.Point, float]:
    """Where and when a robot is free to explore: after its other upcoming appointment."""
    others = [(when, point) for peer, (point, when) in appointments.items() if peer != exclude and when > t]
    if not others:
        return position, t
    when, point = min(others)
    return point, when


def ring_meeting(t: float, robot: AgentView, robots: int, choose: Chooser, horizon: float = 0.0,
                 contact_slack: float = 0.0) -> Optional[Plan]:
    """A new tailing plan if a planned meeting with a ring neighbour takes place now.

    Args:
        t: now [s].
        robot: the robot's view; its ``appointments`` are updated.
        robots: robots in the team.
        choose: picks a frontier for a robot setting off from a point, avoiding a list of
            points (others' frontiers); None if none.
        horizon: the next meeting is at least this far ahead [s], >= 0. The time beyond the
            tailing plan is spare: the robots explore meanwhile (``eq:update_frontier``), and
            two robots whose frontiers lie close together do not meet again every few
            seconds.
        contact_slack: a neighbour in contact at most this long before the appointment with
            it [s] holds the meeting now (E16); < ``horizon``, or two robots in contact would
            plan again at every call.
    """
    me = robot.index
    gone = ring_gone(robot)
    for j in ring_neighbours(me, robots, gone):
        name = robot_name(j)
        peer = robot.peers.get(name)
        if name not in robot.contacts or peer is None or t - peer.time > RECENT:
            continue
        appointment = robot.appointments.get(name)
        if appointment is not None and appointment[1] > t + contact_slack:
            continue  # already planned at this contact, or not yet due
        first, second = (robot, peer) if is_predecessor(me, j, robots, gone) else (peer, robot)
        first_name = robot.name if first is robot else name
        second_name = name if first is robot else robot.name
        first_apps = robot.appointments if first is robot else peer.appointments
        second_apps = peer.appointments if first is robot else robot.appointments
        start_1, free_1 = _start_of(first_apps, second_name, first.position, t)
        start_2, free_2 = _start_of(second_apps, first_name, second.position, t)
        f1 = choose(robot, start_1, [])
        f2 = choose(robot, start_2, [f1] if f1 is not None else [])
        if f1 is None or f2 is None:
            continue
        ring = plan_ring_meeting(t, robot.knowledge.grid, start_1, start_2, f1, f2, robot.params.robot_speed,
                                 delay_i=free_1 - t, delay_j=free_2 - t)
        if ring is None:
            continue
        robot.appointments[name] = (ring.meeting.point, max(ring.meeting.time, t + horizon))
        robot.memory["ring_peer"] = name
        robot.memory["ring_frontier"] = ring.frontier_i if first is robot else ring.frontier_j
        mine = ring.tail_i if first is robot else ring.tail_j
        my_start = start_1 if first is robot else start_2
        lead = () if my_start == robot.position else _lead(robot, my_start)
        return Plan(tuple(lead) + tuple(mine), "ring", ring.meeting.point)
    return None


def _offer(t: float, robot: AgentView, name: str) -> Optional[Appointment]:
    """The appointment with this robot that peer ``name`` held when last heard, if within ``RECENT``."""
    peer = robot.peers.get(name)
    if peer is None or t - peer.time > RECENT:
        return None
    return peer.appointments.get(robot.name)


def adopt_postponed(t: float, robot: AgentView, robots: int) -> None:
    """Takes on a meeting time that the predecessor postponed for its return (``eq:return-event``).

    The predecessor decides at the meeting whether to see the operator before the next one
    and, if so, moves their meeting later; its successor learns the new time from the
    predecessor's appointments in their exchanges while they are still in contact.
    """
    gone = ring_gone(robot)
    for j in ring_neighbours(robot.index, robots, gone):
        name = robot_name(j)
        mine, theirs = robot.appointments.get(name), _offer(t, robot, name)
        if mine is None or theirs is None or not is_predecessor(j, robot.index, robots, gone):
            continue
        if math.dist(theirs[0], mine[0]) < 1.0 and theirs[1] > mine[1]:
            robot.appointments[name] = theirs


def adopt_offered(t: float, robot: AgentView) -> None:
    """Takes on the upcoming appointment a peer in contact holds with this robot, if it differs.

    The neighbours of a failed robot give up on it at different times, so one may plan a
    meeting with a robot that does not count it as a neighbour yet, or both may plan at
    different exchanges. The robot takes the peer's appointment when it has none with that
    peer, or when the peer's is later (by time, then point) than its own: both sides end with
    the same one, the later of the two, which is also the postponed one of ``eq:return-event``.
    """
    for name in sorted(robot.contacts):
        theirs, mine = _offer(t, robot, name), robot.appointments.get(name)
        if theirs is not None and theirs[1] > t and (mine is None or (theirs[1], theirs[0]) > (mine[1], mine[0])):
            robot.appointments[name] = theirs


def next_appointment(robot: AgentView) -> Optional[Tuple[str, core.Point, float]]:
    """The earliest appointment: (peer name, point [m], time [s]), or None."""
    if not robot.appointments:
        return None
    name, (point, when) = min(robot.appointments.items(), key=lambda kv: kv[1][1])
    return name, point, when


def _lead(robot: AgentView, point: core.Point) -> Tuple[core.Point, ...]:
    path = core.astar(robot.knowledge.grid, robot.position, point)
    return drive_path(robot.knowledge.grid, robot.position, path.waypoints) if path.found else ()


def drop_expired(t: float, robot: AgentView, timeout: float) -> None:
    """Drops appointments more than ``timeout`` [s] past their time and marks their peers gone."""
    for name, (_, when) in list(robot.appointments.items()):
        if t > when + timeout:
            del robot.appointments[name]  # the neighbour did not come: give up on it
            robot.memory.setdefault(GONE, {})[name] = t


def keep_appointments(t: float, robot: AgentView, timeout: float, spare_time_explores: bool = True
                      ) -> Optional[Plan]:
    """The plan towards the earliest appointment when it is time to go, or waiting there.

    Appointments more than ``timeout`` past their time are dropped and their peers marked gone
    (``ring_gone``): the ring closes around them.

    Args:
        t: now [s].
        robot: the robot's view; expired appointments are removed from it, their peers marked gone.
        timeout: how long past an appointment's time the robot waits [s].
        spare_time_explores: with time to spare before the appointment, return None so that
            the robot explores meanwhile (``eq:update_frontier``); False to go (or wait) anyway.
    """
    drop_expired(t, robot, timeout)
    if not robot.appointments:
        return None
    name, (point, when) = min(robot.appointments.items(), key=lambda kv: kv[1][1])
    here = math.dist(point, robot.position) < 1.0
    travel = 0.0 if here else _leg_time(robot, robot.position, point)
    if spare_time_explores and t + travel + SPARE < when:
        return None  # time to spare: explore meanwhile
    if here:
        return Plan((), "wait", point)
    path = core.astar(robot.knowledge.grid, robot.position, point)
    if not path.found:
        del robot.appointments[name]
        return None
    return Plan(drive_path(robot.knowledge.grid, robot.position, path.waypoints), "ring", point)


def can_make(robot: AgentView, t: float, via: core.Point) -> bool:
    """``eq:update_frontier``: True when going to ``via`` still makes the next appointment."""
    if not robot.appointments:
        return True
    point, when = min(robot.appointments.values(), key=lambda v: v[1])
    return t + _leg_time(robot, robot.position, via) + _leg_time(robot, via, point) <= when


def keeps_appointment(robot: AgentView, point: core.Point, when: float, postpone: Optional[str],
                      late_allowance: float) -> bool:
    """True when, after seeing the operator at ``point`` at ``when``, the next appointment holds.

    A return that makes the robot late by at most ``late_allowance`` [s] moves the appointment
    to when it can be there (its peer waits ``meeting_timeout``). With ``postpone`` naming the
    peer of the next appointment, a later return moves it too (``eq:return-event``'s updated
    meeting time).
    """
    upcoming = next_appointment(robot)
    if upcoming is None:
        return True
    peer, meeting, meeting_time = upcoming
    back = core.astar(robot.knowledge.grid, point, meeting)
    if not back.found:
        return False
    ready = when + back.length / robot.params.robot_speed
    if ready <= meeting_time:
        return True
    if peer != postpone and ready > meeting_time + late_allowance:
        return False
    robot.appointments[peer] = (meeting, ready)  # late, but within the peer's patience, or postponed
    return True
