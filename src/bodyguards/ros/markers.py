"""RViz markers: risk discs, points, paths, labels and communication links."""

from __future__ import annotations

from typing import Dict, Iterable, Sequence, Tuple

from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from bodyguards import core
from bodyguards.ros.convert import point_msg, stamp_of

Color = Tuple[float, float, float, float]
RED: Color = (0.9, 0.1, 0.1, 0.35)
GREEN: Color = (0.1, 0.8, 0.2, 0.9)
BLUE: Color = (0.1, 0.4, 0.9, 0.9)
ORANGE: Color = (1.0, 0.55, 0.0, 0.9)
GREY: Color = (0.5, 0.5, 0.5, 0.6)
MODE_COLORS: Dict[str, Color] = {"explore": BLUE, "return": ORANGE, "ring": GREEN, "wait": GREY, "idle": GREY,
                                 "move": GREEN}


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


def risk_discs(adversaries: Iterable[core.Adversary], frame: str, t: float, ns: str = "risk") -> list:
    """A flat translucent disc of radius ``risk_range`` and a dot at each adversary."""
    out = []
    for k, a in enumerate(adversaries):
        disc = _marker(ns, 2 * k, Marker.CYLINDER, frame, t, RED)
        disc.pose.position = point_msg(a.position)
        disc.scale.x = disc.scale.y = 2.0 * a.risk_range
        disc.scale.z = 0.02
        dot = _marker(ns, 2 * k + 1, Marker.SPHERE, frame, t, (0.8, 0.0, 0.0, 1.0))
        dot.pose.position = point_msg(a.position)
        dot.scale.x = dot.scale.y = dot.scale.z = 0.4
        out += [disc, dot]
    return out


def points(ns: str, points_m: Sequence[core.Point], frame: str, t: float, color: Color, size: float = 0.3,
           mid: int = 0) -> Marker:
    """Spheres at ``points_m`` [m]."""
    m = _marker(ns, mid, Marker.SPHERE_LIST, frame, t, color)
    m.scale.x = m.scale.y = m.scale.z = size
    m.points = [point_msg(p) for p in points_m]
    return m


def line(ns: str, points_m: Sequence[core.Point], frame: str, t: float, color: Color, width: float = 0.08,
         mid: int = 0) -> Marker:
    """A polyline through ``points_m`` [m]."""
    m = _marker(ns, mid, Marker.LINE_STRIP, frame, t, color)
    m.scale.x = width
    m.points = [point_msg(p) for p in points_m]
    return m


def label(ns: str, text: str, at: core.Point, frame: str, t: float, color: Color = (1, 1, 1, 1),
          mid: int = 0) -> Marker:
    """Text above ``at`` [m]."""
    m = _marker(ns, mid, Marker.TEXT_VIEW_FACING, frame, t, color)
    m.pose.position = point_msg(at)
    m.pose.position.z = 1.0
    m.scale.z = 0.5
    m.text = text
    return m


def links(segments: Sequence[Tuple[core.Point, core.Point, bool]], frame: str, t: float) -> Marker:
    """Communication links: green where ``eq:com`` holds, faint red where it does not."""
    m = _marker("links", 0, Marker.LINE_LIST, frame, t, GREEN)
    m.scale.x = 0.06
    for a, b, connected in segments:
        color = ColorRGBA(*(GREEN if connected else (0.9, 0.2, 0.2, 0.25)))
        m.points += [point_msg(a), point_msg(b)]
        m.colors += [color, color]
    return m


def array(markers: Iterable[Marker], frame: str) -> MarkerArray:
    """A MarkerArray that replaces everything its publisher showed before."""
    return MarkerArray(markers=[clear_all(frame), *markers])
