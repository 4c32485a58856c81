"""Collision-free plans by conflict-based search on one word
(docs/optimality.md, "Collision rules by conflict-based search").

An optimal plan of the relaxation (the problem without its collision rules)
fixes a lasso shape, ``P`` prefix steps and a cycle of ``L``, and for each
robot its *observation* at each time: the propositions of ``phi`` about that
robot that hold there. A team run of the same shape in which every robot
keeps its observation at every time has the relaxed plan's word, so it
satisfies ``phi`` as that plan does; each robot's part of it is a path in
the robot's time-expanded wTS, and the robots meet only through the rules.

Conflict-based search (CBS; Sharon, Stern, Felner and Sturtevant, 2015) looks
for such a run that keeps the rules. A node of its constraint tree forbids
robots a region at a time, or a move at a time; each robot of the node takes a
cheapest path under its constraints, with the fewest conflicts with the other
robots' paths among the cheapest. The node's first conflict, a vertex or swap
conflict on the prefix, the cycle or the cycle's closing step, branches into
two children, one of the two robots giving way; nodes are expanded cheapest
first. The first node without a conflict is the plan.

Every run of the relaxation's shape costs at least the relaxation's optimum,
which is a lower bound on the optimum under the rules: a plan found at that
cost is optimal (:mod:`ltlsym.lazy` decides, and otherwise keeps the plan as
an upper bound with that lower bound).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .ltl.nnf import nnf
from .ltl.semantics import holds
from .ltl.syntax import AP, NOT, Formula, atoms
from .model.wts import WTS, Problem, Region, split_ap
from .objective import Objective
from .plan import Plan, canonical_plan

Vertex = tuple[int, Region]
"""``(t, q)``: the robot is not in region ``q`` at time ``t``."""
Move = tuple[int, Region, Region]
"""``(t, a, b)``: the robot does not move ``a -> b`` on step ``t``."""


@dataclass(frozen=True)
class Shape:
    """A lasso's times: ``0 .. length - 1``; ``prefix`` of them before the
    cycle, whose closing step goes from time ``length - 1`` back to time
    ``prefix``."""

    prefix: int
    length: int

    def after(self, t: int) -> int:
        """The time step ``t`` leads to (the closing step wraps to ``prefix``)."""
        return t + 1 if t + 1 < self.length else self.prefix

    def weight(self, t: int, alpha: float) -> float:
        """The weight of step ``t`` in the plan's cost: 1 on the prefix,
        ``alpha`` on the cycle."""
        return 1 if t < self.prefix else alpha


@dataclass(frozen=True)
class Rule:
    """What the rules forbid two given robots: sharing a region outside
    ``vertex_exempt`` (``None``: no vertex rule), swapping along an edge
    unless both regions are in one of ``swap_exempt``."""

    vertex_exempt: frozenset | None
    swap_exempt: tuple[frozenset, ...]

    def shares(self, q: Region) -> bool:
        """Whether two robots in ``q`` break the rule."""
        return self.vertex_exempt is not None and q not in self.vertex_exempt

    def swaps(self, a: Region, b: Region) -> bool:
        """Whether two robots trading ``a`` and ``b`` break the rule."""
        return a != b and any(not (a in e and b in e) for e in self.swap_exempt)


def pair_rules(problem: Problem) -> dict[tuple[int, int], Rule]:
    """The rule of each pair of robot indices ``i < j`` that a collision rule
    covers: vertex exemptions intersected, swap rules side by side."""
    slot = {r: k for k, r in enumerate(problem.robots)}
    vertex: dict[tuple[int, int], frozenset] = {}
    swap: dict[tuple[int, int], list] = {}
    for rule in problem.collisions:
        ids = sorted(slot[r] for r in rule.robots)
        for i, j in itertools.combinations(ids, 2):
            if rule.vertex:
                vertex[i, j] = vertex[i, j] & rule.exempt if (i, j) in vertex \
                    else rule.exempt
            if rule.swap:
                swap.setdefault((i, j), []).append(rule.exempt)
    return {p: Rule(vertex.get(p), tuple(swap.get(p, ())))
            for p in set(vertex) | set(swap)}


@dataclass(frozen=True)
class Conflict:
    """Robots ``i`` and ``j`` break a rule at time ``t``: both in ``a`` (a
    vertex conflict, ``b`` is ``None``) or trading ``a`` (``i``'s region) and
    ``b`` on step ``t``."""

    t: int
    i: int
    j: int
    a: Region
    b: Region | None = None

    def constraints(self) -> tuple[tuple[int, Vertex | Move], ...]:
        """The two ways out: robot ``i`` gives way, or robot ``j`` does."""
        if self.b is None:
            return (self.i, (self.t, self.a)), (self.j, (self.t, self.a))
        return (self.i, (self.t, self.a, self.b)), (self.j, (self.t, self.b, self.a))


def conflicts(tracks: Sequence[Sequence[Region]], shape: Shape,
              rules: Mapping[tuple[int, int], Rule], first: bool = False
              ) -> list[Conflict]:
    """The conflicts of ``tracks`` (one region per robot and time) under
    ``rules``, earliest first (only the first with ``first``)."""
    out: list[Conflict] = []
    for t in range(shape.length):
        here: dict[Region, list[int]] = {}
        moves: dict[tuple[Region, Region], list[int]] = {}
        nxt = shape.after(t)
        for k, track in enumerate(tracks):
            here.setdefault(track[t], []).append(k)
            moves.setdefault((track[t], track[nxt]), []).append(k)
        for q, ks in here.items():
            for i, j in itertools.combinations(ks, 2):
                rule = rules.get((i, j))
                if rule is not None and rule.shares(q):
                    out.append(Conflict(t, i, j, q))
        for (a, b), ks in moves.items():
            for j in moves.get((b, a), ()) if a != b else ():
                for i in ks:
                    rule = rules.get((min(i, j), max(i, j)))
                    if i < j and rule is not None and rule.swaps(a, b):
                        out.append(Conflict(t, i, j, a, b))
        if first and out:
            return out[:1]
    return out


def _hops_to(wts: WTS, goals) -> dict[Region, int]:
    """Fewest moves from each region to one of ``goals`` (breadth first on
    the reversed moves)."""
    dist = {g: 0 for g in goals}
    queue = deque(dist)
    while queue:
        q = queue.popleft()
        for p, _ in wts.pre(q):
            if p not in dist:
                dist[p] = dist[q] + 1
                queue.append(p)
    return dist


@dataclass
class Walker:
    """One robot's paths over ``shape``: its observation at each time ``t``
    fits ``want[t]`` (``seen``: its observation in each region), and its
    cycle enters each region set of ``visits`` at some time.

    An observation fits when it differs only by propositions ``loose``
    allows: ``loose[0]`` may be added (they occur in ``phi`` only
    positively), ``loose[1]`` dropped (only negatively); ``phi`` in negation
    normal form is monotone in each, so the team's word still satisfies it.
    ``visits`` are the robot's own recurrence marks (a ``G F`` over its
    propositions alone), which the cycle may meet at any time."""

    wts: WTS
    seen: Mapping[Region, frozenset]
    want: tuple[frozenset, ...]
    shape: Shape
    alpha: float
    loose: tuple[frozenset, frozenset] = (frozenset(), frozenset())
    visits: tuple[frozenset, ...] = ()

    def __post_init__(self):
        self.cheapest = min((c for _, _, c in self.wts.moves), default=0)
        fit: dict[frozenset, frozenset] = {}
        for w in set(self.want):
            fit[w] = frozenset(q for q in self.wts.regions
                               if self._fits(w, self.seen[q]))
        self.fit = [fit[w] for w in self.want]
        self.waypoint = self._waypoints()
        self.graph = Graph(self.wts, self.visits)
        self.allowed = [np.array([q in f for q in self.graph.regions])
                        for f in self.fit]

    def _fits(self, want: frozenset, seen: frozenset) -> bool:
        return want - seen <= self.loose[1] and seen - want <= self.loose[0]

    def _waypoints(self) -> list[tuple[int, dict] | None]:
        """For each time, the next later time whose observation requires a
        proposition, and the fewest moves to a region that fits it (a
        reachability cut)."""
        out: list[tuple[int, dict] | None] = [None] * (self.shape.length + 1)
        nxt = None
        hops: dict[frozenset, dict] = {}
        for t in range(self.shape.length - 1, -1, -1):
            out[t] = nxt
            w = self.want[t]
            if w - self.loose[1]:
                if w not in hops:
                    hops[w] = _hops_to(self.wts, self.fit[t])
                nxt = (t, hops[w])
        return out

    def idle(self, prefer: Region | None = None) -> int:
        """The robot's slack: the steps it stands still on a cheapest path
        that moves least."""
        got = self.best_path(frozenset(), None, prefer)
        if got is None:
            return 0
        track, s = got[0], self.shape
        return sum(track[t] == track[s.after(t)] for t in range(s.length))

    def best_path(self, banned: frozenset, crowd: Mapping[tuple, int] | None,
                  prefer: Region | None = None, tries: int = 32
                  ) -> tuple[tuple[Region, ...], float] | None:
        """A cheapest path over the shape from the start (its cycle back to
        the region it starts in), avoiding ``banned`` (vertices and moves),
        with the fewest entries of ``crowd`` (other robots' times and
        regions, and their moves; ``None``: the fewest moves) among the
        cheapest; ``None`` if none was
        found. The cycle's regions are tried in the order of the cheapest
        prefix to them, ``prefer`` first among equals, then the least crowded
        and nearest the next region the word requires, at most ``tries`` of
        them."""
        s, g = self.shape, self.graph
        start = g.at[self.wts.initial]
        if self.wts.initial not in self.fit[0] or (0, self.wts.initial) in banned:
            return None
        on_v, on_m = g.still(s.length) if crowd is None else g.crowding(crowd,
                                                                        s.length)
        off_v, off_m = g.banned(banned)
        cost0 = np.full(g.n, np.inf)
        cost0[start] = 0.0
        pre = g.layers(self, 0, s.prefix, cost0, np.zeros(g.n), on_v, on_m, off_v,
                       off_m, None)
        cost_p, conf_p = pre[0], pre[1]
        way = self.waypoint[s.prefix]
        left = s.length if way is None else way[0] - s.prefix
        ends = [int(q) for q in np.flatnonzero(np.isfinite(cost_p))
                if way is None or way[1].get(g.regions[q], left + 1) <= left]
        want = g.at.get(prefer, -1)
        near = {} if way is None else way[1]
        order = sorted(ends, key=lambda q: (cost_p[q], q != want, conf_p[q],
                                            near.get(g.regions[q], 0), q))
        cycle_low = self.alpha * (s.length - s.prefix) * self.cheapest
        best = None
        for e in order[:tries]:
            if best is not None and (cost_p[e] + cycle_low, conf_p[e]) >= best[0]:
                break
            got = g.layers(self, s.prefix, s.length, cost_p, conf_p, on_v, on_m,
                           off_v, off_m, int(e))
            if got is not None and (best is None or got[0] < best[0]):
                best = (got[0], e, got[1])
        if best is None:
            return None
        (total, _), end, (back, last) = best
        path = g.unwind(pre[2], end, 1) + g.unwind(back, last, g.marks)[1:]
        return tuple(g.regions[q] for q in path[:s.length]), float(total)


class Graph:
    """A wTS as arrays for layer-by-layer dynamic programming over the
    time-expanded graph: region ``k`` is ``regions[k]``; move ``i`` goes
    ``src[i] -> dst[i]`` at ``cost[i]``."""

    def __init__(self, wts: WTS, visits: Sequence[frozenset]):
        self.regions = list(wts.regions)
        self.at = {q: k for k, q in enumerate(self.regions)}
        self.n = len(self.regions)
        self.src = np.array([self.at[a] for a, _, _ in wts.moves], dtype=np.int64)
        self.dst = np.array([self.at[b] for _, b, _ in wts.moves], dtype=np.int64)
        self.cost = np.array([float(c) for _, _, c in wts.moves])
        self.move = {(a, b): i for i, (a, b, _) in enumerate(wts.moves)}
        self.marks = 1 << len(visits)
        self.mask = np.array([sum(1 << v for v, qs in enumerate(visits) if q in qs)
                              for q in self.regions], dtype=np.int64)
        self._edges: dict[int, tuple] = {}

    def edges(self, k: int) -> tuple[np.ndarray, ...]:
        """The moves over states ``region * k + visits`` (``k`` visit sets):
        source, target, move index, target region."""
        if k not in self._edges:
            marks = np.arange(k)[None, :]
            made = self.mask[self.dst][:, None] if k > 1 else 0
            src = (self.src[:, None] * k + marks).ravel()
            dst = (self.dst[:, None] * k + (marks | made)).ravel()
            moves = np.repeat(np.arange(len(self.src)), k)
            self._edges[k] = (src, dst, moves, dst // k)
        return self._edges[k]

    def crowding(self, crowd: Mapping[tuple, int], length: int):
        """``crowd`` as arrays: robots per time and region, and per step and
        move the robots making the opposite move (a swap with this one)."""
        on_v = np.zeros((length + 1, self.n))
        on_m: dict[int, np.ndarray] = {}
        for key, count in crowd.items():
            if len(key) == 2:
                if key[1] in self.at:
                    on_v[key[0], self.at[key[1]]] += count
            else:
                i = self.move.get((key[2], key[1]))
                if i is not None:
                    row = on_m.setdefault(key[0], np.zeros(len(self.src)))
                    row[i] += count
        return on_v, on_m

    def still(self, length: int):
        """Crowding arrays that count one for each move to another region: the
        fewest moves among the cheapest ways."""
        moving = (self.src != self.dst).astype(float)
        return np.zeros((length + 1, self.n)), dict.fromkeys(range(length), moving)

    def banned(self, banned: frozenset):
        """``banned`` as region indices per time and move indices per step."""
        off_v: dict[int, list[int]] = {}
        off_m: dict[int, list[int]] = {}
        for key in banned:
            if len(key) == 2 and key[1] in self.at:
                off_v.setdefault(key[0], []).append(self.at[key[1]])
            elif len(key) == 3 and (key[1], key[2]) in self.move:
                off_m.setdefault(key[0], []).append(self.move[key[1], key[2]])
        return off_v, off_m

    def layers(self, walker, t0, t1, cost, conf, on_v, on_m, off_v, off_m, entry):
        """Cheapest, then least crowded, ways from time ``t0`` to ``t1``.

        The prefix (``entry`` ``None``): from the costs ``cost`` (and
        crowding ``conf``) per region at ``t0``, returns the costs, crowding
        and each layer's predecessors at ``t1``. The cycle: from ``entry``
        alone at ``t0``, with the visits as a bitmask, back to ``entry`` at
        ``t1`` with every visit made: ``((cost, crowding), (first state,
        predecessors, last state))`` or ``None``."""
        shape, alpha = walker.shape, walker.alpha
        k = self.marks if entry is not None else 1
        size = self.n * k
        g = np.full(size, np.inf)
        c = np.zeros(size)
        if entry is None:
            g[:self.n], c[:self.n] = cost, conf
        else:
            first = entry * k + int(self.mask[entry])
            g[first], c[first] = cost[entry], conf[entry]
        src, dst, moves, to = self.edges(k)
        step = self.cost[moves]
        back = []
        for t in range(t0, t1):
            t2 = t + 1
            cand = g[src] + step * shape.weight(t, alpha)
            ok = np.isfinite(cand)
            if t in off_m:
                ok &= ~np.isin(moves, off_m[t])
            if t2 == shape.length:
                ok &= to == entry
            else:
                allowed = walker.allowed[t2].copy()
                if t2 in off_v:
                    allowed[off_v[t2]] = False
                ok &= allowed[to]
            extra = on_m[t][moves] if t in on_m else 0.0
            if t2 < shape.length:
                extra = extra + on_v[t2][to]
            g2 = np.full(size, np.inf)
            np.minimum.at(g2, dst[ok], cand[ok])
            tie = ok & (cand <= g2[dst] + 1e-9 * np.maximum(1.0, np.abs(cand)))
            cc = c[src] + extra
            c2 = np.full(size, np.inf)
            np.minimum.at(c2, dst[tie], cc[tie])
            win = tie & (cc == c2[dst])
            parent = np.full(size, -1, dtype=np.int64)
            parent[dst[win]] = src[win]
            back.append(parent)
            g, c = g2, np.where(np.isfinite(c2), c2, 0.0)
        if entry is None:
            return g, c, back
        last = entry * k + (k - 1)
        if not np.isfinite(g[last]):
            return None
        return (g[last], c[last]), (back, last)

    def unwind(self, back, last: int, k: int) -> list[int]:
        """The regions of the way that ends in state ``last``, one per layer
        of ``back`` (each layer's predecessors) and one more; ``k`` visit sets
        per region."""
        state = last
        out = [state]
        for parent in reversed(back):
            state = int(parent[state])
            out.append(state)
        return [s // k for s in reversed(out)]


def polarity(f: Formula) -> tuple[frozenset, frozenset]:
    """The propositions that occur in ``f``'s negation normal form only
    positively, and those that occur only negatively."""
    pos: set[str] = set()
    neg: set[str] = set()
    stack = [(nnf(f), False)]
    while stack:
        g, under_not = stack.pop()
        if g.op == AP:
            (neg if under_not else pos).add(str(g.name))
        else:
            stack.extend((a, g.op == NOT) for a in g.args)
    return frozenset(pos - neg), frozenset(neg - pos)


def observations(problem: Problem) -> list[dict[Region, frozenset]]:
    """Each robot's observation in each of its regions: the propositions of
    ``phi`` about it that hold there."""
    out: list[dict[Region, set]] = [{q: set() for q in problem.wts[r].regions}
                                    for r in problem.robots]
    for name, k, regions in problem._ap_table:
        for q in regions:
            out[k][q].add(name)
    return [{q: frozenset(v) for q, v in seen.items()} for seen in out]


def tracks_of(plan: Plan, wait: int = 0, linger: int = 0
              ) -> tuple[Shape, list[tuple[Region, ...]]]:
    """The lasso's shape and each robot's region at each time, with ``wait``
    more steps in the initial state and ``linger`` more at the cycle's end."""
    run = (tuple(plan.run()[:1]) * wait + tuple(plan.prefix) + tuple(plan.suffix)
           + tuple(plan.suffix[-1:]) * linger)
    return (Shape(len(plan.prefix) + wait, len(run)),
            [tuple(j[k] for j in run) for k in range(len(plan.robots))])


@dataclass(frozen=True)
class Node:
    """A node of the constraint tree: the constraints of each robot, its
    path and cost under them, and the number of conflicts left."""

    cost: float
    left: int
    banned: tuple[frozenset, ...]
    tracks: tuple[tuple[Region, ...], ...]
    costs: tuple[float, ...]


@dataclass
class Repair:
    """What the search found: a plan keeping the rules (or ``None``) and its
    statistics."""

    plan: Plan | None
    stats: dict


def crowd_of(tracks: Sequence[Sequence[Region]], shape: Shape, skip: int,
             rules: Mapping[tuple[int, int], Rule]) -> dict[tuple, int]:
    """How many robots other than ``skip`` it may not meet, under ``rules``,
    in each region at each time, and how many make each move at each step
    that it may not make the other way: its possible conflicts (a region the
    rule exempts, such as a meeting region, counts for none)."""
    crowd: dict[tuple, int] = {}
    for k, track in enumerate(tracks):
        rule = rules.get((min(k, skip), max(k, skip)))
        if k == skip or rule is None:
            continue
        for t in range(shape.length):
            a, b = track[t], track[shape.after(t)]
            keys = ((t, a),) if rule.shares(a) else ()
            for key in keys + (((t, a, b),) if rule.swaps(a, b) else ()):
                crowd[key] = crowd.get(key, 0) + 1
    return crowd


def conflict_free(problem: Problem, objective: Objective, plan: Plan, alpha: float,
                  limits, seconds: float, max_nodes: int = 20_000, wait: int = 0,
                  linger: int = 0) -> Repair:
    """A plan of ``problem`` with ``plan``'s shape that keeps
    ``problem.collisions`` and satisfies ``phi`` as ``plan`` does (the
    module's docstring), by conflict-based search: its root (prioritized
    planning), then ``seconds`` more (and ``limits``) and ``max_nodes``
    expanded nodes at most; its plan is ``None`` when
    none was found. With ``wait`` (``linger``), the team stays that many
    steps more in the initial state (at the cycle's end): the word repeats
    those letters, so the caller verifies the plan; it costs more than the
    relaxation's, but the robots have room to give way."""
    started = time.perf_counter()
    shape, relaxed = tracks_of(plan, wait, linger)
    rules = pair_rules(problem)
    walkers = _walkers(problem, objective, plan, shape, relaxed, alpha)
    stats = {"cbs_nodes": 0,
             "cbs_conflicts_relaxed": len(conflicts(relaxed, shape, rules))}
    root = _root(walkers, relaxed, shape, rules, limits)
    if root is None:
        return Repair(None, _done(stats, started, "no path"))
    deadline = time.perf_counter() + seconds
    tie = itertools.count()
    heap = [(root.cost, root.left, next(tie), root)]
    while heap:
        limits.check()
        node = heapq.heappop(heap)[3]
        stats["cbs_nodes"] += 1
        found = conflicts(node.tracks, shape, rules, first=True)
        if not found:
            return Repair(_plan(problem, node.tracks, shape),
                          _done(stats, started, "found"))
        if stats["cbs_nodes"] >= max_nodes or time.perf_counter() > deadline:
            return Repair(None, _done(stats, started, "budget"))
        for k, ban in found[0].constraints():
            child = _child(node, k, ban, walkers, shape, rules)
            if child is not None:
                heapq.heappush(heap, (child.cost, child.left, next(tie), child))
    return Repair(None, _done(stats, started, "exhausted"))


def _walkers(problem, objective, plan, shape, relaxed, alpha) -> list[Walker]:
    """Each robot's :class:`Walker`: its observations along ``plan`` kept
    (up to the propositions ``phi`` is monotone in), except the propositions
    :func:`word_needs` frees, of which it keeps only what it pins."""
    loose = polarity(problem.formula)
    seen = observations(problem)
    needs = word_needs(problem, objective, plan, shape.prefix, loose[0])
    out = []
    for k, r in enumerate(problem.robots):
        pins = needs.pins.get(k, {})
        kept = frozenset(a for v in pins.values() for a in v)
        sees = {q: v - (needs.free - kept) for q, v in seen[k].items()}
        want = tuple((seen[k][q] - needs.free) | pins.get(t, frozenset())
                     for t, q in enumerate(relaxed[k]))
        visits = tuple(frozenset(q for q in problem.wts[r].regions
                                 if holds(f, (), (seen[k][q],)))
                       for f in needs.visits.get(k, ()))
        out.append(Walker(problem.wts[r], sees, want, shape, alpha, loose, visits))
    return out


@dataclass(frozen=True)
class Needs:
    """What the word must keep of the recurrence marks ``plan``'s cycle
    meets: ``free`` propositions may hold or not at any time, except that
    robot ``k`` makes ``pins[k][t]`` true at time ``t`` and its cycle visits
    a region of each of ``visits[k]`` (marks over its propositions alone)."""

    free: frozenset
    pins: dict[int, dict[int, frozenset]]
    visits: dict[int, tuple[Formula, ...]]


def word_needs(problem: Problem, objective: Objective, plan: Plan, start: int,
               positive: frozenset) -> Needs:
    """The :class:`Needs` of ``plan`` (its cycle from time ``start``): a term
    of the acceptance condition that its cycle meets; the free propositions
    occur in ``phi`` only positively and nowhere but in the marks that term
    does not avoid. Each mark the term needs is met once: by a robot's visit
    when it speaks of that robot alone, else at the first cycle time it
    holds, by a fewest set of free propositions true there (the rest of that
    letter kept)."""
    letters = [problem.letter(j) for j in plan.suffix]
    hit = sum(1 << m for m, f in enumerate(objective.marks)
              if any(holds(f, (), (w,)) for w in letters))
    term = next(((need, avoid) for need, avoid in objective.acceptance
                 if need & ~hit == 0 and avoid & hit == 0), None)
    if term is None:
        return Needs(frozenset(), {}, {})
    bound = set(atoms(objective.invariant)) | set(objective.nba.aps) | {
        a for m, f in enumerate(objective.marks) if term[1] >> m & 1 for a in atoms(f)}
    free = frozenset(positive - bound)
    slot = {r: k for k, r in enumerate(problem.robots)}
    pins: dict[int, dict[int, frozenset]] = {}
    visits: dict[int, list[Formula]] = {}
    for m, f in enumerate(objective.marks):
        if not term[0] >> m & 1:
            continue
        robots = {split_ap(a)[0] for a in atoms(f)}
        if len(robots) == 1 and set(atoms(f)) <= free and robots <= set(slot):
            visits.setdefault(slot[robots.pop()], []).append(f)
            continue
        i = next(i for i, w in enumerate(letters) if holds(f, (), (w,)))
        for a in _fewest(f, letters[i], free):
            k = slot[split_ap(a)[0]]
            at = pins.setdefault(k, {})
            at[start + i] = at.get(start + i, frozenset()) | {a}
    return Needs(free, pins, {k: tuple(v) for k, v in visits.items()})


def _fewest(f: Formula, letter: frozenset, free: frozenset) -> frozenset:
    """The free propositions of ``letter`` that ``f`` needs there, one
    dropped at a time while ``f`` still holds (``f`` is monotone in them)."""
    keep = set(letter & free)
    base = letter - free
    for a in sorted(keep):
        if holds(f, (), (base | (keep - {a}),)):
            keep.discard(a)
    return frozenset(keep)


def _root(walkers, relaxed, shape, rules, limits) -> Node | None:
    """Each robot's path in turn (prioritized planning), the robots with the
    least slack first (:meth:`Walker.idle`): one that keeps the rules with the
    robots before it, where there is one, else one with the fewest conflicts
    with them; the relaxed paths of the robots after it are avoided where
    that costs nothing."""
    tracks = list(relaxed)
    costs = [0.0] * len(walkers)
    done: list[int] = []
    slack = []
    for k, w in enumerate(walkers):
        limits.check()
        slack.append((w.idle(relaxed[k][shape.prefix]), k))
    for _, k in sorted(slack):
        limits.check()
        crowd = crowd_of(tracks, shape, k, rules)
        entry = relaxed[k][shape.prefix]
        got = walkers[k].best_path(_reserved(tracks, done, k, shape, rules), crowd,
                                   entry) or walkers[k].best_path(frozenset(), crowd,
                                                                  entry)
        if got is None:
            return None
        tracks[k], costs[k] = got
        done.append(k)
    return Node(sum(costs), len(conflicts(tracks, shape, rules)),
                tuple(frozenset() for _ in walkers), tuple(tracks), tuple(costs))


def _reserved(tracks: Sequence[Sequence[Region]], done: Sequence[int], k: int,
              shape: Shape, rules) -> frozenset:
    """What the paths of robots ``done`` forbid robot ``k`` under the rules:
    their regions at each time, and the opposite of their moves at each
    step."""
    out: set = set()
    for j in done:
        rule = rules.get((min(j, k), max(j, k)))
        if rule is None:
            continue
        track = tracks[j]
        for t in range(shape.length):
            a, b = track[t], track[shape.after(t)]
            if rule.shares(a):
                out.add((t, a))
            if rule.swaps(a, b):
                out.add((t, b, a))
    return frozenset(out)


def _child(node: Node, k: int, ban, walkers, shape, rules) -> Node | None:
    """``node`` with ``ban`` added to robot ``k``'s constraints and its path
    taken again; ``None`` when it has no path left."""
    banned = node.banned[k] | {ban}
    got = walkers[k].best_path(banned, crowd_of(node.tracks, shape, k, rules),
                               node.tracks[k][shape.prefix])
    if got is None:
        return None
    tracks = node.tracks[:k] + (got[0],) + node.tracks[k + 1:]
    costs = node.costs[:k] + (got[1],) + node.costs[k + 1:]
    return Node(sum(costs), len(conflicts(tracks, shape, rules)),
                node.banned[:k] + (banned,) + node.banned[k + 1:], tracks, costs)


def _plan(problem: Problem, tracks, shape: Shape) -> Plan:
    """The plan of the lasso the tracks make, in canonical form."""
    run = [tuple(track[t] for track in tracks) for t in range(shape.length)]
    return canonical_plan(problem, run[:shape.prefix], run[shape.prefix:])


def _done(stats: dict, started: float, how: str) -> dict:
    return {**stats, "cbs_result": how, "seconds_cbs": time.perf_counter() - started}
