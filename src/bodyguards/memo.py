"""Exact reuse of the core's results: the last few calls of a function, keyed by their inputs' bytes.

Planning repeats itself: right after an exchange two agents hold the same map, a robot that
did not move asks for the same fields again, and one planning cycle asks for the same safe map
twice. A :class:`Memo` keeps the results of the last ``size`` distinct inputs of one function.
The key holds the inputs themselves (an array's bytes, shape and dtype; numbers as they are),
so a hit is an input equal to an earlier one, never a stale result: a dict compares keys in
full after their hashes match. Arrays handed out are made read-only, so that no caller can
change a result another caller will be given (numpy raises on a write instead).

``memo_stats()`` tells the hit rate of each memo (``bodyguards run --profile`` prints it).
"""

from __future__ import annotations

from collections import OrderedDict
from contextlib import contextmanager
from typing import Any, Callable, Dict, Hashable, Iterator, Tuple

import numpy as np

DEFAULT_SIZE = 32  # distinct inputs kept per function
_MEMOS: Dict[str, Memo] = {}
_ENABLED = [True]  # off inside disabled(): every call computes (benchmarks time the core itself)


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
        _MEMOS[name] = self

    def get(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The result for ``key``: an earlier one if the inputs were seen, else ``compute()``, frozen."""
        if not _ENABLED[0]:
            return freeze(compute())
        entries = self._entries
        if key in entries:
            entries.move_to_end(key)
            self.hits += 1
            return entries[key]
        self.misses += 1
        value = freeze(compute())
        entries[key] = value
        if len(entries) > self.size:
            entries.popitem(last=False)
        return value

    def clear(self) -> None:
        """Forgets every result (the counts stay)."""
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
