"""Costs on a grid: a certified plan where an engine's cost layers cannot
follow real-valued costs.

The symbolic engine walks cost layers, one per distinct cost a search reaches:
with a few distinct move costs those are few (sums of small multisets), with
real-valued costs (a random graph's Euclidean edges) nearly every sum is new
and the layers explode. :class:`CostGrid` wraps such an engine: it floors
every move cost to a multiple of a power of two ``delta`` and solves that
model. Flooring lowers every plan's cost, so the floored optimum is a proven
lower bound on the true one, and the floored optimum's plan, costed exactly,
is a plan: together a certificate with ``gap = (cost - lower_bound) / cost``
(docs/optimality.md, "Real-valued costs"). Where the gap is above its target
the grid is refined (``delta / 4``) and solved again, the best plan and the
highest bound kept, until the target, the round cap or the time limit.

Exact costs are kept, and the answer is exact, where the engine's layers
follow them: at most :data:`EXACT_CLASSES` distinct move costs, or every cost
a multiple of a power of two with at most :data:`EXACT_LEVELS` multiples up to
the largest.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Iterable

from .limits import Limits, ResourceLimit
from .model.wts import WTS, Problem
from .options import check_cost_resolution
from .plan import Outcome, canonical_plan, optimality_gap

log = logging.getLogger(__name__)

EXACT_CLASSES = 6
"""At most this many distinct move costs (all robots): costs kept exact."""
EXACT_LEVELS = 64
"""Costs on a power-of-two grid with at most this many steps up to the largest:
kept exact."""
START_LEVELS = 8
"""The first grid has about this many steps up to the largest move cost."""
REFINE = 4
"""Each refinement divides the grid step by this."""
MAX_ROUNDS = 4
"""Grids tried at most (``delta``, ``delta / 4``, ... ``delta / 64``)."""
TARGET_GAP = 0.01
"""Refinement stops once the proven gap is at most this."""
MARGIN = 0.1
"""A refinement round ends this share of the time left (at least 0.5 s) before
the deadline, so the best plan so far is returned within the limit."""


def move_costs(problem: Problem) -> set[float]:
    """Every distinct move cost of every robot."""
    shared = {id(w): w for w in problem.wts.values()}
    return {c for w in shared.values() for _, _, c in w.moves}


def grid_step(costs: Iterable[float], levels: int) -> float | None:
    """The largest power of two ``delta`` with ``max(costs) / delta >= levels``
    (``None`` when every cost is 0)."""
    top = max(costs, default=0)
    if top <= 0:
        return None
    return 2.0 ** math.floor(math.log2(top / levels))


def on_grid(costs: Iterable[float], delta: float) -> bool:
    """Every cost is an integer multiple of ``delta``."""
    return all((c / delta).is_integer() for c in costs)


def exact_costs(costs: set[float]) -> bool:
    """Whether the engine's cost layers follow ``costs`` as they are: few
    distinct costs, or all on the power-of-two grid whose step is the smallest
    with at most :data:`EXACT_LEVELS` steps up to the largest cost."""
    if len(costs) <= EXACT_CLASSES:
        return True
    top = max(costs)
    return on_grid(costs, 2.0 ** math.ceil(math.log2(top / EXACT_LEVELS)))


def floor_to(c: float, delta: float) -> float:
    """The largest multiple of ``delta`` not above ``c`` (exact in binary:
    ``delta`` is a power of two)."""
    return math.floor(c / delta) * delta


def floored(problem: Problem, delta: float) -> Problem:
    """``problem`` with every move cost floored to a multiple of ``delta``: no
    plan costs more there than in ``problem``, so its optimum is a lower
    bound. Robots that share a wTS share its floored copy."""
    done: dict[int, WTS] = {}

    def floor_wts(w: WTS) -> WTS:
        if id(w) not in done:
            moves = tuple((s, d, floor_to(c, delta)) for s, d, c in w.moves)
            done[id(w)] = dataclasses.replace(w, moves=moves)
        return done[id(w)]

    return dataclasses.replace(problem, wts={r: floor_wts(w)
                                             for r, w in problem.wts.items()})


class CostGrid:
    """``engine`` with real-valued costs solved on refined cost grids; every
    other call is the engine's own."""

    def __init__(self, engine, resolution: float | str = "auto"):
        self.engine = engine
        self.resolution = check_cost_resolution(resolution)

    def __getattr__(self, name):
        return getattr(self.engine, name)

    def solve(self, problem: Problem, objective, *, alpha, limits, **options
              ) -> Outcome:
        """The engine's plan of ``problem``: exact where its costs allow (or
        ``"exact"`` was asked for), else the best plan of the floored models
        with the highest of their optima as ``lower_bound``."""
        costs = move_costs(problem)
        if not self._walks_layers(problem, objective) or self.resolution == "exact" \
                or (self.resolution == "auto" and exact_costs(costs)):
            return self.engine.solve(problem, objective, alpha=alpha,
                                     limits=limits, **options)
        if self.resolution == "auto":
            delta, rounds = grid_step(costs, START_LEVELS), MAX_ROUNDS
        else:
            delta, rounds = float(self.resolution), 1
        return self._refine(problem, objective, alpha, limits, options, costs,
                            delta, rounds)

    def _walks_layers(self, problem, objective) -> bool:
        """Does the engine (for this problem, if it chooses per problem) search
        one layer per distinct cost?"""
        per_problem = getattr(self.engine, "cost_layers", None)
        if callable(per_problem):
            return bool(per_problem(problem, objective))
        return bool(getattr(self.engine, "COST_LAYERS", False))

    def _refine(self, problem, objective, alpha, limits, options, costs, delta,
                rounds):
        """The best plan of the floored models from ``delta`` on, refined while
        the gap is above :data:`TARGET_GAP`; the highest floored optimum is
        its bound, ``None`` when the grid holds every cost (exact) and the
        engine proved its plan there optimal."""
        started = time.perf_counter()
        best, bound, stats, stopped = None, 0.0, {}, None
        done, solved, exact = 0, delta, False
        for k in range(rounds):
            log.info("cost grid: round %d, step %g", k + 1, delta)
            try:
                out = self.engine.solve(floored(problem, delta), objective,
                                        alpha=alpha,
                                        limits=limits if k == 0 else
                                        _round_limits(limits), **options)
            except ResourceLimit:
                if best is None:
                    raise
                stopped = "limit"
                break
            done, solved, stats = k + 1, delta, dict(out.stats)
            if out.plan is None:  # emptiness does not depend on costs
                return Outcome(None, {**stats, "cost_resolution": delta})
            plan = canonical_plan(problem, list(out.plan.prefix),
                                  list(out.plan.suffix))
            bound = max(bound, out.plan.cost(alpha) if out.lower_bound is None
                        else out.lower_bound)
            if best is None or plan.cost(alpha) < best.cost(alpha):
                best = plan
            exact = on_grid(costs, delta)
            if exact or optimality_gap(best.cost(alpha), bound) <= TARGET_GAP:
                break
            delta /= REFINE
        assert best is not None
        stats.update(cost_resolution=solved, cost_grid_rounds=done,
                     seconds_cost_grid=time.perf_counter() - started)
        if stopped:
            stats["cost_grid_stopped"] = stopped
        proven = exact and out.lower_bound is None  # the grid's plan, optimal
        lower = None if proven or bound >= best.cost(alpha) else bound
        return Outcome(best, stats, lower)


def _round_limits(limits: Limits) -> Limits:
    """Limits for a refinement round: it ends early enough that the plan in
    hand is returned before the deadline."""
    left = limits.remaining()
    if left is None:
        return limits
    return Limits(max(0.0, left - max(0.5, MARGIN * left)), limits.max_memory)
