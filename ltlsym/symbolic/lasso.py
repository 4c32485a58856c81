"""Exact minimal-cost lasso by bucketed symbolic Dijkstra, and its witness.

``prefix`` layers: a symbolic Dijkstra from the initial states; layer ``D_d``
holds the product states first reached at cost ``d``. The cycle: the
liveness-to-safety construction (Biere, Artho & Schuppan 2002) extends the state
with a frozen copy ``v`` of the cycle's start and a bit ``acc`` (an accepting
state was visited since ``v``); seeds ``(v, v, 0)`` enter at cost ``d(v)``, moves
cost ``alpha * w``, and the first layer holding a target ``(v, v, 1)`` gives the
optimum ``J = min_v d(v) + alpha * C(v)``. The witness walks back through the
stored layers one concrete state at a time, so its costs are the layers' costs.
"""

from __future__ import annotations

import bisect
import heapq
import math
from dataclasses import dataclass, field

from .encoding import ACC, CUR, FRZ, Encoding
from .relations import cost_key


@dataclass
class Layer:
    """States first reached at ``cost`` (one zero-cost round of a bucket)."""

    cost: float
    states: object


@dataclass
class Search:
    """The layers of one Dijkstra run, in order, and the states visited."""

    layers: list[Layer] = field(default_factory=list)
    visited: object = None
    hit: int | None = None          # index of the first layer meeting the target
    iterations: int = 0


def dijkstra(bdd, seeds, step, limits, target=None, bound=None) -> Search:
    """Bucketed symbolic Dijkstra: ``seeds`` are ``(cost, S)``; ``step(F, cost)`` gives
    ``[(increment, post_c(F))]``. Stops at the first layer meeting ``target``,
    or before the first bucket whose cost is not below ``bound``."""
    false = bdd.false
    buckets: dict[float, list] = {}
    heap: list[float] = []

    def push(cost, s):
        k = cost_key(cost)
        entry = buckets.get(k)
        if entry is None:
            buckets[k] = [cost, s]
            heapq.heappush(heap, k)
        else:
            entry[1] = entry[1] | s

    for cost, s in seeds:
        if s != false:
            push(cost, s)
    out = Search(visited=false)
    while heap:
        k = heapq.heappop(heap)
        cost, frontier = buckets.pop(k)
        if bound is not None and cost >= bound - 1e-9:
            break
        frontier = frontier & ~out.visited
        while frontier != false:
            limits.check()
            out.iterations += 1
            out.visited = out.visited | frontier
            out.layers.append(Layer(cost, frontier))
            if target is not None and (frontier & target) != false:
                out.hit = len(out.layers) - 1
                return out
            same = false
            for inc, img in step(frontier, cost):
                if cost_key(cost + inc) == k:
                    same = same | img
                else:
                    push(cost + inc, img)
            frontier = same & ~out.visited
    return out


# -- the cycle search in the extended (frozen-copy) product ---------------------

def accepting_states(enc: Encoding, copy: int = CUR):
    return enc.values(enc.q, sorted(enc.nba.accepting), copy)


def acc_update(bdd, s, accepting):
    """``acc' = acc | accepting(q')`` on states just moved (``acc`` still old)."""
    acc = bdd.var(ACC)
    s1 = bdd.let({ACC: True}, s)
    s0 = bdd.let({ACC: False}, s)
    return (acc & (s1 | (s0 & accepting))) | (~acc & s0 & ~accepting)


def prefix_by_cost(prefix: Search) -> list[tuple[float, object]]:
    """``[(d, D_d)]``: the prefix layers merged per cost, increasing."""
    out: list[list] = []
    for layer in prefix.layers:
        if out and cost_key(out[-1][0]) == cost_key(layer.cost):
            out[-1][1] = out[-1][1] | layer.states
        else:
            out.append([layer.cost, layer.states])
    return [(d, u) for d, u in out]


class Distance:
    """A distance function ``h`` on product states, from a Dijkstra's layers."""

    def __init__(self, bdd, search: Search):
        self.bdd = bdd
        self.costs = [layer.cost for layer in search.layers]
        self.layers = [layer.states for layer in search.layers]
        self.upto = []
        acc = bdd.false
        for u in self.layers:
            acc = acc | u
            self.upto.append(acc)

    def below(self, c: float):
        """``{s : h(s) < c}``."""
        k = bisect.bisect_left(self.costs, c - 1e-9)
        return self.upto[k - 1] if k > 0 else self.bdd.false


