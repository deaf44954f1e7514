"""Communication condition ``eq:com``: within range and in line of sight on the ground truth."""

from __future__ import annotations

import math

from bodyguards import core


def in_contact(truth: core.GridMap, a: core.Point, b: core.Point, comm_range: float) -> bool:
    """True when agents at ``a`` and ``b`` [m] can exchange information.

    Args:
        truth: ground-truth map; occupied cells block the radio's line of sight.
        a: first agent's position [m].
        b: second agent's position [m].
        comm_range: [m]; ``inf`` for communication everywhere (line of sight ignored).
    """
    if math.isinf(comm_range):
        return True
    if math.dist(a, b) > comm_range:
        return False
    return core.segment_passable(truth, a, b, core.Traversal.UNKNOWN_FREE)
