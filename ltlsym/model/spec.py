"""Spec files (docs/spec-format.md): YAML -> validated :class:`Problem`.

Validation runs before anything is built and collects every problem it finds;
each becomes one :class:`SpecError` (file, key path, reason), raised together as
:class:`SpecErrors`. Key paths read like ``robots.b.start``,
``workspace.grid.obstacles[2]`` or ``groups[1].meet_at`` (list indexes 0-based);
where the YAML node is known the reason ends with ``(line N)``. Either a whole,
valid problem comes back or an exception: nothing is half-loaded.

Hostile input is refused before it costs anything (docs/spec-format.md,
"Caps"): only regular files within the size cap are read, YAML nesting, node
count and alias expansion are capped while composing (linear time, before
anything is constructed), and so are what the spec asks for (regions, robots,
formula length and depth, costs). The time and memory limits are checked
throughout, workspace building included.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from ..errors import LtlSyntaxError, SpecError, SpecErrors, caret, clip_repr
from ..files import UnreadableFile, read_regular
from ..limits import NO_LIMITS, Limits, Ticker, out_of_memory
from ..ltl.parser import parse
from ..ltl.syntax import Formula, atoms, true
from .builders import graph_wts, grid_wts, with_initial
from .collisions import Collisions
from .wts import WTS, Expect, Group, Problem, Region

NAME = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")
PLACE = re.compile(r"[A-Za-z0-9_]+\Z")
DIGITS = re.compile(r"[0-9]+\Z")

TOP_KEYS = ("name", "workspace", "robots", "groups", "task", "alpha", "expect",
            "collisions")
WORKSPACE_KEYS = ("grid", "regions", "edges", "directed", "coords", "move_cost",
                  "stay", "stay_cost", "labels")
GRID_KEYS = ("rows", "cols", "moves", "obstacles")
ROBOT_KEYS = ("start", "workspace")
GROUP_KEYS = ("robots", "meet_at", "collisions")
GROUP_REQUIRED = ("robots", "meet_at")
COLLISION_KEYS = ("vertex", "swap", "except")
EXPECT_KEYS = ("satisfiable", "cost")
FLOAT_MAX = sys.float_info.max
MAX_ERRORS = 100
"""Errors reported one by one; beyond, one line says how many more there are."""


@dataclass(frozen=True)
class Caps:
    """What one spec may ask for (docs/spec-format.md, "Caps").

    Each is refused with its key path and the cap. The defaults never refuse
    a problem the engines can solve (64 robots on 10x10, a 400x400 grid) and
    keep a hostile file from taking more than seconds and a few hundred MB to
    refuse; pass other ``Caps`` to :func:`load_spec` for larger problems.
    """

    file_bytes: int = 8 * 2**20       # size of a spec file
    yaml_depth: int = 32              # nesting of YAML lists and mappings
    yaml_nodes: int = 2_000_000       # YAML nodes written in the file
    alias_nodes: int = 1_000_000      # nodes that YAML aliases (*name) add
    regions: int = 250_000            # per workspace (grid: rows * cols)
    total_regions: int = 1_000_000    # over all workspaces of the spec
    robots: int = 1024
    task_chars: int = 100_000         # length of the task formula
    formula_depth: int = 200          # nesting of the task's operators
    cost: float = 1e15                # costs and alpha (precision of sums)


CAPS = Caps()


def join(path: str, key) -> str:
    """The key path of ``key`` (a mapping key) under ``path``."""
    return f"{path}.{key}" if path else str(key)


def index(path: str, k: int) -> str:
    """The key path of list item ``k`` under ``path``."""
    return f"{path}[{k}]"


def _count(n: int) -> str:
    """``1,234,567``; ``about 10^42`` for numbers too long to read."""
    return f"{n:,}" if n < 10**15 else f"about 10^{int(math.log10(n))}"


# ---------------------------------------------------------------- spec files


def read_spec_text(path, caps: Caps = CAPS) -> str:
    """The text of spec file ``path``: a regular file of at most
    ``caps.file_bytes`` bytes of UTF-8 (never blocks on a FIFO or a device)."""
    file = str(path)
    try:
        data = read_regular(path, "spec", caps.file_bytes)
    except UnreadableFile as err:
        raise SpecErrors([SpecError(file, "", err.reason)]) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpecErrors([SpecError(file, "", f"cannot read: not UTF-8 text "
                                    f"({err.reason} at byte {err.start})")]) from None


# ---------------------------------------------------------------- YAML reading


class _Refused(Exception):
    """A YAML document refused before it is built."""

    def __init__(self, reason: str, line: int | None = None):
        super().__init__(reason if line is None else f"{reason} (line {line})")


class _Capped(Composer):
    """Composition with the nesting depth and the node count capped and the
    limits checked as it goes (PyYAML's composer recurses once per level)."""

    def _cap(self, caps: Caps, limits: Limits) -> None:
        self._caps, self._depth, self._nodes = caps, 0, 0
        self._tick = Ticker(limits, 2048)

    def compose_node(self, parent, index):
        self._depth += 1
        self._nodes += 1
        self._tick()
        if self._depth > self._caps.yaml_depth:
            raise _Refused(f"YAML nested deeper than the cap of "
                           f"{self._caps.yaml_depth} levels", self._line())
        if self._nodes > self._caps.yaml_nodes:
            raise _Refused(f"more YAML nodes than the cap of "
                           f"{self._caps.yaml_nodes:,}", self._line())
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def _line(self) -> int:
        return self.peek_event().start_mark.line + 1


class _PyLoader(_Capped, yaml.SafeLoader):
    pass


try:  # libyaml scans and parses; the composer above stays in Python
    from yaml._yaml import CParser

    class _CLoader(_Capped, CParser, SafeConstructor, Resolver):
        def __init__(self, text):
            CParser.__init__(self, text)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)

    _Loader: type = _CLoader
