"""A lower bound on the team's optimum, one robot at a time.

A team plan is a lasso of each robot, with the prefix and cycle lengths of
the team's, and costs the sum of theirs; so the sum over the robots of a
lower bound on what each pays in any team plan is a lower bound on the team's
optimum (:func:`lower_bound`). For one robot (:func:`robot_bound`): in ``phi``
every propositional part that names only other robots becomes a free
proposition, one per part (:func:`abstract`), the formula is translated, and
the free propositions are projected away letter by letter (:func:`project`):
the automaton accepts the robot's own word of every team run that satisfies
``phi``. Its cheapest lasso over the robot's key regions
(:class:`KeyGraph`), a graph onto which every run of the robot maps at no
more cost, bounds what the robot pays.
"""

from __future__ import annotations

import logging
import time
from functools import cache

import numpy as np
from scipy.sparse import csgraph

from ..automata.nba import NBA, Cube, Edge, Guard
from ..automata.translate import translate
from ..errors import ResourceLimit
from ..limits import NO_LIMITS, Limits
from ..ltl import syntax as S
from ..ltl.syntax import Formula, atoms
from ..model.wts import Problem, split_ap
from .moves import Robot

log = logging.getLogger(__name__)


FREE = "@free"  # prefix of the stand-ins for the other robots' propositions


def abstract(f: Formula, keep) -> Formula:
    """``f`` with every propositional subformula that names no proposition
    passing ``keep`` replaced by a fresh proposition, one per distinct
    subformula (``p1`` stays one proposition wherever it is written, negated
    or not), and such parts of a conjunction or disjunction grouped into one.
    A run satisfying ``f`` satisfies the result with each stand-in read as
    its subformula; the stand-ins are projected away after translation."""
    names: dict[Formula, Formula] = {}

    def stand_in(g: Formula) -> Formula:
        if g not in names:
            names[g] = S.ap(f"{FREE}{len(names)}")
        return names[g]

    @cache
    def go(g: Formula) -> Formula:
        if not g.temporal and not any(map(keep, atoms(g))):
            return g if g.op in (S.TRUE, S.FALSE) else stand_in(g)
        if g.op in (S.AND, S.OR) and not g.temporal:
            mine = [a for a in g.args if any(map(keep, atoms(a)))]
            other = [a for a in g.args if not any(map(keep, atoms(a)))]
            join = S.And if g.op == S.AND else S.Or
            parts = [go(a) for a in mine] + ([go(join(*other))] if other else [])
            return join(*parts)
        if not g.args:
            return g
        return S.Formula(g.op, tuple(go(a) for a in g.args))

    return go(f)


def project(nba: NBA, keep) -> NBA:
    """``nba`` with every proposition failing ``keep`` quantified away
    (existentially, letter by letter: the projection of its language)."""
    aps = tuple(a for a in nba.aps if keep(a))
    edges = []
    for e in nba.edges:
        cubes = {Cube(frozenset(c.pos & set(aps)), frozenset(c.neg & set(aps)))
                 for c in e.guard.cubes}
        edges.append(Edge(e.src, Guard(sorted(cubes)), e.dst))
    return NBA(aps, nba.num_states, nba.initial, nba.accepting, tuple(edges))


def robot_nba(problem: Problem, robot: str, limits: Limits = NO_LIMITS) -> NBA:
    """The automaton of ``phi`` seen by ``robot`` alone: the other robots'
    propositional parts as free stand-ins (:func:`abstract`), translated, the
    stand-ins projected away (:func:`project`)."""
    def mine(name: str) -> bool:
        return not name.startswith(FREE) and split_ap(name)[0] == robot

    f = abstract(problem.formula, mine)
    return project(translate(f, limits=limits), mine)


def robot_bound(problem: Problem, robot: str, alpha: float,
                limits: Limits = NO_LIMITS) -> float | None:
    """A lower bound on what ``robot`` pays in any team plan: the cheapest
    lasso of :func:`robot_nba` over the robot's *key graph*
    (:class:`KeyGraph`); ``None`` when it has none (no team plan either)."""
    nba = robot_nba(problem, robot, limits)
    limits.check()
    return KeyGraph(problem, robot, nba).cheapest(alpha)


