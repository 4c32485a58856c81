"""LTL -> state-based Büchi automaton, after Gastin & Oddoux (CAV 2001, ltl2ba).

Pipeline: simplify and put in negation normal form; very weak alternating
automaton (:mod:`._vwaa`); transition-based generalized Büchi automaton built on
the fly with the paper's simplifications (:mod:`._gba`); SCC-based cleaning of
acceptance marks and direct-simulation reduction of the TGBA; SCC-aware
degeneralization; and the same reductions on the state-based automaton
(:mod:`.reduce`); when the language is an obligation and that is smaller, the
minimal weak deterministic automaton (:mod:`._wdba`). Many ``G F p``
conjuncts skip the generalized automaton (whose edges would be all their
subsets): their counter is built directly, with the rest's automaton folded in
(:mod:`._gf`). The result reads letter 0
on its first edge from an initial state and accepts when it visits accepting
states infinitely often.

Guards are exact sets of letters all through (truth tables or BDDs, see
:mod:`._guards`), never DNFs, and become propositional formulas only in the
final :class:`~ltlsym.automata.nba.NBA`. ``limits`` (an
:class:`ltlsym.limits.Limits`) are checked in every loop that can grow.
"""

from __future__ import annotations

import itertools
from functools import lru_cache
from typing import Any

from ..ltl import syntax as S
from ..ltl.budget import active, checkpoint
from ..ltl.nnf import negate, nnf
from ..ltl.simplify import simplify as _simplify
from ..ltl.syntax import Formula, atoms
from ._gba import build_gba, degeneralize
from ._gf import counter_product, split_gf
from ._guards import algebra
from ._vwaa import SHALLOW
from ._wdba import minimize_wdba
from .nba import NBA, Edge, Guard
from .reduce import (
    TA,
    clean_marks,
    merge_initial,
    prune,
    reachable,
    reduce_sim,
    size_key,
    transient_states,
    weak_accepting,
    with_accepting,
)


def translate(formula: Formula, simplify: bool = True, limits=None) -> NBA:
    """The Büchi automaton (nba) of ``formula`` over the propositions it names:
    the reduced translation, or the minimal weak deterministic automaton when
    the language is an obligation and that one is smaller.

    Raises :class:`~ltlsym.ltl.syntax.FormulaTooDeep` (bad input) for formulas
    nested deeper than ``MAX_DEPTH`` and :class:`~ltlsym.errors.ResourceLimit`
    when ``limits`` are reached."""
    S.check_depth(formula)
    with active(limits):
        aps = atoms(formula)
        alg = algebra(aps)
        ba = translate_ba(formula, aps, simplify, alg)
        if 1 < ba.n <= WDBA_LIMIT:
            wdba = minimize_wdba(
                ba, lambda: translate_ba(negate(formula), aps, False, alg),
                lambda cand: size_key(cand) < size_key(ba))
            if wdba is not None:
                ba = wdba
        return to_nba(ba, aps)


WDBA_LIMIT = 40  # try the minimal weak deterministic automaton up to this size


def translate_ba(formula: Formula, aps: tuple[str, ...], simplify: bool,
                 alg=None) -> TA:
    """The reduced state-based Büchi automaton of ``formula`` (before any
    determinization) over the propositions ``aps``, its guards in the algebra
    ``alg`` (by default :func:`._guards.algebra`'s, whose variable order is
    its own: propositions are looked up by name, ``alg.bit``)."""
    alg = algebra(aps) if alg is None else alg
    f = formula
    if simplify:
        f = _simplify(f)
    f = normalize(nnf(f))
    if simplify:
        folded = fold_constants(f, alg)
        if folded is not f:
            f = normalize(nnf(_simplify(folded)))
    conds, rest = split_gf(f, alg)
    if len(conds) >= GF_DIRECT:
        return gf_ba(in_formula_order(conds, formula, alg), rest, alg)
    if len(conds) >= GF_COMPARE:  # the counter when it is not larger
        return min(gf_ba(in_formula_order(conds, formula, alg), rest, alg),
                   gba_ba(f, alg), key=size_key)
    return gba_ba(f, alg)


def first_appearance(formula: Formula) -> dict[str, int]:
    """Each proposition's index in order of first appearance in ``formula``."""
    seen: dict[str, int] = {}
    stack = [formula]
    while stack:
        g = stack.pop()
        if g.op == S.AP:
            seen.setdefault(str(g.name), len(seen))
        stack.extend(reversed(g.args))
    return seen


