"""Very weak alternating automaton of an NNF formula (Gastin & Oddoux, section 3).

States are the formula's literals and temporal subformulas (``X U R F G W M``);
a transition is ``(pos, neg, targets)``: a cube and the conjunction of target
states, a bitmask over state ids. ``delta(f)`` is the one-step expansion of any
NNF formula, ``dnf(f)`` its initial configurations. The final (co-Büchi) states
are the ``U``, ``F`` and ``M`` states: a run must not stay in them forever.

``G F p`` with ``p`` propositional is one state with a Büchi-style set: its
``(true, {self})`` transition (``p`` not seen) is the one that misses the set,
so ``G F p1 & ... & G F pn`` needs no subsets of pending ``F pi``.

``state_delta(i)`` gives a state's own transitions with the acceptance sets
each one misses: a final state misses its set when it stays in itself. That
is exact for the run DAG of the VWAA, so products of these transitions can be
reduced on the fly (see :mod:`._gba`).
"""

from __future__ import annotations

from ..ltl import syntax as S
from ..ltl.syntax import Formula
from ._cubes import TOP, conj, implies

Trans = tuple[int, int, int]  # (pos, neg, targets)
STrans = tuple[int, int, int, int]  # (pos, neg, targets, missed sets)

_STATE_OPS = {S.AP, S.NOT, S.NEXT, S.UNTIL, S.RELEASE, S.FINALLY, S.GLOBALLY,
              S.WEAK_UNTIL, S.STRONG_RELEASE}
_FINAL_OPS = {S.UNTIL, S.FINALLY, S.STRONG_RELEASE}
_TEMPORAL = {S.NEXT, S.UNTIL, S.RELEASE, S.FINALLY, S.GLOBALLY, S.WEAK_UNTIL,
             S.STRONG_RELEASE}


def is_propositional(f: Formula) -> bool:
    return f.op not in _TEMPORAL and all(is_propositional(a) for a in f.args)


def is_gf(f: Formula) -> bool:
    """``G F p`` with ``p`` propositional: one Büchi-style state."""
    return (f.op == S.GLOBALLY and f.args[0].op == S.FINALLY
            and is_propositional(f.args[0].args[0]))


def _weight(t: Trans) -> int:
    return (t[0] | t[1]).bit_count() + t[2].bit_count()


def reduce_trans(ts) -> list[Trans]:
    """Drop transitions implied by others: ``t1`` beats ``t2`` when its cube is
    weaker and its targets are a subset (Gastin & Oddoux's simplification)."""
    kept: list[Trans] = []
    for t in sorted(set(ts), key=_weight):
        c = (t[0], t[1])
        if not any(implies(c, (k[0], k[1])) and not (k[2] & ~t[2]) for k in kept):
            kept.append(t)
    return kept


def product(t1: list[Trans], t2: list[Trans]) -> list[Trans]:
    """Conjunction of two transition sets (pairwise cube meet, target union)."""
    out = []
    for a in t1:
        for b in t2:
            c = conj((a[0], a[1]), (b[0], b[1]))
            if c is not None:
                out.append((c[0], c[1], a[2] | b[2]))
    return reduce_trans(out)


