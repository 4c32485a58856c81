"""Transition-based (generalized) Büchi automata and their reductions.

:class:`TA` is the translator's working automaton: states ``0..n-1``, initial
states, and per state a list of edges ``(dst, marks, guard)`` (``marks`` a bitmask
of acceptance sets, ``guard`` a set of letters in the automaton's guard algebra,
:mod:`._guards`: exact, so inclusion between guards is one operation). A state-based
Büchi automaton is a TA with one set whose edges are marked exactly when their
source is accepting. Reductions, all language-preserving:

- ``prune``: drop states that are unreachable or reach no accepting cycle;
- ``clean_marks``: re-mark edges by SCC (marks only matter inside accepting SCCs);
- ``simulation`` / ``quotient``: direct simulation (Etessami, Wilke & Schuller;
  Somenzi & Bloem), merging simulation-equivalent states and removing edges to
  "little brothers" (a state simulated by a sibling target reached at least as
  easily and with at least the same marks).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..ltl.budget import checkpoint

Edge = tuple[int, int, Any]  # (dst, marks, guard)


@dataclass
class TA:
    """A transition-based generalized Büchi automaton with ``nacc`` sets."""

    nacc: int
    init: list[int]
    edges: list[list[Edge]]
    names: list[str] = field(default_factory=list)
    accepting: set[int] | None = None  # set for a state-based Büchi automaton
    alg: Any = None  # the guard algebra of the edges (see _guards.algebra)

    @property
    def nvars(self) -> int:
        return self.alg.nvars

    @property
    def acc(self) -> set[int]:
        """The accepting states (state-based case; empty for a TGBA)."""
        return self.accepting if self.accepting is not None else set()

    @property
    def n(self) -> int:
        return len(self.edges)

    @property
    def all_marks(self) -> int:
        return (1 << self.nacc) - 1


def group_edges(alg, raw) -> list[Edge]:
    """Merge ``(dst, marks, guard)`` triples into one edge per ``(dst, marks)``
    (their guards joined); edges with empty guards are dropped."""
    by: dict[tuple[int, int], Any] = {}
    for dst, marks, g in raw:
        key = (dst, marks)
        by[key] = (by[key] | g) if key in by else g
    return [(d, m, g) for (d, m), g in sorted(by.items(), key=lambda it: it[0])
            if not alg.is_false(g)]


def restrict(ta: TA, keep: list[int]) -> TA:
    """The sub-automaton on ``keep`` (in that order), renumbered."""
    new = {q: i for i, q in enumerate(keep)}
    edges = [[(new[d], m, g) for d, m, g in ta.edges[q] if d in new] for q in keep]
    names = [ta.names[q] for q in keep] if ta.names else []
    acc = None if ta.accepting is None else {new[q] for q in ta.accepting if q in new}
    return TA(ta.nacc, [new[q] for q in ta.init if q in new], edges, names, acc,
              ta.alg)


def sccs(n: int, succ) -> list[int]:
    """Tarjan's algorithm, iterative: the SCC id of every state."""
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on_stack = [False] * n
    stack: list[int] = []
    counter = ncomp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, iter(succ(root)))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            v, it = work[-1]
            pushed = False
            for w in it:
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, iter(succ(w))))
                    pushed = True
                    break
                if on_stack[w]:
                    low[v] = min(low[v], index[w])
            if pushed:
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = ncomp
                    if w == v:
                        break
                ncomp += 1
    return comp


def reachable(ta: TA) -> list[int]:
    """States reachable from the initial ones, in breadth-first order."""
    seen = set(ta.init)
    order = list(dict.fromkeys(ta.init))
    i = 0
    while i < len(order):
        for d, _, _ in ta.edges[order[i]]:
            if d not in seen:
                seen.add(d)
                order.append(d)
        i += 1
    return order


def scc_info(ta: TA):
    """SCC ids, and per SCC: is it nontrivial, the marks on its inner edges, and
    does it hold an accepting state (state-based case)."""
    comp = sccs(ta.n, lambda q: [d for d, _, _ in ta.edges[q]])
    k = max(comp, default=-1) + 1
    nontrivial = [False] * k
    marks = [0] * k
    has_acc = [False] * k
    for q in range(ta.n):
        for d, m, _ in ta.edges[q]:
            if comp[d] == comp[q]:
                nontrivial[comp[q]] = True
                marks[comp[q]] |= m
        if ta.accepting is not None and q in ta.accepting:
            has_acc[comp[q]] = True
    return comp, nontrivial, marks, has_acc


def scc_members(n: int, comp: list[int]) -> dict[int, list[int]]:
    """The states of each SCC, by SCC id."""
    members: dict[int, list[int]] = {}
    for q in range(n):
        members.setdefault(comp[q], []).append(q)
    return members