def in_formula_order(conds, formula: Formula, alg):
    """The ``G F`` conditions ordered by where their last proposition first
    appears in the user's ``formula`` (simplification may reorder conjuncts): for
    ``phi_task & phi_com`` the meeting is the counter's last level, so the
    accepting visit comes with it. Any order gives the same language."""
    where = first_appearance(formula)
    rank = {alg.bit[p]: i for p, i in where.items() if p in alg.bit}

    def key(cond) -> int:
        bits = alg.support(cond[0])
        return max((rank[b] for b in _bits(bits) if b in rank), default=len(rank))

    return sorted(conds, key=key)


GF_DIRECT = 5  # from this many ``G F p`` conjuncts on, build their counter directly
GF_COMPARE = 2  # from this many on, also build the counter and keep the smaller
REDUCE_WORK = 5000  # the direct counter is reduced further up to states x edges


SPLIT_STATES = 256  # beyond this many states, rebuild deciding X (a | b) late


def gba_ba(f: Formula, alg) -> TA:
    """The Büchi automaton of the normalized NNF ``f`` through the
    generalized automaton (the Gastin & Oddoux pipeline); when guessing the
    disjuncts under ``X`` early gives more than ``SPLIT_STATES`` states, they
    are decided late instead (see :mod:`._vwaa`)."""
    gba = build_gba(f, alg, max_states=SPLIT_STATES)
    if gba is None:
        gba = build_gba(f, alg, delay=True)
    assert gba is not None  # no state bound: always built
    tgba = clean_marks(reduce_sim(clean_marks(prune(gba))))
    return best_ba(tgba)


def gf_ba(conds, rest: Formula, alg) -> TA:
    """The Büchi automaton of ``G F p1 & ... & G F pk & rest``: the counter
    of the ``pj`` built directly, with the rest's automaton folded in; the
    usual reductions only while the product is small (they are quadratic)."""
    rest_ba = None if rest is S.true else gba_ba(rest, alg)
    # a non-accepting initial state (level 0) unless that is larger: the
    # accepting states are then only those that completed a round
    ba = min((prune(counter_product(conds, rest_ba, alg, start))
              for start in (False, True)), key=size_key)
    if 0 < ba.n * sum(len(e) for e in ba.edges) <= REDUCE_WORK:
        ba = min(ba, reduce_ba(ba), key=size_key)
    return ba


def _orders(tgba: TA) -> list[list[int]]:
    """Orders of the acceptance sets worth trying in the degeneralization."""
    ident = list(range(tgba.nacc))
    if tgba.n > ORDER_LIMIT or tgba.nacc < 2:
        return [ident]
    if tgba.nacc <= 3:
        return [list(o) for o in itertools.permutations(ident)]
    return [ident, ident[::-1]]


def best_ba(tgba: TA) -> TA:
    """Degeneralize and reduce; for small automata try each set order and both
    initial levels, and keep the smallest Büchi automaton."""
    ba = reduce_ba(degeneralize(tgba))
    if ba.n > VARIANT_LIMIT:
        return ba
    seen = set()
    for order in _orders(tgba):
        for start in (True, False):
            raw = degeneralize(tgba, order, start_accepting=start)
            key = (tuple(raw.init), tuple(map(tuple, raw.edges)),
                   frozenset(raw.acc))
            if key not in seen:
                seen.add(key)
                ba = min(ba, reduce_ba(raw), key=size_key)
    return ba


@lru_cache(maxsize=1 << 16)
def is_gf_fg_combination(f: Formula) -> bool:
    """Is ``f`` an and/or of ``G F a`` and ``F G a`` (under any further ``G``
    or ``F``): prefix-independent by its shape, it holds at every position or
    at none."""
    if f.op in (S.AND, S.OR):
        return all(is_gf_fg_combination(a) for a in f.args)
    if f.op in (S.GLOBALLY, S.FINALLY):
        inner = f.args[0].op
        return inner == (S.FINALLY if f.op == S.GLOBALLY else S.GLOBALLY) or \
            is_gf_fg_combination(f.args[0])
    return False


def _strip_next(f: Formula) -> Formula:
    while f.op == S.NEXT:
        f = f.args[0]
    return f


_normal: dict[Formula, Formula] = {}


