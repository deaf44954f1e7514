"""Writes rooms.pgm, the floorplan of stage_examples.world (run once; the output is committed).

240 x 160 pixels at 0.05 m/pixel (the world scales it to 12 x 8 m): a 2-pixel outer
wall and a 4-pixel wall at x = 6 m splitting two rooms, with a 1.2 m door in its middle.

    python3 make_bitmap.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 240, 160


def rooms() -> np.ndarray:
    """The image, row 0 at the top."""
    img = np.full((HEIGHT, WIDTH), 255, dtype=np.uint8)
    img[:2, :] = img[-2:, :] = 0
    img[:, :2] = img[:, -2:] = 0
    img[:, 118:122] = 0
    img[68:92, 118:122] = 255  # the door: y in [3.4, 4.6] m
    return img


def write_pgm(path: Path, img: np.ndarray) -> None:
    """Binary (P5) PGM."""
    path.write_bytes(b"P5\n%d %d\n255\n" % (img.shape[1], img.shape[0]) + img.tobytes())


if __name__ == "__main__":
    write_pgm(Path(__file__).with_name("rooms.pgm"), rooms())
