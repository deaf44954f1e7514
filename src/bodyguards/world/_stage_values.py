"""Typed reading of Stage property values, units and poses (internal; see :mod:`stage`).

Every reader raises :class:`WorldError` at the property's ``file:line`` when the value
has the wrong shape, so a malformed world never fails later with a bare exception.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

from bodyguards.world._stage_parser import Property, StageFile, StageModel, Value
from bodyguards.world.errors import WorldError

Pose = Tuple[float, float, float]
"""``(x [m], y [m], yaw [rad])``."""


class Units:
    """``unit_length`` / ``unit_angle`` settings (metres and degrees by default)."""

    def __init__(self, world_file: StageFile) -> None:
        self.length = 1.0
        self.angle = math.pi / 180.0  # file angle unit -> radians
        self.to_degrees = 1.0  # file angle unit -> degrees
        prop = world_file.settings.get("unit_length")
        if prop is not None:
            factors = {"m": 1.0, "cm": 0.01, "mm": 0.001}
            if prop.value not in factors:
                raise WorldError(f'unit_length: expected "m", "cm" or "mm", got {show(prop.value)}', prop.path,
                                 prop.line)
            self.length = factors[str(prop.value)]
        prop = world_file.settings.get("unit_angle")
        if prop is not None:
            factors = {"degrees": math.pi / 180.0, "radians": 1.0}
            if prop.value not in factors:
                raise WorldError(f'unit_angle: expected "degrees" or "radians", got {show(prop.value)}',
                                 prop.path, prop.line)
            self.angle = factors[str(prop.value)]
            self.to_degrees = math.degrees(self.angle)


def show(value: Value) -> str:
    """A value as it would be written in a world file."""
    if isinstance(value, tuple):
        return "[ " + " ".join(show(v) for v in value) + " ]"
    return f'"{value}"' if isinstance(value, str) else repr(value)


def number(prop: Property, name: str, positive: bool = False) -> float:
    """A finite number (positive when asked)."""
    value = prop.value
    ok = isinstance(value, (int, float)) and math.isfinite(value) and (value > 0 or not positive)
    if not ok:
        what = "a positive number" if positive else "a number"
        raise WorldError(f"{name}: expected {what}, got {show(value)}", prop.path, prop.line)
    return float(value)


def vector(prop: Property, name: str, lengths: Sequence[int]) -> Tuple[float, ...]:
    """A vector of finite numbers whose length is one of ``lengths``."""
    value = prop.value
    ok = (
        isinstance(value, tuple)
        and len(value) in lengths
        and all(isinstance(v, (int, float)) and math.isfinite(v) for v in value)
    )
    if not ok:
        sizes = " or ".join(str(n) for n in lengths)
        raise WorldError(f"{name}: expected a vector of {sizes} numbers, got {show(value)}", prop.path, prop.line)
    return tuple(float(v) for v in value)


def pose_of(model: StageModel, key: str, units: Units) -> Pose:
    """``pose``/``origin`` as ``(x, y, yaw_rad)``: ``[x y z a]``, legacy ``[x y a]`` or ``[x y]``."""
    prop = model.props.get(key)
    if prop is None:
        return (0.0, 0.0, 0.0)
    v = vector(prop, key, (2, 3, 4))
    yaw = v[3] if len(v) == 4 else (v[2] if len(v) == 3 else 0.0)
    return (v[0] * units.length, v[1] * units.length, yaw * units.angle)


def height_of(model: StageModel, key: str, units: Units) -> float:
    """The z [m] of ``pose``/``origin`` (only the 4-vector form has one)."""
    prop = model.props.get(key)
    if prop is None:
        return 0.0
    v = vector(prop, key, (2, 3, 4))
    return v[2] * units.length if len(v) == 4 else 0.0


def compose(a: Pose, b: Pose) -> Pose:
    """Pose ``b`` given in frame ``a``, in ``a``'s parent frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def truthy(value: Optional[Value]) -> bool:
    """Stage's reading of an int flag: any non-zero number."""
    return isinstance(value, (int, float)) and value != 0


def label(model: StageModel) -> str:
    """``type 'name'`` for messages."""
    return f"{model.type} '{model.name}'" if model.name else model.type
