"""Transfer profiles of finite words for a Büchi automaton (explicit form).

The profile of a word ``w`` is, for every pair of automaton states ``(p, p')``,
whether some run reads ``w`` from ``p`` to ``p'`` and whether one such run
enters an accepting state on the way (``p'`` included, ``p`` not): the
"supergraphs" of Ramsey-based inclusion checking (Fogarty & Vardi; Abdulla et
al. 2010). Profiles compose letter by letter, and the automaton accepts
``u v^omega`` iff, from some state ``q`` the prefix can reach, the graph of
``v``'s profile reaches a cycle through an accepting pair. This is what makes
the cycle search exact: a cycle of the team is accepted whatever number of
turns the automaton needs to come back to a state (docs/optimality.md).

A profile is a tuple of rows, one per state ``p``: ``(reach, acc)``, bitmasks of
the states ``p'`` reached, and reached through an accepting state. Profiles and
letters are interned (small integer ids) and their products cached.
"""

from __future__ import annotations

from collections.abc import Set as AbstractSet

from .automata.nba import NBA

Row = tuple[int, int]


class Profiles:
    """Interned profiles of ``nba`` and the operations the cycle search needs."""

    def __init__(self, nba: NBA):
        self.nba = nba
        self.n = nba.num_states
        self.accepting = sum(1 << q for q in nba.accepting)
        self.table: list[tuple[Row, ...]] = []
        self._ids: dict[tuple[Row, ...], int] = {}
        self.letters: list[tuple[int, ...]] = []
        self._letter_ids: dict[tuple[int, ...], int] = {}
        self._step: dict[tuple[int, int], int] = {}
        self._accepts: dict[tuple[int, int], bool] = {}
        self._back: dict[tuple[int, int], list[int]] = {}
        self.identity = self.intern(tuple((1 << p, 0) for p in range(self.n)))

    def intern(self, profile: tuple[Row, ...]) -> int:
        k = self._ids.get(profile)
        if k is None:
            k = self._ids[profile] = len(self.table)
            self.table.append(profile)
        return k

    def letter(self, letter: AbstractSet[str]) -> int:
        """The id of ``letter``'s successor table (one bitmask per state)."""
        return self.letter_of(tuple(sum(1 << d for d in self.nba.post(p, letter))
                                    for p in range(self.n)))

    def letter_of(self, succ: tuple[int, ...]) -> int:
        """The id of a successor table (per state, the bitmask of its successors)."""
        k = self._letter_ids.get(succ)
        if k is None:
            k = self._letter_ids[succ] = len(self.letters)
            self.letters.append(succ)
        return k

    def step(self, profile: int, letter: int) -> int:
        """The profile of ``w a`` from that of ``w`` and the letter ``a``."""
        key = (profile, letter)
        out = self._step.get(key)
        if out is None:
            succ = self.letters[letter]
            rows = tuple(_row_step(reach, acc, succ, self.accepting)
                         for reach, acc in self.table[profile])
            out = self._step[key] = self.intern(rows)
            self._back.setdefault((out, letter), []).append(profile)
        return out

    def before(self, profile: int, letter: int) -> list[int]:
        """The profiles met so far that ``letter`` steps to ``profile``."""
        return self._back.get((profile, letter), [])

    def compose(self, first: int, then: int) -> int:
        """The profile of ``u w`` from those of ``u`` (``first``) and ``w``."""
        key = (first, -1 - then)
        out = self._step.get(key)
        if out is None:
            rows = compose(self.table[first], self.table[then])
            out = self._step[key] = self.intern(rows)
        return out

    def accepts(self, q: int, profile: int) -> bool:
        """From ``q``, does the profile's graph reach a cycle through an
        accepting pair (so ``v^omega`` is accepted from ``q``)?"""
        key = (q, profile)
        out = self._accepts.get(key)
        if out is None:
            out = self._accepts[key] = lasso_in(self.table[profile], q)
        return out


def _row_step(reach: int, acc: int, succ: tuple[int, ...], accepting: int) -> Row:
    new_reach = new_acc = 0
    for p in _bits(reach):
        new_reach |= succ[p]
    for p in _bits(acc):
        new_acc |= succ[p]
    return new_reach, new_acc | (new_reach & accepting)


def compose(first: tuple[Row, ...], then: tuple[Row, ...]) -> tuple[Row, ...]:
    """The profile of ``u w`` from the profiles (rows) of ``u`` and ``w``."""
    rows = []
    for reach, acc in first:
        new_reach = new_acc = 0
        for p in _bits(reach):
            new_reach |= then[p][0]
            new_acc |= then[p][1]
        for p in _bits(acc):
            new_acc |= then[p][0]
        rows.append((new_reach, new_acc))
    return tuple(rows)


def _bits(mask: int):
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def closure(rows: tuple[Row, ...]) -> list[int]:
    """``reach*[p]``: the states reachable from ``p`` in zero or more edges."""
    n = len(rows)
    out = [(1 << p) | rows[p][0] for p in range(n)]
    changed = True
    while changed:
        changed = False
        for p in range(n):
            mask = out[p]
            for r in _bits(mask):
                mask |= out[r]
            if mask != out[p]:
                out[p], changed = mask, True
    return out


def lasso_in(rows: tuple[Row, ...], q: int) -> bool:
    """Is there an accepting pair ``(a, b)`` with ``a`` reachable from ``q`` and
    ``a`` reachable from ``b`` (a cycle through that pair)?"""
    star = closure(rows)
    for a in _bits(star[q]):
        for b in _bits(rows[a][1]):
            if star[b] >> a & 1:
                return True
    return False
