#!/usr/bin/env python3
"""End-to-end check of the grid planner (nodelet or node) on a tiny hand-worked map.

The map (20 x 10 cells of 0.5 m, origin (-2, -1), row 0 at the origin) is free except a
wall at column 10: rows 0-2 of it are unknown (a gap nobody has seen), rows 3-6 occupied.
One unknown cell at (5, 8) is a hole (0.25 m^2 <= hole_area 0.3 m^2). One adversary stands
at cell (15, 7) with a 1 m (2 cell) risk range; another is off the map. The launch file sets
risk_range 1.0 m, sample_step 0.5 m (every frontier cell off the border is a sample) and
min_cluster_size 2.
"""

from __future__ import annotations

import math
import threading
import unittest

import rospy
import rostest
from bodyguards.msg import Adversary, AdversaryArray, FrontierArray
from bodyguards.srv import GetFrontiers, GetFrontiersRequest, PlanPath, PlanPathRequest
from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from visualization_msgs.msg import MarkerArray

W, H, RES, OX, OY = 20, 10, 0.5, -2.0, -1.0
WALL_X = 10
UNKNOWN_WALL_ROWS = range(0, 3)
OCCUPIED_WALL_ROWS = range(3, 7)
HOLE = (5, 8)
ADVERSARY = (15, 7)
START, GOAL = (2, 1), (17, 1)
TIMEOUT = 10.0


def cells(gap_value: int = -1) -> list[int]:
    """The tiny map's cells; ``gap_value`` fills the unknown part of the wall."""
    data = [0] * (W * H)
    for y in UNKNOWN_WALL_ROWS:
        data[y * W + WALL_X] = gap_value
    for y in OCCUPIED_WALL_ROWS:
        data[y * W + WALL_X] = 100
    data[HOLE[1] * W + HOLE[0]] = -1
    return data


def make_map(data: list[int]) -> OccupancyGrid:
    m = OccupancyGrid()
    m.header.frame_id = "map"
    m.header.stamp = rospy.Time.now()
    m.info.width, m.info.height, m.info.resolution = W, H, RES
    m.info.origin.position.x, m.info.origin.position.y = OX, OY
    m.info.origin.orientation.w = 1.0
    m.data = data
    return m


def center(cell: tuple[int, int]) -> Point:
    return Point(OX + (cell[0] + 0.5) * RES, OY + (cell[1] + 0.5) * RES, 0.0)


def cell_of(x: float, y: float) -> tuple[int, int]:
    return math.floor((x - OX) / RES), math.floor((y - OY) / RES)


def value(data, cell: tuple[int, int]) -> int:
    return data[cell[1] * W + cell[0]]


def risk_disc() -> set[tuple[int, int]]:
    """The adversary's 2-cell disc: open space all round, so every cell is in sight."""
    ax, ay = ADVERSARY
    return {(ax + dx, ay + dy) for dx in range(-2, 3) for dy in range(-2, 3) if dx * dx + dy * dy <= 4}


class GridPlannerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("grid_planner_test")
        cls.cond = threading.Condition()
        cls.latest: dict[str, object] = {}
        cls.counts: dict[str, int] = {}
        cls.logs: list[Log] = []
        rospy.Subscriber("/rosout", Log, cls._on_log)
        for topic, kind in (("frontiers", FrontierArray), ("frontier_markers", MarkerArray),
                            ("potential_risk_zones", OccupancyGrid), ("safe_map", OccupancyGrid)):
            rospy.Subscriber(topic, kind, cls._store, callback_args=topic)
        cls.map_pub = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        cls.adv_pub = rospy.Publisher("adversaries", AdversaryArray, queue_size=1, latch=True)
        rospy.wait_for_service("plan_path", TIMEOUT)
        rospy.wait_for_service("get_frontiers", TIMEOUT)
        cls.plan = rospy.ServiceProxy("plan_path", PlanPath)
        cls.get_frontiers = rospy.ServiceProxy("get_frontiers", GetFrontiers)
        cls._wait_connected(cls.map_pub)
        cls._wait_connected(cls.adv_pub)

        adv = AdversaryArray()
        adv.header.frame_id = "map"
        adv.adversaries = [Adversary("adv_0", center(ADVERSARY), 1.0),
                           Adversary("far_away", Point(50.0, 0.0, 0.0), 1.0)]
        cls.adv_pub.publish(adv)
        cls.map_pub.publish(make_map(cells()))
        ok = cls.wait_for(lambda: "frontiers" in cls.latest and "potential_risk_zones" in cls.latest
                          and "frontier_markers" in cls.latest and "safe_map" in cls.latest
                          and value(cls.latest["safe_map"].data, ADVERSARY) == 100)
        assert ok, f"planner outputs did not arrive: {sorted(cls.latest)}"

    @classmethod
    def _wait_connected(cls, pub: rospy.Publisher) -> None:
        deadline = rospy.get_time() + TIMEOUT
        while pub.get_num_connections() == 0 and rospy.get_time() < deadline:
            rospy.sleep(0.05)

    @classmethod
    def _store(cls, msg, topic: str) -> None:
        with cls.cond:
            cls.latest[topic] = msg
            cls.counts[topic] = cls.counts.get(topic, 0) + 1
            cls.cond.notify_all()

    @classmethod
    def _on_log(cls, msg: Log) -> None:
        with cls.cond:
            cls.logs.append(msg)
            cls.cond.notify_all()

    @classmethod
    def wait_for(cls, predicate, timeout: float = TIMEOUT) -> bool:
        with cls.cond:
            return cls.cond.wait_for(predicate, timeout)

    def request(self, mode: int, simplify: bool = False, avoid_risk: bool = False,
                start: Point | None = None, goal: Point | None = None):
        return self.plan(PlanPathRequest(start=start or center(START), goal=goal or center(GOAL), mode=mode,
                                         simplify=simplify, avoid_risk=avoid_risk))

    def assert_segments_within(self, poses, allowed) -> None:
        """Every point along the path, sampled every 2 cm, lies in a cell ``allowed`` accepts."""
        pts = [(p.pose.position.x, p.pose.position.y) for p in poses]
        for (ax, ay), (bx, by) in zip(pts, pts[1:]):
            n = max(1, int(math.hypot(bx - ax, by - ay) / 0.02))
            for k in range(n + 1):
                c = cell_of(ax + (bx - ax) * k / n, ay + (by - ay) * k / n)
                self.assertTrue(allowed(c), f"path point in cell {c}")

    # ---- published layers ------------------------------------------------------

    def test_frontiers_are_the_two_sides_of_the_gap(self) -> None:
        msg = self.latest["frontiers"]
        self.assertEqual(msg.header.frame_id, "map")
        fronts = sorted(msg.frontiers, key=lambda f: f.centroid.x)
        # Columns 9 and 11, rows 0-3 (row 3 sees the gap diagonally); the hole gives none.
        self.assertEqual([f.size for f in fronts], [4, 4])
        for f, x in zip(fronts, (9, 11)):
            self.assertAlmostEqual(f.centroid.x, center((x, 0)).x)
            self.assertAlmostEqual(f.centroid.y, OY + 2.0 * RES)  # mean row 1.5
            self.assertAlmostEqual(f.representative.x, center((x, 0)).x)
            self.assertIn(cell_of(f.representative.x, f.representative.y)[1], (1, 2))

    def test_frontier_markers_draw_each_cluster(self) -> None:
        markers = self.latest["frontier_markers"].markers
        self.assertEqual(markers[0].action, markers[0].DELETEALL)
        self.assertEqual(sorted(len(m.points) for m in markers if m.ns == "frontier_cells"), [4, 4])
        self.assertEqual(len([m for m in markers if m.ns == "frontier_goals"]), 2)

    def test_potential_risk_zones_surround_the_gap_in_known_free_space(self) -> None:
        zones = self.latest["potential_risk_zones"]
        self.assertEqual((zones.info.width, zones.info.height), (W, H))
        # Within 2 cells (in sight) of a sample at column 9 or 11, rows 1-3.
        for c in ((7, 1), (8, 0), (9, 0), (8, 4), (9, 5), (11, 5), (13, 2), (11, 1)):
            self.assertEqual(value(zones.data, c), 100, f"{c} should be in Z_h")
        for c in ((6, 1), (14, 2), (9, 6), (8, 5), START, GOAL, ADVERSARY):
            self.assertEqual(value(zones.data, c), 0, f"{c} should not be in Z_h")
        # Z_h is part of the known free space: never the gap, the wall or the hole.
        for y in range(H):
            self.assertEqual(value(zones.data, (WALL_X, y)), 0)
        self.assertEqual(value(zones.data, HOLE), 0)

    def test_safe_map_is_update_safe_of_the_hole_filled_map(self) -> None:
        safe = self.latest["safe_map"]
        zones = self.latest["potential_risk_zones"].data
        self.assertEqual(safe.header.frame_id, "map")
        filled = cells()
        filled[HOLE[1] * W + HOLE[0]] = 100
        risk = risk_disc()
        for y in range(H):
            for x in range(W):
                i = y * W + x
                if (x, y) in risk:
                    expected = 100
                elif zones[i] and 0 <= filled[i] < 50:
                    expected = -1
                else:
                    expected = filled[i]
                self.assertEqual(safe.data[i], expected, f"safe map cell ({x}, {y})")
        # The adversary off the map is left out, with a warning naming it.
        self.assertTrue(self.wait_for(lambda: any(
            m.level == Log.WARN and "far_away" in m.msg for m in self.logs)))

    def test_get_frontiers_of_map_and_safe_map(self) -> None:
        res = self.get_frontiers(GetFrontiersRequest(safe_map=False, min_cluster_size=0))
        self.assertEqual(sorted(f.size for f in res.frontiers.frontiers), [4, 4])
        self.assertEqual(self.get_frontiers(GetFrontiersRequest(False, 5)).frontiers.frontiers, [])
        safe = self.latest["safe_map"].data
        res = self.get_frontiers(GetFrontiersRequest(safe_map=True, min_cluster_size=1))
        self.assertGreater(len(res.frontiers.frontiers), 0)
        for f in res.frontiers.frontiers:
            cx, cy = cell_of(f.representative.x, f.representative.y)
            self.assertTrue(0 <= value(safe, (cx, cy)) < 50)
            near = [(cx + dx, cy + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                    if 0 <= cx + dx < W and 0 <= cy + dy < H]
            self.assertTrue(any(value(safe, c) < 0 for c in near), f"({cx}, {cy}) is no safe-map frontier")

    # ---- the same answers as the Python core ------------------------------------

    def test_layers_and_paths_equal_the_python_core(self) -> None:
        """What the embedded simulator's operator computes, the nodelet publishes and serves."""
        import numpy as np

        from bodyguards import core
        from bodyguards.strategy.holes import fill_unknown_holes
        from bodyguards.strategy.operator import OperatorParams, safe_operator_map

        grid = core.GridMap(np.array(cells(), np.int8).reshape(H, W), RES, (OX, OY))
        adversaries = [core.Adversary((center(ADVERSARY).x, center(ADVERSARY).y), 1.0)]
        expected = safe_operator_map(grid, adversaries, OperatorParams(risk_range=1.0, sample_step=0.5,
                                                                       min_cluster_size=2))
        np.testing.assert_array_equal(np.array(self.latest["safe_map"].data).reshape(H, W), expected.grid.data)
        zones = np.array(self.latest["potential_risk_zones"].data).reshape(H, W) > 0
        np.testing.assert_array_equal(zones, expected.zones)
        fronts = core.frontiers(fill_unknown_holes(grid, OperatorParams().hole_area), min_cluster_size=2)
        published = self.latest["frontiers"].frontiers
        got = sorted((f.size, cell_of(f.representative.x, f.representative.y)) for f in published)
        self.assertEqual(got, sorted((f.size, tuple(f.representative_cell)) for f in fronts))
        for mode, traversal in ((PlanPathRequest.KNOWN_ONLY, core.Traversal.KNOWN_FREE),
                                (PlanPathRequest.UNKNOWN_FREE, core.Traversal.UNKNOWN_FREE)):
            res = self.request(mode)
            path = core.astar(grid, (center(START).x, center(START).y), (center(GOAL).x, center(GOAL).y), traversal)
            self.assertTrue(res.found and path.found)
            self.assertAlmostEqual(res.length, path.length, places=6)

    # ---- plan_path --------------------------------------------------------------

    def test_known_only_path_avoids_unknown_and_unknown_free_path_crosses_the_gap(self) -> None:
        data = cells()
        known = self.request(PlanPathRequest.KNOWN_ONLY)
        self.assertTrue(known.found, known.message)
        self.assertEqual(known.path.header.frame_id, "map")
        raw = [cell_of(p.pose.position.x, p.pose.position.y) for p in known.path.poses]
        self.assertEqual((raw[0], raw[-1]), (START, GOAL))
        self.assertTrue(all(0 <= value(data, c) < 50 for c in raw), raw)
        self.assertTrue(any(c[1] >= 7 for c in raw))  # round the top of the wall

        free = self.request(PlanPathRequest.UNKNOWN_FREE)
        self.assertTrue(free.found, free.message)
        crossed = [cell_of(p.pose.position.x, p.pose.position.y) for p in free.path.poses]
        self.assertTrue(any(value(data, c) < 0 for c in crossed), crossed)
        self.assertAlmostEqual(free.length, 15 * RES)  # straight along row 1
        self.assertLess(free.length, known.length)

    def test_simplified_paths_are_no_longer_and_stay_passable(self) -> None:
        data = cells()
        for mode, allowed in ((PlanPathRequest.KNOWN_ONLY, lambda c: 0 <= value(data, c) < 50),
                              (PlanPathRequest.UNKNOWN_FREE, lambda c: value(data, c) < 50)):
            raw = self.request(mode)
            simple = self.request(mode, simplify=True)
            self.assertTrue(simple.found, simple.message)
            self.assertLessEqual(simple.length, raw.length + 1e-9)
            self.assertLessEqual(len(simple.path.poses), len(raw.path.poses))
            first, last = simple.path.poses[0].pose.position, simple.path.poses[-1].pose.position
            self.assertEqual(cell_of(first.x, first.y), START)
            self.assertEqual(cell_of(last.x, last.y), GOAL)
            self.assert_segments_within(simple.path.poses, allowed)
        known = self.request(PlanPathRequest.KNOWN_ONLY, simplify=True)
        self.assertLess(known.length, self.request(PlanPathRequest.KNOWN_ONLY).length)

    def test_avoid_risk_plans_on_the_safe_map(self) -> None:
        safe = self.latest["safe_map"].data
        res = self.request(PlanPathRequest.KNOWN_ONLY, avoid_risk=True)
        self.assertTrue(res.found, res.message)
        path = [cell_of(p.pose.position.x, p.pose.position.y) for p in res.path.poses]
        self.assertTrue(all(0 <= value(safe, c) < 50 for c in path), path)
        into_risk = self.request(PlanPathRequest.KNOWN_ONLY, avoid_risk=True, goal=center(ADVERSARY))
        self.assertFalse(into_risk.found)
        self.assertIn("no path", into_risk.message)
        self.assertTrue(self.request(PlanPathRequest.KNOWN_ONLY, goal=center(ADVERSARY)).found)

    def test_bad_requests_return_not_found_with_a_reason(self) -> None:
        res = self.request(PlanPathRequest.KNOWN_ONLY, start=Point(-5.0, 0.0, 0.0))
        self.assertFalse(res.found)
        self.assertIn("start", res.message)
        self.assertIn("outside the map", res.message)
        res = self.request(PlanPathRequest.UNKNOWN_FREE, goal=Point(0.0, float("nan"), 0.0))
        self.assertFalse(res.found)
        self.assertIn("goal", res.message)
        res = self.request(7)
        self.assertFalse(res.found)
        self.assertIn("mode", res.message)
        self.assertEqual(res.path.poses, [])

    # ---- malformed maps -----------------------------------------------------------

    def test_malformed_maps_are_logged_and_dropped(self) -> None:
        safe_count = self.counts["safe_map"]
        short = make_map(cells()[:-1])
        zero = make_map(cells(gap_value=100))
        zero.info.resolution = 0.0
        nan_origin = make_map(cells(gap_value=100))
        nan_origin.info.origin.position.x = float("nan")
        topic = rospy.resolve_name("map")  # e.g. /robot_0/map
        for bad, field in ((short, "data: 199 cells"), (zero, "info.resolution"), (nan_origin, "info.origin")):
            self.map_pub.publish(bad)
            self.assertTrue(self.wait_for(lambda field=field: any(
                m.level == Log.ERROR and topic in m.msg and field in m.msg for m in self.logs)),
                f"no ROS_ERROR naming {topic} and {field}")
        # Still answering, still on the last good map.
        res = self.request(PlanPathRequest.UNKNOWN_FREE)
        self.assertTrue(res.found, res.message)
        self.assertAlmostEqual(res.length, 15 * RES)
        self.assertEqual(self.counts["safe_map"], safe_count)

        # And still taking good maps: with the gap walled up, the way leads round the top.
        self.map_pub.publish(make_map(cells(gap_value=100)))
        self.assertTrue(self.wait_for(lambda: value(self.latest["safe_map"].data, (WALL_X, 1)) == 100))
        res = self.request(PlanPathRequest.UNKNOWN_FREE)
        self.assertTrue(res.found, res.message)
        self.assertGreater(res.length, 15 * RES + 1.0)
        self.restore_map()

    def restore_map(self) -> None:
        """Publishes the tiny map again and waits until every layer is back."""
        self.map_pub.publish(make_map(cells()))
        self.assertTrue(self.wait_for(lambda: (
            value(self.latest["safe_map"].data, (WALL_X, 1)) == -1
            and value(self.latest["potential_risk_zones"].data, (9, 0)) == 100
            and len(self.latest["frontiers"].frontiers) == 2
            and len(self.latest["frontier_markers"].markers) == 5)))


if __name__ == "__main__":
    rostest.rosrun("bodyguards", "grid_planner", GridPlannerTest)
