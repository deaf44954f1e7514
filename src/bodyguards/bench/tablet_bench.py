"""``bodyguards bench tablet``: a mission served to no client, to one that never reads, to one that reads.

Each case runs the same mission, unpaced (as fast as it can), while serving the tablet on a
free loopback port, and prints simulated seconds per wall second with the server's figures:
messages dropped for slow clients, the stuck client's outbox length and the process's peak
memory. The stuck client completes the websocket handshake and then reads nothing, with a 4 KiB
receive buffer; the server's heartbeat is set longer than the run so that it stays connected.
A client that never reads must not change the speed: its outbox is bounded and the mission
never waits for the server.
"""

from __future__ import annotations

import asyncio
import json
import math
import resource
import socket
import threading
import time
from pathlib import Path

from bodyguards.bench.options import positive_int
from bodyguards.sim.runner import build_simulation
from bodyguards.strategy.registry import METHODS

DEFAULT_MISSION = Path(__file__).resolve().parents[3] / "worlds" / "office.yaml"
CASES = ("no client", "never reads", "reads")
STUCK_FOR_S = 3600.0  # [s] heartbeat of the bench's server: longer than any run
HANDSHAKE = (b"GET /ws HTTP/1.1\r\nHost: bench\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")


def add_parser(suites) -> None:
    """``bench tablet`` and its options."""
    p = suites.add_parser("tablet", help="mission speed while serving the tablet: no client, a stuck one, a reader")
    p.add_argument("--mission", default=None, help="mission YAML (default worlds/office.yaml)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repeats", type=positive_int, default=1, help="runs of each case, interleaved; medians printed")
    p.add_argument("--json", action="store_true")


def _stuck_client(port: int) -> socket.socket:
    """A websocket client that completes the handshake and then never reads a byte."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connecting: the window stays small
    sock.connect(("127.0.0.1", port))
    sock.sendall(HANDSHAKE)
    return sock


def _reading_client(url: str, stop: threading.Event, counts: dict) -> threading.Thread:
    import aiohttp

    async def read() -> None:
        async with aiohttp.ClientSession() as session, session.ws_connect(url + "ws") as ws:
            while not stop.is_set():
                try:
                    msg = await asyncio.wait_for(ws.receive(), 0.5)
                except asyncio.TimeoutError:
                    continue
                if msg.type != aiohttp.WSMsgType.TEXT:
                    break
                counts["messages"] = counts.get("messages", 0) + 1

    thread = threading.Thread(target=lambda: asyncio.run(read()), daemon=True)
    thread.start()
    return thread


def run_case(mission, case: str, seed: int) -> dict:
    """One served run of ``mission``; returns its figures."""
    from bodyguards.tablet.live import TabletSession
    from bodyguards.tablet.server import ServerConfig

    sim = build_simulation(mission, METHODS["bodyguards"](), seed=seed)
    # No heartbeat: the stuck client stays connected for the whole run (with one it is closed
    # after about 1.5 heartbeats, which would make its case easier than it is).
    session = TabletSession(sim, "127.0.0.1", 0, pace=math.inf, config=ServerConfig(heartbeat=STUCK_FOR_S))
    url = session.start()
    stop, counts, client, reader = threading.Event(), {}, None, None
    if case == "never reads":
        client = _stuck_client(session.server.port)
    elif case == "reads":
        reader = _reading_client(url, stop, counts)
    time.sleep(0.5)  # let the client connect before the clock starts
    t0 = time.perf_counter()
    session.after_step(sim)
    sim.run(progress=lambda t: session.after_step(sim))
    wall = time.perf_counter() - t0
    stats = session.server.stats()
    outboxes = [len(c.outbox) for c in list(session.server.clients)]
    connected = stats["clients"]
    stop.set()
    if reader is not None:
        reader.join(timeout=5.0)
    session.close()
    if client is not None:
        client.close()
    return {"case": case, "status": sim.status, "sim_time_s": sim.t, "wall_time_s": wall,
            "realtime_ratio": sim.t / wall if wall > 0 else None, "dropped": stats["dropped"],
            "largest_outbox": max(outboxes, default=0), "messages_read": counts.get("messages", 0),
            "clients_at_end": connected,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main(args) -> int:
    """Runs the three cases ``--repeats`` times, interleaved; prints each run and the medians."""
    import statistics

    from bodyguards.world.mission import load_mission

    mission = load_mission(args.mission or DEFAULT_MISSION)
    ratios = {case: [] for case in CASES}
    for _ in range(args.repeats):
        for case in CASES:
            record = run_case(mission, case, args.seed)
            ratios[case].append(record["realtime_ratio"])
            if args.json:
                print(json.dumps(record), flush=True)
            else:
                print(f"{mission.name}, {case:11s}: {record['sim_time_s']:.0f} s simulated in "
                      f"{record['wall_time_s']:.2f} s wall ({record['realtime_ratio']:.1f}x real time), "
                      f"{record['status']}; dropped {record['dropped']}, largest outbox {record['largest_outbox']}, "
                      f"read {record['messages_read']}, clients at the end {record['clients_at_end']}, "
                      f"peak RSS {record['peak_rss_mb']:.0f} MB", flush=True)
    medians = {case: statistics.median(r) for case, r in ratios.items()}
    if args.json:
        print(json.dumps({"median_realtime_ratio": medians}))
    else:
        print("median x real time: " + ", ".join(f"{case} {m:.1f}" for case, m in medians.items()))
    return 0
