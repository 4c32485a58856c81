"""The exact minimal-cost plan over an explicit product (docs/optimality.md).

A plan is a team lasso ``u v^omega`` on which ``phi`` holds; its cost is
``c(u) + alpha * c(v)`` for one turn of the team's cycle ``v``, however many
turns the automaton needs. So the cycle is searched over the **team**, not over
the product, carrying the automaton's transfer profile of the cycle walked so
far (:mod:`ltlsym.transfer`) and the objective's marks; closing the cycle is
accepting when the marks meet the acceptance condition and the profile accepts
from ``q0``, the automaton state the prefix reached where it joins the cycle.

Every accepted cycle visits the states of each *required* mark (one that every
acceptance term needs). When there is one, the search freezes the cycle at
such a state ``w`` of the rarest required mark (few of them: a meeting of the
whole team, say), walks from ``w`` in phase 1 to the state ``v`` where the
prefix joins (paying ``d(v, q0)``, the prefix cost from a Dijkstra over the
product, there), and back to ``w`` in phase 2. The cycle seen from ``v`` is the
phase-2 walk then the phase-1 walk, so its profile is theirs composed.
Without a required mark the cycle is frozen at ``v`` itself (the
liveness-to-safety construction), seeded at cost ``d(v, q0)``.

Moves cost ``alpha * w``. The search is A* with the robots' own shortest-path
bounds (each robot's prefix from its start and its return to its region of the
frozen state, through the regions where the required marks not yet set can be
set): the first bound that reaches the best closed lasso ends it, ties on
``J`` going to the cheaper cycle. Among entries equal on both, those past
the join (phase 2) go first, the newest first: on zero-cost moves every bound
is 0, and breadth first the search would pop the whole plateau before it
closed a cycle. Only joint states of the product's fair cores lie on accepted
cycles, and only fair states (those reaching a core) can be entries.
"""

from __future__ import annotations

import hashlib
import heapq
import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from ..limits import NO_LIMITS, Limits
from ..model.costs import slack
from ..objective import Objective
from ..transfer import Profiles
from .product import Product, compile_state, joint_post

CHECK_EVERY = 4096
DETOUR_REGIONS = 2000  # robots with more regions get no detour bounds (n^2 memory)
TEAM_TABLES = 64  # frozen states up to this many get team-level distance tables
MOVES_KEPT = 1 << 19  # moves kept with their bounds (5 numbers each: 20 MB)


def graph(prod: Product, reverse: bool = False) -> csr_matrix:
    """The product as a sparse matrix (explicit zeros are zero-cost edges)."""
    n = prod.num_states
    g = csr_matrix((prod.cost, prod.succ, prod.indptr), shape=(n, n))
    return g.T.tocsr() if reverse else g


def shortest_from(g: csr_matrix, sources) -> tuple[np.ndarray, np.ndarray]:
    """Multi-source Dijkstra: distances and predecessors (-9999 at sources)."""
    sources = np.asarray(sources, dtype=np.int64)
    if not len(sources):
        n = g.shape[0]
        return np.full(n, np.inf), np.full(n, -9999, dtype=np.int64)
    dist, pred, _ = dijkstra(g, directed=True, indices=sources, min_only=True,
                             return_predecessors=True)
    return dist, pred.astype(np.int64)


def path_to(pred: np.ndarray, target: int) -> list[int]:
    """The states of a shortest path ending at ``target``, from its source."""
    out = [int(target)]
    while pred[out[-1]] >= 0:
        out.append(int(pred[out[-1]]))
    return out[::-1]


# -- the letters of product states ------------------------------------------------

def mark_bits(objective: Objective, masks: np.ndarray, bit: dict[str, int],
              words: int) -> np.ndarray:
    """Per letter (row of ``masks``), the bitmask of the marks it sets (Python
    integers beyond 62 marks, so that no bit is lost)."""
    wide = len(objective.marks) > 62
    out = np.zeros(len(masks), dtype=object if wide else np.int64)
    for j, t in enumerate(objective.marks):
        hit = compile_state(t, bit, words)(masks)
        out |= hit.astype(object if wide else np.int64) << j
    return out


