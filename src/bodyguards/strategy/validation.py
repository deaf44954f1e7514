"""Checks of parameter values shared by the strategies' dataclasses and solvers."""

from __future__ import annotations

import numpy as np


def is_real(value: object) -> bool:
    """True for a Python or numpy number that is not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def is_int(value: object) -> bool:
    """True for a Python or numpy integer that is not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)
