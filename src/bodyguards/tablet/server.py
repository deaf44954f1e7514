"""The tablet's web server (aiohttp): the page, its vendored assets and one websocket per client.

The mission side (a simulator loop, or a ROS node's timer) hands its newest state and map to a
:class:`Hub` from its own thread and never waits for a client. The server, on an asyncio loop in
a thread of its own, sends each client the newest state at most ``state_rate`` times a second
through a bounded :class:`~bodyguards.tablet.outbox.Outbox` and the map as deltas made at
sending time (:class:`~bodyguards.tablet.deltas.MapSync`).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Set

import numpy as np
from aiohttp import WSMsgType, web

from bodyguards import core
from bodyguards.tablet.access import Access
from bodyguards.tablet.deltas import MapSync
from bodyguards.tablet.outbox import Outbox
from bodyguards.tablet.protocol import LIVE_COMMANDS, BadMessageError, Controls, Rejects, parse_command

STATIC_DIR = Path(__file__).with_name("static")


@dataclass(frozen=True)
class ServerConfig:
    """Settings of the tablet's server.

    Attributes:
        state_rate: most state messages per second to each client [Hz].
        outbox_limit: most messages waiting for one client; more drop the oldest.
        max_clients: connected pages at most; more are refused (503) until one leaves.
        heartbeat: websocket ping period; a client that does not answer is closed [s].
        max_message: largest message read from a page [bytes] (larger closes the socket).
    """

    state_rate: float = 10.0
    outbox_limit: int = 16
    max_clients: int = 32
    heartbeat: float = 10.0
    max_message: int = 64 * 1024

    def __post_init__(self) -> None:
        if not self.state_rate > 0:
            raise ValueError(f"state_rate: must be > 0, got {self.state_rate}")
        for name in ("outbox_limit", "max_clients"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}: must be >= 1, got {getattr(self, name)}")


class Hub:
    """The newest state and map, handed from the mission's thread to the server's."""

    def __init__(self, grid: Optional[core.GridMap] = None):
        self._grid = grid
        self._lock = threading.Lock()
        self._state: Optional[str] = None
        self._seq = 0
        self._layers: Optional[np.ndarray] = None
        self._version = -1
        self.unsendable = 0  # state messages refused for holding NaN or infinity (the page's JSON has none)

    def publish_state(self, message: dict) -> None:
        """The newest state message (serialised here, once for every client).

        One that holds NaN or infinity is counted in :attr:`unsendable` and not sent: the
        clients keep the previous state, and the mission goes on.
        """
        try:
            text = json.dumps(message, allow_nan=False)
        except ValueError:
            self.unsendable += 1
            return
        with self._lock:
            self._state, self._seq = text, self._seq + 1

    def publish_map(self, layers: np.ndarray, version: int, grid: Optional[core.GridMap] = None) -> None:
        """The newest map layers; the hub keeps the array, so pass one that is not changed later.

        ``grid``: the map's geometry, if it is new (a runtime knows it only from the first map).
        """
        with self._lock:
            self._layers, self._version = layers, version
            if grid is not None:
                self._grid = grid

    def state(self):
        """(sequence number, newest state text or None)."""
        with self._lock:
            return self._seq, self._state

    def map(self):
        """(newest layers or None, their version, the map's geometry or None)."""
        with self._lock:
            return self._layers, self._version, self._grid


class _Client:
    def __init__(self, ws: web.WebSocketResponse, outbox: Outbox, sync: MapSync):
        self.ws, self.outbox, self.sync = ws, outbox, sync


class TabletServer:
    """Serves the page and the websocket on ``host:port`` from a background thread.

    Args:
        hub: where the mission side publishes.
        controls: where the page's commands go.
        access: who may connect.
        port: the port (0: any free one; see :attr:`url`).
        config: server settings.
        commands: the command kinds this page may send (``protocol.LIVE_COMMANDS`` or ``REPLAY_COMMANDS``).
    """

    def __init__(self, hub: Hub, controls: Controls, access: Access, port: int,
                 config: Optional[ServerConfig] = None, commands: frozenset = LIVE_COMMANDS):
        self.hub, self.controls, self.access, self.port = hub, controls, access, port
        self.commands = commands
        self.config = config or ServerConfig()
        self.rejects = Rejects()
        self.connections = 0  # websockets opened since start
        self.clients: Set[_Client] = set()
        self.dropped = 0  # messages dropped from the outboxes of clients that have left
        self._loop: Optional[asyncio.AbstractEventLoop] = None
        self._runner: Optional[web.AppRunner] = None
        self._thread: Optional[threading.Thread] = None
        self._pump: Optional[asyncio.Task] = None

    # ---- lifecycle -------------------------------------------------------------------
    def start(self) -> str:
        """Starts serving; returns the page's URL once the socket is bound.

        Raises:
            OSError: the address cannot be bound (in use, not this machine's).
        """
        started = threading.Event()
        failure: list = []

        def serve() -> None:
            loop = asyncio.new_event_loop()
            self._loop = loop
            try:
                loop.run_until_complete(self._start_site())
            except OSError as err:
                failure.append(err)
                started.set()
                loop.close()
                return
            started.set()
            loop.run_forever()
            loop.run_until_complete(self._runner.cleanup())
            loop.close()

        self._thread = threading.Thread(target=serve, name="tablet-server", daemon=True)
        self._thread.start()
        started.wait()
        if failure:
            raise failure[0]
        return self.url

    async def _start_site(self) -> None:
        app = web.Application()
        app.router.add_get("/", self._page)
        app.router.add_get("/ws", self._websocket)
        app.router.add_static("/static/", STATIC_DIR, show_index=False, follow_symlinks=False)
        self._runner = web.AppRunner(app, access_log=None, handle_signals=False, shutdown_timeout=1.0)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.access.host, self.port)
        await site.start()
        self.port = self._runner.addresses[0][1]
        self._pump = asyncio.get_running_loop().create_task(self._broadcast())

    @property
    def url(self) -> str:
        """The page's address (without the key)."""
        host = f"[{self.access.host}]" if ":" in self.access.host else self.access.host
        return f"http://{host}:{self.port}/"

    def stop(self) -> None:
        """Closes every socket and stops the thread."""
        if self._loop is None or self._thread is None:
            return
        future = asyncio.run_coroutine_threadsafe(self._close_clients(), self._loop)
        with contextlib.suppress(Exception):
            future.result(timeout=5.0)
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=10.0)
        self._thread = None

    async def _close_clients(self) -> None:
        if self._pump is not None:
            self._pump.cancel()
        for client in list(self.clients):
            client.outbox.close()
            await client.ws.close()

    def stats(self) -> dict:
        """Connections, clients, dropped messages and rejections so far."""
        dropped = self.dropped + sum(c.outbox.dropped for c in list(self.clients))
        return {"connections": self.connections, "clients": len(self.clients), "dropped": dropped,
                "rejected": dict(self.rejects.counts)}

    # ---- handlers --------------------------------------------------------------------
    def _allowed(self, request: web.Request) -> bool:
        if self.access.allows(request.query.get("key")):
            return True
        self.rejects.add("bad_key")
        return False

    async def _page(self, request: web.Request) -> web.StreamResponse:
        if not self._allowed(request):
            return web.Response(status=403, text="403: this tablet needs the mission's shared key (?key=...)\n")
        return web.FileResponse(STATIC_DIR / "index.html", headers={"Cache-Control": "no-store"})

    async def _websocket(self, request: web.Request) -> web.StreamResponse:
        if not self._allowed(request):
            return web.Response(status=403, text="403: wrong or missing key\n")
        if len(self.clients) >= self.config.max_clients:
            self.rejects.add("too_many_clients")
            return web.Response(status=503, text="503: too many tablets connected\n")
        ws = web.WebSocketResponse(heartbeat=self.config.heartbeat, max_msg_size=self.config.max_message)
        await ws.prepare(request)
        client = _Client(ws, Outbox(self.config.outbox_limit), MapSync())
        self.clients.add(client)
        self.connections += 1
        _, state = self.hub.state()
        if state is not None:
            client.outbox.put(state)  # the newest state at once, not at the next broadcast
        sender = asyncio.get_running_loop().create_task(self._send(client))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    self._on_text(client, msg.data)
                elif msg.type == WSMsgType.BINARY:
                    self._reject(client, BadMessageError("not_text", "binary messages are not commands"))
                elif msg.type == WSMsgType.ERROR:
                    self.rejects.add("socket_error")
        finally:
            client.outbox.close()
            self.clients.discard(client)
            self.dropped += client.outbox.dropped
            sender.cancel()
        return ws

    def _on_text(self, client: _Client, text: str) -> None:
        try:
            command = parse_command(text)
        except BadMessageError as err:
            self._reject(client, err)
            return
        if command.kind not in self.commands:
            self._reject(client, BadMessageError("not_here", f"{command.kind} means nothing on this page"))
            return
        self.controls.apply(command)
        client.outbox.put(json.dumps({"type": "done", "command": command.kind, "id": command.alert}))

    def _reject(self, client: _Client, err: BadMessageError) -> None:
        self.rejects.add(err.reason)
        client.outbox.put(json.dumps({"type": "error", "reason": err.reason, "detail": str(err)[:200]}))

    async def _send(self, client: _Client) -> None:
        """One client's sender: its map delta first, then its queued messages, in order."""
        try:
            while not client.outbox.closed:
                await client.outbox.wait()
                layers, version, grid = self.hub.map()
                if layers is not None and grid is not None and version != client.sync.version:
                    message = client.sync.message(layers, version, grid)
                    if message is not None:
                        await client.ws.send_str(json.dumps(message))
                while (text := client.outbox.take()) is not None:
                    await client.ws.send_str(text)
        except (ConnectionError, RuntimeError):
            pass  # the socket went away; the reader's end cleans up
        except asyncio.CancelledError:
            raise

    async def _broadcast(self) -> None:
        """The capped-rate pump: the newest state to every client, and a nudge when the map changed."""
        last_seq, last_version = 0, -1
        period = 1.0 / self.config.state_rate
        while True:
            await asyncio.sleep(period)
            seq, state = self.hub.state()
            _, version, _ = self.hub.map()
            for client in list(self.clients):
                if seq != last_seq and state is not None:
                    client.outbox.put(state)
                elif version != last_version:
                    client.outbox.poke()
            last_seq, last_version = seq, version