class KeyGraph:
    """The product of a robot's key regions (its start and the regions where
    a proposition of it holds) with its automaton, every run of the robot
    mapped onto it at no more cost.

    Between two key regions the robot reads ``{}`` (its inner regions are
    unlabelled) some number of times and then the letter of the region it
    reaches: a key edge ``u -> v`` reads ``{}^m L(v)`` for any ``m >= 0``
    (more words than the robot can make, at the cost of its cheapest
    unlabelled path, which is no dearer than any path it takes). A stay reads
    ``L(v)`` at the stay's cost; going out and back to ``v`` costs at least its
    cheapest move out to an unlabelled region and in again; a robot that ends
    among unlabelled regions reads ``{}`` forever (node ``DWELL``) after the
    cheapest way out. Every lasso of the robot maps to a lasso here that
    visits an accepting state as often and costs no more, so the cheapest
    lasso here (:meth:`cheapest`) is a lower bound.
    """

    DWELL = -1

    def __init__(self, problem: Problem, robot: str, nba: NBA):
        props = {p: problem.ap_regions(p)[1] for p in nba.aps}
        self.rb = Robot(problem, robot, props, frozenset())
        self.nba = nba
        rb = self.rb
        start = rb.index[problem.wts[robot].initial]
        keys = sorted({start} | set(np.flatnonzero(rb.labelled).tolist()))
        self.keys = keys
        self.start = start
        self.empty: frozenset[str] = frozenset()
        self._closure: dict = {}

    def after(self, q: int, word: frozenset, m_any: bool) -> set[tuple[int, bool]]:
        """``(state, accepting seen)`` after reading ``{}^m word`` from ``q``
        (any ``m >= 0`` when ``m_any``, else ``m = 0``)."""
        acc = self.nba.accepting
        starts = self._empties(q) if m_any else {(q, False)}
        return {(d, seen or d in acc) for p, seen in starts
                for d in self.nba.post(p, word)}

    def _empties(self, q: int) -> set[tuple[int, bool]]:
        """``(state, accepting seen)`` after ``{}^m`` from ``q``, any ``m >= 0``."""
        hit = self._closure.get(q)
        if hit is None:
            acc = self.nba.accepting
            hit, todo = {(q, False)}, [(q, False)]
            while todo:
                p, seen = todo.pop()
                for d in self.nba.post(p, self.empty):
                    nxt = (d, seen or d in acc)
                    if nxt not in hit:
                        hit.add(nxt)
                        todo.append(nxt)
            self._closure[q] = hit
        return hit

    def moves(self):
        """Key edges ``(u, v, cost, word, m_any)`` (``v`` may be DWELL)."""
        rb = self.rb
        for u in self.keys:
            d = rb.tree(u)[0]
            for v in self.keys:
                word = rb.atoms_at(v)
                if v != u and np.isfinite(d[v]):
                    yield u, v, float(d[v]), word, True
            stay = rb.stay_cost(u)
            if stay is not None:
                yield u, u, float(stay), rb.atoms_at(u), False
            out_in = self._out_and_back(u)
            if out_in is not None:
                yield u, u, out_in, rb.atoms_at(u), True
            free = np.where(rb.labelled, np.inf, d)
            if u == self.start and not rb.labelled[u]:
                free[u] = 0.0
            else:
                free[u] = np.inf
            if np.isfinite(free.min()):
                yield u, self.DWELL, float(free.min()), self.empty, True

    def _out_and_back(self, u: int) -> float | None:
        src, dst, cost = self.rb._moves
        free = ~self.rb.labelled
        out = cost[(src == u) & free[dst]]
        back = cost[(dst == u) & free[src]]
        if not len(out) or not len(back):
            return None
        return float(out.min() + back.min())

    def product(self) -> tuple[list[int], dict]:
        """Initial nodes and edges ``(x, y, accepting, through unlabelled
        regions) -> cost`` (the cheapest of each) of the key graph times the
        automaton."""
        nq = self.nba.num_states
        slot = {u: k for k, u in enumerate(self.keys)}
        slot[self.DWELL] = len(self.keys)
        edges: dict[tuple[int, int, bool, bool], float] = {}

        def add(x, y, c, acc, inner=False):
            key = (x, y, acc, inner)
            if c < edges.get(key, np.inf):
                edges[key] = c

        for u, v, c, word, m_any in self.moves():
            for q in range(nq):
                for d, seen in self.after(q, word, m_any):
                    add(slot[u] * nq + q, slot[v] * nq + d, c, seen, m_any)
        dwell = slot[self.DWELL] * nq
        for q in range(nq):
            for d in self.nba.post(q, self.empty):
                add(dwell + q, dwell + d, 0.0, d in self.nba.accepting)
        first = self.rb.atoms_at(self.start)
        init = [slot[self.start] * nq + d for q in self.nba.initial
                for d in self.nba.post(q, first)]
        return init, edges

    def cheapest(self, alpha: float) -> float | None:
        """The cheapest lasso's ``prefix + alpha * cycle`` here: over entry
        nodes ``z``, the way to ``z`` plus ``alpha`` times the cheapest
        closed walk from ``z`` through an accepting edge; ``None`` if none."""
        init, edges = self.product()
        n = (len(self.keys) + 1) * self.nba.num_states
        if not init:
            return None
        dense = np.full((n, n), np.inf)
        for (x, y, _, _), c in edges.items():
            dense[x, y] = min(dense[x, y], c)
        dist = csgraph.shortest_path(csgraph.csgraph_from_dense(dense,
                                                                null_value=np.inf),
                                     method="D")
        np.fill_diagonal(dist, 0.0)
        reach = dist[init].min(axis=0)
        walk = np.full(n, np.inf)  # cheapest accepting closed walk through z
        for (x, y, acc, _), c in edges.items():
            if acc:
                np.minimum(walk, dist[:, x] + c + dist[y, :], out=walk)
        best = float((reach + _times(alpha, walk)).min())
        for (x, y, acc, inner), c in edges.items():
            if inner:
                best = min(best, _entered_inside(
                    reach[y], c, alpha,
                    dist[y, x] if acc else max(dist[y, x], walk[y] - c)))
        return best if np.isfinite(best) else None


