"""The tablet page in a real browser (Debian's headless Chromium) against ``bodyguards run --serve`` on tiny_rooms.

One mission, watched from start to end: the page loads with no request leaving localhost,
draws the map, the operator and its path move, a robot's "heard N s ago" grows while it is
away and resets at contact, pause stops the operator and resume moves it on, and killing and
restarting the server makes the page reconnect by itself.
"""

from __future__ import annotations

import math
import signal

import pytest

from tablet_browser import (
    browser,
    free_port,
    have_browser,
    map_pixels,
    page_state,
    requested_hosts,
    start_mission,
    start_serving,
    wait_for,
)

pytestmark = pytest.mark.skipif(not have_browser(), reason="needs Debian's chromium and chromium-driver "
                                                           "(tools/system_packages.sh installs them)")
MISSION = "worlds/tiny_rooms.yaml"
PACE = 2.0  # fast enough to finish in a minute, slow enough to watch each step


@pytest.fixture
def page(tmp_path):
    port = free_port()
    procs = [start_mission(MISSION, port, PACE, tmp_path / "run1")]
    driver = browser(tmp_path / "profile")
    try:
        driver.get(f"http://127.0.0.1:{port}/")
        yield driver, port, procs, tmp_path
    finally:
        driver.quit()
        for proc in procs:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                proc.wait(timeout=30)


def _mission_time(driver):
    state = page_state(driver)
    return state["t"] if state else None


def _wait_sim(driver, seconds: float, timeout: float = 60.0) -> dict:
    """Waits until the mission clock has advanced by ``seconds`` [s] of simulated time."""
    start = _mission_time(driver)
    return wait_for(f"{seconds} s of mission time", lambda: (s := page_state(driver)) and s["t"] >= start + seconds
                    and s, timeout)


def test_the_page_follows_the_mission_and_survives_a_server_restart(page):
    driver, port, procs, tmp_path = page
    wait_for("the first state", lambda: page_state(driver))
    wait_for("the map", lambda: driver.execute_script("return window.tablet.mapVersion >= 0;"))
    pixels = wait_for("map pixels", lambda: (p := map_pixels(driver))["safe"] > 500 and p)
    assert pixels["occupied"] > 100  # walls the robots mapped, drawn in the legend's black

    # The operator walks its safe path: its position changes, and so does the path shown, or,
    # on a straight leg to one waypoint, the way left to that waypoint shrinks.
    first = wait_for("the operator moving", lambda: (s := page_state(driver))["operator"]["mode"] == "move" and s)
    later = _wait_sim(driver, 6.0)
    assert (later["operator"]["x"], later["operator"]["y"]) != (first["operator"]["x"], first["operator"]["y"])

    def ahead(state):
        return math.dist((state["operator"]["x"], state["operator"]["y"]), state["path"][0]) if state["path"] else 0.0

    assert later["path"] != first["path"] or ahead(later) < ahead(first)

    # Heard N s ago: grows while a robot is away, and starts again from zero when it is back.
    seen = {}

    def away_then_back():
        for r in page_state(driver)["robots"]:
            history = seen.setdefault(r["name"], [])
            if not history or history[-1] != r["ago"]:
                history.append(r["ago"])
            if max(history) >= 4.0 and history[-1] < 1.0 and max(history) > history[-1]:
                return r["name"]
        return None

    robot = wait_for("a robot heard again after being away", away_then_back, timeout=120.0, every=0.1)
    history = seen[robot]
    peak = history.index(max(history))
    growing = history[max(0, peak - 3):peak + 1]
    assert len(set(growing)) >= 3 and growing == sorted(growing)  # it grew while the robot was away
    cell = driver.find_element("css selector", f'#robots tr[data-robot="{robot}"] .ago').text
    assert cell.startswith("heard ") and cell.endswith(" s ago")

    # Pause stops the operator (the mission goes on); resume moves it on.
    wait_for("the operator moving again", lambda: (s := page_state(driver))["operator"]["mode"] == "move"
             and len(s["path"]) > 0 and s["status"] == "running", timeout=120.0)
    driver.find_element("id", "pause").click()
    held = wait_for("pause to take", lambda: (s := page_state(driver))["paused"] and s)
    after = _wait_sim(driver, 5.0)
    assert after["paused"] and after["status"] == "running"
    assert (after["operator"]["x"], after["operator"]["y"]) == (held["operator"]["x"], held["operator"]["y"])
    assert driver.find_element("id", "pause").text == "Resume"
    driver.find_element("id", "pause").click()
    wait_for("the operator moving after resume", lambda: (s := page_state(driver)) and not s["paused"] and
             (s["operator"]["x"], s["operator"]["y"]) != (held["operator"]["x"], held["operator"]["y"]))

    # Kill the server: the page says since when it is disconnected; restart it: it reconnects alone.
    procs[0].send_signal(signal.SIGKILL)
    procs[0].wait(timeout=30)
    wait_for("the page noticing", lambda: driver.execute_script("return document.body.dataset.conn;") == "closed")
    banner = driver.find_element("id", "banner")
    wait_for("the disconnected banner", lambda: banner.is_displayed() and "disconnected since" in banner.text)
    procs.append(start_mission(MISSION, port, PACE, tmp_path / "run2"))
    wait_for("the page reconnecting by itself",
             lambda: driver.execute_script("return window.tablet.connected && window.tablet.connects >= 2;"))
    wait_for("the restarted mission's state", lambda: (s := page_state(driver)) and s["t"] < later["t"])
    assert not banner.is_displayed()
    wait_for("the map again", lambda: map_pixels(driver)["safe"] > 500)

    hosts = requested_hosts(driver)
    assert hosts and set(hosts) == {"127.0.0.1"}, hosts  # nothing left localhost


