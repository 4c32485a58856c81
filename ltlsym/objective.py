"""What the engines search for: ``phi`` split into invariants, recurrence marks
and a rest that goes through a Büchi automaton (docs/optimality.md).

The top-level conjuncts of ``phi`` (in negation normal form) fall into three
kinds:

- **invariants** ``G s``, ``s`` a state formula (no temporal operator): a
  constraint on every joint state of a plan; the engines drop the joint states
  that violate it instead of reading it through an automaton;
- the **suffix part**: positive Boolean combinations of ``G F s`` and ``F G s``
  over state formulas. Their truth on a lasso depends only on which joint
  states its cycle visits, so the cycle search carries one *mark* per state
  formula ``t`` ("a cycle state satisfied ``t``": ``t = s`` for ``G F s``,
  ``t = !s`` for ``F G s``) and closes when the marks meet an Emerson–Lei
  acceptance condition, kept in disjunctive normal form: a list of terms
  ``(need, avoid)`` of mark bitmasks, a term holding when every mark of
  ``need`` is set and none of ``avoid``;
- the **rest**, translated to a Büchi automaton.

``phi`` holds on a lasso iff the invariant holds at every position, the
acceptance condition holds on the cycle's marks, and the automaton of the rest
accepts the lasso's word. A user's automaton for the whole of ``phi``
(``solve(nba=...)``) is used as it is, with no invariant and no marks.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from .automata.nba import NBA
from .automata.translate import translate as _translate
from .limits import Limits
from .ltl import syntax as S
from .ltl.nnf import negate, nnf
from .ltl.syntax import Formula
from .model.wts import Problem
from .progress import phase

log = logging.getLogger(__name__)

Term = tuple[int, int]  # (marks that must be set, marks that must stay clear)
Literal = tuple[Formula, bool]  # (state formula t, whether t must be visited)

DNF_LIMIT = 64  # largest acceptance condition kept out of the automaton


@dataclass(frozen=True)
class Objective:
    """``phi`` as the engines check it: ``invariant`` on every joint state,
    the ``acceptance`` DNF over the ``marks`` on the cycle, ``nba`` on the rest.
    """

    invariant: Formula
    marks: tuple[Formula, ...]
    acceptance: tuple[Term, ...]
    nba: NBA
    rest: Formula | None = None

    @property
    def universal(self) -> bool:
        """Does the automaton accept every word (one accepting state with a
        ``true`` self-loop)? Then the engines need no automaton state at all."""
        nba = self.nba
        return (nba.num_states == 1 and 0 in nba.accepting and 0 in nba.initial
                and any(e.guard.is_true for e in nba.out_edges(0)))

    @property
    def required(self) -> int:
        """The marks every term needs."""
        out = ~0
        for need, _ in self.acceptance:
            out &= need
        return out if self.acceptance else 0

    @property
    def forbidden(self) -> int:
        """The marks every term needs clear: a cycle state setting one of them
        can never close an accepting cycle."""
        out = ~0
        for _, avoid in self.acceptance:
            out &= avoid
        return out if self.acceptance else 0

    def accepts_marks(self, marks: int) -> bool:
        """Does the acceptance condition hold when exactly ``marks`` are set?"""
        return any(marks & need == need and not marks & avoid
                   for need, avoid in self.acceptance)

    def stats(self) -> dict:
        return {"nba_states": self.nba.num_states, "marks": len(self.marks),
                "acceptance_terms": len(self.acceptance),
                "invariant": self.invariant is not S.true}


def as_objective(target: Objective | NBA) -> Objective:
    """An engine's target: an objective, or an automaton for the whole of
    ``phi`` (no invariant, no marks)."""
    if isinstance(target, Objective):
        return target
    return Objective(S.true, (), ((0, 0),), target)


def objective(formula: Formula, translate=None, nba: NBA | None = None) -> Objective:
    """Split ``formula`` (see the module doc) and translate its rest with
    ``translate`` (default :func:`ltlsym.automata.translate.translate`); with
    ``nba`` (an automaton for the whole formula) nothing is split."""
    if nba is not None:
        return as_objective(nba)
    if translate is None:
        translate = _translate
    invariants, dnfs, rest = split(formula)
    marks, acceptance = _index(_conjoin(dnfs))
    rest_f = S.And(*rest)
    return Objective(S.And(*invariants), marks, acceptance, translate(rest_f), rest_f)


def problem_objective(problem: Problem, nba: NBA | None = None,
                      limits: Limits | None = None) -> Objective:
    """``phi`` of ``problem`` as the engines check it: invariants and
    recurrence marks split off, the rest translated (within ``limits``); or,
    with ``nba`` (an automaton for the whole of ``phi``), that automaton alone.
    ``ltlsym.api`` and ``ltlsym.explain`` both build their objective here;
    both phases are logged (``ltlsym -v``)."""

    def translated(f):
        with phase(log, "translate", f"{len(S.atoms(f))} propositions"):
            return _translate(f, limits=limits)

    with phase(log, "objective", "invariants and recurrence marks split off"):
        return objective(problem.formula, translated, nba=nba)


def split(formula: Formula) -> tuple[list[Formula], list[list[frozenset]], list]:
    """``(invariants, suffix DNFs, rest)`` of ``formula``'s top-level conjuncts."""
    invariants: list[Formula] = []
    dnfs: list[list[frozenset]] = []
    rest: list[Formula] = []
    for c in conjuncts(nnf(formula)):
        if c.op == S.GLOBALLY and is_state(c.args[0]):
            invariants.append(c.args[0])
            continue
        dnf = suffix_dnf(c)
        if dnf is None or len(dnf) > DNF_LIMIT:
            rest.append(c)
        else:
            dnfs.append(dnf)
    if _product_size(dnfs) > DNF_LIMIT:  # the largest go back to the automaton
        dnfs.sort(key=len)
        while dnfs and _product_size(dnfs) > DNF_LIMIT:
            rest.append(_formula_of(dnfs.pop()))
    return invariants, dnfs, rest


