"""Exact reuse of the core's results: the last few calls of a function, keyed by their inputs' bytes.

Planning repeats itself: right after an exchange two agents hold the same map, a robot that
did not move asks for the same fields again, and one planning cycle asks for the same safe map
twice. A :class:`Memo` keeps the results of the last ``size`` distinct inputs of one function.
The key holds the inputs themselves (an array's bytes, shape and dtype; numbers as they are),
so a hit is an input equal to an earlier one, never a stale result: a dict compares keys in
full after their hashes match. Arrays handed out are made read-only, so that no caller can
change a result another caller will be given (numpy raises on a write instead).

Memos are shared by every thread of a process (a Dask worker runs missions in threads), so
each one changes its entries under a lock; the function itself is computed outside it.

``memo_stats()`` tells the hit rate of each memo (``bodyguards run --profile`` prints it).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from contextlib import contextmanager
from typing import Any, Callable, Dict, Hashable, Iterator, Tuple

import numpy as np

DEFAULT_SIZE = 32  # distinct inputs kept per function
_MEMOS: Dict[str, Memo] = {}
_ENABLED = [True]  # off inside disabled(): every call computes (benchmarks time the core itself)
_MISSING = object()  # not in a memo (None is a result: fill_unknown_holes' "nothing filled")


def array_key(array: np.ndarray | None) -> Hashable:
    """A hashable stand-in for ``array``'s contents (None for None)."""
    if array is None:
        return None
    return (array.shape, array.dtype.str, array.tobytes())


def freeze(value: Any) -> Any:
    """``value`` with every numpy array in it (also inside tuples and lists) made read-only."""
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif isinstance(value, (tuple, list)):
        for item in value:
            freeze(item)
    return value


class Memo:
    """The results of the last ``size`` distinct inputs of one function.

    Attributes:
        name: what the memo is for (the key of :func:`memo_stats`).
        size: distinct inputs kept; the least recently used goes first.
        hits: calls answered from the memo.
        misses: calls computed.
    """

    def __init__(self, name: str, size: int = DEFAULT_SIZE):
        """A memo registered under ``name``.

        Args:
            name: unique name, as reported by :func:`memo_stats`.
            size: distinct inputs kept, >= 1.
        """
        if size < 1:
            raise ValueError(f"size: must be >= 1, got {size}")
        self.name = name
        self.size = size
        self.hits = 0
        self.misses = 0
        self._entries: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.Lock()
        _MEMOS[name] = self

    def get(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The result for ``key``: an earlier one if the inputs were seen, else ``compute()``, frozen.

        Safe from several threads: without the lock another thread's insertion could evict
        ``key`` between finding it and reading it. Two threads missing the same key at once
        both compute it; their results are equal, and the last one is kept.
        """
        if not _ENABLED[0]:
            return freeze(compute())
        with self._lock:
            value = self._entries.get(key, _MISSING)
            if value is not _MISSING:
                self._entries.move_to_end(key)
                self.hits += 1
                return value
            self.misses += 1
        value = freeze(compute())
        self._keep(key, value)
        return value

    def _keep(self, key: Hashable, value: Any) -> None:
        """Stores ``value`` for ``key`` as the most recent entry, forgetting the oldest beyond ``size``."""
        with self._lock:
            entries = self._entries
            entries[key] = value
            entries.move_to_end(key)
            while len(entries) > self.size:
                entries.popitem(last=False)

    def clear(self) -> None:
        """Forgets every result (the counts stay)."""
        with self._lock:
            self._entries.clear()


@contextmanager
def disabled() -> Iterator[None]:
    """Within the block every memo computes afresh and keeps nothing (``bench core`` times the core)."""
    before = _ENABLED[0]
    _ENABLED[0] = False
    try:
        yield
    finally:
        _ENABLED[0] = before


def memo_stats() -> Dict[str, Tuple[int, int]]:
    """``name -> (hits, misses)`` of every memo, by name."""
    return {name: (m.hits, m.misses) for name, m in sorted(_MEMOS.items())}
