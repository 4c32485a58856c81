"""Independent reference solvers for tiny problems (none uses ltlsym.explicit).

- :func:`lassos` enumerates the bounded lassos of the team directly, as
  joint-state paths built from each robot's ``wts.post``.
- :func:`best_lasso` is the cheapest bounded lasso on which ``phi`` holds
  (``ltl.semantics.holds``), optionally also one that is a lasso of the product
  with ``nba`` in one turn (the one-turn restriction docs/semantics.md rules out).
- :func:`cheapest_lasso` is the cheapest bounded lasso of the team on which
  ``phi`` holds (or a given automaton accepts), with no
  product and no one-turn restriction: the reference for optimality.
- :func:`product_optimum` is the textbook exact optimum over the product with
  ``nba``: plain dictionaries, one Dijkstra per entry state.
"""

from __future__ import annotations

import heapq
import itertools
import math

from ltlsym.ltl.semantics import holds


def joint_post(problem, joint):
    """Joint steps out of ``joint`` as ``(joint', cost)``."""
    per_robot = [problem.wts[r].post(q) for r, q in zip(problem.robots, joint,
                                                         strict=True)]
    for combo in itertools.product(*per_robot):
        yield tuple(q for q, _ in combo), sum(c for _, c in combo)


def lassos(problem, max_prefix: int, max_cycle: int, alpha: float,
           budget: float = math.inf):
    """Every lasso ``(prefix, cycle, prefix_cost, suffix_cost)`` with
    ``len(prefix) <= max_prefix`` and ``1 <= len(cycle) <= max_cycle`` whose cost
    could be below ``budget`` (paths are cut once ``min(1, alpha) * cost`` of the
    path reaches it)."""
    scale = min(1.0, alpha)
    start = problem.initial
    path, costs = [start], [0]  # costs[k]: cost of path[0..k]

    def closings():
        k = len(path) - 1
        for j in range(max(0, k - max_cycle + 1), min(k, max_prefix) + 1):
            back = problem.joint_cost(path[k], path[j])
            if back is None:
                continue
            suffix = costs[k] - costs[j] + back
            yield tuple(path[:j]), tuple(path[j:]), costs[j], suffix

    def walk():
        yield from closings()
        if len(path) >= max_prefix + max_cycle:
            return
        for nxt, c in joint_post(problem, path[-1]):
            total = costs[-1] + c
            if scale > 0 and scale * total >= budget:
                continue
            path.append(nxt)
            costs.append(total)
            yield from walk()
            path.pop()
            costs.pop()

    yield from walk()


def one_turn_product_lasso(problem, nba, prefix, cycle) -> bool:
    """Is ``prefix cycle^omega`` a lasso of the product with ``nba`` whose cycle is
    one turn: states ``(s_m, q_m)`` with ``q_m`` read after ``L(s_m)``, the
    closing step back to ``(s_j, q_j)``, an accepting ``q_m`` on the cycle?"""
    letters = [problem.letter(s, nba.aps) for s in list(prefix) + list(cycle)]
    j = len(prefix)
    now = nba.post_set(nba.initial, letters[0])
    for letter in letters[1:j + 1]:
        now = nba.post_set(now, letter)
    for q in now:
        pairs = {(q, q in nba.accepting)}
        for letter in letters[j + 1:] + [letters[j]]:
            pairs = {(d, seen or d in nba.accepting)
                     for p, seen in pairs for d in nba.post(p, letter)}
        if (q, True) in pairs:
            return True
    return False


def best_lasso(problem, alpha, max_prefix: int = 3, max_cycle: int = 3,
               nba=None, budget: float = math.inf):
    """The cheapest bounded lasso satisfying ``phi`` (and, with ``nba``, a one-turn
    lasso of the product): ``(cost, prefix, cycle)`` or ``None``."""
    best = None
    for prefix, cycle, pc, sc in lassos(problem, max_prefix, max_cycle, alpha, budget):
        cost = pc + alpha * sc
        if best is not None and cost >= best[0]:
            continue
        if nba is not None and not one_turn_product_lasso(problem, nba, prefix, cycle):
            continue
        words = [problem.letter(s) for s in prefix], [problem.letter(s) for s in cycle]
        if holds(problem.formula, *words):
            best = (cost, prefix, cycle)
    return best


