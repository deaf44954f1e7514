"""Each peer's session as this end heard it: who restarted, and what is an old session played back.

Each start of an endpoint is a session (a random number in every frame's header): a peer heard
in a new one has restarted and holds none of what was exchanged before. A frame of another
session starts one only when it is later than the latest heard from that peer (the peer's
monotonic clock runs on across a restart of its link) or the peer had been silent for a while
(a rebooted host's clock starts again); otherwise it is a sealed frame of an old session
played back, which must not make this end forget what the peer holds.
"""

from __future__ import annotations

from typing import Dict, Optional, Tuple

NEW, SAME, REPLAY = "new", "same", "replay"


class Sessions:
    """The sessions of an endpoint's peers.

    Args:
        silence: [s] after which a peer heard from no more may come back with an earlier clock.
    """

    def __init__(self, silence: float):
        self.silence = silence
        self._session: Dict[str, object] = {}
        self._latest: Dict[str, Tuple[float, float]] = {}  # peer -> (its latest stamp, when heard here)

    def current(self, peer: str) -> Optional[object]:
        """``peer``'s session, None before it was first heard."""
        return self._session.get(peer)

    def admit(self, peer: str, session: object, stamp: float, now: float) -> str:
        """A frame from ``peer`` of ``session``, stamped ``stamp`` on its clock, heard at ``now``:
        :data:`SAME` session, a :data:`NEW` one (the peer restarted), or a :data:`REPLAY` (refuse it)."""
        latest = self._latest.get(peer)
        verdict = SAME
        if session != self._session.get(peer):
            if latest is not None and stamp <= latest[0] and now - latest[1] <= self.silence:
                return REPLAY
            self._session[peer], latest, verdict = session, None, NEW
        self._latest[peer] = (stamp if latest is None else max(stamp, latest[0]), now)
        return verdict