def cycle_bounds(bdd, trans, fair, accepting, limits) -> tuple[Distance, Distance]:
    """``h_to(v) = dist+(v, A)``, the cheapest path of at least one step from
    ``v`` into ``A`` (the fair accepting states), and ``h_from(v) = dist(A, v)``
    inside ``fair``: every cycle through ``v`` visiting ``A`` costs at least
    ``h_to(v) + h_from(v)``. For ``v`` outside ``A`` the cycle goes ``v -> a ->
    v`` (``a`` in ``A``); for ``v`` in ``A`` it has a step and comes back to
    ``A`` at ``v`` at the latest, so ``h_to(v) > 0`` there (with ``dist`` it
    would be 0, which leaves accepting starts unbounded). Single-copy
    searches, no pairs."""
    goal = accepting & fair

    def back(frontier, _cost):
        return [(c, u & fair) for c, u in trans.pre_by_cost(frontier)]

    def fwd(frontier, _cost):
        return [(c, u & fair) for c, u in trans.post_by_cost(frontier)]

    h_to = Distance(bdd, dijkstra(bdd, back(goal, 0), back, limits))
    h_from = Distance(bdd, dijkstra(bdd, [(0, goal)], fwd, limits))
    return h_to, h_from


def lower_bound_below(bdd, h_to: Distance, h_from: Distance, r: float):
    """``{v : h_to(v) + h_from(v) < r}``."""
    out = bdd.false
    for c, u in zip(h_to.costs, h_to.layers, strict=True):
        if c >= r - 1e-9:
            break
        out = out | (u & h_from.below(r - c))
    return out


class LowerBound:
    """``L_s = {v : h_to(v) + h_from(v) = s}``, built on demand and cached."""

    def __init__(self, bdd, h_to: Distance, h_from: Distance):
        self.bdd, self.h_to, self.h_from = bdd, h_to, h_from
        self._pairs: dict[float, list] = {}
        sums: dict[float, float] = {}
        for i, a in enumerate(h_to.costs):
            for j, b in enumerate(h_from.costs):
                k = cost_key(a + b)
                sums[k] = a + b
                self._pairs.setdefault(k, []).append((i, j))
        self.sums = sorted(sums.values())
        self._cache: dict[float, object] = {}

    def level(self, s: float):
        k = cost_key(s)
        u = self._cache.get(k)
        if u is None:
            u = self.bdd.false
            for i, j in self._pairs.get(k, ()):
                u = u | (self.h_to.layers[i] & self.h_from.layers[j])
            self._cache[k] = u
        return u


def seed_groups(bdd, layers_by_cost, lb: LowerBound | None, alpha, floor=0.0):
    """Candidate seed groups ``(bound, d, states)`` in increasing lower bound
    ``d + max(alpha * s, floor)``, the states (single copy) computed lazily."""
    if lb is None:
        for d, u in layers_by_cost:
            yield d + floor, d, u
        return
    keys = sorted((d + max(alpha * s, floor), d, i, s)
                  for i, (d, _) in enumerate(layers_by_cost) for s in lb.sums)
    for bound, d, i, s in keys:
        yield bound, d, layers_by_cost[i][1] & lb.level(s)