def accepting_sccs(ta: TA, info) -> list[bool]:
    """Which SCCs hold an accepting cycle."""
    comp, nontrivial, marks, has_acc = info
    if ta.accepting is not None:
        return [nt and a for nt, a in zip(nontrivial, has_acc, strict=True)]
    return [nt and m == ta.all_marks for nt, m in zip(nontrivial, marks, strict=True)]


def prune(ta: TA) -> TA:
    """Keep the reachable states from which an accepting cycle is reachable."""
    ta = restrict(ta, reachable(ta))
    info = scc_info(ta)
    comp = info[0]
    good_scc = accepting_sccs(ta, info)
    pred: list[list[int]] = [[] for _ in range(ta.n)]
    for q in range(ta.n):
        for d, _, _ in ta.edges[q]:
            pred[d].append(q)
    live = {q for q in range(ta.n) if good_scc[comp[q]]}
    stack = list(live)
    while stack:
        q = stack.pop()
        for p in pred[q]:
            if p not in live:
                live.add(p)
                stack.append(p)
    return restrict(ta, [q for q in range(ta.n) if q in live])


def _acyclic_without(ta: TA, members: list[int], comp, c: int, bad) -> bool:
    """Is the SCC ``c`` acyclic once the edges ``bad(q, marks)`` are removed?"""
    local = {q: i for i, q in enumerate(members)}
    succ = [[local[d] for d, m, _ in ta.edges[q] if comp[d] == c and not bad(q, m)]
            for q in members]
    for i, s in enumerate(succ):
        if i in s:
            return False
    sub = sccs(len(members), lambda i: succ[i])
    return len(set(sub)) == len(members)


def clean_marks(ta: TA, crossing: str = "keep") -> TA:
    """Re-mark edges by SCC: edges between SCCs keep their marks (or get none
    or all, per ``crossing``: they never matter), inner edges of rejecting SCCs
    get none, and a mark that every cycle of an accepting SCC sees is put on
    all of that SCC's inner edges."""
    info = scc_info(ta)
    comp = info[0]
    good = accepting_sccs(ta, info)
    members = scc_members(ta.n, comp)
    extra = [0] * len(good)
    for c, qs in members.items():
        if not good[c]:
            continue
        for j in range(ta.nacc):
            checkpoint()
            bit = 1 << j
            if _acyclic_without(ta, qs, comp, c, lambda q, m, b=bit: bool(m & b)):
                extra[c] |= bit
    full = ta.all_marks
    edges = []
    for q in range(ta.n):
        raw = []
        for d, m, g in ta.edges[q]:
            if comp[d] != comp[q]:
                m = {"keep": m, "none": 0, "all": full}[crossing]
            elif not good[comp[q]]:
                m = 0
            else:
                m |= extra[comp[q]]
            raw.append((d, m, g))
        edges.append(group_edges(ta.alg, raw))
    return TA(ta.nacc, ta.init, edges, ta.names, ta.accepting, ta.alg)


def weak_accepting(ta: TA) -> TA:
    """State-based case: make every state of an accepting SCC accepting when
    every cycle of that SCC already passes an accepting state."""
    info = scc_info(ta)
    comp = info[0]
    good = accepting_sccs(ta, info)
    members = scc_members(ta.n, comp)
    acc = set(ta.acc)
    for c, qs in members.items():
        if good[c] and not all(q in acc for q in qs):
            if _acyclic_without(ta, qs, comp, c, lambda q, m: q in ta.acc):
                acc.update(qs)
    return with_state_marks(TA(1, ta.init, ta.edges, ta.names, acc, ta.alg))


def with_state_marks(ta: TA) -> TA:
    """State-based case: mark exactly the edges leaving accepting states."""
    edges = [group_edges(ta.alg, ((d, int(q in ta.acc), g)
                                  for d, _, g in ta.edges[q]))
             for q in range(ta.n)]
    return TA(1, ta.init, edges, ta.names, ta.accepting, ta.alg)


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def simulation(ta: TA) -> list[int]:
    """Direct simulation: ``sim[q]`` is the bitmask of states ``q2`` such that
    every edge ``q -a,m-> p`` is matched by edges ``q2 -a,m2-> p2`` with ``m``
    included in ``m2`` and ``p2`` simulating ``p`` (greatest fixpoint)."""
    n = ta.n
    alg = ta.alg
    full = (1 << n) - 1
    sim = [full] * n
    if ta.accepting is not None:  # an accepting state is simulated by accepting ones
        accmask = sum(1 << q for q in ta.accepting)
        sim = [accmask if q in ta.accepting else full for q in range(n)]
    out = ta.edges
    enabled = []
    for q in range(n):
        u = alg.false
        for _, _, g in out[q]:
            u = u | g
        enabled.append(u)
    for q in range(n):  # q2 must read every letter q reads
        checkpoint()
        for q2 in _bits(sim[q]):
            if not alg.le(enabled[q], enabled[q2]):
                sim[q] &= ~(1 << q2)
    cache: dict[tuple[int, int, int], Any] = {}

    def reach(q2: int, sp: int, m: int):
        """Letters on which ``q2`` has an edge to ``sp`` with marks above ``m``."""
        key = (q2, sp, m)
        u = cache.get(key)
        if u is None:
            u = alg.false
            for p2, m2, g2 in out[q2]:
                if sp >> p2 & 1 and not (m & ~m2):
                    u = u | g2
            cache[key] = u
        return u

    def simulates(q: int, q2: int) -> bool:
        return all(alg.le(g, reach(q2, sim[p], m)) for p, m, g in out[q])

    return _refine(sim, simulates)


