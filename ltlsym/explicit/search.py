"""The exact minimal-cost lasso of an explicit product.

Optimum (docs/semantics.md): over every lasso of the product, entered at any
state ``v`` whose cycle visits an accepting state,

    J* = min_v  d(v) + alpha * C(v)

with ``d`` the prefix cost (Dijkstra from the initial states) and ``C(v)`` the
cheapest cycle through ``v`` that visits an accepting state. Only states of
non-trivial SCCs holding an accepting state can be entries (``fair SCCs``).

``C`` is found by one best-first (A*) search over triples ``(x, v, b)``: ``v``
is the frozen copy of the cycle's start (the liveness-to-safety construction),
``b`` records whether an accepting state was seen. Seeds are ``(v, v, [v in F])``
at cost ``d(v)``; a move costs ``alpha * w``; reaching ``(v, v, 1)`` after at
least one step closes a lasso. The heuristic (a lower bound on the cost still to
pay) is ``alpha`` times the larger of the robots' own shortest-return distances
and the product's distances to / from the accepting set; every closed lasso
lowers the bound ``UB`` and the search stops when no open triple can beat it.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from ..limits import NO_LIMITS, Limits
from .product import Product

CHECK_EVERY = 4096
CHEAP_TRIES = 3  # accepting states whose cheapest cycle seeds the upper bound
POTENTIAL_CACHE_BYTES = 1 << 28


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


@dataclass
class FairSCCs:
    """The fair SCCs: non-trivial, holding an accepting state."""

    comp: np.ndarray        # SCC label per product state
    fair: np.ndarray        # bool per state: lies in a fair SCC
    count: int              # number of SCCs
    fair_count: int         # number of fair SCCs


def fair_sccs(prod: Product, g: csr_matrix) -> FairSCCs:
    """Tarjan-style strong components (scipy) and the fair ones among them."""
    count, comp = connected_components(g, directed=True, connection="strong")
    src = prod.src()
    size = np.bincount(comp, minlength=count)
    loop = np.zeros(count, dtype=bool)
    loop[comp[src[src == prod.succ]]] = True
    has_acc = np.zeros(count, dtype=bool)
    has_acc[comp[prod.accepting]] = True
    fair_comp = has_acc & ((size > 1) | loop)
    return FairSCCs(comp, fair_comp[comp], count, int(fair_comp.sum()))


def robot_distances(prod: Product) -> list[np.ndarray]:
    """Each robot's all-pairs shortest move costs in its own wts."""
    out = []
    for mv in prod.moves:
        n = len(mv.regions)
        g = csr_matrix((mv.cost, mv.col, mv.indptr), shape=(n, n))
        out.append(dijkstra(g, directed=True))
    return out


@dataclass
class Lasso:
    """A lasso of the product: ``prefix`` (states before ``v``) and ``cycle``
    (``v`` first; the last state steps back to ``v``)."""

    prefix: list[int]
    cycle: list[int]
    cost: float


