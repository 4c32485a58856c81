"""Spec files (docs/spec-format.md): YAML -> validated :class:`Problem`.

Validation runs before anything is built and collects every problem it finds;
each becomes one :class:`SpecError` (file, key path, reason), raised together as
:class:`SpecErrors`. Key paths read like ``robots.b.start``,
``workspace.grid.obstacles[2]`` or ``groups[1].meet_at`` (list indexes 0-based);
where the YAML node is known the reason ends with ``(line N)``. Either a whole,
valid problem comes back or an exception: nothing is half-loaded.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..errors import LtlSyntaxError, SpecError, SpecErrors
from ..ltl.syntax import Formula, atoms, true
from .builders import graph_wts, grid_wts
from .wts import WTS, Expect, Group, Problem, Region

NAME = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")
PLACE = re.compile(r"[A-Za-z0-9_]+\Z")

TOP_KEYS = ("name", "workspace", "robots", "groups", "task", "alpha", "expect")
WORKSPACE_KEYS = ("grid", "regions", "edges", "directed", "coords", "move_cost",
                  "stay", "stay_cost", "labels")
GRID_KEYS = ("rows", "cols", "moves", "obstacles")
ROBOT_KEYS = ("start", "workspace")
GROUP_KEYS = ("robots", "meet_at")
EXPECT_KEYS = ("satisfiable", "cost")


def join(path: str, key) -> str:
    """The key path of ``key`` (a mapping key) under ``path``."""
    return f"{path}.{key}" if path else str(key)


def index(path: str, k: int) -> str:
    """The key path of list item ``k`` under ``path``."""
    return f"{path}[{k}]"


# ---------------------------------------------------------------- YAML reading


def _marks(node, path: str, out: dict[str, int], dups: list[tuple[str, str, int]]):
    """Record the 1-based line of every key path and every duplicate mapping key."""
    out.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for knode, vnode in node.value:
            key = knode.value if isinstance(knode, yaml.ScalarNode) else "?"
            sub = join(path, key)
            if key in seen:
                dups.append((path, key, knode.start_mark.line + 1))
            seen.add(key)
            out[sub] = knode.start_mark.line + 1
            _marks(vnode, sub, out, dups)
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            _marks(item, index(path, k), out, dups)


@dataclass
class _Source:
    """What the YAML reader knows beyond the data: lines and duplicate keys."""

    lines: dict[str, int] = field(default_factory=dict)
    duplicates: list[tuple[str, str, int]] = field(default_factory=list)
    task_line: int | None = None


def _read_yaml(text: str, file: str | None):
    """``(data, source info)``; a YAML syntax error becomes a ``SpecErrors``."""
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = err.problem or err.context or "malformed YAML"
        raise SpecErrors([SpecError(file, "", f"YAML syntax error{where}: {what}")]) \
            from None
    except yaml.YAMLError as err:
        raise SpecErrors([SpecError(file, "", f"YAML error: {err}")]) from None
    info = _Source()
    if node is not None:
        _marks(node, "", info.lines, info.duplicates)
        if isinstance(node, yaml.MappingNode):
            for knode, vnode in node.value:
                if knode.value == "task" and isinstance(vnode, yaml.ScalarNode):
                    block = vnode.style in ("|", ">")
                    info.task_line = vnode.start_mark.line + (2 if block else 1)
    return data, info


# ---------------------------------------------------------------- checking


class _Checker:
    """Collects spec errors with their key paths (and YAML lines when known)."""

    def __init__(self, file: str | None, info: _Source | None):
        self.file = file
        self.info = info or _Source()
        self.errors: list[SpecError] = []

    def error(self, path: str, reason: str, line: int | None = None) -> None:
        line = line or self.info.lines.get(path)
        err = SpecError(self.file, path, f"{reason} (line {line})" if line else reason)
        err.line = line
        self.errors.append(err)

    def keys(self, data: Mapping, path: str, allowed, required=()) -> None:
        for key in data:
            if key not in allowed:
                self.error(join(path, key), f"unknown key {key!r}; allowed keys: "
                           + ", ".join(allowed))
        for key in required:
            if key not in data:
                self.error(path, f"missing key {key!r}")

    def mapping(self, value, path: str, what: str) -> bool:
        if isinstance(value, Mapping):
            return True
        self.error(path, f"{what} must be a mapping, got {_show(value)}")
        return False

    def seq(self, value, path: str, what: str) -> bool:
        if isinstance(value, list):
            return True
        self.error(path, f"{what} must be a list, got {_show(value)}")
        return False

    def number(self, value, path: str, what: str) -> bool:
        """A finite number >= 0 (costs, alpha)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error(path, f"{what} must be a number, got {_show(value)}")
            return False
        if not math.isfinite(value) or value < 0:
            self.error(path, f"{what} must be finite and >= 0, got {value!r}")
            return False
        return True

    def integer(self, value, path: str, what: str, low: int = 1) -> bool:
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(path, f"{what} must be an integer, got {_show(value)}")
            return False
        if value < low:
            self.error(path, f"{what} must be >= {low}, got {value}")
            return False
        return True

    def boolean(self, value, path: str, what: str) -> bool:
        if isinstance(value, bool):
            return True
        self.error(path, f"{what} must be true or false, got {_show(value)}")
        return False


