"""Messages from the page: checked before anything acts on them; a bad one is counted and answered, never fatal."""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Optional

MAX_MESSAGE_BYTES = 1024  # the page's messages are tiny; anything longer is refused unread
COMMANDS = ("pause", "resume", "ack", "seek")
LIVE_COMMANDS = frozenset({"pause", "resume", "ack"})  # a live mission: the operator's pause, alerts
REPLAY_COMMANDS = frozenset({"pause", "resume", "seek"})  # a replay: playback pause and the time slider


@dataclass(frozen=True)
class Command:
    """A checked command: ``pause``/``resume`` the operator's own motion (in a replay: playback),
    ``ack`` alert ``alert``, or ``seek`` a replay to mission time ``t`` [s]."""

    kind: str
    alert: Optional[int] = None
    t: Optional[float] = None


class BadMessageError(ValueError):
    """A message that is not a command; ``reason`` is a short tag for counting."""

    def __init__(self, reason: str, detail: str):
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


def parse_command(text) -> Command:
    """The command in one websocket text message.

    Raises:
        BadMessageError: not text, too long, not JSON, not an object, unknown type, bad ``id``.
    """
    if not isinstance(text, str):
        raise BadMessageError("not_text", f"expected a text message, got {type(text).__name__}")
    if len(text.encode("utf-8", "surrogatepass")) > MAX_MESSAGE_BYTES:
        raise BadMessageError("too_long", f"over {MAX_MESSAGE_BYTES} bytes")
    try:
        value = json.loads(text)
    except (ValueError, RecursionError) as err:
        raise BadMessageError("not_json", str(err)) from None
    if not isinstance(value, dict):
        raise BadMessageError("not_object", f"expected a JSON object, got {type(value).__name__}")
    kind = value.get("type")
    if kind not in COMMANDS:
        raise BadMessageError("unknown_type", f"type must be one of {', '.join(COMMANDS)}, got {kind!r}")
    if kind == "seek":
        t = value.get("t")
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
            raise BadMessageError("bad_time", f"seek needs a finite number t [s], got {t!r}")
        return Command(kind, t=float(t))
    if kind != "ack":
        return Command(kind)
    alert = value.get("id")
    if isinstance(alert, bool) or not isinstance(alert, int) or alert < 0:
        raise BadMessageError("bad_id", f"ack needs a whole-number id >= 0, got {alert!r}")
    return Command(kind, alert)


@dataclass
class Rejects:
    """Counts of rejected messages and requests, by reason (shown in the page's footer and on stop)."""

    counts: Counter = field(default_factory=Counter)

    def add(self, reason: str) -> None:
        """Counts one rejection."""
        self.counts[reason] += 1

    @property
    def total(self) -> int:
        """All rejections."""
        return sum(self.counts.values())


class Controls:
    """The operator's commands from the page, handed over thread-safely to whoever moves the operator.

    The server thread calls :meth:`apply`; the mission side reads :attr:`paused` and takes the
    acknowledgements with :meth:`take_acks`. Pausing only ever stops the operator: no command
    can send it anywhere.
    """

    def __init__(self) -> None:
        import threading

        self._lock = threading.Lock()
        self._paused = False
        self._acks: list = []
        self._seek: Optional[float] = None

    @property
    def paused(self) -> bool:
        """Whether the operator's own motion is paused."""
        with self._lock:
            return self._paused

    def apply(self, command: Command) -> None:
        """Carries out a checked command."""
        with self._lock:
            if command.kind == "pause":
                self._paused = True
            elif command.kind == "resume":
                self._paused = False
            elif command.kind == "ack":
                self._acks.append(command.alert)
            elif command.kind == "seek":
                self._seek = command.t

    def take_seek(self) -> Optional[float]:
        """The newest seek asked for since the last call [s], or None."""
        with self._lock:
            seek, self._seek = self._seek, None
        return seek

    def take_acks(self) -> list:
        """The alert ids acknowledged since the last call."""
        with self._lock:
            acks, self._acks = self._acks, []
        return acks
