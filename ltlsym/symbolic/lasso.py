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


def dijkstra(bdd, seeds, step, limits, target=None) -> Search:
    """Bucketed symbolic Dijkstra: ``seeds`` are ``(cost, S)``; ``step(F)`` gives
    ``[(increment, post_c(F))]``. Stops at the first layer meeting ``target``."""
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
            for inc, img in step(frontier):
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


def cycle_seeds(enc: Encoding, prefix: Search, fair):
    """``(d(v), {(v, v, 0) : v in D_d & fair})`` for every prefix layer."""
    eq = enc.equal(CUR, FRZ) & ~enc.bdd.var(ACC)
    return [(layer.cost, layer.states & fair & eq) for layer in prefix.layers]


def cycle_step(trans, alpha, fair, accepting):
    """One move of the extended product at cost ``alpha * w``, kept inside ``fair``."""
    bdd = trans.enc.bdd

    def step(frontier):
        out = []
        for inc, img in trans.post_by_cost(frontier, alpha):
            img = img & fair
            if img != bdd.false:
                out.append((inc, acc_update(bdd, img, accepting)))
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
