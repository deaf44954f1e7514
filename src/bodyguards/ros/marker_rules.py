"""rviz 1.14's marker checks, restated in Python: what makes a MarkerArray display warn or fail.

rviz (``default_plugin/markers/marker_utils.cpp``) checks each ADD marker for its type and the
array as a whole before it draws anything. Any finding puts the marker's display in *Warn*;
findings at error level put it in *Error* and the marker is not drawn. These functions apply
the same rules to a message, so tests can hold every marker the nodes publish to them
without starting rviz.

Rules by type (``ADD`` only; DELETE and DELETEALL are not checked per marker):

- every type: a finite position;
- all but TEXT_VIEW_FACING and POINTS: a finite, normalised orientation (``|q|^2`` within
  1e-2 of 1; an all-zero quaternion is reported as uninitialised);
- ARROW, CUBE, CYLINDER, SPHERE, SPHERE_LIST, CUBE_LIST, TRIANGLE_LIST, MESH_RESOURCE: a finite
  scale with no zero component (ARROW: only x and y);
- LINE_STRIP, LINE_LIST: scale.x (width) non-zero, y and z zero;
- POINTS: scale.x and scale.y non-zero, z zero; TEXT_VIEW_FACING: scale.z non-zero, x and y zero;
- list and strip types: points not empty; LINE_STRIP at least two, LINE_LIST a multiple of two,
  TRIANGLE_LIST a multiple of three; ``colors`` empty or one per point (TRIANGLE_LIST: or one
  per triangle), else a finite colour with non-zero alpha;
- shape types: no points, no colours, a finite colour with non-zero alpha; ARROW 0 or 2 points;
- TEXT_VIEW_FACING: text not blank; every other type: no text;
- no mesh resource and no embedded materials except on MESH_RESOURCE, which needs a path;
- the array: no (ns, id) added twice after the last DELETEALL, no DELETEALL after an ADD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, List

from visualization_msgs.msg import Marker, MarkerArray

#: Finding levels, as rviz orders them.
INFO, WARN, ERROR = "info", "warn", "error"
QUATERNION_TOLERANCE = 1e-2  # on |q|^2 - 1, as rviz's validateQuaternions

_SHAPES = (Marker.CUBE, Marker.CYLINDER, Marker.SPHERE)
_LINES = (Marker.LINE_STRIP, Marker.LINE_LIST)
_LISTS = (Marker.SPHERE_LIST, Marker.CUBE_LIST, Marker.TRIANGLE_LIST)
_KNOWN = (Marker.ARROW, *_SHAPES, *_LINES, *_LISTS, Marker.POINTS, Marker.TEXT_VIEW_FACING,
          Marker.MESH_RESOURCE)


@dataclass(frozen=True)
class Finding:
    """One thing rviz would report about a marker or an array.

    Attributes:
        level: ``INFO``, ``WARN`` or ``ERROR`` (error: the marker is not drawn).
        where: ``"ns/id"`` of the marker, or ``"array"``.
        message: what is wrong.
    """

    level: str
    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.level} {self.where}: {self.message}"


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class _Report:
    def __init__(self, marker: Marker) -> None:
        self.marker = marker
        self.where = f"{marker.ns}/{marker.id}"
        self.findings: List[Finding] = []

    def add(self, level: str, message: str) -> None:
        self.findings.append(Finding(level, self.where, message))

    def quaternion(self) -> None:
        q = self.marker.pose.orientation
        if not _finite(q.x, q.y, q.z, q.w):
            self.add(ERROR, "orientation is not finite")
        elif q.x == q.y == q.z == q.w == 0.0:
            self.add(INFO, "uninitialised quaternion (all zero)")
        elif abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) >= QUATERNION_TOLERANCE:
            self.add(WARN, "quaternion not normalised")

    def scale(self) -> None:
        s = self.marker.scale
        if not _finite(s.x, s.y, s.z):
            self.add(ERROR, "scale is not finite")
        if self.marker.type == Marker.ARROW and s.x != 0.0 and s.y != 0.0:
            return
        if 0.0 in (s.x, s.y, s.z):
            self.add(WARN, "scale has a 0 in x, y or z")

    def scale_line(self) -> None:
        s = self.marker.scale
        if s.x == 0.0:
            self.add(WARN, "line width (scale.x) is 0")
        elif s.y != 0.0 or s.z != 0.0:
            self.add(WARN, "scale.y and scale.z of a line are ignored")

    def scale_points(self) -> None:
        s = self.marker.scale
        if s.x == 0.0 or s.y == 0.0:
            self.add(WARN, "POINTS width or height (scale.x, scale.y) is 0")
        elif s.z != 0.0:
            self.add(WARN, "scale.z of POINTS is ignored")

    def scale_text(self) -> None:
        s = self.marker.scale
        if s.z == 0.0:
            self.add(WARN, "text height (scale.z) is 0")
        elif s.x != 0.0 or s.y != 0.0:
            self.add(INFO, "scale.x and scale.y of text are ignored")

    def color(self) -> None:
        c = self.marker.color
        if not _finite(c.r, c.g, c.b, c.a):
            self.add(ERROR, "colour is not finite")
        if c.a == 0.0 and not (self.marker.type == Marker.MESH_RESOURCE and self.marker.mesh_use_embedded_materials
                               and c.r == c.g == c.b == 0.0):
            self.add(INFO, "fully transparent (color.a is 0)")

    def colors(self, per: int = 1) -> None:
        m = self.marker
        if not m.colors:
            self.color()
        elif len(m.colors) != len(m.points) and (per == 1 or per * len(m.colors) != len(m.points)):
            self.add(ERROR, f"{len(m.colors)} colours for {len(m.points)} points")
        if any(not _finite(c.r, c.g, c.b, c.a) for c in m.colors):
            self.add(ERROR, "a colour is not finite")

    def points_present(self) -> None:
        m = self.marker
        n = len(m.points)
        if n == 0:
            self.add(ERROR, "no points for a list or strip type")
        if m.type == Marker.TRIANGLE_LIST and n % 3:
            self.add(ERROR, f"TRIANGLE_LIST with {n} points (not a multiple of 3)")
        elif m.type == Marker.LINE_LIST and n % 2:
            self.add(ERROR, f"LINE_LIST with {n} points (not a multiple of 2)")
        elif m.type == Marker.LINE_STRIP and n <= 1:
            self.add(ERROR, f"LINE_STRIP with {n} points (needs at least 2)")
        if any(not _finite(p.x, p.y, p.z) for p in m.points):
            self.add(ERROR, "a point is not finite")

    def no_points(self) -> None:
        if self.marker.points:
            self.add(WARN, "points are ignored for this type")

    def no_colors(self) -> None:
        if self.marker.colors:
            self.add(WARN, "colors are ignored for this type")

    def text_present(self) -> None:
        if not self.marker.text.strip(" \t\n\v\f\r"):
            self.add(ERROR, "text is empty or whitespace")

    def no_text(self) -> None:
        if self.marker.text:
            self.add(INFO, "text is ignored for this type")

    def no_mesh(self) -> None:
        if self.marker.mesh_resource:
            self.add(INFO, "mesh_resource is ignored for this type")
        if self.marker.mesh_use_embedded_materials:
            self.add(INFO, "mesh_use_embedded_materials is ignored for this type")


def check_marker(marker: Marker) -> List[Finding]:
    """What rviz 1.14 reports about one marker (nothing for DELETE and DELETEALL)."""
    if marker.action != Marker.ADD:
        return []
    r = _Report(marker)
    p = marker.pose.position
    if not _finite(p.x, p.y, p.z):
        r.add(ERROR, "position is not finite")
    kind = marker.type
    if kind not in _KNOWN:
        r.add(ERROR, f"unknown marker type {kind}")
        return r.findings
    if kind not in (Marker.TEXT_VIEW_FACING, Marker.POINTS):
        r.quaternion()
    if kind in _LINES:
        r.scale_line()
    elif kind == Marker.POINTS:
        r.scale_points()
    elif kind == Marker.TEXT_VIEW_FACING:
        r.scale_text()
    else:
        r.scale()
    if kind in (*_LINES, *_LISTS, Marker.POINTS):
        r.points_present()
        r.colors(3 if kind == Marker.TRIANGLE_LIST else 1)
    else:
        r.color()
        r.no_colors()
        if kind == Marker.ARROW:
            if len(marker.points) not in (0, 2):
                r.add(ERROR, f"ARROW with {len(marker.points)} points (needs 0 or 2)")
        else:
            r.no_points()
    if kind == Marker.TEXT_VIEW_FACING:
        r.text_present()
    else:
        r.no_text()
    if kind == Marker.MESH_RESOURCE:
        if not marker.mesh_resource:
            r.add(ERROR, "MESH_RESOURCE without a mesh_resource path")
    else:
        r.no_mesh()
    return r.findings


def check_array(array: MarkerArray) -> List[Finding]:
    """What rviz 1.14 reports about a MarkerArray: the array-level rules, then each marker's."""
    findings: List[Finding] = []
    added: set = set()
    for marker in array.markers:
        if marker.action == Marker.DELETEALL:
            if added:
                findings.append(Finding(WARN, "array", "DELETEALL after markers were added: they never show"))
            added.clear()
            continue
        key = (marker.ns, marker.id)
        if key in added:
            verb = "deleting just added" if marker.action == Marker.DELETE else "adding twice"
            findings.append(Finding(WARN, "array", f"{verb} marker {marker.ns}/{marker.id}"))
            if marker.action == Marker.DELETE:
                added.discard(key)
        else:
            added.add(key)
    for marker in array.markers:
        findings += check_marker(marker)
    return findings


def problems(arrays: Iterable[MarkerArray]) -> List[Finding]:
    """Every finding over ``arrays``: any finding at all makes rviz show the display in Warn or Error."""
    return [f for a in arrays for f in check_array(a)]