def cheapest_lasso(problem, alpha, max_prefix: int = 4, max_cycle: int = 4,
                   budget: float = math.inf, accepts=None, aps=None):
    """The cheapest lasso of the team with ``len(prefix) <= max_prefix`` and
    ``1 <= len(cycle) <= max_cycle`` joint states on which ``phi`` holds and
    whose cost is below ``budget``: ``(cost, prefix, cycle)`` or ``None``.

    No automaton, no product: prefixes are paths from the initial joint state,
    cycles closed paths from the prefix's end, ``phi`` is evaluated on the lasso
    word by ``ltl.semantics.holds``, or ``accepts(prefix word, cycle word)``
    decides (e.g. ``ltlsym.automata.words.accepts_lasso`` with letters over
    that automaton's ``aps``). Paths with the same end and the same word are
    one (the cheapest): the acceptance test cannot tell them apart."""
    letter = _Letters(problem, aps)
    prefixes = _walks(problem, letter, [problem.initial], max_prefix + 1)
    accepted = _Holds(problem.formula) if accepts is None else accepts
    best = (budget, None)
    cycles_of: dict = {}
    for (word, end), (pcost, path) in sorted(prefixes.items(), key=lambda kv: kv[1][0]):
        if pcost >= best[0] - 1e-12:
            continue
        cycles = cycles_of.get(end)
        if cycles is None:
            cycles = cycles_of[end] = _cycles(problem, letter, end, max_cycle)
        for ccost, cword, cycle in cycles:
            cost = pcost + alpha * ccost
            if cost >= best[0] - 1e-12:
                break
            if accepted(word[:-1], cword):
                best = (cost, (tuple(path[:-1]), cycle))
                break
    return None if best[1] is None else (best[0], *best[1])


class _Holds:
    """``phi`` on lasso words, one top-level conjunct at a time, each memoised
    on the words cut down to its own propositions (``ltl.semantics.holds``)."""

    def __init__(self, formula):
        from ltlsym.ltl.syntax import AND, atoms

        parts = formula.args if formula.op == AND else (formula,)
        self.parts = [(c, frozenset(atoms(c))) for c in parts]
        self.memo: dict = {}

    def __call__(self, prefix, cycle) -> bool:
        for k, (c, aps) in enumerate(self.parts):
            key = (c, tuple(a & aps for a in prefix), tuple(a & aps for a in cycle))
            ok = self.memo.get(key)
            if ok is None:
                ok = self.memo[key] = holds(c, list(key[1]), list(key[2]))
            if not ok:
                if k:  # the conjunct that fails goes first next time
                    self.parts.insert(0, self.parts.pop(k))
                return False
        return True


class _Letters:
    """Letters (over ``aps``, default the formula's propositions) and joint
    steps of joint states, computed once each."""

    def __init__(self, problem, aps=None):
        self.problem, self.aps, self._l, self._p = problem, aps, {}, {}

    def __call__(self, s):
        out = self._l.get(s)
        if out is None:
            out = self._l[s] = self.problem.letter(s, self.aps)
        return out

    def post(self, s):
        out = self._p.get(s)
        if out is None:
            out = self._p[s] = list(joint_post(self.problem, s))
        return out


def _walks(problem, letter, start: list, max_states: int) -> dict:
    """``{(word, end): (cost, path)}``: the cheapest walk per word and end, over
    walks of 1..max_states states from ``start`` (word includes the end)."""
    s0 = start[-1]
    layer = {((letter(s0),), s0): (0, tuple(start))}
    out = dict(layer)
    for _ in range(max_states - 1):
        nxt: dict = {}
        for (word, end), (cost, path) in layer.items():
            for s, c in letter.post(end):
                key = (word + (letter(s),), s)
                if key not in nxt or cost + c < nxt[key][0]:
                    nxt[key] = (cost + c, path + (s,))
        for key, val in nxt.items():
            if key not in out or val[0] < out[key][0]:
                out[key] = val
        layer = nxt
    return out


def _cycles(problem, letter, start, max_cycle: int) -> list:
    """``[(cost, word, cycle)]``, cheapest first: closed walks of 1..max_cycle
    states from ``start`` back to it, one per word."""
    best: dict = {}
    walks = _walks(problem, letter, [start], max_cycle)
    for (word, end), (cost, path) in walks.items():
        back = problem.joint_cost(end, start)
        if back is not None and (word not in best or cost + back < best[word][0]):
            best[word] = (cost + back, path)
    return sorted((c, w, p) for w, (c, p) in best.items())


