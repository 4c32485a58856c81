"""Graph workspaces: ``workspace: {regions, edges, directed, coords}``."""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..builders import graph_wts
from ..wts import WTS, Region
from .check import (
    WORKSPACE_KEYS,
    Checker,
    Workspace,
    by_label,
    check_costs,
    check_labels,
    region_id,
)
from .text import id_hint, index, join, short, show


def check_graph(chk: Checker, ws: Mapping, path: str) -> Workspace:
    """Regions named by ids and the edges between them (undirected unless
    ``directed``), with their costs and coordinates."""
    chk.keys(ws, path, WORKSPACE_KEYS)
    rpath = join(path, "regions")
    broken = Workspace(path, {}, None)
    if "regions" not in ws:
        chk.error(path, "a workspace needs grid: or regions: (and edges:)")
        return broken
    raw = ws["regions"]
    regions: dict[str, Region] = {}
    if not chk.seq(raw, rpath, "regions"):
        return broken
    if not raw:
        chk.error(rpath, "a graph workspace needs at least one region")
    if len(raw) > chk.caps.regions:
        chk.error(rpath, f"{len(raw):,} regions, more than the cap of "
                  f"{chk.caps.regions:,} regions per workspace")
        return broken
    for k, q in enumerate(raw):
        chk.tick()
        ipath = index(rpath, k)
        if not region_id(q):
            chk.error(ipath, "a region id is an integer or a name [a-z_][A-Za-z0-9_]*,"
                      f" got {show(q)}{id_hint(q)}")
        elif str(q) in regions:
            chk.error(ipath, f"duplicate region {q!r}")
        else:
            regions[str(q)] = q
    space = Workspace(path, regions, None)
    directed = ws.get("directed", False)
    chk.boolean(directed, join(path, "directed"), "directed")
    move_cost, stay, stay_cost = check_costs(chk, ws, path, grid=False)
    edges = _check_edges(chk, ws, path, space, directed is True)
    coords = _check_coords(chk, ws, path, space)
    labels = check_labels(chk, ws, path, space)
    space.labels = frozenset().union(*labels.values())
    space.labelled = by_label(labels)
    order = tuple(regions.values())
    limits = chk.limits

    def make(start: Region) -> WTS:
        return graph_wts(order, edges, start, directed=directed, move_cost=move_cost,
                         stay=stay, stay_cost=stay_cost, labels=labels, coords=coords,
                         limits=limits)

    space.build = make
    return space


def _check_edges(chk: Checker, ws: Mapping, path: str, space: Workspace,
                 directed: bool) -> list[tuple]:
    epath = join(path, "edges")
    edges: list[tuple] = []
    seen: dict[tuple, int] = {}
    raw_edges = ws.get("edges", [])
    if not chk.seq(raw_edges, epath, "edges"):
        return edges
    for k, e in enumerate(raw_edges):
        chk.tick()
        ipath = index(epath, k)
        if not isinstance(e, list) or len(e) not in (2, 3):
            chk.error(ipath, f"an edge is [a, b] or [a, b, cost], got {show(e)}")
            continue
        ends = []
        for j, q in enumerate(e[:2]):
            r = space.region(q)
            if r is None:
                chk.error(index(ipath, j), f"edge names an unknown region "
                          f"{short(q)}{id_hint(q)}")
            ends.append(r)
        if len(e) == 3 and not chk.number(e[2], index(ipath, 2), "an edge cost"):
            continue
        if None in ends:
            continue
        a, b = ends
        key = (a, b) if directed else tuple(sorted((a, b), key=str))
        if key in seen:
            chk.error(ipath, f"duplicate edge {a!r} - {b!r} (same as edges"
                      f"[{seen[key]}])")
            continue
        seen[key] = k
        edges.append((a, b, e[2]) if len(e) == 3 else (a, b))
    return edges


def _check_coords(chk: Checker, ws: Mapping, path: str, space: Workspace):
    if "coords" not in ws:
        return None
    cpath = join(path, "coords")
    raw = ws["coords"]
    if not chk.mapping(raw, cpath, "coords"):
        return None
    coords = {}
    for key, xy in raw.items():
        chk.tick()
        q = space.region(key)
        kpath = join(cpath, key)
        if q is None:
            chk.error(kpath, f"coords name an unknown region {short(key)}"
                      f"{id_hint(key)}")
        elif (not isinstance(xy, list) or len(xy) != 2 or any(
                isinstance(v, bool) or not isinstance(v, (int, float))
                or isinstance(v, float) and not math.isfinite(v) for v in xy)):
            chk.error(kpath, f"coords are [x, y] finite numbers, got {show(xy)}")
        else:
            coords[q] = tuple(xy)
    return coords
