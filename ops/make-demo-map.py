"""Writes the demo room's map (src/mrpos/daemon/data/demo-room-map.{yaml,pgm}), a map_server pair as Nav2
reads it: walls around the paper's room, a shelf, a table, a pillar, a stool, a flower pot and a
box, in the map frame (ROS axes; the demo's map <- target is identity, so map x = target z and
map y = -target x). Run it again after changing the room: python3 ops/make-demo-map.py"""

from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent.parent / "src" / "mrpos" / "daemon" / "data"
RES, ORIGIN, SIZE = 0.05, (-2.5, -3.5), (7.5, 7.0)  # metres per cell; map corner; x, y extent
ROOM = (-2.2, 4.6, -3.2, 3.2)  # x0, x1, y0, y1 inside the walls
WALL = 0.1
THINGS = {  # x0, x1, y0, y1 in the map
    "shelf": (0.0, 2.0, 2.85, 3.2),
    "low table": (1.0, 2.2, -3.2, -2.7),
    "pillar": (-1.55, -1.25, 1.45, 1.75),
    "stool": (0.45, 0.75, 0.45, 0.75),
    "flower pot": (3.85, 4.15, -0.15, 0.15),
    "box": (3.9, 4.3, 1.7, 2.1),
}


def main() -> None:
    w, h = round(SIZE[0] / RES), round(SIZE[1] / RES)
    xs = ORIGIN[0] + (np.arange(w) + 0.5) * RES
    ys = ORIGIN[1] + (np.arange(h) + 0.5) * RES
    x, y = np.meshgrid(xs, ys)  # row = y (from the origin up), col = x

    def inside(x0, x1, y0, y1, pad=0.0):
        return (x >= x0 - pad) & (x <= x1 + pad) & (y >= y0 - pad) & (y <= y1 + pad)

    pixels = np.full((h, w), 205, np.uint8)  # unknown outside the room
    pixels[inside(*ROOM, pad=WALL)] = 0  # the wall ring, cut by the free inside below
    pixels[inside(*ROOM)] = 254
    for box in THINGS.values():
        pixels[inside(*box)] = 0
    image = np.flipud(pixels)  # PGM rows run top to bottom: the far edge first
    (OUT / "demo-room-map.pgm").write_bytes(f"P5\n# MRPoS demo room\n{w} {h}\n255\n".encode() + image.tobytes())
    (OUT / "demo-room-map.yaml").write_text(
        "# The MRPoS demo room (ops/make-demo-map.py): map_server format, trinary mode\n"
        "image: demo-room-map.pgm\n"
        f"resolution: {RES}\n"
        f"origin: [{ORIGIN[0]}, {ORIGIN[1]}, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
    )


if __name__ == "__main__":
    main()