def _show(value) -> str:
    kinds = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a mapping", type(None): "nothing (null)"}
    kind = kinds.get(type(value), type(value).__name__)
    if value is None or isinstance(value, (list, dict)):
        return kind
    hint = " (quote it: YAML reads yes/no/on/off as booleans)" \
        if isinstance(value, bool) else ""
    return f"{kind} {value!r}{hint}"


def _region_id(value) -> bool:
    """Region ids: integers or names ``[a-z_][A-Za-z0-9_]*`` (docs/spec-format.md)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return True
    return isinstance(value, str) and bool(NAME.match(value))


# ---------------------------------------------------------------- workspaces


@dataclass
class _Workspace:
    """A checked workspace: how to build its wTS once the start is known."""

    path: str
    regions: dict[str, Region]              # place text -> region (YAML type kept)
    build: Callable[[Region], WTS] | None   # None when the workspace has errors
    obstacles: frozenset[str] = frozenset()
    labels: frozenset[str] = frozenset()
    cells: int = 0                          # rows * cols of a grid, else 0

    def region(self, value) -> Region | None:
        return self.regions.get(str(value)) if _region_id(value) else None

    def has_place(self, place: str) -> bool:
        return place in self.regions or place in self.labels


def _check_costs(chk: _Checker, ws: Mapping, path: str, grid: bool):
    """``(move_cost, stay, stay_cost)`` checked; ``euclidean`` only on grids."""
    move_cost = ws.get("move_cost", 1)
    if move_cost == "euclidean":
        if not grid:
            chk.error(join(path, "move_cost"),
                      '"euclidean" costs need a grid workspace')
    else:
        chk.number(move_cost, join(path, "move_cost"), "move_cost")
    stay = ws.get("stay", True)
    chk.boolean(stay, join(path, "stay"), "stay")
    stay_cost = ws.get("stay_cost")
    if stay_cost is not None:
        chk.number(stay_cost, join(path, "stay_cost"), "stay_cost")
    return move_cost, stay, stay_cost


def _check_labels(chk: _Checker, ws: Mapping, path: str, regions: dict[str, Region],
                  obstacles: frozenset[str]):
    """``{region: frozenset(labels)}`` of a workspace's ``labels:``."""
    out: dict[Region, frozenset[str]] = {}
    raw = ws.get("labels", {})
    lpath = join(path, "labels")
    if raw is None or not chk.mapping(raw, lpath, "labels"):
        return out
    for key, names in raw.items():
        kpath = join(lpath, key)
        q = regions.get(str(key)) if _region_id(key) else None
        if q is None:
            why = " (an obstacle)" if str(key) in obstacles else ""
            chk.error(kpath, f"labels name an unknown region {key!r}{why}")
            continue
        names = [names] if isinstance(names, str) else names
        if not chk.seq(names, kpath, "the labels of a region"):
            continue
        good = []
        for k, name in enumerate(names):
            npath = index(kpath, k)
            if not isinstance(name, str) or not PLACE.match(name):
                chk.error(npath, f"a label is a name of letters, digits and _, "
                          f"got {_show(name)}")
            elif name in regions:
                chk.error(npath, f"label {name!r} shadows the region id {name!r}")
            elif name in good:
                chk.error(npath, f"duplicate label {name!r}")
            else:
                good.append(name)
        out[q] = frozenset(good)
    return out


