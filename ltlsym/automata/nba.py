"""Nondeterministic Büchi automata with state-based acceptance.

A guard is a propositional :class:`~ltlsym.ltl.syntax.Formula` over the
automaton's propositions (``! & |``, ``true``, ``false``): it holds on a letter
(the set of true propositions) that satisfies the formula. Its size follows the
formula it comes from, not its DNF: a conjunction of 200 clauses stays 200
clauses. The engines compile ``guard.formula`` (to bitmask tests, to BDDs); a
:class:`Cube` list is still available as ``guard.cubes``, computed on demand,
and can be exponentially longer than the formula.
"""

from __future__ import annotations

from collections.abc import Iterable
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

from ..errors import ResourceLimit
from ..ltl import syntax as S
from ..ltl.nnf import nnf
from ..ltl.syntax import Formula, format_name
from ._guards import Tables, isop
from ._hoa_writer import to_hoa
from .dot import to_dot
from .words import accepts_lasso

TRUTH_TABLE_PROPS = 12  # is_true / is_false are exact up to this many propositions
MAX_CUBES = 1 << 16  # guard.cubes refuses to expand a formula into more cubes


@dataclass(frozen=True, order=True)
class Cube:
    """A conjunction of literals: ``pos`` true, ``neg`` false."""

    pos: frozenset[str] = frozenset()
    neg: frozenset[str] = frozenset()

    def holds(self, letter: AbstractSet[str]) -> bool:
        return self.pos <= letter and self.neg.isdisjoint(letter)

    @property
    def formula(self) -> Formula:
        return S.And(*(S.ap(p) for p in sorted(self.pos)),
                     *(S.Not(S.ap(p)) for p in sorted(self.neg)))

    def __str__(self) -> str:
        lits = [format_name(p) for p in sorted(self.pos)]
        lits += ["!" + format_name(p) for p in sorted(self.neg)]
        return " & ".join(lits) if lits else "true"


class Guard:
    """An edge's condition on the letter read: a propositional formula.

    ``Guard(formula)``; ``Guard(cubes)`` (a sequence of :class:`Cube`) is their
    disjunction (no cubes: ``false``). Equal formulas make equal guards.
    """

    __slots__ = ("formula", "_cubes", "_code", "_table")
    formula: Formula
    _cubes: tuple[Cube, ...] | None
    _code: tuple | None
    _table: tuple | None

    def __init__(self, guard: Formula | Iterable[Cube] = S.false):
        cubes = None
        if not isinstance(guard, Formula):
            cubes = tuple(guard)
            guard = S.Or(*(c.formula for c in cubes))
        if guard.temporal:
            raise ValueError(f"a guard must be propositional, got {guard}")
        object.__setattr__(self, "formula", guard)
        object.__setattr__(self, "_cubes", cubes)
        object.__setattr__(self, "_code", None)
        object.__setattr__(self, "_table", None)

    def __setattr__(self, key, value):
        raise AttributeError("Guard is immutable")

    @staticmethod
    def true() -> Guard:
        return Guard(S.true)

    @staticmethod
    def false() -> Guard:
        return Guard(S.false)

    def __eq__(self, other) -> bool:
        return isinstance(other, Guard) and other.formula is self.formula

    def __hash__(self) -> int:
        return hash(self.formula)

    def __repr__(self) -> str:
        return f"Guard({str(self.formula)!r})"

    def __reduce__(self):
        return (Guard, (self.formula,))

    def holds(self, letter: AbstractSet[str]) -> bool:
        """Does the letter (the set of true propositions) satisfy the guard?"""
        code = self._code
        if code is None:
            code = _compile(self.formula)
            object.__setattr__(self, "_code", code)
        return _run(code, letter)

    @property
    def is_true(self) -> bool:
        """Does every letter satisfy the guard? (Exact for guards over at most
        ``TRUTH_TABLE_PROPS`` propositions, and for every guard
        :func:`ltlsym.automata.translate.translate` builds; otherwise a formula
        other than ``true`` counts as not valid.)"""
        if self.formula.op in (S.TRUE, S.FALSE):
            return self.formula.op == S.TRUE
        table = self._truth_table()
        return table is not None and table[0] == table[1]

    @property
    def is_false(self) -> bool:
        """Does no letter satisfy the guard? (Exact under the same conditions
        as :attr:`is_true`.)"""
        if self.formula.op in (S.TRUE, S.FALSE):
            return self.formula.op == S.FALSE
        table = self._truth_table()
        return table is not None and table[0] == 0

    def _truth_table(self) -> tuple[int, int] | None:
        """``(letters satisfying the guard, all letters)`` over its own
        propositions, or ``None`` when it has too many."""
        if self._table is None:
            props = S.atoms(self.formula)
            table = None
            if len(props) <= TRUTH_TABLE_PROPS:
                alg = Tables(props)
                table = (alg.of(self.formula), alg.true)
            object.__setattr__(self, "_table", (table,))
        assert self._table is not None
        return self._table[0]

    def props(self) -> frozenset[str]:
        return frozenset(S.atoms(self.formula))

    @property
    def cubes(self) -> tuple[Cube, ...]:
        """The guard as a disjunction of cubes (as written when the formula is
        a DNF, an irredundant cover when it has at most ``TRUTH_TABLE_PROPS``
        propositions, else the DNF expansion of the formula). May be
        exponentially longer than :attr:`formula` (prefer the formula): past
        ``MAX_CUBES`` cubes, :class:`~ltlsym.errors.ResourceLimit`."""
        cubes = self._cubes
        if cubes is None:
            cubes = _dnf(self.formula)
            object.__setattr__(self, "_cubes", cubes)
        return cubes

    def __or__(self, other: Guard) -> Guard:
        return Guard(S.Or(self.formula, other.formula))

    def __str__(self) -> str:
        return str(self.formula)


