"""The direct counter automaton for many ``G F p`` conjuncts.

``G F p1 & ... & G F pk & rest`` (``pj`` propositional): the generalized
automaton of the ``G F`` part has one state whose edges are all subsets of
the ``pj``, so it is built directly instead, as the degeneralized counter
(Gastin & Oddoux, section 5): levels ``0..K``, from level ``j`` stay while
``pj`` fails and go up when it holds (past every following condition the
same letter meets), level ``K`` accepting and read as level 0; the run
starts at level 0 (or at ``K`` when that is smaller). The Büchi automaton
of ``rest`` (built by the usual pipeline) is folded in as one more
condition of the counter, "the rest's state is accepting", so the product
has at most ``|rest| x (K + 1)`` states.

A run visits level ``K`` infinitely often iff it meets every condition in
turn infinitely often, i.e. each ``pj`` holds infinitely often and the rest's
run is accepting; the product's runs are exactly the pairs of the two runs.
"""

from __future__ import annotations

from ..ltl import syntax as S
from ..ltl.budget import checkpoint
from ..ltl.syntax import Formula
from ._vwaa import is_gf
from .reduce import TA, accepting_sccs, group_edges, scc_info

STAY_ON_NEGATION = True  # a level waits on ``!pj`` (else on ``true``)


def split_gf(f: Formula, alg):
    """``(conditions, rest)`` of the NNF formula ``f``: per ``G F p`` conjunct
    the pair (guard of ``p``, guard of ``!p``, or ``None`` to wait on
    ``true``), and the conjunction of the other conjuncts."""
    args = f.args if f.op == S.AND else (f,)
    conds, rest = [], []
    for a in args:
        if not is_gf(a):
            rest.append(a)
            continue
        hit = alg.of(a.args[0].args[0])
        conds.append((hit, alg.neg(hit) if STAY_ON_NEGATION else None))
    return conds, S.And(*rest)


def counter_product(conds, rest: TA | None, alg,
                    start_accepting: bool = True) -> TA:
    """The state-based Büchi automaton of ``G F p1 & ... & G F pk & rest``
    (``rest`` a pruned state-based Büchi automaton, ``None`` for ``true``).

    SCC-aware, like :func:`._gba.degeneralize`: the counter runs only inside
    the rest's accepting SCCs (a run stays in one SCC from some point on), with
    the rest's condition only where that SCC has rejecting states; a state of
    another SCC gets one level, which is not accepting, and an edge into a new
    SCC starts at its accepting level (which restarts the count).
    ``start_accepting=False`` starts at level 0 instead: the same edges, so
    the same language, but the initial state is not accepting."""
    if rest is None:
        rest = TA(1, [0], [[(0, 1, alg.true)]], ["true"], {0}, alg)
    info = scc_info(rest)
    comp = info[0]
    good = accepting_sccs(rest, info)
    mixed = [False] * len(good)
    for q in range(rest.n):
        if q not in rest.acc:
            mixed[comp[q]] = True
    top = [len(conds) + int(m) if g else 0 for g, m in zip(good, mixed, strict=True)]
    index: dict[tuple[int, int], int] = {}
    keys: list[tuple[int, int]] = []

    def state(q: int, lvl: int) -> int:
        key = (q, lvl)
        if key not in index:
            index[key] = len(keys)
            keys.append(key)
        return index[key]

    init = [state(q, top[comp[q]] if start_accepting or not conds else 0)
            for q in rest.init]
    accepting = set()
    edges = []
    i = 0
    while i < len(keys):
        checkpoint()
        q, lvl = keys[i]
        c = comp[q]
        acc = good[c] and lvl == top[c]
        if acc:
            accepting.add(i)
        i += 1
        edges.append(group_edges(alg, _level_edges(q, lvl, conds, rest, comp, top,
                                                   state, int(acc))))
    names = [rest.names[q] + f" #{lvl}" if rest.names else f"#{lvl}"
             for q, lvl in keys]
    return TA(1, init, edges, names, accepting, alg)


def _level_edges(q, lvl, conds, rest: TA, comp, top, state, mark: int):
    """The product edges ``(dst, mark, guard)`` of ``(q, lvl)``. A letter that
    meets several conditions in a row climbs all of them at once (as in Gastin
    & Oddoux's degeneralization), so robots may reach their targets together."""
    c = comp[q]
    j = 0 if lvl == top[c] else lvl  # the accepting level restarts the count
    raw = []
    for d, _, g in rest.edges[q]:
        if comp[d] != c or top[c] == 0:  # a new SCC, or no counter here
            raw.append((state(d, top[comp[d]]), mark, g))
            continue
        raw.extend(_climb(rest.alg, d, j, g, conds, q in rest.acc, top[c],
                          state, mark))
    return raw


def _climb(alg, d, j, g, conds, q_accepting: bool, top: int, state, mark: int):
    """Edges to ``d`` from level ``j`` on the letters ``g``: stay at the first
    level ``i >= j`` whose condition fails, or reach ``top`` when all hold."""
    raw = []
    for i in range(j, top):
        if i == len(conds):  # the rest's condition: is the source accepting?
            if not q_accepting:
                raw.append((state(d, i), mark, g))
                return raw
            continue
        hit, stay = conds[i]
        low = g if stay is None else g & stay
        if not alg.is_false(low):
            raw.append((state(d, i), mark, low))
        g = g & hit
        if alg.is_false(g):
            return raw
    raw.append((state(d, top), mark, g))
    return raw
