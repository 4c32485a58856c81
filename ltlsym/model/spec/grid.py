"""Grid workspaces: ``workspace: {grid: {rows, cols, moves, obstacles}}``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import cast

from ..builders import grid_wts
from ..wts import WTS
from .check import (
    WORKSPACE_KEYS,
    Checker,
    Workspace,
    by_label,
    check_costs,
    check_labels,
)
from .text import count, id_hint, index, join, short, show

GRID_KEYS = ("rows", "cols", "moves", "obstacles")


def check_grid(chk: Checker, ws: Mapping, path: str) -> Workspace:
    """A grid of ``rows x cols`` cells numbered row by row from 1, less the
    obstacles, with 4 or 8 moves."""
    chk.keys(ws, path, WORKSPACE_KEYS)
    gpath = join(path, "grid")
    grid = ws["grid"]
    broken = Workspace(path, {}, None)
    if not chk.mapping(grid, gpath, "grid"):
        return broken
    chk.keys(grid, gpath, GRID_KEYS, required=("rows", "cols"))
    if "regions" in ws or "edges" in ws or "directed" in ws:
        chk.error(path, "give either grid or regions/edges, not both")
    rows, cols = grid.get("rows"), grid.get("cols")
    ok = ("rows" in grid and chk.integer(rows, join(gpath, "rows"), "rows")) \
        & ("cols" in grid and chk.integer(cols, join(gpath, "cols"), "cols"))
    if ok and rows * cols > chk.caps.regions:
        chk.error(gpath, f"a {count(rows)}x{count(cols)} grid has "
                  f"{count(rows * cols)} regions, more than the cap of "
                  f"{chk.caps.regions:,} regions per workspace")
        ok = False
    moves = grid.get("moves", 4)
    if isinstance(moves, bool) or moves not in (4, 8):
        chk.error(join(gpath, "moves"), f"moves must be 4 or 8, got {show(moves)}")
        ok = False
    if "coords" in ws:
        chk.error(join(path, "coords"), "coords are for graph workspaces; "
                  "grid cells have their own")
    obstacles = _check_obstacles(chk, grid, gpath, rows * cols if ok else None,
                                 f"{rows}x{cols}")
    move_cost, stay, stay_cost = check_costs(chk, ws, path, grid=True)
    if not ok:
        return broken
    space = Workspace(path, {}, None, frozenset(str(o) for o in obstacles),
                       cells=rows * cols)
    labels = check_labels(chk, ws, path, space)
    space.labels = frozenset().union(*labels.values())
    space.labelled = by_label(labels)
    limits = chk.limits
    cell_labels = cast(Mapping[int, frozenset[str]], labels)  # region() gives ints

    def make(start) -> WTS:  # an int, as region() of a grid gives
        return grid_wts(rows, cols, start, moves=moves, obstacles=obstacles,
                        move_cost=move_cost, stay=stay, stay_cost=stay_cost,
                        labels=cell_labels, limits=limits)

    space.build = make
    return space


def _check_obstacles(chk: Checker, grid: Mapping, gpath: str, cells: int | None,
                     shape: str) -> list[int]:
    obstacles: list[int] = []
    seen: set[int] = set()
    raw = grid.get("obstacles", [])
    opath = join(gpath, "obstacles")
    if not chk.seq(raw, opath, "obstacles"):
        return obstacles
    for k, o in enumerate(raw):
        chk.tick()
        ipath = index(opath, k)
        if isinstance(o, bool) or not isinstance(o, int):
            chk.error(ipath, "an obstacle is a region id (integer), "
                      f"got {show(o)}{id_hint(o)}")
        elif cells is not None and not 1 <= o <= cells:
            chk.error(ipath, f"obstacle {short(o)} is outside the {shape} grid "
                      f"(regions 1..{cells})")
        elif o in seen:
            chk.error(ipath, f"duplicate obstacle {o}")
        else:
            obstacles.append(o)
            seen.add(o)
    return obstacles
