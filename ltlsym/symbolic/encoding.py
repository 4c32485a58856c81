"""Binary encoding of the product ``wts_1 x ... x wts_N x nba`` in BDD variables.

Every robot has one region variable of ``ceil(log2 |Q_i|)`` bits (most
significant first); the NBA state is one more such variable. Each bit has three
copies, interleaved bit by bit: current (``x``), next (``x'``) and frozen (the
copy of the state at which a lasso's cycle starts, liveness-to-safety). One extra
bit ``acc`` records that the cycle visited an accepting state. The NBA bits and
``acc`` come first; robots follow in an order that keeps robots sharing a group
or a formula conjunct adjacent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..automata.nba import NBA
from ..ltl.syntax import AND, atoms
from ..model.wts import Problem, split_ap

CUR, NXT, FRZ = 0, 1, 2
ACC = "acc"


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


def robot_order(problem: Problem) -> tuple[str, ...]:
    """Robots in a BDD-friendly order: greedy chain over shared conjuncts/groups.

    Two robots are related once per top-level conjunct of the task and per group
    that mentions both; each next robot is the unplaced one most related to the
    last placed (ties: most related to all placed, then problem order).
    """
    robots = list(problem.robots)
    weight = {(a, b): 0 for a in robots for b in robots}
    task = problem.task
    conjuncts = task.args if task.op == AND else (task,)
    clusters = [{split_ap(a)[0] for a in atoms(c) if "@" in a} for c in conjuncts]
    clusters += [set(g.robots) for g in problem.groups]
    for members in clusters:
        members = [r for r in members if r in problem.wts]
        for a in members:
            for b in members:
                if a != b:
                    weight[a, b] += 1
    first = next((split_ap(a)[0] for a in problem.aps
                  if "@" in a and split_ap(a)[0] in problem.wts), robots[0])
    order = [first]
    rest = [r for r in robots if r != first]
    while rest:
        last = order[-1]
        best = max(rest, key=lambda r: (weight[last, r],
                                        sum(weight[p, r] for p in order),
                                        -robots.index(r)))
        order.append(best)
        rest.remove(best)
    return tuple(order)


@dataclass
class Encoding:
    """The product's variables in a BDD manager, with codes and decoding."""

    problem: Problem
    nba: NBA
    bdd: object
    order: tuple[str, ...] = ()
    robot_vars: dict[str, Var] = field(default_factory=dict)
    q: Var | None = None
    _codes: dict = field(default_factory=dict)
    _preds: dict = field(default_factory=dict)

    @classmethod
    def build(cls, problem: Problem, nba: NBA, bdd, order=None,
              nba_first: bool = True) -> Encoding:
        """Declare the variables: ``acc`` and the NBA bits first (or last)."""
        enc = cls(problem, nba, bdd, tuple(order or robot_order(problem)))
        enc.q = _make_var("q", nba.num_states)
        robots = []
        for r in enc.order:
            v = _make_var(f"r{len(enc.robot_vars)}", len(problem.wts[r]))
            enc.robot_vars[r] = v
            robots += _interleave(v)
        top = [ACC, *_interleave(enc.q)]
        bdd.declare(*(top + robots if nba_first else robots + top))
        return enc

    # -- variable sets ---------------------------------------------------------
    def all_vars(self) -> list[Var]:
        return [self.q, *(self.robot_vars[r] for r in self.order)]

    def bits(self, copy: int, vars_=None) -> list[str]:
        """Bit names of ``copy`` of the given variables (default: all)."""
        out: list[str] = []
        for v in self.all_vars() if vars_ is None else vars_:
            out.extend(v.copies[copy])
        return out

    def rename(self, src: int, dst: int, vars_=None) -> dict[str, str]:
        """Renaming of copy ``src`` into copy ``dst``."""
        return dict(zip(self.bits(src, vars_), self.bits(dst, vars_), strict=True))

    @property
    def num_state_bits(self) -> int:
        """Bits of one product state (robots and NBA, one copy)."""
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
            try:
                robot, place = split_ap(name)
            except ValueError:
                robot = place = None
            if robot not in self.robot_vars:
                u = self.bdd.false
            else:
                u = self.regions(robot, self.problem.wts[robot].regions_of(place), copy)
            self._preds[key] = u
        return u

    def state(self, joint, q: int, copy: int = CUR):
        """The single product state ``(joint, q)`` (joint in problem order)."""
        u = self.code(self.q, q, copy)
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
    return Var(name, size, tuple(tuple(f"{name}_{j}{s}" for j in range(w))
                                 for s in ("", "n", "f")))


def _interleave(v: Var) -> list[str]:
    return [b for j in range(v.width) for b in (v.copies[CUR][j], v.copies[NXT][j],
                                                 v.copies[FRZ][j])]
