"""Writes office.pgm, the bitmap of willow_style.world (run once; the output is committed).

160 x 120 pixels at 0.1 m/pixel (the world scales it to 16 x 12 m): a 3-pixel outer
wall, a 2-pixel wall splitting two rooms with a 2 m door, a 1-pixel (0.1 m) wall in the
right room, a 1 m dark square near the image's top-left corner and a patch of the grey
(205) map_server uses for unknown, which Stage treats as free (not dark).

    python3 make_bitmap.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 160, 120


def office() -> np.ndarray:
    """The image, row 0 at the top."""
    img = np.full((HEIGHT, WIDTH), 254, dtype=np.uint8)
    img[:3, :] = img[-3:, :] = 0
    img[:, :3] = img[:, -3:] = 0
    img[:, 80:82] = 0
    img[50:70, 80:82] = 254  # the door
    img[30, 82:140] = 0  # thin wall
    img[10:20, 10:20] = 0  # top-left marker
    img[100:110, 30:40] = 205  # "unknown" grey
    return img


def write_pgm(path: Path, img: np.ndarray) -> None:
    """Binary (P5) PGM."""
    path.write_bytes(b"P5\n%d %d\n255\n" % (img.shape[1], img.shape[0]) + img.tobytes())


if __name__ == "__main__":
    write_pgm(Path(__file__).with_name("office.pgm"), office())
