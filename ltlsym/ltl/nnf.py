"""Negation normal form: negations pushed down to the propositions.

``->`` and ``<->`` are expanded; ``F G W M`` are kept as operators (not unfolded
into ``U``/``R``) so the simplifier and translator can exploit them. Dualities:
``!X a = X !a``, ``!F a = G !a``, ``!(a U b) = !a R !b``, ``!(a W b) = !a M !b``.
"""

from __future__ import annotations

from collections.abc import Callable

from . import syntax as S
from .syntax import Formula

_DUAL = {
    S.AND: S.OR, S.OR: S.AND, S.NEXT: S.NEXT, S.FINALLY: S.GLOBALLY,
    S.GLOBALLY: S.FINALLY, S.UNTIL: S.RELEASE, S.RELEASE: S.UNTIL,
    S.WEAK_UNTIL: S.STRONG_RELEASE, S.STRONG_RELEASE: S.WEAK_UNTIL,
}
_BUILD: dict[str, Callable[..., Formula]] = {
    S.AND: S.And, S.OR: S.Or, S.NEXT: S.X, S.FINALLY: S.F, S.GLOBALLY: S.G,
    S.UNTIL: S.U, S.RELEASE: S.R, S.WEAK_UNTIL: S.W, S.STRONG_RELEASE: S.M,
}

_memo: dict[tuple[Formula, bool], Formula] = {}


def nnf(f: Formula) -> Formula:
    """The negation normal form of ``f`` (same language)."""
    return _nnf(f, False)


def negate(f: Formula) -> Formula:
    """The negation normal form of ``!f``."""
    return _nnf(f, True)


def _nnf(f: Formula, neg: bool) -> Formula:
    """The NNF of ``f`` (of ``!f`` when ``neg``): children first, with an explicit
    stack, so any depth works; memoised per ``(formula, polarity)``."""
    key = (f, neg)
    out = _memo.get(key)
    if out is not None:
        return out
    stack = [key]
    while stack:
        g, n = stack[-1]
        if (g, n) in _memo:
            stack.pop()
            continue
        missing = [k for k in _needs(g, n) if k not in _memo]
        if missing:
            stack.extend(missing)
            continue
        stack.pop()
        _memo[(g, n)] = _compute(g, n)
    return _memo[key]


def _needs(f: Formula, neg: bool) -> list[tuple[Formula, bool]]:
    """The ``(subformula, polarity)`` pairs :func:`_compute` reads."""
    op = f.op
    if op in (S.TRUE, S.FALSE, S.AP):
        return []
    if op == S.NOT:
        return [(f.args[0], not neg)]
    if op == S.IMPLIES:
        return [(f.args[0], not neg), (f.args[1], neg)]
    if op == S.EQUIV:
        return [(a, p) for a in f.args for p in (False, True)]
    return [(a, neg) for a in f.args]


def _compute(f: Formula, neg: bool) -> Formula:
    """One node, its children's normal forms already in ``_memo``."""
    op = f.op
    if op == S.TRUE:
        return S.false if neg else S.true
    if op == S.FALSE:
        return S.true if neg else S.false
    if op == S.AP:
        return S.Not(f) if neg else f
    m = _memo
    if op == S.NOT:
        return m[(f.args[0], not neg)]
    if op == S.IMPLIES:
        a, b = f.args
        if neg:  # !(a -> b) = a & !b
            return S.And(m[(a, False)], m[(b, True)])
        return S.Or(m[(a, True)], m[(b, False)])
    if op == S.EQUIV:
        a, b = f.args
        pa, na, pb, nb = m[(a, False)], m[(a, True)], m[(b, False)], m[(b, True)]
        if neg:  # !(a <-> b) = (a & !b) | (!a & b)
            return S.Or(S.And(pa, nb), S.And(na, pb))
        return S.Or(S.And(pa, pb), S.And(na, nb))
    build = _BUILD[_DUAL[op] if neg else op]
    return build(*(m[(a, neg)] for a in f.args))


def is_nnf(f: Formula) -> bool:
    """Is ``f`` in negation normal form (``!`` only on propositions, no -> <->)?"""
    for g in S.subformulas(f):
        if g.op == S.NOT and g.args[0].op != S.AP:
            return False
        if g.op in (S.IMPLIES, S.EQUIV):
            return False
    return True