except ImportError:  # pragma: no cover - PyYAML without libyaml
    _Loader = _PyLoader


def _children(node):
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return ()


def _expanded_size(root, tick: Ticker) -> tuple[int, int]:
    """``(nodes written, nodes once every alias is expanded)`` of a composed
    document, in time linear in the nodes written; refuses a recursive alias."""
    size: dict[int, int] = {}
    open_: set[int] = set()  # the nodes on the current path from the root
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        tick()
        if done:
            open_.discard(id(node))
            size[id(node)] = 1 + sum(size[id(c)] for c in _children(node))
            continue
        if id(node) in size:
            continue
        open_.add(id(node))
        stack.append((node, True))
        for child in _children(node):
            if id(child) in open_:
                raise _Refused("a YAML alias used inside its own anchor",
                               child.start_mark.line + 1)
            if id(child) not in size:
                stack.append((child, False))
    return len(size), size[id(root)]


def _marks(root, out: dict[str, int], dups: list[tuple[str, str, int]]) -> None:
    """Record the 1-based line of every key path and every duplicate mapping key.

    Each node is entered once: below an alias only its first path gets lines.
    """
    seen: set[int] = set()
    stack = [(root, "")]
    while stack:
        node, path = stack.pop()
        out.setdefault(path, node.start_mark.line + 1)
        if id(node) in seen:
            continue
        seen.add(id(node))
        todo = []
        if isinstance(node, yaml.MappingNode):
            keys = set()
            for knode, vnode in node.value:
                key = knode.value if isinstance(knode, yaml.ScalarNode) else "?"
                sub = join(path, key)
                if key in keys:
                    dups.append((path, key, knode.start_mark.line + 1))
                keys.add(key)
                out[sub] = knode.start_mark.line + 1
                todo.append((vnode, sub))
        elif isinstance(node, yaml.SequenceNode):
            todo = [(item, index(path, k)) for k, item in enumerate(node.value)]
        stack.extend(reversed(todo))


@dataclass
class _Source:
    """What the YAML reader knows beyond the data: lines and duplicate keys."""

    lines: dict[str, int] = field(default_factory=dict)
    duplicates: list[tuple[str, str, int]] = field(default_factory=list)
    task_line: int | None = None
    task_written: str | None = None  # the task's plain YAML scalar as written


def _read_yaml(text: str, file: str | None, caps: Caps = CAPS,
               limits: Limits = NO_LIMITS):
    """``(data, source info)``; a YAML syntax error, a document over the caps
    or an alias bomb becomes a ``SpecErrors``."""
    def refused(reason: str) -> SpecErrors:
        return SpecErrors([SpecError(file, "", reason)])

    loader = _Loader(text)
    loader._cap(caps, limits)
    info = _Source()
    try:
        try:
            node = loader.get_single_node()
            if node is not None:
                _check_aliases(node, caps, Ticker(limits, 4096))
                _marks(node, info.lines, info.duplicates)
                info.task_line = _task_line(node)
                info.task_written = _task_written(node)
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except _Refused as err:
        raise refused(str(err)) from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = err.problem or err.context or "malformed YAML"
        raise refused(f"YAML syntax error{where}: {what}") from None
    except yaml.YAMLError as err:
        raise refused(f"YAML error: {err}") from None
    except (ValueError, OverflowError) as err:  # e.g. an integer of 5000 digits
        raise refused(f"a YAML value cannot be read: {str(err).split(';')[0]}") \
            from None
    return data, info


def _check_aliases(node, caps: Caps, tick: Ticker) -> None:
    written, expanded = _expanded_size(node, tick)
    if expanded - written > caps.alias_nodes:
        raise _Refused(f"YAML aliases expand the {written:,} nodes written to "
                       f"{_count(expanded)}, more than the cap of "
                       f"{caps.alias_nodes:,} nodes added by aliases")


def _task_line(node) -> int | None:
    if isinstance(node, yaml.MappingNode):
        for knode, vnode in node.value:
            if knode.value == "task" and isinstance(vnode, yaml.ScalarNode):
                block = vnode.style in ("|", ">")
                return vnode.start_mark.line + (2 if block else 1)
    return None


def _task_written(node) -> str | None:
    """The ``task`` scalar as written when it is plain (unquoted): what tells
    the formula ``true`` from YAML 1.1's other booleans (``on``, ``no``)."""
    if isinstance(node, yaml.MappingNode):
        for knode, vnode in node.value:
            if knode.value == "task" and isinstance(vnode, yaml.ScalarNode) \
                    and not vnode.style:  # None, or "" from libyaml
                return vnode.value
    return None


# ---------------------------------------------------------------- checking


