"""LTL syntax trees: immutable, hash-consed nodes.

Equal subformulas are one object (``f is g`` iff ``f == g``), so memo tables keyed
by formulas are cheap and the translator's state sets are sets of node ids.
Constructors only flatten nested ``&`` / ``|``; every rewriting lives in
:mod:`ltlsym.ltl.simplify`, so ``parse(str(f)) is f`` holds for every ``f``.

Every node knows its ``depth`` (1 for a leaf) and whether it holds a temporal
operator (``temporal``). The rewriting and translation code recurses on the
syntax tree, so formulas deeper than :data:`MAX_DEPTH` are refused up front
(:func:`check_depth`; the parser reports the column); printing, sizes and
subformula lists are iterative and take any depth.
"""

from __future__ import annotations

import re
import threading
from typing import Any

from ..errors import InputError

TRUE, FALSE, AP = "true", "false", "ap"
NOT, AND, OR, IMPLIES, EQUIV = "!", "&", "|", "->", "<->"
NEXT, FINALLY, GLOBALLY = "X", "F", "G"
UNTIL, RELEASE, WEAK_UNTIL, STRONG_RELEASE = "U", "R", "W", "M"

UNARY = (NOT, NEXT, FINALLY, GLOBALLY)
TEMPORAL_BINARY = (UNTIL, RELEASE, WEAK_UNTIL, STRONG_RELEASE)
BINARY = (IMPLIES, EQUIV) + TEMPORAL_BINARY
NARY = (AND, OR)

_TEMPORAL_OPS = frozenset((NEXT, FINALLY, GLOBALLY) + TEMPORAL_BINARY)

MAX_DEPTH = 200  # deepest formula the rewriting and translation accept


class FormulaTooDeep(InputError):
    """A formula nested more than :data:`MAX_DEPTH` levels deep."""


_PLAIN_NAME = re.compile(r"[a-z_][A-Za-z0-9_]*(@[A-Za-z0-9_]+)?\Z")
_KEYWORDS = {"true", "false", "X", "F", "G", "U", "R", "W", "M"}


class Formula:
    """An LTL formula node: ``op``, child tuple ``args``, ``name`` for propositions."""

    __slots__ = ("op", "args", "name", "_hash", "depth", "temporal")
    op: str
    args: tuple[Formula, ...]
    name: Any  # the name (a str) of a proposition, None for every other node
    depth: int
    temporal: bool
    _hash: int
    _table: dict[tuple, Formula] = {}
    _lock = threading.Lock()

    def __new__(cls, op: str, args: tuple[Formula, ...] = (), name: str | None = None):
        key = (op, args, name)
        node = cls._table.get(key)
        if node is None:
            with cls._lock:
                node = cls._table.get(key)
                if node is None:
                    node = object.__new__(cls)
                    object.__setattr__(node, "op", op)
                    object.__setattr__(node, "args", args)
                    object.__setattr__(node, "name", name)
                    object.__setattr__(node, "_hash", hash(key))
                    object.__setattr__(node, "depth",
                                       1 + max((a.depth for a in args), default=0))
                    object.__setattr__(node, "temporal", op in _TEMPORAL_OPS
                                       or any(a.temporal for a in args))
                    cls._table[key] = node
        return node

    def __setattr__(self, key, value):
        raise AttributeError("Formula is immutable")

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other) -> bool:
        return self is other

    def __reduce__(self):
        return (Formula, (self.op, self.args, self.name))

    def __str__(self) -> str:
        return to_string(self)

    def __repr__(self) -> str:
        return f"Formula({to_string(self)!r})"

    # operator sugar for building formulas in code
    def __and__(self, other: Formula) -> Formula:
        return And(self, other)

    def __or__(self, other: Formula) -> Formula:
        return Or(self, other)

    def __invert__(self) -> Formula:
        return Not(self)


true = Formula(TRUE)
false = Formula(FALSE)


def ap(name: str) -> Formula:
    """The atomic proposition ``name`` (e.g. ``"r@13"``)."""
    if not name:
        raise ValueError("empty proposition name")
    return Formula(AP, (), name)


def Not(f: Formula) -> Formula:
    return Formula(NOT, (f,))


def _nary(op: str, unit: Formula, fs: tuple[Formula, ...]) -> Formula:
    flat: list[Formula] = []
    for f in fs:
        flat.extend(f.args if f.op == op else (f,))
    if not flat:
        return unit
    if len(flat) == 1:
        return flat[0]
    return Formula(op, tuple(flat))


def And(*fs: Formula) -> Formula:
    """Conjunction, flattened (``And(And(a, b), c)`` is ``a & b & c``)."""
    return _nary(AND, true, fs)


