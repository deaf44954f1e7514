"""The test bed's control channel (``field/control.py``) and a platform's end of it
(``ros/sim_hosting.py``): reports round-trip, malformed ones are refused with a reason, and a
sim_node hosts only the agents it is given. No root and no ROS master needed.
"""

from __future__ import annotations

import json
import os
import stat
import time

import numpy as np
import pytest

from bodyguards.field import control
from bodyguards.field.air import Air
from bodyguards.field.testbed import TestbedConfig as BedConfig  # not a test class
from bodyguards.field.testbed_net import Hosts
from bodyguards.ros import params
from bodyguards.ros.sim_hosting import Hosting, hosting_of
from bodyguards.ros.sim_node_params import SimNodeParams

AGENTS = ("operator", "robot_0", "robot_1")


def test_reports_round_trip_through_their_datagrams():
    pose = control.Report("pose", "robot_0", 12.5, (3.25, -1.0))
    end = control.Report("end", "operator", 80.0, status="reached")
    assert control.parse(pose.encode(), AGENTS) == pose
    assert control.parse(end.encode(), AGENTS) == end
    assert control.parse(control.Report("end", control.REFEREE, 0.0, status="timeout").encode(), AGENTS).agent == \
        control.REFEREE


@pytest.mark.parametrize("data, reason", [
    (b"\xff\xfe", "not JSON"),
    (b"[1, 2]", "not a JSON object"),
    (b"{" + b" " * 600 + b"}", "over 512"),
    (json.dumps({"kind": "teleport", "agent": "robot_0", "t": 1}).encode(), "kind"),
    (json.dumps({"kind": "pose", "agent": "robot_7", "t": 1, "x": 0, "y": 0}).encode(), "not of this mission"),
    (json.dumps({"kind": "pose", "agent": "robot_0", "t": 1, "x": "0", "y": 0}).encode(), "x: expected"),
    (b'{"kind": "pose", "agent": "robot_0", "t": 1, "x": NaN, "y": 0}', "x: expected a finite number"),
    (json.dumps({"kind": "pose", "agent": "robot_0", "t": True, "x": 0, "y": 0}).encode(), "t: expected"),
    (json.dumps({"kind": "end", "agent": "operator", "t": 1, "status": ""}).encode(), "status"),
    (json.dumps({"kind": "end", "agent": "operator", "t": 1, "status": "x" * 40}).encode(), "status"),
])
def test_malformed_reports_are_refused_with_the_reason(data, reason):
    with pytest.raises(control.ControlError, match=reason):
        control.parse(data, AGENTS)


def test_sockets_in_a_private_directory_carry_reports_and_count_what_they_refuse(tmp_path):
    channel = control.make_directory(tmp_path / "control")
    assert stat.S_IMODE(os.stat(channel).st_mode) == 0o700  # only this user may talk on it
    referee = control.ControlSocket(channel, control.REFEREE)
    robot = control.ControlSocket(channel, "robot_0")
    try:
        assert robot.send(control.REFEREE, control.Report("pose", "robot_0", 1.0, (2.0, 3.0)))
        robot.sock.sendto(b"garbage", str(referee.path))
        assert not robot.send("robot_1", control.Report("pose", "robot_0", 1.0, (2.0, 3.0)))  # nobody there yet
        control.wait_readable(referee, 2.0)
        time.sleep(0.05)
        reports, refused = referee.receive(AGENTS)
        assert reports == [control.Report("pose", "robot_0", 1.0, (2.0, 3.0))]
        assert len(refused) == 1 and "not JSON" in refused[0]
        assert referee.receive(AGENTS) == ([], [])
    finally:
        robot.close()
        referee.close()
    assert not list(channel.iterdir())


def test_a_platform_hosts_only_its_agent_and_hears_the_referees_end(tmp_path):
    channel = control.make_directory(tmp_path / "control")
    referee = control.ControlSocket(channel, control.REFEREE)
    hosting = Hosting(["robot_1"], AGENTS, str(channel), start_wall=time.time() + 5.0)
    try:
        assert hosting.hosts("robot_1") and not hosting.hosts("robot_0") and not hosting.hosts("operator")
        assert hosting.on_schedule and hosting.schedule_start() - time.monotonic() == pytest.approx(5.0, abs=0.5)
        hosting.report(4.0, {"robot_0": (0.0, 0.0), "robot_1": (1.5, 2.5), "operator": (9.0, 9.0)})
        control.wait_readable(referee, 2.0)
        reports, _ = referee.receive(AGENTS)
        assert reports == [control.Report("pose", "robot_1", 4.0, (1.5, 2.5))]  # its own agent only
        assert hosting.poll_end() is None
        referee.send("robot_1", control.Report("end", "operator", 0.0, status="reached"))  # not the referee's word
        referee.send("robot_1", control.Report("end", control.REFEREE, 0.0, status="reached"))
        control.wait_readable(hosting.socket, 2.0)
        time.sleep(0.05)
        assert hosting.poll_end() == "reached"
    finally:
        hosting.close()
        referee.close()


