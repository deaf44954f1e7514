"""The simulator behind the tablet (no server, no clock): what is published, pause, acknowledgements."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS
from bodyguards.tablet import snapshot
from bodyguards.tablet.live import Pacer, SimTablet
from bodyguards.tablet.protocol import Command, Controls
from bodyguards.tablet.server import Hub
from bodyguards.world import load_mission

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def _served_sim():
    sim = build_simulation(load_mission(WORLDS / "tiny_rooms.yaml"), METHODS["bodyguards"](), seed=0)
    for agent in [sim.operator, *sim.robots]:
        agent.trajectory.append((0.0, *agent.view.position))
    hub, controls = Hub(sim.operator.view.knowledge.grid), Controls()
    slept = []
    tablet = SimTablet(hub, controls, Pacer(2.0, clock=lambda: sum(slept), sleep=slept.append))
    return sim, hub, controls, tablet, slept


def _step(sim, tablet, n=1):
    for _ in range(n):
        if sim.status is None:
            sim.step()
            tablet.after_step(sim)


def test_published_state_and_map_are_the_operators_knowledge():
    sim, hub, _, tablet, slept = _served_sim()
    _step(sim, tablet, 40)
    _, text = hub.state()
    state = json.loads(text)
    layers, version, _ = hub.map()
    assert version == sim.operator.view.knowledge.version == state["map_version"]
    assert (layers == snapshot.map_layers(sim.operator.view.knowledge)).all()
    known = sim.operator.view.knowledge.grid.data >= 0
    assert ((layers != snapshot.UNKNOWN) | ~known).all() and not (layers[~known] == snapshot.SAFE).any()
    assert state["t"] == sim.t and (state["operator"]["x"], state["operator"]["y"]) == sim.operator.view.position
    assert {r["name"] for r in state["robots"]} == {r.view.name for r in sim.robots}
    assert len(state["adversaries"]) == len(sim.operator.view.knowledge.adversaries)
    assert sim.estimates and state["estimate"] == sim.estimates[-1][1]  # what the operator last estimated
    assert sum(slept) == pytest.approx(sim.t / 2.0)  # paced at twice real time, on the injected clock


def test_pause_holds_the_operator_while_the_mission_goes_on_and_resume_releases_it():
    sim, _hub, controls, tablet, _ = _served_sim()
    _step(sim, tablet, 1)
    while sim.status is None and not sim.operator.view.plan.waypoints:
        _step(sim, tablet)
    controls.apply(Command("pause"))
    _step(sim, tablet)  # the pause applies from the next step
    held, t_held = sim.operator.view.position, sim.t
    robots = [r.view.position for r in sim.robots]
    _step(sim, tablet, 20)
    assert sim.operator.view.position == held and sim.t > t_held and sim.status is None
    assert [r.view.position for r in sim.robots] != robots  # only the operator stopped
    assert sim.operator_known_safe()
    controls.apply(Command("resume"))
    _step(sim, tablet, 10)
    assert sim.operator.view.position != held
    kinds = [e["kind"] for e in tablet.log.entries]
    assert "pause" in kinds and "resume" in kinds


def test_new_adversaries_are_alerts_until_acknowledged_and_events_are_logged():
    sim, _, controls, tablet, _ = _served_sim()
    while sim.status is None and not tablet.log.open_alerts():
        _step(sim, tablet)
    alert = tablet.log.open_alerts()[0]
    assert alert["kind"] == "adversary" and alert["at"] is not None
    controls.apply(Command("ack", alert["id"]))
    controls.apply(Command("ack", 10_000))  # no such alert: ignored
    _step(sim, tablet)
    assert alert["id"] not in [a["id"] for a in tablet.log.open_alerts()]
    assert any(e["kind"] == "return" for e in tablet.log.entries)


def test_an_unpaced_run_never_sleeps_and_ends_as_without_the_tablet():
    sim, _, _, tablet, slept = _served_sim()
    tablet.pacer = Pacer(math.inf, clock=lambda: 0.0, sleep=slept.append)
    plain = build_simulation(load_mission(WORLDS / "tiny_rooms.yaml"), METHODS["bodyguards"](), seed=0)
    assert plain.run() == "reached"
    while sim.status is None:
        _step(sim, tablet)
    assert not slept
    assert sim.status == plain.status and sim.t == plain.t
    assert np.allclose(sim.operator.view.position, plain.operator.view.position)


def test_serve_refuses_bad_settings_with_a_clear_error(tmp_path, capsys, monkeypatch):
    import socket

    from bodyguards import cli

    mission = str(WORLDS / "tiny_rooms.yaml")
    monkeypatch.delenv("BODYGUARDS_TABLET_KEY", raising=False)
    assert cli.main(["run", mission, "--out", str(tmp_path), "--pace", "2"]) == 1
    assert "--pace: needs --serve" in capsys.readouterr().err
    assert cli.main(["run", mission, "--out", str(tmp_path), "--serve", "0.0.0.0:0"]) == 1
    assert "needs the mission's shared key" in capsys.readouterr().err
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert cli.main(["run", mission, "--out", str(tmp_path), "--serve", f"127.0.0.1:{port}"]) == 1
    assert f"--serve 127.0.0.1:{port}" in capsys.readouterr().err
    for bad in (["--serve", "127.0.0.1:http"], ["--serve", "70000"], ["--serve", "9", "--pace", "0"]):
        with pytest.raises(SystemExit):
            cli.main(["run", mission, "--out", str(tmp_path), *bad])
    assert not (tmp_path / "summary.json").exists()  # nothing ran