def _compile(f: Formula) -> tuple:
    """``f`` as straight-line code: a DNF of literals as ``("dnf", cubes)``,
    anything else as ``("code", steps)`` in children-first order."""
    cubes = _as_cubes(f)
    if cubes is not None:
        return ("dnf", tuple((c.pos, c.neg) for c in cubes))
    order = S.subformulas(f)
    index = {g: i for i, g in enumerate(order)}
    steps = tuple((g.op, g.name, tuple(index[a] for a in g.args)) for g in order)
    return ("code", steps)


def _run(code: tuple, letter: AbstractSet[str]) -> bool:
    kind, body = code
    if kind == "dnf":
        return any(pos <= letter and neg.isdisjoint(letter) for pos, neg in body)
    vals: list[bool] = []
    for op, name, kids in body:
        if op == S.AP:
            v = name in letter
        elif op == S.NOT:
            v = not vals[kids[0]]
        elif op == S.AND:
            v = all(vals[k] for k in kids)
        elif op == S.OR:
            v = any(vals[k] for k in kids)
        elif op == S.IMPLIES:
            v = not vals[kids[0]] or vals[kids[1]]
        elif op == S.EQUIV:
            v = vals[kids[0]] == vals[kids[1]]
        else:
            v = op == S.TRUE
        vals.append(v)
    return vals[-1]


def _literal(f: Formula) -> tuple[str, bool] | None:
    if f.op == S.AP:
        return str(f.name), True
    if f.op == S.NOT and f.args[0].op == S.AP:
        return str(f.args[0].name), False
    return None


def _as_cube(f: Formula) -> Cube | None:
    """``f`` as one cube, when it is ``true``, a literal or a conjunction of them."""
    if f.op == S.TRUE:
        return Cube()
    lits = f.args if f.op == S.AND else (f,)
    pos: set[str] = set()
    neg: set[str] = set()
    for a in lits:
        lit = _literal(a)
        if lit is None:
            return None
        (pos if lit[1] else neg).add(lit[0])
    if pos & neg:
        return None
    return Cube(frozenset(pos), frozenset(neg))


def _as_cubes(f: Formula) -> tuple[Cube, ...] | None:
    """``f`` as cubes, when it is syntactically a DNF of literals."""
    if f.op == S.FALSE:
        return ()
    parts = f.args if f.op == S.OR else (f,)
    out = []
    for a in parts:
        c = _as_cube(a)
        if c is None:
            return None
        out.append(c)
    return tuple(out)


