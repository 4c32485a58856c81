"""Plan verification (independent of the engines) and the plan JSON."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from ltlsym.errors import VerificationError
from ltlsym.ltl.syntax import F, G, Not, U, ap
from ltlsym.model.builders import graph_wts
from ltlsym.model.wts import Group, Problem
from ltlsym.plan import Plan, Result, verify


@pytest.fixture
def problem():
    """Two robots on a path 1 - 2 - 3 (moves cost 2, stays 1); b must reach 3
    before a does, both must meet at 2 infinitely often."""
    edges = [[1, 2, 2], [2, 3, 2]]
    wa = graph_wts([1, 2, 3], edges, start=1, stay_cost=1)
    wb = graph_wts([1, 2, 3], edges, start=2, stay_cost=1)
    task = U(Not(ap("a@3")), ap("b@3")) & G(F(ap("a@3")))
    return Problem(("a", "b"), {"a": wa, "b": wb}, task,
                   groups=(Group(("a", "b"), (2,)),))


@pytest.fixture
def plan():
    # b: 2 -> 3 (a stays), then both 2, a to 3 and back: the cycle
    return Plan(("a", "b"), prefix=((1, 2), (1, 3)),
                suffix=((2, 2), (3, 2)), prefix_cost=1 + 2 + 2 + 2,
                suffix_cost=(2 + 1) + (2 + 1))


def test_a_good_plan_verifies(problem, plan):
    verify(problem, plan)


def test_empty_prefix_starts_at_the_suffix():
    wts = graph_wts([1, 2], [[1, 2, 1]], start=1, stay_cost=1)
    p = Problem(("r",), {"r": wts}, G(F(ap("r@1"))))
    verify(p, Plan(("r",), (), ((1,),), 0, 1))
    with pytest.raises(VerificationError, match="starts at"):
        verify(p, Plan(("r",), (), ((2,),), 0, 1))


def test_a_step_that_is_not_a_move(problem, plan):
    bad = replace(plan, prefix=((1, 2), (3, 3)))  # a jumps 1 -> 3
    with pytest.raises(VerificationError, match="a has no move 1 -> 3"):
        verify(problem, bad)


def test_the_closing_step_must_be_a_move(problem):
    wide = Plan(("a", "b"), ((1, 2), (1, 3), (2, 2)), ((3, 2), (2, 2), (1, 2)),
                0, 0)  # (1, 2) -> (3, 2) closes the cycle: a cannot jump
    with pytest.raises(VerificationError, match="suffix step 2"):
        verify(problem, wide)


def test_a_wrong_prefix_cost(problem, plan):
    with pytest.raises(VerificationError, match="prefix_cost is 6, but its moves add "
                                                "up to 7"):
        verify(problem, replace(plan, prefix_cost=6))


def test_a_wrong_suffix_cost(problem, plan):
    with pytest.raises(VerificationError, match="suffix_cost"):
        verify(problem, replace(plan, suffix_cost=5.5))


def test_costs_are_compared_with_a_tolerance(problem, plan):
    verify(problem, replace(plan, suffix_cost=6 + 1e-12))


def test_a_lasso_violating_phi(problem):
    # b never reaches 3: !a@3 U b@3 fails (the rest holds)
    bad = Plan(("a", "b"), ((1, 2), (2, 2)), ((3, 2), (2, 2)), 3 + 3, 3 + 3)
    with pytest.raises(VerificationError, match="phi does not hold"):
        verify(problem, bad)


def test_a_lasso_that_never_meets(problem):
    # b reaches 3 and stays; a cycles 2 - 3: a@2 & b@2 never again
    bad = Plan(("a", "b"), ((1, 2), (1, 3)), ((2, 3), (3, 3)), 1 + 2 + 2 + 1, 6)
    with pytest.raises(VerificationError, match="phi does not hold"):
        verify(problem, bad)


def test_unknown_regions_and_shapes(problem, plan):
    with pytest.raises(VerificationError, match="not a region of b"):
        verify(problem, replace(plan, suffix=((2, 2), (3, 9))))
    with pytest.raises(VerificationError, match="2 robots"):
        verify(problem, replace(plan, suffix=((2,),)))
    with pytest.raises(VerificationError, match="empty"):
        verify(problem, replace(plan, suffix=()))
    with pytest.raises(VerificationError, match="robots"):
        verify(problem, replace(plan, robots=("b", "a")))


def test_plan_json_follows_design_section_4(plan):
    result = Result("demo", True, "explicit", False, 10.0, plan,
                    {"nba_states": 3, "product_states": 27, "seconds": 0.5})
    data = json.loads(result.to_json())
    assert data["spec"] == "demo" and data["satisfiable"] is True
    assert data["alpha"] == 10 and isinstance(data["alpha"], int)
    assert data["cost"] == 7 + 10 * 6
    assert (data["prefix_cost"], data["suffix_cost"]) == (7, 6)
    assert data["robots"] == ["a", "b"]
    assert data["prefix"] == [{"a": 1, "b": 2}, {"a": 1, "b": 3}]
    assert data["suffix"][0] == {"a": 2, "b": 2}
    assert data["optimal_over"] == "full model" and data["pruned"] is False
    assert data["stats"]["product_states"] == 27


def test_plan_json_of_numpy_stats(plan):
    import numpy as np

    result = Result("demo", True, "explicit", False, 1, plan,
                    {"reachable_states": np.int64(5), "seconds": np.float64(0.25)})
    data = json.loads(result.to_json())
    assert data["stats"] == {"reachable_states": 5, "seconds": 0.25}


# --- lower bound and gap (docs/semantics.md, "Certified, not only exact") -------

def test_a_plan_without_a_bound_is_proven_optimal(plan):
    result = Result("s", True, "symbolic", False, 1, plan)
    assert result.lower_bound == result.cost == plan.cost(1)
    assert result.gap == 0
    data = json.loads(result.to_json())
    assert data["lower_bound"] == data["cost"] and data["gap"] == 0


def test_a_bound_below_the_cost_gives_the_relative_gap(plan):
    result = Result("s", True, "symbolic", False, 2, plan, bound=10)
    cost = plan.prefix_cost + 2 * plan.suffix_cost
    assert result.lower_bound == 10
    assert result.gap == pytest.approx((cost - 10) / cost)
    assert json.loads(result.to_json())["gap"] == pytest.approx((cost - 10) / cost)


def test_no_plan_has_neither_bound_nor_gap():
    data = Result("s", False, "explicit", False, 1, None).to_dict()
    assert data["lower_bound"] is None and data["gap"] is None


@pytest.mark.parametrize("bound", [float("nan"), float("inf"), -1.0, 100.0])
def test_a_claimed_bound_above_the_cost_or_not_finite_is_refused(bound):
    from ltlsym.plan import verify_bound

    with pytest.raises(VerificationError, match="lower bound"):
        verify_bound(99.0, bound)
    verify_bound(99.0, 99.0 - 1e-12)
    verify_bound(99.0, None)


def test_solve_refuses_an_engine_whose_bound_is_above_its_plan(problem, monkeypatch):
    import ltlsym
    from ltlsym.explicit import engine as explicit
    from ltlsym.plan import Outcome

    real = explicit.solve

    def overclaiming(*args, **kwargs):
        out = real(*args, **kwargs)
        return Outcome(out.plan, out.stats, out.plan.cost(kwargs["alpha"]) + 1)

    monkeypatch.setattr(explicit, "solve", overclaiming)
    with pytest.raises(VerificationError, match="above the plan's cost"):
        ltlsym.solve(problem, engine="explicit", prune=False)
