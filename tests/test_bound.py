"""A cost bound on the symbolic engine's cycle search (ltlsym.symbolic.bound):
at or above the optimum it changes nothing but the work; below it the engine
says so; where it does not prune, the answer is exact."""

from __future__ import annotations

import math
import random

from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem
from profiles import examples

from ltlsym.api import objective
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And, F, G, Or, ap
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.wts import Problem
from ltlsym.plan import verify
from ltlsym.symbolic import engine as symbolic
from ltlsym.symbolic.bound import fewest_steps


def solve(problem, bound=None):
    return symbolic.solve(problem, objective(problem), alpha=problem.alpha,
                          limits=Limits(), cost_bound=bound)


@settings(max_examples=examples(60), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_a_bound_at_or_above_the_optimum_gives_the_optimum(seed):
    """Random problems (mostly recurrence tasks, where the split search and
    its bound apply): a bound at or above the optimum gives a plan of the
    optimum's cost; one below it is reported beyond the bound; no plan stays
    no plan."""
    rng = random.Random(seed)
    problem = random_problem(rng, max_robots=3, max_regions=6, max_product=200,
                             recurrence=rng.random() < 0.7)
    check_bounds(problem, rng)


def check_bounds(problem, rng) -> None:
    """Bounds at, above and below the optimum of ``problem``."""
    alpha = problem.alpha
    exact = solve(problem)
    if exact.plan is None:
        assert solve(problem, rng.uniform(0, 20)).plan is None
        return
    best = exact.plan.cost(alpha)
    for bound in (best, best + rng.choice([0.25, 1, 5]), 1.5 * best):
        out = solve(problem, bound)
        assert not out.stats.get("beyond_bound")
        verify(problem, out.plan)
        assert math.isclose(out.plan.cost(alpha), best, rel_tol=1e-9, abs_tol=1e-9)
    out = solve(problem, best - rng.choice([1e-3, 0.5, best]))
    if out.stats.get("cycle_bounded"):  # pruned: the engine must say so
        assert out.stats["beyond_bound"] or best == 0
    else:  # nothing left out: the exact answer
        assert out.plan is not None
        assert math.isclose(out.plan.cost(alpha), best, rel_tol=1e-9, abs_tol=1e-9)


def ring(n: int, start: int, shortcut: int):
    """A one-way ring ``1 -> 2 -> ... -> n -> 1`` with stays and one costly
    one-way chord ``shortcut -> 1``: the fewest steps from ``a`` to ``b`` and
    from ``b`` to ``a`` differ."""
    edges = [(k, k % n + 1) for k in range(1, n + 1)] + [(shortcut, 1, 3)]
    return graph_wts(list(range(1, n + 1)), edges, start, directed=True)


@settings(max_examples=examples(40), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_bounds_on_one_way_rings(seed):
    """Robots on one-way rings (distances differ by direction, so a half
    that took the other half's distances would cut plans): each visits its
    own region, all meet at one region; bounds at, above and below the
    optimum, for several ``alpha``."""
    rng = random.Random(seed)
    n = rng.randint(4, 7)
    names = [f"r{k}" for k in range(rng.randint(1, 3))]
    wts = {r: ring(n, rng.randint(1, n), rng.randint(2, n - 1)) for r in names}
    meet = rng.randint(1, n)
    task = And(*(G(F(ap(f"{r}@{rng.randint(1, n)}"))) for r in names),
               G(F(And(*(ap(f"{r}@{meet}") for r in names)))))
    alpha = rng.choice([0.25, 0.5, 1, 2, 3])
    check_bounds(Problem(tuple(names), wts, task, alpha=alpha), rng)


def team(n=5):
    """Three robots in the corners of an ``n x n`` grid, each to visit its own
    cell, all three to meet at the centre."""
    starts, targets = (1, n, n * n), (n + 2, 2 * n - 1, n * n - n - 1)
    names = ("r1", "r2", "r3")
    wts = {r: grid_wts(n, n, s) for r, s in zip(names, starts, strict=True)}
    centre = (n * n + 1) // 2
    task = And(*(G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)),
               Or(G(F(And(*(ap(f"{r}@{centre}") for r in names))))))
    return Problem(names, wts, task)


def test_the_bound_prunes_the_halves():
    """At the optimum the halves of the split search produce no more layers
    than without a bound (which prunes only from its first meeting on, at
    that meeting's cost), and find the same cost."""
    problem = team()
    free, bounded = solve(problem), solve(problem, solve(problem).plan.cost(1))
    assert free.stats["cycle_method"] == "meet"
    assert free.stats["cycle_tightened"] >= 1
    assert bounded.plan.cost(1) == free.plan.cost(1)
    assert bounded.stats["cycle_layers"] <= free.stats["cycle_layers"]


def test_fewest_steps_from_offsets():
    """On a 1x4 corridor, forward and backward, with offsets and a step
    weight."""
    wts = grid_wts(1, 4, 1, stay=False)
    assert fewest_steps(wts, {1: 0}) == {1: 0, 2: 1, 3: 2, 4: 3}
    assert fewest_steps(wts, {4: 0}, back=True) == {4: 0, 3: 1, 2: 2, 1: 3}
    assert fewest_steps(wts, {1: 5, 4: 0}, step=2) == {1: 5, 2: 4, 3: 2, 4: 0}


def test_the_best_meeting_bounds_only_where_its_tables_fit():
    """The tables of the bound hold a cell per pair of a robot's regions:
    built mid-search for a few robots on a grid, not for robots on large
    graphs."""
    from ltlsym.symbolic.halves import tables_fit

    assert tables_fit(team())
    big = grid_wts(25, 25, 1)
    names = ("r1", "r2")
    problem = Problem(names, {r: big for r in names}, And(*(G(F(ap(f"{r}@1")))
                                                             for r in names)))
    assert not tables_fit(problem)
