"""Map abstraction speed: a 2,000 x 2,000-pixel occupancy map to cells.

Writes a synthetic floor plan (0.05 m/pixel, 100 m x 100 m: a grid of rooms
with doors, scattered furniture, unknown patches; trinary PGM as map_saver
saves it) to a temporary folder and times each step of the pipeline of
ltlsym.model.maps (docs/maps.md): reading and classifying the image, inflating
obstacles, abstracting to cells, building the wTS. Each configuration runs
``--repeat`` times; the table shows the best run. Target: read + classify +
inflate + cells <= 2 CPU seconds for 2,000 x 2,000 pixels (CPU, not wall, so
that a loaded machine does not miss it). Writes
``benchmarks/results/maps.json``.

    python benchmarks/maps.py [--size PIXELS] [--repeat N] [--quick]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ltlsym.model import maps

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "maps.json"
RESOLUTION = 0.05
CONFIGS = ((0.5, 0.2, 4), (0.5, 0.2, 8), (1.0, 0.3, 8), (0.25, 0.1, 4))
TARGET_SECONDS = 2.0


def floorplan(size: int, seed: int = 1) -> np.ndarray:
    """A ``size x size`` trinary image: rooms of 10 m with 1.5 m doors."""
    rng = np.random.default_rng(seed)
    img = np.full((size, size), 254, np.uint8)
    room, wall, door = 200, 3, 30  # pixels: 10 m rooms, 0.15 m walls, 1.5 m doors
    for k in range(0, size, room):
        img[k:k + wall, :] = 0
        img[:, k:k + wall] = 0
    for k in range(0, size, room):
        for m in range(room // 2, size, room):
            img[k:k + wall, m:m + door] = 254
            img[m:m + door, k:k + wall] = 254
    for _ in range(size * size // 4000):  # furniture: 0.25-1 m boxes
        i, j = rng.integers(0, size, 2)
        h, w = rng.integers(5, 20, 2)
        img[i:i + h, j:j + w] = 0
    for _ in range(size * size // 40000):  # areas the scan never saw
        i, j = rng.integers(0, size, 2)
        img[i:i + 40, j:j + 40] = 205
    return img


def write(folder: Path, img: np.ndarray) -> Path:
    (folder / "bench.pgm").write_bytes(
        f"P5\n{img.shape[1]} {img.shape[0]}\n255\n".encode() + img.tobytes())
    path = folder / "bench.yaml"
    path.write_text(f"image: bench.pgm\nresolution: {RESOLUTION}\n"
                    "origin: [-50.0, -50.0, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return path


def timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def run_once(path: Path, cell: float, inflate: float, moves: int) -> dict:
    cpu0 = time.process_time()
    omap, read_s = timed(maps.read_map, path)
    blocked, inflate_s = timed(maps.blocked_pixels, omap, inflate)
    free, cells_s = timed(maps.free_cells, blocked, cell / RESOLUTION)
    abstract_cpu_s = time.process_time() - cpu0
    grid = maps.MapGrid(omap, cell, inflate, "obstacle", blocked, free)
    start = grid.free_regions()[0]
    wts, wts_s = timed(maps.map_wts, grid, start, moves=moves)
    return {"read_classify_s": read_s, "inflate_s": inflate_s, "cells_s": cells_s,
            "abstract_s": read_s + inflate_s + cells_s,
            "abstract_cpu_s": abstract_cpu_s, "wts_s": wts_s,
            "regions": len(wts.regions), "wts_moves": len(wts.moves),
            "cells": grid.rows * grid.cols}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=2000, help="pixels per side")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one run of each")
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else args.repeat
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        path = write(Path(tmp), floorplan(args.size))
        for cell, inflate, moves in CONFIGS:
            runs = [run_once(path, cell, inflate, moves) for _ in range(repeat)]
            best = min(runs, key=lambda r: r["abstract_cpu_s"])
            rows.append({"pixels": f"{args.size}x{args.size}", "cell_m": cell,
                         "inflate_m": inflate, "moves": moves, **best,
                         "within_target": best["abstract_cpu_s"] <= TARGET_SECONDS})
    head = (f"{'pixels':>10} {'cell':>5} {'infl':>5} {'mv':>2} {'read+cls':>9} "
            f"{'inflate':>8} {'cells':>7} {'abstract':>9} {'wts':>7} "
            f"{'regions':>8} {'moves':>8}")
    print(head)
    for r in rows:
        print(f"{r['pixels']:>10} {r['cell_m']:>5} {r['inflate_m']:>5} "
              f"{r['moves']:>2} {r['read_classify_s']:>8.3f}s {r['inflate_s']:>7.3f}s "
              f"{r['cells_s']:>6.3f}s {r['abstract_s']:>8.3f}s {r['wts_s']:>6.3f}s "
              f"{r['regions']:>8} {r['wts_moves']:>8}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"machine": platform.platform(),
                               "python": platform.python_version(),
                               "numpy": np.__version__, "repeat": repeat,
                               "target_seconds": TARGET_SECONDS, "rows": rows},
                              indent=2) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")
    slow = [r for r in rows if not r["within_target"]]
    for r in slow:
        print(f"maps.py: {r['pixels']} pixels, cell {r['cell_m']:g} m, inflate "
              f"{r['inflate_m']:g} m: abstraction took {r['abstract_cpu_s']:.2f} "
              f"CPU s, over the {TARGET_SECONDS:g} s target", file=sys.stderr)
    return 1 if slow else 0


if __name__ == "__main__":
    raise SystemExit(main())