def test_the_same_page_replays_a_recorded_bag_with_a_time_slider(tmp_path):
    from bodyguards import cli

    assert cli.main(["run", MISSION, "--bag", "--out", str(tmp_path / "run")]) == 0
    port = free_port()
    proc = start_serving(["replay", str(tmp_path / "run" / "mission.bag"), "--serve", f"127.0.0.1:{port}",
                          "--speed", "4", "--mission", MISSION], env={"BODYGUARDS_TABLET_KEY": "k3y"})
    driver = browser(tmp_path / "profile")
    try:
        driver.get(f"http://127.0.0.1:{port}/?key=wrong")
        assert "403" in driver.find_element("tag name", "body").text  # a key set: required, also on localhost
        driver.get(f"http://127.0.0.1:{port}/?key=k3y")  # the page passes it on to its websocket
        first = wait_for("the replay's state", lambda: page_state(driver))
        assert first["status"] == "replay" and first["goal"] is not None
        wait_for("the map", lambda: map_pixels(driver)["safe"] > 500)
        slider = driver.find_element("id", "slider")
        assert slider.is_displayed()
        wait_for("playback moving on", lambda: page_state(driver)["t"] > first["t"] + 4.0)
        driver.find_element("id", "pause").click()
        wait_for("playback paused", lambda: page_state(driver)["paused"])
        driver.execute_script("const s = document.getElementById('slider'); s.value = 20; "
                              "s.dispatchEvent(new Event('change'));")
        at = wait_for("the seek", lambda: (s := page_state(driver))["t"] == 20.0 and s)
        assert at["paused"] and at["event_count"] >= 1
        driver.execute_script("const s = document.getElementById('slider'); s.value = 1; "
                              "s.dispatchEvent(new Event('change'));")
        back = wait_for("the seek back", lambda: (s := page_state(driver))["t"] == 1.0 and s)
        assert back["event_count"] <= at["event_count"]
        assert set(requested_hosts(driver)) == {"127.0.0.1"}
    finally:
        driver.quit()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
