"""A cost bound on the split cycle search (docs/optimality.md, "A cost bound
for the halves"): each layer keeps only the states that a plan of cost at
most the bound can pass at that layer's cost (the pruning of BDDA*, Edelkamp
and Reffel, with a lower bound that is one set per robot).

Every team step costs at least ``C``, the sum over the robots of their
cheapest move (stays included). A plan through the forward half's state
``(y, w, M)`` at cost ``g`` goes on from ``y`` to the join ``x`` and from
``x`` back to ``w``: ``J = g + alpha c(y -> x) + d(x) + alpha c(x -> w)``.
In steps of robot ``i`` (``s_i``, fewest moves), the walk ``y -> w`` has at
least ``r_i(y_i, w_i, M)`` of them: to ``w_i`` through a region of each
required mark that only robot ``i`` decides and ``M`` lacks; and the walk
with its prefix at least ``p_i(y_i, w_i) = min_x s_i(start, x) + alpha
(s_i(y, x) + s_i(x, w))``. So ``J >= g + C max(alpha r_i, p_i)`` for every
robot. The backward half's state ``(y, w, M)`` is the same with the walk
``w -> x -> y``. A state whose bound exceeds the bound of the search is on
no plan within it.
"""

from __future__ import annotations

import bisect
import heapq
from collections.abc import Iterable, Mapping

from ..model.costs import slack
from .encoding import CUR, FRZ, mark_robots

INF = float("inf")


def fewest_steps(wts, offsets: Mapping, back: bool = False, step: float = 1
                 ) -> dict:
    """``min_a offsets[a] + step * (fewest moves from a to q)`` for every
    region ``q`` (``back``: from ``q`` to ``a``)."""
    best = dict(offsets)
    heap = [(d, k, q) for k, (q, d) in enumerate(offsets.items())]
    heapq.heapify(heap)
    tick = len(heap)
    while heap:
        d, _, q = heapq.heappop(heap)
        if d > best.get(q, INF):
            continue
        for p, _c in (wts.pre(q) if back else wts.post(q)):
            if d + step < best.get(p, INF):
                best[p] = d + step
                tick += 1
                heapq.heappush(heap, (d + step, tick, p))
    return best


class StepBound:
    """The states ``(x, w, marks)`` of either half that a plan within
    ``bound`` can hold at a given layer cost (``care``)."""

    def __init__(self, cycle, bound: float):
        self.cycle, self.bound = cycle, bound
        problem = cycle.enc.problem
        self.unit = sum(min((c for _, _, c in problem.wts[r].moves), default=0)
                        for r in problem.robots)
        self._tables: list[list | None] = [None, None]
        self._memo: dict = {}

    def tables(self, half: int) -> list:
        """The robots' tables of half ``half``, built on first use (a search
        whose halves are one, ``ltlsym.symbolic.halves``, asks for one)."""
        out = self._tables[half]
        if out is None:
            cycle, problem = self.cycle, self.cycle.enc.problem
            frozen = cycle.marks[cycle.frozen] & cycle.walk
            owned = _owned_marks(cycle)
            out = self._tables[half] = [
                _RobotTable(cycle, r, frozen, owned.get(r, ()), half == 1)
                for r in problem.robots] if self.unit > 0 else []
        return out

    def tighten(self, bound: float) -> None:
        """Prune to ``bound`` from now on (a plan of that cost is known); the
        sets kept per room stay valid, as they do not depend on the bound."""
        self.bound = min(self.bound, bound)

    @property
    def prunes(self) -> bool:
        """Does the bound leave anything out (no: every step may be free)?"""
        return self.unit > 0

    def care(self, half: int, cost: float):
        """The states half ``half`` (0 forward, 1 backward) may keep at layer
        cost ``cost``: for every robot, ``C max(alpha r_i, p_i) <= bound -
        cost`` (only when it ``prunes``)."""
        bdd = self.cycle.bdd
        room = (self.bound - cost) / self.unit
        room += slack(room)
        key = (half, round(room, 9))
        u = self._memo.get(key)
        if u is None:
            u = bdd.true
            for table in self.tables(half):
                u &= table.within(room)
                if u == bdd.false:
                    break
            self._memo[key] = u
        return u


