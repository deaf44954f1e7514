"""What one agent's field link has carried and refused (``FieldLink.counts``)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, fields
from typing import Any, Dict


@dataclass
class Counts:
    """Bytes and frames, by kind; refusals by reason."""

    bytes_sent: Counter = field(default_factory=Counter)
    bytes_received: Counter = field(default_factory=Counter)
    frames_sent: Counter = field(default_factory=Counter)
    frames_received: Counter = field(default_factory=Counter)
    not_sent: Counter = field(default_factory=Counter)  # by kind: the peer not connected, or its queue full
    rejected: Counter = field(default_factory=Counter)  # by wire reason, or "replay" (an old session's)
    maps_given_up: int = 0
    last_refusal: str = ""  # why the latest refused frame was refused (for the node's log)

    def refuse(self, reason: str, why: str) -> None:
        """Counts a refused frame under ``reason`` (a wire reason or ``replay``), ``why`` kept."""
        self.rejected[reason] += 1
        self.last_refusal = f"{reason}: {why}"

    def as_dict(self) -> Dict[str, Any]:
        """The counts as plain JSON-ready values (each Counter a dict; ``dataclasses.asdict``
        would rebuild a Counter from its own items and count them)."""
        return {f.name: dict(v) if isinstance(v := getattr(self, f.name), Counter) else v
                for f in fields(self) if f.name != "last_refusal"}
