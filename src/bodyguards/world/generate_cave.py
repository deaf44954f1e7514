"""A seeded subterranean cave bitmap: curvy branching tunnels, chambers and dead ends.

Tunnels follow the edges of a Euclidean minimum spanning tree over random nodes, plus a
few extra edges that close loops; each is a noise-bent centre line swept by discs 1.5-3 m
across. Some nodes widen into chambers, short side tunnels end blind, rock is everywhere else.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

FREE_PX = 255
ROCK_PX = 0
MIN_WIDTH = 1.5  # tunnel width [m]
MAX_WIDTH = 3.0


def _nodes(rng: np.random.Generator, width_m: float, height_m: float, margin: float, spacing: float) -> np.ndarray:
    """Random points at least ``spacing`` apart, ``margin`` from the border: ``(N, 2)`` [m]."""
    target = int((width_m - 2 * margin) * (height_m - 2 * margin) / (spacing * spacing * 1.6))
    pts = np.zeros((0, 2))
    for _ in range(target * 40):
        if len(pts) >= target:
            break
        p = rng.uniform((margin, margin), (width_m - margin, height_m - margin))
        if len(pts) == 0 or np.hypot(*(pts - p).T).min() >= spacing:
            pts = np.vstack((pts, p))
    return pts


def _spanning_tree(pts: np.ndarray) -> list[tuple[int, int]]:
    """Edges of the Euclidean minimum spanning tree (Prim)."""
    n = len(pts)
    dist = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    inside = np.zeros(n, bool)
    inside[0] = True
    best, parent = dist[0].copy(), np.zeros(n, int)
    edges = []
    for _ in range(n - 1):
        k = int(np.argmin(np.where(inside, np.inf, best)))
        edges.append((int(parent[k]), k))
        inside[k] = True
        closer = dist[k] < best
        best[closer], parent[closer] = dist[k][closer], k
    return edges


def _loops(pts: np.ndarray, tree: list[tuple[int, int]], count: int, rng: np.random.Generator) -> list[tuple[int, int]]:
    """``count`` short extra edges, each joining nodes far apart along the tree."""
    n = len(pts)
    hops = np.full((n, n), n, int)
    adj = [[] for _ in range(n)]
    for a, b in tree:
        adj[a].append(b)
        adj[b].append(a)
    for s in range(n):  # breadth-first hop counts along the tree
        hops[s, s], queue = 0, [s]
        for u in queue:
            for v in adj[u]:
                if hops[s, v] == n:
                    hops[s, v] = hops[s, u] + 1
                    queue.append(v)
    dist = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    a, b = np.nonzero(np.triu((hops >= 4) & (dist < 18.0)))
    order = rng.permutation(len(a))
    out: list[tuple[int, int]] = []
    for k in order:
        if len(out) >= count:
            break
        if all(min(math.hypot(*(pts[a[k]] - pts[i])), math.hypot(*(pts[b[k]] - pts[j]))) > 6.0 for i, j in out):
            out.append((int(a[k]), int(b[k])))
    return out


def _tunnel(img: np.ndarray, a: np.ndarray, b: np.ndarray, rng: np.random.Generator, resolution: float,
            box: tuple[float, float, float, float], widths: tuple[float, float] = (MIN_WIDTH, MAX_WIDTH)) -> np.ndarray:
    """Sweep a bent tunnel from ``a`` to ``b`` [m] into ``img``; its centre line ``(N, 2)`` [m]."""
    d = b - a
    length = float(np.hypot(*d))
    t = np.linspace(0.0, 1.0, max(2, int(length / 0.2)))
    normal = np.array((-d[1], d[0])) / max(length, 1e-9)
    bend = np.zeros_like(t)
    for k in (1, 2, 3, 4, 5):
        bend += rng.normal(0.0, 0.1 * length / k) * np.sin(k * math.pi * t)
    line = a + np.outer(t, d) + np.outer(bend, normal)
    line = np.clip(line, (box[0], box[1]), (box[2], box[3]))
    base = rng.uniform(widths[0] + 0.2, widths[1] - 0.2)
    wobble = 0.35 * np.sin(2 * math.pi * t * rng.uniform(0.5, 2.0) + rng.uniform(0, 2 * math.pi))
    width = np.clip(base + wobble + rng.normal(0.0, 0.08, len(t)), widths[0], widths[1])
    for (x, y), w in zip(line, width):
        cv2.circle(img, (round(x / resolution), round(y / resolution)),
                   round(w / 2 / resolution), FREE_PX, -1)
    return line


def _chamber(img: np.ndarray, c: np.ndarray, rng: np.random.Generator, resolution: float,
             box: tuple[float, float, float, float]) -> None:
    """A blob of overlapping discs around ``c`` [m], up to about 9 m across."""
    for _ in range(int(rng.integers(3, 7))):
        p = np.clip(c + rng.normal(0.0, 1.4, 2), (box[0], box[1]), (box[2], box[3]))
        r = rng.uniform(1.4, 3.0)
        r = min(r, p[0] - box[0] + 1.0, box[2] - p[0] + 1.0, p[1] - box[1] + 1.0, box[3] - p[1] + 1.0)
        cv2.circle(img, (round(p[0] / resolution), round(p[1] / resolution)),
                   round(r / resolution), FREE_PX, -1)


def cave_bitmap(width_m: float = 65.0, height_m: float = 57.0, resolution: float = 0.1, seed: int = 0,
                loops: int = 7, spurs: int = 8) -> np.ndarray:
    """A cave of branching, curvy tunnels 1.5-3 m wide, with chambers and dead ends.

    Args:
        width_m: map width [m].
        height_m: map height [m].
        resolution: image resolution [m/pixel].
        seed: random seed; the same seed gives the same image.
        loops: tunnels added to the spanning tree, each closing a loop.
        spurs: blind side tunnels.

    Returns:
        ``(round(height_m / resolution), round(width_m / resolution))`` uint8 image, 255 free,
        0 rock, row 0 at the top.
    """
    rng = np.random.default_rng(seed)
    img = np.full((round(height_m / resolution), round(width_m / resolution)), ROCK_PX, np.uint8)
    margin = 2.5  # solid rock at least this thick along the border [m]
    box = (margin + MAX_WIDTH / 2, margin + MAX_WIDTH / 2, width_m - margin - MAX_WIDTH / 2,
           height_m - margin - MAX_WIDTH / 2)
    pts = _nodes(rng, width_m, height_m, margin + 3.0, spacing=6.0)
    tree = _spanning_tree(pts)
    lines = [_tunnel(img, pts[a], pts[b], rng, resolution, box) for a, b in tree + _loops(pts, tree, loops, rng)]
    degree = np.bincount(np.array(tree).ravel(), minlength=len(pts))
    for k, p in enumerate(pts):
        if rng.random() < (0.5 if degree[k] == 1 else 0.25):
            _chamber(img, p, rng, resolution, box)
    made, centre = 0, np.concatenate(lines)
    for _ in range(spurs * 30):
        if made >= spurs:
            break
        a = centre[int(rng.integers(len(centre)))]
        angle, length = rng.uniform(0, 2 * math.pi), rng.uniform(4.0, 9.0)
        b = a + length * np.array((math.cos(angle), math.sin(angle)))
        if not (box[0] <= b[0] <= box[2] and box[1] <= b[1] <= box[3]):
            continue
        # Blind: the far end and its surroundings are still rock.
        probe = np.zeros_like(img)
        cv2.circle(probe, (round(b[0] / resolution), round(b[1] / resolution)),
                   round(3.5 / resolution), 1, -1)
        if (img[probe > 0] == FREE_PX).any():
            continue
        _tunnel(img, a, b, rng, resolution, box, widths=(MIN_WIDTH, 2.2))
        made += 1
    edge = round(margin / resolution)
    img[:edge, :] = img[-edge:, :] = ROCK_PX
    img[:, :edge] = img[:, -edge:] = ROCK_PX
    # Keep one cave: a chamber disc may have landed clear of its tunnels.
    _, labels = cv2.connectedComponents((img == FREE_PX).astype(np.uint8), connectivity=4)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    img[labels != int(np.argmax(sizes))] = ROCK_PX
    return np.ascontiguousarray(img[::-1])