def Or(*fs: Formula) -> Formula:
    """Disjunction, flattened."""
    return _nary(OR, false, fs)


def Implies(a: Formula, b: Formula) -> Formula:
    return Formula(IMPLIES, (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:
    return Formula(EQUIV, (a, b))


def X(f: Formula) -> Formula:
    return Formula(NEXT, (f,))


def F(f: Formula) -> Formula:
    return Formula(FINALLY, (f,))


def G(f: Formula) -> Formula:
    return Formula(GLOBALLY, (f,))


def U(a: Formula, b: Formula) -> Formula:
    return Formula(UNTIL, (a, b))


def R(a: Formula, b: Formula) -> Formula:
    return Formula(RELEASE, (a, b))


def W(a: Formula, b: Formula) -> Formula:
    return Formula(WEAK_UNTIL, (a, b))


def M(a: Formula, b: Formula) -> Formula:
    return Formula(STRONG_RELEASE, (a, b))


def atoms(f: Formula) -> tuple[str, ...]:
    """Proposition names of ``f`` in order of first occurrence (left to right)."""
    seen: dict[str, None] = {}
    stack = [f]
    while stack:
        g = stack.pop()
        if g.op == AP:
            seen.setdefault(str(g.name), None)
        else:
            stack.extend(reversed(g.args))
    return tuple(seen)


def subformulas(f: Formula) -> tuple[Formula, ...]:
    """Every distinct subformula of ``f``, children before parents."""
    order: dict[Formula, None] = {}
    stack: list[tuple[Formula, bool]] = [(f, False)]
    while stack:
        g, expanded = stack.pop()
        if g in order:
            continue
        if expanded or not g.args:
            order[g] = None
            continue
        stack.append((g, True))
        stack.extend((a, False) for a in reversed(g.args) if a not in order)
    return tuple(order)


def size(f: Formula, limit: int | None = None) -> int:
    """Number of nodes of the tree (shared subformulas counted each time); with
    ``limit``, counting stops past it (the result is then ``limit + 1``)."""
    count = 0
    stack = [f]
    while stack:
        g = stack.pop()
        count += 1
        if limit is not None and count > limit:
            return limit + 1
        stack.extend(g.args)
    return count


def check_depth(f: Formula, what: str = "formula") -> Formula:
    """``f`` itself, or :class:`FormulaTooDeep` when it is nested deeper than
    :data:`MAX_DEPTH` levels."""
    if f.depth > MAX_DEPTH:
        raise FormulaTooDeep(f"{what} nested {f.depth} levels deep; at most "
                             f"{MAX_DEPTH} are supported")
    return f


# --- printing --------------------------------------------------------------

_LEVEL = {EQUIV: 1, IMPLIES: 2, OR: 3, AND: 4}
_LEVEL.update({op: 5 for op in TEMPORAL_BINARY})
_LEVEL.update({op: 6 for op in UNARY})
_ATOMIC_LEVEL = 7


def _level(f: Formula) -> int:
    return _LEVEL.get(f.op, _ATOMIC_LEVEL)


def format_name(name: str) -> str:
    """A proposition as the parser reads it: bare when possible, else quoted."""
    if _PLAIN_NAME.match(name) and name not in _KEYWORDS:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_string(f: Formula, limit: int | None = None) -> str:
    """Print ``f`` in the syntax of docs/semantics.md with the fewest parentheses;
    with ``limit``, the text is cut after about ``limit`` characters and ends
    with ``...``. Iterative, so any depth prints."""
    out: list[str] = []
    length = 0
    stack: list = [f]  # formulas to print and literal strings to emit
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            length += len(item)
        else:
            stack.extend(reversed(_pieces(item)))
        if limit is not None and length > limit:
            return "".join(out)[:limit] + "..."
    return "".join(out)


def _pieces(f: Formula) -> list:
    """``f`` one level down: strings and child formulas, in print order."""
    if f.op in (TRUE, FALSE):
        return [f.op]
    if f.op == AP:
        return [format_name(str(f.name))]
    level = _level(f)

    def wrap(g: Formula, strict: bool) -> list:
        lg = _level(g)
        return ["(", g, ")"] if (lg < level or (strict and lg == level)) else [g]

    if f.op in UNARY:
        sep = "" if f.op == NOT else " "
        return [f"{f.op}{sep}", *wrap(f.args[0], False)]
    if f.op in NARY:
        out: list = []
        for i, a in enumerate(f.args):
            if i:
                out.append(f" {f.op} ")
            out.extend(wrap(a, True))
        return out
    left, right = f.args
    right_strict = f.op == EQUIV  # every other binary operator is right-assoc
    return [*wrap(left, True), f" {f.op} ", *wrap(right, right_strict)]
