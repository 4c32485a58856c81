"""Algorithm 1 of the paper: trace-included reduced wTSs, grown until a plan exists.

Every robot's wTS is cut down to the regions on shortest paths between the
propositions of ``phi`` it must satisfy (``Pi_i``, its start first), avoiding the
regions ``phi`` forbids for the whole run (``G !i@l``). The reduced wTSs are
sub-graphs of the full ones, so every run of the reduced product is a run of the
full product (Def. 4.3, trace inclusion) and every plan found is a plan of the
full problem. While the reduced product has no accepting lasso, each robot gains
one region from the n-hop neighbourhood of its seed set ``S_i`` (Algorithm 1);
a robot whose neighbourhoods are exhausted keeps its full wTS, so the loop ends
with a plan exactly when the full product has one (Prop. 4.4). The optimum over
the reduced model is ``>=`` the full optimum (Remark 4.5, read the right way).

Beyond the paper: a disjunction needs only one side, so the team first tries
the propositions of one disjunct per disjunction (one meeting region of
``phi_com``), then adds the paper's ``Pi_i``; targets are ordered to minimise
``|Q~_i|`` (footnote 2); an empty full product stops the loop early.
Emptiness is checked per iteration by the engine's own ``nonempty`` (its
product, without optimal lassos); the engine's minimal-cost lasso is computed
once, with its ``solve``, on the final reduced problem.
See docs/pruning.md.
"""

from __future__ import annotations

import bisect
import dataclasses
import functools
import heapq
import itertools
import logging
import math
import random
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, TypedDict

import numpy as np

from .limits import Limits, Ticker, out_of_memory
from .ltl import syntax as S
from .ltl.nnf import nnf
from .ltl.syntax import Formula
from .model.wts import WTS, Problem, Region, split_ap
from .plan import Outcome
from .progress import Progress, count_text, phase


def _sparse():
    """``scipy.sparse`` with ``csgraph``, imported on the first shortest path:
    0.1-0.45 s that a refused input or ``ltlsym translate`` need not pay."""
    import scipy.sparse
    import scipy.sparse.csgraph  # noqa: F401  (scipy.sparse.csgraph below)

    return scipy.sparse

log = logging.getLogger(__name__)

CHOICES = ("lowest_degree", "highest_degree", "least_weight", "random")
ORDERS = ("given", "min")
LABEL_MODES = ("all", "nearest")
DISJUNCTS = ("choose", "all")
EXHAUSTIVE_ORDER_BUDGET = 200_000  # permutations * targets * regions tried exactly
MAX_OPTIONS_ORDERED = 8  # beyond, disjunct options are ranked in the given order


class PruneOptions(TypedDict):
    """The types of pruning's options (their values: :data:`PRUNE_OPTIONS`)."""

    choice: str
    order: str
    seed: int
    labels: str
    disjuncts: str
    full_check: bool


PRUNE_OPTIONS: Final[PruneOptions] = {
    "choice": "lowest_degree", "order": "min", "seed": 0, "labels": "all",
    "disjuncts": "choose", "full_check": True}
"""Pruning's options (:func:`solve_pruned`) and their defaults, the one place
they are written: every keyword default of this module reads them from here
(at definition, so the table is not to be changed at run time)."""


# --- propositions of phi (Section IV-B) ------------------------------------


@dataclass(frozen=True)
class Literals:
    """Robot propositions of an NNF formula by polarity, in first-occurrence order."""

    positive: tuple[str, ...]
    negative: tuple[str, ...]


def literals(f: Formula) -> Literals:
    """Names occurring positively / under ``!`` in ``f`` (which is in NNF)."""
    pos: dict[str, None] = {}
    neg: dict[str, None] = {}
    stack = [f]
    while stack:
        g = stack.pop()
        if g.op == S.AP:
            pos.setdefault(g.name, None)
        elif g.op == S.NOT and g.args[0].op == S.AP:
            neg.setdefault(g.args[0].name, None)
        else:
            stack.extend(reversed(g.args))
    return Literals(tuple(pos), tuple(neg))


def now_literals(f: Formula) -> frozenset[Formula]:
    """Literals that hold at position 0 of every word satisfying ``f`` (NNF)."""
    op = f.op
    if op == S.AP or (op == S.NOT and f.args[0].op == S.AP):
        return frozenset({f})
    if op == S.AND:
        return frozenset().union(*(now_literals(a) for a in f.args))
    if op == S.OR:
        return frozenset.intersection(*(now_literals(a) for a in f.args))
    if op == S.GLOBALLY:
        return now_literals(f.args[0])
    if op in (S.RELEASE, S.STRONG_RELEASE):  # a R b, a M b: b holds now
        return now_literals(f.args[1])
    if op in (S.UNTIL, S.WEAK_UNTIL):  # a U b, a W b: a or b holds now
        return now_literals(f.args[0]) & now_literals(f.args[1])
    return frozenset()  # true, false (treated soundly as nothing), X, F


def invariant_literals(f: Formula) -> frozenset[Formula]:
    """Literals that hold at *every* position of every word satisfying ``f`` (NNF).

    Only genuinely global constraints count: ``G g`` contributes what ``g``
    forces now (and its own invariants), ``false R g`` and ``g W false`` are
    ``G g``; conjunctions unite, disjunctions intersect; anything under ``X``,
    ``F``, ``U`` or a non-trivial ``R`` is not global and contributes nothing.
    """
    op = f.op
    if op == S.AND:
        return frozenset().union(*(invariant_literals(a) for a in f.args))
    if op == S.OR:
        return frozenset.intersection(*(invariant_literals(a) for a in f.args))
    if op == S.GLOBALLY:
        g = f.args[0]
        return now_literals(g) | invariant_literals(g)
    if op == S.RELEASE and f.args[0].op == S.FALSE:
        return invariant_literals(S.G(f.args[1]))
    if op == S.WEAK_UNTIL and f.args[1].op == S.FALSE:
        return invariant_literals(S.G(f.args[0]))
    return frozenset()


