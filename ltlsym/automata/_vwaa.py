"""Very weak alternating automaton of an NNF formula (Gastin & Oddoux, section 3).

States are the formula's literals and temporal subformulas (``X U R F G W M``);
a transition is ``(guard, targets)``: a set of letters (a guard of the
algebra, see :mod:`._guards`) and the conjunction of target states, a bitmask
over state ids. Transitions with the same targets are one transition (their
guards joined), and a letter is dropped from a transition when another one
reads it with a subset of the targets (Gastin & Oddoux's simplification, letter
by letter), so a propositional subformula, however large its DNF, is one
transition. ``delta(f)`` is the one-step expansion of any NNF formula,
``dnf(f)`` its initial configurations. The final (co-Büchi) states are the
``U``, ``F`` and ``M`` states: a run must not stay in them forever.

A propositional subformula under ``X`` is one state (``X`` of a large formula
stays one transition). ``X (a | b)`` with a temporal disjunction steps to one
configuration per disjunct, as in Gastin & Oddoux (the guess is made a step
early, which often gives smaller automata), or, with ``delay``, to one state
for ``a | b`` (decided when its letter is read): a chain of nested ``X`` and
``|`` (``G (!p | X (!p | X ...))``) then has linearly many reachable
configurations instead of exponentially many.

``G F p`` with ``p`` propositional is one state with a Büchi-style set: its
``(true, {self})`` transition (``p`` not seen) is the one that misses the set,
so ``G F p1 & ... & G F pn`` needs no subsets of pending ``F pi``.

``state_delta(i)`` gives a state's own transitions with the acceptance sets
each one misses: a final state misses its set when it stays in itself. That
is exact for the run DAG of the VWAA, so products of these transitions can be
reduced on the fly (see :mod:`._gba`).
"""

from __future__ import annotations

from typing import Any

from ..ltl import syntax as S
from ..ltl.budget import checkpoint
from ..ltl.syntax import Formula

SHALLOW = 40  # deeper formulas are expanded children first (shallow recursion)
SPLIT_LIMIT = 64  # at most this many initial configurations (else one)

Trans = tuple[Any, int]  # (guard, targets)
STrans = tuple[Any, int, int]  # (guard, targets, missed sets)

_STATE_OPS = {S.AP, S.NOT, S.NEXT, S.UNTIL, S.RELEASE, S.FINALLY, S.GLOBALLY,
              S.WEAK_UNTIL, S.STRONG_RELEASE}
_FINAL_OPS = {S.UNTIL, S.FINALLY, S.STRONG_RELEASE}
_TEMPORAL = {S.NEXT, S.UNTIL, S.RELEASE, S.FINALLY, S.GLOBALLY, S.WEAK_UNTIL,
             S.STRONG_RELEASE}


def is_gf(f: Formula) -> bool:
    """``G F p`` with ``p`` propositional: one Büchi-style state."""
    return (f.op == S.GLOBALLY and f.args[0].op == S.FINALLY
            and not f.args[0].args[0].temporal)


def reduce_keyed(alg, ts) -> list[tuple[Any, int, int]]:
    """``(guard, targets, marks)`` triples merged per ``(targets, marks)``, each
    guard without the letters that a dominating triple reads (subset of the
    targets and of the marks); empty ones dropped. Marks are missed
    acceptance sets, so fewer is better."""
    by: dict[tuple[int, int], Any] = {}
    for g, e, m in ts:
        if alg.is_false(g):
            continue
        key = (e, m)
        by[key] = (by[key] | g) if key in by else g
    if len(by) <= 1:
        return [(g, e, m) for (e, m), g in by.items()]
    order = sorted(by, key=lambda k: (k[0].bit_count() + k[1].bit_count(), k))
    kept: list[tuple[Any, int, int]] = []
    for k, (e, m) in enumerate(order):
        if k % 32 == 31:
            checkpoint()
        g = by[(e, m)]
        cover = alg.false
        for g2, e2, m2 in kept:
            if not e2 & ~e and not m2 & ~m:
                cover = cover | g2
        g = alg.minus(g, cover)
        if not alg.is_false(g):
            kept.append((g, e, m))
    return kept


def reduce_trans(alg, ts) -> list[Trans]:
    """Transitions merged per target set, letters read with fewer targets dropped."""
    return [(g, e) for g, e, _ in reduce_keyed(alg, ((g, e, 0) for g, e in ts))]


def product(alg, t1: list[Trans], t2: list[Trans]) -> list[Trans]:
    """Conjunction of two transition sets (pairwise guard meet, target union)."""
    out = []
    for ga, ea in t1:
        checkpoint()
        for gb, eb in t2:
            out.append((ga & gb, ea | eb))
    return reduce_trans(alg, out)


