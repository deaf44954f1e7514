#!/usr/bin/env python3
"""Screenshot of the tablet page mid-run: docs/tablet_office.png for the README.

Usage (after `make build`, with build/devel/setup.bash sourced):
    .venv/bin/python tools/tablet_screenshot.py [--mission worlds/office.yaml] [--at 240] [--pace 20]
Runs `bodyguards run MISSION --serve` on a free loopback port, opens the page in Debian's headless
Chromium and saves the screenshot once the mission clock reaches --at seconds.
"""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test" / "python"))

from tablet_browser import browser, free_port, page_state, start_mission, wait_for  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mission", default="worlds/office.yaml")
    parser.add_argument("--at", type=float, default=240.0, help="mission time of the screenshot [s]")
    parser.add_argument("--pace", type=float, default=20.0)
    parser.add_argument("--out", default=str(ROOT / "docs" / "tablet_office.png"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        port = free_port()
        proc = start_mission(args.mission, port, args.pace, Path(tmp) / "run")
        driver = browser(Path(tmp) / "profile")
        try:
            driver.get(f"http://127.0.0.1:{port}/")
            wait_for(f"mission time {args.at:g} s", lambda: (s := page_state(driver)) and s["t"] >= args.at,
                     timeout=600.0)
            driver.save_screenshot(args.out)
            state = page_state(driver)
        finally:
            driver.quit()
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
    print(f"wrote {args.out} at t = {state['t']:.0f} s ({state['status']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
