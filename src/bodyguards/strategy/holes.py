"""Unknown holes: small pockets of unknown cells that no pose will ever see.

Sensors grazing rock faces and wall corners leave pockets of a few unknown cells. Each such
pocket stays a frontier, and by ``eq:TEZ`` a potential risk zone, for ever: an operator
waiting for it to be explored waits for good. The operator treats every small pocket as an
obstacle (the C++ core's ``fillUnknownHoles``) that may hide an adversary
(:func:`pocket_zones`); robots fill only the sealed ones and explore the rest.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bodyguards import _core, core
from bodyguards.memo import Memo

_FILLED = Memo("fill_unknown_holes")
_POCKET_ZONES = Memo("pocket_zones")


def fill_unknown_holes(grid: core.GridMap, max_area_m2: float = 0.3, sealed_only: bool = False) -> core.GridMap:
    """A copy of ``grid`` with unknown pockets of at most ``max_area_m2`` marked occupied.

    A pocket is an 8-connected component of unknown cells. The grid is the whole workspace,
    so a pocket on its border is no different: nothing lies beyond it. Returns ``grid``
    itself when there is nothing to fill.

    Args:
        grid: the map.
        max_area_m2: largest pocket to fill [m^2], >= 0.
        sealed_only: fill only pockets with no known free cell next to them. An adversary in
            a pocket that touches free space sees out of it (:func:`pocket_zones`), and a
            robot standing next to it sees into it: robots explore those, as frontiers.
    """
    data = _FILLED.get((core.grid_key(grid), float(max_area_m2), bool(sealed_only)),
                       lambda: _filled(grid, max_area_m2, sealed_only))
    return grid.with_data(data) if data is not None else grid


def _filled(grid: core.GridMap, max_area_m2: float, sealed_only: bool) -> np.ndarray | None:
    """The cells of :func:`fill_unknown_holes`, None when nothing is filled."""
    data, filled = _core.fill_unknown_holes(grid._grid, float(max_area_m2))
    if filled and sealed_only:
        pockets = data != grid.data
        labels, _ = ndimage.label(pockets, structure=np.ones((3, 3), bool))
        free = (grid.data >= 0) & (grid.data < grid.occupied_threshold)
        beside_free = ndimage.binary_dilation(free, structure=np.ones((3, 3), bool))
        open_pockets = np.isin(labels, np.unique(labels[pockets & beside_free]))
        data[open_pockets & pockets] = grid.data[open_pockets & pockets]
        filled = bool((data != grid.data).any())
    return data if filled else None


def pocket_zones(view: core.GridMap, filled: core.GridMap, risk_range: float) -> np.ndarray:
    """Where an adversary in a filled pocket could see: the line-of-sight discs of its cells.

    Filling a pocket stops it being a frontier to explore or walk into, but an adversary
    is a point here and a one-cell pocket can hold it (``bench safety`` mission 719: an
    adversary in the one uncleared cell against a wall, its disc otherwise cleared, and the
    operator walked in). So each filled cell counts as a possible adversary, its disc judged
    by sight on ``view`` (the unfilled map: it sees through unknown space). The C++ core's
    ``pocketZones``, which ``core.safe_map(..., sight=view)`` adds to ``Z_h``.

    Args:
        view: the map before filling.
        filled: :func:`fill_unknown_holes` of it.
        risk_range: the adversaries' risk range [m].
    """
    return _POCKET_ZONES.get((core.grid_key(filled), core.grid_key(view), float(risk_range)),
                             lambda: _core.pocket_zones(filled._grid, view._grid, float(risk_range)))
