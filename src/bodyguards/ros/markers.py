"""RViz markers: risk discs, points, paths, labels and communication links.

Every builder returns a marker that passes rviz 1.14's checks for its type
(:mod:`bodyguards.ros.marker_rules`), or ``None`` when there is nothing valid to draw (a
polyline through fewer than two points, a list of no points, a disc of no radius); ``array``
leaves the ``None`` out. ``robot_markers``, ``operator_markers`` and ``link_markers`` are what
robot_node, operator_node and comm_relay publish.
"""

from __future__ import annotations

import math
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from bodyguards import core
from bodyguards.agent.strategy_api import AgentView
from bodyguards.ros.convert import point_msg, stamp_of

Color = Tuple[float, float, float, float]
RED: Color = (0.9, 0.1, 0.1, 0.35)
GREEN: Color = (0.1, 0.8, 0.2, 0.9)
BLUE: Color = (0.1, 0.4, 0.9, 0.9)
ORANGE: Color = (1.0, 0.55, 0.0, 0.9)
GREY: Color = (0.5, 0.5, 0.5, 0.6)
WHITE: Color = (1.0, 1.0, 1.0, 1.0)
GOLD: Color = (1.0, 0.85, 0.0, 1.0)
CYAN: Color = (0.2, 0.9, 0.9, 0.9)
MODE_COLORS: Dict[str, Color] = {"explore": BLUE, "return": ORANGE, "ring": GREEN, "wait": GREY, "idle": GREY,
                                 "move": GREEN, "failed": (0.6, 0.1, 0.1, 0.9)}
#: Which namespace a robot's plan target is drawn in, by mode.
TARGET_NAMESPACES: Dict[str, str] = {"return": "return_point", "ring": "meeting_point", "wait": "meeting_point"}
FRONTIER_MIN_CLUSTER = 3  # [cells] smaller frontier clusters are not drawn
FRONTIER_SIZE = 0.4  # [m] diameter of a frontier's dot
BODY_DIAMETER = 0.7  # [m] the disc drawn at a robot or the operator
LABEL_OFFSET = 0.8  # [m] labels sit this far north of their agent
LABEL_HEIGHT = 0.7  # [m] height of a label's letters


def _finite(p: core.Point) -> bool:
    return all(math.isfinite(float(v)) for v in p)


def _marker(ns: str, mid: int, kind: int, frame: str, t: float, color: Color) -> Marker:
    m = Marker()
    m.header.frame_id = frame
    m.header.stamp = stamp_of(t)
    m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = ColorRGBA(*color)
    return m


def clear_all(frame: str) -> Marker:
    """A marker that deletes every earlier one of the publisher (start of a refreshed array)."""
    m = Marker()
    m.header.frame_id = frame
    m.action = Marker.DELETEALL
    return m


def risk_discs(adversaries: Iterable[core.Adversary], frame: str, t: float, ns: str = "risk") -> List[Marker]:
    """A flat translucent disc of radius ``risk_range`` and a dot at each adversary.

    An adversary with no finite position or no positive finite range draws nothing.
    """
    out = []
    for k, a in enumerate(adversaries):
        if not (_finite(a.position) and math.isfinite(a.risk_range) and a.risk_range > 0):
            continue
        disc = _marker(ns, 2 * k, Marker.CYLINDER, frame, t, RED)
        disc.pose.position = point_msg(a.position)
        disc.scale.x = disc.scale.y = 2.0 * a.risk_range
        disc.scale.z = 0.02
        dot = _marker(ns, 2 * k + 1, Marker.SPHERE, frame, t, (0.8, 0.0, 0.0, 1.0))
        dot.pose.position = point_msg(a.position)
        dot.scale.x = dot.scale.y = dot.scale.z = 0.4
        out += [disc, dot]
    return out


def body(ns: str, at: core.Point, frame: str, t: float, color: Color, mid: int = 0) -> Optional[Marker]:
    """A flat disc of ``BODY_DIAMETER`` at ``at`` [m]: where an agent is; None if ``at`` is not finite."""
    if not _finite(at):
        return None
    m = _marker(ns, mid, Marker.CYLINDER, frame, t, color)
    m.pose.position = point_msg(at)
    m.scale.x = m.scale.y = BODY_DIAMETER
    m.scale.z = 0.05
    return m


def points(ns: str, points_m: Sequence[core.Point], frame: str, t: float, color: Color, size: float = 0.3,
           mid: int = 0) -> Optional[Marker]:
    """Spheres at the finite ones of ``points_m`` [m]; None if there are none."""
    kept = [point_msg(p) for p in points_m if _finite(p)]
    if not kept:
        return None
    m = _marker(ns, mid, Marker.SPHERE_LIST, frame, t, color)
    m.scale.x = m.scale.y = m.scale.z = size
    m.points = kept
    return m