def _check_grid(chk: _Checker, ws: Mapping, path: str) -> _Workspace:
    gpath = join(path, "grid")
    grid = ws["grid"]
    broken = _Workspace(path, {}, None)
    if not chk.mapping(grid, gpath, "grid"):
        return broken
    chk.keys(grid, gpath, GRID_KEYS, required=("rows", "cols"))
    if "regions" in ws or "edges" in ws or "directed" in ws:
        chk.error(path, "give either grid or regions/edges, not both")
    rows, cols = grid.get("rows"), grid.get("cols")
    ok = ("rows" in grid and chk.integer(rows, join(gpath, "rows"), "rows")) \
        & ("cols" in grid and chk.integer(cols, join(gpath, "cols"), "cols"))
    moves = grid.get("moves", 4)
    if isinstance(moves, bool) or moves not in (4, 8):
        chk.error(join(gpath, "moves"), f"moves must be 4 or 8, got {_show(moves)}")
        ok = False
    if "coords" in ws:
        chk.error(join(path, "coords"), "coords are for graph workspaces; "
                  "grid cells have their own")
    obstacles: list[int] = []
    raw = grid.get("obstacles", [])
    opath = join(gpath, "obstacles")
    if chk.seq(raw, opath, "obstacles"):
        for k, o in enumerate(raw):
            ipath = index(opath, k)
            if isinstance(o, bool) or not isinstance(o, int):
                chk.error(ipath, "an obstacle is a region id (integer), "
                          f"got {_show(o)}")
            elif ok and not 1 <= o <= rows * cols:
                chk.error(ipath, f"obstacle {o} is outside the {rows}x{cols} grid "
                          f"(regions 1..{rows * cols})")
            elif o in obstacles:
                chk.error(ipath, f"duplicate obstacle {o}")
            else:
                obstacles.append(o)
    move_cost, stay, stay_cost = _check_costs(chk, ws, path, grid=True)
    if not ok:
        return broken
    blocked = frozenset(str(o) for o in obstacles)
    regions = {str(q): q for q in range(1, rows * cols + 1) if str(q) not in blocked}
    labels = _check_labels(chk, ws, path, regions, blocked)

    def build(start: Region) -> WTS:
        return grid_wts(rows, cols, start, moves=moves, obstacles=obstacles,
                        move_cost=move_cost, stay=stay, stay_cost=stay_cost,
                        labels=labels)

    return _Workspace(path, regions, build, blocked,
                      frozenset().union(*labels.values()), rows * cols)


