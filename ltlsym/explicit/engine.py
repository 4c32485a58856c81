"""The explicit engine: build the reachable product, then its optimal lasso.

``solve(problem, nba, *, alpha, limits) -> Outcome`` (docs/internals.md). Phases,
each timed in ``stats``: ``product`` (breadth-first construction in numpy
arrays), ``scc`` (prefix costs by multi-source Dijkstra and the fair SCCs) and
``search`` (the best-first lasso search of :mod:`ltlsym.explicit.search`).
"""

from __future__ import annotations

import time
from itertools import pairwise

from ..limits import NO_LIMITS, Limits
from ..model.wts import Problem
from ..plan import Outcome, Plan
from .product import Product, build_product
from .search import LassoSearch, fair_sccs, graph, shortest_from

NAME = "explicit"


def solve(problem: Problem, nba, *, alpha=1, limits: Limits = NO_LIMITS,
          **options) -> Outcome:
    """The minimal ``prefix_cost + alpha * suffix_cost`` lasso of the product of
    ``problem``'s wTSs (as given) with ``nba``, or ``Outcome(None, stats)``.

    No options are read; others' options are accepted and ignored, so that one
    call can serve every engine.
    """
    if alpha < 0:
        raise ValueError(f"alpha must be >= 0, got {alpha!r}")
    stats: dict = {}
    t0 = time.perf_counter()
    prod = build_product(problem, nba, limits)
    stats.update(reachable_states=prod.num_states, reachable_edges=prod.num_edges,
                 accepting_states=int(prod.accepting.sum()), product_layers=prod.layers,
                 seconds_product=time.perf_counter() - t0)
    limits.check()
    t0 = time.perf_counter()
    g = graph(prod)
    d, d_pred = shortest_from(g, prod.initial)
    sccs = fair_sccs(prod, g)
    stats.update(sccs=sccs.count, fair_sccs=sccs.fair_count,
                 seconds_scc=time.perf_counter() - t0)
    limits.check()
    t0 = time.perf_counter()
    if sccs.fair_count == 0:
        stats["seconds_search"] = time.perf_counter() - t0
        return Outcome(None, stats)
    search = LassoSearch(prod, sccs, d, d_pred, alpha, limits)
    lasso = search.run()
    stats.update({f"search_{k}": v for k, v in search.stats.items()})
    stats["seconds_search"] = time.perf_counter() - t0
    if lasso is None:
        return Outcome(None, stats)
    return Outcome(plan_of(problem, prod, lasso.prefix, lasso.cycle), stats)


def nonempty(problem: Problem, nba, *, limits: Limits = NO_LIMITS,
             **options) -> tuple[bool, int]:
    """Has the product an accepting lasso? ``(answer, reachable states)``.

    Emptiness only (for the growth loop of :mod:`ltlsym.prune`): the reachable
    product and its fair SCCs, without prefix costs or the lasso search.
    """
    prod = build_product(problem, nba, limits)
    limits.check()
    return fair_sccs(prod, graph(prod)).fair_count > 0, prod.num_states


def plan_of(problem: Problem, prod: Product, prefix: list[int],
            cycle: list[int]) -> Plan:
    """The plan of a product lasso; costs re-added from the wTSs (exact numbers)."""
    pre = [prod.joint(p) for p in prefix]
    suf = [prod.joint(p) for p in cycle]
    run = pre + suf[:1]
    prefix_cost = sum((problem.joint_cost(a, b) for a, b in pairwise(run)), 0)
    loop = suf + suf[:1]
    suffix_cost = sum((problem.joint_cost(a, b) for a, b in pairwise(loop)), 0)
    return Plan(problem.robots, tuple(pre), tuple(suf), prefix_cost, suffix_cost)

