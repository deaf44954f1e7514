"""The tablet's server on a real socket: key, commands, bad messages, reconnect storms, a stuck client."""

from __future__ import annotations

import asyncio
import json
import signal
import socket
import threading

import aiohttp
import numpy as np
import pytest

from bodyguards.tablet.access import Access
from bodyguards.tablet.deltas import apply_map_message
from bodyguards.tablet.protocol import Controls
from bodyguards.tablet.server import Hub, ServerConfig, TabletServer
from conftest import ascii_grid


@pytest.fixture
def served():
    """A server on a free loopback port, with a map and a state published; stopped after the test."""
    servers = []

    def make(key=None, **config):
        grid = ascii_grid(["." * 30] * 20)
        hub = Hub(grid)
        hub.publish_map(np.zeros(grid.shape, np.uint8), 0)
        hub.publish_state({"type": "state", "t": 0.0})
        server = TabletServer(hub, Controls(), Access("127.0.0.1", key), 0, ServerConfig(**config))
        server.start()
        servers.append(server)
        return server

    yield make
    for server in servers:
        server.stop()


async def _first(ws, kind, timeout=5.0):
    while True:
        msg = await asyncio.wait_for(ws.receive(), timeout)
        assert msg.type == aiohttp.WSMsgType.TEXT, msg
        data = json.loads(msg.data)
        if data["type"] == kind:
            return data


def test_page_and_assets_are_served_and_reference_nothing_outside(served):
    server = served()

    async def fetch():
        async with aiohttp.ClientSession() as session:
            pages = {}
            for path in ("", "static/tablet.js", "static/tablet.css"):
                async with session.get(server.url + path) as r:
                    assert r.status == 200, path
                    pages[path] = await r.text()
            async with session.get(server.url + "static/../server.py") as r:
                assert r.status in (403, 404)
            return pages

    pages = asyncio.run(fetch())
    for text in pages.values():
        assert "http://" not in text and "https://" not in text  # every asset is the package's own
    assert "/static/tablet.js" in pages[""]


def test_the_wrong_key_is_refused_and_counted_the_right_one_gets_the_map(served):
    server = served(key="s3cret")

    async def scenario():
        async with aiohttp.ClientSession() as session:
            for query in ("", "?key=wrong", "?key=s3cre"):
                async with session.get(server.url + query) as r:
                    assert r.status == 403
                with pytest.raises(aiohttp.WSServerHandshakeError):
                    await session.ws_connect(server.url + "ws" + query)
            async with session.get(server.url + "?key=s3cret") as r:
                assert r.status == 200
            async with session.ws_connect(server.url + "ws?key=s3cret") as ws:
                frame = await _first(ws, "map")
                assert frame["full"] and (frame["width"], frame["height"]) == (30, 20)

    asyncio.run(scenario())
    assert server.stats()["rejected"]["bad_key"] == 6


def test_commands_reach_the_controls_and_bad_messages_are_answered_not_fatal(served):
    server = served()

    async def scenario():
        async with aiohttp.ClientSession() as session, session.ws_connect(server.url + "ws") as ws:
            for bad in ("{oops", "[]", '{"type": "teleport", "x": 3}', '{"type": "ack", "id": "x"}', "x" * 5000):
                await ws.send_str(bad)
                assert (await _first(ws, "error"))["reason"]
            await ws.send_str('{"type": "seek", "t": 3}')  # a replay's command, not a live mission's
            assert (await _first(ws, "error"))["reason"] == "not_here"
            await ws.send_bytes(b"\x01\x02")
            assert (await _first(ws, "error"))["reason"] == "not_text"
            await ws.send_str('{"type": "pause"}')
            assert (await _first(ws, "done"))["command"] == "pause"
            assert server.controls.paused
            await ws.send_str('{"type": "ack", "id": 3}')
            await _first(ws, "done")
            await ws.send_str('{"type": "resume"}')
            await _first(ws, "done")
        return server.controls.take_acks()

    assert asyncio.run(scenario()) == [3]
    assert not server.controls.paused
    rejected = server.stats()["rejected"]
    assert rejected == {"not_json": 1, "not_object": 1, "unknown_type": 1, "bad_id": 1, "too_long": 1, "not_text": 1,
                        "not_here": 1}