def _check_graph(chk: _Checker, ws: Mapping, path: str) -> _Workspace:
    rpath, epath = join(path, "regions"), join(path, "edges")
    broken = _Workspace(path, {}, None)
    if "regions" not in ws:
        chk.error(path, "a workspace needs grid: or regions: (and edges:)")
        return broken
    raw = ws["regions"]
    regions: dict[str, Region] = {}
    if not chk.seq(raw, rpath, "regions"):
        return broken
    if not raw:
        chk.error(rpath, "a graph workspace needs at least one region")
    for k, q in enumerate(raw):
        ipath = index(rpath, k)
        if not _region_id(q):
            chk.error(ipath, "a region id is an integer or a name [a-z_][A-Za-z0-9_]*,"
                      f" got {_show(q)}")
        elif str(q) in regions:
            chk.error(ipath, f"duplicate region {q!r}")
        else:
            regions[str(q)] = q
    directed = ws.get("directed", False)
    chk.boolean(directed, join(path, "directed"), "directed")
    move_cost, stay, stay_cost = _check_costs(chk, ws, path, grid=False)
    edges = []
    seen: dict[tuple, int] = {}
    raw_edges = ws.get("edges", [])
    if chk.seq(raw_edges, epath, "edges"):
        for k, e in enumerate(raw_edges):
            ipath = index(epath, k)
            if not isinstance(e, list) or len(e) not in (2, 3):
                chk.error(ipath, f"an edge is [a, b] or [a, b, cost], got {_show(e)}")
                continue
            ends = []
            for j, q in enumerate(e[:2]):
                r = regions.get(str(q)) if _region_id(q) else None
                if r is None:
                    chk.error(index(ipath, j), f"edge names an unknown region {q!r}")
                ends.append(r)
            if len(e) == 3 and not chk.number(e[2], index(ipath, 2), "an edge cost"):
                continue
            if None in ends:
                continue
            a, b = ends
            key = (a, b) if directed is True else tuple(sorted((a, b), key=str))
            if key in seen:
                chk.error(ipath, f"duplicate edge {a!r} - {b!r} (same as edges"
                          f"[{seen[key]}])")
                continue
            seen[key] = k
            edges.append((a, b, e[2]) if len(e) == 3 else (a, b))
    coords = None
    if "coords" in ws:
        cpath = join(path, "coords")
        raw_c = ws["coords"]
        if chk.mapping(raw_c, cpath, "coords"):
            coords = {}
            for key, xy in raw_c.items():
                q = regions.get(str(key)) if _region_id(key) else None
                kpath = join(cpath, key)
                if q is None:
                    chk.error(kpath, f"coords name an unknown region {key!r}")
                elif (not isinstance(xy, list) or len(xy) != 2 or any(
                        isinstance(v, bool) or not isinstance(v, (int, float))
                        for v in xy)):
                    chk.error(kpath, f"coords are [x, y] numbers, got {_show(xy)}")
                else:
                    coords[q] = tuple(xy)
    labels = _check_labels(chk, ws, path, regions, frozenset())
    order = tuple(regions.values())

    def build(start: Region) -> WTS:
        return graph_wts(order, edges, start, directed=directed, move_cost=move_cost,
                         stay=stay, stay_cost=stay_cost, labels=labels, coords=coords)

    return _Workspace(path, regions, build, frozenset(),
                      frozenset().union(*labels.values()))


def _check_workspace(chk: _Checker, ws, path: str) -> _Workspace:
    broken = _Workspace(path, {}, None)
    if not chk.mapping(ws, path, "a workspace"):
        return broken
    if "map" in ws:  # an occupancy grid map (docs/maps.md)
        from .mapspec import check_map_workspace
        return check_map_workspace(chk, ws, path)
    before = len(chk.errors)
    chk.keys(ws, path, WORKSPACE_KEYS)
    out = _check_grid(chk, ws, path) if "grid" in ws else _check_graph(chk, ws, path)
    if len(chk.errors) > before:
        out.build = None
    return out


# ---------------------------------------------------------------- the whole spec


