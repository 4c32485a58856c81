"""Collision avoidance (docs/spec-format.md, ``collisions``): the engines keep
the vertex rules as an invariant and the swap rules as a constraint on steps,
and agree; the same rules written by hand in the task (through the automaton)
give the same optimum; the verifier refuses a plan that puts two robots in one
region or swaps them along an edge."""

from __future__ import annotations

import dataclasses
import itertools
import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem
from profiles import examples

import ltlsym
from ltlsym.api import objective
from ltlsym.engines import engine_module, engine_names
from ltlsym.explicit.product import ap_bits, robot_moves, swap_filter
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And, G, Not, X, ap
from ltlsym.model.collisions import (
    Collisions,
    collision,
    constraints,
    step_allowed,
    vertex_invariant,
)
from ltlsym.plan import Plan, VerificationError, verify


def with_rule(problem, exempt=frozenset(), swap=False):
    rule = Collisions(problem.robots, True, swap, frozenset(exempt))
    return dataclasses.replace(problem, collisions=(rule,))


def solve_all(problem, target=None):
    """The plan of every exact registered engine that searches (the collision hook
    is theirs to apply); they agree, and every plan verifies."""
    target = objective(problem) if target is None else target
    outs = [engine_module(name).solve(problem, target, alpha=problem.alpha,
                                      limits=Limits())
            for name in engine_names(delegates=False, exact=True)]
    first = outs[0].plan
    for out in outs:
        assert (out.plan is None) == (first is None)
        if out.plan is not None:
            verify(problem, out.plan)
            assert math.isclose(out.plan.cost(problem.alpha), first.cost(problem.alpha),
                                rel_tol=1e-9, abs_tol=1e-9)
    return first


@settings(max_examples=examples(40))
@given(seed=st.integers(0, 10**6))
def test_vertex_rules_kept_by_the_engines_equal_the_rules_in_the_task(seed):
    """Two or three robots that must not share a region (the start may not
    be shared either): the optimum with the rule equals the optimum without
    it of ``phi & G !(i@q & j@q) & ...`` written out, and it is never below
    the optimum without any rule."""
    problem = random_problem(random.Random(seed), min_robots=2, max_robots=3,
                             max_regions=5, max_product=60)
    if len(set(problem.initial)) < len(problem.initial):
        return  # robots that start together break a vertex rule at once
    ruled = with_rule(problem)
    by_hand = And(problem.task, G(vertex_invariant(ruled)))
    kept_equals_written(ruled, dataclasses.replace(problem, task=by_hand), problem)


def kept_equals_written(ruled, by_hand, looser):
    """The optimum with the rules kept by the engines equals the optimum with
    them written in the task, and is never below that of ``looser``."""
    plan, ref = solve_all(ruled), solve_all(by_hand)
    assert (plan is None) == (ref is None)
    free = solve_all(looser)
    alpha = ruled.alpha
    if plan is not None:
        assert math.isclose(plan.cost(alpha), ref.cost(alpha), rel_tol=1e-9,
                            abs_tol=1e-9)
        assert plan.cost(alpha) >= free.cost(alpha) - 1e-9


SPEC = """
workspace:
  grid: {rows: 3, cols: 3}
robots:
  a: {start: 1}
  b: {start: 9}
groups:
  - robots: [a, b]
    meet_at: [5]
collisions: {vertex: true, swap: SWAP}
task: G F a@9 & G F b@1
"""


def test_the_meeting_region_is_shared_and_no_other(tmp_path):
    path = tmp_path / "coll.yaml"
    path.write_text(SPEC.replace("SWAP", "false"))
    problem = ltlsym.load_spec(path)
    plan = solve_all(problem)
    shared = [j for j in plan.run(2) if j[0] == j[1]]
    assert shared and all(j == (5, 5) for j in shared)


def test_the_verifier_refuses_a_shared_region_and_a_swap(tmp_path):
    path = tmp_path / "coll.yaml"
    path.write_text(SPEC.replace("SWAP", "false"))
    problem = ltlsym.load_spec(path)
    # a and b meet at 5, then both go to 6
    shared = Plan(("a", "b"), ((1, 9), (2, 6)), ((5, 5), (6, 6)), 4, 4)
    with pytest.raises(VerificationError, match="both in 6"):
        verify(problem, shared)
    swapping = dataclasses.replace(problem, collisions=(
        Collisions(("a", "b"), False, True, frozenset({5})),))
    # b comes to 3 beside a at 2, then they trade places, again and again
    swap = Plan(("a", "b"), ((1, 9), (2, 6)), ((2, 3), (3, 2)), 4, 4)
    with pytest.raises(VerificationError, match="swap"):
        verify(swapping, swap)