def _entered_inside(reach: float, c: float, alpha: float, rest: float) -> float:
    """A bound on a lasso whose cycle is entered inside a key edge ``x -> y``
    of cost ``c`` (at an unlabelled region), ``reach`` the cheapest way to
    ``y`` and ``rest`` a bound on the cycle's way from ``y`` back to ``x``: the
    prefix and the cycle's part up to ``y`` reach ``y`` (so they cost at least
    ``reach``), and the cycle costs at least ``c + rest``."""
    if alpha >= 1:
        return reach + (alpha - 1) * c + alpha * rest
    return _times(alpha, reach + rest)


def _times(alpha: float, x):
    """``alpha * x`` with ``0 * inf = inf`` (no cycle is still no lasso)."""
    return np.where(np.isinf(x), np.inf, alpha * np.where(np.isinf(x), 0, x))


def lower_bound(problem: Problem, alpha: float, limits: Limits = NO_LIMITS,
                seconds: float | None = None) -> tuple[float, int]:
    """The sum of :func:`robot_bound` over the robots ``phi`` names, and
    how many were summed: those with the most propositions first, until
    ``seconds`` or ``limits`` run out (a robot left out counts 0, which keeps
    the sum a bound)."""
    named: dict[str, int] = {}
    for a in problem.aps:
        robot = split_ap(a)[0]
        if robot in problem.wts:
            named[robot] = named.get(robot, 0) + 1
    order = sorted(named, key=lambda r: (-named[r], problem.robots.index(r)))
    stop = None if seconds is None else time.monotonic() + seconds
    total, done = 0.0, 0
    for r in order:
        if stop is not None and time.monotonic() > stop:
            break
        try:
            limits.check()
            best = robot_bound(problem, r, alpha, limits)
        except ResourceLimit:
            break
        if best is not None:  # None: no plan at all (the team's search found one)
            total += best
        done += 1
    return total, done