def _check_robots(chk: _Checker, data: Mapping, shared: _Workspace | None):
    """``{robot: (workspace, start)}`` (start ``None`` when invalid); ``None``
    when ``robots`` is not a mapping, so later checks do not cascade."""
    raw = data.get("robots")
    out: dict[str, tuple[_Workspace, Region | None]] = {}
    if not chk.mapping(raw, "robots", "robots"):
        return None
    if not raw:
        chk.error("robots", "a spec needs at least one robot")
    for parent, key, line in chk.info.duplicates:
        if parent == "robots":
            chk.error(join("robots", key), f"duplicate robot name {key!r}", line)
    for name, body in raw.items():
        path = join("robots", name)
        if not isinstance(name, str) or not NAME.match(name):
            chk.error(path, "a robot name matches [a-z_][A-Za-z0-9_]*, "
                      f"got {_show(name)}")
            continue
        out[name] = (_Workspace(path, {}, None), None)
        if not chk.mapping(body, path, "a robot"):
            continue
        chk.keys(body, path, ROBOT_KEYS, required=("start",))
        if "workspace" in body:
            ws = _check_workspace(chk, body["workspace"], join(path, "workspace"))
        elif shared is not None:
            ws = shared
        else:
            chk.error(path, "no workspace: give a top-level workspace "
                      "or one for this robot")
            continue
        start = body.get("start")
        q = None
        if "start" in body and ws.regions:
            spath = join(path, "start")
            q = ws.region(start)
            if q is None:
                why = getattr(ws, "why_not_region", None)  # map workspaces
                if why is not None:
                    chk.error(spath, f"start {why(start)}")
                elif str(start) in ws.obstacles:
                    chk.error(spath, f"start {start!r} is an obstacle")
                elif ws.cells:
                    chk.error(spath, f"start {start!r} is outside the grid "
                              f"(regions 1..{ws.cells})")
                else:
                    chk.error(spath, f"start {start!r} is not a region of "
                              f"{ws.path}")
        out[name] = (ws, q)
    return out


def _check_groups(chk: _Checker, data: Mapping, robots: dict) -> list[Group]:
    """Groups with known robots and meeting regions in every member's workspace."""
    if "groups" not in data:
        return []
    raw = data["groups"]
    if not chk.seq(raw, "groups", "groups"):
        return []
    if not raw:
        chk.error("groups", "groups is empty; leave the key out for no communication "
                  "requirement (paper, Section III: groups whose overlap graph "
                  "is connected)")
        return []
    groups: list[Group] = []
    for k, g in enumerate(raw):
        path = index("groups", k)
        if not chk.mapping(g, path, "a group"):
            continue
        chk.keys(g, path, GROUP_KEYS, required=GROUP_KEYS)
        members: list[str] = []
        rpath = join(path, "robots")
        if "robots" in g and chk.seq(g["robots"], rpath, "the robots of a group"):
            if not g["robots"]:
                chk.error(rpath, "a group needs at least one robot")
            for j, r in enumerate(g["robots"]):
                if r in members:
                    chk.error(index(rpath, j), f"robot {r!r} is twice in this group")
                elif not isinstance(r, str) or r not in robots:
                    chk.error(index(rpath, j), f"unknown robot {r!r}; robots: "
                              + ", ".join(map(str, robots)))
                else:
                    members.append(r)
        places: list[Region] = []
        mpath = join(path, "meet_at")
        if "meet_at" in g and chk.seq(g["meet_at"], mpath, "meet_at"):
            if not g["meet_at"]:
                chk.error(mpath, "a group needs at least one meeting region")
            for j, q in enumerate(g["meet_at"]):
                qpath = index(mpath, j)
                if any(str(q) == str(p) for p in places):
                    chk.error(qpath, f"duplicate meeting region {q!r}")
                    continue
                missing = [r for r in members if robots[r][0].regions
                           and robots[r][0].region(q) is None]
                if missing:
                    chk.error(qpath, f"meeting region {q!r} is not a region of the "
                              f"workspace of {', '.join(missing)}")
                    continue
                if members and robots[members[0]][0].regions:
                    places.append(robots[members[0]][0].region(q))
        groups.append(Group(tuple(members), tuple(places)))
    _check_group_graph(chk, raw, groups, robots)
    return groups


def _check_group_graph(chk: _Checker, raw: list, groups: list[Group], robots: dict):
    """Groups linked when they share a robot must form one connected graph that
    covers every robot (paper, Section III: the team is divided into groups)."""
    if len(groups) != len(raw) or any(not g.robots for g in groups):
        return
    reach, frontier = {0}, [0]
    while frontier:
        m = frontier.pop()
        for n, g in enumerate(groups):
            if n not in reach and set(g.robots) & set(groups[m].robots):
                reach.add(n)
                frontier.append(n)
    if len(reach) < len(groups):
        apart = ", ".join(f"groups[{n}]" for n in range(len(groups)) if n not in reach)
        chk.error("groups", f"the group graph is disconnected: no chain of groups "
                  f"sharing robots links groups[0] to {apart}")
    covered = {r for g in groups for r in g.robots}
    lonely = [r for r in robots if r not in covered]
    if lonely:
        chk.error("groups", f"robot(s) {', '.join(lonely)} in no group: with groups "
                  "given, every robot communicates")


