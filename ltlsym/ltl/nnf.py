"""Negation normal form: negations pushed down to the propositions.

``->`` and ``<->`` are expanded; ``F G W M`` are kept as operators (not unfolded
into ``U``/``R``) so the simplifier and translator can exploit them. Dualities:
``!X a = X !a``, ``!F a = G !a``, ``!(a U b) = !a R !b``, ``!(a W b) = !a M !b``.
"""

from __future__ import annotations

from . import syntax as S
from .syntax import Formula

_DUAL = {
    S.AND: S.OR, S.OR: S.AND, S.NEXT: S.NEXT, S.FINALLY: S.GLOBALLY,
    S.GLOBALLY: S.FINALLY, S.UNTIL: S.RELEASE, S.RELEASE: S.UNTIL,
    S.WEAK_UNTIL: S.STRONG_RELEASE, S.STRONG_RELEASE: S.WEAK_UNTIL,
}
_BUILD = {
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
    key = (f, neg)
    out = _memo.get(key)
    if out is None:
        out = _memo[key] = _compute(f, neg)
    return out


def _compute(f: Formula, neg: bool) -> Formula:
    op = f.op
    if op == S.TRUE:
        return S.false if neg else S.true
    if op == S.FALSE:
        return S.true if neg else S.false
    if op == S.AP:
        return S.Not(f) if neg else f
    if op == S.NOT:
        return _nnf(f.args[0], not neg)
    if op == S.IMPLIES:
        a, b = f.args
        if neg:  # !(a -> b) = a & !b
            return S.And(_nnf(a, False), _nnf(b, True))
        return S.Or(_nnf(a, True), _nnf(b, False))
    if op == S.EQUIV:
        a, b = f.args
        pa, na, pb, nb = _nnf(a, False), _nnf(a, True), _nnf(b, False), _nnf(b, True)
        if neg:  # !(a <-> b) = (a & !b) | (!a & b)
            return S.Or(S.And(pa, nb), S.And(na, pb))
        return S.Or(S.And(pa, pb), S.And(na, nb))
    build = _BUILD[_DUAL[op] if neg else op]
    return build(*(_nnf(a, neg) for a in f.args))


def is_nnf(f: Formula) -> bool:
    """Is ``f`` in negation normal form (``!`` only on propositions, no -> <->)?"""
    if f.op == S.NOT:
        return f.args[0].op == S.AP
    if f.op in (S.IMPLIES, S.EQUIV):
        return False
    return all(is_nnf(a) for a in f.args)
