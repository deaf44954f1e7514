"""Stopping a long run cleanly on Ctrl-C or SIGTERM (``bodyguards run``, ``bodyguards replay``)."""

from __future__ import annotations

import signal


class StopOnSignal:
    """Ctrl-C (SIGINT) and SIGTERM stop a run after its current step, so its records close cleanly.

    The handler only notes the signal and :meth:`check` raises ``KeyboardInterrupt`` from the
    simulation loop. An exception raised by the handler itself would be lost whenever the
    signal lands while Python runs a finalizer (a solver's ``__del__``, say): Python ignores
    exceptions there, and the run would go on to its end.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.signum = None
        self._previous = {}

    def __enter__(self) -> StopOnSignal:
        self._previous = {s: signal.signal(s, self._on_signal) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)

    def _on_signal(self, signum, frame) -> None:
        self.signum = signum

    def check(self) -> None:
        """Raises ``KeyboardInterrupt`` once a stop was asked for."""
        if self.signum is not None:
            raise KeyboardInterrupt
