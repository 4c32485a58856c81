"""Guards of the translator: sets of letters over indexed propositions.

A guard is held exactly, never as a DNF: as a truth table (a Python int, bit
``l`` set when letter ``l`` satisfies it; letter ``l`` makes proposition ``i``
true iff bit ``i`` of ``l`` is set) when there are at most :data:`TABLE_VARS`
propositions, and as a BDD (``dd.cudd`` when importable, else ``dd.autoref``;
variable ``i`` at level ``i``, in :func:`guard_order`: robot propositions by
region, then robot, whatever order the formula names them in) above. Both
are canonical, so equal guards are equal values, inclusion is one operation,
and the size of a guard follows the formula it comes from (a conjunction of
200 small clauses is a BDD of a few hundred nodes, where its DNF has
``2^200`` cubes). Values of either kind support ``&`` and ``|``; every
other operation goes through the algebra (:class:`Tables` or :class:`Bdds`),
which :func:`algebra` picks from the propositions.

At the end a guard becomes a propositional :class:`~ltlsym.ltl.syntax.Formula`
(:meth:`to_formula`): its irredundant sum of products (Minato-Morreale) when
that is small, else a factored form: the BDD split at its 1- and 0-dominators
into conjunctions and disjunctions of parts over disjoint propositions (so a
conjunction of clauses comes back as one), and Shannon expansion where no
split exists.
"""

from __future__ import annotations

import re
import threading
from functools import lru_cache

import dd.autoref as _autoref

from ..ltl import syntax as S
from ..ltl.budget import checkpoint
from ..ltl.syntax import Formula

TABLE_VARS = 12  # up to this many propositions, guards are truth tables
SOP_VARS = 8  # parts over at most this many propositions may print as a DNF
SOP_CUBES = 8  # ... when it has at most this many cubes
FACTOR_DEPTH = 200  # deeper factorings fall back to a plain Shannon DAG
ORDER = "region"  # the guards' BDD variable order: "region", "robot", "formula"

try:  # the CUDD backend ships compiled in dd's wheels
    import dd.cudd as _cudd  # type: ignore[import-not-found, unused-ignore]
except ImportError:  # pragma: no cover - depends on the dd build
    _cudd = None

Cube = tuple[int, int]  # (pos, neg) bitmasks over proposition indices


def algebra(aps: tuple[str, ...], tables: bool | None = None):
    """The guard algebra for propositions ``aps``: truth tables for few
    propositions (``aps[i]`` is variable ``i``), BDDs otherwise, their
    variables in :func:`guard_order` (``tables`` forces the choice)."""
    if tables is None:
        tables = len(aps) <= TABLE_VARS
    return Tables(aps) if tables else Bdds(guard_order(aps, ORDER))


def _natural(name: str) -> tuple:
    """Sort key of a name with its digit runs compared as numbers
    (``c2 < c10``); ties between ``01`` and ``1`` broken by the text."""
    parts = re.split(r"(\d+)", name)
    return tuple((0, int(x), x) if k % 2 else (1, 0, x)
                 for k, x in enumerate(parts) if x), name


def ap_key(name: str, major: str = "region") -> tuple:
    """Where proposition ``name`` goes in the guards' variable order: robot
    propositions ``robot@region`` grouped by region then robot (``major=
    "robot"``: by robot then region), after the plain names; digit runs
    compare as numbers."""
    robot, sep, place = name.partition("@")
    if sep and robot and place:
        a, b = (place, robot) if major == "region" else (robot, place)
        return (1, _natural(a), _natural(b))
    return (0, _natural(name), ())


def guard_order(aps, major: str = "region") -> tuple[str, ...]:
    """The BDD variable order of the guards over ``aps``: a function of the
    set of propositions alone, never of where a formula names them
    (``major="formula"`` keeps ``aps`` as given, for comparison).

    Region-major, so that what the tasks say most, "no two robots in one
    cell" and "these robots meet here", relates neighbouring variables: the
    conjunction of ``!(ri@k & rj@k)`` over all pairs and cells is a BDD linear
    in the cells. Taken in order of first appearance, the same conjunction
    written pair by pair interleaves the cells and grows as ``2^cells``."""
    if major == "formula":
        return tuple(aps)
    if major not in ("region", "robot"):
        raise ValueError(f"unknown variable order: {major!r}")
    return tuple(sorted(set(aps), key=lambda a: ap_key(a, major)))