def best_cycle(enc: Encoding, trans, prefix: Search, fair, accepting, alpha, limits,
               split=True, bounds=True, accepting_first="upper"):
    """The optimal lasso's cycle search (best-first over seed groups).

    Seeds ``(v, v, 0)`` are grouped by prefix cost ``d`` and lower bound
    ``d + alpha * (h_to(v) + h_from(v))``; groups are searched in increasing
    bound, each by its own frozen-copy Dijkstra cut at the best ``J`` so far
    (and pruning states ``(x, v, 0)`` with ``K + alpha * h_to(x) >= J``), until
    the next group's bound reaches ``J``. Small seed sets keep the pair BDDs
    small. ``accepting_first``: ``"upper"`` first searches the cycles starting
    at accepting states (an upper bound on ``J``), ``"both"`` also the cheapest
    accepting cycle (a lower bound on every cycle), ``None`` neither. Returns
    the winning search (``hit`` set) or ``None``, and the number of layers
    expanded in all.
    """
    bdd = enc.bdd
    target = cycle_target(enc)
    eq = enc.equal(CUR, FRZ) & ~bdd.var(ACC)
    # states on a cycle through a fair v are fair; restrict only when it cuts
    restrict = None if fair == prefix.visited else fair
    by_cost = [(d, u & fair) for d, u in prefix_by_cost(prefix)]
    if not split:
        step = cycle_step(trans, alpha, restrict, accepting)
        search = dijkstra(bdd, [(d, u & eq) for d, u in by_cost], step, limits, target)
        return (search if search.hit is not None else None), len(search.layers)
    h_to = lb = None
    best, best_j, layers, floor = None, None, 0, 0.0
    if bounds and alpha > 0 and accepting_first:
        # cycles starting at an accepting state: an upper bound on J, and the
        # cheapest accepting cycle, a lower bound on every cycle's cost
        goal = accepting & fair
        step = cycle_step(trans, alpha, restrict, accepting)
        search = dijkstra(bdd, [(d, u & goal & eq) for d, u in by_cost], step,
                          limits, target)
        layers += len(search.layers)
        if search.hit is not None:
            best, best_j = search, search.layers[search.hit].cost
        if accepting_first == "both":
            cheapest = dijkstra(bdd, [(0, goal & eq)], step, limits, target)
            layers += len(cheapest.layers)
            if cheapest.hit is not None:
                floor = cheapest.layers[cheapest.hit].cost
        by_cost = [(d, u & ~goal) for d, u in by_cost]
    if bounds and alpha > 0:
        h_to, h_from = cycle_bounds(bdd, trans, fair, accepting, limits)
        lb = LowerBound(bdd, h_to, h_from)
        # a cycle through an accepting state lies in the part of ``fair``
        # reachable from the accepting states: seeds and moves stay there
        on_cycles = h_from.upto[-1] if h_from.upto else bdd.false
        by_cost = [(d, u & on_cycles) for d, u in by_cost]
        restrict = None if on_cycles == prefix.visited else on_cycles
    groups = seed_groups(bdd, by_cost, lb, alpha, floor)
    found = [best_j]                       # the best J so far, read by batches()
    for batch in batches(groups, limits, found, bdd.false):
        step = cycle_step(trans, alpha, restrict, accepting, h_to, found[0])
        seeds = [(d, u & eq) for d, u in batch]
        search = dijkstra(bdd, seeds, step, limits, target, bound=found[0])
        layers += len(search.layers)
        if search.hit is not None:
            best, found[0] = search, search.layers[search.hit].cost
    return best, layers


def batches(groups, limits, best: list, false, first: int = 2, most: int = 64):
    """Seed groups, in increasing bound, merged into searches of 1, 1, 2, 4, ...
    groups (at most ``most``): the first searches are narrow (small BDDs), and
    the number of searches stays logarithmic when there are many distinct costs
    (each batch is ``[(d, states)]``, one entry per prefix cost). Stops when the
    next group's bound reaches ``best[0]`` (the best J so far, or ``None``)."""
    size, count = 1, 0
    batch: dict[float, list] = {}
    for bound, d, states in groups:
        limits.check()
        j = best[0]
        if j is not None and bound >= j - 1e-9:
            break
        if states == false:
            continue
        entry = batch.setdefault(cost_key(d), [d, false])
        entry[1] = entry[1] | states
        count += 1
        if count >= size:
            yield list(batch.values())
            batch, count = {}, 0
            first -= 1
            if first <= 0:
                size = min(2 * size, most)
    if batch:
        yield list(batch.values())


def cycle_step(trans, alpha, fair, accepting, h_to: Distance | None = None,
               best_j: float | None = None):
    """One move of the extended product at cost ``alpha * w``, kept inside
    ``fair``; with ``h_to`` and ``best_j``, states ``(x, v, 0)`` reached at ``K``
    with ``K + alpha * h_to(x) >= best_j`` are cut (they cannot beat ``J``)."""
    bdd = trans.enc.bdd
    acc = bdd.var(ACC)

    def step(frontier, cost):
        out = []
        for inc, img in trans.post_by_cost(frontier, alpha):
            if fair is not None:
                img = img & fair
            if img == bdd.false:
                continue
            img = acc_update(bdd, img, accepting)
            if h_to is not None and best_j is not None and alpha > 0:
                room = (best_j - cost - inc) / alpha
                img = (img & acc) | (img & ~acc & h_to.below(room))
            if img != bdd.false:
                out.append((inc, img))
        return out

    return step


def cycle_target(enc: Encoding):
    """``(v, v, 1)``: back at the frozen start after an accepting visit."""
    return enc.equal(CUR, FRZ) & enc.bdd.var(ACC)