# -- fair cores --------------------------------------------------------------------

@dataclass
class Fair:
    """``core``: product states on a cycle meeting the acceptance condition
    (its marks, and the automaton's accepting states); ``fair``: states that
    reach a core state; ``sccs`` / ``cores``: strong components and good ones."""

    core: np.ndarray
    fair: np.ndarray
    sccs: int
    cores: int


def fair_cores(prod: Product, g: csr_matrix, marks: np.ndarray,
               objective: Objective) -> Fair:
    """Emerson–Lei by strong components, one acceptance term at a time: inside
    the states that set none of the term's ``avoid`` marks, a non-trivial
    component with an accepting automaton state and a state for every ``need``
    mark is a core."""
    n = prod.num_states
    core = np.zeros(n, dtype=bool)
    sccs = cores = 0
    src = prod.src()
    for need, avoid in objective.acceptance:
        allowed = (marks & avoid) == 0
        keep = allowed[src] & allowed[prod.succ]
        sub = csr_matrix((np.ones(int(keep.sum())), (src[keep], prod.succ[keep])),
                         shape=(n, n))
        count, comp = connected_components(sub, directed=True, connection="strong")
        sccs += count
        good = _good_components(comp, count, allowed, keep, src, prod, marks, need)
        cores += int(good.sum())
        core |= good[comp] & allowed
    reach, _ = shortest_from(graph(prod, reverse=True), np.flatnonzero(core))
    return Fair(core, np.isfinite(reach), sccs, cores)


def _good_components(comp, count, allowed, keep, src, prod, marks, need):
    size = np.bincount(comp[allowed], minlength=count)
    loop = np.zeros(count, dtype=bool)
    selfloop = keep & (src == prod.succ)
    loop[comp[src[selfloop]]] = True
    good = (size > 1) | loop
    acc = np.zeros(count, dtype=bool)
    acc[comp[prod.accepting & allowed]] = True
    good &= acc
    j = 0
    while need >> j:
        if need >> j & 1:
            has = np.zeros(count, dtype=bool)
            has[comp[((marks >> j) & 1).astype(bool) & allowed]] = True
            good &= has
        j += 1
    return good


# -- the team graph on the cores' joint states -------------------------------------

@dataclass
class Team:
    """Joint states ``codes`` (sorted mixed-radix codes) with CSR moves among
    them, each robot's region index per state, and per state the marks it sets
    and its letter for the automaton (an id of :class:`Profiles`)."""

    codes: np.ndarray
    regs: np.ndarray
    indptr: np.ndarray
    succ: np.ndarray
    cost: np.ndarray
    marks: np.ndarray
    letter: np.ndarray

    def index(self, codes: np.ndarray) -> np.ndarray:
        """Positions of ``codes`` (which must be present)."""
        return np.searchsorted(self.codes, codes)


def team_graph(prod: Product, core: np.ndarray, marks: np.ndarray,
               letters: np.ndarray) -> Team:
    """The team's moves among the joint states of core product states."""
    first: dict[int, int] = {}
    for p in np.flatnonzero(core).tolist():
        first.setdefault(int(prod.code[p]), p)
    codes = np.array(sorted(first), dtype=np.int64)
    rep = np.array([first[c] for c in codes.tolist()], dtype=np.int64)
    regs = prod.regs[:, rep]
    row, new_regs, cost = joint_post(prod.moves, regs, prod.step_ok)
    sizes = [len(m.regions) for m in prod.moves]
    new_code = np.zeros(len(row), dtype=np.int64)
    for i, size in enumerate(sizes):
        new_code = new_code * size + new_regs[i]
    pos = np.searchsorted(codes, new_code)
    ok = (pos < len(codes)) & (codes[np.minimum(pos, len(codes) - 1)] == new_code)
    row, pos, cost = row[ok], pos[ok], cost[ok]
    indptr = np.zeros(len(codes) + 1, dtype=np.int64)
    np.cumsum(np.bincount(row, minlength=len(codes)), out=indptr[1:])
    return Team(codes, regs, indptr, pos, cost, marks[rep], letters[rep])


