"""Collision rules enforced on demand (ltlsym.lazy): pair rules forbid what
the rules forbid, a conflict's rule forbids what the plan did and nothing the
rules allow, and the engines wrapped give the optimum of the rules enforced
from the start."""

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
from ltlsym.engines import engine_module, exact_engines
from ltlsym.lazy import LazyCollisions
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And, F, G, ap
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.collisions import (
    Collisions,
    collision,
    first_conflicts,
    merge_rules,
    pair_rules,
)
from ltlsym.model.wts import Problem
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


def random_run(problem, rng, length=6):
    """Joint states at random, some steps trading two robots' regions."""
    run = [tuple(rng.choice(problem.wts[r].regions) for r in problem.robots)]
    while len(run) < length:
        nxt = list(rng.choice(problem.wts[r].regions) for r in problem.robots)
        if rng.random() < 0.5:
            i, j = rng.sample(range(len(problem.robots)), 2)
            nxt[i], nxt[j] = run[-1][j], run[-1][i]
        run.append(tuple(nxt))
    return run


def steps(run):
    return [(a, run[k + 1] if k + 1 < len(run) else None) for k, a in enumerate(run)]


def forbids(problem, rules, a, b) -> bool:
    return collision(dataclasses.replace(problem, collisions=tuple(rules)), a, b) \
        is not None


@settings(max_examples=examples(60))
@given(seed=st.integers(0, 10**6))
def test_pair_rules_forbid_what_the_rules_forbid(seed):
    """On random joint states and steps, the rules split into pairs break
    exactly when the rules do."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=4, max_regions=4,
                             max_product=500)
    problem = ruled(problem, rng)
    pairs = pair_rules(problem)
    assert all(len(r.robots) == 2 for r in pairs)
    for a, b in steps(random_run(problem, rng)):
        assert forbids(problem, problem.collisions, a, b) == forbids(problem, pairs,
                                                                     a, b)


@settings(max_examples=examples(80))
@given(seed=st.integers(0, 10**6))
def test_conflicts_forbid_what_the_run_did_and_only_what_the_rules_do(seed):
    """``first_conflicts`` finds the run's first collision; each conflict's
    rule forbids that state or step, and on random states and steps it forbids
    nothing the rules allow; merged, the conflicts forbid what one of them
    does."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=4, max_regions=4,
                             max_product=500)
    problem = ruled(problem, rng)
    run = random_run(problem, rng)
    first = next((k for k, (a, b) in enumerate(steps(run))
                  if forbids(problem, problem.collisions, a, b)), None)
    found = first_conflicts(problem, problem.collisions, run)
    assert bool(found) == (first is not None)
    if not found:
        return
    a, b = steps(run)[first]
    merged = merge_rules(found)
    for rule in found:
        assert len(rule.robots) == 2 and rule.vertex != rule.swap
        assert forbids(problem, [rule], a, b)
    for c, d in steps(random_run(problem, rng, 12)) + steps(run):
        some = any(forbids(problem, [r], c, d) for r in found)
        assert forbids(problem, merged, c, d) == some
        assert not some or forbids(problem, problem.collisions, c, d)


def solve(engine, problem, lazy):
    eng = LazyCollisions(engine, search_after=0) if lazy else engine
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
    for engine in map(engine_module, exact_engines()):
        out = solve(engine, problem, lazy=True)
        assert (out.plan is None) == (eager.plan is None)
        if out.plan is None:
            continue
        verify(problem, out.plan)
        alpha = problem.alpha
        assert math.isclose(out.plan.cost(alpha), eager.plan.cost(alpha),
                            rel_tol=1e-9, abs_tol=1e-9)
        stats = out.stats
        conflicts = stats["collision_conflicts_enforced"]
        assert 1 <= stats["collision_rounds"] <= conflicts + 1
        assert stats["collision_pairs_enforced"] <= min(stats["collision_pairs"],
                                                        conflicts)


@settings(max_examples=examples(40), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_emptiness_on_demand_is_emptiness_of_all_rules(seed):
    """Pruning's emptiness check, wrapped: non-empty exactly when the engine
    says so with the rules enforced from the start."""
    rng = random.Random(seed)
    problem = ruled(random_problem(rng, min_robots=2, max_robots=3, max_regions=5,
                                   max_product=80), rng)
    if collision(problem, problem.initial, None) is not None:
        return
    obj = objective(problem)
    for engine in map(engine_module, exact_engines()):
        eager = engine.nonempty(problem, obj, limits=Limits())[0]
        assert LazyCollisions(engine, search_after=0).nonempty(
            problem, obj, limits=Limits())[0] == eager
        assert LazyCollisions(engine, search=False).nonempty(
            problem, obj, limits=Limits())[0] == eager


def test_a_rule_met_by_the_first_plan_is_added_and_kept():
    """Two robots on a 1x3 corridor, each to reach the other's start: without
    rules they trade places (cost 4); the swap and vertex rules leave no plan,
    found once the first plan's swap and the collisions after it are
    forbidden, one conflict a round."""
    wts = {"r1": grid_wts(1, 3, 1), "r2": grid_wts(1, 3, 2)}
    task = And(G(F(ap("r1@2"))), G(F(ap("r2@1"))))
    free = Problem(("r1", "r2"), wts, task)
    assert solve(symbolic, free, lazy=True).plan.cost(1) == 4
    rule = Collisions(("r1", "r2"), True, True)
    problem = dataclasses.replace(free, collisions=(rule,))
    for engine in map(engine_module, exact_engines()):
        out = solve(engine, problem, lazy=True)
        assert out.plan is None
        stats = out.stats
        assert stats["collision_rounds"] == stats["collision_conflicts_enforced"] + 1
        assert stats["collision_rounds"] >= 2
        assert stats["collision_pairs_enforced"] == 1
        if engine is symbolic:  # round 2's bound, round 1's 4, was too low
            assert stats["collision_bound_misses"] >= 1


def test_a_swap_conflict_keeps_what_its_rule_exempts():
    """Robots trading regions 1 and 2 under a swap rule that exempts 1 and 4:
    the conflict's rule forbids that trade, and still allows trading 1 and 4
    (both exempt)."""
    wts = graph_wts([1, 2, 4], [(1, 2), (1, 4)], 1)
    rule = Collisions(("r1", "r2"), False, True, frozenset({1, 4}))
    problem = Problem(("r1", "r2"), {"r1": wts, "r2": dataclasses.replace(
        wts, initial=2)}, And(G(F(ap("r1@2")))), collisions=(rule,))
    (found,) = first_conflicts(problem, problem.collisions, [(1, 2), (2, 1)])
    narrow = dataclasses.replace(problem, collisions=(found,))
    assert collision(narrow, (1, 2), (2, 1)) is not None
    assert collision(narrow, (1, 4), (4, 1)) is None
    assert collision(problem, (1, 4), (4, 1)) is None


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
    assert out.stats["collision_conflicts_enforced"] == 0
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
