"""Best-first search over macro-moves: a prefix to a configuration, then a
cycle back to it.

A node is a configuration of the team (one region per robot) with what the
automaton may be in there: a set of states for the prefix (every run the
letters allow), one state with "an accepting state was seen" and the marks
collected for the cycle. A node's successors are the macro-moves
(:mod:`ltlsym.events.moves`) to the cheapest configuration that meets a cube
of a guard leaving one of its states, a cube of a mark's formula, or both
(and, on a cycle, the move back to where it started). Each is walked joint
state by joint state: the automaton reads every letter, the invariant and the
collision rules hold on every state and step, and the marks are those the
letters meet. The lasso found is a plan of the team, cheapest among those
this abstraction reaches; the search is a heuristic for the optimum, whose
distance to it the lower bound (:mod:`ltlsym.events.bound`) states.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from ..automata.nba import Cube, Guard
from ..errors import ResourceLimit
from ..limits import NO_LIMITS, Limits
from ..ltl import syntax as S
from ..ltl.syntax import Formula, atoms
from ..model.collisions import collision
from ..model.wts import Problem
from ..objective import Objective
from .moves import Literals, Team

log = logging.getLogger(__name__)

Config = tuple[int, ...]
LETTERS_KEPT = 1 << 16  # configurations whose letter is kept


@dataclass(frozen=True)
class Budget:
    """How far the search looks: successors kept per node, nodes expanded
    per cycle search and in the prefix search, cubes read per guard."""

    branching: int = 12
    cycle_nodes: int = 400
    prefix_nodes: int = 400
    cycle_starts: int = 40
    cubes: int = 4096
    search_seconds: float = 15.0
    """Once a lasso is in hand, a round of the search stops this many CPU
    seconds after it started (or twice what the first lasso took, if more)."""


@dataclass
class Walk:
    """A macro-move walked: its cost, its joint states, what the automaton
    may be in after it, and the marks its letters met."""

    cost: float
    steps: list[Config]
    states: frozenset
    marks: int = 0


@dataclass
class Lasso:
    prefix: list[Config]
    cycle: list[Config]
    prefix_cost: float
    cycle_cost: float

    def cost(self, alpha: float) -> float:
        return self.prefix_cost + alpha * self.cycle_cost


@dataclass
class Search:
    """The search over ``problem`` for ``objective`` (see the module doc)."""

    problem: Problem
    objective: Objective
    alpha: float
    limits: Limits = field(default_factory=lambda: NO_LIMITS)
    budget: Budget = field(default_factory=Budget)
    learned: dict[int, frozenset[int]] = field(default_factory=dict)

    def __post_init__(self):
        obj = self.objective
        self.nba = obj.nba
        props = set(self.nba.aps) | set(atoms(obj.invariant))
        for m in obj.marks:
            props |= set(atoms(m))
        self.props = tuple(sorted(props))
        self.team = Team(self.problem, self.props, _literals(obj.invariant))
        self.invariant = Guard(obj.invariant)
        self.marks = [Guard(m) for m in obj.marks]
        self.mark_cubes = [_cubes(g, self.budget.cubes) for g in self.marks]
        self.live = _live(self.nba)
        self._by_robot: dict[Cube, dict | None] = {}
        self._memo: dict = {}
        self._posts: dict = {}
        self._letters: dict[Config, frozenset[str]] = {}
        self.started = time.process_time()
        self.found = False  # a lasso is in hand: the time budget applies
        self.first: float | None = None  # CPU seconds the first lasso took
        self.stats = {"macro_moves": 0, "prefix_nodes": 0, "cycle_nodes": 0,
                      "cycle_searches": 0}

    def out_of_time(self) -> bool:
        """Is a lasso in hand and this round's time spent (CPU seconds, at
        least twice what the first lasso took)?"""
        spent = time.process_time() - self.started
        budget = max(self.budget.search_seconds, 2 * (self.first or 0.0))
        return self.found and spent > budget

    # --- letters and walks ------------------------------------------------

    def letter(self, x: Config) -> frozenset[str]:
        """The propositions true at configuration ``x``, kept per
        configuration (a node's every macro-move starts from its letter; at
        most ``LETTERS_KEPT`` of them)."""
        hit = self._letters.get(x)
        if hit is None:
            out: set[str] = set()
            for k, q in enumerate(x):
                out |= self.team.atoms(k, q)
            if len(self._letters) >= LETTERS_KEPT:
                self._letters.clear()
            hit = self._letters[x] = frozenset(out)
        return hit

    def walk(self, x: Config, y: Config, states: frozenset, cycle: bool
             ) -> Walk | None:
        """The macro-move ``x -> y`` read from automaton ``states`` (sets
        of states; on a cycle, of ``(state, accepting seen)`` pairs)."""
        steps = self.team.stay(x) if x == y else self.team.steps(x, y)
        if not steps:
            return None
        self.stats["macro_moves"] += 1
        problem, team = self.problem, self.team
        letter = set(self.letter(x))
        prev, cost, marks = x, 0.0, 0
        for s in steps:
            for k in s.moved:
                letter -= team.atoms(k, prev[k])
                letter |= team.atoms(k, s.config[k])
            if problem.collisions and collision(problem, team.joint(prev),
                                                team.joint(s.config)):
                return None
            word = frozenset(letter)
            if not self._holds(self.invariant, word):
                return None
            states = self.read(states, word, cycle)
            if not states:
                return None
            if cycle:
                marks |= self._marks(word)
            cost += s.cost
            prev = s.config
        return Walk(cost, [s.config for s in steps], states, marks)

    def _holds(self, g: Guard, word: frozenset) -> bool:
        key = (id(g), word)
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = g.holds(word)
        return hit

    def _marks(self, word: frozenset) -> int:
        return sum(1 << k for k, g in enumerate(self.marks) if self._holds(g, word))

    def read(self, states: frozenset, letter: frozenset, cycle: bool) -> frozenset:
        if not cycle:
            return frozenset(d for q in states for d in self._post(q, letter))
        acc = self.nba.accepting
        return frozenset((d, seen or d in acc) for q, seen in states
                         for d in self._post(q, letter))

    def _post(self, q: int, word: frozenset) -> tuple[int, ...]:
        key = (q, word)
        hit = self._posts.get(key)
        if hit is None:
            hit = self._posts[key] = tuple(self.nba.post(q, word))
        return hit

    # --- successors -------------------------------------------------------

    def cubes_by_robot(self, cube: Cube) -> dict | None:
        if cube not in self._by_robot:
            self._by_robot[cube] = self.team.by_robot(cube.pos, cube.neg)
        return self._by_robot[cube]

    def wants(self, qs: Iterable[int], unmet: Iterable[int]
              ) -> list[dict[int, Literals]]:
        """The literal sets a move may aim at from states ``qs``: each cube of
        a guard to another state, of an unmet mark, and of both."""
        guards: list[dict] = []
        for q in qs:
            for e in self.nba.out_edges(q):
                if e.dst != q:
                    guards += [n for n in map(self.cubes_by_robot,
                                              _cubes(e.guard, self.budget.cubes))
                               if n is not None]
        marks = [n for k in unmet for n in map(self.cubes_by_robot,
                                               self.mark_cubes[k]) if n is not None]
        both = [m for g in guards for n in marks if (m := _meet(g, n)) is not None]
        return guards + marks + both

    def successors(self, x: Config, wants: list[dict[int, Literals]],
                   extra: Iterable[Config] = ()) -> list[Config]:
        """The cheapest distinct configurations (at most ``branching``) that
        meet one of ``wants``, and ``extra``."""
        best: dict[Config, float] = {}
        for need in wants:
            hit = self.team.target(x, need)
            if hit is not None and hit[1] != x and best.get(hit[1], 1e300) > hit[0]:
                best[hit[1]] = hit[0]
        out = sorted(best, key=best.__getitem__)[: self.budget.branching]
        more = [y for y in list(extra) + self.team.restless(x) if y not in best]
        return out + list(dict.fromkeys(more)) + [x]  # x: a stay

    def to_marks(self, x: Config) -> float:
        """What a cycle from ``x`` costs at least, roughly: every robot out
        to the farthest of its regions the marks need (each mark's cheapest
        cube) and back. Orders the prefix search (an A* without a proof: the
        plan's bound comes from :mod:`ltlsym.events.bound`)."""
        far: dict[int, float] = {}
        for cubes in self.mark_cubes:
            best: tuple[float, dict] | None = None
            for cube in cubes:
                need = self.cubes_by_robot(cube)
                if need is None:
                    continue
                costs = {}
                for k, lits in need.items():
                    hit = self.team.robots[k].nearest(x[k], lits)
                    if hit is None:
                        break
                    costs[k] = hit[0]
                else:
                    total = sum(costs.values())
                    if best is None or total < best[0]:
                        best = (total, costs)
            if best is None:
                return 1e300
            for k, c in best[1].items():
                far[k] = max(far.get(k, 0.0), c)
        for k, regions in self.learned.items():
            d = self.team.robots[k].tree(x[k])[0]
            far[k] = max(far.get(k, 0.0), max(float(d[q]) for q in regions))
        return 2 * sum(far.values())

    def steered(self, x: Config) -> list[Config]:
        """Moves toward the last cycle (:meth:`learn`): every robot that it
        kept at one region goes there, those not yet there at once, and each
        of them alone."""
        todo = {k: next(iter(q)) for k, q in self.learned.items()
                if len(q) == 1 and x[k] not in q}
        if not todo:
            return []
        out = [tuple(todo.get(k, a) for k, a in enumerate(x))]
        if len(todo) > 1:
            out += [x[:k] + (q,) + x[k + 1:] for k, q in todo.items()]
        return out

    def learn(self, lasso: Lasso) -> None:
        """Steer the next prefix search to where ``lasso``'s cycle takes
        each robot: its regions there where a proposition of it holds."""
        for k, rb in enumerate(self.team.robots):
            seen = {x[k] for x in lasso.cycle if rb.labelled[x[k]]}
            if seen:
                self.learned[k] = frozenset(seen)

    # --- the cycle ----------------------------------------------------------

    def accepted(self, marks: int) -> bool:
        return any(marks & need == need and not marks & avoid
                   for need, avoid in self.objective.acceptance)

    def cycle(self, q: int, x: Config, most: float) -> tuple[float, list] | None:
        """The cheapest cycle found from ``(x, q)`` back to it through an
        accepting state, meeting the acceptance condition, costing less than
        ``most``: ``(cost, joint states after x, x last)``."""
        self.stats["cycle_searches"] += 1
        every = (1 << len(self.marks)) - 1
        tick = itertools.count()
        start = (q, x, False, 0)
        heap = [(0.0, next(tick), start)]
        back: dict = {start: None}
        done: set[tuple] = set()
        while heap and len(done) < self.budget.cycle_nodes and not self.out_of_time():
            cost, _, node = heapq.heappop(heap)
            if cost >= most:
                return None
            if node in done:
                continue
            done.add(node)
            self.stats["cycle_nodes"] += 1
            self.limits.check()
            p, y, seen, marks = node
            unmet = [k for k in range(len(self.marks)) if not marks >> k & 1]
            wants = self.wants([p], unmet)
            for z in self.successors(y, wants, extra=[x]):
                w = self.walk(y, z, frozenset({(p, seen)}), cycle=True)
                if w is None:
                    continue
                for d, s2 in w.states:
                    m2 = (marks | w.marks) & every
                    nxt = (d, z, s2, m2)
                    total = cost + w.cost
                    if z == x and d == q and s2 and self.accepted(m2):
                        path = _steps(back, node) + w.steps
                        return total, path
                    if _better(back, nxt, total):
                        back[nxt] = (node, w.steps, total)
                        heapq.heappush(heap, (total, next(tick), nxt))
        return None

    # --- the prefix -----------------------------------------------------------

    def lasso(self, bound: float | None = None) -> Lasso | None:
        """A round of the search: the cheapest lasso found (``None``: none in
        this abstraction within the budget); stops early once a lasso costs
        ``bound`` or less, and ``search_seconds`` after it starts once it has
        one."""
        self.started = time.process_time()
        return self._lasso(bound)

    def _lasso(self, bound: float | None = None) -> Lasso | None:
        """The round of :meth:`lasso`, its clock started."""
        x0 = self.team.start()
        word = self.letter(x0)
        if not self.invariant.holds(word):
            return None
        s0 = self.nba.post_set(self.nba.initial, word)
        tick = itertools.count()
        heap = [(self.alpha * self.to_marks(x0), next(tick), 0.0, (s0, x0))]
        back: dict = {(s0, x0): None}
        done: set[tuple] = set()
        best: Lasso | None = None
        starts = 0
        while heap and len(done) < self.budget.prefix_nodes and not self.out_of_time():
            _, _, cost, node = heapq.heappop(heap)
            if best is not None and cost >= best.cost(self.alpha):
                continue
            if node in done:
                continue
            done.add(node)
            self.stats["prefix_nodes"] += 1
            self.limits.check()
            states, x = node
            if starts < self.budget.cycle_starts:
                starts += 1
                best = self._close(node, cost, back, best)
                if best is not None and bound is not None and \
                        best.prefix_cost + self.alpha * best.cycle_cost <= bound:
                    break
            wants = self.wants(states, range(len(self.marks)))
            for z in self.successors(x, wants, extra=self.steered(x)):
                w = self.walk(x, z, states, cycle=False)
                if w is None:
                    continue
                nxt = (w.states, z)
                total = cost + w.cost
                if _better(back, nxt, total):
                    back[nxt] = (node, w.steps, total)
                    f = total + self.alpha * self.to_marks(z)
                    heapq.heappush(heap, (f, next(tick), total, nxt))
        return best

    def _close(self, node, cost: float, back: dict, best: Lasso | None
               ) -> Lasso | None:
        """``best``, or a cheaper lasso whose cycle starts at ``node``."""
        states, x = node
        for q in sorted(states):
            if q not in self.live:
                continue
            most = 1e300 if best is None or self.alpha == 0 else \
                (best.cost(self.alpha) - cost) / self.alpha
            found = self.cycle(q, x, most)
            if found is None:
                continue
            c, path = found
            prefix = [self.team.start()] + _steps(back, node)
            cycle = [x] + path[:-1]
            best = Lasso(prefix[:-1], cycle, cost, c)
            self.found = True
            if self.first is None:
                self.first = time.process_time() - self.started
        return best


def _better(back: dict, node, cost: float) -> bool:
    """Is ``cost`` a cheaper way to ``node`` than the one known (the start
    has none)?"""
    if node not in back:
        return True
    known = back[node]
    return known is not None and cost < known[2]


def _steps(back: dict, node) -> list[Config]:
    """The joint states after the search's start up to ``node``."""
    out: list[list[Config]] = []
    while back[node] is not None:
        node, steps, _ = back[node]
        out.append(steps)
    return [s for steps in reversed(out) for s in steps]


def _cubes(g: Guard, most: int) -> tuple[Cube, ...]:
    try:
        cubes = g.cubes
    except ResourceLimit:
        return ()
    return cubes[:most]


def _meet(a: dict, b: dict) -> dict | None:
    """Both robots' literal sets at once (``None`` if they contradict)."""
    out = dict(a)
    for k, (pos, neg) in b.items():
        if k in out:
            p2, n2 = out[k]
            pos, neg = pos | p2, neg | n2
            if pos & neg:
                return None
        out[k] = (pos, neg)
    return out


def _literals(f: Formula) -> Literals:
    """The literals among ``f``'s top-level conjuncts: (true, false)."""
    parts = f.args if f.op == S.AND else (f,)
    pos = frozenset(g.name for g in parts if g.op == S.AP)
    neg = frozenset(g.args[0].name for g in parts
                    if g.op == S.NOT and g.args[0].op == S.AP)
    return pos, neg


def _live(nba) -> frozenset[int]:
    """States of ``nba`` from which an accepting state on a cycle is reachable."""
    succ = {q: {e.dst for e in nba.out_edges(q) if not e.guard.is_false}
            for q in nba.states}

    def reach(q):
        seen, todo = set(), [q]
        while todo:
            for d in succ[todo.pop()]:
                if d not in seen:
                    seen.add(d)
                    todo.append(d)
        return seen

    cyclic = {a for a in nba.accepting if a in reach(a)}
    return frozenset(q for q in nba.states if q in cyclic or reach(q) & cyclic)