def test_a_map_change_reaches_a_connected_client_as_a_delta(served):
    server = served()

    async def scenario():
        async with aiohttp.ClientSession() as session, session.ws_connect(server.url + "ws") as ws:
            held = apply_map_message(None, await _first(ws, "map"))
            changed = held.copy()
            changed[3:5, 10:12] = 5
            server.hub.publish_map(changed, 1)
            delta = await _first(ws, "map")
            assert not delta["full"] and (delta["w"], delta["h"]) == (2, 2)
            return apply_map_message(held, delta), changed

    held, changed = asyncio.run(scenario())
    assert (held == changed).all()


HANDSHAKE = (b"GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")


def _reset(port: int) -> None:
    """A websocket opened and dropped without a close handshake (TCP reset)."""
    raw = socket.create_connection(("127.0.0.1", port))
    raw.sendall(HANDSHAKE)
    raw.recv(1024)
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
    raw.close()


def test_a_thousand_rapid_reconnects_are_handled_and_the_server_still_serves(served):
    server = served()

    async def storm():
        async with aiohttp.ClientSession() as session:
            for _ in range(800):
                ws = await session.ws_connect(server.url + "ws")
                await ws.close()
            for _ in range(200):
                await asyncio.to_thread(_reset, server.port)
            async with session.ws_connect(server.url + "ws") as ws:
                return await _first(ws, "map")

    assert asyncio.run(storm())["full"]
    for _ in range(100):
        if server.stats()["clients"] == 0:
            break
        threading.Event().wait(0.05)
    stats = server.stats()
    assert stats["connections"] == 1001 and stats["clients"] == 0


def test_more_clients_than_allowed_are_refused(served):
    server = served(max_clients=2)

    async def scenario():
        async with aiohttp.ClientSession() as session:
            a = await session.ws_connect(server.url + "ws")
            b = await session.ws_connect(server.url + "ws")
            with pytest.raises(aiohttp.WSServerHandshakeError) as err:
                await session.ws_connect(server.url + "ws")
            assert err.value.status == 503
            await a.close()
            await b.close()

    asyncio.run(scenario())
    assert server.stats()["rejected"]["too_many_clients"] == 1


def test_a_client_that_never_reads_loses_old_messages_and_never_blocks_publishing(served):
    server = served(outbox_limit=4, state_rate=200.0)
    host, port = "127.0.0.1", server.port
    stuck = socket.create_connection((host, port))
    stuck.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    stuck.sendall(HANDSHAKE)
    try:
        big = {"type": "state", "pad": "x" * 50_000}
        for i in range(400):  # ~20 MB offered to a client that reads none of it
            server.hub.publish_state({**big, "seq": i})  # returns at once: the hub never waits
            threading.Event().wait(0.01)
        stats = server.stats()
        assert stats["clients"] == 1 and stats["dropped"] > 0
        client = next(iter(server.clients))
        assert len(client.outbox) <= 4
    finally:
        stuck.close()


def test_a_state_with_nan_is_not_sent_and_the_previous_one_stays():
    hub = Hub()
    hub.publish_state({"type": "state", "t": 1.0})
    seq, before = hub.state()
    hub.publish_state({"type": "state", "t": float("nan")})
    assert hub.state() == (seq, before) and hub.unsendable == 1


def test_a_served_mission_goes_on_through_bad_keys_bad_messages_and_a_reconnect_storm(tmp_path):
    from tablet_browser import free_port, start_mission

    port = free_port()
    proc = start_mission("worlds/tiny_rooms.yaml", port, 3.0, tmp_path, env={"BODYGUARDS_TABLET_KEY": "k3y"})
    url = f"http://127.0.0.1:{port}/"

    async def abuse():
        async with aiohttp.ClientSession() as session:
            for query in ("", "?key=wrong"):
                with pytest.raises(aiohttp.WSServerHandshakeError):
                    await session.ws_connect(url + "ws" + query)
            async with session.ws_connect(url + "ws?key=k3y") as ws:
                for bad in ("{", "[]", '{"type": "goto"}', "x" * 3000):
                    await ws.send_str(bad)
                    await _first(ws, "error")
                first = await _first(ws, "state")
            for _ in range(1000):
                ws = await session.ws_connect(url + "ws?key=k3y")
                await ws.close()
            async with session.ws_connect(url + "ws?key=k3y") as ws:
                while (state := await _first(ws, "state", timeout=30.0))["status"] == "running":
                    pass
            return first, state

    try:
        first, last = asyncio.run(abuse())
        assert last["status"] == "reached" and last["t"] > first["t"]
    finally:
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "reached"
    assert "rejected {'bad_key': 2, 'not_json': 1, 'not_object': 1, 'unknown_type': 1, 'too_long': 1}" in out
