"""Macro-moves of the team: every robot to a region of its choice along a
cheapest path whose inner regions make none of its propositions true.

A robot's propositions are the formula's ``robot@place``; a region where one
of them holds is *labelled* for that robot. Paths run through unlabelled
regions only (their ends excepted), so that on the way a robot says nothing
the task could read: what the team says during a macro-move is what the
robots standing still and those arrived say. The team moves synchronously,
each robot waiting at its target (or, where it has no stay there, at its
source) until the last one arrives. Regions where the invariant's literals
over one robot fail are never entered by it.

Nothing here is trusted: every joint state of a macro-move is checked against
the automaton, the invariant and the collision rules by the search
(:mod:`ltlsym.events.search`), and the plan is verified as every plan is.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from ..model.wts import Joint, Problem, split_ap

TREES = 32
"""Cheapest-path trees kept per robot (the regions it has been searched from)."""
TINY = 1e-12
"""Free moves weigh this much in the path search (csgraph drops zero
weights); the plan's costs are added up exactly from the wTSs."""

Literals = tuple[frozenset[str], frozenset[str]]  # (true, false) propositions


class Robot:
    """One robot's regions, propositions and cheapest unlabelled paths."""

    def __init__(self, problem: Problem, name: str, props: Mapping[str, frozenset],
                 never: frozenset):
        w = problem.wts[name]
        self.name, self.wts = name, w
        self.regions = list(w.regions)
        self.index = w.index
        n = len(self.regions)
        self.holds = {p: _mask(self.index, qs, n) for p, qs in props.items()}
        self.labelled = np.zeros(n, dtype=bool)
        for m in self.holds.values():
            self.labelled |= m
        self.allowed = ~_mask(self.index, never, n)
        self._moves = _moves(w)
        self._trees: OrderedDict[int, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self._nearest: dict[tuple, tuple[float, int] | None] = {}
        self._atoms: dict[int, frozenset[str]] = {}
        self._adj: dict[int, list[tuple[float, int]]] = {}

    def tree(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """Cheapest costs and predecessors from region ``s`` over the moves
        out of ``s`` and out of unlabelled regions, into allowed regions; a
        region no such path reaches, over any moves between allowed regions."""
        hit = self._trees.get(s)
        if hit is not None:
            self._trees.move_to_end(s)
        else:
            src, dst, _ = self._moves
            inner = ~self.labelled & self.allowed
            inner[s] = True
            d, pred = self._dijkstra(s, inner[src] & self.allowed[dst])
            far = np.isinf(d)
            if far.any():  # what unlabelled paths miss, by any path (walked
                # back, its predecessors join the unlabelled paths' where they can)
                d2, pred2 = self._dijkstra(s, self.allowed[src] & self.allowed[dst])
                d[far] = d2[far]
                pred[far] = pred2[far]
            hit = self._trees[s] = (d, pred)
            if len(self._trees) > TREES:
                self._trees.popitem(last=False)
        return hit

    def reaches(self, s: int, t: int) -> bool:
        return not math.isinf(self.tree(s)[0][t])

    def _dijkstra(self, s: int, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        src, dst, cost = self._moves
        n = len(self.regions)
        m = scipy.sparse.csr_matrix((cost[ok], (src[ok], dst[ok])), shape=(n, n))
        d, pred = scipy.sparse.csgraph.dijkstra(m, indices=[s],
                                                return_predecessors=True)
        return d[0], pred[0]

    def path(self, s: int, t: int) -> list[int]:
        """The regions (indices) of the cheapest path ``s`` .. ``t`` (through
        labelled regions only where no other path is)."""
        pred = self.tree(s)[1]
        out = [t]
        while out[-1] != s:
            out.append(int(pred[out[-1]]))
        return out[::-1]

    def nearest(self, s: int, lits: Literals) -> tuple[float, int] | None:
        """The cheapest region (cost, index) from ``s`` where ``lits`` hold
        (``s`` itself at cost 0 if they hold there); ``None`` if unreachable."""
        key = (s, lits)
        if key in self._nearest:
            return self._nearest[key]
        ok = self.allowed.copy()
        pos, neg = lits
        for p in pos:
            ok &= self.holds[p]
        for p in neg:
            ok &= ~self.holds[p]
        if ok[s]:
            out: tuple[float, int] | None = (0.0, s)
        else:
            d = np.where(ok, self.tree(s)[0], np.inf)
            t = int(np.argmin(d))
            out = None if math.isinf(d[t]) else (float(d[t]), t)
        self._nearest[key] = out
        return out

    def neighbours(self, q: int) -> list[tuple[float, int]]:
        """``(cost, region)`` of the moves out of ``q`` to other regions,
        cheapest first."""
        hit = self._adj.get(q)
        if hit is None:
            src, dst, cost = self._moves
            at = np.flatnonzero((src == q) & self.allowed[dst])
            hit = self._adj[q] = sorted(zip(cost[at].tolist(), dst[at].tolist(),
                                            strict=True))
        return hit

    def neighbours_into(self, q: int) -> list[tuple[float, int]]:
        """``(cost, region)`` of the moves into ``q`` from other regions."""
        src, dst, cost = self._moves
        at = np.flatnonzero((dst == q) & self.allowed[src])
        return sorted(zip(cost[at].tolist(), src[at].tolist(), strict=True))

    def stay_cost(self, q: int) -> float | None:
        r = self.regions[q]
        return self.wts.cost(r, r)

    def move_cost(self, a: int, b: int) -> float:
        c = self.wts.cost(self.regions[a], self.regions[b])
        assert c is not None  # paths and stays are moves of the wTS
        return c

    def atoms_at(self, q: int) -> frozenset[str]:
        hit = self._atoms.get(q)
        if hit is None:
            hit = self._atoms[q] = frozenset(p for p, m in self.holds.items() if m[q])
        return hit


def _mask(index: Mapping, regions, n: int) -> np.ndarray:
    m = np.zeros(n, dtype=bool)
    for q in regions:
        if q in index:
            m[index[q]] = True
    return m


_MOVES: dict[tuple[int, int], tuple] = {}


def _moves(w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The moves between distinct regions of ``w`` as index and cost arrays
    (free moves at ``TINY``), one copy for the robots that share them."""
    key = (id(w.regions), id(w.moves))
    hit = _MOVES.get(key)
    if hit is not None and hit[0].regions is w.regions and hit[0].moves is w.moves:
        return hit[1]
    index = w.index
    moves = [(index[s], index[d], c) for s, d, c in w.moves if s != d]
    arrays = (np.array([m[0] for m in moves], dtype=np.int32),
              np.array([m[1] for m in moves], dtype=np.int32),
              np.maximum(np.array([m[2] for m in moves], dtype=np.float64), TINY))
    if len(_MOVES) >= 8:
        _MOVES.clear()
    _MOVES[key] = (w, arrays)
    return arrays


class Team:
    """The robots of ``problem`` with the propositions ``props`` names, and
    the joint states of their macro-moves."""

    def __init__(self, problem: Problem, props, invariant_literals: Literals):
        self.problem = problem
        self.slot = {r: k for k, r in enumerate(problem.robots)}
        mine: dict[str, dict[str, frozenset]] = {r: {} for r in problem.robots}
        for p in props:
            robot, _ = split_ap(p)
            if robot in mine:
                mine[robot][p] = problem.ap_regions(p)[1]
        must, never = invariant_literals
        self.robots = []
        for r in problem.robots:
            w = problem.wts[r]
            bad = {q for p in never if p in mine[r] for q in mine[r][p]}
            for p in must:
                if p in mine[r]:
                    bad |= set(w.regions) - set(mine[r][p])
            self.robots.append(Robot(problem, r, mine[r], frozenset(bad)))

    def start(self) -> tuple[int, ...]:
        return tuple(rb.index[q] for rb, q in zip(self.robots, self.problem.initial,
                                                  strict=True))

    def joint(self, x: tuple[int, ...]) -> Joint:
        return tuple(rb.regions[i] for rb, i in zip(self.robots, x, strict=True))

    def by_robot(self, pos, neg) -> dict[int, Literals] | None:
        """A cube's literals robot by robot (slot -> literals); ``None`` when
        it names a robot of no slot or contradicts itself."""
        out: dict[int, tuple[set, set]] = {}
        for names, k in ((pos, 0), (neg, 1)):
            for p in names:
                slot = self.slot.get(split_ap(p)[0])
                if slot is None:
                    return None
                out.setdefault(slot, (set(), set()))[k].add(p)
        if any(a & b for a, b in out.values()):
            return None
        return {k: (frozenset(a), frozenset(b)) for k, (a, b) in out.items()}

    def target(self, x: tuple[int, ...], need: Mapping[int, Literals]
               ) -> tuple[float, tuple[int, ...]] | None:
        """The cheapest configuration from ``x`` where every robot of
        ``need`` meets its literals (the others stay), and its path cost."""
        y = list(x)
        total = 0.0
        for k, lits in need.items():
            hit = self.robots[k].nearest(x[k], lits)
            if hit is None:
                return None
            total += hit[0]
            y[k] = hit[1]
        return total, tuple(y)

    def steps(self, x: tuple[int, ...], y: tuple[int, ...]) -> list[Step] | None:
        """The joint states after ``x`` of the macro-move ``x`` -> ``y``, each
        with the cost of the step into it and the robots that moved (``None``
        when a robot must wait where it has no stay)."""
        paths: dict[int, list[int]] = {}
        still = 0.0
        for k, (a, b) in enumerate(zip(x, y, strict=True)):
            if a != b:
                if math.isinf(self.robots[k].tree(a)[0][b]):
                    return None
                paths[k] = self.robots[k].path(a, b)
        if not paths:
            return []
        length = max(len(p) for p in paths.values()) - 1
        for k, a in enumerate(x):
            if k not in paths:
                c = self.robots[k].stay_cost(a)
                if c is None:
                    return None
                still += c
        for k, p in paths.items():
            if len(p) - 1 < length:
                rb = self.robots[k]
                pad = [p[-1]] * (length - len(p) + 1)
                if rb.stay_cost(p[-1]) is not None:
                    p.extend(pad)
                elif rb.stay_cost(p[0]) is not None:
                    paths[k] = [p[0]] * len(pad) + p
                else:
                    return None
        out = []
        z = list(x)
        for t in range(1, length + 1):
            cost = still
            moved = []
            for k, p in paths.items():
                a, b = p[t - 1], p[t]
                cost += self.robots[k].move_cost(a, b)
                if a != b:
                    z[k] = b
                    moved.append(k)
            out.append(Step(tuple(z), cost, tuple(moved)))
        return out

    def restless(self, x: tuple[int, ...]) -> list[tuple[int, ...]]:
        """Where the robots that cannot stay go in one step: each to its
        cheapest neighbour, and each such robot to each other neighbour."""
        must = [k for k, (rb, a) in enumerate(zip(self.robots, x, strict=True))
                if rb.stay_cost(a) is None]
        if not must or any(not self.robots[k].neighbours(x[k]) for k in must):
            return []
        base = list(x)
        for k in must:
            base[k] = self.robots[k].neighbours(x[k])[0][1]
        out = {tuple(base)}
        for k in must:
            for _, b in self.robots[k].neighbours(x[k])[1:]:
                out.add(tuple(base[:k]) + (b,) + tuple(base[k + 1:]))
        return sorted(out)

    def stay(self, x: tuple[int, ...]) -> list[Step] | None:
        """One step of every robot staying where it is (``None`` if one has
        no stay there)."""
        cost = 0.0
        for rb, a in zip(self.robots, x, strict=True):
            c = rb.stay_cost(a)
            if c is None:
                return None
            cost += c
        return [Step(x, cost, ())]

    def atoms(self, k: int, q: int) -> frozenset[str]:
        """Robot ``k``'s propositions true at its region ``q``."""
        return self.robots[k].atoms_at(q)


@dataclass(frozen=True)
class Step:
    """A joint state of a macro-move, the cost of the step into it and the
    robots that moved on that step."""

    config: tuple[int, ...]
    cost: float
    moved: tuple[int, ...]