def conjuncts(f: Formula) -> list[Formula]:
    """The top-level conjuncts of the NNF formula ``f``, with ``G (a & b)`` read
    as ``G a & G b``; ``true`` conjuncts dropped."""
    out, todo = [], [f]
    while todo:
        g = todo.pop()
        if g.op == S.AND:
            todo.extend(reversed(g.args))
        elif g.op == S.GLOBALLY and g.args[0].op == S.AND:
            todo.extend(S.G(a) for a in reversed(g.args[0].args))
        elif g.op != S.TRUE:
            out.append(g)
    return out


def is_state(f: Formula) -> bool:
    """Is ``f`` a state formula (propositions, constants, ``! & |`` only)?"""
    todo = [f]
    while todo:
        g = todo.pop()
        if g.op not in (S.AP, S.TRUE, S.FALSE, S.NOT, S.AND, S.OR):
            return False
        todo.extend(g.args)
    return True


def suffix_dnf(f: Formula) -> list[frozenset[Literal]] | None:
    """``f`` as a DNF over literals ``(t, True)`` ("the cycle visits ``t``",
    from ``G F t``) and ``(t, False)`` ("it never does", from ``F G !t``), or
    ``None`` when ``f`` is not a positive combination of those."""
    if f.op == S.GLOBALLY and f.args[0].op == S.FINALLY and is_state(f.args[0].args[0]):
        return [frozenset({(f.args[0].args[0], True)})]
    if f.op == S.FINALLY and f.args[0].op == S.GLOBALLY and is_state(f.args[0].args[0]):
        return [frozenset({(negate(f.args[0].args[0]), False)})]
    if f.op not in (S.AND, S.OR):
        return None
    parts = []
    for a in f.args:
        p = suffix_dnf(a)
        if p is None:
            return None
        parts.append(p)
    if f.op == S.OR:
        return _simplify_dnf([t for p in parts for t in p])
    out: list[frozenset] = [frozenset()]
    for p in parts:
        out = _simplify_dnf([a | b for a in out for b in p])
        if len(out) > DNF_LIMIT:
            return None
    return out


def _simplify_dnf(terms: list[frozenset[Literal]]) -> list[frozenset[Literal]]:
    """Within a term, ``!seen a & !seen b = !seen (a | b)``; terms that are one
    ``seen`` literal merge (``G F a | G F b = G F (a | b)``); terms containing
    another are dropped."""
    merged, single = [], []
    for t in terms:
        clear = [s for s, seen in t if not seen]
        t = frozenset({lit for lit in t if lit[1]} | (
            {(S.Or(*clear), False)} if clear else set()))
        if len(t) == 1 and next(iter(t))[1]:
            single.append(next(iter(t))[0])
        else:
            merged.append(t)
    if single:
        merged.append(frozenset({(S.Or(*dict.fromkeys(single)), True)}))
    uniq = list(dict.fromkeys(merged))
    return [t for t in uniq if not any(o < t for o in uniq)]


def _product_size(dnfs: list[list]) -> int:
    n = 1
    for d in dnfs:
        n *= len(d)
    return n


def _conjoin(dnfs: list[list[frozenset]]) -> list[frozenset]:
    out: list[frozenset] = [frozenset()]
    for d in dnfs:
        out = _simplify_dnf([a | b for a in out for b in d])
    return out


def _formula_of(dnf: list[frozenset[Literal]]) -> Formula:
    """The suffix formula a DNF stands for (back into the rest)."""
    def lit(t: Formula, seen: bool) -> Formula:
        return S.G(S.F(t)) if seen else S.F(S.G(negate(t)))

    return S.Or(*(S.And(*(lit(t, s) for t, s in sorted(term, key=str)))
                  for term in dnf))


def _index(dnf: list[frozenset[Literal]]
           ) -> tuple[tuple[Formula, ...], tuple[Term, ...]]:
    """Number the marks (first appearance) and turn terms into bitmasks."""
    index: dict[Formula, int] = {}
    terms = []
    for term in dnf:
        need = avoid = 0
        for t, seen in sorted(term, key=lambda lit: (not lit[1], str(lit[0]))):
            k = index.setdefault(t, len(index))
            if seen:
                need |= 1 << k
            else:
                avoid |= 1 << k
        terms.append((need, avoid))
    return tuple(index), tuple(terms)