# -- lower bounds ------------------------------------------------------------------

def robot_distances(prod: Product, hops: bool = False) -> list[np.ndarray]:
    """Each robot's all-pairs shortest move costs in its own wts (``hops``:
    fewest moves); robots on one workspace share one table."""
    return [_all_pairs(mv, hops) for mv in prod.moves]


_DISTANCES: OrderedDict[bytes, np.ndarray] = OrderedDict()
DISTANCE_CACHE = 2  # tables kept (robots on one workspace, solve after solve)


def _all_pairs(mv, hops: bool) -> np.ndarray:
    """The all-pairs table of one robot's moves, remembered by their content."""
    h = hashlib.blake2b(digest_size=16)
    for a in (mv.indptr, mv.col, mv.cost):
        h.update(np.ascontiguousarray(a).tobytes())
    key = h.digest() + bytes([hops])
    hit = _DISTANCES.get(key)
    if hit is None:
        n = len(mv.regions)
        g = csr_matrix((mv.cost, mv.col, mv.indptr), shape=(n, n))
        hit = dijkstra(g, directed=True, unweighted=hops)
        hit.setflags(write=False)
        _DISTANCES[key] = hit
        while len(_DISTANCES) > DISTANCE_CACHE:
            _DISTANCES.popitem(last=False)
    _DISTANCES.move_to_end(key)
    return hit


def closed_walk(mv, dist: np.ndarray) -> np.ndarray:
    """Per region, the cheapest walk of at least one move back to it."""
    n = len(mv.regions)
    src = np.repeat(np.arange(n), np.diff(mv.indptr))
    out = np.full(n, np.inf)
    np.minimum.at(out, src, mv.cost + dist[mv.col, src])
    return out