def normalize(f: Formula) -> Formula:
    """Language-preserving rewrites of an NNF formula that shrink the automaton:
    ``G (a & b) = G a & G b``; for an and/or ``s`` of ``G F``, ``F G``
    (:func:`is_gf_fg_combination`): ``X s = F s = G s = s``,
    ``F (a & s) = F a & s``, ``G (a | s) = G a | s``, ``F (a | b) = F a | F b``
    (to expose those); ``G F (a & F b) =
    G F a & G F b`` and ``G F X a = G F a``, ``G X F a = G F a``. Memoised;
    deep formulas are normalized children first (shallow recursion)."""
    out = _normal.get(f)
    if out is not None:
        return out
    if f.depth > SHALLOW:
        for g in S.subformulas(f):
            if g not in _normal:
                checkpoint()
                is_gf_fg_combination(g)
                _normal[g] = _normalize(g)
        return _normal[f]
    out = _normal[f] = _normalize(f)
    return out


def _normalize(f: Formula) -> Formula:
    if not f.args:
        return f
    args = tuple(normalize(a) for a in f.args)
    op = f.op
    if op in (S.NEXT, S.FINALLY, S.GLOBALLY) and is_gf_fg_combination(args[0]):
        return args[0]
    if op == S.GLOBALLY:
        a = args[0]
        if a.op == S.AND:
            return normalize(S.And(*(S.G(b) for b in a.args)))
        if a.op == S.NEXT and _strip_next(a).op == S.FINALLY:
            return normalize(S.G(_strip_next(a)))
        if a.op == S.OR and any(is_gf_fg_combination(b) for b in a.args):
            rest = [b for b in a.args if not is_gf_fg_combination(b)]
            susp = [b for b in a.args if is_gf_fg_combination(b)]
            return normalize(S.Or(S.G(S.Or(*rest)), *susp)) if rest else S.Or(*susp)
        if a.op == S.FINALLY:
            return _gf(a.args[0])
    if op == S.UNTIL and args[1].op == S.OR and S.G(args[0]) in args[1].args:
        rest = [b for b in args[1].args if b is not S.G(args[0])]
        return normalize(S.W(args[0], S.Or(*rest)))  # a U (b | G a) = a W b
    if op == S.FINALLY:
        a = args[0]
        if a.op == S.OR and any(b.op == S.AND and any(map(is_gf_fg_combination, b.args))
                                for b in a.args):
            return normalize(S.Or(*(S.F(b) for b in a.args)))
        if a.op == S.AND and any(is_gf_fg_combination(b) for b in a.args):
            rest = [b for b in a.args if not is_gf_fg_combination(b)]
            susp = [b for b in a.args if is_gf_fg_combination(b)]
            return normalize(S.And(S.F(S.And(*rest)), *susp)) if rest else S.And(*susp)
    if op in (S.AND, S.OR):
        args = _weaken(op, args)
        out = _absorb(op, (S.And if op == S.AND else S.Or)(*args))
        return out if out.op != op or out.args == args else normalize(out)
    return Formula(op, args, f.name)


def _weaken(op: str, args: tuple[Formula, ...]) -> tuple[Formula, ...]:
    """``a U b | G a = a W b``, ``a M b | G b = a R b``; ``a W b & F b = a U b``,
    ``a R b & F a = a M b`` (the ``G`` or ``F`` operand is then dropped)."""
    present = set(args)
    pairs = ([(S.UNTIL, S.WEAK_UNTIL, S.GLOBALLY, 0), (S.STRONG_RELEASE, S.RELEASE,
                                                     S.GLOBALLY, 1)]
             if op == S.OR else
             [(S.WEAK_UNTIL, S.UNTIL, S.FINALLY, 1), (S.RELEASE, S.STRONG_RELEASE,
                                                    S.FINALLY, 0)])
    out = list(args)
    for a in args:
        for src, dst, unary, side in pairs:
            if a.op == src:
                partner = Formula(unary, (a.args[side],))
                if partner in present and a in out:
                    out[out.index(a)] = Formula(dst, a.args)
                    if partner in out:
                        out.remove(partner)
    return tuple(out)


