"""Binary encoding of the team, the objective's automaton and the cycle search
in BDD variables.

Every robot has one region variable of ``ceil(log2 |Q_i|)`` bits (most
significant first); the automaton state is one more such variable. Each bit has
three copies, interleaved bit by bit: current (``x``), next (``x'``) and frozen
(the state at which the cycle search is frozen, liveness-to-safety; for the
automaton: the state ``q0`` where the prefix joined the cycle). The cycle
search adds the ids of two transfer profiles (:mod:`ltlsym.symbolic.profiles`;
none when the automaton accepts every word), single bits for the phase (has
the prefix joined?) and the objective's marks, updated in place, each with a
second copy (the marks of the other half of a cycle split in two,
:mod:`ltlsym.symbolic.halves`), and tag bits numbering the cost classes of one
image. Automaton, phase and profile bits come first; robots follow in an order
that keeps robots sharing a formula conjunct or a group adjacent, each mark
right after the last of its robots.
"""

from __future__ import annotations

from collections.abc import Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from typing import Any

from ..automata.nba import NBA
from ..ltl import syntax as S
from ..ltl.syntax import AND, atoms
from ..model.collisions import pair_rules
from ..model.wts import Problem, split_ap

CUR, NXT, FRZ = 0, 1, 2
PHASE = "joined"
MOVED = "moved"
ID_BITS = 16
"""Bits of a transfer profile's id (``ltlsym.symbolic.profiles``)."""
TAGS = tuple(f"tag{k}" for k in range(8))
"""Bits that number a move's cost class while a whole image is processed at once."""


def bits_for(n: int) -> int:
    """Bits of a binary code for ``n`` values (0 for a single value)."""
    return max(0, (n - 1).bit_length())


@dataclass
class Var:
    """One binary-encoded finite variable: names of its bits in each copy."""

    name: str
    size: int
    copies: tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]

    @property
    def width(self) -> int:
        return len(self.copies[CUR])


def mark_robots(t, problem: Problem) -> frozenset[str]:
    """The robots whose regions decide the state formula ``t``."""
    return frozenset(split_ap(a)[0] for a in atoms(t) if "@" in a) & frozenset(
        problem.robots)


def robot_order(problem: Problem) -> tuple[str, ...]:
    """Robots in a BDD-friendly order: the robots of each top-level task
    conjunct and of each group placed together, smallest clusters first (so
    pairs that share a conjunct end up adjacent), the rest in problem order.

    A function of structure only: of the problem's robots, the set of robot
    sets its conjuncts and groups relate and the pairs its rules relate, never
    of the order in which the formula writes its conjuncts or atoms, nor of
    the order of the rules (a cluster is its robots in problem order, clusters
    of one size go in that order too). Linear in the size of the formula and
    the groups, up to the sorting of the clusters."""
    rank = {r: k for k, r in enumerate(problem.robots)}
    task = problem.task
    parts = task.args if task.op == AND else (task,)
    clusters = {_cluster(rank, (split_ap(a)[0] for a in atoms(c) if "@" in a))
                for c in parts}
    clusters |= {_cluster(rank, g.robots) for g in problem.groups}
    order: dict[str, None] = {}
    for members in sorted(clusters, key=lambda c: (len(c), [rank[r] for r in c])):
        for r in members:
            order.setdefault(r, None)
    for r in problem.robots:
        order.setdefault(r, None)
    return _rules_adjacent(problem, tuple(order))


def _cluster(rank: dict[str, int], robots) -> tuple[str, ...]:
    """The robots of ``problem`` among ``robots``, once each, in problem order."""
    return tuple(sorted({r for r in robots if r in rank}, key=rank.__getitem__))


def _rules_adjacent(problem: Problem, order: tuple[str, ...]) -> tuple[str, ...]:
    """``order`` renumbered by reverse Cuthill–McKee on the graph of robot
    pairs under one collision rule, so that robots a rule relates lie close
    (a rule of robots far apart in the order makes the BDDs between them
    remember it); ``order`` itself when there is no rule, or every pair is
    under one."""
    rank = {r: k for k, r in enumerate(order)}
    edges = {tuple(sorted(rank[r] for r in rule.robots))
             for rule in pair_rules(problem)}
    n = len(order)
    if not edges or len(edges) == n * (n - 1) // 2:
        return order
    import numpy as np  # deferred: scipy costs 0.45 s to import, rules are rare
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    rows, cols = (np.array(ends, dtype=np.int64) for ends in zip(*edges, strict=True))
    graph = coo_matrix((np.ones(len(edges)), (rows, cols)), shape=(n, n)).tocsr()
    perm = reverse_cuthill_mckee(graph + graph.T, symmetric_mode=True)
    return tuple(order[k] for k in perm)


