"""Cubes over indexed propositions, as pairs of bitmasks, and small DNF helpers.

A cube ``(pos, neg)`` is the conjunction of the propositions whose bits are set
in ``pos`` and the negations of those set in ``neg``; ``pos & neg == 0``. The
translator works on these pairs (cheap to conjoin and compare) and turns them
into :class:`~ltlsym.automata.nba.Guard` objects only at the end.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import lru_cache

Cube = tuple[int, int]
TOP: Cube = (0, 0)


def conj(a: Cube, b: Cube) -> Cube | None:
    """The cube ``a & b``, or ``None`` when it is empty."""
    pos, neg = a[0] | b[0], a[1] | b[1]
    if pos & neg:
        return None
    return (pos, neg)


def implies(a: Cube, b: Cube) -> bool:
    """Does every letter of ``a`` satisfy ``b`` (``b``'s literals are ``a``'s)?"""
    return not (b[0] & ~a[0]) and not (b[1] & ~a[1])


def size(c: Cube) -> int:
    """Number of literals of ``c``."""
    return (c[0] | c[1]).bit_count()


def covers(cubes: Sequence[Cube], c: Cube) -> bool:
    """Is the cube ``c`` included in the union of ``cubes``? (Shannon splitting.)"""
    rel = []
    for d in cubes:
        if d[0] & c[1] or d[1] & c[0]:
            continue  # disjoint from c
        if implies(c, d):
            return True
        rel.append(d)
    if not rel:
        return False
    d = rel[0]
    free = (d[0] | d[1]) & ~(c[0] | c[1])
    bit = free & -free
    return covers(rel, (c[0] | bit, c[1])) and covers(rel, (c[0], c[1] | bit))


def covers_all(cubes: Sequence[Cube], cs: Iterable[Cube]) -> bool:
    """Is every cube of ``cs`` included in the union of ``cubes``?"""
    return all(covers(cubes, c) for c in cs)


def _drop_subsumed(cubes: set[Cube]) -> list[Cube]:
    order = sorted(cubes, key=size)
    kept: list[Cube] = []
    for c in order:
        if not any(implies(c, k) for k in kept):
            kept.append(c)
    return kept


def _resolve(a: Cube, b: Cube) -> Cube | None:
    """``b`` shortened by resolution with ``a`` on their one clashing variable.

    If ``a = x & c`` and ``b = !x & d`` with ``d`` implying ``c``, then
    ``a | b = a | d``: return ``d`` (else ``None``).
    """
    clash = (a[0] & b[1]) | (a[1] & b[0])
    if not clash or clash & (clash - 1):
        return None
    ra = (a[0] & ~clash, a[1] & ~clash)
    rb = (b[0] & ~clash, b[1] & ~clash)
    return rb if implies(rb, ra) else None


def minimize(cubes: Iterable[Cube]) -> list[Cube]:
    """A small equivalent DNF: subsumed cubes dropped, ``x&c | !x&c = c`` merged."""
    cs = set(cubes)
    if TOP in cs:
        return [TOP]
    while True:
        kept = _drop_subsumed(cs)
        change = None
        for a in kept:
            for b in kept:
                if a is not b:
                    r = _resolve(a, b)
                    if r is not None:
                        change = (b, r)
                        break
            if change:
                break
        if change is None:
            return sorted(kept, key=lambda c: (size(c), c))
        cs = set(kept)
        cs.discard(change[0])
        cs.add(change[1])
        if change[1] == TOP:
            return [TOP]


LETTER_LIMIT = 12  # up to this many propositions, guards are letter sets too


@lru_cache(maxsize=64)
def _var_masks(nvars: int) -> tuple[tuple[int, ...], int]:
    """Per proposition, the set of letters (bit ``l`` for letter ``l``) holding it."""
    full = (1 << (1 << nvars)) - 1
    masks = []
    for i in range(nvars):
        block = ((1 << (1 << i)) - 1) << (1 << i)  # 2^i ones after 2^i zeros
        m, width = 0, 1 << (i + 1)
        for start in range(0, 1 << nvars, width):
            m |= block << start
        masks.append(m)
    return tuple(masks), full


@lru_cache(maxsize=1 << 16)
def letters(cubes: tuple[Cube, ...], nvars: int) -> int:
    """The letters satisfying the DNF ``cubes`` (for ``nvars <= LETTER_LIMIT``)."""
    masks, full = _var_masks(nvars)
    out = 0
    for pos, neg in cubes:
        m = full
        for i in range(nvars):
            if pos >> i & 1:
                m &= masks[i]
            elif neg >> i & 1:
                m &= ~masks[i]
        out |= m
    return out