# -- witness ------------------------------------------------------------------

@dataclass(frozen=True)
class Point:
    """A concrete state: product part, and (extended) frozen part and ``acc``."""

    joint: tuple
    q: int
    frozen: tuple | None = None
    acc: bool = False


def pick_point(enc: Encoding, u, extended: bool) -> Point:
    care = set(enc.bits(CUR))
    if extended:
        care |= set(enc.bits(FRZ)) | {ACC}
    a = enc.bdd.pick(u, care_vars=care)
    joint, q = enc.decode(a, CUR)
    if not extended:
        return Point(joint, q)
    return Point(joint, q, enc.decode(a, FRZ), bool(a.get(ACC, False)))


def point_bdd(enc: Encoding, p: Point):
    u = enc.state(p.joint, p.q, CUR)
    if p.frozen is not None:
        u &= enc.state(*p.frozen, FRZ)
        u &= enc.bdd.var(ACC) if p.acc else ~enc.bdd.var(ACC)
    return u


def _robot_pre(enc: Encoding, robot: str, region) -> list[tuple[float, object]]:
    """Predecessor regions of ``region`` for ``robot``, by move cost."""
    wts = enc.problem.wts[robot]
    by: dict[float, list] = {}
    for src, c in wts.pre(region):
        by.setdefault(cost_key(c), [c, []])[1].append(wts.index[src])
    var = enc.robot_vars[robot]
    return [(c, enc.values(var, ks, CUR)) for c, ks in by.values()]


def pre_point(enc: Encoding, t: Point, letter):
    """Constraint on predecessors of ``t``: NBA, frozen part, ``acc``; plus the
    per-robot predecessor classes."""
    bdd = enc.bdd
    srcs = sorted({e.src for e in enc.nba.edges
                   if e.dst == t.q and e.guard.holds(letter)})
    u = enc.values(enc.q, srcs, CUR)
    if t.frozen is not None:
        u &= enc.state(*t.frozen, FRZ)
        if not t.acc:
            u &= ~bdd.var(ACC)
        elif t.q not in enc.nba.accepting:
            u &= bdd.var(ACC)
    robots = []
    for r, region in zip(enc.problem.robots, t.joint, strict=True):
        classes = _robot_pre(enc, r, region)
        any_ = bdd.false
        for _, v in classes:
            any_ |= v
        u &= any_
        robots.append(classes)
    return u, robots


def split_by_cost(bdd, x, robots) -> list[tuple[float, object]]:
    """``x`` split by the joint step cost into the target (micro-steps)."""
    parts: dict[float, list] = {0.0: [0, x]}
    for classes in robots:
        if len(classes) <= 1:
            parts = {k: [acc + (classes[0][0] if classes else 0), y]
                     for k, (acc, y) in parts.items()}
            continue
        new: dict[float, list] = {}
        for acc, y in parts.values():
            for c, v in classes:
                z = y & v
                if z == bdd.false:
                    continue
                entry = new.setdefault(cost_key(acc + c), [acc + c, bdd.false])
                entry[1] = entry[1] | z
        parts = new
    return [(c, y) for c, y in parts.values()]


def walk_back(enc: Encoding, search: Search, index: int, t: Point, scale, is_source,
              limits) -> list[Point]:
    """A path of concrete states ``[source, ..., t]`` through the layers.

    ``t`` lies in layer ``index``; each predecessor is taken from an earlier layer
    whose cost plus ``scale`` times the step cost is ``t``'s layer cost.
    """
    bdd = enc.bdd
    extended = t.frozen is not None
    path = [t]
    while not is_source(t):
        limits.check()
        target_cost = search.layers[index].cost
        letter = enc.problem.letter(t.joint, enc.nba.aps)
        pre_all, robots = pre_point(enc, t, letter)
        found = None
        for j in range(index - 1, -1, -1):
            layer = search.layers[j]
            if layer.cost > target_cost + 1e-9:
                continue
            x = layer.states & pre_all
            if x == bdd.false:
                continue
            for w, y in split_by_cost(bdd, x, robots):
                if math.isclose(layer.cost + scale * w, target_cost,
                                rel_tol=1e-9, abs_tol=1e-9):
                    found = (j, pick_point(enc, y, extended))
                    break
            if found:
                break
        if found is None:
            raise AssertionError("symbolic witness: no predecessor in the layers")
        index, t = found
        path.append(t)
    path.reverse()
    return path
