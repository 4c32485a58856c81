"""Real-valued costs on cost grids (ltlsym.quantize): a floored model's optimum
is a proven lower bound, its plan costed exactly is a plan, and the answer is
exact where the costs allow."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import problems, random_problem
from profiles import examples

import ltlsym
from ltlsym.errors import InputError, ResourceLimit
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.options import check_cost_resolution
from ltlsym.plan import Outcome, verify
from ltlsym.quantize import (
    CostGrid,
    exact_costs,
    floor_to,
    floored,
    grid_step,
    move_costs,
)
from ltlsym.symbolic import engine as symbolic


def jittered(problem, seed: int):
    """``problem`` with every move cost multiplied by its own factor in [1, 2):
    as many distinct real costs as moves."""
    rng = random.Random(seed)
    done: dict[int, object] = {}

    def jitter(w):
        if id(w) not in done:
            moves = tuple((s, d, c * (1 + rng.random())) for s, d, c in w.moves)
            done[id(w)] = dataclasses.replace(w, moves=moves)
        return done[id(w)]

    return dataclasses.replace(problem, wts={r: jitter(w)
                                             for r, w in problem.wts.items()})


@settings(max_examples=examples(200))
@given(st.floats(0, 1e6, allow_nan=False), st.integers(-20, 10))
def test_floor_to_is_the_largest_grid_point_not_above(c, e):
    delta = 2.0 ** e
    f = floor_to(c, delta)
    assert f <= c < f + delta
    assert (f / delta).is_integer()


def test_flooring_lowers_every_cost_onto_the_grid_and_shares_wts():
    p = jittered(random_problem(random.Random(3), max_robots=3, floats=True), 5)
    q = floored(p, 0.25)
    for r in p.robots:
        for (s, d, c), (s2, d2, c2) in zip(p.wts[r].moves, q.wts[r].moves,
                                           strict=True):
            assert (s, d) == (s2, d2) and c2 <= c < c2 + 0.25
            assert (c2 / 0.25).is_integer()
    same = [(a, b) for a in p.robots for b in p.robots if p.wts[a] is p.wts[b]]
    assert all(q.wts[a] is q.wts[b] for a, b in same)


def test_few_or_gridded_costs_stay_exact_and_many_real_ones_do_not():
    assert exact_costs({1.0, math.sqrt(2), 0.5})
    assert exact_costs({float(k) for k in range(60)})
    assert exact_costs({k / 4 for k in range(60)})
    assert not exact_costs({k / 4 for k in range(200)})  # 199 steps of 0.25
    assert not exact_costs({1 + k / 7 for k in range(20)})
    assert grid_step({0.0}, 8) is None
    assert grid_step({10.0}, 8) == 1.0


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf"), "fine", True])
def test_a_bad_cost_resolution_is_refused(bad):
    with pytest.raises(InputError, match="cost_resolution"):
        check_cost_resolution(bad)
    with pytest.raises(InputError, match="cost_resolution"):
        ltlsym.solve(random_problem(random.Random(1)), cost_resolution=bad)


@settings(max_examples=examples(60))
@given(problems(max_robots=3, max_product=60, floats=True),
       st.integers(0, 10**6), st.sampled_from(["auto", 0.5, 2.0]))
def test_bound_below_optimum_below_cost(problem, seed, resolution):
    """The symbolic engine's certified answer brackets the exact optimum of the
    explicit engine, and its plan verifies at its exact cost."""
    problem = jittered(problem, seed)
    exact = ltlsym.solve(problem, engine="explicit", prune=False)
    got = ltlsym.solve(problem, engine="symbolic", prune=False,
                       cost_resolution=resolution)
    assert got.satisfiable == exact.satisfiable
    if exact.cost is None:
        return
    verify(problem, got.plan)
    tol = 1e-9 * max(1.0, exact.cost)
    assert got.lower_bound - tol <= exact.cost <= got.cost + tol
    assert 0 <= got.gap <= 1
    if got.gap == 0:
        assert math.isclose(got.cost, exact.cost, rel_tol=1e-9, abs_tol=1e-9)


def test_auto_refines_until_the_gap_target_on_a_real_cost_problem():
    p = jittered(random_problem(random.Random(11), max_robots=2, max_product=40),
                 2)
    assert not exact_costs(move_costs(p))
    got = ltlsym.solve(p, engine="symbolic", prune=False)
    exact = ltlsym.solve(p, engine="explicit", prune=False)
    assert got.satisfiable == exact.satisfiable
    if exact.cost is not None:
        assert got.gap <= 0.01 or got.stats["cost_grid_rounds"] == 4
        assert got.stats["cost_resolution"] <= grid_step(move_costs(p), 8)


class _Flaky:
    """The explicit engine, but the second solve reaches the time limit."""

    NAME = "flaky"
    COST_LAYERS = True

    def __init__(self):
        self.calls = 0

    def solve(self, problem, objective, *, alpha, limits, **options):
        self.calls += 1
        if self.calls > 1:
            raise ResourceLimit("time limit of 1 s")
        return explicit.solve(problem, objective, alpha=alpha, limits=limits)


def test_a_limit_in_a_refinement_round_returns_the_plan_in_hand():
    p = jittered(random_problem(random.Random(4), max_robots=2, max_product=30,
                                recurrence=True), 9)
    obj = ltlsym.api.objective(p)
    exact = explicit.solve(p, obj, alpha=1, limits=Limits())
    assert exact.plan is not None  # the seed is chosen to have one
    out = CostGrid(_Flaky()).solve(p, obj, alpha=1, limits=Limits())
    assert out.stats["cost_grid_stopped"] == "limit"
    verify(p, out.plan)
    assert out.lower_bound is None or out.lower_bound <= exact.plan.cost(1) + 1e-9
    assert out.plan.cost(1) >= exact.plan.cost(1) - 1e-9


def test_a_limit_in_the_first_round_is_the_limit():
    p = jittered(random_problem(random.Random(4), max_robots=2), 9)
    flaky = _Flaky()
    flaky.calls = 1
    with pytest.raises(ResourceLimit):
        CostGrid(flaky).solve(p, ltlsym.api.objective(p), alpha=1, limits=Limits())


def test_exact_costs_go_to_the_engine_untouched():
    calls = []

    class Spy:
        COST_LAYERS = True

        def solve(self, problem, objective, **kw):
            calls.append(problem)
            return Outcome(None, {})

    p = random_problem(random.Random(2), floats=False)
    CostGrid(Spy()).solve(p, None, alpha=1, limits=Limits())
    CostGrid(Spy(), "exact").solve(jittered(p, 1), None, alpha=1, limits=Limits())
    assert calls[0] is p and move_costs(calls[1]) == move_costs(jittered(p, 1))
    assert symbolic.COST_LAYERS and not getattr(explicit, "COST_LAYERS", False)
