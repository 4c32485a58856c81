"""Collision avoidance (docs/spec-format.md, ``collisions``): the engines keep
the vertex rules as an invariant and agree; the same rules written by hand in
the task (through the automaton) give the same optimum; the verifier refuses
a plan that puts two robots in one region or swaps them along an edge; a swap
rule, which the engines do not keep yet, is refused, not ignored."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem
from profiles import examples

import ltlsym
from ltlsym.api import objective
from ltlsym.errors import InputError
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And
from ltlsym.model.wts import Collisions, vertex_invariant
from ltlsym.plan import Plan, VerificationError, verify
from ltlsym.symbolic import engine as symbolic


def with_rule(problem, exempt=frozenset(), swap=False):
    rule = Collisions(problem.robots, True, swap, frozenset(exempt))
    return dataclasses.replace(problem, collisions=(rule,))


def solve_both(problem, target=None):
    target = objective(problem) if target is None else target
    ex = explicit.solve(problem, target, alpha=problem.alpha, limits=Limits())
    sy = symbolic.solve(problem, target, alpha=problem.alpha, limits=Limits())
    assert (ex.plan is None) == (sy.plan is None)
    for out in (ex, sy):
        if out.plan is not None:
            verify(problem, out.plan)
    if ex.plan is not None:
        assert math.isclose(ex.plan.cost(problem.alpha), sy.plan.cost(problem.alpha),
                            rel_tol=1e-9, abs_tol=1e-9)
    return ex.plan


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
    plan = solve_both(ruled)
    by_hand = dataclasses.replace(problem, task=And(problem.task,
                                                    ltlsym.ltl.syntax.G(
                                                        vertex_invariant(ruled))))
    ref = solve_both(by_hand)
    assert (plan is None) == (ref is None)
    free = solve_both(problem)
    if plan is not None:
        assert math.isclose(plan.cost(problem.alpha), ref.cost(problem.alpha),
                            rel_tol=1e-9, abs_tol=1e-9)
        assert plan.cost(problem.alpha) >= free.cost(problem.alpha) - 1e-9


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
    plan = solve_both(problem)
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


def test_a_swap_rule_is_refused_not_ignored(tmp_path):
    path = tmp_path / "coll.yaml"
    path.write_text(SPEC.replace("SWAP", "true"))
    problem = ltlsym.load_spec(path)
    with pytest.raises(InputError, match="swap avoidance is not enforced"):
        ltlsym.solve(problem)
    with pytest.raises(InputError, match="swap"):
        explicit.solve(problem, objective(problem), alpha=1, limits=Limits())
    from ltlsym.cli import main

    assert main(["plan", str(path)]) == 2
