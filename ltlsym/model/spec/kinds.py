"""The kinds of workspace a spec may give, behind one table: kind name ->
checker.

A workspace mapping is of the first kind in :data:`KINDS` whose name is one
of its keys (``{map: ...}``, ``{grid: ...}``); with none it is a graph
(``regions``, ``edges``). A kind's checker takes the :class:`Checker`, the
mapping and its key path, checks every key (errors with their key paths) and
returns the checked :class:`Workspace`, whose ``build(start)`` makes the wTS.
A new kind is one module with its checker and one :func:`register_kind`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from .check import Checker, Workspace
from .graph import check_graph
from .grid import check_grid

KindCheck = Callable[[Checker, Mapping, str], Workspace]
"""``check(chk, workspace mapping, key path) -> Workspace``."""


def check_map(chk: Checker, ws: Mapping, path: str) -> Workspace:
    """An occupancy grid map (docs/maps.md). Its module is loaded for the first
    map: map files and their abstraction cost 25-30 ms of CPU to import."""
    from .map import check_map_workspace
    return check_map_workspace(chk, ws, path)


KINDS: dict[str, KindCheck] = {"map": check_map, "grid": check_grid,
                               "graph": check_graph}
DEFAULT_KIND = "graph"
"""The kind of a workspace that names none (``regions`` and ``edges``)."""


def register_kind(name: str, check: KindCheck) -> None:
    """Make ``check`` the checker of the workspaces with key ``name``
    (``workspace: {name: ...}``), after the kinds already known."""
    KINDS[name] = check


def kind_of(ws: Mapping) -> str:
    """The first kind of :data:`KINDS` named by a key of ``ws``, else a graph."""
    return next((kind for kind in KINDS if kind in ws), DEFAULT_KIND)


def check_workspace(chk: Checker, ws, path: str) -> Workspace:
    """The workspace ``ws`` at ``path`` checked by its kind; ``build`` is
    ``None`` when it has errors, so that nothing is half-built."""
    if not chk.mapping(ws, path, "a workspace"):
        return Workspace(path, {}, None)
    before = len(chk.errors) + chk.more
    out = KINDS[kind_of(ws)](chk, ws, path)
    if len(chk.errors) + chk.more > before:
        out.build = None
    return out
