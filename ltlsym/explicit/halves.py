"""The explicit cycle search split at its frozen state: two halves that meet
(docs/optimality.md, "Two halves that meet").

The explicit counterpart of :mod:`ltlsym.symbolic.halves`, for few frozen
states and few marks: per frozen state ``w``, one Dijkstra (scipy) from ``w``
over the team graph with the marks seen so far (states ``(x, M)``), one
against the moves, and per ``x`` the cheapest ``d(x) + F(x, M1) + B(x, M2)``
over the pairs of mark sets accepted together.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .search import CycleSearch, Lasso, path_to

MAX_MARKS = 5            # 2^k states per team state, 4^k pairs of mark sets
MAX_FROZEN = 64          # two Dijkstras per frozen state
MAX_EDGES = 10_000_000   # moves times mark sets: the graphs' size


def applies(search: CycleSearch) -> bool:
    """No profile to carry, a frozen mark with few states, few marks."""
    if search.profiles is not None or search.alpha == 0:
        return False
    mark, k = search.frozen_mark(), len(search.obj.marks)
    if mark is None or k > MAX_MARKS or len(search.team.succ) << k > MAX_EDGES:
        return False
    return int((((search.team.marks >> mark) & 1) == 1).sum()) <= MAX_FROZEN


def accepted_together(search: CycleSearch, size: int) -> np.ndarray:
    """``ok[M1, M2]``: the marks ``M1 | M2`` meet a term."""
    both = np.arange(size)[:, None] | np.arange(size)[None, :]
    ok = np.zeros((size, size), dtype=bool)
    for need, avoid in search.obj.acceptance:
        ok |= ((both & need) == need) & ((both & avoid) == 0)
    return ok


class MeetSearch:
    """The split search over a :class:`CycleSearch`'s team graph and entries."""

    def __init__(self, search: CycleSearch):
        self.search, team = search, search.team
        self.stats = search.stats
        self.n, self.size = len(team.codes), 1 << len(search.obj.marks)
        self.mu = np.array([int(m) for m in team.marks.tolist()], dtype=np.int64)
        src = np.repeat(np.arange(self.n), np.diff(team.indptr))
        self.edges = (src, team.succ, search.alpha * team.cost)
        self.forward = self._graph(src, team.succ)
        self.backward = self._graph(team.succ, src)
        self.ok = accepted_together(search, self.size)
        self.d = np.full(self.n, np.inf)
        for v, entries in search.joins.items():
            self.d[v] = entries[0][0]

    def _graph(self, a: np.ndarray, b: np.ndarray) -> csr_matrix:
        """``(a, M) -> (b, M | mu(b))`` for every move ``a -> b`` (node
        ``x * S + M``)."""
        S, ms = self.size, np.arange(self.size)
        rows = (a[:, None] * S + ms[None, :]).ravel()
        cols = (b[:, None] * S + (ms[None, :] | self.mu[b][:, None])).ravel()
        data = np.repeat(self.edges[2], S)
        order = np.argsort(rows, kind="stable")
        nodes = self.n * S
        indptr = np.zeros(nodes + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=nodes), out=indptr[1:])
        # built from its CSR arrays: explicit zeros stay zero-cost edges, and
        # parallel moves are not summed
        return csr_matrix((data[order], cols[order], indptr), shape=(nodes, nodes))

    def run(self) -> Lasso | None:
        mark = self.search.frozen_mark()
        ws = np.flatnonzero(((self.search.team.marks >> mark) & 1) == 1)
        best = None
        for w in ws.tolist():
            self.search.limits.check()
            found = self._through(w)
            if found is not None and (best is None or found[0] < best[0]):
                best = found
        self.stats.update(frozen=f"mark {mark}", method="meet", seeds=len(ws))
        return None if best is None else self._lasso(*best)

    def _through(self, w: int):
        """The cheapest meeting through ``w``: ``(J, w, x, M1, M2, trees)``."""
        S, source = self.size, w * self.size + int(self.mu[w])
        f, fp = dijkstra(self.forward, indices=[source], return_predecessors=True)
        b, bp = dijkstra(self.backward, indices=[source], return_predecessors=True)
        fp, bp = fp[0].astype(np.int64), bp[0].astype(np.int64)
        f, b = f.reshape(self.n, S), b.reshape(self.n, S).copy()
        b[w], first = self._around(w, b)  # back at w after at least one move
        best: tuple[float, tuple[int, int, int] | None] = (np.inf, None)
        for m1, m2 in zip(*np.nonzero(self.ok), strict=True):
            tot = self.d + f[:, m1] + b[:, m2]
            x = int(np.argmin(tot))
            if tot[x] < best[0]:
                best = (float(tot[x]), (x, int(m1), int(m2)))
        if best[1] is None:
            return None
        return best[0], w, *best[1], (fp, bp, first)

    def _around(self, w: int, b: np.ndarray) -> tuple[np.ndarray, dict]:
        """``B(w, M)`` over paths with at least one move: a move ``w -> y``,
        then ``y -> w`` with marks ``M'`` (``M = M' | mu(w)``); and per ``M``
        the ``(y, M')`` chosen."""
        src, dst, cost = self.edges
        out, first = np.full(self.size, np.inf), {}
        mw = int(self.mu[w])
        for y, c in zip(dst[src == w].tolist(), cost[src == w].tolist(), strict=True):
            for m, v in enumerate(b[y].tolist()):
                if c + v < out[m | mw]:
                    out[m | mw], first[m | mw] = c + v, (y, m)
        return out, first

    def _lasso(self, cost, w, x, m1, m2, trees) -> Lasso:
        """Prefix to the join ``x``, then the cycle ``x ... w ... x``."""
        fp, bp, first = trees
        S = self.size
        ahead = [v // S for v in path_to(fp, x * S + m1)]              # w ... x
        if x == w:  # the backward half is the whole cycle: w -> y, y ... w
            y, m = first[m2]
            back = [w] + [v // S for v in path_to(bp, y * S + m)][::-1]
        else:
            back = [v // S for v in path_to(bp, x * S + m2)][::-1]    # x ... w
        _, _, p = self.search.joins[x][0]
        return Lasso(path_to(self.search.d_pred, p)[:-1], back[:-1] + ahead[:-1], cost)