def line(ns: str, points_m: Sequence[core.Point], frame: str, t: float, color: Color, width: float = 0.08,
         mid: int = 0) -> Optional[Marker]:
    """A polyline through the finite ones of ``points_m`` [m]; None if fewer than two."""
    kept = [point_msg(p) for p in points_m if _finite(p)]
    if len(kept) < 2:
        return None
    m = _marker(ns, mid, Marker.LINE_STRIP, frame, t, color)
    m.scale.x = width
    m.points = kept
    return m


def label(ns: str, text: str, at: core.Point, frame: str, t: float, color: Color = WHITE,
          mid: int = 0) -> Optional[Marker]:
    """Text just north of ``at`` [m] (clear of the agent's disc); None if the text is blank or ``at`` is not finite."""
    if not text.strip() or not _finite(at):
        return None
    m = _marker(ns, mid, Marker.TEXT_VIEW_FACING, frame, t, color)
    m.pose.position = point_msg((at[0], at[1] + LABEL_OFFSET))
    m.pose.position.z = 1.0
    m.scale.z = LABEL_HEIGHT
    m.text = text
    return m


def links(segments: Sequence[Tuple[core.Point, core.Point, bool]], frame: str, t: float) -> Optional[Marker]:
    """Communication links: green where ``eq:com`` holds, faint red where it does not; None if none."""
    kept = [(a, b, connected) for a, b, connected in segments if _finite(a) and _finite(b)]
    if not kept:
        return None
    m = _marker("links", 0, Marker.LINE_LIST, frame, t, GREEN)
    m.scale.x = 0.06
    for a, b, connected in kept:
        color = ColorRGBA(*(GREEN if connected else (0.9, 0.2, 0.2, 0.25)))
        m.points += [point_msg(a), point_msg(b)]
        m.colors += [color, color]
    return m


def array(markers: Iterable[Optional[Marker]], frame: str) -> MarkerArray:
    """A MarkerArray that replaces everything its publisher showed before (``None`` entries left out)."""
    return MarkerArray(markers=[clear_all(frame), *(m for m in markers if m is not None)])


# ---- what the nodes publish ---------------------------------------------------------------------
def robot_markers(name: str, view: AgentView, frame: str, t: float) -> MarkerArray:
    """robot_node's ``markers``: the robot, its mode, plan, target, frontiers and known risk discs.

    Args:
        name: the robot's name (its label).
        view: the robot's runtime view (any state: no plan yet, a one-point plan, failed, ...).
        frame: the robot's map frame.
        t: stamp [s].
    """
    plan = view.plan
    color = MODE_COLORS.get(plan.mode, GREY)
    out: List[Optional[Marker]] = [
        body("robot", view.position, frame, t, color),
        label("mode", f"{name}: {plan.mode}", view.position, frame, t, color),
        line("plan", [view.position, *plan.waypoints], frame, t, color),
    ]
    if plan.target is not None:
        out.append(points(TARGET_NAMESPACES.get(plan.mode, "target"), [plan.target], frame, t, color, size=0.5))
    reps = [f.representative for f in core.frontiers(view.knowledge.risk_view(), min_cluster_size=FRONTIER_MIN_CLUSTER)]
    out.append(points("frontiers", reps, frame, t, CYAN, size=FRONTIER_SIZE))
    out += risk_discs(view.knowledge.adversary_list(), frame, t)
    return array(out, frame)


def operator_markers(view: AgentView, frame: str, t: float) -> MarkerArray:
    """operator_node's ``markers``: the operator, the goal, the temporary goal, the safe path, risk discs.

    Args:
        view: the operator's runtime view (any state: no plan yet, waiting, a one-point path, ...).
        frame: the operator's map frame.
        t: stamp [s].
    """
    plan = view.plan
    out: List[Optional[Marker]] = list(risk_discs(view.knowledge.adversary_list(), frame, t))
    out.append(body("operator", view.position, frame, t, WHITE))
    out.append(points("goal", [view.params.goal], frame, t, GOLD, size=0.6))
    if plan.target is not None:
        out.append(points("temporary_goal", [plan.target], frame, t, GREEN, size=0.5))
    out.append(line("safe_path", [view.position, *plan.waypoints], frame, t, GREEN, width=0.12))
    out.append(label("mode", f"operator: {plan.mode}", view.position, frame, t))
    return array(out, frame)


def link_markers(segments: Sequence[Tuple[core.Point, core.Point, bool]], frame: str, t: float) -> MarkerArray:
    """comm_relay's ``comm/link_markers``: one line per pair of agents whose places are known."""
    return array([links(segments, frame, t)], frame)
