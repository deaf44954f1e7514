"""The tablet over a recorded bag: what a replay shows at a time, and its playback controls."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bodyguards import cli
from bodyguards.tablet import snapshot
from bodyguards.tablet.protocol import Command
from bodyguards.tablet.replay import Replayer, ReplaySession, clamp_time, load_bag

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert cli.main(["run", str(WORLDS / "tiny_rooms.yaml"), "--bag", "--out", str(out)]) == 0
    return load_bag(out / "mission.bag"), json.loads((out / "summary.json").read_text())


def test_a_bag_loads_with_the_operators_track_maps_and_events(recording):
    rec, summary = recording
    assert rec.start == pytest.approx(0.0, abs=0.6)
    assert rec.end == pytest.approx(summary["sim_time_s"], abs=0.6)
    assert len(rec.maps) >= 2 and rec.plans and rec.adversaries
    assert sum(1 for e in rec.events if e[1] == "return") == summary["return_events"]
    assert {"robot_0", "robot_1"} <= set(rec.poses)


def test_the_picture_at_a_time_is_what_was_recorded_by_then(recording):
    rec, _ = recording
    replay = Replayer(rec)
    early, late = replay.state(rec.start, False, 1.0), replay.state(rec.end, False, 1.0)
    assert late["event_count"] >= early["event_count"]
    assert (late["operator"]["x"], late["operator"]["y"]) == pytest.approx(rec.poses["operator"][-1][1])
    layers_early, v_early = replay.layers(rec.start + 1.0)
    layers_late, v_late = replay.layers(rec.end)
    assert v_late > v_early >= 0
    assert (layers_late != snapshot.UNKNOWN).sum() > (layers_early != snapshot.UNKNOWN).sum()
    assert late["replay"] == {"start": rec.start, "end": rec.end} and late["goal"] is None
    assert late["robots"] and all(r["ago"] >= 0 and not r["link"] for r in late["robots"])
    json.dumps(late, allow_nan=False)


def test_playback_runs_pauses_and_seeks_within_the_recording(recording):
    rec, _ = recording
    session = ReplaySession(rec, "127.0.0.1", 0, speed=4.0)
    session.advance(1.0)
    assert session.t == pytest.approx(rec.start + 4.0)
    session.controls.apply(Command("pause"))
    session.advance(10.0)
    assert session.t == pytest.approx(rec.start + 4.0)
    session.controls.apply(Command("seek", t=30.0))
    session.advance(10.0)
    assert session.t == 30.0
    _, state = session.hub.state()
    assert json.loads(state)["t"] == 30.0 and json.loads(state)["paused"]
    session.controls.apply(Command("seek", t=1e9))
    session.advance(0.0)
    assert session.t == rec.end
    assert clamp_time(rec, float("nan")) == rec.start and clamp_time(rec, -5.0) == rec.start


def test_what_is_not_a_mission_bag_is_refused_clearly(tmp_path):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag at all")
    with pytest.raises(ValueError, match="not a readable mission bag"):
        load_bag(junk)
    with pytest.raises(ValueError):
        load_bag(tmp_path / "missing.bag")
    assert cli.main(["replay", str(junk), "--serve", "127.0.0.1:0"]) == 1