class _Checker:
    """Collects spec errors with their key paths (and YAML lines when known)."""

    def __init__(self, file: str | None, info: _Source | None, caps: Caps = CAPS,
                 limits: Limits = NO_LIMITS):
        self.file = file
        self.info = info or _Source()
        self.caps, self.limits = caps, limits
        self.tick = Ticker(limits, 1024)
        self.errors: list[SpecError] = []
        self.more = 0  # errors found beyond MAX_ERRORS

    @property
    def full(self) -> bool:
        return len(self.errors) >= MAX_ERRORS

    def error(self, path: str, reason: str, line: int | None = None,
              located: bool = True) -> None:
        """One error; ``located=False``: the reason says where it is itself."""
        self.tick()
        if self.full:
            self.more += 1
            return
        line = (line or self.info.lines.get(path)) if located else None
        err = SpecError(self.file, path, f"{reason} (line {line})" if line else reason)
        err.line = line
        self.errors.append(err)

    def raise_errors(self) -> None:
        if self.more:
            self.errors.append(SpecError(self.file, "", f"... and {self.more:,} more "
                                         "problems"))
        if self.errors:
            raise SpecErrors(self.errors)

    def keys(self, data: Mapping, path: str, allowed, required=()) -> None:
        for key in data:
            if key not in allowed:
                self.error(join(path, key), f"unknown key {_short(key)}; allowed keys: "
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

    def number(self, value, path: str, what: str, cap: float | None = None) -> bool:
        """A finite number >= 0 (costs, alpha), at most ``cap`` (default: the
        costs' cap)."""
        cap = self.caps.cost if cap is None else cap
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error(path, f"{what} must be a number, got {_show(value)}"
                       + _number_hint(value))
            return False
        if isinstance(value, float) and not math.isfinite(value) or value < 0 \
                or (value > cap and cap >= FLOAT_MAX):
            self.error(path, f"{what} must be finite and >= 0, got "
                       f"{_magnitude(value)}")
            return False
        if value > cap:
            self.error(path, f"{what} must be at most {cap:g} (the cap: larger "
                       f"numbers lose all precision in sums), got {_magnitude(value)}")
            return False
        return True

    def integer(self, value, path: str, what: str, low: int = 1) -> bool:
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(path, f"{what} must be an integer, got {_show(value)}"
                       + _number_hint(value))
            return False
        if value < low:
            self.error(path, f"{what} must be >= {low}, got {_magnitude(value)}")
            return False
        return True

    def boolean(self, value, path: str, what: str) -> bool:
        if isinstance(value, bool):
            return True
        self.error(path, f"{what} must be true or false, got {_show(value)}")
        return False


def _short(value, width: int = 60) -> str:
    """``repr(value)``, cut to about ``width`` characters (values may be huge)."""
    if isinstance(value, int) and not isinstance(value, bool) \
            and value.bit_length() > 64:
        return _magnitude(value)
    if isinstance(value, (list, dict)):
        return "a list" if isinstance(value, list) else "a mapping"
    text = repr(value)
    return text if len(text) <= width else text[:width - 4] + "...'"


def _magnitude(value) -> str:
    """A number as text; an integer too long to print as its number of digits."""
    if isinstance(value, int) and abs(value) >= 10**20:
        try:
            digits = len(str(abs(value)))
        except ValueError:  # beyond Python's digit limit for str(int)
            digits = int(math.log10(abs(value))) + 1
        return f"an integer of {digits:,} digits"
    if isinstance(value, float) and abs(value) >= 1e6:
        return f"{value:g}"
    return repr(value)


def _show(value) -> str:
    kinds = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a mapping", type(None): "nothing (null)"}
    kind = kinds.get(type(value), type(value).__name__)
    if value is None or isinstance(value, (list, dict)):
        return kind
    hint = " (quote it: YAML reads yes/no/on/off as booleans)" \
        if isinstance(value, bool) else ""
    return f"{kind} {_short(value)}{hint}"


_EXPONENT = re.compile(r"([-+]?)([0-9]+)(?:\.([0-9]*))?[eE]([-+]?)([0-9]+)\Z")
_DECIMAL = re.compile(r"[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)\Z")


def _number_hint(value) -> str:
    """Why YAML gave text where a number was meant, and how to write it."""
    if not isinstance(value, str):
        return ""
    text = value.strip()
    m = _EXPONENT.match(text)
    if m:
        sign, whole, frac, esign, exp = m.groups()
        fixed = f"{sign}{whole}.{frac or '0'}e{esign or '+'}{exp}"
        return (f" (YAML 1.1 reads {text} as text: a number with an exponent needs "
                f"a dot and a signed exponent, {fixed})")
    if _DECIMAL.match(text):
        return f" (a quoted number is text: write {text} without quotes)"
    return ""


def _id_hint(value) -> str:
    """The hint for a quoted number where a region id was meant."""
    if isinstance(value, str) and re.fullmatch(r"[-+]?[0-9]+", value.strip()):
        return (f" (a quoted number is not a region id: write {value.strip()} "
                "without quotes)")
    return ""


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
    """A checked workspace: its regions and how to build its wTS for a start.

    A grid's regions are known by arithmetic (``cells``, ``obstacles``), a
    graph's by ``names`` (id text -> region, YAML type kept). ``build(start)``
    makes the wTS; :meth:`wts` calls it once and gives robots starting
    elsewhere the same one (:func:`with_initial`).
    """

    path: str
    names: dict[str, Region]
    build: Callable[[Region], WTS] | None   # None when the workspace has errors
    obstacles: frozenset[str] = frozenset()
    labels: frozenset[str] = frozenset()
    cells: int = 0                          # rows * cols of a grid, else 0
    _wts: WTS | None = None
    labelled: dict[str, frozenset[Region]] = field(default_factory=dict)
    """The regions of each label (and map place), for ``meet_at: [door]``."""

    @property
    def size(self) -> int:
        """The number of regions (0 for a workspace with errors)."""
        if self.names:
            return len(self.names)
        return max(self.cells - len(self.obstacles), 0)

    def region(self, value) -> Region | None:
        if not _region_id(value):
            return None
        if self.cells:
            free = isinstance(value, int) and 1 <= value <= self.cells \
                and str(value) not in self.obstacles
            return value if free else None
        return self.names.get(str(value))

    def has_id(self, text: str) -> bool:
        """Is ``text`` the id text of one of the regions?"""
        if self.cells:
            return bool(DIGITS.match(text)) and str(int(text)) == text \
                and 1 <= int(text) <= self.cells and text not in self.obstacles
        return text in self.names

    def has_place(self, place: str) -> bool:
        return self.has_id(place) or place in self.labels

    def regions_labelled(self, label: str) -> list[Region]:
        """The regions carrying ``label``, in the workspace's region order."""
        found = self.labelled.get(label, frozenset())
        if self.names:
            return [q for q in self.names.values() if q in found]
        return sorted(found)  # a grid's regions are integers

    def wts(self, start: Region) -> WTS:
        """The wTS from ``start``: built the first time, then shared."""
        if self._wts is None:
            assert self.build is not None, "a workspace with errors is never built"
            self._wts = self.build(start)
            return self._wts
        return with_initial(self._wts, start)


def _check_costs(chk: _Checker, ws: Mapping, path: str, grid: bool,
                 default: object = 1):
    """``(move_cost, stay, stay_cost)`` checked; ``euclidean`` only on grids
    (maps are grids whose default is ``euclidean``, in metres)."""
    move_cost = ws.get("move_cost", default)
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


def by_label(labels: Mapping) -> dict[str, frozenset[Region]]:
    """``{region: labels}`` turned round: ``{label: regions}``."""
    out: dict[str, set] = {}
    for q, names in labels.items():
        for name in names:
            out.setdefault(name, set()).add(q)
    return {name: frozenset(qs) for name, qs in out.items()}


def _check_labels(chk: _Checker, ws: Mapping, path: str, space, obstacles=None):
    """``{region: frozenset(labels)}`` of a workspace's ``labels:``; ``space``
    is the :class:`_Workspace` (or its ``{id text: region}`` and
    ``obstacles``)."""
    if not isinstance(space, _Workspace):
        space = _Workspace(path, space, None, frozenset(obstacles or ()))
    out: dict[Region, frozenset[str]] = {}
    raw = ws.get("labels", {})
    lpath = join(path, "labels")
    if raw is None or not chk.mapping(raw, lpath, "labels"):
        return out
    for key, names in raw.items():
        kpath = join(lpath, key)
        q = space.region(key)
        if q is None:
            why = " (an obstacle)" if str(key) in space.obstacles else _id_hint(key)
            chk.error(kpath, f"labels name an unknown region {_short(key)}{why}")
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
            elif space.has_id(name):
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
    if ok and rows * cols > chk.caps.regions:
        chk.error(gpath, f"a {_count(rows)}x{_count(cols)} grid has "
                  f"{_count(rows * cols)} regions, more than the cap of "
                  f"{chk.caps.regions:,} regions per workspace")
        ok = False
    moves = grid.get("moves", 4)
    if isinstance(moves, bool) or moves not in (4, 8):
        chk.error(join(gpath, "moves"), f"moves must be 4 or 8, got {_show(moves)}")
        ok = False
    if "coords" in ws:
        chk.error(join(path, "coords"), "coords are for graph workspaces; "
                  "grid cells have their own")
    obstacles = _check_obstacles(chk, grid, gpath, rows * cols if ok else None,
                                 f"{rows}x{cols}")
    move_cost, stay, stay_cost = _check_costs(chk, ws, path, grid=True)
    if not ok:
        return broken
    space = _Workspace(path, {}, None, frozenset(str(o) for o in obstacles),
                       cells=rows * cols)
    labels = _check_labels(chk, ws, path, space)
    space.labels = frozenset().union(*labels.values())
    space.labelled = by_label(labels)
    limits = chk.limits

    def make(start) -> WTS:  # an int: region() of a grid gives ints
        return grid_wts(rows, cols, start, moves=moves, obstacles=obstacles,
                        move_cost=move_cost, stay=stay, stay_cost=stay_cost,
                        labels=labels, limits=limits)

    space.build = make
    return space


def _check_obstacles(chk: _Checker, grid: Mapping, gpath: str, cells: int | None,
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
                      f"got {_show(o)}{_id_hint(o)}")
        elif cells is not None and not 1 <= o <= cells:
            chk.error(ipath, f"obstacle {_short(o)} is outside the {shape} grid "
                      f"(regions 1..{cells})")
        elif o in seen:
            chk.error(ipath, f"duplicate obstacle {o}")
        else:
            obstacles.append(o)
            seen.add(o)
    return obstacles


def _check_graph(chk: _Checker, ws: Mapping, path: str) -> _Workspace:
    rpath = join(path, "regions")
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
    if len(raw) > chk.caps.regions:
        chk.error(rpath, f"{len(raw):,} regions, more than the cap of "
                  f"{chk.caps.regions:,} regions per workspace")
        return broken
    for k, q in enumerate(raw):
        chk.tick()
        ipath = index(rpath, k)
        if not _region_id(q):
            chk.error(ipath, "a region id is an integer or a name [a-z_][A-Za-z0-9_]*,"
                      f" got {_show(q)}{_id_hint(q)}")
        elif str(q) in regions:
            chk.error(ipath, f"duplicate region {q!r}")
        else:
            regions[str(q)] = q
    space = _Workspace(path, regions, None)
    directed = ws.get("directed", False)
    chk.boolean(directed, join(path, "directed"), "directed")
    move_cost, stay, stay_cost = _check_costs(chk, ws, path, grid=False)
    edges = _check_edges(chk, ws, path, space, directed is True)
    coords = _check_coords(chk, ws, path, space)
    labels = _check_labels(chk, ws, path, space)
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


def _check_edges(chk: _Checker, ws: Mapping, path: str, space: _Workspace,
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
            chk.error(ipath, f"an edge is [a, b] or [a, b, cost], got {_show(e)}")
            continue
        ends = []
        for j, q in enumerate(e[:2]):
            r = space.region(q)
            if r is None:
                chk.error(index(ipath, j), f"edge names an unknown region "
                          f"{_short(q)}{_id_hint(q)}")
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


def _check_coords(chk: _Checker, ws: Mapping, path: str, space: _Workspace):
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
            chk.error(kpath, f"coords name an unknown region {_short(key)}"
                      f"{_id_hint(key)}")
        elif (not isinstance(xy, list) or len(xy) != 2 or any(
                isinstance(v, bool) or not isinstance(v, (int, float))
                or isinstance(v, float) and not math.isfinite(v) for v in xy)):
            chk.error(kpath, f"coords are [x, y] finite numbers, got {_show(xy)}")
        else:
            coords[q] = tuple(xy)
    return coords


def _check_workspace(chk: _Checker, ws, path: str) -> _Workspace:
    broken = _Workspace(path, {}, None)
    if not chk.mapping(ws, path, "a workspace"):
        return broken
    if "map" in ws:  # an occupancy grid map (docs/maps.md)
        from .mapspec import check_map_workspace
        return check_map_workspace(chk, ws, path)
    before = len(chk.errors) + chk.more
    chk.keys(ws, path, WORKSPACE_KEYS)
    out = _check_grid(chk, ws, path) if "grid" in ws else _check_graph(chk, ws, path)
    if len(chk.errors) + chk.more > before:
        out.build = None
    return out


# ---------------------------------------------------------------- the whole spec


def _check_robots(chk: _Checker, data: Mapping, shared: _Workspace | None):
    """``{robot: (workspace, start)}`` (start ``None`` when invalid); ``None``
    when ``robots`` is not a mapping (or too large), so later checks do not
    cascade."""
    raw = data["robots"]
    out: dict[str, tuple[_Workspace, Region | None]] = {}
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
    spaces: dict[int, _Workspace] = {}  # one check per workspace (YAML aliases)
    if shared is not None:
        spaces[id(data["workspace"])] = shared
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
            raw_ws = body["workspace"]
            ws = spaces.get(id(raw_ws))
            if ws is None:
                ws = spaces[id(raw_ws)] = _check_workspace(chk, raw_ws,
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


def _check_start(chk: _Checker, body: Mapping, path: str, ws: _Workspace):
    if "start" not in body or not ws.size:
        return None
    start = body["start"]
    spath = join(path, "start")
    q = ws.region(start)
    if q is None:
        hint = _id_hint(start)
        why = getattr(ws, "why_not_region", None)  # map workspaces
        if why is not None:
            chk.error(spath, f"start {why(start)}")
        elif str(start) in ws.obstacles:
            chk.error(spath, f"start {start!r} is an obstacle")
        elif ws.cells:
            chk.error(spath, f"start {_short(start)} is outside the grid "
                      f"(regions 1..{ws.cells}){hint}")
        else:
            chk.error(spath, f"start {_short(start)} is not a region of "
                      f"{ws.path}{hint}")
    return q


def _check_total_regions(chk: _Checker, shared: _Workspace | None, robots: dict):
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


def _check_groups(chk: _Checker, data: Mapping, robots: dict
                  ) -> tuple[list[Group], list[tuple[str, Collisions]]]:
    """Groups with known robots and meeting regions in every member's workspace,
    and the collision rules of groups (with their key paths)."""
    if "groups" not in data:
        return [], []
    raw = data["groups"]
    if not chk.seq(raw, "groups", "groups"):
        return [], []
    if not raw:
        chk.error("groups", "groups is empty; leave the key out for no communication "
                  "requirement (paper, Section III: groups whose overlap graph "
                  "is connected)")
        return [], []
    groups: list[Group] = []
    rules: list[tuple[str, Collisions]] = []
    for k, g in enumerate(raw):
        chk.tick()
        path = index("groups", k)
        if not chk.mapping(g, path, "a group"):
            continue
        chk.keys(g, path, GROUP_KEYS, required=GROUP_REQUIRED)
        before = len(chk.errors) + chk.more
        members = _check_members(chk, g, path, robots)
        places = _check_meet_at(chk, g, path, members, robots)
        groups.append(Group(tuple(members), tuple(places)))
        if "collisions" in g and len(chk.errors) + chk.more == before:
            cpath = join(path, "collisions")
            rule = _check_collisions(chk, g["collisions"], cpath, members, robots,
                                     places)
            if rule is not None:
                rules.append((cpath, rule))
    _check_group_graph(chk, raw, groups, robots)
    return groups, rules


def _check_members(chk: _Checker, g: Mapping, path: str, robots: dict) -> list[str]:
    members: list[str] = []
    rpath = join(path, "robots")
    if "robots" in g and chk.seq(g["robots"], rpath, "the robots of a group"):
        if not g["robots"]:
            chk.error(rpath, "a group needs at least one robot")
        for j, r in enumerate(g["robots"]):
            if r in members:
                chk.error(index(rpath, j), f"robot {r!r} is twice in this group")
            elif not isinstance(r, str) or r not in robots:
                chk.error(index(rpath, j), f"unknown robot {_short(r)}; robots: "
                          + _names(robots))
            else:
                members.append(r)
    return members


def _names(robots, most: int = 20) -> str:
    names = list(map(str, robots))
    more = f", ... ({len(names):,} robots)" if len(names) > most else ""
    return ", ".join(names[:most]) + more


def _check_meet_at(chk: _Checker, g: Mapping, path: str, members: list[str],
                   robots: dict) -> list[Region]:
    """The group's meeting regions: region ids, points of a map, and labels
    or map places, each of which stands for every region that carries it in
    the workspace of every member (the group meets in one of them)."""
    places: list[Region] = []
    mpath = join(path, "meet_at")
    if "meet_at" in g and chk.seq(g["meet_at"], mpath, "meet_at"):
        if not g["meet_at"]:
            chk.error(mpath, "a group needs at least one meeting region")
        written: set[str] = set()
        for j, q in enumerate(g["meet_at"]):
            qpath = index(mpath, j)
            if str(q) in written or (_is_region_of(q, members, robots) and any(
                    str(q) == str(p) for p in places)):
                chk.error(qpath, f"duplicate meeting region {_short(q)}")
                continue
            written.add(str(q))
            found = _meeting_regions(chk, qpath, q, members, robots)
            places += [p for p in found if all(str(p) != str(o) for o in places)]
    return places


def _is_region_of(q, members: list[str], robots: dict) -> bool:
    return bool(members) and all(robots[r][0].region(q) is not None
                                 for r in members)


def _meeting_regions(chk: _Checker, qpath: str, q, members: list[str],
                     robots: dict) -> list[Region]:
    """The regions ``meet_at`` item ``q`` stands for (errors reported)."""
    spaces = [robots[r][0] for r in members]
    if not members or not all(ws.size for ws in spaces):
        return []  # the members' own errors say why
    if _is_region_of(q, members, robots):
        return [spaces[0].region(q)]
    if isinstance(q, str) and any(q in ws.labelled for ws in spaces):
        lacking = [r for r, ws in zip(members, spaces, strict=True)
                   if q not in ws.labelled]
        if lacking:
            chk.error(qpath, f"meeting place {_short(q)} is no region or label of "
                      f"the workspace of {', '.join(lacking)}")
            return []
        common = [p for p in spaces[0].regions_labelled(q)
                  if all(any(str(p) == str(o) for o in ws.labelled[q])
                         for ws in spaces[1:])]
        if not common:
            each = "; ".join(f"{r}: {_region_list(ws.labelled[q])}"
                             for r, ws in zip(members, spaces, strict=True))
            chk.error(qpath, f"label {_short(q)} names no region that every member "
                      f"has ({each}): the group meets in one region")
        return common
    missing = [r for r, ws in zip(members, spaces, strict=True) if ws.region(q) is None]
    chk.error(qpath, f"meeting region {_short(q)} is not a region of the "
              f"workspace of {', '.join(missing)}{_id_hint(q)}")
    return []


def _check_group_graph(chk: _Checker, raw: list, groups: list[Group], robots: dict):
    """Groups linked when they share a robot must form one connected graph that
    covers every robot (paper, Section III: the team is divided into groups)."""
    if len(groups) != len(raw) or any(not g.robots for g in groups):
        return
    members = [set(g.robots) for g in groups]
    by_robot: dict[str, list[int]] = {}
    for n, rs in enumerate(members):
        for r in rs:
            by_robot.setdefault(r, []).append(n)
    reach, frontier = {0}, [0]
    while frontier:
        m = frontier.pop()
        for r in members[m]:
            for n in by_robot.pop(r, ()):
                if n not in reach:
                    reach.add(n)
                    frontier.append(n)
    if len(reach) < len(groups):
        apart = ", ".join(f"groups[{n}]" for n in range(len(groups)) if n not in reach)
        chk.error("groups", f"the group graph is disconnected: no chain of groups "
                  f"sharing robots links groups[0] to {apart}")
    covered = {r for g in groups for r in g.robots}
    lonely = [r for r in robots if r not in covered]
    if lonely:
        chk.error("groups", f"robot(s) {_names(lonely)} in no group: with groups "
                  "given, every robot communicates")


# ---------------------------------------------------------------- collisions


def _check_collisions(chk: _Checker, raw, path: str, members: list[str],
                      robots: dict, meeting: list[Region]) -> Collisions | None:
    """``collisions: {vertex, swap, except}`` among ``members``; ``except``
    defaults to the meeting regions ``meeting``."""
    if not chk.mapping(raw, path, "collisions"):
        return None
    before = len(chk.errors) + chk.more
    chk.keys(raw, path, COLLISION_KEYS)
    vertex, swap = raw.get("vertex", True), raw.get("swap", True)
    chk.boolean(vertex, join(path, "vertex"), "vertex")
    chk.boolean(swap, join(path, "swap"), "swap")
    exempt = list(meeting)
    if "except" in raw:
        exempt = _check_exempt(chk, raw["except"], join(path, "except"), members,
                               robots)
    if len(chk.errors) + chk.more > before:
        return None
    return Collisions(tuple(members), vertex, swap, frozenset(exempt))


def _check_exempt(chk: _Checker, raw, path: str, members: list[str],
                  robots: dict) -> list[Region]:
    out: list[Region] = []
    if not chk.seq(raw, path, "except"):
        return out
    spaces = [robots[r][0] for r in members if robots[r][0].size]
    for j, q in enumerate(raw):
        chk.tick()
        qpath = index(path, j)
        found = next((ws.region(q) for ws in spaces if ws.region(q) is not None),
                     None)
        if not _region_id(q):
            chk.error(qpath, "except lists region ids (integers or names "
                      f"[a-z_][A-Za-z0-9_]*), got {_show(q)}{_id_hint(q)}")
        elif any(str(q) == str(p) for p in out):
            chk.error(qpath, f"region {q!r} is twice in except")
        elif found is None:
            label = any(str(q) in ws.labels for ws in spaces)
            why = (" (a label: except takes region ids)" if label else
                   " (an obstacle)" if any(str(q) in ws.obstacles for ws in spaces)
                   else "")
            chk.error(qpath, f"region {q!r} is not a region of the workspace of "
                      f"any of {_names(members)}{why}")
        else:
            out.append(found)
    return out


def _check_shared_starts(chk: _Checker, robots: dict,
                         rules: list[tuple[str, Collisions]]) -> None:
    """Robots under a vertex rule may not start in one region (unless exempt)."""
    for path, rule in rules:
        if not rule.vertex:
            continue
        first: dict[Region, str] = {}
        for r in rule.robots:
            q = robots[r][1]
            if q is None or q in rule.exempt:
                continue
            if q in first:
                chk.error(join(join("robots", r), "start"),
                          f"{r} starts in region {q!r} with {first[q]}, which "
                          f"{path} forbids (two robots in one region; exempt: "
                          f"{_region_list(rule.exempt) or 'none'})")
            else:
                first[q] = r


def _region_list(regions) -> str:
    return ", ".join(sorted(map(str, regions)))


def _check_task(chk: _Checker, data: Mapping, robots: dict | None) -> Formula | None:
    """The parsed task; syntax errors, unknown robots / places and formulas
    over the caps are reported."""
    if "task" not in data:
        return true
    text = data["task"]
    if isinstance(text, bool) and chk.info.task_written in ("true", "false"):
        text = chk.info.task_written  # the constants of LTL, as YAML reads them
    if not isinstance(text, str):
        written = chk.info.task_written
        shown = (f"the boolean {text} (YAML reads an unquoted {_short(written)} "
                 "as one; quote the formula)") if isinstance(text, bool) \
            and written is not None else _show(text)
        chk.error("task", f"task must be an LTL formula (text), got {shown}")
        return None
    if len(text) > chk.caps.task_chars:
        chk.error("task", f"the task has {len(text):,} characters, more than the cap "
                  f"of {chk.caps.task_chars:,}")
        return None
    try:
        f = parse(text)
    except LtlSyntaxError as err:
        chk.error("task", _syntax_error(chk, text, err), located=False)
        return None
    depth = formula_depth(f)
    if depth > chk.caps.formula_depth:
        chk.error("task", f"the task nests {depth:,} operators deep, more than the "
                  f"cap of {chk.caps.formula_depth}")
        return None
    if robots is None:  # robots: is broken; its own error says so
        return None
    return f if _check_atoms(chk, f, text, robots) else None


def _syntax_error(chk: _Checker, text: str, err: LtlSyntaxError) -> str:
    at = chk.info.task_line
    where = f" (line {at + err.line - 1} of the file)" if at else ""
    expected = f": expected {err.expected}" if err.expected else ""
    lines = text.splitlines() or [""]
    shown = lines[err.line - 1] if 0 < err.line <= len(lines) else ""
    return (f"syntax error at line {err.line}, column {err.column} of the formula"
            f"{where}{expected}\n{caret(shown, err.column, '    ')}")


def formula_depth(f: Formula) -> int:
    """How deep ``f``'s operators nest (``X X p``: 2; a proposition: 0),
    computed without recursion."""
    depth: dict[int, int] = {}
    stack = [(f, False)]
    while stack:
        g, done = stack.pop()
        if done:
            depth[id(g)] = 1 + max(depth[id(a)] for a in g.args) if g.args else 0
        elif id(g) not in depth:
            stack.append((g, True))
            stack.extend((a, False) for a in g.args if id(a) not in depth)
    return depth[id(f)]


def _check_atoms(chk: _Checker, f: Formula, text: str, robots: dict) -> bool:
    ok = True
    for name in atoms(f):
        robot, sep, place = name.partition("@")
        at, line = ("", None) if chk.full else _locate(text, name, chk.info.task_line)
        if not sep or not robot or not place:
            chk.error("task", f"{at}proposition {clip_repr(name)} is not "
                      "robot@place", line)
            ok = False
        elif robot not in robots:
            chk.error("task", f"{at}unknown robot {clip_repr(robot)} in "
                      f"{clip_repr(name)}; robots: " + _names(robots), line)
            ok = False
        elif robots[robot][0].size and not robots[robot][0].has_place(place):
            ws = robots[robot][0]
            why = " (an obstacle)" if place in ws.obstacles else ""
            chk.error("task", f"{at}no region or label {clip_repr(place)}{why} in the "
                      f"workspace of {clip_repr(robot)} ({clip_repr(name)})", line)
            ok = False
    return ok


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
        chk.number(cost, "expect.cost", "expect.cost", cap=FLOAT_MAX)
        if sat is False:
            chk.error("expect.cost", "an unsatisfiable spec has no cost")
    return Expect(sat, cost)


def _check_top_collisions(chk: _Checker, data: Mapping, robots: dict | None,
                          groups: list[Group]) -> Collisions | None:
    """Top-level ``collisions``: among every robot; ``except`` defaults to
    every group's meeting regions."""
    if "collisions" not in data or robots is None:
        return None
    if any(not isinstance(r, str) or not NAME.match(r) for r in robots):
        return None  # a bad robot name; its own error says so
    meeting = list(dict.fromkeys(q for g in groups for q in g.meet_at))
    return _check_collisions(chk, data["collisions"], "collisions", list(robots),
                             robots, meeting)


def problem_from_dict(data, source: str | None = None, _info: _Source | None = None,
                      *, limits: Limits | None = None, caps: Caps = CAPS) -> Problem:
    """A validated :class:`Problem` from spec data (as ``yaml.safe_load`` gives it).

    ``source`` names the file in error messages and gives the default name.
    Raises :class:`SpecErrors` listing every problem found, or
    :class:`~ltlsym.errors.ResourceLimit` when ``limits`` are reached while
    the workspaces are built.
    """
    limits = NO_LIMITS if limits is None else limits
    chk = _Checker(source, _info, caps, limits)
    if not isinstance(data, Mapping):
        chk.error("", f"a spec is a mapping of keys ({', '.join(TOP_KEYS)}), "
                  f"got {_show(data)}")
        chk.raise_errors()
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
    groups, rules = _check_groups(chk, data, robots) if robots is not None \
        else ([], [])
    top = _check_top_collisions(chk, data, robots, groups)
    rules = ([("collisions", top)] if top is not None else []) + rules
    if robots is not None:
        _check_shared_starts(chk, robots, rules)
    task = _check_task(chk, data, robots)
    alpha = data.get("alpha", 1)
    chk.number(alpha, "alpha", "alpha")
    expect = _check_expect(chk, data)
    chk.raise_errors()
    assert robots is not None and task is not None  # else there were errors
    try:
        wts = _build(robots, source)
    except MemoryError:
        raise out_of_memory(limits) from None
    return Problem(tuple(robots), wts, task, tuple(groups), alpha, name, expect,
                   source, tuple(rule for _, rule in rules))


def _build(robots: dict, source: str | None) -> dict[str, WTS]:
    wts = {}
    for r, (ws, start) in robots.items():
        try:
            wts[r] = ws.wts(start)
        except ValueError as err:  # a case the checks above missed: still no half-load
            raise SpecErrors([SpecError(source, join("robots", r), str(err))]) from None
    return wts


def validate_problem(problem: Problem) -> None:
    """Check a problem built in code by the rules a spec file obeys; raises
    :class:`SpecErrors` (key paths as in the equivalent spec) when it breaks one."""
    try:
        data = problem_to_dict(problem)
    except ValueError as err:
        raise SpecErrors([SpecError(problem.source, "collisions", str(err))]) from None
    problem_from_dict(data, problem.source)


def load_spec(path, *, limits: Limits | None = None, caps: Caps = CAPS) -> Problem:
    """Read, validate and build the spec file ``path`` (docs/spec-format.md).

    The file is read only if it is a regular file within ``caps.file_bytes``;
    YAML nesting, nodes and alias expansion, and what the spec asks for
    (regions, robots, formula size and depth, costs) are capped by ``caps``;
    ``limits`` (and any enforced by the process) are checked throughout.
    Raises :class:`SpecErrors` or :class:`~ltlsym.errors.ResourceLimit`.
    """
    limits = NO_LIMITS if limits is None else limits
    file = str(path)
    try:
        text = read_spec_text(path, caps)
        data, info = _read_yaml(text, file, caps, limits)
        return problem_from_dict(data, file, info, limits=limits, caps=caps)
    except MemoryError:
        raise out_of_memory(limits) from None
    except RecursionError:
        raise SpecErrors([SpecError(file, "", "nested too deeply to read")]) from None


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
    the order of ``robots`` is the order of joint states.

    Raises ``ValueError`` for collision rules a spec cannot state (among
    robots that are neither the whole team nor a group).
    """
    maps = [problem.wts[r] for r in problem.robots]
    shared = all(_same_map(maps[0], w) for w in maps[1:])
    out: dict = {"name": problem.name}
    if shared:
        out["workspace"] = wts_to_dict(maps[0])
    out["robots"] = {
        r: ({"start": w.initial} if shared
            else {"start": w.initial, "workspace": wts_to_dict(w)})
        for r, w in zip(problem.robots, maps, strict=True)}
    top, by_group = _place_collisions(problem)
    if problem.groups:
        out["groups"] = [{"robots": list(g.robots), "meet_at": list(g.meet_at)}
                         for g in problem.groups]
        for k, rule in by_group.items():
            out["groups"][k]["collisions"] = _collisions_dict(problem, rule)
    out["task"] = str(problem.task)
    out["alpha"] = problem.alpha
    if problem.expect is not None:
        exp = {k: v for k, v in (("satisfiable", problem.expect.satisfiable),
                                 ("cost", problem.expect.cost)) if v is not None}
        if exp:
            out["expect"] = exp
    if top is not None:
        out["collisions"] = _collisions_dict(problem, top)
    return out


def _place_collisions(problem: Problem) -> tuple[Collisions | None, dict]:
    """Where each collision rule goes in a spec: ``(top-level rule, {group
    index: rule})``; the same robots in the same order first, then as sets."""
    top: Collisions | None = None
    by_group: dict[int, Collisions] = {}
    for rule in problem.collisions:
        for same in (tuple, frozenset):
            if top is None and same(rule.robots) == same(problem.robots):
                top = rule
                break
            k = next((k for k, g in enumerate(problem.groups) if k not in by_group
                      and same(g.robots) == same(rule.robots)), None)
            if k is not None:
                by_group[k] = rule
                break
        else:
            raise ValueError(f"collisions among {', '.join(rule.robots)}: a spec "
                             "states collisions for the whole team or for a group, "
                             "and these robots are neither (or have one already)")
    return top, by_group


def _collisions_dict(problem: Problem, rule: Collisions) -> dict:
    order: dict[Region, int] = {}
    for r in rule.robots:
        w = problem.wts.get(r)
        for q in (w.regions if w is not None else ()):
            order.setdefault(q, len(order))
    exempt = sorted(rule.exempt, key=lambda q: (order.get(q, len(order)), str(q)))
    return {"vertex": rule.vertex, "swap": rule.swap, "except": exempt}