def product_graph(problem, nba):
    """The reachable product as ``{state: [(state', cost)]}`` and its initial states;
    a state is ``(joint, q)``."""
    s0 = problem.initial
    init = [(s0, q) for q in nba.post_set(nba.initial, problem.letter(s0, nba.aps))]
    succ: dict = {}
    todo = list(init)
    while todo:
        s, q = todo.pop()
        if (s, q) in succ:
            continue
        out = []
        for s2, c in joint_post(problem, s):
            for q2 in nba.post(q, problem.letter(s2, nba.aps)):
                out.append(((s2, q2), c))
                todo.append((s2, q2))
        succ[(s, q)] = out
    return succ, init


def _dijkstra(succ, sources: dict):
    dist = dict(sources)
    heap = [(c, k, s) for k, (s, c) in enumerate(sources.items())]
    heapq.heapify(heap)
    tie = len(heap)
    while heap:
        c, _, s = heapq.heappop(heap)
        if c > dist.get(s, math.inf):
            continue
        for s2, w in succ[s]:
            if c + w < dist.get(s2, math.inf):
                dist[s2] = c + w
                tie += 1
                heapq.heappush(heap, (c + w, tie, s2))
    return dist


def product_optimum(problem, nba, alpha):
    """``min_v d(v) + alpha * C(v)`` over the reachable product; ``None`` when no
    lasso is accepting. ``C(v)``: the cheapest cycle through ``v`` visiting an
    accepting state, by Dijkstra over ``(state, seen)`` pairs from each ``v``."""
    succ, init = product_graph(problem, nba)
    d = _dijkstra(succ, {s: 0 for s in init})
    pair_succ: dict = {}
    for (s, q), out in succ.items():
        for seen in (False, True):
            pair_succ[((s, q), seen)] = [
                ((t, seen or t[1] in nba.accepting), w) for t, w in out]
    best = None
    for v in succ:
        first = {}
        for t, w in succ[v]:
            key = (t, v[1] in nba.accepting or t[1] in nba.accepting)
            first[key] = min(first.get(key, math.inf), w)
        dist = _dijkstra(pair_succ, first)
        cycle = dist.get((v, True))
        if cycle is None:
            continue
        cost = d[v] + alpha * cycle
        if best is None or cost < best:
            best = cost
    return best


def product_optimum_by_accepting(problem, nba, alpha):
    """The same optimum by the textbook route: one forward and one backward
    Dijkstra per accepting state ``f`` (scipy), ``J = min d(v) + alpha *
    (dist(v, f) + dist(f, v))``, with ``f``'s own shortest cycle when ``v = f``.
    Slow on big products (it is P_MAS_TG's approach), exact on any."""
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    succ, init = product_graph(problem, nba)
    states = list(succ)
    ids = {s: k for k, s in enumerate(states)}
    rows, cols, costs = [], [], []
    for s, out in succ.items():
        for t, w in out:
            rows.append(ids[s])
            cols.append(ids[t])
            costs.append(float(w))
    n = len(states)
    if len(set(zip(rows, cols, strict=True))) != len(rows):
        raise AssertionError("parallel product edges")
    # zero costs stay stored entries, which csgraph takes as edges
    g = csr_matrix((np.array(costs), (np.array(rows), np.array(cols))), shape=(n, n))
    d = dijkstra(g, indices=[ids[s] for s in init], min_only=True)
    acc = [k for k, s in enumerate(states) if s[1] in nba.accepting]
    if not acc:
        return None
    fwd = dijkstra(g, indices=acc)
    bwd = dijkstra(g.T.tocsr(), indices=acc)
    rows_a, cols_a, costs_a = np.array(rows), np.array(cols), np.array(costs)
    best = math.inf
    for k, f in enumerate(acc):
        into = cols_a == f
        cyc = np.min(fwd[k][rows_a[into]] + costs_a[into]) if into.any() else math.inf
        if math.isfinite(cyc):
            best = min(best, d[f] + alpha * cyc)
        loop = fwd[k] + bwd[k]
        through = np.where(np.isfinite(loop), d + alpha * np.where(
            np.isfinite(loop), loop, 0), math.inf)
        through[f] = math.inf
        best = min(best, float(np.min(through)))
    return None if math.isinf(best) else float(best)
