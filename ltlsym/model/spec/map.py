"""Map workspaces in spec files (docs/maps.md): ``workspace: {map: ..., cell: ...}``.

Checks the keys of a map workspace, reads and abstracts the map
(ltlsym.model.maps), turns named places in world coordinates into labels, and
lets robot starts and meeting regions be points ``[x, y]``. Errors are the
spec's (key paths such as ``workspace.places.dock``); errors inside the map
file name that file and its key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import cast

from ...errors import SpecErrors
from ...files import UnreadableFile, check_readable
from .. import maps
from ..wts import WTS, Region
from .check import PLACE, Checker, Workspace, by_label, check_costs, check_labels
from .text import join, show

MAP_WORKSPACE_KEYS = ("map", "cell", "inflate", "moves", "unknown", "labels",
                      "places", "move_cost", "stay", "stay_cost")
MAX_REGIONS = 1_000_000


def _point(value) -> bool:
    return (isinstance(value, list) and len(value) == 2
            and all(maps._number(v) for v in value))


@dataclass
class MapWorkspace(Workspace):
    """A checked map workspace: region ids are grid ids, and a point ``[x, y]``
    in metres stands for the free region that holds it."""

    grid: maps.MapGrid | None = None

    def region(self, value) -> Region | None:
        if _point(value):
            if self.grid is None:
                return None
            q, _ = self.grid.locate(*value)
            return q
        return super().region(value)

    def why_not_region(self, value) -> str:
        """Why ``value`` (a start) is not a free region of this map."""
        if _point(value) and self.grid is not None:
            return f"{value!r} {self.grid.locate(*value)[1]}"
        if not isinstance(value, int) or isinstance(value, bool):
            return f"{value!r} is not a region id or a point [x, y] in metres"
        if self.grid is None or not 1 <= value <= self.cells:
            return f"{value!r} is outside the grid of the map (regions 1..{self.cells})"
        return f"{value!r} is {self.grid.why_blocked(value)}"


def map_path(chk: Checker, raw, path: str) -> Path | None:
    """The map file, relative to the folder of the spec file."""
    if not isinstance(raw, str) or not raw:
        chk.error(join(path, "map"), f"map must be the path of a map YAML file, "
                  f"got {show(raw)}")
        return None
    base = Path(chk.file).parent if chk.file else Path(".")
    return base / raw


def _options(chk: Checker, ws, path: str):
    """``(cell, inflate, moves, unknown)`` checked."""
    cell, inflate = ws.get("cell"), ws.get("inflate", 0)
    if "cell" not in ws:
        chk.error(path, "missing key 'cell' (the side of a region, in metres)")
    elif not (maps._number(cell) and cell > 0):
        chk.error(join(path, "cell"), f"cell must be a number > 0 (metres), "
                  f"got {show(cell)}")
    if not (maps._number(inflate) and inflate >= 0):
        chk.error(join(path, "inflate"), f"inflate must be a number >= 0 (metres), "
                  f"got {show(inflate)}")
    moves = ws.get("moves", 4)
    if isinstance(moves, bool) or moves not in (4, 8):
        chk.error(join(path, "moves"), f"moves must be 4 or 8, got {show(moves)}")
    unknown = ws.get("unknown", "obstacle")
    if unknown not in maps.UNKNOWN_AS:
        chk.error(join(path, "unknown"), "unknown must be obstacle or free, got "
                  f"{show(unknown)}")
    return cell, inflate, moves, unknown


def _grid(chk: Checker, ws, path: str, options) -> maps.MapGrid | None:
    """Read and abstract the map; its errors join the spec's."""
    file = map_path(chk, ws["map"], path)
    cell, inflate, _, unknown = options
    if file is None:
        return None
    try:
        check_readable(file, "map")
    except UnreadableFile as err:
        chk.error(join(path, "map"), f"no such map file: {file}"
                  if err.reason == "no such file" else f"{file} {err.reason}")
        return None
    try:
        meta = maps.read_meta(file)
        if not _cells_fit(chk, path, meta, cell):
            return None
        omap = maps.read_map(file, chk.limits)
    except SpecErrors as err:  # errors in the map file name that file
        for e in err.errors:
            if e.file is None:
                chk.error(join(path, "map"), e.reason)
            else:  # a maps.MapError: file, key and line in the map file
                chk.errors.append(e)
        return None
    try:
        return maps.abstract(omap, cell, inflate, unknown, chk.limits)
    except ValueError as err:
        chk.error(join(path, "cell"), str(err))
        return None


