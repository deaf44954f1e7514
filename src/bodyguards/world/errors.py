"""The one error type of world, map and mission loading."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Union

PathLike = Union[str, Path]


class WorldError(ValueError):
    """A world, map or mission file that cannot be loaded.

    ``str(err)`` reads ``"<file name>:<line>: <message>"`` (``"<file name>: <message>"``
    without a line, just the message without a file), e.g.
    ``office.world:17: unknown model 'flooorplan'``.

    Attributes:
        message: what is wrong, without the location.
        path: the offending file, or ``None``.
        line: 1-based line in ``path``, or ``None``.
    """

    def __init__(self, message: str, path: Optional[PathLike] = None, line: Optional[int] = None) -> None:
        self.message = str(message)
        self.path = Path(path) if path is not None else None
        self.line = int(line) if line is not None else None
        super().__init__(self._render())

    def _render(self) -> str:
        if self.path is None:
            return self.message
        if self.line is None:
            return f"{self.path.name}: {self.message}"
        return f"{self.path.name}:{self.line}: {self.message}"

    def __str__(self) -> str:
        return self._render()

    def __reduce__(self):  # keeps the attributes across pickling (multiprocessing)
        return (type(self), (self.message, self.path, self.line))


class GridSizeError(WorldError):
    """A map that would need more grid cells than is sensible at the requested resolution."""