# --- truth tables -------------------------------------------------------------


@lru_cache(maxsize=64)
def var_masks(nvars: int) -> tuple[tuple[int, ...], int]:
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


@lru_cache(maxsize=1 << 14)
def isop(lo: int, up: int, nv: int) -> tuple[list[Cube], int]:
    """Minato-Morreale irredundant cover: cubes ``(pos, neg)`` of a function ``f``
    with ``lo <= f <= up`` (truth tables over ``nv`` variables), and ``f``."""
    if lo == 0:
        return [], 0
    full = (1 << (1 << nv)) - 1
    if up == full:
        return [(0, 0)], full
    v = nv - 1
    half = 1 << v
    m = (1 << half) - 1
    lo0, lo1, up0, up1 = lo & m, lo >> half, up & m, up >> half
    c0, f0 = isop(lo0 & ~up1, up0, v)
    c1, f1 = isop(lo1 & ~up0, up1, v)
    cs, fs = isop((lo0 & ~f0) | (lo1 & ~f1), up0 & up1, v)
    cubes = [(p, n | 1 << v) for p, n in c0] + [(p | 1 << v, n) for p, n in c1] + cs
    return cubes, (f0 | fs) | ((f1 | fs) << half)


def cube_letters(cube: Cube, nvars: int) -> int:
    """The truth table of one cube."""
    masks, full = var_masks(nvars)
    out = full
    for i in range(nvars):
        if cube[0] >> i & 1:
            out &= masks[i]
        elif cube[1] >> i & 1:
            out &= ~masks[i]
    return out


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def sop_formula(cubes: list[Cube], names) -> Formula:
    """The DNF of ``cubes`` (``names[i]`` for variable ``i``): literals in
    variable order, shorter cubes first."""
    def lits(c: Cube) -> list[Formula]:
        out = []
        for i in sorted(set(_bits(c[0] | c[1]))):
            a = S.ap(names[i])
            out.append(a if c[0] >> i & 1 else S.Not(a))
        return out

    ordered = sorted(cubes, key=lambda c: ((c[0] | c[1]).bit_count(),
                                           sorted(_bits(c[0] | c[1])), c[1]))
    return S.Or(*(S.And(*lits(c)) for c in ordered))


class Tables:
    """Guards as truth tables over ``len(aps)`` propositions."""

    kind = "tables"

    def __init__(self, aps: tuple[str, ...]):
        self.aps = tuple(aps)
        self.nvars = len(self.aps)
        self.bit = {p: i for i, p in enumerate(self.aps)}
        self.masks, self.true = var_masks(self.nvars)
        self.false = 0
        self._formulas: dict[int, Formula] = {}

    def var(self, i: int, positive: bool = True) -> int:
        return self.masks[i] if positive else self.true ^ self.masks[i]

    def neg(self, g: int) -> int:
        return self.true ^ g

    @staticmethod
    def minus(a: int, b: int) -> int:
        return a & ~b

    @staticmethod
    def le(a: int, b: int) -> bool:
        return not a & ~b

    @staticmethod
    def is_false(g: int) -> bool:
        return not g

    def is_true(self, g: int) -> bool:
        return g == self.true

    def support(self, g: int) -> int:
        """Bitmask of the propositions ``g`` depends on."""
        out = 0
        for i, m in enumerate(self.masks):
            if (g & m) >> (1 << i) != g & ~m & self.true:
                out |= 1 << i
        return out

    def letters(self, g: int) -> int:
        return g

    def from_letters(self, tt: int) -> int:
        return tt

    def cube(self, c: Cube) -> int:
        return cube_letters(c, self.nvars)

    def of(self, f: Formula) -> int:
        return _of_formula(self, f)

    def to_formula(self, g: int) -> Formula:
        out = self._formulas.get(g)
        if out is None:
            out = self._formulas[g] = self._to_formula(g)
        return out

    def _to_formula(self, g: int) -> Formula:
        if g == 0:
            return S.false
        if g == self.true:
            return S.true
        cubes, _ = isop(g, g, self.nvars)
        sop = sop_formula(cubes, self.aps)
        if len(cubes) <= SOP_CUBES:
            return sop
        bdds = Bdds(self.aps, _shared_manager())
        factored = bdds.to_formula(_table_to_bdd(bdds, cubes))
        return factored if S.size(factored) < S.size(sop) else sop


