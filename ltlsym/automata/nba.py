"""Nondeterministic Büchi automata with state-based acceptance.

A guard is a disjunction of cubes; a cube is a pair of disjoint proposition sets
``(pos, neg)``: it holds on a letter (the set of true propositions) that contains
every ``pos`` and no ``neg``. The explicit engine evaluates guards on letters; the
symbolic engine turns each cube into a conjunction of BDD literals.
"""

from __future__ import annotations

from collections.abc import Iterable
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

from ..ltl.syntax import format_name


@dataclass(frozen=True, order=True)
class Cube:
    """A conjunction of literals: ``pos`` true, ``neg`` false."""

    pos: frozenset[str] = frozenset()
    neg: frozenset[str] = frozenset()

    def holds(self, letter: AbstractSet[str]) -> bool:
        return self.pos <= letter and self.neg.isdisjoint(letter)

    def __str__(self) -> str:
        lits = [format_name(p) for p in sorted(self.pos)]
        lits += ["!" + format_name(p) for p in sorted(self.neg)]
        return " & ".join(lits) if lits else "true"


@dataclass(frozen=True)
class Guard:
    """A disjunction of cubes; no cubes means ``false``."""

    cubes: tuple[Cube, ...] = ()

    @staticmethod
    def true() -> Guard:
        return Guard((Cube(),))

    @staticmethod
    def false() -> Guard:
        return Guard(())

    def holds(self, letter: AbstractSet[str]) -> bool:
        return any(c.holds(letter) for c in self.cubes)

    @property
    def is_true(self) -> bool:
        return any(not c.pos and not c.neg for c in self.cubes)

    @property
    def is_false(self) -> bool:
        return not self.cubes

    @property
    def formula(self):
        """The guard as a propositional :class:`~ltlsym.ltl.syntax.Formula`
        (what the engines compile: a bitmask test, a BDD)."""
        from ..ltl.syntax import And, Not, Or, ap

        return Or(*(And(*(ap(p) for p in sorted(c.pos)),
                        *(Not(ap(p)) for p in sorted(c.neg))) for c in self.cubes))

    def props(self) -> frozenset[str]:
        out: set[str] = set()
        for c in self.cubes:
            out |= c.pos | c.neg
        return frozenset(out)

    def __or__(self, other: Guard) -> Guard:
        return Guard(tuple(sorted(set(self.cubes) | set(other.cubes))))

    def __str__(self) -> str:
        if self.is_false:
            return "false"
        if len(self.cubes) == 1:
            return str(self.cubes[0])
        return " | ".join(f"({c})" if len(c.pos) + len(c.neg) > 1 else str(c)
                          for c in self.cubes)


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
        from .words import accepts_lasso

        return accepts_lasso(self, prefix, cycle)

    def __len__(self) -> int:
        return self.num_states

    def to_hoa(self, name: str | None = None) -> str:
        from .hoa import to_hoa

        return to_hoa(self, name=name)

    def to_dot(self) -> str:
        from .dot import to_dot

        return to_dot(self)

    def __str__(self) -> str:
        return self.to_hoa()

    def stats(self) -> dict:
        return {"states": self.num_states, "edges": len(self.edges),
                "accepting": len(self.accepting), "aps": len(self.aps)}
