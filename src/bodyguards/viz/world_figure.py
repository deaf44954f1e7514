"""A picture of a world's ground truth, to compare with the same world in Stage."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from bodyguards import core

Pose = Tuple[float, float, float]


def truth_figure(grid: core.GridMap, path: Path, title: str, robots: Sequence[Tuple[str, Pose]] = (),
                 marks: Dict[str, Tuple[float, float]] | None = None) -> Path:
    """Write the grid as a PNG in world metres: occupied black, free white, unknown grey.

    Args:
        grid: the ground truth.
        path: the PNG to write.
        title: the figure's title.
        robots: ``(name, (x, y, yaw))`` drawn as arrows with their names.
        marks: labelled points, e.g. ``{"start": (x, y), "goal": (x, y)}``.

    Returns:
        ``path``.
    """
    img = np.full(grid.shape, 0.6)
    img[grid.known_free()] = 1.0
    img[grid.occupied()] = 0.0
    x0, y0 = grid.origin
    extent = [x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution]
    width = 8.0
    height = max(2.0, min(16.0, width * grid.height / max(1, grid.width)))
    fig, ax = plt.subplots(figsize=(width, height + 0.6))
    ax.imshow(img, origin="lower", extent=extent, cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
    reach = 0.02 * max(extent[1] - extent[0], extent[3] - extent[2])
    for k, (name, (x, y, yaw)) in enumerate(robots):
        color = f"C{k % 10}"
        ax.arrow(x, y, reach * math.cos(yaw), reach * math.sin(yaw), width=reach / 4, color=color)
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 4), color=color, fontsize=8)
    for label, (x, y) in (marks or {}).items():
        ax.plot([x], [y], marker="*", markersize=12, color="tab:red")
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, -10), color="tab:red", fontsize=8)
    ax.set_title(title)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)