# --- BDDs ----------------------------------------------------------------------


_local = threading.local()


def _shared_manager():
    """One BDD manager per thread for factoring truth tables (guards over few
    propositions), so that they need no fresh manager each."""
    bdd = getattr(_local, "bdd", None)
    if bdd is None:
        bdd = _local.bdd = _manager()
    return bdd


def _manager():
    if _cudd is not None:
        bdd = _cudd.BDD(memory_estimate=1 << 24)  # a small start: guards are small
        bdd.configure(reordering=False)
        return bdd
    return _autoref.BDD()  # pragma: no cover - without CUDD


class Bdds:
    """Guards as BDDs over ``len(aps)`` propositions, variable ``i`` (``aps[i]``)
    at level ``i``: ``aps`` is the variable order (see :func:`guard_order`)."""

    kind = "bdds"

    def __init__(self, aps: tuple[str, ...], manager=None):
        self.aps = tuple(aps)
        self.nvars = len(self.aps)
        self.bit = {p: i for i, p in enumerate(self.aps)}
        self.bdd = manager if manager is not None else _manager()
        names = [f"v{i}" for i in range(self.nvars)]
        self.bdd.declare(*names)  # declaring an existing variable changes nothing
        self._vars = [self.bdd.var(v) for v in names]
        self._index = {v: i for i, v in enumerate(names)}
        self.true, self.false = self.bdd.true, self.bdd.false
        self._formulas: dict = {}  # guard -> formula, shared by to_formula calls
        self._atoms: list[Formula | None] = [None] * self.nvars

    def atom(self, i: int) -> Formula:
        """The proposition of variable ``i`` as a formula (made once)."""
        a = self._atoms[i]
        if a is None:
            a = self._atoms[i] = S.ap(self.aps[i])
        return a

    def var(self, i: int, positive: bool = True):
        return self._vars[i] if positive else ~self._vars[i]

    @staticmethod
    def neg(g):
        return ~g

    @staticmethod
    def minus(a, b):
        return a & ~b

    def le(self, a, b) -> bool:
        return (a & ~b) == self.false

    def is_false(self, g) -> bool:
        return g == self.false

    def is_true(self, g) -> bool:
        return g == self.true

    def support(self, g) -> int:
        out = 0
        for v in self.bdd.support(g):
            out |= 1 << self._index[v]
        return out

    def level(self, g) -> int:
        """The level of ``g``'s top variable (``nvars`` for a constant)."""
        if g == self.true or g == self.false:
            return self.nvars
        return g.level

    def branches(self, g):
        """``(level, low, high)`` of a non-constant ``g``, complement edges undone."""
        lo, hi = g.low, g.high
        if g.negated:
            lo, hi = ~lo, ~hi
        return g.level, lo, hi

    def letters(self, g) -> int:
        """The truth table of ``g`` (few propositions only)."""
        return _bdd_table(self, g, list(range(self.nvars)))

    def from_letters(self, tt: int):
        out = self.false
        for c in isop(tt, tt, self.nvars)[0]:
            out |= self.cube(c)
        return out

    def cube(self, c: Cube):
        out = self.true
        for i in sorted(_bits(c[0] | c[1]), reverse=True):
            out = self.var(i, bool(c[0] >> i & 1)) & out
        return out

    def of(self, f: Formula):
        return _of_formula(self, f)

    def to_formula(self, g) -> Formula:
        return _Factor(self, self._formulas).formula(g)


def _table_to_bdd(bdds: Bdds, cubes: list[Cube]):
    out = bdds.false
    for c in cubes:
        out |= bdds.cube(c)
    return out


