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


def test_a_failed_robots_links_are_down_for_good():
    from bodyguards.graph.links import RelayFaults

    faults = RelayFaults()
    up = Link("robot_0", "robot_1", True, "", 2.0, True)
    assert faults.silenced(up) is up
    faults.set_failed({"robot_1": 100.0})
    down = faults.silenced(up)
    assert not down.connected and down.reason == "robot_1 has failed at 100 s"
    assert (down.distance, down.line_of_sight) == (2.0, True)
    assert faults.silenced(Link("operator", "robot_0", True)).connected


def test_lost_deliveries_are_seeded_and_retried_until_through_replaced_or_out_of_range():
    from bodyguards.graph.links import LOST, RelayFaults

    def losses(seed):
        faults = RelayFaults(0.5, seed)
        return [bool(faults.attempt("robot_0", "operator", k)) for k in range(200)]

    assert losses(4) == losses(4) != losses(5)
    assert 70 < sum(losses(4)) < 130

    faults = RelayFaults(1.0)
    reason = faults.attempt("robot_0", "operator", "packet 1")
    assert reason.startswith(LOST) and faults.model.lost_exchanges == 1
    assert faults.retries() == [("robot_0", "operator", "packet 1")]
    faults.attempt("robot_0", "operator", "packet 2")  # lost again: only the newest is kept
    assert faults.retries() == [("robot_0", "operator", "packet 2")]
    faults.forget("robot_0", "operator")  # the sender's next packet is on its way
    assert faults.retries() == []
    faults.attempt("robot_0", "operator", "packet 3")
    faults.forget("robot_0", "operator")  # out of range: not retried
    assert faults.retries() == []
    faults.attempt("robot_1", "robot_0", "packet 4")
    faults.set_failed({"robot_1": 5.0})  # a dead robot's packet is not retried
    assert faults.retries() == []

    none = RelayFaults(0.0)
    assert all(none.attempt("robot_0", "operator", k) == "" for k in range(50)) and none.retries() == []