def _cells_fit(chk: Checker, path: str, meta: maps.MapMeta, cell: float) -> bool:
    """Whether the cell grid of the map is within ``maps.MAX_CELLS`` cells, from
    the image's header (before any pixel is decoded); else an error at
    ``cell``."""
    width, height = maps.image_size(meta.image, meta.source)
    maps.check_image_size(width, height, meta.image, meta.source)
    if cell < meta.resolution * (1 - maps.EPS):  # abstract() says why
        return True
    rows, cols = maps.grid_shape(width, height, meta.resolution, cell)
    if rows * cols <= maps.MAX_CELLS:
        return True
    chk.error(join(path, "cell"), f"cell {cell} m cuts the {width}x{height} pixel "
              f"map (resolution {meta.resolution:g} m) into {rows:,}x{cols:,} = "
              f"{rows * cols:,} cells; at most {maps.MAX_CELLS:,} (take larger "
              "cells)")
    return False


def _places(chk: Checker, ws, path: str, grid: maps.MapGrid,
            regions: dict[str, Region]) -> dict[Region | None, set[str]]:
    """``{region: {place names}}`` of ``places:`` (points and boxes in metres).
    A place in error is still known as a name (``{None: names}``), so the task
    naming it is not reported again."""
    ppath = join(path, "places")
    raw = ws.get("places", {})
    out: dict[Region | None, set[str]] = {}
    if raw is None or not chk.mapping(raw, ppath, "places"):
        return out
    for name, where in raw.items():
        npath = join(ppath, name)
        if not isinstance(name, str) or not PLACE.match(name):
            chk.error(npath, "a place name is letters, digits and _, got "
                      f"{show(name)}")
            continue
        if name in regions:
            chk.error(npath, f"place {name!r} shadows the region id {name!r}")
            continue
        if _point(where):
            q, why = grid.locate(*where)
            found = [q] if q is not None else []
        elif isinstance(where, list) and len(where) == 2 and all(map(_point, where)):
            found, why = grid.box_regions(*where)
        else:
            chk.error(npath, "a place is a point [x, y] or a box [[x0, y0], [x1, y1]] "
                      f"in metres, got {show(where)}")
            continue
        if not found:
            chk.error(npath, f"place {name!r} at {where!r} {why}")
            out.setdefault(None, set()).add(name)
        for q in found:
            out.setdefault(q, set()).add(name)
    return out


def check_map_workspace(chk: Checker, ws, path: str) -> MapWorkspace:
    """A map workspace checked (:func:`~ltlsym.model.spec.kinds.check_workspace`
    sets ``build`` to ``None`` when it has errors)."""
    before = len(chk.errors)
    chk.keys(ws, path, MAP_WORKSPACE_KEYS)
    options = _options(chk, ws, path)
    costs = check_costs(chk, ws, path, grid=True, default="euclidean")
    broken = MapWorkspace(path, {}, None)
    if len(chk.errors) > before:
        return broken
    grid = _grid(chk, ws, path, options)
    if grid is None:
        return broken
    ids = grid.free_regions()
    regions: dict[str, Region] = {str(q): q for q in ids}
    if not ids:
        chk.error(join(path, "map"), f"no cell of the map is free (cell "
                  f"{options[0]} m, inflate {options[1]} m, unknown: {options[3]})")
    elif len(ids) > MAX_REGIONS:
        chk.error(join(path, "cell"), f"cell {options[0]} m gives {len(ids):,} free "
                  f"regions; at most {MAX_REGIONS:,} (take larger cells)")
        return broken
    blocked = frozenset(str(q) for q in range(1, grid.rows * grid.cols + 1)
                        if str(q) not in regions)
    space = Workspace(path, regions, None, blocked)
    labels = {q: set(ls) for q, ls in check_labels(chk, ws, path, space).items()}
    places = _places(chk, ws, path, grid, regions)
    names = frozenset().union(*places.values(), *labels.values())
    for q, found in places.items():
        if q is not None:
            labels.setdefault(q, set()).update(found)
    moves, (move_cost, stay, stay_cost) = options[2], costs
    cell_labels = cast(dict[int, set[str]], labels)  # the regions are grid ids

    def build(start: Region) -> WTS:
        return maps.map_wts(grid, start, moves=moves, move_cost=move_cost, stay=stay,
                            stay_cost=stay_cost, labels=cell_labels)

    out = MapWorkspace(path, regions, build, blocked, names, grid.rows * grid.cols,
                       grid=grid)
    out.labelled = by_label(labels)
    return out