def _dnf(f: Formula) -> tuple[Cube, ...]:
    """Cubes of ``f``: as written when it is a DNF, an irredundant cover for
    few propositions, else the distributed normal form (can be exponential)."""
    cubes = _as_cubes(f)
    if cubes is not None:
        return cubes
    props = S.atoms(f)
    if len(props) <= TRUTH_TABLE_PROPS:
        alg = Tables(props)
        tt = alg.of(f)
        return tuple(_cube_of(c, props) for c in isop(tt, tt, len(props))[0])
    return tuple(_distribute(nnf(f)))


def _cube_of(c: tuple[int, int], props) -> Cube:
    return Cube(frozenset(p for i, p in enumerate(props) if c[0] >> i & 1),
                frozenset(p for i, p in enumerate(props) if c[1] >> i & 1))


def _distribute(f: Formula) -> list[Cube]:
    """The DNF of an NNF propositional formula, children first."""
    memo: dict[Formula, list[Cube]] = {}
    for g in S.subformulas(f):
        op = g.op
        if op == S.TRUE:
            memo[g] = [Cube()]
        elif op == S.FALSE:
            memo[g] = []
        elif op in (S.AP, S.NOT):
            memo[g] = [_as_cube(g) or Cube()]  # a literal: always a cube
        elif op == S.OR:
            memo[g] = list(dict.fromkeys(c for a in g.args for c in memo[a]))
        else:
            acc = [Cube()]
            for a in g.args:
                if len(acc) * len(memo[a]) > MAX_CUBES:
                    raise ResourceLimit(
                        f"resource limit reached: the guard {S.to_string(f, 80)} "
                        f"has more than {MAX_CUBES} cubes (use guard.formula)")
                acc = list(dict.fromkeys(
                    Cube(x.pos | y.pos, x.neg | y.neg) for x in acc for y in memo[a]
                    if (x.pos | y.pos).isdisjoint(x.neg | y.neg)))
            memo[g] = acc
        if len(memo[g]) > MAX_CUBES:
            raise ResourceLimit(f"resource limit reached: the guard "
                                f"{S.to_string(f, 80)} has more than {MAX_CUBES} "
                                "cubes (use guard.formula)")
    return memo[f]


@dataclass(frozen=True)
class Edge:
    src: int
    guard: Guard
    dst: int


@dataclass(frozen=True)
class NBA:
    """A state-based Büchi automaton over the alphabet ``2^aps``.

    States are ``0 .. num_states-1``; ``names[q]`` is a human-readable label
    (for the translator: the formula the state stands for). At most one edge per
    ordered pair of states (parallel guards are merged into one disjunction).
    """

    aps: tuple[str, ...]
    num_states: int
    initial: frozenset[int]
    accepting: frozenset[int]
    edges: tuple[Edge, ...]
    names: tuple[str, ...] = ()
    _succ: tuple = field(default=(), compare=False, repr=False)

    def __post_init__(self):
        succ: list[list[Edge]] = [[] for _ in range(self.num_states)]
        for e in self.edges:
            succ[e.src].append(e)
        object.__setattr__(self, "_succ", tuple(tuple(s) for s in succ))
        if not self.names:
            names = tuple(str(q) for q in range(self.num_states))
            object.__setattr__(self, "names", names)

    @property
    def states(self) -> range:
        return range(self.num_states)

    def out_edges(self, q: int) -> tuple[Edge, ...]:
        return self._succ[q]

    def post(self, q: int, letter: AbstractSet[str]) -> list[int]:
        """Successors of ``q`` reading ``letter``."""
        return [e.dst for e in self._succ[q] if e.guard.holds(letter)]

    def post_set(self, qs: Iterable[int], letter: AbstractSet[str]) -> frozenset[int]:
        return frozenset(d for q in qs for d in self.post(q, letter))

    def accepts(self, prefix: list[AbstractSet[str]],
                cycle: list[AbstractSet[str]]) -> bool:
        """Does the automaton accept ``prefix cycle^omega``? (Reference check.)"""
        return accepts_lasso(self, prefix, cycle)

    def __len__(self) -> int:
        return self.num_states

    def to_hoa(self, name: str | None = None) -> str:
        return to_hoa(self, name=name)

    def to_dot(self) -> str:
        return to_dot(self)

    def __str__(self) -> str:
        return self.to_hoa()

    def stats(self) -> dict:
        return {"states": self.num_states, "edges": len(self.edges),
                "accepting": len(self.accepting), "aps": len(self.aps)}