def _owned_marks(cycle) -> dict[str, list[int]]:
    """Per robot, the required marks (other than the frozen one) whose state
    formula only that robot's regions decide."""
    problem, req = cycle.enc.problem, cycle.obj.required
    out: dict[str, list[int]] = {}
    for j, t in enumerate(cycle.obj.marks):
        if req >> j & 1 and j != cycle.frozen:
            robots = mark_robots(t, problem)
            if len(robots) == 1:
                out.setdefault(next(iter(robots)), []).append(j)
    return out


class _RobotTable:
    """``max(alpha r_i(y, w, M), p_i(y, w)) <= room`` for one robot and half,
    as the intersection of one threshold set per part (``home``: ``alpha``
    times the fewest steps to ``w``; ``join``: ``p_i``; per owned mark, the
    steps through it, or the mark set): linear in the marks."""

    def __init__(self, cycle, robot: str, frozen, marks: Iterable[int], back: bool):
        enc, alpha = cycle.enc, cycle.alpha
        wts = enc.problem.wts[robot]
        start = fewest_steps(wts, {wts.initial: 0})
        targets = [_regions_where(cycle, robot, cycle.marks[j]) for j in marks]
        parts: list[list] = [[], []] + [[] for _ in targets]
        for w in _regions_where(cycle, robot, frozen):
            home = fewest_steps(wts, {w: 0}, back=not back)
            join = fewest_steps(wts, {x: start[x] + alpha * home[x] for x in start
                                      if x in home}, back=not back, step=alpha)
            parts[0].append((w, {x: alpha * d for x, d in home.items()}))
            parts[1].append((w, join))
            for k, t in enumerate(targets):
                via = fewest_steps(wts, {a: home[a] for a in t if a in home},
                                   back=not back)
                parts[2 + k].append((w, {x: alpha * d for x, d in via.items()}))
        bdd = enc.bdd
        self.parts = [_Threshold(enc, robot, rows) for rows in parts]
        self.marks = [None, None] + [bdd.var(enc.marks[j]) for j in marks]
        self.true = bdd.true

    def within(self, room: float):
        """The states ``(y, w, M)`` (this robot's bits) whose value is at most
        ``room``."""
        u = self.true
        for part, mark in zip(self.parts, self.marks, strict=True):
            v = part.within(room)
            u &= v if mark is None else (v | mark)
        return u


class _Threshold:
    """``value(y, w) <= room`` for a table ``[(w, {y: value})]``: the unions
    of the cubes ``(y, w)`` at or below each value."""

    def __init__(self, enc, robot: str, rows: list):
        wts, var, bdd = enc.problem.wts[robot], enc.robot_vars[robot], enc.bdd
        cells = sorted((value, y, w) for w, values in rows
                       for y, value in values.items() if value < INF)
        self.values: list[float] = []
        self.unions: list = []
        u = bdd.false
        for value, y, w in cells:
            u |= enc.code(var, wts.index[y], CUR) & enc.code(var, wts.index[w], FRZ)
            if self.values and self.values[-1] == value:
                self.unions[-1] = u
            else:
                self.values.append(value)
                self.unions.append(u)
        self.false = bdd.false

    def within(self, room: float):
        k = bisect.bisect_right(self.values, room)
        return self.false if k == 0 else self.unions[k - 1]


def _regions_where(cycle, robot: str, u) -> list:
    """The regions of ``robot`` at which some state of ``u`` (current bits)
    puts it."""
    enc = cycle.enc
    wts = enc.problem.wts[robot]
    false = enc.bdd.false
    return [q for q in wts.regions if (u & enc.regions(robot, [q], CUR)) != false]
