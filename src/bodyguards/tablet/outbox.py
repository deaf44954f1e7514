"""A bounded per-client queue: a slow or stuck client loses its oldest messages, never slows the mission."""

from __future__ import annotations

import asyncio
from collections import deque
from typing import Deque, Optional


class Outbox:
    """Messages waiting for one client, at most ``limit`` of them; putting into a full one drops the oldest.

    Used from one asyncio loop only. Waiting with :meth:`wait` also wakes on :meth:`poke`
    (something else to send, such as a map delta, which is not queued but made at sending time).

    Args:
        limit: the most messages held (>= 1).
    """

    def __init__(self, limit: int = 16):
        if limit < 1:
            raise ValueError(f"limit: must be >= 1, got {limit}")
        self._items: Deque[str] = deque(maxlen=limit)
        self._ready = asyncio.Event()
        self.dropped = 0
        self.closed = False

    def __len__(self) -> int:
        return len(self._items)

    def put(self, message: str) -> None:
        """Queues ``message``; drops the oldest if full."""
        if len(self._items) == self._items.maxlen:
            self.dropped += 1
        self._items.append(message)
        self._ready.set()

    def poke(self) -> None:
        """Wakes the waiting sender without queueing anything."""
        self._ready.set()

    def close(self) -> None:
        """No more messages: the sender stops."""
        self.closed = True
        self._ready.set()

    def take(self) -> Optional[str]:
        """The oldest message, or None if empty."""
        return self._items.popleft() if self._items else None

    async def wait(self) -> None:
        """Until there is something to do (a message, a poke or the close)."""
        await self._ready.wait()
        self._ready.clear()
