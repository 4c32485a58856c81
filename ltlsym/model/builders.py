"""Workspace builders: the wTS of a robot on a grid or on an explicit graph.

Grid regions are the integers ``1 .. rows*cols``, row-major from the top left;
obstacle cells are not regions at all (no state, no move in or out). A diagonal
move of an 8-neighbour grid is allowed only when both orthogonal cells it
passes are free, so no move cuts an obstacle corner.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

from ..limits import Limits, Ticker
from .wts import WTS, Region

Cost = int | float

ORTHOGONAL = ((-1, 0), (1, 0), (0, -1), (0, 1))
DIAGONAL = ((-1, -1), (-1, 1), (1, -1), (1, 1))
STEPS = {4: tuple(sorted(ORTHOGONAL)), 8: tuple(sorted(ORTHOGONAL + DIAGONAL))}
"""Steps ``(dr, dc)`` in the order of the regions they lead to (row-major ids)."""
_TABLES = ("index", "_post", "_pre", "_cost", "_places", "_regions_of")


def _check_cost(value, what: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{what} must be a number, got {value!r}")
    try:
        finite = math.isfinite(value)
    except OverflowError:  # an int beyond the floats
        finite = False
    if not finite or value < 0:
        shown = value if isinstance(value, float) or abs(value) < 10**20 else \
            f"an integer of about {int(math.log10(abs(value))) + 1} digits"
        raise ValueError(f"{what} must be finite and >= 0, got {shown}")


def _label_sets(labels: Mapping) -> dict:
    """``{q: "dock"}`` or ``{q: ["dock", ...]}`` -> ``{q: frozenset(...)}``."""
    return {q: frozenset([ls] if isinstance(ls, str) else ls)
            for q, ls in labels.items()}


def grid_cell(cols: int, region: int) -> tuple[int, int]:
    """``(row, col)``, 0-based, of grid region ``region`` (1-based, row-major)."""
    return divmod(region - 1, cols)


def grid_region(cols: int, row: int, col: int) -> int:
    """The region id of the 0-based cell ``(row, col)``."""
    return row * cols + col + 1


def grid_moves(rows: int, cols: int, moves: int = 4, obstacles: Iterable[int] = (),
               limits: Limits | None = None) -> list[tuple[int, int, float]]:
    """Moves ``(src, dst, length)`` between free cells; length 1 or sqrt(2).

    Sources in region order, and the moves of one source in the order of
    their destinations. ``limits`` are checked once a row.
    """
    return [(src, dst, length)
            for src, out in _grid_rows(rows, cols, moves, set(obstacles), limits)
            for dst, length in out]


def _grid_rows(rows: int, cols: int, moves: int, blocked: set, limits):
    """``(region, [(dst, length), ...])`` per free cell, row by row."""
    if moves not in (4, 8):
        raise ValueError(f"moves must be 4 or 8, got {moves!r}")
    check = Ticker(limits, 1)
    diagonal_length = math.sqrt(2)

    def free(r: int, c: int) -> bool:
        return 0 <= r < rows and 0 <= c < cols and r * cols + c + 1 not in blocked

    for r in range(rows):
        check()
        for c in range(cols):
            if not free(r, c):
                continue
            out = []
            for dr, dc in STEPS[moves]:
                if not free(r + dr, c + dc):
                    continue
                if dr and dc:
                    if free(r + dr, c) and free(r, c + dc):
                        out.append(((r + dr) * cols + c + dc + 1, diagonal_length))
                else:
                    out.append(((r + dr) * cols + c + dc + 1, 1))
            yield r * cols + c + 1, out


def grid_wts(rows: int, cols: int, start: int, moves: int = 4,
             obstacles: Iterable[int] = (), move_cost: Cost | str = 1,
             stay: bool = True, stay_cost: Cost | None = None,
             labels: Mapping[int, Iterable[str] | str] | None = None,
             limits: Limits | None = None) -> WTS:
    """The wTS of a robot on a ``rows x cols`` grid.

    ``move_cost`` is a number (every move) or ``"euclidean"`` (1 orthogonal,
    sqrt(2) diagonal). ``stay`` adds a stay move at every free cell, costing
    ``stay_cost`` (default: the move cost; 1 for euclidean costs). ``limits``
    are checked once a row.
    """
    if rows < 1 or cols < 1:
        raise ValueError(f"a grid needs rows, cols >= 1, got {rows}x{cols}")
    obstacles = sorted(set(obstacles))
    for o in obstacles:
        if not 1 <= o <= rows * cols:
            raise ValueError(f"obstacle {o} is outside the {rows}x{cols} grid")
    euclidean = move_cost == "euclidean"
    step: Cost = 1 if isinstance(move_cost, str) else move_cost
    if not euclidean:
        _check_cost(move_cost, "move_cost")
    stay_at: Cost = step if stay_cost is None else stay_cost
    _check_cost(stay_at, "stay_cost")
    blocked = set(obstacles)

    def free(q) -> bool:
        return isinstance(q, int) and 1 <= q <= rows * cols and q not in blocked

    if not free(start):
        raise ValueError(f"start {start!r} is not a free cell of the grid")
    sets = _label_sets(labels or {})
    for q in sets:
        if not free(q):
            raise ValueError(f"label on {q!r}, which is not a free cell")
    regions: list[Region] = []
    out: list[tuple[Region, Region, float]] = []
    for q, post in _grid_rows(rows, cols, moves, blocked, limits):
        regions.append(q)
        if stay:
            out.append((q, q, stay_at))
        if euclidean:
            out.extend((q, d, length) for d, length in post)
        else:
            out.extend((q, d, step) for d, _ in post)
    layout = {"kind": "grid", "rows": rows, "cols": cols, "obstacles": tuple(obstacles),
              "moves": moves}
    return WTS(tuple(regions), start, tuple(out), sets, layout)


def graph_wts(regions: Sequence[Region], edges: Iterable[Sequence], start: Region,
              directed: bool = False, move_cost: Cost = 1, stay: bool = True,
              stay_cost: Cost | None = None,
              labels: Mapping[Region, Iterable[str] | str] | None = None,
              coords: Mapping[Region, Sequence[float]] | None = None,
              limits: Limits | None = None) -> WTS:
    """The wTS of a robot on an explicit graph.

    ``edges`` are ``[a, b]`` (cost ``move_cost``) or ``[a, b, cost]``; undirected
    unless ``directed``. A self-loop edge ``[a, a, c]`` is ``a``'s stay move and
    overrides ``stay_cost`` there (default: ``move_cost``). ``limits`` are
    checked every few thousand edges.
    """
    regions = tuple(regions)
    if len(set(regions)) != len(regions):
        raise ValueError("duplicate regions")
    known = set(regions)
    if start not in known:
        raise ValueError(f"start {start!r} is not a region")
    _check_cost(move_cost, "move_cost")
    stay_cost = move_cost if stay_cost is None else stay_cost
    _check_cost(stay_cost, "stay_cost")
    cost: dict[tuple[Region, Region], Cost] = {}
    check = Ticker(limits, 4096)
    for e in edges:
        check()
        if len(e) not in (2, 3):
            raise ValueError(f"an edge is [a, b] or [a, b, cost], got {e!r}")
        a, b = e[0], e[1]
        c = e[2] if len(e) == 3 else move_cost
        for q in (a, b):
            if q not in known:
                raise ValueError(f"edge {list(e)!r} names an unknown region {q!r}")
        _check_cost(c, f"cost of edge {list(e)!r}")
        pairs = [(a, b)] if directed or a == b else [(a, b), (b, a)]
        for p in pairs:
            if p in cost:
                raise ValueError(f"duplicate edge {list(e)!r}")
            cost[p] = c
    if stay:
        for q in regions:
            cost.setdefault((q, q), stay_cost)
    order = {q: k for k, q in enumerate(regions)}

    def key(item):
        (s, d), _ = item
        return order[s], s != d, order[d]

    moves = tuple((s, d, c) for (s, d), c in sorted(cost.items(), key=key))
    labels = _label_sets(labels or {})
    for q in labels:
        if q not in known:
            raise ValueError(f"label on {q!r}, which is not a region")
    xy = None if coords is None else {q: tuple(p) for q, p in coords.items()}
    layout = {"kind": "graph", "coords": xy}
    return WTS(regions, start, moves, labels, layout)


def with_initial(w: WTS, start: Region) -> WTS:
    """``w`` with the initial region ``start``: the same regions, moves and
    labels, sharing ``w``'s lookup tables (none depends on the initial region),
    so robots on one workspace cost one wTS."""
    if start not in w.index:
        raise ValueError(f"start {start!r} is not a region")
    for name in _TABLES:  # computed once, on w, then shared
        getattr(w, name)
    out = WTS(w.regions, start, w.moves, w.labels, w.layout)
    out.__dict__.update({name: w.__dict__[name] for name in _TABLES})
    return out
