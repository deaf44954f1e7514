"""Helpers for driving the tablet page in Debian's headless Chromium (Selenium, /usr/bin/chromedriver).

Used by test_tablet_browser.py and tools/tablet_screenshot.py. Nothing is downloaded: the
browser and its driver come from Debian's chromium and chromium-driver packages, and Selenium
is given the driver's path, so its Selenium Manager never runs.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, List, Optional
from urllib.parse import urlparse

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
ROOT = Path(__file__).resolve().parents[2]
# The machine's network may be closed: without these Chromium floods it with background requests.
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-dev-shm-usage", "--window-size=1280,800")


NETWORK_SCHEMES = ("http", "https", "ws", "wss", "ftp")


def have_browser() -> bool:
    """Whether Debian's chromium and chromium-driver are installed."""
    return CHROMIUM.exists() and CHROMEDRIVER.exists()


def free_port() -> int:
    """A loopback port that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_mission(mission: str, port: int, pace: float, out: Path, extra: tuple = (),
                  env: Optional[dict] = None) -> subprocess.Popen:
    """``bodyguards run MISSION --serve 127.0.0.1:PORT --pace PACE`` in the background, once it serves."""
    return start_serving(["run", str(ROOT / mission), "--serve", f"127.0.0.1:{port}", "--pace", str(pace),
                          "--out", str(out), *extra], env)


def start_serving(arguments: list, env: Optional[dict] = None) -> subprocess.Popen:
    """``bodyguards ARGUMENTS...`` in the background, once it prints that it serves the tablet.

    ``env``: variables added to this process's environment.
    """
    cmd = [sys.executable, "-m", "bodyguards.cli", *arguments]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT,
                            env={**os.environ, **(env or {})})
    for line in proc.stdout:
        if line.startswith(("tablet: serving", "tablet: replaying")):
            return proc
    proc.wait()
    raise RuntimeError(f"{' '.join(cmd)} did not start serving (exit {proc.returncode})")


def browser(profile: Path):
    """A headless Chromium with a fresh profile, logging its network requests."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    os.environ.setdefault("SE_AVOID_STATS", "true")
    return webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=options)


def requested_hosts(driver) -> List[str]:
    """Hosts of every network request and websocket made so far (from Chromium's performance log).

    Only URLs that reach a network count (http, https, ws, wss, ftp); the browser's own pages
    (chrome://, data:, blob:) never leave it.
    """
    import json

    hosts = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        params = message.get("params", {})
        url = None
        if message.get("method") == "Network.requestWillBeSent":
            url = params.get("request", {}).get("url")
        elif message.get("method") == "Network.webSocketCreated":
            url = params.get("url")
        if url and urlparse(url).scheme in NETWORK_SCHEMES:
            hosts.append(urlparse(url).hostname)
    return hosts


def wait_for(what: str, check: Callable[[], Optional[object]], timeout: float = 60.0, every: float = 0.2):
    """Polls ``check`` until it returns something truthy; fails naming ``what`` after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while True:
        value = check()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(every)


def page_state(driver) -> Optional[dict]:
    """The page's last state message (``window.tablet.state``)."""
    return driver.execute_script("return window.tablet && window.tablet.state;")


def map_pixels(driver) -> dict:
    """Counts of the canvas's pixels in the safe-to-walk white and the occupied black of the legend."""
    return driver.execute_script("""
        const c = document.getElementById('map'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let safe = 0, occupied = 0;
        for (let i = 0; i < d.length; i += 4) {
          if (d[i] === 255 && d[i + 1] === 255 && d[i + 2] === 255) safe++;
          else if (d[i] === 26 && d[i + 1] === 26 && d[i + 2] === 26) occupied++;
        }
        return {safe, occupied};""")