def _check_task(chk: _Checker, data: Mapping, robots: dict | None) -> Formula | None:
    """The parsed task; syntax errors and unknown robots / places are reported."""
    from ..ltl.parser import parse

    if "task" not in data:
        return true
    text = data["task"]
    if not isinstance(text, str):
        if isinstance(text, bool):
            text = "true" if text else "false"
        else:
            chk.error("task", f"task must be an LTL formula (text), got {_show(text)}")
            return None
    try:
        f = parse(text)
    except LtlSyntaxError as err:
        at = chk.info.task_line
        where = f" (line {at + err.line - 1} of the file)" if at else ""
        expected = f": expected {err.expected}" if err.expected else ""
        lines = text.splitlines() or [""]
        shown = lines[err.line - 1] if 0 < err.line <= len(lines) else ""
        chk.errors.append(SpecError(
            chk.file, "task",
            f"syntax error at line {err.line}, column {err.column} of the formula"
            f"{where}{expected}\n    {shown}\n    {' ' * (err.column - 1)}^"))
        return None
    if robots is None:  # robots: is broken; its own error says so
        return None
    ok = True
    for name in atoms(f):
        robot, sep, place = name.partition("@")
        at, line = _locate(text, name, chk.info.task_line)
        if not sep or not robot or not place:
            chk.error("task", f"{at}proposition {name!r} is not robot@place", line)
            ok = False
        elif robot not in robots:
            chk.error("task", f"{at}unknown robot {robot!r} in {name!r}; robots: "
                      + ", ".join(map(str, robots)), line)
            ok = False
        elif robots[robot][0].regions and not robots[robot][0].has_place(place):
            ws = robots[robot][0]
            why = " (an obstacle)" if place in ws.obstacles else ""
            chk.error("task", f"{at}no region or label {place!r}{why} in the "
                      f"workspace of {robot!r} ({name!r})", line)
            ok = False
    return f if ok else None


def _locate(text: str, name: str, first: int | None) -> tuple[str, int | None]:
    """``("line L, column C of the formula: ", file line)`` of the first occurrence
    of proposition ``name`` in ``text``; ``first`` is the file line of line 1."""
    m = re.search(r"(?<![A-Za-z0-9_@])" + re.escape(name) + r"(?![A-Za-z0-9_@])",
                  text)
    if not m:
        return "", None
    line = text.count("\n", 0, m.start()) + 1
    column = m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
    return (f"line {line}, column {column} of the formula: ",
            None if first is None else first + line - 1)


def _check_expect(chk: _Checker, data: Mapping) -> Expect | None:
    if "expect" not in data:
        return None
    raw = data["expect"]
    if not chk.mapping(raw, "expect", "expect"):
        return None
    chk.keys(raw, "expect", EXPECT_KEYS)
    sat, cost = raw.get("satisfiable"), raw.get("cost")
    if sat is not None:
        chk.boolean(sat, "expect.satisfiable", "expect.satisfiable")
    if cost is not None:
        chk.number(cost, "expect.cost", "expect.cost")
        if sat is False:
            chk.error("expect.cost", "an unsatisfiable spec has no cost")
    return Expect(sat, cost)


