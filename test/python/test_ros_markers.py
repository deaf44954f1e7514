"""Every marker robot_node, operator_node and comm_relay can publish passes rviz 1.14's checks.

The arrays are built by the functions the nodes publish (``markers.robot_markers``,
``operator_markers``, ``link_markers``) from agent runtimes in each state a node can be in,
and from the views of whole embedded missions (with a robot failing, ring meetings on);
``marker_rules`` states rviz's rules, and is itself checked on markers rviz rejects.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from bodyguards import core
from bodyguards.agent.runtime import AgentRuntime
from bodyguards.agent.strategy_api import MissionParams, Plan
from bodyguards.ros import marker_rules, markers
from bodyguards.sim.config import SimConfig
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.bodyguards import BodyGuardsStrategy
from bodyguards.strategy.registry import METHODS
from bodyguards.world.faults import FaultSpec, RobotFailure
from bodyguards.world.mission import load_mission
from conftest import ascii_grid

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
ROWS = ("..........", "..........", "....##....", "..........", "..........")
WALLED = ("##########", "#........#", "#........#", "#........#", "##########")
PARAMS = MissionParams(goal=(9.5, 4.5), detection_range=3.0)


def _robot(known_columns: int = 6, params: MissionParams = PARAMS, rows: tuple = ROWS) -> AgentRuntime:
    runtime = AgentRuntime("robot_0", params, BodyGuardsStrategy(), frame="robot_0/map")
    runtime.set_pose((1.5, 1.5) if rows == WALLED else (0.5, 0.5))
    truth = ascii_grid(list(rows))
    seen = truth.data.copy()
    seen[:, known_columns:] = core.UNKNOWN
    runtime.own_map(truth.with_data(seen), 1.0)
    return runtime


def _operator(robot: AgentRuntime) -> AgentRuntime:
    operator = AgentRuntime("operator", PARAMS, BodyGuardsStrategy(), frame="robot_0/map")
    operator.set_pose((0.5, 0.5))
    operator.receive(robot.outgoing(1.5), 1.5)
    return operator


def _assert_valid(array: MarkerArray) -> None:
    assert marker_rules.check_array(array) == [], "\n".join(map(str, marker_rules.check_array(array)))


def _namespaces(array: MarkerArray) -> set:
    return {m.ns for m in array.markers if m.action == Marker.ADD}


def _robot_states():
    """(state, runtime) for each state robot_node can publish markers in."""
    fresh = _robot()
    yield "no plan yet", fresh
    planned = _robot()
    planned.plan(2.0)
    yield "exploring", planned
    one = _robot()
    waypoints = one.plan(2.0).waypoints
    one.navigation_reached(waypoints[-2])
    yield "one-point plan", one
    done = _robot()
    done.plan(2.0)
    done.navigation_reached(done.view.plan.waypoints[-1])
    yield "plan used up", done
    aborted = _robot()
    aborted.plan(2.0)
    aborted.navigation_failed()
    yield "navigation failed", aborted
    for mode, waypoints in [("return", ((2.5, 1.5),)), ("ring", ((1.5, 0.5), (3.5, 0.5))), ("wait", ())]:
        runtime = _robot()
        runtime.view.plan = Plan(waypoints, mode, target=(3.5, 0.5))
        yield f"{mode} with a target", runtime
    failed = _robot()
    failed.view.plan = Plan((), "failed")
    yield "failed robot", failed
    # open, all mapped and all in sight: every cell cleared, no frontier
    known = _robot(known_columns=10, params=dataclasses.replace(PARAMS, detection_range=20.0), rows=WALLED)
    yield "no frontier left", known
    threatened = _robot()
    threatened.detections({"adv_0": core.Adversary((3.5, 3.5), 2.0), "adv_1": core.Adversary((1.5, 3.5), 1.0)}, 1.5)
    threatened.plan(2.0)
    yield "adversaries known", threatened


ROBOT_STATES = list(_robot_states())


@pytest.mark.parametrize("state, runtime", ROBOT_STATES, ids=[s for s, _ in ROBOT_STATES])
def test_robot_markers_pass_rviz_checks_in_every_state(state, runtime):
    array = markers.robot_markers("robot_0", runtime.view, "robot_0/map", 2.0)
    _assert_valid(array)
    assert array.markers[0].action == Marker.DELETEALL
    assert {"robot", "mode"} <= _namespaces(array)


def test_robot_markers_draw_what_the_robot_has():
    by_state = dict(ROBOT_STATES)
    assert "plan" not in _namespaces(markers.robot_markers("robot_0", by_state["no plan yet"].view, "f", 1.0))
    one = markers.robot_markers("robot_0", by_state["one-point plan"].view, "f", 1.0)
    assert [len(m.points) for m in one.markers if m.ns == "plan"] == [2]  # the robot and its one waypoint
    assert "frontiers" in _namespaces(one)
    assert "frontiers" not in _namespaces(markers.robot_markers("robot_0", by_state["no frontier left"].view, "f", 1.0))
    ring = markers.robot_markers("robot_0", by_state["ring with a target"].view, "f", 1.0)
    assert "meeting_point" in _namespaces(ring)
    returning = markers.robot_markers("robot_0", by_state["return with a target"].view, "f", 1.0)
    assert "return_point" in _namespaces(returning)
    threatened = markers.robot_markers("robot_0", by_state["adversaries known"].view, "f", 1.0)
    assert sum(m.ns == "risk" for m in threatened.markers) == 4  # a disc and a dot each


def test_operator_markers_pass_rviz_checks_in_every_state():
    robot = _robot()
    operator = _operator(robot)
    states = {"no plan yet": markers.operator_markers(operator.view, "robot_0/map", 1.5)}
    operator.plan(1.5)
    states["planned"] = markers.operator_markers(operator.view, "robot_0/map", 2.0)
    operator.view.plan = Plan(((2.5, 0.5),), "move", target=(2.5, 0.5))
    states["one-point path"] = markers.operator_markers(operator.view, "robot_0/map", 2.0)
    operator.view.plan = Plan((), "wait")
    states["waiting, no temporary goal"] = markers.operator_markers(operator.view, "robot_0/map", 2.0)
    for state, array in states.items():
        assert marker_rules.check_array(array) == [], state
        assert {"operator", "goal", "mode"} <= _namespaces(array), state
    assert "safe_path" not in _namespaces(states["waiting, no temporary goal"])
    assert "safe_path" in _namespaces(states["one-point path"])


@pytest.mark.parametrize("segments", [[], [((0.0, 0.0), (1.0, 2.0), True)],
                                      [((0.0, 0.0), (1.0, 2.0), True), ((0.0, 0.0), (math.nan, 2.0), False)]])
def test_link_markers_pass_rviz_checks_with_any_number_of_links(segments):
    array = markers.link_markers(segments, "world", 3.0)
    _assert_valid(array)
    lists = [m for m in array.markers if m.ns == "links"]
    finite = [s for s in segments if all(math.isfinite(v) for p in s[:2] for v in p)]
    assert [len(m.points) for m in lists] == ([2 * len(finite)] if finite else [])


@pytest.mark.parametrize("method", ["bodyguards", "bodyguards-ring"])
def test_every_marker_of_a_whole_mission_with_a_failed_robot_passes_rviz_checks(method):
    mission = load_mission(WORLDS / "tiny_rooms.yaml")
    sim = build_simulation(mission, METHODS[method](), seed=0, robots=2, config=SimConfig(dt=0.5, time_limit=400.0),
                           faults=FaultSpec(failures=(RobotFailure(1, 30.0),)))
    modes, arrays, next_sample = set(), 0, 0.0
    while sim.status is None:
        sim.step()
        if sim.t < next_sample:
            continue
        next_sample = sim.t + 5.0
        for r in sim.robots:
            modes.add(r.view.plan.mode)
            _assert_valid(markers.robot_markers(r.view.name, r.view, "world", sim.t))
        _assert_valid(markers.operator_markers(sim.operator.view, "world", sim.t))
        arrays += 1 + len(sim.robots)
    assert sim.status == "reached"
    assert "failed" in modes and "explore" in modes and arrays > 10


# ---- the rules themselves ------------------------------------------------------------------------
def _shape(kind: int = Marker.SPHERE) -> Marker:
    m = Marker(ns="n", id=1, type=kind, action=Marker.ADD)
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = 1.0
    m.color = ColorRGBA(1, 0, 0, 1)
    return m


def _levels(m: Marker) -> list:
    return [f.level for f in marker_rules.check_marker(m)]


def test_the_rules_pass_a_valid_marker_and_flag_what_rviz_flags():
    assert _levels(_shape()) == []
    strip = _shape(Marker.LINE_STRIP)
    strip.scale.y = strip.scale.z = 0.0
    strip.points = [Point(0, 0, 0)]
    assert _levels(strip) == [marker_rules.ERROR]  # one point: rviz refuses the strip
    strip.points.append(Point(1, 0, 0))
    assert _levels(strip) == []
    empty = _shape(Marker.SPHERE_LIST)
    assert marker_rules.ERROR in _levels(empty)
    odd = _shape(Marker.LINE_LIST)
    odd.scale.y = odd.scale.z = 0.0
    odd.points = [Point(0, 0, 0)] * 3
    assert marker_rules.ERROR in _levels(odd)
    odd.points = odd.points[:2]
    odd.colors = [ColorRGBA(1, 1, 1, 1)]
    assert marker_rules.ERROR in _levels(odd)  # one colour for two points
    unnormalised = _shape()
    unnormalised.pose.orientation.w = 0.5
    assert _levels(unnormalised) == [marker_rules.WARN]
    zero = _shape()
    zero.pose.orientation.w = 0.0
    assert _levels(zero) == [marker_rules.INFO]
    flat = _shape(Marker.CYLINDER)
    flat.scale.z = 0.0
    assert _levels(flat) == [marker_rules.WARN]
    clear = _shape()
    clear.color.a = 0.0
    assert _levels(clear) == [marker_rules.INFO]
    nan = _shape()
    nan.pose.position.x = math.nan
    assert marker_rules.ERROR in _levels(nan)
    text = _shape(Marker.TEXT_VIEW_FACING)
    text.scale.x = text.scale.y = 0.0
    text.text = "  "
    assert _levels(text) == [marker_rules.ERROR]
    text.text = "robot_0"
    assert _levels(text) == []
    text.scale.z = 0.0
    assert _levels(text) == [marker_rules.WARN]
    assert _levels(Marker(type=Marker.SPHERE, action=Marker.DELETEALL)) == []
    assert _levels(_shape(99)) == [marker_rules.ERROR]  # no such type


def test_the_array_rules_flag_duplicates_and_a_late_deleteall():
    a, b = _shape(), _shape()
    assert marker_rules.check_array(MarkerArray(markers=[markers.clear_all("f"), a])) == []
    assert [f.where for f in marker_rules.check_array(MarkerArray(markers=[a, b]))] == ["array"]
    late = marker_rules.check_array(MarkerArray(markers=[a, markers.clear_all("f")]))
    assert [f.level for f in late] == [marker_rules.WARN]
    b.id = 2
    assert marker_rules.check_array(MarkerArray(markers=[a, b])) == []
