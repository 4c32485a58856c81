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
from ..ltl.nnf import negate
from ..ltl.syntax import Formula
from ._cubes import TOP, Cube, conj
from ._vwaa import is_gf
from .reduce import TA, accepting_sccs, group_edges, scc_info

DNF_LIMIT = 64  # largest DNF of a condition (else the condition stays in rest)
STAY_LIMIT = 16  # largest DNF of a negated condition (else stay on ``true``)


def prop_dnf(f: Formula, bit: dict[str, int], limit: int) -> list[Cube] | None:
    """The cubes of the NNF propositional formula ``f``, or ``None`` when
    there would be more than ``limit`` of them."""
    op = f.op
    if op == S.TRUE:
        return [TOP]
    if op == S.FALSE:
        return []
    if op == S.AP:
        return [(1 << bit[f.name], 0)]
    if op == S.NOT:
        return [(0, 1 << bit[f.args[0].name])]
    parts = [prop_dnf(a, bit, limit) for a in f.args]
    if any(p is None for p in parts):
        return None
    if op == S.OR:
        out = list(dict.fromkeys(c for p in parts for c in p))
        return out if len(out) <= limit else None
    acc = [TOP]
    for p in parts:  # op == S.AND
        acc = list(dict.fromkeys(c for a in acc for b in p
                                 if (c := conj(a, b)) is not None))
        if len(acc) > limit:
            return None
    return acc


def split_gf(f: Formula, bit: dict[str, int]):
    """``(conditions, rest)`` of the NNF formula ``f``: per ``G F p`` conjunct
    the pair (DNF of ``p``, DNF of ``!p`` or ``None`` when that is large),
    and the conjunction of the other conjuncts."""
    args = f.args if f.op == S.AND else (f,)
    conds, rest = [], []
    for a in args:
        cubes = prop_dnf(a.args[0].args[0], bit, DNF_LIMIT) if is_gf(a) else None
        if cubes is None:
            rest.append(a)
            continue
        stay = prop_dnf(negate(a.args[0].args[0]), bit, STAY_LIMIT)
        conds.append((tuple(cubes), None if stay is None else tuple(stay)))
    return conds, S.And(*rest)


def _meet(a, b) -> list[Cube]:
    """The DNF ``a & b`` of two DNFs."""
    return list(dict.fromkeys(c for x in a for y in b if (c := conj(x, y)) is not None))


def counter_product(conds, rest: TA | None, nvars: int,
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
        rest = TA(1, [0], [[(0, 1, (TOP,))]], ["true"], {0}, nvars)
    info = scc_info(rest)
    comp = info[0]
    good = accepting_sccs(rest, info)
    mixed = [False] * len(good)
    for q in range(rest.n):
        if q not in rest.accepting:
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
        q, lvl = keys[i]
        c = comp[q]
        acc = good[c] and lvl == top[c]
        if acc:
            accepting.add(i)
        i += 1
        edges.append(group_edges(_level_edges(q, lvl, conds, rest, comp, top, state,
                                              int(acc))))
    names = [rest.names[q] + f" #{lvl}" if rest.names else f"#{lvl}"
             for q, lvl in keys]
    return TA(1, init, edges, names, accepting, nvars)


def _level_edges(q, lvl, conds, rest: TA, comp, top, state, mark: int):
    """The product edges ``(dst, mark, cubes)`` of ``(q, lvl)``. A letter that
    meets several conditions in a row climbs all of them at once (as in Gastin
    & Oddoux's degeneralization), so robots may reach their targets together."""
    c = comp[q]
    j = 0 if lvl == top[c] else lvl  # the accepting level restarts the count
    raw = []
    for d, _, cs in rest.edges[q]:
        if comp[d] != c or top[c] == 0:  # a new SCC, or no counter here
            raw.append((state(d, top[comp[d]]), mark, cs))
            continue
        raw.extend(_climb(d, j, list(cs), conds, q in rest.accepting, top[c], state,
                          mark))
    return raw


def _climb(d, j, cubes, conds, q_accepting: bool, top: int, state, mark: int):
    """Edges to ``d`` from level ``j`` on ``cubes``: stay at the first level
    ``i >= j`` whose condition fails, or reach ``top`` when all hold."""
    raw = []
    for i in range(j, top):
        if i == len(conds):  # the rest's condition: is the source accepting?
            if not q_accepting:
                raw.append((state(d, i), mark, cubes))
                return raw
            continue
        hit, stay = conds[i]
        low = _meet(cubes, stay if stay is not None else [TOP])
        if low:
            raw.append((state(d, i), mark, low))
        cubes = _meet(cubes, hit)
        if not cubes:
            return raw
    raw.append((state(d, top), mark, cubes))
    return raw