def test_without_agents_a_sim_node_hosts_the_whole_mission_on_its_own_schedule():
    hosting = Hosting([], AGENTS)
    assert all(hosting.hosts(a) for a in AGENTS) and not hosting.on_schedule and hosting.poll_end() is None
    hosting.report(1.0, {})  # no channel: nothing to tell


def _node(**given) -> SimNodeParams:
    base = dict(mission="tiny_rooms", worlds_dir="", platform="kinematic", robots=0, seed=0, method="bodyguards",
                rate=1.0, dt=0.5, time_limit=0.0, map_period=1.0, comm_range=0.0, out="", exit_on_done=True,
                world_frame="world", startup_timeout=1.0, fail="", pose_noise=-1.0, range_noise=-1.0)
    return SimNodeParams(**{**base, **given})


def test_bad_hosting_parameters_are_named(tmp_path):
    with pytest.raises(params.ParamError, match=r"~agents: robot_5 not of this mission"):
        hosting_of(_node(agents=("robot_5",)), ["robot_0", "robot_1"])
    with pytest.raises(params.ParamError, match="~agents: the stage platform"):
        hosting_of(_node(agents=("robot_0",), platform="stage"), ["robot_0"])
    with pytest.raises(params.ParamError, match="~control_dir: a platform on the control channel hosts exactly one"):
        hosting_of(_node(agents=("robot_0", "robot_1"), control_dir=str(tmp_path)), ["robot_0", "robot_1"])
    with pytest.raises(params.ParamError, match=r"~control_dir: .*cannot bind"):
        hosting_of(_node(agents=("robot_0",), control_dir=str(tmp_path / "missing")), ["robot_0"])


def test_test_bed_settings_are_checked_and_its_names_fit_the_kernels_limits():
    with pytest.raises(ValueError, match="loss"):
        BedConfig(loss=1.0)
    with pytest.raises(ValueError, match="rate"):
        BedConfig(rate=0.0)
    hosts = Hosts([f"robot_{k}" for k in range(12)] + ["operator"], Air(), tag="4194304")
    devices = [h.device for h in hosts.hosts.values()]
    assert len(set(devices)) == len(devices) and all(len(d) <= 15 for d in devices)  # IFNAMSIZ - 1
    assert len({h.address for h in hosts.hosts.values()}) == 13
    with pytest.raises(ValueError, match="agents"):
        Hosts([], Air())


def test_a_restart_names_a_robot_of_the_team_and_a_time():
    assert BedConfig(restart="robot_1@60").restart_at() == ("robot_1", 60.0)
    assert BedConfig().restart_at() is None
    for bad in ("operator@60", "robot_1", "robot_1@-5", "robot_1@soon", "robot_1@inf", "@60"):
        with pytest.raises(ValueError, match="restart: expected ROBOT@T"):
            BedConfig(restart=bad)


def test_a_restarted_platform_stands_where_its_base_stopped_at_the_mission_time_it_gives():
    from bodyguards.graph.sim_world import PlannedElsewhere, SimWorld
    from bodyguards.sim.runner import build_simulation
    from bodyguards.world.mission import load_mission

    sim = build_simulation(load_mission("worlds/tiny_rooms.yaml"), PlannedElsewhere("bodyguards"), robots=2)
    world = SimWorld(sim)
    start = world.frame("robot_1")
    free = sim.truth.known_free()
    y, x = [int(v) for v in np.argwhere(free)[len(np.argwhere(free)) // 2]]
    where = sim.truth.center_of((x, y))
    hosting = Hosting(["robot_1"], AGENTS)
    hosting.restart(world, [42.0, *where])
    assert world.agent("robot_1").view.position == where and sim.t == 42.0
    assert world.frame("robot_1") == start  # its map frame is still where it first started
    hosting.restart(world, [])  # nothing to resume
    with pytest.raises(params.ParamError, match=r"~resume: expected \[t, x, y\]"):
        hosting.restart(world, [1.0, 2.0])
    with pytest.raises(params.ParamError, match=r"~resume: .*not free space"):
        hosting.restart(world, [50.0, -100.0, -100.0])
    with pytest.raises(params.ParamError, match=r"~resume: .*only a robot's platform"):
        Hosting(["operator"], AGENTS).restart(world, [1.0, *where])


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to make network namespaces")
def test_clean_removes_only_the_namespaces_of_beds_whose_referee_is_gone():
    import subprocess

    from bodyguards.field.testbed_net import remove_orphans

    dead = 4194304 + 1  # above the kernel's largest pid: no such process
    orphan, alive = f"bgtb0n{dead}", f"bgtb0n{os.getpid()}"
    for ns in (orphan, alive):
        subprocess.run(["ip", "netns", "add", ns], check=True)
    try:
        assert orphan in remove_orphans()
        listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        assert orphan not in listed and alive in listed
    finally:
        for ns in (orphan, alive):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