def _absorb(op: str, f: Formula) -> Formula:
    """``a & (a & b | c) = a & (b | c)`` and ``a & (a | c) = a``; dually for
    ``|``: drop from the children of a child what a sibling already says."""
    if f.op != op:
        return f
    dual = S.OR if op == S.AND else S.AND
    siblings = set(f.args)
    build, build_dual = (S.And, S.Or) if op == S.AND else (S.Or, S.And)
    args = []
    for a in f.args:
        if a.op == dual:
            parts: list[Formula] | None = []
            for d in a.args:
                if d in siblings:  # a & (a | c) = a
                    parts = None
                    break
                if d.op == op:
                    d = build(*(c for c in d.args if c not in siblings))
                assert parts is not None
                parts.append(d)
            if parts is None:
                continue
            a = build_dual(*parts)
        args.append(a)
    return build(*args)


def _gf(a: Formula) -> Formula:
    """``G F a``, with ``X`` stripped and eventualities under ``&`` pulled out."""
    a = _strip_next(a)
    if a.op == S.FINALLY:
        return _gf(a.args[0])
    if a.op == S.AND:
        plain, pulled = [], []
        for b in a.args:
            core = _strip_next(b)
            if core.op == S.FINALLY:
                pulled.append(_gf(core.args[0]))
            elif is_gf_fg_combination(b):
                pulled.append(b)
            else:
                plain.append(b)
        if pulled:
            return S.And(*([_gf(S.And(*plain))] if plain else []), *pulled)
    if a.op == S.TRUE:
        return S.true
    return S.G(S.F(a))


FOLD_CHECKS = 16  # emptiness checks per formula
FOLD_SIZE = 40  # largest subformula (in nodes) checked


def fold_constants(f: Formula, alg) -> Formula:
    """Replace valid disjunctions by ``true`` and unsatisfiable conjunctions by
    ``false`` (proper subformulas with temporal operators, checked by the
    emptiness of their generalized Büchi automata or their negations'), top
    down, at most ``FOLD_CHECKS`` checks; an explicit stack, so any depth."""
    budget = FOLD_CHECKS

    def empty(g: Formula) -> bool:
        gba = build_gba(normalize(g), alg, delay=True)
        return gba is not None and prune(gba).n == 0

    values: list[Formula] = []
    work: list[tuple[bool, Formula, bool]] = [(False, f, True)]
    while work:
        built, g, root = work.pop()
        if built:  # the children's results are the last values
            k = len(g.args)
            args = tuple(values[-k:])
            del values[-k:]
            values.append(_rebuilt(g, args))
            continue
        if not g.args or not g.temporal:
            values.append(g)
            continue
        if (g.op == S.OR or not root) and g.op in (S.AND, S.OR) and budget > 0 \
                and S.size(g, FOLD_SIZE) <= FOLD_SIZE:
            budget -= 1
            checkpoint()
            if g.op == S.OR and empty(negate(g)):
                values.append(S.true)
                continue
            if g.op == S.AND and empty(g):
                values.append(S.false)
                continue
        work.append((True, g, root))
        work.extend((False, a, False) for a in reversed(g.args))
    return values[0]


def _rebuilt(g: Formula, args: tuple[Formula, ...]) -> Formula:
    if all(a is b for a, b in zip(args, g.args, strict=True)):
        return g
    if g.op in (S.AND, S.OR):
        return (S.And if g.op == S.AND else S.Or)(*args)
    return Formula(g.op, args, g.name)


ORDER_LIMIT = 12  # TGBAs up to this size try several orders of their sets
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
            for acc in (cand.acc | free, cand.acc - free):
                if acc != cand.accepting:
                    tried.append(reduce_sim(weak_accepting(with_accepting(cand, acc))))
    return min(tried, key=size_key)


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def to_nba(ba: TA, aps: tuple[str, ...]) -> NBA:
    """Number the states breadth-first from the initial ones; one edge per pair,
    its guard the union of the TA's guards as a propositional formula."""
    if ba.n == 0 or not ba.init:  # empty language: one rejecting state
        return NBA(aps, 1, frozenset({0}), frozenset(), (), ("false",))
    alg = ba.alg
    order = reachable(ba)
    new = {q: k for k, q in enumerate(order)}
    edges = []
    for q in order:
        checkpoint()
        by: dict[int, Any] = {}
        for d, _, g in ba.edges[q]:
            by[new[d]] = (by[new[d]] | g) if new[d] in by else g
        for d in sorted(by):
            if not alg.is_false(by[d]):
                edges.append(Edge(new[q], Guard(alg.to_formula(by[d])), d))
    names = tuple(ba.names[q] for q in order) if ba.names else ()
    return NBA(aps, len(order), frozenset(new[q] for q in ba.init),
               frozenset(new[q] for q in ba.acc), tuple(edges), names)
