"""Mission figures in the manner of the paper's single-robot run: map and timeline, plus a GIF."""

from __future__ import annotations

from pathlib import Path
from typing import List

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from bodyguards import core
from bodyguards.sim.engine import Simulation

ROBOT_COLORS = ["tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
MODE_LEVELS = {"explore": 2, "ring": 2, "return": 1, "wait": 0, "idle": 0}


def _extent(grid: core.GridMap) -> List[float]:
    x0, y0 = grid.origin
    return [x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution]


def _map_image(truth: core.GridMap, known: core.GridMap, risk: np.ndarray) -> np.ndarray:
    """RGB: ground truth faint, the operator's map solid, true risk regions (LOS discs) red."""
    img = np.ones((*truth.shape, 3))
    img[truth.occupied()] = 0.82
    img[~truth.occupied()] = 0.96
    img[known.known_free()] = 1.0
    img[known.occupied()] = 0.1
    img[risk] = img[risk] * 0.6 + np.array([1.0, 0.25, 0.25]) * 0.4
    return img


def _draw_scene(ax, sim: Simulation, upto: float = np.inf) -> None:
    truth = sim.truth
    ax.imshow(_map_image(truth, sim.operator.view.knowledge.grid, sim.safety.risk_mask), origin="lower",
              extent=_extent(truth), interpolation="nearest")
    for a in sim.adversaries:
        ax.add_patch(Circle(a.position, a.risk_range, fill=False, color="red", alpha=0.5, lw=0.6, ls="--"))
        ax.plot(*a.position, marker="x", color="red", ms=7, mew=2)
    for i, r in enumerate(sim.robots):
        traj = np.array([p for p in r.trajectory if p[0] <= upto])
        if len(traj):
            ax.plot(traj[:, 1], traj[:, 2], color=ROBOT_COLORS[i % len(ROBOT_COLORS)], lw=0.9, alpha=0.8,
                    label=r.view.name)
    traj = np.array([p for p in sim.operator.trajectory if p[0] <= upto])
    if len(traj):
        ax.plot(traj[:, 1], traj[:, 2], color="tab:green", lw=2.2, label="operator")
    for kind, marker, color in (("meeting", "o", "tab:blue"), ("return", "*", "gold")):
        pts = np.array([e.position for e in sim.events if e.kind == kind and e.time <= upto])
        if len(pts):
            ax.scatter(pts[:, 0], pts[:, 1], marker=marker, s=60, color=color, edgecolor="k", lw=0.5, zorder=5,
                       label=f"{kind} events")
    start = sim.operator.trajectory[0][1:]
    ax.plot(*start, marker="s", color="k", ms=8, label="start")
    ax.plot(*sim.params.goal, marker="*", color="tab:green", ms=16, mec="k", label="goal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")


def mission_figure(sim: Simulation, path: Path) -> Path:
    """``mission.png``: maps, trajectories, adversaries with risk discs, events, start and goal."""
    fig, ax = plt.subplots(figsize=(8, 8))
    _draw_scene(ax, sim)
    ax.set_title(f"{sim.strategy.name}: {sim.status or 'interrupted'} at t = {sim.t:.0f} s")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def timeline_figure(sim: Simulation, path: Path) -> Path:
    """``timeline.png``: robot modes, explored vs received area, the operator's remaining distance."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    ax = axes[0]
    for i, r in enumerate(sim.robots):
        times = [t for t, _ in r.modes] + [sim.t]
        levels = [MODE_LEVELS.get(m, 0) + 3 * i for _, m in r.modes]
        if levels:
            ax.step(times, levels + levels[-1:], where="post", color=ROBOT_COLORS[i % len(ROBOT_COLORS)],
                    label=r.view.name)
        if r.failed_at is not None:  # a failed robot: a cross where it stopped for good
            ax.plot([r.failed_at], [3 * i], "x", color="black", ms=9, mew=2,
                    label="robot failed" if not any(q.failed_at is not None for q in sim.robots[:i]) else None)
    ax.set_yticks([MODE_LEVELS[m] + 3 * i for i in range(len(sim.robots)) for m in ("idle", "return", "explore")])
    ax.set_yticklabels([m for _ in sim.robots for m in ("idle", "return", "explore")], fontsize=7)
    ax.set_title("robot modes")
    for e in sim.events:
        if e.kind == "return":
            ax.axvline(e.time, color="gold", lw=0.8, alpha=0.7)
    hist = np.array(sim.history) if sim.history else np.zeros((0, 3))
    ax = axes[1]
    if len(hist):
        ax.plot(hist[:, 0], hist[:, 1], label="explored by robots")
        ax.plot(hist[:, 0], hist[:, 2], label="received by operator")
    ax.set_ylabel("area [m²]")
    ax.legend(fontsize=8)
    ax = axes[2]
    est = np.array(sim.estimates) if sim.estimates else np.zeros((0, 2))
    if len(est):
        ax.plot(est[:, 0], est[:, 1], color="tab:green")
    ax.set_ylabel("est. remaining [m]")
    ax.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def mission_gif(sim: Simulation, path: Path, frames: int = 40) -> Path:
    """An animation of the trajectories growing over the mission (final maps as background)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, ax = plt.subplots(figsize=(6, 6))
    times = np.linspace(0.0, max(sim.t, 1e-9), frames)

    def draw(k: int):
        ax.clear()
        _draw_scene(ax, sim, upto=times[k])
        ax.set_title(f"t = {times[k]:.0f} s")

    anim = FuncAnimation(fig, draw, frames=frames)
    anim.save(path, writer=PillowWriter(fps=8))
    plt.close(fig)
    return path
