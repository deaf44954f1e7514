"""Frames on the wire: sealed with the mission's key, opened only from the mission's agents.

A frame is four ZeroMQ parts: ``MAGIC``, a JSON header (kind, sender, receiver, seq, stamp and
the kind's own fields), a binary body, and an HMAC-SHA256 over the first three. Opening checks,
in this order and before anything is parsed: the size bound, the part count and magic, the
HMAC; then the header's fields and types, the sender (one of the mission's agents, not this
one) and the receiver. Every refusal is a :class:`WireError` with a ``reason`` for the counts.
Heartbeats go as UDP datagrams (:func:`datagram`): the same four parts, each after its length.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
from dataclasses import dataclass, field
from typing import Any, Collection, Dict, List, Sequence

MAGIC = b"BGF1"
KINDS = ("heartbeat", "latest", "map", "ack", "need_full")
REASONS = ("size", "malformed", "auth", "sender", "receiver")
MAX_FRAME_BYTES = 4_000_000  # [bytes] a 2000 x 2000 map, whole, with room to spare
MIN_KEY_BYTES = 16
MAX_DATAGRAM_BYTES = 1400  # [bytes] a heartbeat, whole, in one unfragmented Ethernet datagram


class WireError(ValueError):
    """A frame refused; ``reason`` is one of :data:`REASONS`."""

    def __init__(self, message: str, reason: str):
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class Frame:
    """One message between two agents.

    Attributes:
        kind: one of :data:`KINDS`.
        sender, receiver: agent names (``operator``, ``robot_<i>``).
        seq: the sender's frame counter towards this receiver.
        stamp: the sender's clock when it sent the frame [s].
        header: the kind's own fields (JSON values only).
        body: the payload (a map's cells, a packet), opaque to the wire.
    """

    kind: str
    sender: str
    receiver: str
    seq: int
    stamp: float
    header: Dict[str, Any] = field(default_factory=dict)
    body: bytes = b""


def check_key(key: bytes) -> bytes:
    """The mission's shared key, refused when too short to be a secret."""
    if not isinstance(key, bytes) or len(key) < MIN_KEY_BYTES:
        raise ValueError(f"key: at least {MIN_KEY_BYTES} bytes, got {len(key) if isinstance(key, bytes) else key!r}")
    return key


def _mac(key: bytes, head: bytes, body: bytes) -> bytes:
    message = MAGIC + len(head).to_bytes(4, "big") + head + body
    return hmac.new(key, message, hashlib.sha256).digest()


def seal(frame: Frame, key: bytes) -> List[bytes]:
    """The frame's parts, ready for ``send_multipart``."""
    if frame.kind not in KINDS:
        raise ValueError(f"kind: expected one of {', '.join(KINDS)}, got {frame.kind!r}")
    head = json.dumps({"kind": frame.kind, "sender": frame.sender, "receiver": frame.receiver, "seq": frame.seq,
                       "stamp": frame.stamp, "header": frame.header}, separators=(",", ":"),
                      allow_nan=False).encode()
    return [MAGIC, head, frame.body, _mac(key, head, frame.body)]


def frame_bytes(parts: Sequence[bytes]) -> int:
    """Bytes of a frame's parts on the wire (ZeroMQ's own framing aside)."""
    return sum(len(p) for p in parts)


def open_frame(parts: Sequence[bytes], key: bytes, agents: Collection[str], me: str,
               max_bytes: int = MAX_FRAME_BYTES) -> Frame:
    """The frame in ``parts``, if it is whole, sealed with ``key`` and from one of ``agents``.

    Args:
        parts: the ZeroMQ parts, as received (without a ROUTER's identity).
        key: the mission's key.
        agents: the mission's agents.
        me: this agent (a frame from itself is refused).
        max_bytes: the size bound.

    Raises:
        WireError: naming the reason.
    """
    size = frame_bytes(parts)
    if size > max_bytes:
        raise WireError(f"{size} bytes, over the bound of {max_bytes}", "size")
    if len(parts) != 4 or parts[0] != MAGIC:
        raise WireError(f"expected 4 parts starting {MAGIC!r}, got {len(parts)}", "malformed")
    _, head, body, mac = parts
    if not hmac.compare_digest(_mac(key, head, body), bytes(mac)):
        raise WireError("HMAC does not match: another key, or a frame changed or cut on the way", "auth")
    try:
        fields = json.loads(head)
        kind, sender, receiver = fields["kind"], fields["sender"], fields["receiver"]
        seq, stamp, header = fields["seq"], float(fields["stamp"]), fields["header"]
    except (ValueError, KeyError, TypeError) as err:
        raise WireError(f"header: {err}", "malformed") from None
    if kind not in KINDS or not isinstance(header, dict) or not isinstance(seq, int) or isinstance(seq, bool) \
            or seq < 0 or not math.isfinite(stamp):
        raise WireError(f"header: kind {kind!r}, seq {seq!r}, stamp {stamp!r}", "malformed")
    if sender not in agents or sender == me:
        raise WireError(f"sender {sender!r} is not another agent of this mission", "sender")
    if receiver not in ("", me):
        raise WireError(f"receiver {receiver!r}, not {me!r}", "receiver")
    return Frame(kind, sender, receiver, seq, stamp, header, bytes(body))


def datagram(parts: Sequence[bytes]) -> bytes:
    """A sealed frame's parts as one UDP datagram: each part after its length (4 bytes, big-endian)."""
    return b"".join(len(p).to_bytes(4, "big") + bytes(p) for p in parts)


def datagram_parts(data: bytes) -> List[bytes]:
    """The parts of a datagram made by :func:`datagram`, for :func:`open_frame`.

    Raises:
        WireError: ``size`` over :data:`MAX_DATAGRAM_BYTES`, ``malformed`` when the lengths do not add up.
    """
    if len(data) > MAX_DATAGRAM_BYTES:
        raise WireError(f"datagram of {len(data)} bytes, over the bound of {MAX_DATAGRAM_BYTES}", "size")
    parts, at = [], 0
    while at < len(data) and len(parts) < 4:
        size = int.from_bytes(data[at:at + 4], "big")
        if at + 4 + size > len(data):
            raise WireError(f"datagram: part {len(parts)} of {size} bytes runs past its end", "malformed")
        parts.append(data[at + 4:at + 4 + size])
        at += 4 + size
    if at != len(data):
        raise WireError(f"datagram: {len(data) - at} bytes after its parts", "malformed")
    return parts