def _place_marks(enc: Encoding, owners: list[AbstractSet[str]]) -> list[str]:
    """The robots' interleaved bits in order, each mark (and its copy) after
    its last robot."""
    rank = {r: k for k, r in enumerate(enc.order)}
    last: dict[int, list[str]] = {}
    for m, robots in zip(enc.marks, owners, strict=True):
        known = [rank[r] for r in robots if r in rank]
        last.setdefault(max(known) if known else -1, []).extend((m, f"{m}c"))
    out = list(last.get(-1, []))
    for k, r in enumerate(enc.order):
        out += _interleave(enc.robot_vars[r]) + last.get(k, [])
    return out


@dataclass
class Encoding:
    """The variables in a BDD manager, with codes, predicates and decoding."""

    problem: Problem
    nba: NBA
    bdd: Any  # a dd BDD manager (dd.cudd.BDD or dd.autoref.BDD)
    q: Var  # the automaton state's variable
    order: tuple[str, ...] = ()
    robot_vars: dict[str, Var] = field(default_factory=dict)
    profile_bits: tuple[tuple[str, ...], ...] = ()   # per profile: its id's bits
    marks: tuple[str, ...] = ()
    mark_copies: tuple[str, ...] = ()  # per mark a second bit, declared after it
    _codes: dict = field(default_factory=dict)
    _preds: dict = field(default_factory=dict)
    _formulas: dict = field(default_factory=dict)

    @classmethod
    def build(cls, problem: Problem, nba: NBA, bdd, robot_order_=None,
              profiles: bool = False, marks: int | Sequence[AbstractSet[str]] = 0
              ) -> Encoding:
        """Declare the variables; ``profiles``: the ids of two transfer
        profiles (``ltlsym.symbolic.profiles``); ``marks``: how many mark bits,
        or per mark the robots its state formula speaks of. A mark is declared
        right after the bits of the last of its robots in the order: a set of
        states in which each robot's marks follow its own moves (a ``G F``
        target per robot) then has a BDD linear in the robots, not exponential
        (marks of no robot, or an int, go on top)."""

        enc = cls(problem, nba, bdd, _make_var("q", nba.num_states),
                  tuple(robot_order_ or robot_order(problem)))
        for k, r in enumerate(enc.order):
            enc.robot_vars[r] = _make_var(f"r{k}", len(problem.wts[r]))
        enc.profile_bits = tuple(tuple(f"P{k}_{j}" for j in range(ID_BITS))
                                 for k in (1, 2)) if profiles else ()
        owners = [frozenset()] * marks if isinstance(marks, int) else list(marks)
        enc.marks = tuple(f"m{j}" for j in range(len(owners)))
        enc.mark_copies = tuple(f"{m}c" for m in enc.marks)
        top = [*TAGS, *_interleave(enc.q), PHASE, MOVED]
        for names in enc.profile_bits:
            top += names
        bdd.declare(*(top + _place_marks(enc, owners)))
        return enc

    # -- variable sets ---------------------------------------------------------
    def all_vars(self) -> list[Var]:
        return [self.q, *(self.robot_vars[r] for r in self.order)]

    def robot_list(self) -> list[Var]:
        return [self.robot_vars[r] for r in self.order]

    def bits(self, copy: int, vars_=None) -> list[str]:
        """Bit names of ``copy`` of the given variables (default: all)."""
        out: list[str] = []
        for v in self.all_vars() if vars_ is None else vars_:
            out.extend(v.copies[copy])
        return out

    def rename(self, src: int, dst: int, vars_=None) -> dict[str, str]:
        """Renaming of copy ``src`` into copy ``dst``."""
        return dict(zip(self.bits(src, vars_), self.bits(dst, vars_), strict=True))

    def let(self, defs: dict, u):
        """``bdd.let(defs, u)``; ``u`` itself when there is nothing to rename
        (a one-state automaton, a one-region robot have no bits)."""
        return self.bdd.let(defs, u) if defs else u

    @property
    def num_state_bits(self) -> int:
        """Bits of one product state (robots and automaton, one copy)."""
        return len(self.bits(CUR))

    # -- predicates -----------------------------------------------------------
    def code(self, var: Var, k: int, copy: int = CUR):
        """The BDD of ``var == k`` in ``copy``."""
        key = (var.name, k, copy)
        u = self._codes.get(key)
        if u is None:
            bits = var.copies[copy]
            w = len(bits)
            u = self.bdd.cube({b: bool((k >> (w - 1 - j)) & 1)
                               for j, b in enumerate(bits)})
            self._codes[key] = u
        return u

    def domain(self, var: Var, copy: int = CUR):
        """``var < size``: the codes in use."""
        return self.values(var, range(var.size), copy)

    def values(self, var: Var, ks, copy: int = CUR):
        """``var in ks``."""
        u = self.bdd.false
        for k in ks:
            u |= self.code(var, k, copy)
        return u

    def regions(self, robot: str, regions, copy: int = CUR):
        """Robot ``robot`` is in one of ``regions`` (region ids)."""
        idx = self.problem.wts[robot].index
        ks = sorted(idx[q] for q in regions)
        return self.values(self.robot_vars[robot], ks, copy)

    def ap(self, name: str, copy: int = CUR):
        """The region predicate of proposition ``i@l`` (false for an unknown robot)."""
        key = (name, copy)
        u = self._preds.get(key)
        if u is None:
            u = self._preds[key] = self._region_predicate(name, copy)
        return u

    def _region_predicate(self, name: str, copy: int):
        """The regions where proposition ``name`` holds, uncached."""
        try:
            robot, place = split_ap(name)
        except ValueError:  # not ``i@l``: no robot's region
            return self.bdd.false
        if robot not in self.robot_vars:
            return self.bdd.false
        return self.regions(robot, self.problem.wts[robot].regions_of(place), copy)

    def formula(self, f, copy: int = CUR):
        """The joint states satisfying the state formula ``f``."""
        key = (f, copy)
        u = self._formulas.get(key)
        if u is not None:
            return u
        op = f.op
        if op == S.TRUE:
            u = self.bdd.true
        elif op == S.FALSE:
            u = self.bdd.false
        elif op == S.AP:
            u = self.ap(f.name, copy)
        elif op == S.NOT:
            u = ~self.formula(f.args[0], copy)
        elif op in (S.AND, S.OR):
            u = self.bdd.true if op == S.AND else self.bdd.false
            for a in f.args:
                u = (u & self.formula(a, copy)) if op == S.AND else (
                    u | self.formula(a, copy))
        else:
            raise ValueError(f"not a state formula: {f}")
        self._formulas[key] = u
        return u

    def state(self, joint, q: int | None, copy: int = CUR):
        """The single state ``(joint, q)`` (joint in problem order; ``q=None``:
        the robots only)."""
        u = self.bdd.true if q is None else self.code(self.q, q, copy)
        for r, region in zip(self.problem.robots, joint, strict=True):
            u &= self.code(self.robot_vars[r], self.problem.wts[r].index[region], copy)
        return u

    def equal(self, a: int, b: int, vars_=None):
        """Copies ``a`` and ``b`` of the given variables (default: all) are equal."""
        u = self.bdd.true
        for x, y in zip(self.bits(a, vars_), self.bits(b, vars_), strict=True):
            u &= self.bdd.apply("<=>", self.bdd.var(x), self.bdd.var(y))
        return u

    # -- decoding --------------------------------------------------------------
    def decode(self, assignment: dict, copy: int = CUR) -> tuple[tuple, int]:
        """``(joint, q)`` of an assignment (joint in problem order)."""
        def value(var: Var) -> int:
            k = 0
            for b in var.copies[copy]:
                k = 2 * k + int(bool(assignment.get(b, False)))
            return k

        joint = tuple(self.problem.wts[r].regions[value(self.robot_vars[r])]
                      for r in self.problem.robots)
        return joint, value(self.q)


def _make_var(name: str, size: int) -> Var:
    w = bits_for(size)
    cur, nxt, frz = (tuple(f"{name}_{j}{s}" for j in range(w)) for s in ("", "n", "f"))
    return Var(name, size, (cur, nxt, frz))


def _interleave(v: Var) -> list[str]:
    return [b for j in range(v.width) for b in (v.copies[CUR][j], v.copies[NXT][j],
                                                 v.copies[FRZ][j])]
