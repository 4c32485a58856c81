"""The kinds of workspace a spec may give, each checked by its own module."""

from __future__ import annotations

from .check import WORKSPACE_KEYS, Checker, Workspace
from .graph import check_graph
from .grid import check_grid


def check_workspace(chk: Checker, ws, path: str) -> Workspace:
    broken = Workspace(path, {}, None)
    if not chk.mapping(ws, path, "a workspace"):
        return broken
    if "map" in ws:  # an occupancy grid map (docs/maps.md)
        from .map import check_map_workspace
        return check_map_workspace(chk, ws, path)
    before = len(chk.errors) + chk.more
    chk.keys(ws, path, WORKSPACE_KEYS)
    out = check_grid(chk, ws, path) if "grid" in ws else check_graph(chk, ws, path)
    if len(chk.errors) + chk.more > before:
        out.build = None
    return out
