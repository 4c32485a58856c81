"""The cycle search split at its frozen state: two half-searches that meet
(docs/optimality.md, "Two halves that meet").

When no automaton is left to follow on the cycle (no transfer profiles) and a
required mark freezes the cycle at ``w``, an accepted lasso is a prefix to
``x``, a path ``w -> x`` and a path ``x -> w`` whose marks together are
accepted, of cost ``J = d(x) + alpha c(w -> x) + alpha c(x -> w)``. Two
Dijkstras start at ``w``, one along the moves and one against them, over the
states ``(x, w, marks)`` of :class:`~ltlsym.symbolic.cycle.CycleSearch`'s
first phase; they run interleaved, cheapest layer first. Each new layer is met
with every layer of the other half and the prefix layers, at no more than the
best meeting so far; the cheapest meeting is the optimum. The prefix cost never
enters a frontier: the joined frontier of the one-way search is a union over
every prefix cost, a far larger BDD than either half.

When every robot's moves are reversible at equal cost (each ``q -> q'`` has
``q' -> q`` at the same cost: grids, undirected graphs) and no swap rule
constrains a step, the backward half is the forward half: a path ``x -> w``
is a path ``w -> x`` walked back, through the same states and marks, at the
same cost, and a bound's per-robot fewest steps are the same both ways. Its
layers are then the forward layers themselves, computed once
(``stats["mirrored"]``).
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass

from ..model.costs import TOL
from ..model.wts import Problem
from .bound import StepBound
from .cycle import CycleSearch, Point
from .encoding import CUR, FRZ, MOVED, PHASE
from .lasso import Search, layers, robots_pre, split_by_cost, walk_back
from .relations import cost_key


@dataclass(frozen=True)
class Meeting:
    """The cheapest meeting: its cost and the layers that meet (indices into
    the forward and backward searches and the prefix entries)."""

    cost: float
    forward: int
    backward: int
    entry: int


class MeetSearch:
    """The split cycle search over a :class:`CycleSearch`'s states and moves."""

    @staticmethod
    def applies(cycle: CycleSearch) -> bool:
        """A frozen required mark, and no profile to carry along the cycle."""
        return cycle.codes is None and cycle.frozen is not None

    def __init__(self, cycle: CycleSearch, bound: float | None = None):
        """``bound``: leave out the states of plans dearer than it
        (:class:`~ltlsym.symbolic.bound.StepBound`)."""
        self.cycle, self.bdd, self.enc = cycle, cycle.bdd, cycle.enc
        self.care = None if bound is None else StepBound(cycle, bound)
        if self.care is not None and not self.care.prunes:
            self.care = None
        cycle.stats["bounded"] = self.care is not None
        self.tightens = tables_fit(cycle.enc.problem)
        self.mirrored = not cycle.trans.pairs and reversible(cycle.enc.problem)
        cycle.stats["mirrored"] = self.mirrored
        self.stats = cycle.stats
        self.codes = None
        self.halves = (Search(), Search())  # forward, backward
        self.meets: tuple[list, list] = ([], [])  # per half: BDDs to meet with
        self.best: Meeting | None = None
        self.pairs = 0
        enc = self.enc
        robots = enc.robot_list()
        self.hidden = set(enc.marks) | set(enc.bits(FRZ, robots)) | {PHASE, MOVED}
        self.acc2 = self._accepted_together()
        self.costs = [d for d, _ in cycle.entries]
        self.upto = list(itertools.accumulate(
            (u for _, u in cycle.entries), lambda a, b: a | b))

    # -- the two halves ---------------------------------------------------------
    def _forward(self, frontier, cost):
        c = self.cycle
        return self._within(0, cost, c.moves(c.trans.move_robots(frontier),
                                             c.walk_nxt, c.to_cur))

    def _backward(self, frontier, cost):
        c = self.cycle
        return self._within(1, cost, c.moves(c.trans.move_robots_back(frontier),
                                             c.walk, {}))

    def _within(self, half: int, cost: float, steps: list) -> list:
        """``steps`` (``[(increment, states)]``) inside the bound, if any."""
        if self.care is None:
            return steps
        return [(inc, u & self.care.care(half, cost + inc)) for inc, u in steps]

    def _tighten(self, cost: float) -> None:
        """A meeting of ``cost`` is known: the layers still to come keep only
        the states of plans no dearer (:class:`StepBound` at ``cost``). Every
        state of a cheaper plan is kept, so the optimum and its witness,
        walked back through the layers, are untouched."""
        if self.care is None:
            if not self.tightens:
                return
            self.care = StepBound(self.cycle, cost)
            self.tightens = self.care.prunes
            if not self.tightens:
                self.care = None
                return
        self.care.tighten(cost)
        self.stats["tightened"] = self.stats.get("tightened", 0) + 1

    def _accepted_together(self):
        """``acc(m | m')``: the marks ``m`` of one half and ``m'`` (the mark
        copies) of the other are accepted together."""
        bdd, enc = self.bdd, self.enc
        out = bdd.false
        for need, avoid in self.cycle.obj.acceptance:
            term = bdd.true
            for j, (m, n) in enumerate(zip(enc.marks, enc.mark_copies, strict=True)):
                if need >> j & 1:
                    term &= bdd.var(m) | bdd.var(n)
                if avoid >> j & 1:  # a mark needed and avoided: no term
                    term &= ~bdd.var(m) & ~bdd.var(n)
            out |= term
        return out

    def _completing(self, back):
        """``{(x, w, m) : some moved (x, w, m') in back, acc(m | m')}``."""
        enc, bdd = self.enc, self.bdd
        copies = dict(zip(enc.marks, enc.mark_copies, strict=True))
        moved = enc.let(copies, back & bdd.var(MOVED))
        return bdd.exist(set(enc.mark_copies) | {MOVED}, moved & self.acc2)

    # -- running ------------------------------------------------------------------
    def run(self) -> Meeting | None:
        c, bdd = self.cycle, self.bdd
        seeds = [(d, c._update_marks(u)) for d, u in c.seeds()]  # w's own marks
        ahead = layers(bdd, seeds, self._forward, c.limits, c._dominated)
        gens = itertools.tee(ahead, 2) if self.mirrored else (
            ahead, layers(bdd, seeds, self._backward, c.limits, c._dominated))
        last, done = [0.0, 0.0], [False, False]
        dmin = c.entries[0][0]
        while True:
            bound = float("inf") if self.best is None else self.best.cost - TOL
            open_ = [k for k in (0, 1) if not done[k] and last[k] + dmin < bound]
            if not open_:
                break
            k = min(open_, key=lambda k: last[k])
            layer = next(gens[k], None)
            if layer is None:
                done[k] = True
                continue
            self.halves[k].layers.append(layer)
            last[k] = layer.cost
            meets = layer.states if k == 0 else self._completing(layer.states)
            self.meets[k].append(meets)
            self._meet(k, len(self.meets[k]) - 1)
        self.stats.update({"method": "meet", "layers": sum(
            len(h.layers) for h in self.halves), "meetings": self.pairs})
        return self.best

    def _meet(self, k: int, i: int) -> None:
        """Meet layer ``i`` of half ``k`` with every layer of the other half."""
        c, bdd = self.cycle, self.bdd
        mine = self.halves[k].layers[i].cost
        for j, other in enumerate(self.meets[1 - k]):
            theirs = self.halves[1 - k].layers[j].cost
            cost = mine + theirs
            if self.best is not None and cost + c.entries[0][0] >= self.best.cost - TOL:
                continue
            c.limits.check()
            self.pairs += 1
            x = c.trans.and_exists(self.meets[k][i], other, self.hidden)
            if x == bdd.false:
                continue
            e = self._cheapest_entry(x, cost)
            if e is not None:
                f, b = (i, j) if k == 0 else (j, i)
                self.best = Meeting(c.entries[e][0] + cost, f, b, e)
                self._tighten(self.best.cost)

    def _cheapest_entry(self, x, cost: float) -> int | None:
        """The first prefix layer meeting ``x`` whose cost plus ``cost`` is
        below the best meeting: one test against the union of the layers
        that could still improve, then a bisection over the unions."""
        false = self.bdd.false
        bound = math.inf if self.best is None else self.best.cost - TOL
        hi = bisect.bisect_left(self.costs, bound - cost) - 1
        if hi < 0 or (x & self.upto[hi]) == false:
            return None
        lo = 0
        while lo < hi:
            mid = (lo + hi) // 2
            if (x & self.upto[mid]) != false:
                hi = mid
            else:
                lo = mid + 1
        return lo

    # -- the witness ------------------------------------------------------------
    def witness(self, m: Meeting):
        """``(prefix entry (joint, q0), cycle joint states)`` of the meeting."""
        c, bdd, enc = self.cycle, self.bdd, self.enc
        fwd, bwd = self.halves
        _, entry = c.entries[m.entry]
        at = bdd.exist(set(enc.q.copies[FRZ]), entry)
        t = c.pick(fwd.layers[m.forward].states & self.meets[1][m.backward] & at)
        s = c.pick(bwd.layers[m.backward].states & self._completes(t))
        ahead = walk_back(bdd, fwd, m.forward, t, c.predecessors, _seed, c.limits)
        back = walk_back(bdd, bwd, m.backward, s, self._successors, _seed, c.limits)
        x = c.joint(t)
        q0s = bdd.exist(set(enc.bits(CUR)), entry & enc.state(x, None, CUR))
        q0 = enc.decode(bdd.pick(q0s, care_vars=set(enc.q.copies[FRZ])), FRZ)[1]
        there = [c.joint(p) for p in reversed(back)]   # x ... w
        here = [c.joint(p) for p in ahead]             # w ... x
        return (x, q0), there[:-1] + here[:-1]

    def _completes(self, t: Point):
        """The moved backward states at ``t``'s ``x`` and ``w`` whose marks
        complete ``t``'s."""
        bdd, enc = self.bdd, self.enc
        robots = enc.robot_list()
        values = dict(t.values)
        bits = enc.bits(CUR, robots) + enc.bits(FRZ, robots)
        xw = bdd.cube({b: values[b] for b in bits})
        mine = bdd.cube({m: values[m] for m in enc.marks})
        need = bdd.exist(set(enc.marks), self.acc2 & mine)
        need = enc.let(dict(zip(enc.mark_copies, enc.marks, strict=True)), need)
        return xw & need & bdd.var(MOVED)

    def _successors(self, t: Point) -> list:
        """``[(cost, BDD, pick)]``: the backward search's states one step
        before ``t``, i.e. the team's steps out of ``t``'s joint state."""
        c, bdd = self.cycle, self.bdd
        values = dict(t.values)
        joint = c.joint(t)
        keep = {k: v for k, v in values.items() if k not in c._free_on_move(t)}
        base = bdd.cube(keep) & c._marks_before(t, joint) & c.trans.steps_from(joint)
        u, robots = robots_pre(self.enc, joint, back=False)
        return [(c.alpha * cost, y, c.pick) for cost, y in
                split_by_cost(bdd, base & u, robots)]


TIGHTEN_CELLS = 600_000
"""The best meeting bounds the later layers when the bound's tables, one
cell ``(y, w)`` per pair of a robot's regions, have at most this many cells
over the robots (``|Q_i|^2`` each; 541k for 32 robots on 130 regions): past
that, building them costs more than the pruning saves."""


def tables_fit(problem: Problem) -> bool:
    """Are the :class:`StepBound` tables of ``problem`` small enough to build
    in the middle of a search?"""
    return sum(len(w.regions) ** 2 for w in problem.wts.values()) <= TIGHTEN_CELLS


def reversible(problem: Problem) -> bool:
    """Has every move of every robot its reverse at the same cost? Then a
    team path walked back is a team path of the same cost."""
    seen: set[int] = set()
    for wts in problem.wts.values():
        if id(wts.moves) in seen:  # robots sharing one workspace's tables
            continue
        seen.add(id(wts.moves))
        cost = {(s, d): cost_key(c) for s, d, c in wts.moves}
        if any(cost.get((d, s)) != c for (s, d), c in cost.items()):
            return False
    return True


def _seed(p: Point) -> bool:
    """Both halves start, unmoved, at ``w``."""
    return not p.get(MOVED)