def _bdd_table(alg: Bdds, g, levels: list[int]) -> int:
    """The truth table of ``g`` over the variables at ``levels`` (its support
    must lie inside them): local variable ``k`` is ``levels[k]``."""
    local = {lv: k for k, lv in enumerate(levels)}
    masks, full = var_masks(len(levels))
    memo = {alg.true: full, alg.false: 0}
    stack = [g]
    while stack:
        u = stack[-1]
        if u in memo:
            stack.pop()
            continue
        lv, lo, hi = alg.branches(u)
        todo = [c for c in (lo, hi) if c not in memo]
        if todo:
            stack.extend(todo)
            continue
        stack.pop()
        m = masks[local[lv]]
        memo[u] = (memo[hi] & m) | (memo[lo] & ~m & full)
    return memo[g]


# --- formulas to guards ----------------------------------------------------------


def _of_formula(alg, f: Formula):
    """The guard of the propositional formula ``f`` (any of ``! & | -> <->``),
    children first with an explicit stack; BDD conjunctions and disjunctions
    are formed from the bottom variable up."""
    memo: dict[Formula, object] = {}
    stack = [f]
    while stack:
        g = stack[-1]
        if g in memo:
            stack.pop()
            continue
        todo = [a for a in g.args if a not in memo]
        if todo:
            stack.extend(todo)
            continue
        stack.pop()
        checkpoint()
        memo[g] = _node_guard(alg, g, [memo[a] for a in g.args])
    return memo[f]


def _node_guard(alg, g: Formula, vals: list):
    op = g.op
    if op == S.TRUE:
        return alg.true
    if op == S.FALSE:
        return alg.false
    if op == S.AP:
        return alg.var(alg.bit[g.name])
    if op == S.NOT:
        return alg.neg(vals[0])
    if op == S.IMPLIES:
        return alg.neg(vals[0]) | vals[1]
    if op == S.EQUIV:
        a, b = vals
        return (a & b) | (alg.neg(a) & alg.neg(b))
    if op not in (S.AND, S.OR):
        raise ValueError(f"not a propositional formula: {g}")
    if isinstance(alg, Bdds):
        vals = sorted(vals, key=alg.level, reverse=True)
    out = alg.true if op == S.AND else alg.false
    for k, v in enumerate(vals):
        if k % 64 == 63:
            checkpoint()
        out = (v & out) if op == S.AND else (v | out)
    return out


# --- BDDs to formulas ---------------------------------------------------------------