def _refine(sim: list[int], simulates) -> list[int]:
    """Greatest fixpoint: drop ``q2`` from ``sim[q]`` (bitsets) until every pair
    left passes ``simulates(q, q2)``, which may read ``sim``."""
    changed = True
    while changed:
        changed = False
        for q, s in enumerate(sim):
            checkpoint()
            new = s
            for q2 in _bits(s & ~(1 << q)):
                if not simulates(q, q2):
                    new &= ~(1 << q2)
            if new != s:
                sim[q] = new
                changed = True
    return sim


def _included(alg, g, pool) -> bool:
    """Is the guard ``g`` inside the union of the guards in ``pool``?"""
    u = alg.false
    for h in pool:
        u = u | h
    return alg.le(g, u)


def quotient(ta: TA, sim: list[int]) -> TA:
    """Merge simulation-equivalent states, then drop edges to little brothers
    and initial states simulated by other initial states."""
    n = ta.n
    rep = []
    for q in range(n):
        checkpoint()
        eq = [q2 for q2 in _bits(sim[q]) if sim[q2] >> q & 1]
        rep.append(min(eq))
    reps = sorted(set(rep))
    cls = {r: i for i, r in enumerate(reps)}
    of = [cls[rep[q]] for q in range(n)]
    csim = [0] * len(reps)
    for i, r in enumerate(reps):
        checkpoint()
        for q2 in _bits(sim[r]):
            csim[i] |= 1 << of[q2]
    edges = []
    for r in reps:
        checkpoint()
        grouped = group_edges(ta.alg, ((of[d], m, g) for d, m, g in ta.edges[r]))
        edges.append(_drop_little_brothers(ta.alg, grouped, csim))
    init = sorted({of[q] for q in ta.init})
    init = [q for q in init
            if not any(q2 != q and csim[q] >> q2 & 1 for q2 in init)]
    names = [ta.names[r] for r in reps] if ta.names else []
    acc = None if ta.accepting is None else {of[q] for q in ta.accepting}
    return TA(ta.nacc, init, edges, names, acc, ta.alg)


def _drop_little_brothers(alg, edges: list[Edge], csim: list[int]) -> list[Edge]:
    kept = []
    for i, (p, m, g) in enumerate(edges):
        pool = [g2 for j, (p2, m2, g2) in enumerate(edges)
                if j != i and csim[p] >> p2 & 1 and not (m & ~m2)]
        if not (pool and _included(alg, g, pool)):
            kept.append((p, m, g))
    return kept


def reduce_sim(ta: TA) -> TA:
    """Prune, then quotient by direct simulation until nothing changes."""
    ta = prune(ta)
    for _ in range(4):
        before = (ta.n, sum(len(e) for e in ta.edges))
        ta = prune(quotient(ta, simulation(ta)))
        if (ta.n, sum(len(e) for e in ta.edges)) == before:
            break
    return ta


def transient_states(ta: TA) -> set[int]:
    """States on no cycle: whether they are accepting never matters."""
    comp, nontrivial, _, _ = scc_info(ta)
    return {q for q in range(ta.n) if not nontrivial[comp[q]]}


def with_accepting(ta: TA, accepting: set[int]) -> TA:
    return with_state_marks(TA(1, ta.init, ta.edges, ta.names, accepting, ta.alg))


def merge_initial(ta: TA) -> TA:
    """One fresh initial state with the union of the initial states' edges."""
    raw = [e for q in ta.init for e in ta.edges[q]]
    edges = ta.edges + [group_edges(ta.alg, raw)]
    names = ta.names + [" | ".join(ta.names[q] for q in ta.init)] if ta.names else []
    return TA(ta.nacc, [ta.n], edges, names, set(ta.acc), ta.alg)


def size_key(ta: TA) -> tuple[int, int]:
    return (ta.n, sum(len(e) for e in ta.edges))