def never_visit(f: Formula) -> tuple[str, ...]:
    """Propositions ``p`` with ``G !p`` forced by ``f`` (NNF), in a stable order."""
    inv = invariant_literals(f)
    return tuple(sorted(g.args[0].name for g in inv if g.op == S.NOT))


def requirement_options(f: Formula, cap: int = 64) -> list[frozenset[str]]:
    """Alternative sets of positive propositions, one of which ``f`` (NNF) needs.

    A disjunction needs only one of its disjuncts' sets; every other operator
    needs all of its arguments' (so ``G F a | G F b`` gives ``[{a}, {b}]`` and
    a conjunction the unions of one option per conjunct). Only the minimal sets
    are kept; beyond ``cap`` options the union of all (the paper's ``Pi``) is
    returned, so the result is never more than ``cap`` long.
    """
    memo: dict[Formula, list[frozenset[str]]] = {}

    def options(g: Formula) -> list[frozenset[str]]:
        out = memo.get(g)
        if out is not None:
            return out
        if g.op == S.AP:
            out = [frozenset({g.name})]
        elif g.op == S.OR:
            out = _minimal([o for a in g.args for o in options(a)])
        elif g.args and g.op != S.NOT:
            out = [frozenset()]
            for a in g.args:
                out = _minimal([x | y for x in out for y in options(a)])
                if len(out) > cap:
                    break
        else:
            out = [frozenset()]
        if len(out) > cap:
            out = [frozenset(literals(g).positive)]
        memo[g] = out
        return out

    return options(f)


def _minimal(sets: list[frozenset]) -> list[frozenset]:
    """The inclusion-minimal sets of ``sets``, first occurrence order, no repeats."""
    uniq = list(dict.fromkeys(sets))
    by_size = sorted(uniq, key=len)
    sizes = [len(t) for t in by_size]

    def minimal(s: frozenset) -> bool:
        smaller = by_size[:bisect.bisect_left(sizes, len(s))]
        return not any(t < s for t in smaller)

    return [s for s in uniq if minimal(s)]


@dataclass(frozen=True)
class RobotProps:
    """Pi_i (ordered targets, each a set of regions), Pi-bar_i, never-visit regions."""

    targets: tuple[frozenset[Region], ...]
    negative: frozenset[Region]
    avoid: frozenset[Region]


def robot_props(problem: Problem, f: Formula | None = None,
                labels: str = PRUNE_OPTIONS["labels"],
                positive: Iterable[str] | None = None) -> dict[str, RobotProps]:
    """Per robot: Pi_i, Pi-bar_i and never-visit regions of ``phi`` (NNF).

    ``positive`` restricts Pi_i to those propositions (one option of
    :func:`requirement_options`); by default every positive one (the paper's
    Pi_i). Targets keep their first-occurrence order, the start first. A place
    proposition ``i@L`` stands for the disjunction of its regions; with
    ``labels="all"`` each of them becomes a target of its own (as the paper does
    for the disjunction of meeting regions in ``phi_com``), with
    ``labels="nearest"`` the set is one target reached at its nearest region.
    """
    if labels not in LABEL_MODES:
        raise ValueError(f"labels must be one of {LABEL_MODES}, not {labels!r}")
    f = nnf(problem.formula) if f is None else f
    lits = literals(f)
    wanted = None if positive is None else set(positive)
    never = never_visit(f)
    out = {}
    for r in problem.robots:
        wts = problem.wts[r]
        targets: list[frozenset[Region]] = [frozenset({wts.initial})]
        for name in lits.positive:
            regions = _regions(problem, r, name)
            if not regions or (wanted is not None and name not in wanted):
                continue
            if labels == "all":
                targets.extend(frozenset({q}) for q in _in_order(wts, regions))
            else:
                targets.append(frozenset(regions))
        out[r] = RobotProps(
            targets=tuple(dict.fromkeys(targets)),
            negative=_union(_regions(problem, r, n) for n in lits.negative),
            avoid=_union(_regions(problem, r, n) for n in never))
    return out


def _union(sets: Iterable[frozenset]) -> frozenset:
    return frozenset().union(*sets)


def _regions(problem: Problem, robot: str, name: str) -> frozenset[Region]:
    """Regions of ``robot`` where proposition ``name`` holds (empty if not its)."""
    try:
        who, place = split_ap(name)
    except ValueError:
        return frozenset()
    if who != robot or robot not in problem.wts:
        return frozenset()
    return problem.wts[robot].regions_of(place)


def _in_order(wts: WTS, regions: Iterable[Region]) -> list[Region]:
    return sorted(regions, key=wts.index.__getitem__)


# --- shortest paths and the initial reduced wTS ------------------------------


