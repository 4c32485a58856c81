"""Collision rules enforced on demand (ltlsym.lazy): pair rules forbid what
the rules forbid, and the engines wrapped give the optimum of the rules
enforced from the start."""

from __future__ import annotations

import dataclasses
import itertools
import math
import random

from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem
from profiles import examples

from ltlsym.api import objective
from ltlsym.explicit import engine as explicit
from ltlsym.lazy import LazyCollisions
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And, F, G, ap
from ltlsym.model.builders import grid_wts
from ltlsym.model.wts import Collisions, Problem, collision, first_broken, pair_rules
from ltlsym.plan import verify
from ltlsym.symbolic import engine as symbolic


def ruled(problem, rng):
    """``problem`` with one or two random collision rules among its robots."""
    rules = []
    for _ in range(rng.randint(1, 2)):
        robots = tuple(r for r in problem.robots if rng.random() < 0.8)
        if len(robots) < 2:
            robots = problem.robots[:2]
        regions = sorted({q for r in robots for q in problem.wts[r].regions}, key=repr)
        exempt = frozenset(q for q in regions if rng.random() < 0.2)
        rules.append(Collisions(robots, rng.random() < 0.8, rng.random() < 0.6, exempt))
    return dataclasses.replace(problem, collisions=tuple(rules))


@settings(max_examples=examples(60))
@given(seed=st.integers(0, 10**6))
def test_pair_rules_forbid_what_the_rules_forbid(seed):
    """On random joint states and steps, the rules split into pairs break
    exactly when the rules do, and ``first_broken`` finds the first break."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=4, max_regions=4,
                             max_product=500)
    problem = ruled(problem, rng)
    pairs = dataclasses.replace(problem, collisions=pair_rules(problem))
    assert all(len(r.robots) == 2 for r in pairs.collisions)
    run = [tuple(rng.choice(problem.wts[r].regions) for r in problem.robots)
           for _ in range(6)]
    first = None
    for k, a in enumerate(run):
        b = run[k + 1] if k + 1 < len(run) else None
        assert (collision(problem, a, b) is None) == (collision(pairs, a, b) is None)
        if first is None and collision(problem, a, b) is not None:
            first = k
    broken = first_broken(problem, pair_rules(problem), run)
    assert bool(broken) == (first is not None)
    for rule in broken:  # each broken at that first state or step
        one = dataclasses.replace(problem, collisions=(rule,))
        assert collision(one, run[first], run[first + 1] if first + 1 < len(run)
                         else None) is not None


def solve(engine, problem, lazy):
    eng = LazyCollisions(engine) if lazy else engine
    return eng.solve(problem, objective(problem), alpha=problem.alpha, limits=Limits())


@settings(max_examples=examples(40), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_rules_on_demand_give_the_optimum_of_all_rules(seed):
    """Both engines, wrapped: a plan exactly when the rules enforced from the
    start give one, of the same cost, keeping every rule."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=3, max_regions=5,
                             max_product=80)
    problem = ruled(problem, rng)
    if collision(problem, problem.initial, None) is not None:
        return  # the spec layer refuses a start that breaks a rule
    eager = solve(symbolic, problem, lazy=False)
    for engine in (symbolic, explicit):
        out = solve(engine, problem, lazy=True)
        assert (out.plan is None) == (eager.plan is None)
        if out.plan is None:
            continue
        verify(problem, out.plan)
        alpha = problem.alpha
        assert math.isclose(out.plan.cost(alpha), eager.plan.cost(alpha),
                            rel_tol=1e-9, abs_tol=1e-9)
        assert 1 <= out.stats["collision_rounds"] <= out.stats["collision_pairs"] + 1
        assert out.stats["collision_pairs_enforced"] <= out.stats["collision_pairs"]


def test_a_rule_met_by_the_first_plan_is_added_and_kept():
    """Two robots on a 1x3 corridor, each to reach the other's start: without
    rules they trade places (cost 4); the swap and vertex rules leave no plan,
    found in a second round once the first plan's swap added the pair."""
    wts = {"r1": grid_wts(1, 3, 1), "r2": grid_wts(1, 3, 2)}
    task = And(G(F(ap("r1@2"))), G(F(ap("r2@1"))))
    free = Problem(("r1", "r2"), wts, task)
    assert solve(symbolic, free, lazy=True).plan.cost(1) == 4
    rule = Collisions(("r1", "r2"), True, True)
    problem = dataclasses.replace(free, collisions=(rule,))
    for engine in (symbolic, explicit):
        out = solve(engine, problem, lazy=True)
        assert out.plan is None
        assert out.stats["collision_rounds"] == 2
        assert out.stats["collision_pairs_enforced"] == 1


def test_pairs_no_plan_meets_stay_out():
    """Three robots far apart on a 3x5 grid, each to visit its own column:
    no plan brings two of them together, so one round and no pair enforced."""
    starts = (1, 3, 5)
    wts = {f"r{k}": grid_wts(3, 5, s) for k, s in enumerate(starts)}
    task = And(*(G(F(ap(f"r{k}@{s + 10}"))) for k, s in enumerate(starts)))
    rule = Collisions(tuple(wts), True, True)
    problem = Problem(tuple(wts), wts, task, collisions=(rule,))
    out = solve(symbolic, problem, lazy=True)
    verify(problem, out.plan)
    assert out.stats["collision_rounds"] == 1
    assert out.stats["collision_pairs_enforced"] == 0
    assert out.stats["collision_pairs"] == len(list(itertools.combinations(wts, 2)))


def test_robots_of_a_pair_rule_lie_side_by_side_in_the_bdd_order():
    """Pairs forming the path r1 - r4 - r2 - r3 (far apart in problem order)
    are neighbours in the symbolic engine's robot order; one rule over the
    whole team leaves the order as it was."""
    from ltlsym.symbolic.encoding import robot_order

    wts = {f"r{k}": grid_wts(2, 3, k) for k in range(1, 5)}
    task = And(*(G(F(ap(f"{r}@6"))) for r in wts))
    pairs = [("r1", "r4"), ("r4", "r2"), ("r2", "r3")]
    problem = Problem(tuple(wts), wts, task, collisions=tuple(
        Collisions(p, True, False) for p in pairs))
    order = robot_order(problem)
    assert sorted(order) == sorted(wts)
    assert max(abs(order.index(i) - order.index(j)) for i, j in pairs) == 1
    whole = dataclasses.replace(problem, collisions=(Collisions(tuple(wts)),))
    assert robot_order(whole) == robot_order(dataclasses.replace(problem,
                                                                 collisions=()))
