"""LTL -> state-based Büchi automaton, after Gastin & Oddoux (CAV 2001, ltl2ba).

Pipeline: simplify and put in negation normal form; very weak alternating
automaton (:mod:`._vwaa`); transition-based generalized Büchi automaton built on
the fly with the paper's simplifications (:mod:`._gba`); SCC-based cleaning of
acceptance marks and direct-simulation reduction of the TGBA; SCC-aware
degeneralization; and the same reductions on the state-based automaton
(:mod:`.reduce`). The result reads letter 0 on its first edge from an initial
state and accepts when it visits accepting states infinitely often.
"""

from __future__ import annotations

from ..ltl import syntax as S
from ..ltl.nnf import nnf
from ..ltl.syntax import Formula, atoms
from ._cubes import minimize
from ._gba import build_gba, degeneralize
from .nba import NBA, Cube, Edge, Guard
from .reduce import (
    TA,
    clean_marks,
    merge_initial,
    prune,
    reduce_sim,
    size_key,
    transient_states,
    weak_accepting,
    with_accepting,
)


def translate(formula: Formula, simplify: bool = True) -> NBA:
    """The Büchi automaton (nba) of ``formula`` over the propositions it names."""
    aps = atoms(formula)
    f = formula
    if simplify:
        from ..ltl.simplify import simplify as _simplify

        f = _simplify(f)
    f = split_globally(nnf(f))
    bit = {p: i for i, p in enumerate(aps)}
    tgba = reduce_sim(clean_marks(prune(build_gba(f, bit))))
    tgba = clean_marks(tgba)
    ba = reduce_ba(degeneralize(tgba))
    if ba.n <= VARIANT_LIMIT:
        ba = min(ba, reduce_ba(degeneralize(tgba, start_accepting=False)), key=size_key)
    return to_nba(ba, aps)


def split_globally(f: Formula) -> Formula:
    """``G (a & b)`` as ``G a & G b``, everywhere: each ``G F p`` conjunct then
    becomes one Büchi-style VWAA state (:mod:`._vwaa`)."""
    if not f.args:
        return f
    args = tuple(split_globally(a) for a in f.args)
    if f.op == S.GLOBALLY and args[0].op == S.AND:
        return S.And(*(S.G(a) for a in args[0].args))
    return Formula(f.op, args, f.name)


VARIANT_LIMIT = 40  # try acceptance / initial-state variants up to this size


def reduce_ba(ba: TA) -> TA:
    """Prune, widen acceptance over weak SCCs, quotient by simulation; on small
    automata also try the free choices (acceptance of transient states, one
    merged initial state) and keep the smallest result."""
    ba = prune(ba)
    if ba.n == 0:
        return ba
    best = reduce_sim(weak_accepting(ba))
    if best.n > VARIANT_LIMIT:
        return best
    tried = [best]
    if len(best.init) > 1:
        tried.append(reduce_sim(weak_accepting(merge_initial(best))))
    for cand in list(tried):
        free = transient_states(cand)
        if free:
            for acc in (cand.accepting | free, cand.accepting - free):
                if acc != cand.accepting:
                    tried.append(reduce_sim(weak_accepting(with_accepting(cand, acc))))
    return min(tried, key=size_key)


def _guard(cubes, aps: tuple[str, ...]) -> Guard:
    out = []
    for pos, neg in minimize(cubes):
        out.append(Cube(frozenset(aps[i] for i in _bits(pos)),
                        frozenset(aps[i] for i in _bits(neg))))
    out.sort(key=lambda c: (len(c.pos) + len(c.neg), sorted(c.pos), sorted(c.neg)))
    return Guard(tuple(out))


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def to_nba(ba: TA, aps: tuple[str, ...]) -> NBA:
    """Number the states breadth-first from the initial ones; one edge per pair."""
    if ba.n == 0 or not ba.init:  # empty language: one rejecting state
        return NBA(aps, 1, frozenset({0}), frozenset(), (), ("false",))
    order = list(dict.fromkeys(ba.init))
    seen = set(order)
    i = 0
    while i < len(order):
        for d, _, _ in ba.edges[order[i]]:
            if d not in seen:
                seen.add(d)
                order.append(d)
        i += 1
    new = {q: k for k, q in enumerate(order)}
    edges = []
    for q in order:
        by: dict[int, list] = {}
        for d, _, cs in ba.edges[q]:
            by.setdefault(new[d], []).extend(cs)
        for d in sorted(by):
            edges.append(Edge(new[q], _guard(by[d], aps), d))
    names = tuple(ba.names[q] for q in order) if ba.names else ()
    return NBA(aps, len(order), frozenset(new[q] for q in ba.init),
               frozenset(new[q] for q in ba.accepting), tuple(edges), names)
