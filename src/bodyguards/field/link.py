"""One agent's end of the field link: ZeroMQ sockets to its peers, heartbeats, latest-only
messages and acknowledged map exchanges (``docs/field_link.md``).

Each agent binds one ROUTER socket at its own address and connects one DEALER socket to each
peer's address from a static list (no discovery). ZeroMQ makes the TCP connections and makes
them again after any outage, without a restart on either side. Nothing queues without bound:

- DEALERs are ``IMMEDIATE`` (nothing is queued towards a peer not connected) with a small send
  high-water mark; a send that would block is not made;
- what is superseded (``send_latest``: poses, plans) is kept one per (peer, topic), newest only,
  until it goes out;
- a map exchange (``send_map``) waits for the peer's ack for ``ack_timeout``, is sent again at
  most ``retries`` times, then given up (the next exchange carries the newer map anyway);
- inbound frames are bounded by ``MAXMSGSIZE`` in ZeroMQ itself and by the wire's size bound.

Every frame is sealed with the mission's key (:mod:`bodyguards.field.wire`); frames that do not
open are counted by reason and dropped. Maps go as deltas (:mod:`bodyguards.field.deltas`).
Heartbeats give each link its quality and round trip (:mod:`bodyguards.field.quality`) and go as
UDP datagrams (:mod:`bodyguards.field.beacon`), so the quality reads what the radio delivers
(over TCP, under 30 % loss, it read 0 for seconds at a time: TCP's stalls).
"""

from __future__ import annotations

import secrets
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np
import zmq

from bodyguards.field.beacon import Beacon
from bodyguards.field.counts import Counts
from bodyguards.field.deltas import DeltaReceiver, DeltaSender, Encoded, NeedFullMapError
from bodyguards.field.quality import LinkQuality, QualityConfig
from bodyguards.field.sessions import NEW, REPLAY, Sessions
from bodyguards.field.wire import (
    MAX_DATAGRAM_BYTES,
    MAX_FRAME_BYTES,
    Frame,
    WireError,
    check_key,
    datagram,
    datagram_parts,
    frame_bytes,
    open_frame,
    seal,
)


@dataclass(frozen=True)
class LinkConfig:
    """The link's timing and bounds.

    Attributes:
        quality: heartbeat period and quality window.
        ack_timeout: [s] a map exchange waits for its ack before it is sent again.
        retries: times a map exchange is sent again before it is given up.
        send_hwm: frames ZeroMQ may hold towards one peer.
        max_frame_bytes: the size bound of a frame, both ways.
        dead_after: [s] without any traffic before ZeroMQ drops a connection and makes a new one
            (its own heartbeats, every third of this), and the longest a connection attempt waits
            for its answer: after an outage TCP's retransmissions (and a connection's SYNs) back
            off for tens of seconds, a new connection does not wait for them.
    """

    quality: QualityConfig = field(default_factory=QualityConfig)
    ack_timeout: float = 1.0
    retries: int = 3
    send_hwm: int = 16
    max_frame_bytes: int = MAX_FRAME_BYTES
    dead_after: float = 1.5

    def __post_init__(self) -> None:
        if not self.dead_after >= 0.03:
            raise ValueError(f"dead_after: must be >= 0.03 [s], got {self.dead_after}")
        if not self.ack_timeout > 0:
            raise ValueError(f"ack_timeout: must be > 0 [s], got {self.ack_timeout}")
        if self.retries < 0 or self.send_hwm < 1 or self.max_frame_bytes < 1024:
            raise ValueError(f"retries >= 0, send_hwm >= 1, max_frame_bytes >= 1024: got {self.retries}, "
                             f"{self.send_hwm}, {self.max_frame_bytes}")


@dataclass
class Received:
    """What the link hands the agent: a latest-only message or a peer's map."""

    sender: str
    kind: str  # "latest" or "map"
    topic: str = ""
    body: bytes = b""
    map: Optional[np.ndarray] = None
    version: int = -1
    stamp: float = 0.0


@dataclass
class _Pending:
    receiver: str
    encoded: Encoded
    header: Dict
    sent_at: float
    tries: int = 1


