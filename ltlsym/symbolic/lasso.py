"""Bucketed symbolic Dijkstra, and walking its layers back to a concrete path.

``prefix`` layers: a symbolic Dijkstra from the initial states; layer ``D_d``
holds the product states first reached at cost ``d``. The cycle search
(:mod:`ltlsym.symbolic.cycle`) runs the same Dijkstra over its own states. A
witness walks back through the stored layers one concrete state at a time, so
its costs are the layers' costs.
"""

from __future__ import annotations

import heapq
import logging
import math
from dataclasses import dataclass, field

from ..model.costs import TOL
from ..progress import Progress
from .encoding import CUR, Encoding
from .relations import cost_key

log = logging.getLogger(__name__)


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


def dijkstra(bdd, seeds, step, limits, target=None, bound=None,
             dominated=None) -> Search:
    """Bucketed symbolic Dijkstra: ``seeds`` are ``(cost, S)``; ``step(F, cost)`` gives
    ``[(increment, post_c(F))]``. Stops at the first layer meeting ``target``
    (a set, or a function giving the states of a layer that are targets), or
    before the first bucket whose cost is not below ``bound``. ``dominated(F)``:
    the states no better than some state of ``F`` (``F`` included); a state
    that a cheaper one dominates is not expanded (antichains)."""
    hits = target if callable(target) else (
        None if target is None else (lambda f: f & target))
    out = Search(visited=bdd.false)
    for layer in layers(bdd, seeds, step, limits, dominated):
        if bound is not None and layer.cost >= bound - TOL:
            break
        out.iterations += 1
        out.visited = out.visited | layer.states
        out.layers.append(layer)
        if hits is not None and hits(layer.states) != bdd.false:
            out.hit = len(out.layers) - 1
            break
    return out


def layers(bdd, seeds, step, limits, dominated=None):
    """The layers of the bucketed Dijkstra of :func:`dijkstra`, lazily, in
    order of cost: the next layer is computed only when asked for, so a
    caller may stop (or interleave two searches) at any layer."""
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
    covered = false  # the visited states and those they dominate
    progress = Progress(log, "search", None, limits, unit="layers")
    done = 0
    while heap:
        k = heapq.heappop(heap)
        cost, frontier = buckets.pop(k)
        frontier = _fresh(frontier, covered)
        while frontier != false:
            progress(done, f"cost {cost:.6g}, {len(heap)} costs pending")
            done += 1
            covered = covered | (frontier if dominated is None else dominated(frontier))
            yield Layer(cost, frontier)
            same = false
            for inc, img in step(frontier, cost):
                if cost_key(cost + inc) == k:
                    same = same | img
                else:
                    push(cost + inc, img)
            frontier = same & ~covered


def _fresh(frontier, covered):
    """The states of ``frontier`` to expand: those not ``covered`` (visited at
    no higher cost, or dominated), or all of ``frontier`` when that BDD is
    smaller. Expanding a state again at a higher cost finds nothing new, but
    the set of states first reached at a cost is often far larger as a BDD
    than the set reached at that cost (robots moving in step: a product of
    per-robot sets, which subtracting the earlier layers breaks)."""
    fresh = frontier & ~covered
    return frontier if fresh != frontier.bdd.false and len(frontier) < len(fresh) \
        else fresh


def prefix_by_cost(prefix: Search) -> list[tuple[float, object]]:
    """``[(d, D_d)]``: the prefix layers merged per cost, increasing."""
    out: list[list] = []
    for layer in prefix.layers:
        if out and cost_key(out[-1][0]) == cost_key(layer.cost):
            out[-1][1] = out[-1][1] | layer.states
        else:
            out.append([layer.cost, layer.states])
    return [(d, u) for d, u in out]



# -- walking back -----------------------------------------------------------------

def _robot_moves(enc: Encoding, robot: str, region, back: bool
                 ) -> list[tuple[float, object]]:
    """Predecessor (``back``) or successor regions of ``region`` for
    ``robot``, by move cost (current bits)."""
    wts = enc.problem.wts[robot]
    by: dict[float, list] = {}
    for other, c in (wts.pre(region) if back else wts.post(region)):
        by.setdefault(cost_key(c), [c, []])[1].append(wts.index[other])
    var = enc.robot_vars[robot]
    return [(c, enc.values(var, ks, CUR)) for c, ks in by.values()]


def robots_pre(enc: Encoding, joint, back: bool = True) -> tuple[object, list]:
    """The joint states with a step into ``joint`` (or, not ``back``, one step
    out of it): their BDD (current bits) and per robot its classes by cost,
    for :func:`split_by_cost`."""
    bdd = enc.bdd
    u, robots = bdd.true, []
    for r, region in zip(enc.problem.robots, joint, strict=True):
        classes = _robot_moves(enc, r, region, back)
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


def walk_back(bdd, search: Search, index: int, point, predecessors, is_source,
              limits, tol: float = TOL) -> list:
    """A path of concrete points ``[source, ..., point]`` through the layers.

    ``point`` lies in layer ``index``; ``predecessors(point)`` gives
    ``[(step cost, BDD of the states one step before, pick)]`` with ``pick(u)``
    choosing one concrete point of ``u``. Each predecessor is taken from an
    earlier layer whose cost plus the step's is ``point``'s layer cost."""
    path = [point]
    while not is_source(point):
        limits.check()
        target_cost = search.layers[index].cost
        found = None
        steps = predecessors(point)
        for j in range(index - 1, -1, -1):
            layer = search.layers[j]
            if layer.cost > target_cost + tol:
                continue
            for w, u, pick in steps:
                if not math.isclose(layer.cost + w, target_cost, rel_tol=TOL,
                                    abs_tol=tol):
                    continue
                x = layer.states & u
                if x != bdd.false:
                    found = (j, pick(x))
                    break
            if found:
                break
        if found is None:
            raise AssertionError("symbolic witness: no predecessor in the layers")
        index, point = found
        path.append(point)
    path.reverse()
    return path