class LassoSearch:
    """Best-first search for the minimal ``d(v) + alpha * C(v)``."""

    def __init__(self, prod: Product, sccs: FairSCCs, d: np.ndarray,
                 d_pred: np.ndarray, alpha: float, limits: Limits = NO_LIMITS):
        self.prod, self.sccs, self.d, self.d_pred = prod, sccs, d, d_pred
        self.alpha, self.limits = float(alpha), limits
        self.stats: dict = {}
        fair_acc = np.flatnonzero(prod.accepting & sccs.fair)
        self.acc = prod.accepting & sccs.fair
        self.g, self.g_rev = graph(prod), graph(prod, reverse=True)
        self.to_acc, _ = shortest_from(self.g_rev, fair_acc)
        self.from_acc, _ = shortest_from(self.g, fair_acc)
        self.rob = robot_distances(prod)

    def cheap_lasso(self, accs) -> Lasso | None:
        """A good feasible lasso, for the first upper bound: for each accepting
        ``f`` given, its cheapest cycle (one Dijkstra from ``f``), entered at the
        cycle's state of least prefix cost."""
        best = None
        rev = self.g_rev
        for f in accs:
            dist, pred = shortest_from(self.g, [int(f)])
            into = rev.indices[rev.indptr[f]:rev.indptr[f + 1]]
            total = dist[into] + rev.data[rev.indptr[f]:rev.indptr[f + 1]]
            if not len(total) or not np.isfinite(total.min()):
                continue
            j = int(np.argmin(total))
            cycle = path_to(pred, int(into[j]))  # f ... u, and u -> f closes it
            p = int(np.argmin(self.d[cycle]))
            cost = float(self.d[cycle[p]] + self.alpha * total[j])
            if best is None or cost < best.cost:
                best = Lasso(path_to(self.d_pred, cycle[p])[:-1],
                             cycle[p:] + cycle[:p], cost)
        return best

    # -- lower bounds -------------------------------------------------------
    def robot_return(self, xs: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``sum_i dist_i(x_i, v_i)``: no team gets from ``x`` back to ``v`` cheaper."""
        regs = self.prod.regs
        out = np.zeros(len(xs), dtype=np.float64)
        for i, dist in enumerate(self.rob):
            out += dist[regs[i, xs], regs[i, v]]
        return out

    def remaining(self, xs: np.ndarray, v: np.ndarray, seen: np.ndarray) -> np.ndarray:
        """Lower bound on the cycle cost from ``(x, v, seen)`` back to ``(v, v, 1)``:
        with an accepting state still to visit, ``dist(x, F) + dist(F, v)``;
        otherwise the potential differences ``dist(F, v) - dist(F, x)`` and
        ``dist(x, F) - dist(v, F)`` (``dist(x, F)`` itself when ``v`` is accepting);
        and in both cases the robots' own return distance. Each term is a
        consistent lower bound, so is their maximum."""
        back = self.robot_return(xs, v)
        to_acc, from_acc = self.to_acc, self.from_acc
        done = np.maximum(from_acc[v] - from_acc[xs], to_acc[xs] - to_acc[v])
        via = np.where(seen, done, to_acc[xs] + from_acc[v])
        return np.maximum(back, via)

    def seed_bounds(self, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each entry ``v`` in ``cand``: a lower bound on ``C(v)`` and the cost
        of a one-step cycle (a self-loop at an accepting state) or ``inf``.

        Off ``F`` the bound is ``dist(v, F) + dist(F, v)``; at an accepting
        ``v`` (where that is 0) it is the best first step plus
        :meth:`remaining`."""
        prod, comp = self.prod, self.sccs.comp
        bound = self.to_acc[cand] + self.from_acc[cand]
        self_loop = np.full(len(cand), np.inf)
        at = np.flatnonzero(self.acc[cand])
        acc = cand[at]
        lo, hi = prod.indptr[acc], prod.indptr[acc + 1]
        cnt = hi - lo
        rows = np.repeat(np.arange(len(acc)), cnt)
        first = np.cumsum(cnt) - cnt
        edge = lo[rows] + (np.arange(len(rows)) - first[rows])
        v, y, c = acc[rows], prod.succ[edge], prod.cost[edge]
        inside = comp[y] == comp[v]
        seen = np.ones(len(v), dtype=bool)
        with np.errstate(invalid="ignore"):
            step = np.where(inside, c + self.remaining(y, v, seen), np.inf)
        loop = np.where(inside & (y == v), c, np.inf)
        acc_bound = np.full(len(acc), np.inf)
        acc_loop = np.full(len(acc), np.inf)
        np.minimum.at(acc_bound, rows, step)
        np.minimum.at(acc_loop, rows, loop)
        bound[at], self_loop[at] = acc_bound, acc_loop
        return bound, self_loop

    def potentials(self, v: int, cache: dict) -> tuple[np.ndarray, np.ndarray]:
        """``alpha * remaining(x, v, seen)`` for every state ``x``, for
        ``seen`` false and true; ``inf`` outside ``v``'s SCC (a cycle through
        ``v`` never leaves it). Cached per frozen state ``v``."""
        got = cache.get(v)
        if got is None:
            n = self.prod.num_states
            if len(cache) * 16 * n > POTENTIAL_CACHE_BYTES:
                cache.clear()
            xs = np.arange(n)
            vv = np.full(n, v)
            inside = self.sccs.comp == self.sccs.comp[v]
            with np.errstate(invalid="ignore"):
                got = tuple(np.where(inside, self.alpha * self.remaining(
                    xs, vv, np.full(n, seen)), np.inf) for seen in (False, True))
            cache[v] = got
        return got

    # -- the search ---------------------------------------------------------
    def run(self) -> Lasso | None:
        prod, alpha = self.prod, self.alpha
        cand = np.flatnonzero(self.sccs.fair)
        self.stats.update(candidates=int(len(cand)), pops=0, pushes=0, seeds=0)
        if not len(cand):
            return None
        if alpha == 0:
            return self._zero_alpha(cand)
        bound, self_loop = self.seed_bounds(cand)
        seed_f = self.d[cand] + alpha * bound
        at = np.flatnonzero(self.acc[cand])
        first = cand[at[np.argsort(seed_f[at], kind="stable")[:CHEAP_TRIES]]]
        cheap = self.cheap_lasso(first)
        best_cost, best = (math.inf, None) if cheap is None else (cheap.cost, cheap)
        k = int(np.argmin(self.d[cand] + alpha * self_loop))
        if self.d[cand[k]] + alpha * self_loop[k] < best_cost:
            best_cost = float(self.d[cand[k]] + alpha * self_loop[k])
            v = int(cand[k])
            best = Lasso(path_to(self.d_pred, v)[:-1], [v], best_cost)
        self.stats["first_bound"] = best_cost if math.isfinite(best_cost) else None
        n = prod.num_states
        order = np.argsort(seed_f, kind="stable")
        seed_f = seed_f[order].tolist()
        seeds = cand[order].tolist()
        seed_g = self.d[cand[order]].tolist()
        heap: list[tuple[float, float, int]] = []  # (f, -g, triple)
        g_best: dict[int, float] = {}
        parent: dict[int, int] = {}
        indptr, succ, cost = prod.indptr, prod.succ, prod.cost
        acc, pops, next_seed = self.acc, 0, 0
        cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        while True:
            # seeds enter the open list lazily, in order of their bound
            top = heap[0][0] if heap else math.inf
            while next_seed < len(seeds) and seed_f[next_seed] <= top:
                v = seeds[next_seed]
                key = (v * n + v) * 2 + int(acc[v])
                g_best[key] = seed_g[next_seed]
                heapq.heappush(heap, (seed_f[next_seed], -seed_g[next_seed], key))
                next_seed += 1
                top = heap[0][0]
            if not heap:
                break
            f, g, key = heapq.heappop(heap)
            g = -g  # ties on f go deepest first
            if f >= best_cost - _tol(best_cost):
                break
            if g > g_best[key]:
                continue
            pops += 1
            if pops % CHECK_EVERY == 0:
                self.limits.check()
            xv, b = divmod(key, 2)
            x, v = divmod(xv, n)
            ys = succ[indptr[x]:indptr[x + 1]]
            g2 = g + alpha * cost[indptr[x]:indptr[x + 1]]
            b2 = acc[ys] | bool(b)
            closing = (ys == v) & b2
            if closing.any():
                j = int(np.argmin(np.where(closing, g2, np.inf)))
                if g2[j] < best_cost:
                    best_cost, best = float(g2[j]), (v, key)  # closed at (v, v, 1)
            h_open, h_seen = self.potentials(v, cache)
            f2 = g2 + np.where(b2, h_seen[ys], h_open[ys])
            ok = (ys != v) & (f2 < best_cost - _tol(best_cost))
            for y, gy, by, fy in zip(ys[ok].tolist(), g2[ok].tolist(),
                                     b2[ok].tolist(), f2[ok].tolist(), strict=True):
                k2 = (y * n + v) * 2 + by
                if gy < g_best.get(k2, math.inf):
                    g_best[k2] = gy
                    parent[k2] = key
                    heapq.heappush(heap, (fy, -gy, k2))
                    self.stats["pushes"] += 1
        self.stats.update(pops=pops, triples=len(g_best), seeds=next_seed)
        if best is None or isinstance(best, Lasso):
            return best
        v, key = best
        cycle = []
        while key is not None:
            cycle.append(key // 2 // n)
            key = parent.get(key)
        cycle = cycle[::-1] if cycle else [v]
        return Lasso(path_to(self.d_pred, v)[:-1], cycle, best_cost)

    def _zero_alpha(self, cand: np.ndarray) -> Lasso:
        """``alpha = 0``: the cheapest entry wins; its cycle is a cheapest one
        through an accepting state (any cycle would do for ``J``)."""
        prod = self.prod
        v = int(cand[np.argmin(self.d[cand])])
        fwd, fwd_pred = shortest_from(graph(prod), [v])
        bwd, bwd_pred = shortest_from(graph(prod, reverse=True), [v])
        if self.acc[v]:
            # cheapest step u -> v closing a cycle: dist(v, u) + w(u, v)
            src = prod.src()
            into = np.flatnonzero(prod.succ == v)
            j = into[np.argmin(fwd[src[into]] + prod.cost[into])]
            cycle = path_to(fwd_pred, int(src[j]))
        else:
            accs = np.flatnonzero(self.acc & (self.sccs.comp == self.sccs.comp[v]))
            f = int(accs[np.argmin(fwd[accs] + bwd[accs])])
            back = path_to(bwd_pred, f)[::-1]  # f ... v in the original graph
            cycle = path_to(fwd_pred, f) + back[1:-1]
        return Lasso(path_to(self.d_pred, v)[:-1], cycle, float(self.d[v]))


def _tol(x: float) -> float:
    return 1e-9 * max(1.0, abs(x)) if math.isfinite(x) else 0.0