class FieldLink:
    """One agent's endpoint.

    Args:
        me: this agent's name.
        address: where this agent listens (``tcp://IP:PORT``).
        peers: each peer's name and address.
        key: the mission's shared key (>= 16 bytes).
        config: timing and bounds.
        clock: seconds, monotonic (tests pass their own).
    """

    def __init__(self, me: str, address: str, peers: Mapping[str, str], key: bytes,
                 config: LinkConfig = LinkConfig(), clock: Callable[[], float] = time.monotonic):
        if me in peers:
            raise ValueError(f"peers: {me!r} is this agent itself")
        self.me, self.config, self.clock = me, config, clock
        self.key = check_key(key)
        self.agents = frozenset(peers) | {me}
        self.counts = Counts()
        self._context = zmq.Context.instance()
        self._router = self._context.socket(zmq.ROUTER)
        self._router.setsockopt(zmq.LINGER, 0)
        self._router.setsockopt(zmq.ROUTER_HANDOVER, 1)  # a peer that reconnects takes its name over at once
        self._router.setsockopt(zmq.MAXMSGSIZE, config.max_frame_bytes)
        self._router.setsockopt(zmq.RCVHWM, 4 * config.send_hwm * max(1, len(peers)))
        dead_ms = int(config.dead_after * 1000)
        # A lost greeting (30 s by default) or a segment unacknowledged for dead_after drops the
        # connection: the next attempt is a fresh one, not a link mute for seconds.
        self._router.setsockopt(zmq.HANDSHAKE_IVL, dead_ms)
        self._router.setsockopt(zmq.TCP_MAXRT, dead_ms)
        self._router.bind(address)
        self.address = self._router.getsockopt_string(zmq.LAST_ENDPOINT)
        try:
            self._beacon = Beacon(self.address, peers)
        except ValueError:
            self._router.close(0)
            raise
        self._dealers: Dict[str, zmq.Socket] = {}
        for name, peer_address in peers.items():
            dealer = self._context.socket(zmq.DEALER)
            for option, value in ((zmq.LINGER, 0), (zmq.IMMEDIATE, 1), (zmq.SNDHWM, config.send_hwm),
                                  (zmq.RECONNECT_IVL, 100), (zmq.RECONNECT_IVL_MAX, 1000),
                                  (zmq.HEARTBEAT_IVL, dead_ms // 3), (zmq.HEARTBEAT_TIMEOUT, dead_ms),
                                  (zmq.HEARTBEAT_TTL, dead_ms), (zmq.CONNECT_TIMEOUT, dead_ms),
                                  (zmq.HANDSHAKE_IVL, dead_ms), (zmq.TCP_MAXRT, dead_ms)):
                dealer.setsockopt(option, value)
            dealer.setsockopt(zmq.IDENTITY, me.encode())
            dealer.connect(peer_address)
            self._dealers[name] = dealer
        self._poller = zmq.Poller()
        self._poller.register(self._router, zmq.POLLIN)
        self._poller.register(self._beacon.fileno(), zmq.POLLIN)
        self._beats: Counter = Counter()  # heartbeats sent to each peer, the datagrams' own seq
        self._beats_seen: Dict[str, int] = {}  # the latest heartbeat seq heard from each peer
        self.quality: Dict[str, LinkQuality] = {name: LinkQuality(config.quality) for name in peers}
        self._seq: Counter = Counter()
        self._next_heartbeat = -float("inf")
        self._latest: Dict[Tuple[str, str], Tuple[Dict, bytes]] = {}
        self._senders = {name: DeltaSender() for name in peers}
        self._receivers = {name: DeltaReceiver() for name in peers}
        self._pending: Dict[Tuple[str, int], _Pending] = {}  # (receiver, version) -> the exchange
        self._seen: Dict[str, int] = {}  # the latest seq heard from each peer (replays refused)
        self.session = secrets.randbits(62)  # this start's; a peer heard in a new one has restarted
        self.sessions = Sessions(silence=config.quality.window)
        self._tcp_heard: Dict[str, float] = {}  # when a frame last came from each peer over TCP

    @property
    def peers(self) -> List[str]:
        return sorted(self._dealers)

    # ---- sending ------------------------------------------------------------------------
    def _send(self, receiver: str, kind: str, header: Dict, body: bytes = b"") -> bool:
        self._seq[receiver] += 1
        frame = Frame(kind, self.me, receiver, self._seq[receiver], self.clock(), {**header, "session": self.session},
                      body)
        parts = seal(frame, self.key)
        try:
            self._dealers[receiver].send_multipart(parts, zmq.NOBLOCK)
        except zmq.Again:
            self.counts.not_sent[kind] += 1
            return False
        self.counts.bytes_sent[kind] += frame_bytes(parts)
        self.counts.frames_sent[kind] += 1
        return True

    def _send_heartbeat(self, receiver: str, header: Dict) -> None:
        self._beats[receiver] += 1
        frame = Frame("heartbeat", self.me, receiver, self._beats[receiver], self.clock(),
                      {**header, "session": self.session})
        data = datagram(seal(frame, self.key))
        if not self._beacon.send(receiver, data):
            self.counts.not_sent["heartbeat"] += 1
            return
        self.counts.bytes_sent["heartbeat"] += len(data)
        self.counts.frames_sent["heartbeat"] += 1

    def send_latest(self, receiver: str, topic: str, body: bytes, header: Optional[Dict] = None) -> None:
        """Sends what supersedes the previous message of ``topic`` (a pose, a plan); if it cannot
        go now, only the newest is kept and tried again at each :meth:`tick`."""
        self._latest[(receiver, topic)] = ({"topic": topic, **(header or {})}, body)
        self._flush_latest(receiver, topic)

    def _flush_latest(self, receiver: str, topic: str) -> None:
        header, body = self._latest[(receiver, topic)]
        if self._send(receiver, "latest", header, body):
            del self._latest[(receiver, topic)]

    def send_map(self, receiver: str, data: np.ndarray, version: int) -> Encoded:
        """A map exchange: ``data`` (int8 cells) at ``version``, as what ``receiver`` lacks; acked."""
        encoded = self._senders[receiver].encode(data, version)
        header = {"version": version, "base": encoded.base, "shape": list(encoded.shape)}
        # An older exchange still unacked is superseded by this one.
        self._pending = {k: v for k, v in self._pending.items() if k[0] != receiver}
        self._pending[(receiver, version)] = _Pending(receiver, encoded, header, self.clock())
        self._send(receiver, "map", header, encoded.body)
        return encoded

    def tick(self) -> None:
        """Heartbeats when due, map exchanges past their ack timeout again, latest-only messages held back."""
        now = self.clock()
        if now >= self._next_heartbeat:
            period = self.config.quality.heartbeat_period
            # On the period's own grid (a late tick does not make every later heartbeat late, which
            # would read as loss), but never in a burst after a pause.
            self._next_heartbeat = max(self._next_heartbeat + period, now)
            for name, quality in self.quality.items():
                echo, held = quality.echo(now)
                self._send_heartbeat(name, {"echo": echo, "held": held})
        for key, pending in list(self._pending.items()):
            if now - pending.sent_at < self.config.ack_timeout:
                continue
            if pending.tries > self.config.retries:
                del self._pending[key]
                self.counts.maps_given_up += 1
                continue
            pending.tries += 1
            pending.sent_at = now
            self._send(pending.receiver, "map", pending.header, pending.encoded.body)
        for receiver, topic in list(self._latest):
            self._flush_latest(receiver, topic)

    # ---- receiving ----------------------------------------------------------------------
    def poll(self, timeout: float = 0.0) -> List[Received]:
        """Frames that arrived within ``timeout`` [s], opened and handled; what the agent must take."""
        out: List[Received] = []
        wait_ms = int(timeout * 1000)
        while True:
            ready = dict(self._poller.poll(wait_ms))
            wait_ms = 0
            if self._beacon.fileno() in ready:
                self._take_datagram()
            if self._router not in ready:
                if ready:
                    continue
                return out
            parts = self._router.recv_multipart(zmq.NOBLOCK)
            identity, parts = parts[0], parts[1:]
            try:
                frame = open_frame(parts, self.key, self.agents, self.me, self.config.max_frame_bytes)
                if identity != frame.sender.encode():
                    raise WireError(f"sender {frame.sender!r} on the connection of {identity[:32]!r}", "sender")
            except WireError as err:
                self.counts.refuse(err.reason, str(err))
                continue
            if not self._admit(frame, self._seen, frame_bytes(parts)):
                continue
            self._tcp_heard[frame.sender] = self.clock()
            received = self._handle(frame)
            if received is not None:
                out.append(received)

    def _take_datagram(self) -> None:
        """One heartbeat datagram: opened like a frame; anything else by UDP is refused."""
        data = self._beacon.receive(MAX_DATAGRAM_BYTES)
        if data is None:
            return
        try:
            frame = open_frame(datagram_parts(data), self.key, self.agents, self.me, MAX_DATAGRAM_BYTES)
            if frame.kind != "heartbeat":
                raise WireError(f"a {frame.kind!r} frame by UDP, where only heartbeats go", "malformed")
        except WireError as err:
            self.counts.refuse(err.reason, f"by UDP: {err}")
            return
        if self._admit(frame, self._beats_seen, len(data)):
            self._handle(frame)

    def _admit(self, frame: Frame, seen: Dict[str, int], size: int) -> bool:
        """Whether an opened ``frame`` of ``size`` bytes is taken (and counted): of its sender's
        session, and later than the last one its channel brought (``seen``: TCP's or UDP's seq)."""
        if not self._in_session(frame):
            return False
        if frame.seq <= seen.get(frame.sender, 0):
            return False  # a duplicate, a replay, or (by UDP) overtaken on the way
        seen[frame.sender] = frame.seq
        self.counts.bytes_received[frame.kind] += size
        self.counts.frames_received[frame.kind] += 1
        return True

    def _in_session(self, frame: Frame) -> bool:
        """Whether ``frame`` is of its sender's session (:mod:`bodyguards.field.sessions`), which
        it may start anew; an old session's frame played back is refused as a ``replay``."""
        verdict = self.sessions.admit(frame.sender, frame.header.get("session"), frame.stamp, self.clock())
        if verdict == REPLAY:
            self.counts.refuse("replay", f"{frame.sender}: a frame of an earlier session")
            return False
        if verdict == NEW:
            self._restarted(frame.sender)
        return True

    def _restarted(self, peer: str) -> None:
        """``peer`` speaks in a new session: it (re)started and holds none of our maps, nor we its."""
        self._seen[peer] = self._beats_seen[peer] = 0
        self._senders[peer].lost_track()
        self._receivers[peer].lost_track()
        self._pending = {k: v for k, v in self._pending.items() if k[0] != peer}

    def _handle(self, frame: Frame) -> Optional[Received]:
        now = self.clock()
        sender, header = frame.sender, frame.header
        if frame.kind == "heartbeat":
            echo, held = header.get("echo"), header.get("held", 0.0)
            numeric = isinstance(echo, (int, float)) and isinstance(held, (int, float))
            self.quality[sender].heard(now, frame.stamp, float(echo) if numeric else None,
                                       float(held) if numeric else 0.0)
            return None
        if frame.kind == "latest":
            topic = header.get("topic")
            return Received(sender, "latest", topic, frame.body, stamp=frame.stamp) if isinstance(topic, str) else None
        if frame.kind in ("ack", "need_full"):
            version = header.get("version")
            if not isinstance(version, int):
                return None
            self._pending.pop((sender, version), None)
            if frame.kind == "ack":
                self._senders[sender].acked(version)
            else:
                self._senders[sender].lost_track()
            return None
        return self._take_map(frame)

    def _take_map(self, frame: Frame) -> Optional[Received]:
        header = frame.header
        version, base, shape = header.get("version"), header.get("base"), header.get("shape")
        if not (isinstance(version, int) and (base is None or isinstance(base, int)) and isinstance(shape, list)
                and len(shape) == 2 and all(isinstance(v, int) for v in shape)):
            self.counts.refuse("malformed", f"{frame.sender}: map header {header!r}")
            return None
        try:
            data = self._receivers[frame.sender].apply(Encoded(version, base, (shape[0], shape[1]), frame.body))
        except NeedFullMapError:
            self._send(frame.sender, "need_full", {"version": version})
            return None
        except ValueError as err:
            self.counts.refuse("malformed", f"{frame.sender}: map version {version}: {err}")
            return None
        self._send(frame.sender, "ack", {"version": version})
        return Received(frame.sender, "map", map=data, version=version, stamp=frame.stamp)

    # ---- state --------------------------------------------------------------------------
    def link_quality(self, peer: str) -> float:
        """The link's quality towards ``peer`` now, in [0, 1]."""
        return self.quality[peer].quality(self.clock())

    def data_age(self, peer: str) -> Optional[float]:
        """[s] since a frame last came from ``peer`` over TCP (maps and packets; None before the
        first). A quality of 0 while this stays small: UDP, the heartbeats', is blocked somewhere."""
        heard = self._tcp_heard.get(peer)
        return None if heard is None else self.clock() - heard

    def close(self) -> None:
        """Closes the sockets (nothing lingers)."""
        for dealer in self._dealers.values():
            dealer.close(0)
        self._router.close(0)
        self._beacon.close()
