"""The comm relay's deliver/drop decision (bodyguards.graph.links), without ROS."""

from __future__ import annotations

import math

import pytest

from bodyguards.graph.links import ContactTracker, Link, MeasuredLinks, SimulatedLinks
from conftest import ascii_grid

# 12 x 5 cells of 1 m; a wall at x = 6 from y = 1 up.
WORLD = ascii_grid([
    "............",
    "......#.....",
    "......#.....",
    "......#.....",
    "......#.....",
])


@pytest.mark.parametrize("a, b, connected, reason", [
    ((1.5, 2.5), (4.5, 2.5), True, ""),
    ((0.5, 2.5), (11.5, 2.5), False, "out of range"),
    ((4.5, 3.5), (8.5, 3.5), False, "no line of sight"),
    ((4.5, 0.5), (8.5, 0.5), True, ""),  # under the wall's end
])
def test_simulated_links_need_range_and_line_of_sight(a, b, connected, reason):
    link = SimulatedLinks(WORLD, comm_range=5.0).link("robot_0", "operator", a, b)
    assert link.connected is connected
    assert link.reason.startswith(reason)
    assert link.distance == pytest.approx(math.dist(a, b))


def test_unlimited_range_ignores_walls_and_unknown_poses_drop():
    links = SimulatedLinks(WORLD, comm_range=math.inf)
    assert links.link("robot_0", "robot_1", (4.5, 3.5), (8.5, 3.5)).connected
    missing = links.link("robot_0", "robot_1", None, (8.5, 3.5))
    assert not missing.connected and "robot_0" in missing.reason


def test_measured_links_compare_the_latest_fresh_reading_with_the_threshold():
    links = MeasuredLinks(threshold=-70.0, max_age=2.0)
    assert links.link("robot_0", "robot_1", 0.0).reason == "no link-quality reading"
    links.record("robot_1", "robot_0", -60.0, t=10.0)  # symmetric
    assert links.link("robot_0", "robot_1", 11.0).connected
    assert not links.link("robot_0", "robot_1", 12.5).connected  # stale
    links.record("robot_0", "robot_1", -75.0, t=13.0)
    weak = links.link("robot_1", "robot_0", 13.5)
    assert not weak.connected and weak.quality == -75.0


def test_contacts_after_a_gap_are_new_events():
    tracker = ContactTracker(gap=10.0)
    up = Link("robot_1", "operator", True)
    down = Link("robot_1", "operator", False)
    first = tracker.update(up, 0.0)
    assert first is not None and first.kind == "return" and first.agents == ("operator", "robot_1")
    assert tracker.update(up, 5.0) is None
    assert tracker.update(down, 8.0) is None
    assert tracker.update(up, 14.0) is None  # 9 s since the last contact: the same event
    assert tracker.update(up, 30.0).kind == "return"
    assert tracker.update(Link("robot_0", "robot_1", True), 30.0).kind == "meeting"