class Vwaa:
    """The VWAA built lazily from NNF formulas over the propositions ``bit``."""

    def __init__(self, bit: dict[str, int]):
        self.bit = bit
        self.states: list[Formula] = []
        self.ids: dict[Formula, int] = {}
        self.final: list[int] = []  # state ids of U / F / M / GF states
        self._delta: dict[Formula, list[Trans]] = {}
        self._sdelta: dict[int, list[STrans]] = {}
        self._dnf: dict[Formula, list[int]] = {}

    def state(self, f: Formula) -> int:
        """The id of the state for ``f`` (a literal or a temporal formula)."""
        i = self.ids.get(f)
        if i is None:
            i = self.ids[f] = len(self.states)
            self.states.append(f)
            if f.op in _FINAL_OPS or is_gf(f):
                self.final.append(i)
        return i

    def dnf(self, f: Formula) -> list[int]:
        """Initial configurations ``[f]``: target bitmasks, one per disjunct."""
        out = self._dnf.get(f)
        if out is None:
            out = self._dnf[f] = self._compute_dnf(f)
        return out

    def _compute_dnf(self, f: Formula) -> list[int]:
        if f.op == S.TRUE:
            return [0]
        if f.op == S.FALSE:
            return []
        if f.op == S.OR:
            return _min_sets(e for a in f.args for e in self.dnf(a))
        if f.op == S.AND:
            acc = [0]
            for a in f.args:
                acc = _min_sets(x | y for x in acc for y in self.dnf(a))
            return acc
        return [1 << self.state(f)]

    def delta(self, f: Formula) -> list[Trans]:
        """The transitions of ``f`` (memoised)."""
        out = self._delta.get(f)
        if out is None:
            out = self._delta[f] = self._compute_delta(f)
        return out

    def _compute_delta(self, f: Formula) -> list[Trans]:
        op = f.op
        if op == S.TRUE:
            return [(0, 0, 0)]
        if op == S.FALSE:
            return []
        if op == S.AP:
            return [(1 << self.bit[f.name], 0, 0)]
        if op == S.NOT:
            return [(0, 1 << self.bit[f.args[0].name], 0)]
        if op == S.AND:
            acc = [(0, 0, 0)]
            for a in f.args:
                acc = product(acc, self.delta(a))
            return acc
        if op == S.OR:
            return reduce_trans(t for a in f.args for t in self.delta(a))
        if op == S.NEXT:
            return reduce_trans((0, 0, e) for e in self.dnf(f.args[0]))
        me = [(TOP[0], TOP[1], 1 << self.state(f))]
        if is_gf(f):  # fresh G F p: nothing to check yet
            return me
        if op == S.FINALLY:  # F a = a | X F a
            return reduce_trans(self.delta(f.args[0]) + me)
        if op == S.GLOBALLY:  # G a = a & X G a
            return product(self.delta(f.args[0]), me)
        a, b = f.args
        if op in (S.UNTIL, S.WEAK_UNTIL):  # b | (a & X self)
            return reduce_trans(self.delta(b) + product(self.delta(a), me))
        if op == S.RELEASE:  # b & (a | X self)
            return product(self.delta(b), reduce_trans(self.delta(a) + me))
        if op == S.STRONG_RELEASE:  # b & (a | X self), self final
            return reduce_trans(product(self.delta(a), self.delta(b))
                                + product(self.delta(b), me))
        raise ValueError(f"not in negation normal form: {f}")

    def state_delta(self, i: int) -> list[STrans]:
        """State ``i``'s transitions, each with the bitmask of the sets (indexed
        like ``self.final``) it misses (memoised)."""
        out = self._sdelta.get(i)
        if out is None:
            out = self._sdelta[i] = self._compute_state_delta(i)
        return out

    def _compute_state_delta(self, i: int) -> list[STrans]:
        f = self.states[i]
        me = 1 << i
        if is_gf(f):  # p seen: set met; else wait in self, missing it
            miss = 1 << self.final.index(i)
            hit = [(p, n, me, 0) for p, n, _ in self.delta(f.args[0].args[0])]
            return hit + [(0, 0, me, miss)]
        ts = self.delta(f)
        if i not in self.final:
            return [t + (0,) for t in ts]
        miss = 1 << self.final.index(i)
        return [(p, n, e, miss if e & me else 0) for p, n, e in ts]


def _min_sets(sets) -> list[int]:
    """Subset-minimal masks among ``sets``."""
    kept: list[int] = []
    for e in sorted(set(sets), key=int.bit_count):
        if not any(not (k & ~e) for k in kept):
            kept.append(e)
    return kept