def swaps_by_hand(problem, exempt=frozenset()):
    """``G !(i@q & j@p & X (i@p & j@q))`` for every edge ``q -> p`` both robots
    can take in opposite directions (not both regions exempt)."""
    parts = []
    for k, i in enumerate(problem.robots):
        for j in problem.robots[k + 1:]:
            wi, wj = problem.wts[i], problem.wts[j]
            for q in wi.regions:
                for p, _ in wi.post(q):
                    if p == q or {p, q} <= exempt or q not in wj.index \
                            or p not in wj.index or wj.cost(p, q) is None:
                        continue
                    parts.append(Not(And(ap(f"{i}@{q}"), ap(f"{j}@{p}"),
                                         X(And(ap(f"{i}@{p}"), ap(f"{j}@{q}"))))))
    return G(And(*parts))


@settings(max_examples=examples(30))
@given(seed=st.integers(0, 10**6))
def test_swap_rules_kept_by_the_engines_equal_the_rules_in_the_task(seed):
    """Two robots that must neither share a region nor trade regions along an
    edge: both engines' optimum with the rule equals the optimum of the task
    with both rules written out (a next-time formula, through the automaton),
    and it is never below the optimum with the vertex rule alone."""
    problem = random_problem(random.Random(seed), min_robots=2, max_robots=2,
                             max_regions=4, max_product=16)
    if len(set(problem.initial)) < len(problem.initial):
        return
    ruled = with_rule(problem, swap=True)
    by_hand = And(problem.task, G(vertex_invariant(ruled)), swaps_by_hand(problem))
    kept_equals_written(ruled, dataclasses.replace(problem, task=by_hand),
                        with_rule(problem))


@settings(max_examples=examples(30))
@given(seed=st.integers(0, 10**6))
def test_the_hook_the_verifier_and_the_explicit_filter_judge_steps_alike(seed):
    """Every joint step of a random team under a swap rule with random exempt
    regions: ``step_allowed`` over the hook's swap pairs, the verifier's
    ``collision`` and the explicit engine's array filter give one answer."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=3, max_regions=4,
                             max_product=64)
    regions = sorted({q for w in problem.wts.values() for q in w.regions}, key=repr)
    exempt = frozenset(q for q in regions if rng.random() < 0.3)
    ruled = dataclasses.replace(problem, collisions=(
        Collisions(problem.robots, False, True, exempt),))
    swaps = constraints(ruled).swaps
    bit, words = ap_bits(ruled.aps)
    moves = tuple(robot_moves(ruled, r, bit, words) for r in ruled.robots)
    ok = swap_filter(swaps, ruled.robots, moves)
    wts = [ruled.wts[r] for r in ruled.robots]
    steps = [(a, b) for a in itertools.product(*(w.regions for w in wts))
             for b in itertools.product(*([p for p, _ in w.post(q)]
                                          for w, q in zip(wts, a, strict=True)))]
    index = [w.index for w in wts]

    def as_arrays(joints):
        return np.array([[ix[q] for ix, q in zip(index, j, strict=True)]
                         for j in joints], dtype=np.int64).T

    arrays = ok(as_arrays([a for a, _ in steps]), as_arrays([b for _, b in steps]))
    for (a, b), by_arrays in zip(steps, arrays, strict=True):
        allowed = step_allowed(swaps, ruled.robots, a, b)
        assert allowed == (collision(ruled, a, b) is None) == bool(by_arrays), (a, b)


CORRIDOR = """
workspace:
  regions: [a, b, c]
  edges: [[a, b], [b, c]]
robots:
  r1: {start: a}
  r2: {start: b}
collisions: {vertex: VERTEX, swap: SWAP}
task: G F r1@b & G F r2@a
"""


@pytest.mark.parametrize("vertex,swap,cost", [
    ("false", "false", 4), ("true", "false", 4), ("true", "true", None)])
def test_two_robots_in_a_corridor(tmp_path, vertex, swap, cost):
    """``r1`` at ``a`` and ``r2`` at ``b`` must each reach the other's start
    infinitely often on the corridor ``a - b - c``: by trading places and
    back (two steps of both robots, cost 4), which a swap rule forbids; a
    vertex rule keeps them in line, so there is no other way round."""
    path = tmp_path / "corridor.yaml"
    path.write_text(CORRIDOR.replace("VERTEX", vertex).replace("SWAP", swap))
    problem = ltlsym.load_spec(path)
    plan = solve_all(problem)
    assert (plan is None) == (cost is None)
    if plan is not None:
        assert plan.cost(1) == cost
