"""The ``robots`` of a spec: names, workspaces, starts."""

from __future__ import annotations

from collections.abc import Mapping

from ..wts import Region
from .check import NAME, Checker, Workspace
from .kinds import check_workspace
from .text import join, show

ROBOT_KEYS = ("start", "workspace")


def check_robots(chk: Checker, data: Mapping, shared: Workspace | None):
    """``{robot: (workspace, start)}`` (start ``None`` when invalid); ``None``
    when ``robots`` is not a mapping (or too large), so later checks do not
    cascade."""
    raw = data["robots"]
    out: dict[str, tuple[Workspace, Region | None]] = {}
    if not chk.mapping(raw, "robots", "robots"):
        return None
    if not raw:
        chk.error("robots", "a spec needs at least one robot")
    if len(raw) > chk.caps.robots:
        chk.error("robots", f"{len(raw):,} robots, more than the cap of "
                  f"{chk.caps.robots:,} robots")
        return None
    for parent, key, line in chk.info.duplicates:
        if parent == "robots":
            chk.error(join("robots", key), f"duplicate robot name {key!r}", line)
    spaces: dict[int, Workspace] = {}  # one check per workspace (YAML aliases)
    if shared is not None:
        spaces[id(data["workspace"])] = shared
    for name, body in raw.items():
        path = join("robots", name)
        if not isinstance(name, str) or not NAME.match(name):
            chk.error(path, "a robot name matches [a-z_][A-Za-z0-9_]*, "
                      f"got {show(name)}")
            continue
        out[name] = (Workspace(path, {}, None), None)
        if not chk.mapping(body, path, "a robot"):
            continue
        chk.keys(body, path, ROBOT_KEYS, required=("start",))
        if "workspace" in body:
            raw_ws = body["workspace"]
            ws = spaces.get(id(raw_ws))
            if ws is None:
                ws = spaces[id(raw_ws)] = check_workspace(chk, raw_ws,
                                                           join(path, "workspace"))
        elif shared is not None:
            ws = shared
        else:
            chk.error(path, "no workspace: give a top-level workspace "
                      "or one for this robot")
            continue
        out[name] = (ws, _check_start(chk, body, path, ws))
    _check_total_regions(chk, shared, out)
    return out


def _check_start(chk: Checker, body: Mapping, path: str, ws: Workspace):
    if "start" not in body or not ws.size:
        return None
    start = body["start"]
    spath = join(path, "start")
    q = ws.region(start)
    if q is None:
        chk.error(spath, f"start {ws.why_not_region(start)}")
    return q


def _check_total_regions(chk: Checker, shared: Workspace | None, robots: dict):
    """The regions of all workspaces together are capped too."""
    total, seen = 0, set()
    for ws in [shared, *(ws for ws, _ in robots.values())]:
        if ws is None or id(ws) in seen:
            continue
        seen.add(id(ws))
        total += ws.size
        if total > chk.caps.total_regions:
            chk.error(ws.path, f"the workspaces have {total:,} regions together "
                      f"with this one, more than the cap of "
                      f"{chk.caps.total_regions:,} regions in all")
            ws.build = None
            return