class _Factor:
    """A BDD as a propositional formula whose size follows the BDD's structure.

    (``memo`` belongs to the algebra; the algebra never refers to a
    ``_Factor``: a reference cycle through BDD nodes could be collected in an
    order that frees the CUDD manager before its nodes.)"""

    def __init__(self, alg: Bdds, memo: dict):
        self.alg = alg
        self.memo = memo
        self.depth = 0

    def formula(self, u) -> Formula:
        alg = self.alg
        if u == alg.true:
            return S.true
        if u == alg.false:
            return S.false
        done = self.memo.get(u)
        if done is not None:
            return done
        checkpoint()
        lv, lo, hi = alg.branches(u)
        if lo == alg.false and hi == alg.true:  # a literal
            out = alg.atom(lv)
        elif lo == alg.true and hi == alg.false:
            out = S.Not(alg.atom(lv))
        elif self.depth > FACTOR_DEPTH:
            out = self._shannon_dag(u)
        else:
            self.depth += 1
            try:
                out = self._factor(u)
            finally:
                self.depth -= 1
        self.memo[u] = out
        return out

    def _factor(self, u) -> Formula:
        alg = self.alg
        for dead, build in ((alg.false, S.And), (alg.true, S.Or)):
            lits = self._chain(u, dead)
            if lits is not None:
                return build(*lits)  # a cube, a clause
        nodes = self._nodes(u)
        levels = sorted({lv for lv, _, _ in nodes.values()})
        if len(levels) <= SOP_VARS:
            tt = _bdd_table(alg, u, levels)
            cubes, _ = isop(tt, tt, len(levels))
            if len(cubes) <= SOP_CUBES:
                return sop_formula(cubes, [alg.aps[lv] for lv in levels])
        for through, build in ((alg.false, S.And), (alg.true, S.Or)):
            cuts = self._cuts(u, nodes, through)
            if cuts:
                parts = self._parts(u, cuts, nodes, through)
                return build(*(self.formula(p) for p in parts))
        lv, lo, hi = alg.branches(u)
        x = alg.atom(lv)
        return S.Or(S.And(x, self.formula(hi)), S.And(S.Not(x), self.formula(lo)))

    def _chain(self, u, dead) -> list[Formula] | None:
        """When every node of ``u`` has ``dead`` as a child (``u`` is a cube for
        ``dead = false``, a clause for ``dead = true``), the literals along its
        one path that avoids ``dead``; else ``None``."""
        alg = self.alg
        cube = dead == alg.false
        lits = []
        while u != alg.true and u != alg.false:
            lv, lo, hi = alg.branches(u)
            x = alg.atom(lv)
            if lo == dead:  # the variable must be true (cube) / may be (clause)
                lits.append(x if cube else S.Not(x))
                u = hi
            elif hi == dead:
                lits.append(S.Not(x) if cube else x)
                u = lo
            else:
                return None
        return lits

    def _nodes(self, u) -> dict:
        """Every non-constant node below ``u``: ``node -> (level, low, high)``."""
        alg = self.alg
        out: dict = {}
        stack = [u]
        while stack:
            v = stack.pop()
            if v in out or v == alg.true or v == alg.false:
                continue
            out[v] = alg.branches(v)
            stack.extend(out[v][1:])
        return out

    def _cuts(self, u, nodes: dict, through) -> list:
        """The dominators of ``u`` other than ``u``, top down: nodes that every
        path to the constant that is not ``through`` passes (every edge that
        crosses their level goes to them or to ``through``)."""
        alg = self.alg
        diff = [0] * (alg.nvars + 2)
        indeg: dict = {}
        for lv, lo, hi in nodes.values():
            for c in (lo, hi):
                if c == through:
                    continue
                indeg[c] = indeg.get(c, 0) + 1
                diff[lv + 1] += 1
                diff[alg.level(c) + 1] -= 1
        crossing, run = [], 0
        for d in diff:
            run += d
            crossing.append(run)
        cuts = [v for v, (lv, _, _) in nodes.items()
                if v != u and crossing[lv] == indeg.get(v, 0)]
        return sorted(cuts, key=lambda v: nodes[v][0])

    def _parts(self, u, cuts: list, nodes: dict, through) -> list:
        """``u`` cut at ``cuts``: each segment with the next cut replaced by the
        neutral constant (the last segment is the last cut itself)."""
        alg = self.alg
        neutral = alg.true if through == alg.false else alg.false
        heads = [u, *cuts]
        out = []
        for k, head in enumerate(heads[:-1]):
            out.append(self._rebuild(head, heads[k + 1], neutral, nodes))
        out.append(heads[-1])
        return out

    def _rebuild(self, head, stop, neutral, nodes: dict):
        """The BDD from ``head`` with node ``stop`` replaced by ``neutral``."""
        alg = self.alg
        memo = {stop: neutral, alg.true: alg.true, alg.false: alg.false}
        stack = [head]
        while stack:
            v = stack[-1]
            if v in memo:
                stack.pop()
                continue
            lv, lo, hi = nodes[v]
            todo = [c for c in (lo, hi) if c not in memo]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            memo[v] = alg.bdd.ite(alg.var(lv), memo[hi], memo[lo])
        return memo[head]

    def _shannon_dag(self, u) -> Formula:
        """Shannon expansion node by node (a shared formula DAG, no splitting):
        the fallback when factoring nests too deep."""
        alg = self.alg
        nodes = self._nodes(u)
        memo = {alg.true: S.true, alg.false: S.false}
        stack = [u]
        while stack:
            v = stack[-1]
            if v in memo:
                stack.pop()
                continue
            lv, lo, hi = nodes[v]
            todo = [c for c in (lo, hi) if c not in memo]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            x = alg.atom(lv)
            memo[v] = _ite(x, memo[hi], memo[lo])
        return memo[u]


def _ite(x: Formula, hi: Formula, lo: Formula) -> Formula:
    if lo is S.false:
        return S.And(x, hi)
    if hi is S.false:
        return S.And(S.Not(x), lo)
    if lo is S.true:
        return S.Or(S.Not(x), hi)
    if hi is S.true:
        return S.Or(x, lo)
    return S.Or(S.And(x, hi), S.And(S.Not(x), lo))
