"""Reference LTL semantics on lasso words ``prefix cycle^omega``.

The lasso word has ``n = len(prefix) + len(cycle)`` distinct positions; position
``i`` is followed by ``i + 1``, and the last one by ``len(prefix)`` (the start
of the cycle). Each subformula gets a truth vector over these positions, by
structural recursion; ``U`` and ``M`` are least fixpoints and ``R`` and ``W``
greatest fixpoints of their one-step expansions over that successor graph
(Baier & Katoen, 5.1). This module is the oracle the other tests trust, so it
does nothing clever.
"""

from __future__ import annotations

from collections.abc import Sequence
from collections.abc import Set as AbstractSet

from . import syntax as S
from .syntax import Formula

Word = Sequence[AbstractSet[str]]


def _fixpoint(step, start: list[bool]) -> list[bool]:
    """Iterate ``step`` from ``start`` until nothing changes (monotone step)."""
    vec = start
    while True:
        new = step(vec)
        if new == vec:
            return vec
        vec = new


def truth_vectors(f: Formula, prefix: Word, cycle: Word) -> dict[Formula, list[bool]]:
    """Truth of every subformula of ``f`` at each lasso position."""
    if not cycle:
        raise ValueError("the cycle of a lasso word must be non-empty")
    letters = list(prefix) + list(cycle)
    n = len(letters)
    succ = [i + 1 for i in range(n - 1)] + [len(prefix)]
    out: dict[Formula, list[bool]] = {}
    for g in S.subformulas(f):
        vs = [out[a] for a in g.args]
        out[g] = _vector(g, vs, letters, succ)
    return out


def _vector(g: Formula, vs, letters, succ) -> list[bool]:
    """Truth vector of node ``g`` from its children's vectors ``vs``."""
    n = len(letters)
    op = g.op
    if op == S.TRUE:
        return [True] * n
    if op == S.FALSE:
        return [False] * n
    if op == S.AP:
        return [g.name in letter for letter in letters]
    if op == S.NOT:
        return [not x for x in vs[0]]
    if op == S.AND:
        return [all(v[i] for v in vs) for i in range(n)]
    if op == S.OR:
        return [any(v[i] for v in vs) for i in range(n)]
    if op == S.IMPLIES:
        a, b = vs
        return [(not a[i]) or b[i] for i in range(n)]
    if op == S.EQUIV:
        a, b = vs
        return [a[i] == b[i] for i in range(n)]
    if op == S.NEXT:
        return [vs[0][succ[i]] for i in range(n)]
    if op == S.FINALLY:
        a = vs[0]
        return _fixpoint(lambda v: [a[i] or v[succ[i]] for i in range(n)], [False] * n)
    if op == S.GLOBALLY:
        a = vs[0]
        return _fixpoint(lambda v: [a[i] and v[succ[i]] for i in range(n)], [True] * n)
    a, b = vs
    if op == S.UNTIL:  # least: b | (a & X self)
        return _fixpoint(lambda v: [b[i] or (a[i] and v[succ[i]]) for i in range(n)],
                         [False] * n)
    if op == S.WEAK_UNTIL:  # greatest: b | (a & X self)
        return _fixpoint(lambda v: [b[i] or (a[i] and v[succ[i]]) for i in range(n)],
                         [True] * n)
    if op == S.RELEASE:  # greatest: b & (a | X self)
        return _fixpoint(lambda v: [b[i] and (a[i] or v[succ[i]]) for i in range(n)],
                         [True] * n)
    if op == S.STRONG_RELEASE:  # least: b & (a | X self)
        return _fixpoint(lambda v: [b[i] and (a[i] or v[succ[i]]) for i in range(n)],
                         [False] * n)
    raise ValueError(f"unknown operator {op!r}")


def holds_at(f: Formula, prefix: Word, cycle: Word, position: int) -> bool:
    """Does ``f`` hold at ``position`` (0 .. len(prefix)+len(cycle)-1) of the lasso?"""
    return truth_vectors(f, prefix, cycle)[f][position]


def holds(f: Formula, prefix: Word, cycle: Word) -> bool:
    """Does the lasso word ``prefix cycle^omega`` satisfy ``f`` (at position 0)?"""
    return holds_at(f, prefix, cycle, 0)