class Vwaa:
    """The VWAA built lazily from NNF formulas, guards in the algebra ``alg``."""

    def __init__(self, alg, delay: bool = False):
        self.alg = alg
        self.delay = delay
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
        """Initial configurations ``[f]``: target bitmasks, one per disjunct
        (one configuration, disjunctions as states, for deep formulas or when
        there would be more than ``SPLIT_LIMIT``)."""
        out = self._dnf.get(f)
        if out is None:
            out = self._compute_dnf(f) if f.depth <= SHALLOW else None
            if out is None or len(out) > SPLIT_LIMIT:
                e = self.next_config(f)
                out = [] if e is None else [e]
            self._dnf[f] = out
        return out

    def _compute_dnf(self, f: Formula) -> list[int] | None:
        if f.op == S.TRUE:
            return [0]
        if f.op == S.FALSE:
            return []
        if not f.temporal:
            return [1 << self.state(f)]
        if f.op == S.OR:
            return _min_sets(e for a in f.args for e in self.dnf(a))
        if f.op == S.AND:
            acc = [0]
            for a in f.args:
                acc = _min_sets(x | y for x in acc for y in self.dnf(a))
                if len(acc) > SPLIT_LIMIT:
                    return None
            return acc
        return [1 << self.state(f)]

    def next_config(self, f: Formula) -> int | None:
        """The one configuration ``X f`` steps to (``None`` for ``false``):
        the states of ``f``'s conjuncts, each disjunction one state."""
        if f.op == S.TRUE:
            return 0
        if f.op == S.FALSE:
            return None
        if f.op == S.AND and f.temporal:
            out = 0
            for a in f.args:
                e = self.next_config(a)
                if e is None:
                    return None
                out |= e
            return out
        return 1 << self.state(f)

    def delta(self, f: Formula) -> list[Trans]:
        """The transitions of ``f`` (memoised; subformulas first, so the
        recursion stays shallow at any depth)."""
        out = self._delta.get(f)
        if out is None:
            if f.depth > SHALLOW:
                for g in S.subformulas(f):
                    if g not in self._delta:
                        checkpoint()
                        self._delta[g] = self._compute_delta(g)
                return self._delta[f]
            out = self._delta[f] = self._compute_delta(f)
        return out

    def _compute_delta(self, f: Formula) -> list[Trans]:
        alg = self.alg
        op = f.op
        if not f.temporal:  # a propositional formula: one transition
            g = alg.of(f)
            return [] if alg.is_false(g) else [(g, 0)]
        if op == S.AND:
            acc = [(alg.true, 0)]
            for a in f.args:
                acc = product(alg, acc, self.delta(a))
            return acc
        if op == S.OR:
            return reduce_trans(alg, [t for a in f.args for t in self.delta(a)])
        if op == S.NEXT:
            if self.delay:
                e = self.next_config(f.args[0])
                return [] if e is None else [(alg.true, e)]
            return reduce_trans(alg, [(alg.true, e) for e in self.dnf(f.args[0])])
        me = [(alg.true, 1 << self.state(f))]
        if is_gf(f):  # fresh G F p: nothing to check yet
            return me
        if op == S.FINALLY:  # F a = a | X F a
            return reduce_trans(alg, self.delta(f.args[0]) + me)
        if op == S.GLOBALLY:  # G a = a & X G a
            return product(alg, self.delta(f.args[0]), me)
        a, b = f.args
        if op in (S.UNTIL, S.WEAK_UNTIL):  # b | (a & X self)
            return reduce_trans(alg, self.delta(b) + product(alg, self.delta(a), me))
        if op == S.RELEASE:  # b & (a | X self)
            return product(alg, self.delta(b),
                           reduce_trans(alg, self.delta(a) + me))
        if op == S.STRONG_RELEASE:  # b & (a | X self), self final
            return reduce_trans(alg, product(alg, self.delta(a), self.delta(b))
                                + product(alg, self.delta(b), me))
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
            hit = [(g, me, 0) for g, _ in self.delta(f.args[0].args[0])]
            return hit + [(self.alg.true, me, miss)]
        ts = self.delta(f)
        if i not in self.final:
            return [(g, e, 0) for g, e in ts]
        miss = 1 << self.final.index(i)
        return [(g, e, miss if e & me else 0) for g, e in ts]


def _min_sets(sets) -> list[int]:
    """Subset-minimal masks among ``sets``."""
    kept: list[int] = []
    for e in sorted(set(sets), key=int.bit_count):
        if not any(not (k & ~e) for k in kept):
            kept.append(e)
    return kept
