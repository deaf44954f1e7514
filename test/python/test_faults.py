"""Faults: failing robots, lost exchanges, pose and range noise (seeded), mission keys and flags."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards import cli
from bodyguards.agent.strategy_api import Plan
from bodyguards.sim.config import SimConfig
from bodyguards.sim.engine import Simulation
from bodyguards.sim.faults import FaultModel, map_error_bound, shifted
from bodyguards.sim.metrics import summary
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.reference import ReferenceStrategy
from bodyguards.world import WorldError, load_mission, mission_summary
from bodyguards.world.faults import FaultSpec, RobotFailure, parse_failure
from conftest import long_tiny_rooms
from test_sim_rules import CORRIDOR, _params

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
GOAL = (9.25, 1.25)


def _sim(faults: FaultSpec, robots: int = 2, seed: int = 0, time_limit: float = 400.0, strategy=None,
         starts=None, comm_range: float = 5.0) -> Simulation:
    starts = starts or [(1.0, 1.0)] * robots
    return Simulation(CORRIDOR, (1.0, 1.0), starts, [], _params(GOAL, comm_range=comm_range),
                      strategy or ReferenceStrategy(return_period=20.0), SimConfig(time_limit=time_limit),
                      FaultModel(faults, seed))


class Stay:
    """Nobody moves: agents in contact stay in contact."""

    name = "stay"

    def plan_robot(self, t, robot):
        return Plan((), "idle")

    def plan_operator(self, t, operator):
        return Plan((), "wait")


# ---- robot failures ------------------------------------------------------------------
def test_a_failed_robot_stops_senses_nothing_and_falls_silent():
    sim = _sim(FaultSpec((RobotFailure(1, 10.0),)), robots=2)
    snapshot = {}

    def at_failure(s):
        if s.robots[1].failed_at is not None and not snapshot:
            snapshot["version"] = s.robots[1].view.knowledge.version
            snapshot["grid"] = s.robots[1].view.knowledge.grid.data.copy()
    sim.listeners.append(at_failure)
    sim.run()
    failed = sim.robots[1]
    assert failed.failed_at == 10.0 and failed.modes[-1] == (10.0, "failed")
    after = [(x, y) for t, x, y in failed.trajectory if t >= 10.0]
    assert len(after) > 10 and len(set(after)) == 1              # it stopped where it failed
    assert failed.view.knowledge.version == snapshot["version"]  # it sensed and heard nothing more
    np.testing.assert_array_equal(failed.view.knowledge.grid.data, snapshot["grid"])
    assert all(e.time < 10.0 for e in sim.events if "robot_1" in e.agents)
    heard = sim.robots[0].view.peer_plans.get("robot_1")
    assert heard is None or heard[0] < 10.0
    result = summary(sim, 0.0)
    assert result["failed_robots"] == [{"robot": "robot_1", "time_s": 10.0}]
    assert sim.status == "reached"  # the other robot carries on


def test_a_single_robot_failure_ends_stranded_soon_with_the_operator_safe():
    sim = build_simulation(load_mission(WORLDS / "tiny_corridor.yaml"), ReferenceStrategy(), seed=0,
                           faults=FaultSpec((RobotFailure(0, 5.0),)))
    assert sim.run() == "stranded"
    assert sim.t <= 5.0 + 60.0                                     # not a timeout an hour later
    result = summary(sim, 0.0)
    assert result["operator_known_safe"] and result["safety_violations"] == 0
    assert not result["success"]


def test_run_flags_fail_a_robot_and_stranded_is_a_normal_outcome(tmp_path):
    code = cli.main(["run", str(WORLDS / "tiny_corridor.yaml"), "--out", str(tmp_path), "--fail", "0@5",
                     "--packet-loss", "0.1"])
    result = json.loads((tmp_path / "summary.json").read_text())
    assert code == 0
    assert result["status"] == "stranded"
    assert result["failed_robots"] == [{"robot": "robot_0", "time_s": 5.0}]


def test_a_failure_of_a_robot_the_team_lacks_is_refused():
    mission = load_mission(WORLDS / "tiny_corridor.yaml")
    with pytest.raises(ValueError, match="robot 3"):
        build_simulation(mission, ReferenceStrategy(), faults=FaultSpec((RobotFailure(3, 1.0),)))


# ---- packet loss ---------------------------------------------------------------------
def _trace(sim: Simulation):
    return ([a.trajectory for a in [sim.operator, *sim.robots]], sim.events, sim.status, sim.t)


def test_no_packet_loss_is_a_normal_run():
    plain = Simulation(CORRIDOR, (1.0, 1.0), [(1.0, 1.0)] * 2, [], _params(GOAL),
                       ReferenceStrategy(return_period=20.0), SimConfig(time_limit=400.0))
    plain.run()
    lossless = _sim(FaultSpec(packet_loss=0.0), seed=5)
    lossless.run()
    assert _trace(lossless) == _trace(plain)
    assert lossless.faults.lost_exchanges == 0


def test_total_packet_loss_means_no_exchange_ever():
    sim = _sim(FaultSpec(packet_loss=1.0), time_limit=60.0)
    assert sim.run() == "timeout"
    assert sim.events == []
    assert not (sim.operator.view.knowledge.grid.data >= 0).any()  # the operator never heard anything
    assert all(r.view.operator_news is None and not r.view.peers for r in sim.robots)
    assert sim.faults.lost_exchanges > 0
    assert sim.safety.report.violations == 0  # it never left its start


def test_lost_exchanges_are_retried_while_in_contact_until_one_gets_through():
    sim = _sim(FaultSpec(packet_loss=0.9), robots=1, strategy=Stay(), time_limit=200.0)
    sim.run()
    assert sim.events and sim.events[0].kind == "return"
    first = sim.events[0].time
    attempts = first / sim.config.dt + 1
    assert sim.faults.lost_exchanges >= attempts - 1 >= 1  # every step before it was a lost attempt
    assert sim.operator.view.knowledge.known_area() > 0


def test_no_attempts_are_lost_out_of_contact():
    far = _sim(FaultSpec(packet_loss=0.5), robots=1, strategy=Stay(), starts=[(9.0, 1.0)], comm_range=1.0,
               time_limit=20.0)
    far.run()
    assert far.faults.lost_exchanges == 0 and far.events == []


def test_packet_loss_is_seeded():
    runs = [_sim(FaultSpec(packet_loss=0.5), seed=s) for s in (3, 3, 4)]
    for sim in runs:
        sim.run()
    assert _trace(runs[0]) == _trace(runs[1])
    assert runs[0].faults.lost_exchanges == runs[1].faults.lost_exchanges
    assert [e.time for e in runs[0].events] != [e.time for e in runs[2].events]


# ---- pose and range noise ------------------------------------------------------------
def test_pose_error_is_seeded_and_bounded():
    def walk(seed):
        model = FaultModel(FaultSpec(pose_noise=0.3), seed)
        return [model.pose_error(0, 0.4) for _ in range(2000)]
    a, b, c = walk(1), walk(1), walk(2)
    assert a == b and a != c
    norms = [math.hypot(*e) for e in a]
    assert max(norms) <= 0.3 + 1e-12
    assert max(norms) > 0.2  # it does wander up to the bound
    assert FaultModel(FaultSpec(), 1).pose_error(0, 5.0) == (0.0, 0.0)


def test_range_noise_is_seeded_bounded_and_shared_by_sensing_and_detection():
    model = FaultModel(FaultSpec(range_noise=0.5), 7)
    pairs = [model.scan_ranges(8.0, 3.0) for _ in range(500)]
    assert all(abs(s - 8.0) <= 0.5 and s - 8.0 == pytest.approx(d - 3.0) for s, d in pairs)
    assert len({s for s, _ in pairs}) > 100
    again = FaultModel(FaultSpec(range_noise=0.5), 7)
    assert [again.scan_ranges(8.0, 3.0) for _ in range(500)] == pairs


def test_shifted_moves_without_wrapping():
    a = np.arange(12).reshape(3, 4)
    b = shifted(a, 1, -1, -1)
    assert b[0, 1] == a[1, 0] and b[1, 3] == a[2, 2]
    assert (b[:, 0] == -1).all() and (b[2, :] == -1).all()
    assert (shifted(a, 5, 0, 0) == 0).all()


def test_pose_noise_misplaces_map_cells_by_at_most_the_bound():
    bound = 1.0
    sim = _sim(FaultSpec(pose_noise=bound), robots=2, seed=3, time_limit=120.0)
    sim.run()
    truth = CORRIDOR.data
    reach = math.ceil((bound + CORRIDOR.resolution * math.sqrt(0.5)) / CORRIDOR.resolution)
    misplaced = 0
    for robot in sim.robots:
        grid = robot.view.knowledge.grid.data
        for y, x in np.argwhere(grid >= 0):
            window = truth[max(0, y - reach): y + reach + 1, max(0, x - reach): x + reach + 1]
            assert (window == grid[y, x]).any(), (x, y)   # a cell of the same kind is within the bound
            misplaced += grid[y, x] != truth[y, x]
    assert misplaced > 0  # the noise did move cells
    noiseless = _sim(FaultSpec(), robots=2, seed=3, time_limit=120.0)
    noiseless.run()
    assert all(((r.view.knowledge.grid.data < 0) | (r.view.knowledge.grid.data == truth)).all()
               for r in noiseless.robots)


def test_the_briefing_tells_every_agent_how_far_scans_may_land_off():
    """E18: the whole cells a pose error moves a scan by, on both axes, as a distance."""
    assert map_error_bound(0.0, 0.2) == 0.0 and map_error_bound(0.09, 0.2) == 0.0  # below half a cell
    assert map_error_bound(0.2, 0.2) == pytest.approx(0.2 * math.sqrt(2.0))
    assert map_error_bound(0.35, 0.2) == pytest.approx(0.4 * math.sqrt(2.0))
    mission = long_tiny_rooms()
    noisy = build_simulation(mission, ReferenceStrategy(), faults=FaultSpec(pose_noise=0.2))
    assert noisy.params.pose_error == pytest.approx(map_error_bound(0.2, mission.truth.resolution))
    assert all(r.view.params.pose_error == noisy.params.pose_error for r in [*noisy.robots, noisy.operator])
    assert build_simulation(mission, ReferenceStrategy()).params.pose_error == 0.0


# ---- mission keys and flags -------------------------------------------------------------
MISSION = "world: tiny_corridor.world\nresolution: 0.2\nstart: [0.7, 1.0]\ngoal: [11.3, 1.0]\nrobots: 2\n"


@pytest.fixture
def folder(tmp_path):
    for name in ("tiny_corridor.world", "tiny_corridor.png"):
        (tmp_path / name).write_bytes((WORLDS / name).read_bytes())
    return tmp_path


def test_mission_faults_load(folder):
    path = folder / "m.yaml"
    path.write_text(MISSION + "faults:\n  fail:\n    - {robot: 1, time: 100}\n  packet_loss: 0.2\n"
                              "  pose_noise: 0.1\n")
    mission = load_mission(path)
    faults = mission.faults
    assert faults == FaultSpec((RobotFailure(1, 100.0),), packet_loss=0.2, pose_noise=0.1)
    assert "faults: failing robot 1 at 100 s; packet loss 0.2; pose noise 0.1 m" in mission_summary(mission)
    assert faults.failure_time(1) == 100.0 and math.isinf(faults.failure_time(0))
    path.write_text(MISSION)
    assert load_mission(path).faults == FaultSpec() and not FaultSpec().active


@pytest.mark.parametrize(
    ("faults", "line", "words"),
    [
        ("faults:\n  packet_loss: 1.5\n", 7, "faults.packet_loss: must be in [0, 1]"),
        ("faults:\n  pose_noise: -1\n", 7, "faults.pose_noise"),
        ("faults:\n  fail:\n    - {robot: 2, time: 5}\n", 8, "faults.fail[0].robot"),
        ("faults:\n  fail:\n    - {robot: 0, time: -5}\n", 8, "faults.fail[0].time"),
        ("faults:\n  fail:\n    - {robot: 0}\n", 8, "faults.fail[0]"),
        ("faults:\n  drop: 0.5\n", 7, "faults.drop: unknown key"),
        ("faults: 0.5\n", 6, "faults: expected a mapping"),
    ],
)
def test_bad_mission_faults_name_the_file_key_and_line(folder, faults, line, words):
    path = folder / "m.yaml"
    path.write_text(MISSION + faults)
    with pytest.raises(WorldError) as err:
        load_mission(path)
    assert err.value.path == path and err.value.line == line
    assert words in str(err.value)


def test_fail_flag_parses_robot_at_time():
    assert parse_failure("1@100") == RobotFailure(1, 100.0)
    for bad in ("1", "x@3", "1@", "-1@3", "1@-3", "1@nan"):
        with pytest.raises(ValueError, match=r"ROBOT@TIME|robot index"):
            parse_failure(bad)
    args = cli.build_parser().parse_args(["run", "m.yaml", "--fail", "0@5", "--fail", "2@7.5", "--packet-loss",
                                          "0.2", "--pose-noise", "0.1"])
    assert args.fail == [RobotFailure(0, 5.0), RobotFailure(2, 7.5)]
    assert (args.packet_loss, args.pose_noise, args.range_noise) == (0.2, 0.1, None)
    for flags in (["--packet-loss", "2"], ["--fail", "a@b"], ["--pose-noise", "-1"]):
        with pytest.raises(SystemExit):
            cli.build_parser().parse_args(["run", "m.yaml", *flags])


def test_flags_replace_the_missions_faults(folder):
    from bodyguards.mission_cli import mission_faults

    path = folder / "m.yaml"
    path.write_text(MISSION + "faults: {fail: [{robot: 1, time: 100}], packet_loss: 0.2}\n")
    mission = load_mission(path)
    args = cli.build_parser().parse_args(["run", str(path), "--fail", "0@5", "--pose-noise", "0.3"])
    assert mission_faults(mission, args) == FaultSpec((RobotFailure(0, 5.0),), packet_loss=0.2, pose_noise=0.3)
    none = cli.build_parser().parse_args(["run", str(path)])
    assert mission_faults(mission, none) == mission.faults


def test_ring_neighbours_give_up_on_a_failed_robot_and_the_ring_carries_on():
    from bodyguards.strategy.registry import METHODS
    from bodyguards.strategy.robot import RobotParams

    timeout = RobotParams().meeting_timeout
    # An operator slower still: the meetings planned with robot_1 before it fails lie a
    # ring_horizon (120 s) ahead, and the ring must give up on it before the goal is reached.
    mission = dataclasses.replace(long_tiny_rooms(), operator_speed=0.05)
    sim = build_simulation(mission, METHODS["bodyguards-ring"](), seed=0, robots=3,
                           faults=FaultSpec((RobotFailure(1, 40.0),), packet_loss=0.2))
    held = {}  # survivor -> [(t, appointment time with robot_1 or None)]
    others = []  # (t, robot_0 has an appointment with robot_2)

    def record(s):
        for name in ("robot_0", "robot_2"):
            appointment = s.robots[int(name[-1])].view.appointments.get("robot_1")
            held.setdefault(name, []).append((s.t, appointment[1] if appointment else None))
        others.append((s.t, "robot_2" in s.robots[0].view.appointments))
    sim.listeners.append(record)
    assert sim.run() == "reached" and sim.safety.report.violations == 0
    given_up = []
    for name, samples in held.items():
        for (_, before), (t1, after) in zip(samples, samples[1:]):
            if before is not None and after is None and t1 > 40.0:
                assert t1 >= before + timeout  # waited the meeting timeout before giving up
                given_up.append(t1)
        assert samples[-1][1] is None, name  # and gave up in the end
    assert len(given_up) == 2
    assert any(has for t, has in others if t > max(given_up))  # the ring closed around it: 0 and 2 meet on


def test_failure_lists_and_overrides_are_the_cli_and_the_graph_nodes_one_rule():
    from bodyguards.world.faults import FaultSpec, RobotFailure, parse_failures, with_overrides

    assert parse_failures("1@100 2@250.5") == parse_failures("1@100,2@250.5") == (
        RobotFailure(1, 100.0), RobotFailure(2, 250.5))
    assert parse_failures("  ") == ()
    with pytest.raises(ValueError, match="'2-250'"):
        parse_failures("1@100 2-250")
    mission = FaultSpec(failures=(RobotFailure(0, 5.0),), packet_loss=0.1, pose_noise=0.2)
    assert with_overrides(mission) is mission
    changed = with_overrides(mission, failures=[RobotFailure(1, 9.0)], packet_loss=0.3)
    assert changed == FaultSpec(failures=(RobotFailure(1, 9.0),), packet_loss=0.3, pose_noise=0.2)
    assert with_overrides(mission, failures=()).failures == ()
    with pytest.raises(ValueError, match="packet_loss"):
        with_overrides(mission, packet_loss=1.5)

