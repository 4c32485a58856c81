"""Write the bundled floor-plan map: ``floorplan/floorplan.pgm`` and ``.yaml``.

An 11 m x 8 m building at 0.05 m/pixel, as ROS map_saver saves a SLAM map
(trinary: free 254, occupied 0, unknown 205): two rooms side by side, each
with a door onto a corridor below them, a table in the west room, a cabinet in
the east room, and a patch of the corridor the scan never saw (unknown). Walls
are 0.1 m thick and run along the middle of 1 m cells, so that a 1 m cell
abstraction with a 0.2 m robot radius keeps the doors and the rooms open.
The map origin is (-2, -1): the building's lower-left corner in the map frame.

Run it from anywhere: ``python specs/maps/make_floorplan.py``. The output is
the same on every run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PX = 20  # pixels per metre: resolution 0.05 m
WIDTH, HEIGHT = 11, 8  # metres
FREE, WALL, UNSEEN = 254, 0, 205
ORIGIN = (-2.0, -1.0)


def rect(img: np.ndarray, u0: float, u1: float, v0: float, v1: float, value: int):
    """Fill the box u0 <= u < u1, v0 <= v < v1 (metres from the lower-left)."""
    j0, j1 = round(u0 * PX), round(u1 * PX)
    b0, b1 = round(v0 * PX), round(v1 * PX)
    rows = img.shape[0]
    img[rows - b1:rows - b0, j0:j1] = value


def floorplan() -> np.ndarray:
    img = np.full((HEIGHT * PX, WIDTH * PX), UNSEEN, np.uint8)
    rect(img, 0.45, 10.55, 0.45, 7.55, WALL)        # outer wall
    rect(img, 0.55, 10.45, 0.55, 7.45, FREE)        # inside
    rect(img, 0.45, 1.7, 3.45, 3.55, WALL)          # corridor wall, west door
    rect(img, 3.3, 7.7, 3.45, 3.55, WALL)           # ... east door
    rect(img, 9.3, 10.55, 3.45, 3.55, WALL)
    rect(img, 5.45, 5.55, 3.45, 7.55, WALL)         # between the rooms
    rect(img, 3.2, 3.8, 5.2, 5.8, WALL)             # table, west room
    rect(img, 7.2, 7.8, 6.2, 6.8, WALL)             # cabinet, east room
    rect(img, 5.3, 5.7, 1.2, 1.7, UNSEEN)           # unseen patch, corridor
    return img


def write_pgm(path: Path, img: np.ndarray) -> None:
    header = f"P5\n{img.shape[1]} {img.shape[0]}\n255\n".encode("ascii")
    path.write_bytes(header + img.tobytes())


MAP_YAML = f"""\
image: floorplan.pgm
mode: trinary
resolution: {1 / PX}
origin: [{ORIGIN[0]}, {ORIGIN[1]}, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def main() -> None:
    out = Path(__file__).resolve().parent / "floorplan"
    out.mkdir(exist_ok=True)
    write_pgm(out / "floorplan.pgm", floorplan())
    (out / "floorplan.yaml").write_text(MAP_YAML, encoding="utf-8")
    print(f"wrote {out / 'floorplan.pgm'} and {out / 'floorplan.yaml'}")


if __name__ == "__main__":
    main()
