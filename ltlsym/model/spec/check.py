"""The spec checker: every error collected with its key path (and YAML line),
and the checked workspace that each kind of workspace gives, with the checks
the kinds share (costs, labels)."""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ...errors import SpecError, SpecErrors
from ...limits import NO_LIMITS, Limits, Ticker
from ..builders import with_initial
from ..wts import WTS, Region
from .load import CAPS, Caps, Source
from .text import id_hint, index, join, magnitude, number_hint, short, show

NAME = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")
PLACE = re.compile(r"[A-Za-z0-9_]+\Z")
DIGITS = re.compile(r"[0-9]+\Z")
WORKSPACE_KEYS = ("grid", "regions", "edges", "directed", "coords", "move_cost",
                  "stay", "stay_cost", "labels")
FLOAT_MAX = sys.float_info.max
MAX_ERRORS = 100
"""Errors reported one by one; beyond, one line says how many more there are."""


class Checker:
    """Collects spec errors with their key paths (and YAML lines when known)."""

    def __init__(self, file: str | None, info: Source | None, caps: Caps = CAPS,
                 limits: Limits = NO_LIMITS):
        self.file = file
        self.info = info or Source()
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
                self.error(join(path, key), f"unknown key {short(key)}; allowed keys: "
                           + ", ".join(allowed))
        for key in required:
            if key not in data:
                self.error(path, f"missing key {key!r}")

    def mapping(self, value, path: str, what: str) -> bool:
        if isinstance(value, Mapping):
            return True
        self.error(path, f"{what} must be a mapping, got {show(value)}")
        return False

    def seq(self, value, path: str, what: str) -> bool:
        if isinstance(value, list):
            return True
        self.error(path, f"{what} must be a list, got {show(value)}")
        return False

    def number(self, value, path: str, what: str, cap: float | None = None) -> bool:
        """A finite number >= 0 (costs, alpha), at most ``cap`` (default: the
        costs' cap)."""
        cap = self.caps.cost if cap is None else cap
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error(path, f"{what} must be a number, got {show(value)}"
                       + number_hint(value))
            return False
        if isinstance(value, float) and not math.isfinite(value) or value < 0 \
                or (value > cap and cap >= FLOAT_MAX):
            self.error(path, f"{what} must be finite and >= 0, got "
                       f"{magnitude(value)}")
            return False
        if value > cap:
            self.error(path, f"{what} must be at most {cap:g} (the cap: larger "
                       f"numbers lose all precision in sums), got {magnitude(value)}")
            return False
        return True

    def integer(self, value, path: str, what: str, low: int = 1) -> bool:
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(path, f"{what} must be an integer, got {show(value)}"
                       + number_hint(value))
            return False
        if value < low:
            self.error(path, f"{what} must be >= {low}, got {magnitude(value)}")
            return False
        return True

    def boolean(self, value, path: str, what: str) -> bool:
        if isinstance(value, bool):
            return True
        self.error(path, f"{what} must be true or false, got {show(value)}")
        return False


def region_id(value) -> bool:
    """Region ids: integers or names ``[a-z_][A-Za-z0-9_]*`` (docs/spec-format.md)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return True
    return isinstance(value, str) and bool(NAME.match(value))


@dataclass
class Workspace:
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
        if not region_id(value):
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

    def why_not_region(self, value) -> str:
        """Why ``value`` (a robot's start) is no region here, as said after
        ``start``."""
        if str(value) in self.obstacles:
            return f"{value!r} is an obstacle"
        if self.cells:
            return (f"{short(value)} is outside the grid (regions 1..{self.cells})"
                    f"{id_hint(value)}")
        return f"{short(value)} is not a region of {self.path}{id_hint(value)}"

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


def check_costs(chk: Checker, ws: Mapping, path: str, grid: bool,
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


def check_labels(chk: Checker, ws: Mapping, path: str, space: Workspace
                 ) -> dict[Region, frozenset[str]]:
    """``{region: frozenset(labels)}`` of a workspace's ``labels:``, over the
    regions of ``space``."""
    out: dict[Region, frozenset[str]] = {}
    raw = ws.get("labels", {})
    lpath = join(path, "labels")
    if raw is None or not chk.mapping(raw, lpath, "labels"):
        return out
    for key, names in raw.items():
        kpath = join(lpath, key)
        q = space.region(key)
        if q is None:
            why = " (an obstacle)" if str(key) in space.obstacles else id_hint(key)
            chk.error(kpath, f"labels name an unknown region {short(key)}{why}")
            continue
        names = [names] if isinstance(names, str) else names
        if not chk.seq(names, kpath, "the labels of a region"):
            continue
        good = []
        for k, name in enumerate(names):
            npath = index(kpath, k)
            if not isinstance(name, str) or not PLACE.match(name):
                chk.error(npath, f"a label is a name of letters, digits and _, "
                          f"got {show(name)}")
            elif space.has_id(name):
                chk.error(npath, f"label {name!r} shadows the region id {name!r}")
            elif name in good:
                chk.error(npath, f"duplicate label {name!r}")
            else:
                good.append(name)
        out[q] = frozenset(good)
    return out