class Graph:
    """What pruning derives from a workspace, built once per workspace (on
    first use) and shared by the robots on it: its moves as a CSR matrix for
    ``scipy.sparse.csgraph``, distances from single sources (cached per set of
    avoided regions), the moves into each region and each region's neighbours.

    Self-loops are dropped (a stay never shortens a path). ``pre[v]`` lists the
    moves into ``v`` as ``(u, cost)`` (indices), for walking shortest paths
    back. ``positive``: every move between two regions costs more than 0, which
    the tie rule of :func:`shortest_path` relies on (see :func:`_corridor`).
    """

    ROW_BUDGET = 1 << 22  # cached distances (floats) per graph: 32 MiB

    def __init__(self, wts: WTS):
        self.wts = wts
        self.n = len(wts.regions)
        self._masked: dict[frozenset, object] = {}
        self._rows: OrderedDict[tuple, np.ndarray] = OrderedDict()
        self._cached = 0
        self._adjacent: dict[Region, tuple[Region, ...]] = {}

    @functools.cached_property
    def _moves(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        index = self.wts.index
        moves = [(index[s], index[d], c) for s, d, c in self.wts.moves if s != d]
        return (np.fromiter((m[0] for m in moves), np.int64, len(moves)),
                np.fromiter((m[1] for m in moves), np.int64, len(moves)),
                np.fromiter((m[2] for m in moves), np.float64, len(moves)))

    @functools.cached_property
    def positive(self) -> bool:
        return bool((self._moves[2] > 0).all())

    @functools.cached_property
    def pre(self) -> list[list[tuple[int, float]]]:
        src, dst, cost = self._moves
        order = np.argsort(dst, kind="stable")
        ends = np.searchsorted(dst[order], np.arange(self.n + 1)).tolist()
        moves = list(zip(src[order].tolist(), cost[order].tolist(), strict=True))
        return [moves[a:b] for a, b in zip(ends, ends[1:], strict=False)]

    @functools.cached_property
    def by_source(self) -> bool:
        """Are the moves listed source by source, in region order (as the
        builders list them)? Then a restriction can walk the kept regions."""
        index = self.wts.index
        src = [index[m[0]] for m in self.wts.moves]
        return all(a <= b for a, b in zip(src, src[1:], strict=False))

    def adjacent(self, q: Region) -> tuple[Region, ...]:
        """:func:`neighbours`, remembered."""
        out = self._adjacent.get(q)
        if out is None:
            out = self._adjacent[q] = tuple(neighbours(self.wts, q))
        return out

    def matrix(self, avoid: frozenset[int]):
        """The CSR matrix without the moves into ``avoid`` (region indices)."""
        m = self._masked.get(avoid)
        if m is None:
            src, dst, cost = self._moves
            ok = ~np.isin(dst, np.fromiter(avoid, np.int64, len(avoid)))
            m = _sparse().csr_matrix((cost[ok], (src[ok], dst[ok])),
                                     shape=(self.n, self.n))
            if len(self._masked) >= 16:
                self._masked.pop(next(iter(self._masked)))
            self._masked[avoid] = m
        return m

    def rows(self, sources: Sequence[int], avoid: frozenset[int]) -> list[np.ndarray]:
        """Distances from each of ``sources`` (cost 0 there), one scipy run for
        those not cached."""
        todo = list(dict.fromkeys(s for s in sources if (avoid, s) not in self._rows))
        if todo:
            found = _sparse().csgraph.dijkstra(self.matrix(avoid), indices=todo)
            for s, row in zip(todo, np.atleast_2d(found), strict=True):
                self._keep((avoid, s), row)
        out = []
        for s in sources:
            self._rows.move_to_end((avoid, s))
            out.append(self._rows[(avoid, s)])
        return out

    def _keep(self, key: tuple, row: np.ndarray) -> None:
        self._rows[key] = row
        self._cached += len(row)
        while self._cached > self.ROW_BUDGET and len(self._rows) > 1:
            _, old = self._rows.popitem(last=False)
            self._cached -= len(old)

    def distances(self, sources: Mapping[int, float], avoid: frozenset[int]
                  ) -> np.ndarray:
        """Cheapest cost to every region from ``sources`` (index -> initial cost)."""
        if len(sources) == 1 and next(iter(sources.values())) == 0:
            return self.rows(list(sources), avoid)[0]
        if all(c == 0 for c in sources.values()):
            return _sparse().csgraph.dijkstra(self.matrix(avoid),
                                              indices=list(sources), min_only=True)
        # initial costs: one more region, ahead of the sources, that moves to
        # each at its cost (the sums are those of a search seeded with them)
        m = self.matrix(avoid).tocoo()
        extra = list(sources)
        rows = np.concatenate([m.row, np.full(len(extra), self.n)])
        cols = np.concatenate([m.col, np.array(extra, dtype=np.int64)])
        data = np.concatenate([m.data, np.array([float(sources[q]) for q in extra])])
        big = _sparse().csr_matrix((data, (rows, cols)), shape=(self.n + 1, self.n + 1))
        return _sparse().csgraph.dijkstra(big, indices=[self.n])[0, :self.n]


_GRAPHS: OrderedDict[tuple[int, int], tuple[WTS, Graph]] = OrderedDict()
MAX_GRAPHS = 8


def graph_of(wts: WTS) -> Graph:
    """The :class:`Graph` of ``wts``, shared by the wTSs that share its moves
    (robots on one workspace, :func:`~ltlsym.model.builders.with_initial`)."""
    key = (id(wts.regions), id(wts.moves))
    hit = _GRAPHS.get(key)
    if hit is not None and hit[0].regions is wts.regions and hit[0].moves is wts.moves:
        _GRAPHS.move_to_end(key)
        return hit[1]
    g = Graph(wts)
    _GRAPHS[key] = (wts, g)
    while len(_GRAPHS) > MAX_GRAPHS:
        _GRAPHS.popitem(last=False)
    return g


def release_graphs() -> None:
    """Let go of every cached :class:`Graph` (a solve's pruning is over)."""
    _GRAPHS.clear()


def restrict(problem: Problem, domains: Mapping[str, Iterable[Region]]) -> Problem:
    """``problem.restrict(domains)``, each wTS by :func:`restrict_wts`."""
    wts = {r: restrict_wts(w, domains[r]) if r in domains else w
           for r, w in problem.wts.items()}
    return dataclasses.replace(problem, wts=wts)


def restrict_wts(wts: WTS, keep: Iterable[Region]) -> WTS:
    """``wts.restrict(keep)``, walking only the kept regions' moves when the
    moves are listed source by source (a workspace of a thousand regions and
    a hundred robots: each growth step restricts every robot's wTS)."""
    keep = set(keep)
    if not graph_of(wts).by_source:
        return wts.restrict(keep)
    if wts.initial not in keep:
        raise ValueError("a restriction must keep the initial region")
    index = wts.index
    regions = tuple(sorted((q for q in keep if q in index), key=index.__getitem__))
    moves = tuple((q, d, c) for q in regions for d, c in wts.post(q) if d in keep)
    return WTS(regions, wts.initial, moves,
               {q: ls for q, ls in wts.labels.items() if q in keep}, wts.layout)


def shortest_path(wts: WTS, sources: Mapping[Region, float], targets: frozenset,
                  avoid: frozenset = frozenset(), kept: frozenset = frozenset(),
                  limits: Limits | None = None) -> tuple[list[Region], float] | None:
    """Cheapest path from ``sources`` (region -> initial cost) to the nearest target.

    Never enters ``avoid``. Among paths of equal cost the one entering fewest
    regions outside ``kept`` wins (then the lower region index), so consecutive
    paths share regions and ``|Q~_i|`` stays small. Returns ``(path, cost)``.

    The costs come from one ``scipy.sparse.csgraph`` Dijkstra (cached per
    source); the tie rule is then resolved on the moves of cheapest paths
    only (:func:`_corridor`), with the very choices of a lexicographic Dijkstra
    on ``(cost, new regions)``. Zero-cost moves between regions make that rule
    depend on the order of the search: there the lexicographic Dijkstra runs
    as it is (:func:`lexicographic_path`).
    """
    g = graph_of(wts)
    if not g.positive:
        return lexicographic_path(wts, sources, targets, avoid, kept, limits)
    index = wts.index
    avoid_i = frozenset(index[q] for q in avoid if q in index)
    seeds = {index[q]: c for q, c in sources.items()}
    if not seeds:
        return None
    dist = g.distances(seeds, avoid_i)
    ends = [index[t] for t in targets if t in index]
    best = float(min((dist[t] for t in ends), default=math.inf))
    if best == math.inf:
        return None
    tied = [t for t in ends if dist[t] == best]
    kept_i = {index[q] for q in kept if q in index}
    path = _corridor(g, dist, seeds, tied, kept_i, Ticker(limits, 1024))
    if path is None:  # a cost too small to change a sum: order-dependent ties
        return lexicographic_path(wts, sources, targets, avoid, kept, limits)
    regions = wts.regions
    return [regions[k] for k in path], best


def _corridor(g: Graph, dist: np.ndarray, seeds: Mapping[int, float],
              tied: list[int], kept: set[int], tick: Ticker) -> list[int] | None:
    """The path a lexicographic Dijkstra on ``(cost, new regions)`` returns,
    found on the moves of cheapest paths into the targets ``tied`` alone.

    With positive moves such a search settles regions in the order of
    ``(cost, new, index)``; a region's parent is the first settled one that
    reaches it at its best ``(cost, new)``, a seed being its own (pushed
    first) when its initial cost is already the best. So: walk the tight moves
    (``dist[u] + c == dist[v]``, the same float sum) back from the targets,
    count new regions forward in cost order, and take per region the tight
    parent of fewest new regions, then least ``(cost, index)``; the target is
    the one of fewest new regions, then least index. ``None`` when a tight
    move adds nothing to the sum (a cost below the rounding of the other):
    then that order is not the cost order.
    """
    if g.n > SMALL_GRAPH:
        return _corridor_arrays(g, dist, seeds, tied, kept)
    pre = g.pre
    dist = dist.tolist()  # Python floats: the same sums, faster to read one by one
    own: set[int] = set()       # seeds whose initial cost is their best
    parents: dict[int, list[int]] = {}
    stack = list(dict.fromkeys(tied))
    seen = set(stack)
    while stack:
        v = stack.pop()
        tick()
        dv = dist[v]
        if seeds.get(v, math.inf) == dv:
            own.add(v)
            continue
        ps = [u for u, c in pre[v] if dist[u] + c == dv]
        if any(dist[u] == dv for u in ps):
            return None
        parents[v] = ps
        for u in ps:
            if u not in seen:
                seen.add(u)
                stack.append(u)
    new: dict[int, int] = {}
    parent: dict[int, int | None] = {}
    for v in sorted(seen, key=lambda v: dist[v]):
        fresh = 0 if v in kept else 1
        if v in own:
            new[v], parent[v] = fresh, None
            continue
        u = min(parents[v], key=lambda u: (new[u], dist[u], u))
        new[v], parent[v] = new[u] + fresh, u
    end = min(tied, key=lambda t: (new[t], t))
    path = [end]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    return path[::-1]


SMALL_GRAPH = 8192
"""Regions up to which :func:`_corridor` walks in Python; beyond, in arrays
(the cheapest paths of a uniform grid cover a whole rectangle)."""


def _corridor_arrays(g: Graph, dist: np.ndarray, seeds: Mapping[int, float],
                     tied: list[int], kept: set[int]) -> list[int] | None:
    """:func:`_corridor` on whole arrays: the tight moves, the regions that
    reach the targets along them (a breadth-first search), the fewest new
    regions (a Dijkstra of 0/1 steps over those moves) and each region's
    parent, all in numpy and scipy."""
    n = g.n
    src, dst, cost = g._moves
    own = np.zeros(n, dtype=bool)
    for v, c in seeds.items():
        own[v] = c == dist[v]
    finite = np.isfinite(dist)
    tight = finite[src] & finite[dst] & (dist[src] + cost == dist[dst]) & ~own[dst]
    if (tight & (dist[src] == dist[dst])).any():
        return None
    ts, td = src[tight], dst[tight]
    hub = np.array([n] * len(tied), dtype=np.int64)
    back = _sparse().csr_matrix((np.ones(len(ts) + len(tied)),
                       (np.concatenate([td, hub]), np.concatenate([ts, tied]))),
                      shape=(n + 1, n + 1))
    inside = np.zeros(n + 1, dtype=bool)
    reached = _sparse().csgraph.breadth_first_order(back, n,
                                                    return_predecessors=False)
    inside[reached] = True
    keep = inside[td]
    ts, td = ts[keep], td[keep]
    fresh = np.ones(n, dtype=np.float64)
    fresh[list(kept)] = 0
    starts = np.flatnonzero(own & inside[:n])
    step = _sparse().csr_matrix((np.concatenate([fresh[td], fresh[starts]]),
                       (np.concatenate([ts, np.full(len(starts), n)]),
                        np.concatenate([td, starts]))), shape=(n + 1, n + 1))
    new = _sparse().csgraph.dijkstra(step, indices=[n])[0, :n]
    ok = new[ts] + fresh[td] == new[td]
    ts, td = ts[ok], td[ok]
    order = np.lexsort((ts, dist[ts], td))  # by region, then (cost, index) of parent
    first = np.unique(td[order], return_index=True)[1]
    parent = np.full(n, -1, dtype=np.int64)
    parent[td[order][first]] = ts[order][first]
    end = min(tied, key=lambda t: (new[t], t))
    path = [end]
    while parent[path[-1]] >= 0:
        path.append(int(parent[path[-1]]))
    return path[::-1]


def lexicographic_path(wts: WTS, sources: Mapping[Region, float],
                       targets: frozenset, avoid: frozenset = frozenset(),
                       kept: frozenset = frozenset(), limits: Limits | None = None
                       ) -> tuple[list[Region], float] | None:
    """:func:`shortest_path` by a Dijkstra on ``(cost, new regions, index)`` in
    Python: the reference, and the search for zero-cost moves."""
    check = Ticker(limits, 1024)
    index = wts.index
    heap: list = []
    tick = itertools.count()  # keeps heap entries comparable (regions may not be)
    for q, c in sources.items():
        key = (c, 0 if q in kept else 1, index[q])
        heapq.heappush(heap, (key, next(tick), q, None))
    parent: dict[Region, Region | None] = {}
    while heap:
        key, _, q, prev = heapq.heappop(heap)
        check()
        if q in parent:
            continue
        parent[q] = prev
        if q in targets:
            path = [q]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            return path[::-1], key[0]
        for q2, c in wts.post(q):
            if q2 in parent or q2 in avoid:
                continue
            nkey = (key[0] + c, key[1] + (0 if q2 in kept else 1), index[q2])
            heapq.heappush(heap, (nkey, next(tick), q2, q))
    return None


@dataclass
class Chain:
    """Regions kept so far (in the order they were added) and the paths' cost."""

    regions: list[Region]
    cost: float = 0

    @property
    def kept(self) -> frozenset[Region]:
        return frozenset(self.regions)

    def add(self, path: Iterable[Region]) -> None:
        seen = set(self.regions)
        for q in path:
            if q not in seen:
                seen.add(q)
                self.regions.append(q)


def chain_domain(wts: WTS, targets: Sequence[frozenset], avoid: frozenset,
                 limits: Limits | None = None) -> Chain:
    """``Q~_i``: shortest paths between consecutive targets, the first the start.

    A target unreachable from the previous one is reached from any kept region,
    and skipped when unreachable from all (the robot can never be there). The
    last target is joined back to the first one after the start when the kept
    regions do not already lead there, so the suffix has a cycle to run on.
    """
    start = wts.initial
    chain = Chain([start])
    here, reached = start, []
    for target in targets[1:]:
        step = shortest_path(wts, {here: 0}, target, avoid, chain.kept, limits)
        if step is None:
            step = shortest_path(wts, dict.fromkeys(chain.regions, 0), target, avoid,
                                 chain.kept, limits)
        if step is None:
            continue
        path, cost = step
        chain.add(path)
        chain.cost += cost
        here = path[-1]
        reached.append(here)
    if reached and not _cycle_within(wts, reached[-1], reached[0], chain.kept):
        sources = {q: c for q, c in wts.post(reached[-1]) if q not in avoid}
        step = shortest_path(wts, sources, frozenset({reached[0]}), avoid, chain.kept,
                             limits)
        if step is not None:
            chain.add(step[0])
            chain.cost += step[1]
    return chain


def _cycle_within(wts: WTS, src: Region, dst: Region, keep: frozenset) -> bool:
    """Is there a path of >= 1 move from ``src`` to ``dst`` inside ``keep``?"""
    frontier = [q for q, _ in wts.post(src) if q in keep]
    seen = set(frontier)
    while frontier:
        q = frontier.pop()
        if q == dst:
            return True
        for q2, _ in wts.post(q):
            if q2 in keep and q2 not in seen:
                seen.add(q2)
                frontier.append(q2)
    return False


def initial_domain(wts: WTS, props: RobotProps, order: str = PRUNE_OPTIONS["order"],
                   limits: Limits | None = None) -> list[Region]:
    """The initial ``Q~_i`` (footnote 2: targets as given, or ordered to minimise it).

    ``order="min"`` tries every order of the targets after the start when that
    is cheap (``EXHAUSTIVE_ORDER_BUDGET``) and otherwise adds, greedily, the
    target whose path adds fewest regions; ties go to the lower path cost, then
    to the given order.
    """
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, not {order!r}")
    targets, avoid = props.targets, props.avoid
    prefetch(wts, targets, avoid, limits)
    if order == "given" or len(targets) <= 2:
        return chain_domain(wts, targets, avoid, limits).regions
    rest = targets[1:]
    work = math.factorial(len(rest)) * len(rest) * max(1, len(wts))
    if work <= EXHAUSTIVE_ORDER_BUDGET:
        candidates = (chain_domain(wts, (targets[0], *p), avoid, limits)
                      for p in itertools.permutations(rest))
        return min(candidates, key=lambda c: (len(c.regions), c.cost)).regions
    return _greedy_order(wts, targets, avoid, limits).regions


def prefetch(wts: WTS, targets: Sequence[frozenset], avoid: frozenset,
             limits: Limits | None = None) -> None:
    """Distances from the start and from every one-region target, in one
    multi-source run (a few, if many): every path between targets starts at
    one of them."""
    g = graph_of(wts)
    if not g.positive:
        return
    index = wts.index
    sources = [index[wts.initial]] + [index[q] for t in targets if len(t) == 1
                                      for q in t if q in index]
    avoid_i = frozenset(index[q] for q in avoid if q in index)
    step = max(1, min(len(sources), g.ROW_BUDGET // (4 * max(1, g.n))))
    for k in range(0, len(sources), step):
        if limits is not None:
            limits.check()
        g.rows(sources[k:k + step], avoid_i)


def _greedy_order(wts: WTS, targets: Sequence[frozenset], avoid: frozenset,
                  limits: Limits | None = None) -> Chain:
    chosen = [targets[0]]
    rest = list(targets[1:])
    while rest:
        def score(k):
            c = chain_domain(wts, (*chosen, rest[k]), avoid, limits)
            return (len(c.regions), c.cost, k)
        k = min(range(len(rest)), key=score)
        chosen.append(rest.pop(k))
    return chain_domain(wts, chosen, avoid, limits)


# --- Algorithm 1: the growth loop -------------------------------------------


def neighbours(wts: WTS, q: Region) -> list[Region]:
    """Neighbours of ``q`` in the graph ``G_i`` (moves either way, no self-loop)."""
    out = dict.fromkeys(d for d, _ in wts.post(q))
    out.update(dict.fromkeys(s for s, _ in wts.pre(q)))
    out.pop(q, None)
    return list(out)


def hop_distances(wts: WTS, src: Region) -> dict[Region, int]:
    """Hop distance from ``src`` to every region of its (weak) component of ``G_i``."""
    ball = Ball(wts, src)
    ball.grow_to(len(wts))
    return ball.dist


class Ball:
    """Hop distances from a seed in ``G_i``, found layer by layer as far as asked
    (the n-hop neighbourhoods of Algorithm 1 are small while ``n`` is)."""

    def __init__(self, wts: WTS, seed: Region, adjacent=None, limits=None):
        self.wts = wts
        self.adjacent = adjacent or (lambda q: neighbours(wts, q))
        self.dist: dict[Region, int] = {seed: 0}
        self.layers: list[list[Region]] = [[seed]]
        self.tick = Ticker(limits, 256)

    @property
    def complete(self) -> bool:
        """Every region of the seed's component is in :attr:`dist`."""
        return not self.layers[-1]

    @property
    def radius(self) -> int:
        return len(self.layers) - 1

    def grow_to(self, n: int) -> None:
        """Find every region within ``n`` hops."""
        while self.radius < n and not self.complete:
            nxt = []
            d = len(self.layers)
            for q in self.layers[-1]:
                self.tick()
                for q2 in self.adjacent(q):
                    if q2 not in self.dist:
                        self.dist[q2] = d
                        nxt.append(q2)
            self.layers.append(nxt)

    def within(self, n: int) -> int:
        """How many regions lie within ``n`` hops (as far as found)."""
        return sum(len(layer) for layer in self.layers[:n + 1])

    def regions(self, n: int):
        return (q for layer in self.layers[:n + 1] for q in layer)


def seed_set(domain: Sequence[Region], negative: frozenset) -> list[Region]:
    """``S_i`` (lines 1-5): kept regions labelled by a negated proposition, else all."""
    hit = [q for q in domain if q in negative]
    return hit if hit else list(domain)


def _degree(wts: WTS, q: Region) -> int:
    return len(graph_of(wts).adjacent(q))


def _added_weight(wts: WTS, q: Region, domain: set) -> float:
    """Sum of the costs of the moves that adding ``q`` brings into ``->~_i``."""
    out = sum(c for d, c in wts.post(q) if d in domain or d == q)
    return out + sum(c for s, c in wts.pre(q) if s in domain)


def choose(rule: str, wts: WTS, candidates: list[Region], domain: set,
           rng: random.Random) -> Region:
    """The region Algorithm 1 adds among ``candidates`` (given closest first)."""
    if rule == "random":
        return rng.choice(candidates)
    rank = {q: k for k, q in enumerate(candidates)}
    if rule == "lowest_degree":
        return min(candidates, key=lambda q: (_degree(wts, q), rank[q]))
    if rule == "highest_degree":
        return min(candidates, key=lambda q: (-_degree(wts, q), rank[q]))
    if rule == "least_weight":
        return min(candidates, key=lambda q: (_added_weight(wts, q, domain), rank[q]))
    raise ValueError(f"choice must be one of {CHOICES}, not {rule!r}")


@dataclass
class Growth:
    """One robot's state in Algorithm 1: ``Q~_i``, ``S_i``, ``k`` and ``n``.

    Kept incrementally: the frontier (regions not kept that touch ``Q~_i``) and,
    per seed, its hop distances only as far as ``n`` has reached (a
    :class:`Ball`); so a step costs about the frontier, not ``|Q_i|``.
    """

    wts: WTS
    domain: list[Region]
    seeds: list[Region]
    k: int = 0
    n: int = 1
    limits: Limits | None = None
    added: int = field(init=False, default=0)

    def __post_init__(self):
        self._set = set(self.domain)
        self._graph = graph_of(self.wts)
        self._balls: dict[Region, Ball] = {}
        self._spent: set[Region] = set()  # seeds whose whole component is kept
        self._frontier: set[Region] = set()
        tick = Ticker(self.limits, 256)
        for q in self.domain:
            tick()
            self._frontier.update(p for p in self.adjacent(q) if p not in self._set)

    def adjacent(self, q: Region) -> tuple[Region, ...]:
        """:func:`neighbours`, remembered (for every robot on the workspace)."""
        return self._graph.adjacent(q)

    @property
    def exhausted(self) -> bool:
        """``Q~_i = Q_i``: nothing left to add."""
        return len(self._set) == len(self.wts)

    def grow(self, rule: str, rng: random.Random) -> Region | None:
        """Lines 9, 12-15: add one region from the n-hop neighbourhood of ``S_i(k)``.

        Candidates are the regions of the ball not yet kept that touch ``Q~_i``
        (there is one whenever the ball sticks out of ``Q~_i``, and a region
        cut off from ``Q~_i`` would not help yet). When every neighbourhood is
        exhausted the robot keeps its full wTS and ``None`` is returned.
        """
        if self.exhausted:
            return None
        while self._frontier and len(self._spent) < len(set(self.seeds)):
            seed = self.seeds[self.k]
            candidates = self._candidates(seed)
            self.k += 1
            if self.k >= len(self.seeds):
                self.k, self.n = 0, self.n + 1
            if candidates:
                q = choose(rule, self.wts, candidates, self._set, rng)
                self._take([q])
                return q
        self.fill()
        return None

    def _candidates(self, seed: Region) -> list[Region]:
        """Frontier regions within ``n`` hops of ``seed``, nearest first."""
        ball = self._balls.get(seed)
        if ball is None:
            ball = self._balls[seed] = Ball(self.wts, seed, self.adjacent,
                                            self.limits)
        ball.grow_to(self.n)
        if ball.within(self.n) < len(self._frontier):
            found = [q for q in ball.regions(self.n) if q in self._frontier]
        else:
            far = self.n + 1
            found = [q for q in self._frontier if ball.dist.get(q, far) <= self.n]
        if not found and ball.complete:
            self._spent.add(seed)
        index = self.wts.index
        return sorted(found, key=lambda q: (ball.dist[q], index[q]))

    def fill(self) -> None:
        """``Q~_i := Q_i``."""
        self._take([q for q in self.wts.regions if q not in self._set])

    def _take(self, regions: Iterable[Region]) -> None:
        regions = list(regions)
        for q in regions:
            self._set.add(q)
            self.domain.append(q)
            self.added += 1
            self._frontier.discard(q)
        if len(self._set) == len(self.wts):
            self._frontier.clear()
            return
        for q in regions:
            self._frontier.update(p for p in self.adjacent(q) if p not in self._set)


# --- the pruned planner ------------------------------------------------------


def initial_domains(problem: Problem, *, order: str = PRUNE_OPTIONS["order"],
                    labels: str = PRUNE_OPTIONS["labels"],
                    disjuncts: str = PRUNE_OPTIONS["disjuncts"],
                    f: Formula | None = None,
                    limits: Limits | None = None) -> list[dict[str, list[Region]]]:
    """The initial reduced wTSs to try, in turn, before Algorithm 1 grows them.

    ``disjuncts="all"``: the paper's construction from every positive
    proposition. ``"choose"``: first the option of :func:`requirement_options`
    whose reduced product is smallest (one meeting region of ``phi_com``
    rather than all of them), then its union with the paper's construction.
    Every later candidate contains the earlier ones.
    """
    if disjuncts not in DISJUNCTS:
        raise ValueError(f"disjuncts must be one of {DISJUNCTS}, not {disjuncts!r}")
    f = nnf(problem.formula) if f is None else f

    def domains(positive, how=order):
        props = robot_props(problem, f, labels, positive)
        progress = Progress(log, "prune: shortest paths", len(problem.robots), limits,
                            unit="robots")
        out = {}
        for k, r in enumerate(problem.robots):
            progress(k, f"robot {r}")
            out[r] = initial_domain(problem.wts[r], props[r], how, limits)
        return out

    paper = domains(None)
    if disjuncts == "all":
        return [paper]
    options = requirement_options(f)
    if len(options) <= 1:
        return [paper]
    # many options are ranked by their (cheap) given-order domains
    how = order if len(options) <= MAX_OPTIONS_ORDERED else "given"
    tried = [domains(o, how) for o in options]
    k = min(range(len(options)),
            key=lambda j: (_nominal(tried[j]), sum(map(len, tried[j].values())), j))
    best = tried[k] if how == order else domains(options[k])
    merged = {r: list(dict.fromkeys(best[r] + paper[r])) for r in problem.robots}
    return [best, merged] if merged != best else [best]


def _nominal(domains: Mapping[str, Sequence]) -> int:
    return math.prod(len(d) for d in domains.values())


@dataclass
class Reduction:
    """The outcome of Algorithm 1: final ``Q~_i`` per robot and loop statistics.

    ``stage`` is the number of initial candidates tried (1 or 2), ``iterations``
    the growth steps taken after the last one.
    """

    domains: dict[str, list[Region]]
    initial_sizes: dict[str, int]
    iterations: int
    nonempty: bool
    reachable: int | None = None
    stage: int = 1
    full_check: str | None = None


Oracle = Callable[[Problem], tuple[bool, "int | None"]]


def grow_domains(problem: Problem, objective, oracle: Oracle, *,
           choice: str = PRUNE_OPTIONS["choice"],
           order: str = PRUNE_OPTIONS["order"], seed: int = PRUNE_OPTIONS["seed"],
           labels: str = PRUNE_OPTIONS["labels"],
           disjuncts: str = PRUNE_OPTIONS["disjuncts"], limits=None,
           full_oracle: Callable[[], bool | None] | None = None) -> Reduction:
    """Algorithm 1: grow the reduced wTSs until ``oracle`` finds the product non-empty.

    ``oracle(reduced_problem) -> (non_empty, reachable_states or None)``. The
    candidates of :func:`initial_domains` are tried in turn, then the last one
    grows. Ends non-empty, or empty with every robot's wTS full (then the full
    product is empty too: Prop. 4.4).

    ``full_oracle() -> True | False | None`` (unknown), asked once when the
    first growth step has not helped, cuts the loop short on an empty full
    product: the loop would end there anyway (Prop. 4.4), after up to
    ``|Q_i| - |Q~_i|`` more emptiness checks of ever larger products.
    """
    if choice not in CHOICES:
        raise ValueError(f"choice must be one of {CHOICES}, not {choice!r}")
    with phase(log, "prune: initial reduced wTSs", f"{len(problem.robots)} robots"):
        candidates = initial_domains(problem, order=order, labels=labels,
                                     disjuncts=disjuncts, limits=limits)
    stage = 0
    sizes = {r: len(d) for r, d in candidates[0].items()}
    for domains in candidates[:-1]:
        stage += 1
        log.info("prune: candidate %d: %s", stage, _describe(domains))
        nonempty, reachable = oracle(restrict(problem, domains))
        if nonempty:
            return Reduction(domains, sizes, 0, True, reachable, stage)
    stage += 1
    negative = robot_props(problem, labels=labels)
    growth = {}
    for r, d in candidates[-1].items():
        if limits is not None:
            limits.check()
        growth[r] = Growth(problem.wts[r], list(d), seed_set(d, negative[r].negative),
                           limits=limits)
    iterations = 0
    rng = random.Random(seed)
    full_check = None
    while True:
        if limits is not None:
            limits.check()
        domains = {r: g.domain for r, g in growth.items()}
        log.info("prune: %s: %s", f"iteration {iterations}" if iterations
                 else f"candidate {stage}", _describe(domains))
        reduced = restrict(problem, domains)
        nonempty, reachable = oracle(reduced)
        if nonempty:
            break
        if iterations == 1 and full_oracle is not None and full_check is None:
            log.info("prune: emptiness of the full model")
            answer = full_oracle()
            full_check = {True: "non-empty", False: "empty", None: "unknown"}[answer]
            if answer is False:
                for g in growth.values():
                    g.fill()
                reachable = None
                break
        before = sum(len(g.domain) for g in growth.values())
        for g in growth.values():
            if limits is not None:
                limits.check()
            g.grow(choice, rng)
        if sum(len(g.domain) for g in growth.values()) == before:
            break  # every wTS is full: the full product is empty too
        iterations += 1
    return Reduction({r: list(g.domain) for r, g in growth.items()}, sizes,
                     iterations, nonempty, reachable, stage, full_check)


def _describe(domains: Mapping[str, Sequence]) -> str:
    """``"594 regions kept in all, nominal 2.1e71 joint states"``."""
    return (f"{sum(map(len, domains.values()))} regions kept in all, nominal "
            f"{count_text(_nominal(domains))} joint states")


class EngineDisagreement(AssertionError):
    """An engine's ``nonempty`` and its ``solve`` disagree on one problem: a bug."""


def solve_pruned(problem: Problem, objective, engine, *, alpha, limits,
                 choice: str = PRUNE_OPTIONS["choice"],
                 order: str = PRUNE_OPTIONS["order"],
                 seed: int = PRUNE_OPTIONS["seed"],
                 labels: str = PRUNE_OPTIONS["labels"],
                 disjuncts: str = PRUNE_OPTIONS["disjuncts"],
                 full_check: bool = PRUNE_OPTIONS["full_check"], **options) -> Outcome:
    """Algorithm 1 with ``engine.nonempty``, then ``engine.solve`` once on the
    final reduced problem.

    The plan (if any) is optimal over the pruned model and, by trace inclusion,
    a plan of the full ``problem``. With ``full_check`` the full product's
    emptiness is asked once (one ``engine.nonempty`` call) when the first growth
    step has not helped, so that a problem without plan is not grown region by
    region. Raises :class:`EngineDisagreement` when ``solve`` finds no plan on
    a model ``nonempty`` called non-empty (or the reverse).
    """
    started = time.perf_counter()

    def oracle(reduced):
        return engine.nonempty(reduced, objective, limits=limits, **options)

    def full_oracle():
        return oracle(problem)[0]

    try:
        with phase(log, "prune", f"{len(problem.robots)} robots, "
                                 f"{sum(map(len, problem.wts.values()))} regions"):
            red = grow_domains(problem, objective, oracle, choice=choice, order=order,
                               seed=seed, labels=labels, disjuncts=disjuncts,
                               limits=limits,
                               full_oracle=full_oracle if full_check else None)
            reduced = restrict(problem, red.domains)
    except MemoryError:  # the engines' own are theirs to report
        raise out_of_memory(limits) from None
    finally:
        release_graphs()  # the engine's memory, from here on
    prune_s = time.perf_counter() - started
    t0 = time.perf_counter()
    name = getattr(engine, "NAME", getattr(engine, "__name__", "engine"))
    with phase(log, "solve", f"{name} engine, reduced model, {_describe(red.domains)}"):
        outcome = engine.solve(reduced, objective, alpha=alpha, limits=limits,
                               **options)
    if (outcome.plan is not None) != red.nonempty:
        raise EngineDisagreement(
            f"{getattr(engine, '__name__', engine)}: nonempty() says "
            f"{'non-empty' if red.nonempty else 'empty'} but solve() "
            f"{'found a plan' if outcome.plan is not None else 'found none'} "
            f"on the reduced model {_sizes(red)}")
    stats = {k: v for k, v in outcome.stats.items() if k != "product_states"}
    stats.update(_prune_stats(problem, objective, red, choice, order))
    stats["seconds_prune"] = prune_s
    stats["seconds_final_solve"] = time.perf_counter() - t0
    return Outcome(outcome.plan, stats, outcome.lower_bound)


def _sizes(red: Reduction) -> dict[str, int]:
    return {r: len(d) for r, d in red.domains.items()}


def _prune_stats(problem: Problem, objective, red: Reduction, choice: str,
                 order: str) -> dict:
    sizes = _sizes(red)
    nominal = math.prod(sizes.values()) * objective.nba.num_states
    return {"reduced_regions": sizes,
            "initial_reduced_regions": dict(red.initial_sizes),
            "prune_iterations": red.iterations,
            "prune_stage": red.stage,
            "prune_full_check": red.full_check,
            "reduced_product_states": nominal,
            "prune_choice": choice, "prune_order": order}