def problem_from_dict(data, source: str | None = None, _info: _Source | None = None
                      ) -> Problem:
    """A validated :class:`Problem` from spec data (as ``yaml.safe_load`` gives it).

    ``source`` names the file in error messages and gives the default name.
    Raises :class:`SpecErrors` listing every problem found.
    """
    chk = _Checker(source, _info)
    if not isinstance(data, Mapping):
        chk.error("", f"a spec is a mapping of keys ({', '.join(TOP_KEYS)}), "
                  f"got {_show(data)}")
        raise SpecErrors(chk.errors)
    for parent, key, line in chk.info.duplicates:
        if parent != "robots":
            chk.error(join(parent, key), f"duplicate key {key!r}", line)
    chk.keys(data, "", TOP_KEYS, required=("robots",))
    name = data.get("name", Path(source).stem if source else "problem")
    if not isinstance(name, str) or not name:
        chk.error("name", f"name must be text, got {_show(name)}")
    shared = _check_workspace(chk, data["workspace"], "workspace") \
        if "workspace" in data else None
    robots = _check_robots(chk, data, shared) if "robots" in data else None
    groups = _check_groups(chk, data, robots) if robots is not None else []
    task = _check_task(chk, data, robots)
    alpha = data.get("alpha", 1)
    chk.number(alpha, "alpha", "alpha")
    expect = _check_expect(chk, data)
    if chk.errors:
        raise SpecErrors(chk.errors)
    wts = {}
    for r, (ws, start) in robots.items():
        try:
            wts[r] = ws.build(start)
        except ValueError as err:  # a case the checks above missed: still no half-load
            raise SpecErrors([SpecError(source, join("robots", r), str(err))]) from None
    return Problem(tuple(robots), wts, task, tuple(groups), alpha, name, expect,
                   source)


def validate_problem(problem: Problem) -> None:
    """Check a problem built in code by the rules a spec file obeys; raises
    :class:`SpecErrors` (key paths as in the equivalent spec) when it breaks one."""
    problem_from_dict(problem_to_dict(problem), problem.source)


def load_spec(path) -> Problem:
    """Read, validate and build the spec file ``path`` (docs/spec-format.md)."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecErrors([SpecError(file, "", "no such file")]) from None
    except IsADirectoryError:
        raise SpecErrors([SpecError(file, "", "is a directory, not a spec file")]) \
            from None
    except (OSError, UnicodeDecodeError) as err:
        raise SpecErrors([SpecError(file, "", f"cannot read: {err}")]) from None
    data, info = _read_yaml(text, file)
    return problem_from_dict(data, file, info)


# ---------------------------------------------------------------- writing


def wts_to_dict(w: WTS) -> dict:
    """A graph workspace (docs/spec-format.md) with exactly ``w``'s moves and labels.

    Every move, stays included, is a directed edge with its cost, so
    ``problem_from_dict`` gives back the same wTS (grids come back as graphs).
    """
    out = {"regions": list(w.regions),
           "edges": [[s, d, c] for s, d, c in w.moves],
           "directed": True, "stay": False}
    if w.labels:
        out["labels"] = {q: sorted(ls) for q, ls in w.labels.items()}
    coords = (w.layout or {}).get("coords")
    if coords:
        out["coords"] = {q: list(xy) for q, xy in coords.items()}
    return out


def _same_map(a: WTS, b: WTS) -> bool:
    return (a.regions == b.regions and a.moves == b.moves
            and dict(a.labels) == dict(b.labels))


def problem_to_dict(problem: Problem) -> dict:
    """Spec data for ``problem``; ``problem_from_dict`` of it validates and
    rebuilds the same problem. Write it with ``yaml.safe_dump(d, sort_keys=False)``:
    the order of ``robots`` is the order of joint states."""
    maps = [problem.wts[r] for r in problem.robots]
    shared = all(_same_map(maps[0], w) for w in maps[1:])
    out: dict = {"name": problem.name}
    if shared:
        out["workspace"] = wts_to_dict(maps[0])
    out["robots"] = {
        r: ({"start": w.initial} if shared
            else {"start": w.initial, "workspace": wts_to_dict(w)})
        for r, w in zip(problem.robots, maps, strict=True)}
    if problem.groups:
        out["groups"] = [{"robots": list(g.robots), "meet_at": list(g.meet_at)}
                         for g in problem.groups]
    out["task"] = str(problem.task)
    out["alpha"] = problem.alpha
    if problem.expect is not None:
        exp = {k: v for k, v in (("satisfiable", problem.expect.satisfiable),
                                 ("cost", problem.expect.cost)) if v is not None}
        if exp:
            out["expect"] = exp
    return out