class Bounds:
    """Admissible, consistent lower bounds on what a lasso still costs, from the
    robots' own shortest paths (``dist_i``).

    Phase 2 (the cycle closes at the frozen ``w``): each robot returns to its
    region of ``w`` through a region where each required mark not yet set can
    be set; one table ``[subset of its marks unmet, y_i, w_i]`` per robot when
    small (else computed on the fly). Phase 1 (the prefix still to join at some
    ``v``): also ``min_l dist_i(start_i, l) + alpha * (dist_i(y_i, l) +
    dist_i(l, w_i))`` per robot. The team's bound is the sum over robots.

    The team moves in step: the cycle still has at least ``K = max_i hops_i``
    joint steps, ``hops_i`` robot ``i``'s fewest moves back to ``w_i`` through
    the same regions, and every step costs robot ``i`` at least its cheapest
    move (or stay) ``c_i``; so robot ``i``'s part is at least ``K * c_i`` (the
    bound that counts a robot waiting for the others)."""

    TABLE_CELLS = 1 << 22

    def __init__(self, prod: Product, team: Team, required: int, alpha: float,
                 starts: list[int]):
        self.alpha = alpha
        self.dist = robot_distances(prod)
        self.loop = [closed_walk(mv, d) for mv, d in zip(prod.moves, self.dist,
                                                          strict=True)]
        self.detours = [self._detours(i, d, team, required)
                        for i, d in enumerate(self.dist)]
        self.tables = [self._table(d, dets) for d, dets in
                       zip(self.dist, self.detours, strict=True)]
        self.joins = [self._join(d, s) for d, s in zip(self.dist, starts, strict=True)]
        self.step_cost = np.array([float(mv.cost.min()) if len(mv.cost) else 0.0
                                   for mv in prod.moves])
        self.hops: list[np.ndarray] | None = None
        if self.step_cost.any():
            self.hops = robot_distances(prod, hops=True)
            self.hop_detours = [self._detours(i, d, team, required)
                                for i, d in enumerate(self.hops)]
            self.hop_tables = [self._table(d, dets) for d, dets in
                               zip(self.hops, self.hop_detours, strict=True)]

    @staticmethod
    def _detours(i: int, d: np.ndarray, team: Team, required: int):
        """``[(mark bit, via)]``: ``via[y, w]``, the cheapest path ``y -> w``
        through a region of robot ``i`` where that mark can be set."""
        out: list[tuple[int, np.ndarray]] = []
        if len(d) > DETOUR_REGIONS:
            return out
        j = 0
        while required >> j:
            if required >> j & 1:
                at = np.unique(team.regs[i, ((team.marks >> j) & 1) == 1]
                               .astype(np.int64))
                if 0 < len(at) < len(d):
                    out.append((1 << j, np.min(d[:, at, None] + d[None, at, :],
                                               axis=1)))
            j += 1
        return out

    def _table(self, d: np.ndarray, dets) -> np.ndarray | None:
        if (1 << len(dets)) * d.size > self.TABLE_CELLS:
            return None
        out = np.empty((1 << len(dets), *d.shape))
        for sub in range(1 << len(dets)):
            part = d
            for k, (_, via) in enumerate(dets):
                if sub >> k & 1:
                    part = np.maximum(part, via)
            out[sub] = part
        return out

    def _join(self, d: np.ndarray, start: int) -> np.ndarray | None:
        """``[y, w]``: ``min_l d(start, l) + alpha * (d(y, l) + d(l, w))``."""
        n = len(d)
        if n ** 3 > self.TABLE_CELLS * 4 or self.alpha == 0:
            return None
        a = d[start]
        out = np.full((n, n), np.inf)
        for chunk in np.array_split(np.arange(n), max(1, n ** 3 // self.TABLE_CELLS)):
            part = a[chunk, None, None] + self.alpha * (d[:, chunk].T[:, :, None]
                                                        + d[chunk][:, None, :])
            out = np.minimum(out, part.min(axis=0))
        return out

    def seed(self, regs_v: np.ndarray) -> np.ndarray:
        """For entries ``v`` (robots x k): a lower bound on any cycle through ``v``."""
        total = np.zeros(regs_v.shape[1])
        for i, loop in enumerate(self.loop):
            part = loop[regs_v[i]]
            for _, via in self.detours[i]:
                part = np.maximum(part, via[regs_v[i], regs_v[i]])
            total += part
        return total

    def rest(self, regs_y: np.ndarray, w_regs, unmet: np.ndarray,
             joining: bool = False, scale: float | None = None) -> np.ndarray:
        """From each ``y`` (robots x k) back to ``w`` (one region per robot),
        with the required marks ``unmet[k]`` still to set, times ``scale``
        (default ``alpha``); ``joining``: the prefix has yet to join (phase 1)."""
        scale = self.alpha if scale is None else scale
        parts = [_back(d, self.detours[i], self.tables[i], regs_y[i], w_regs[i], unmet)
                 for i, d in enumerate(self.dist)]
        if self.hops is not None:
            steps = np.max([_back(d, self.hop_detours[i], self.hop_tables[i],
                                  regs_y[i], w_regs[i], unmet)
                            for i, d in enumerate(self.hops)], axis=0)
            parts = [p if c == 0 else np.maximum(p, steps * c) for p, c in
                     zip(parts, self.step_cost.tolist(), strict=True)]
        total = np.zeros(regs_y.shape[1])
        for i, part in enumerate(parts):
            finite = np.isfinite(part)
            part = np.where(finite, scale * np.where(finite, part, 0.0), np.inf)
            join = self.joins[i]
            if joining and join is not None:
                part = np.maximum(part, join[regs_y[i], w_regs[i]])
            total += part
        return total


def _back(d: np.ndarray, dets, table, regs_y: np.ndarray, w_regs, unmet: np.ndarray
          ) -> np.ndarray:
    """One robot's distance from ``regs_y`` back to ``w_regs`` through a region
    of every unmet mark it has a detour for."""
    sub = np.zeros(len(unmet), dtype=np.int64)
    for k, (bit, _) in enumerate(dets):
        sub |= ((unmet & bit) != 0).astype(np.int64) << k
    if table is not None:
        return table[sub, regs_y, w_regs]
    part = d[regs_y, w_regs]
    for k, (_, via) in enumerate(dets):
        part = np.where(sub >> k & 1, np.maximum(part, via[regs_y, w_regs]), part)
    return part


# -- the search --------------------------------------------------------------------

@dataclass
class Lasso:
    """``prefix``: product states before the cycle's start; ``cycle``: team
    state indices from the start ``v`` (the last one steps back to ``v``)."""

    prefix: list[int]
    cycle: list[int]
    cost: float


NO_Q = -1  # phase 1: the prefix has not joined yet
PHASE_1 = 1 << 62  # ties: phase-1 entries after every phase-2 one


class CycleSearch:
    """A* for the minimal ``d(v, q0) + alpha * c(cycle)`` (see the module doc)
    over keys ``(x, w, q0, profile 1, profile 2, marks)``: ``w`` the frozen
    state, ``q0`` the automaton state where the prefix joined (``NO_Q`` in
    phase 1), the profiles of the walk before and after the join.

    Partial expansion (Yoshizumi, Miura & Ishida, AAAI 2000): a popped key
    pushes only the successors whose bound equals its own and goes back to the
    open list with the next bound among the rest, so that the many successors
    of a joint state (the product of the robots' moves) that would never be
    popped are never stored.

    Open entries are ordered by ``(f, fc)``: ``f`` a bound on ``J``, ``fc``
    one on the cost of the whole cycle (the walk so far and a bound on the
    rest), so that among lassos of equal ``J`` the cheaper cycle wins and the
    search stops as soon as no open entry can still tie with a cheaper one.
    """

    def __init__(self, prod: Product, team: Team, objective: Objective,
                 profiles: Profiles | None, d: np.ndarray, d_pred: np.ndarray,
                 fair: Fair, alpha: float, limits: Limits = NO_LIMITS):
        self.prod, self.team, self.obj, self.profiles = prod, team, objective, profiles
        self.d, self.d_pred, self.fair = d, d_pred, fair
        self.alpha, self.limits = float(alpha), limits
        starts = [int(prod.regs[i, prod.initial[0]]) for i in range(len(prod.moves))]
        self.bounds = Bounds(prod, team, objective.required, self.alpha, starts)
        self.identity = 0 if profiles is None else profiles.identity
        self.joins = self._entries()
        self.stats: dict = {"pops": 0, "pushes": 0}
        self.best: tuple = (math.inf, math.inf, None)
        self.g_best: dict = {}
        self.parent: dict = {}
        self.heap: list = []
        self.seq = 0
        self.moves: dict[tuple, tuple] = {}
        self.moves_kept = 0
        self.to_w: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def _entries(self) -> dict[int, list[tuple[float, int, int]]]:
        """Per team state ``v``: ``[(d(v, q0), q0, product state)]`` over the
        fair product states there, cheapest first."""
        prod, team = self.prod, self.team
        cand = np.flatnonzero(self.fair.fair & np.isfinite(self.d))
        pos = team.index(prod.code[cand])
        inside = (pos < len(team.codes)) & (
            team.codes[np.minimum(pos, len(team.codes) - 1)] == prod.code[cand])
        out: dict[int, list] = {}
        for p, v in zip(cand[inside].tolist(), pos[inside].tolist(), strict=True):
            out.setdefault(v, []).append((float(self.d[p]), int(prod.q[p]), p))
        for entries in out.values():
            entries.sort()
        return out

    def frozen_mark(self) -> int | None:
        """The required mark with the fewest team states, if that is fewer
        than the entries (else the cycle is frozen where the prefix joins)."""
        req, best = self.obj.required, None
        j = 0
        while req >> j:
            if req >> j & 1:
                n = int((((self.team.marks >> j) & 1) == 1).sum())
                if best is None or n < best[0]:
                    best = (n, j)
            j += 1
        entries = sum(len(e) for e in self.joins.values())
        if self.alpha == 0 or best is None or best[0] >= entries:
            return None
        return best[1]

    def seeds(self) -> list:
        """``(f, fc, g, key, parent)`` of the seeds, best first."""
        team, out = self.team, []
        mark = self.frozen_mark()
        self.stats["frozen"] = "entry" if mark is None else f"mark {mark}"
        if mark is None:
            for v, entries in self.joins.items():
                lb = float(self.bounds.seed(team.regs[:, [v]])[0])
                for dv, q0, p in entries:
                    key = (v, v, q0, self.identity, self.identity, 0)
                    fc = lb if self.alpha == 0 else 0.0
                    out.append((dv + self.alpha * lb, fc, dv, key, ("seed", p)))
        else:
            ws = np.flatnonzero(((team.marks >> mark) & 1) == 1)
            if len(ws) <= TEAM_TABLES:
                self.to_w = {w: self._team_tables(w) for w in ws.tolist()}
            h = self.bounds.rest(team.regs[:, ws], team.regs[:, ws],
                                 np.full(len(ws), self.obj.required), joining=True)
            for w, hw in zip(ws.tolist(), h.tolist(), strict=True):
                if w in self.to_w:
                    hw = max(hw, float(self.to_w[w][1][w]))
                key = (w, w, NO_Q, self.identity, NO_Q, 0)
                out.append((hw, 0.0, 0.0, key, ("seed", -1)))
        out.sort(key=lambda s: (s[0], s[1]))
        self.stats["seeds"] = len(out)
        return out

    def _team_tables(self, w: int) -> tuple[np.ndarray, np.ndarray]:
        """``alpha * dist(x, w)`` in the team graph, and ``min_v d(v) + alpha *
        (dist(x, v) + dist(v, w))`` over the entries ``v``: bounds for the
        walk back to ``w`` and for joining first (phases 2 and 1)."""
        team, n = self.team, len(self.team.codes)
        g = csr_matrix((team.cost, team.succ, team.indptr), shape=(n, n))
        back = dijkstra(g.T.tocsr(), directed=True, indices=[w])[0]
        vs = np.array(sorted(self.joins), dtype=np.int64)
        offset = np.array([self.joins[v][0][0] for v in vs.tolist()]) / self.alpha
        offset = offset + back[vs]
        ok = np.isfinite(offset)
        rows = np.concatenate([np.repeat(np.arange(n), np.diff(team.indptr)), vs[ok]])
        cols = np.concatenate([team.succ, np.full(int(ok.sum()), n)])
        data = np.concatenate([team.cost, offset[ok]])
        sink = csr_matrix((data, (rows, cols)), shape=(n + 1, n + 1))
        join = dijkstra(sink.T.tocsr(), directed=True, indices=[n])[0, :n]
        return self.alpha * back, self.alpha * join

    def _bound(self, regs_y: np.ndarray, ys: np.ndarray, w: int, unmet,
               joined: bool) -> np.ndarray:
        """The robots' bound, raised by the team-level tables of ``w``."""
        h = self.bounds.rest(regs_y, self.team.regs[:, w], unmet, joining=not joined)
        tables = self.to_w.get(w)
        if tables is not None:
            h = np.maximum(h, tables[0 if joined else 1][ys])
        return h

    def run(self) -> Lasso | None:
        seeds, heap, nxt = self.seeds(), self.heap, 0
        while True:
            top = heap[0][:2] if heap else (math.inf, math.inf)
            while nxt < len(seeds) and seeds[nxt][:2] <= top:
                f, fc, g, key, up = seeds[nxt]
                self._push(f, fc, g, 0.0, key, up)
                nxt += 1
                top = heap[0][:2]
            if not heap:
                break
            f, fc, _, g, c, first, key = heapq.heappop(heap)
            if _done(f, fc, self.best):
                break
            if (g, c) > self.g_best[key]:
                continue
            self.stats["pops"] += 1
            if self.stats["pops"] % CHECK_EVERY == 0:
                self.limits.check()
            if first and key[2] == NO_Q:
                self._join(key, g, c)
            self._expand(key, g, c, f, first)
        self.stats["triples"] = len(self.g_best)
        if self.profiles is not None:
            self.stats["profiles"] = len(self.profiles.table)
        return None if self.best[2] is None else self._lasso()

    def _push(self, f, fc, g, c, key, up) -> None:
        if (g, c) < self.g_best.get(key, (math.inf, math.inf)):
            self.g_best[key] = (g, c)
            self.parent[key] = up
            heapq.heappush(self.heap, (f, fc, self._tie(key[2] != NO_Q), g, c, True,
                                       key))
            self.stats["pushes"] += 1

    def _tie(self, joined: bool) -> int:
        """The order among open entries of equal ``(f, fc)``: phase 2 first
        (only it closes a cycle), then the newest, so that a plateau of equal
        bounds (zero-cost moves, an optimum of 0) is walked depth first to a
        closing instead of breadth first through all of it. Exact whatever
        the order: the stop (:func:`_done`) reads ``(f, fc)`` alone."""
        self.seq += 1
        return -self.seq if joined else PHASE_1 - self.seq

    def _join(self, key, g, c) -> None:
        """Phase 1 -> 2 at ``x``: the prefix joins here, at ``d(x, q0)``."""
        x, w, _, p1, _, marks = key
        entries = self.joins.get(x, ())
        if not entries:
            return
        h = float(self._bound(self.team.regs[:, [x]], np.array([x]), w,
                              np.array([self.obj.required & ~marks]), True)[0])
        for dv, q0, p in entries:
            f = g + dv + h
            if f < self.best[0] + slack(self.best[0]):
                fc = c + h / self.alpha if self.alpha > 0 else c
                self._push(f, fc, g + dv, c, (x, w, q0, p1, self.identity, marks),
                           ("join", key, p))

    def _expand(self, key, g, c, level, first) -> None:
        """Push the successors of ``key`` whose bound is ``level`` (and, on the
        first expansion, close the cycles back to ``w``); re-queue ``key`` at
        the next bound."""
        team, alpha = self.team, self.alpha
        x, w, q0, p1, p2, marks = key
        joined = q0 != NO_Q
        ys, ws, m2, h, cyc = self._moves(x, w, marks, joined)
        c2, g2 = c + ws, g + alpha * ws
        if first and joined:
            for k in np.flatnonzero(ys == w).tolist():
                self._close(key, int(ys[k]), int(m2[k]), g2[k], c2[k])
        f1 = g2 + h
        cut = self.best[0] + slack(self.best[0])
        now = f1 <= level + slack(level)
        later = f1[~now]
        later = later[later < cut]
        if len(later):
            tie = self._tie(key[2] != NO_Q)
            heapq.heappush(self.heap, (float(later.min()), c, tie, g, c, False, key))
        sel = np.flatnonzero(now & (f1 < cut))
        if not len(sel):
            return
        f2 = c2 + cyc  # ties on J go to the cheaper cycle: bound all of it
        step = self._stepper(joined)
        for y, m, a, fy, fcy, gy, cy in zip(
                ys[sel].tolist(), m2[sel].tolist(), team.letter[ys[sel]].tolist(),
                f1[sel].tolist(), f2[sel].tolist(), g2[sel].tolist(), c2[sel].tolist(),
                strict=True):
            na, nb = step(p1, p2, a)
            self._push(fy, fcy, gy, cy, (y, w, q0, na, nb, m), key)

    def _moves(self, x: int, w: int, marks: int, joined: bool) -> tuple:
        """The moves out of ``x`` the marks allow, as ``(ys, costs, marks
        after, h, cycle bound)``: ``h`` the bound on ``J`` still to pay from
        each ``y``, the cycle bound one on the cycle's cost from there back to
        ``w``. They depend on ``(x, w, marks, phase)`` alone, not on the
        profiles or the join, so they are kept for the keys that share them
        (at most ``MOVES_KEPT`` moves in all)."""
        memo = (x, w, marks, joined)
        hit = self.moves.get(memo)
        if hit is not None:
            return hit
        team, obj = self.team, self.obj
        lo, hi = team.indptr[x], team.indptr[x + 1]
        ys, ws = team.succ[lo:hi], team.cost[lo:hi]
        m2 = marks | team.marks[ys]
        ok = (m2 & obj.forbidden) == 0
        ys, ws, m2 = ys[ok], ws[ok], m2[ok]
        regs, unmet = team.regs[:, ys], obj.required & ~m2
        h = self._bound(regs, ys, w, unmet, joined)
        if joined and self.alpha > 0:  # h is alpha times the way back
            cyc = h / self.alpha
        else:
            cyc = self.bounds.rest(regs, team.regs[:, w], unmet, scale=1.0)
        self.moves_kept += len(ys)
        if self.moves_kept > MOVES_KEPT:
            self.moves.clear()
            self.moves_kept = len(ys)
        hit = self.moves[memo] = (ys, ws, m2, h, cyc)
        return hit

    def _stepper(self, joined: bool):
        """``(p1, p2, letter) -> (p1', p2')``: the walk's profiles one letter on."""
        prof = self.profiles
        if prof is None:
            return lambda p1, p2, a: (p1, p2)
        if joined:
            return lambda p1, p2, a: (p1, prof.step(p2, a))
        return lambda p1, p2, a: (prof.step(p1, a), p2)

    def _close(self, key, y, m2, g2, c2) -> None:
        """The step back to ``w``: a lasso when the marks and the profile of the
        cycle seen from the join accept."""
        if not self.obj.accepts_marks(m2):
            return
        _, _, q0, p1, p2, _ = key
        if self.profiles is not None:
            prof = self.profiles
            p2 = prof.step(p2, int(self.team.letter[y]))
            if not prof.accepts(q0, prof.compose(p2, p1)):
                return
        if (g2, c2) < self.best[:2]:
            self.best = (float(g2), float(c2), key)

    def _lasso(self) -> Lasso:
        """The lasso of the best closing key: the prefix to the join, then the
        phase-2 walk and the phase-1 walk (from ``w`` to the join)."""
        key = self.best[2]
        after: list[int] = []
        before: list[int] = []
        p0 = None
        walk = after
        while True:
            walk.append(key[0])
            up = self.parent[key]
            if up[0] == "seed":
                p0 = up[1] if p0 is None else p0
                break
            if up[0] == "join":
                key, p0, walk = up[1], up[2], before
                continue
            key = up
        after.reverse()
        before.reverse()
        return Lasso(path_to(self.d_pred, p0)[:-1], after + before[:-1], self.best[0])


def _done(f: float, fc: float, best) -> bool:
    """No open entry can beat (or tie on ``J`` with a cheaper cycle) the best."""
    tol = slack(best[0])
    return f > best[0] + tol or (f >= best[0] - tol and fc >= best[1] - slack(best[1]))
