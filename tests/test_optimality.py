"""Optimal for the robots (docs/semantics.md, docs/optimality.md): no team
lasso satisfying ``phi`` is cheaper than the engines' plan, whatever automaton
``phi`` became; plans are canonical.

The reference is :func:`bruteforce.cheapest_lasso`: every lasso of the team with
at most 4 prefix and 4 cycle joint states, ``phi`` evaluated on its word by the
LTL semantics; no automaton, no product, no one-turn restriction.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import random
import re

import bruteforce as bf
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem, tiny_problems
from profiles import examples

import ltlsym
from ltlsym.api import objective
from ltlsym.automata._gba import build_gba, degeneralize
from ltlsym.automata._guards import algebra
from ltlsym.automata.reduce import prune
from ltlsym.automata.translate import normalize, to_nba
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.ltl.nnf import nnf
from ltlsym.ltl.syntax import atoms
from ltlsym.plan import Plan, VerificationError, canonical, verify
from ltlsym.symbolic import engine as symbolic

BOUND = 4  # joint states of the enumerated prefixes and cycles


def close(a, b) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def both(problem, target, alpha):
    """Both engines' plans for ``target`` (an objective or an automaton);
    they agree, and every plan verifies (so it is canonical)."""
    ex = explicit.solve(problem, target, alpha=alpha, limits=Limits())
    sy = symbolic.solve(problem, target, alpha=alpha, limits=Limits())
    assert (ex.plan is None) == (sy.plan is None)
    for out in (ex, sy):
        if out.plan is not None:
            verify(problem, out.plan)
    if ex.plan is not None:
        assert close(ex.plan.cost(alpha), sy.plan.cost(alpha)), (ex.plan, sy.plan)
    return ex.plan, sy.plan


@settings(max_examples=examples(300))
@given(tiny_problems(max_robots=2, max_regions=5, max_product=25))
def test_no_bounded_team_lasso_is_cheaper(problem):
    alpha = problem.alpha
    plan, _ = both(problem, objective(problem), alpha)
    budget = math.inf if plan is None else plan.cost(alpha) + 1e-9
    found = bf.cheapest_lasso(problem, alpha, BOUND, BOUND, budget=budget)
    if plan is None:
        assert found is None, found  # no plan at all, bounded or not
        return
    J = plan.cost(alpha)
    assert found is None or found[0] >= J - 1e-9, (found, plan)
    if len(plan.prefix) <= BOUND and len(plan.suffix) <= BOUND:
        assert found is not None and close(found[0], J), (found, plan)


def _gba_automata(formula, limit: int = 6):
    """Unreduced generalized automata of ``formula`` degeneralised in every
    order of its acceptance sets (at most ``limit`` orders) and both initial
    levels."""
    aps = atoms(formula)
    tgba = prune(build_gba(normalize(nnf(formula)), algebra(aps)))
    orders = itertools.islice(itertools.permutations(range(tgba.nacc)), limit)
    for order in orders:
        for start in (True, False):
            yield to_nba(degeneralize(tgba, list(order), start), aps)


@settings(max_examples=examples(40))
@given(tiny_problems(max_robots=2, max_regions=5, max_product=25))
def test_the_optimum_does_not_depend_on_the_automaton(problem):
    """ltlsym's split objective, ltlsym's automaton for the whole of ``phi``,
    and unreduced generalized automata degeneralised in other orders: one
    optimum."""
    alpha = problem.alpha
    ref, _ = both(problem, objective(problem), alpha)
    targets = [ltlsym.translate(problem.formula), *_gba_automata(problem.formula)]
    for nba in targets:
        plan, _ = both(problem, nba, alpha)
        assert (plan is None) == (ref is None)
        if ref is not None:
            assert close(plan.cost(alpha), ref.cost(alpha)), (nba.num_states, plan, ref)


def _spot_fixtures():
    """The Spot-format automata of ``tests/test_hoa.py`` with their formulas."""
    import test_hoa

    return test_hoa.FIXTURES


@pytest.mark.parametrize("text, formula, states", _spot_fixtures(),
                         ids=[f for _, f, _ in _spot_fixtures()])
@settings(max_examples=examples(15))
@given(seed=st.integers(0, 10**6))
def test_automata_read_from_hoa_give_the_same_optimum(text, formula, states, seed):
    """Spot's automata (HOA), with their propositions renamed to robot
    propositions of a random problem, give the optimum of ltlsym's own."""
    problem = random_problem(random.Random(seed), max_robots=2, max_product=30)
    r = problem.robots[0]
    places = [str(q) for q in problem.wts[r].regions]
    names = {"a": f"{r}@{places[0]}", "b": f"{r}@{places[-1]}"}
    hoa = text
    for old, new in names.items():
        hoa = hoa.replace(f'"{old}"', f'"{new}"')
    task = ltlsym.parse(re.sub(r"\b[ab]\b", lambda m: names[m.group()], formula))

    problem = dataclasses.replace(problem, task=task, groups=())
    nba = ltlsym.read_hoa(hoa)
    alpha = problem.alpha
    ref, _ = both(problem, objective(problem), alpha)
    plan, _ = both(problem, nba, alpha)
    assert (plan is None) == (ref is None)
    if ref is not None:
        assert close(plan.cost(alpha), ref.cost(alpha))


def test_canonical_lasso_is_the_shortest_prefix_and_the_primitive_cycle():
    a, b, c = ("a",), ("b",), ("c",)
    assert canonical([a, b], [c, b, c, b]) == ([a], [b, c])
    assert canonical([], [a, a, a]) == ([], [a])
    assert canonical([a, b, c], [a, b, c]) == ([], [a, b, c])
    assert canonical([c, a, b], [a, b]) == ([c], [a, b])
    assert canonical([a], [b, a]) == ([], [a, b])


def test_a_plan_that_is_not_canonical_is_refused():
    problem = ltlsym.load_spec(
        __import__("pathlib").Path(__file__).parent.parent / "specs" / "paper.yaml")
    plan = ltlsym.solve(problem, prune=False).plan
    doubled = Plan(plan.robots, plan.prefix, plan.suffix * 2, plan.prefix_cost,
                   2 * plan.suffix_cost)
    with pytest.raises(VerificationError, match="canonical"):
        verify(problem, doubled)
    # the same run with a prefix one step longer: its cycle rotated by one
    first = problem.joint_cost(plan.suffix[0], plan.suffix[1 % len(plan.suffix)])
    longer = Plan(plan.robots, plan.prefix + plan.suffix[:1],
                  plan.suffix[1:] + plan.suffix[:1], plan.prefix_cost + first,
                  plan.suffix_cost)
    with pytest.raises(VerificationError, match="canonical"):
        verify(problem, longer)


@pytest.mark.parametrize("alpha, cost", [(1, 27), (10, 135)])
def test_the_paper_automaton_read_from_hoa_gives_the_paper_optimum(alpha, cost):
    """``specs/paper-nba.hoa``: a 5-state automaton for the whole of the
    paper's formula (a counter over its ``G F`` conjuncts), read from HOA,
    solved as it is (symbolic engine): the optimum of the split objective."""
    root = __import__("pathlib").Path(__file__).parent.parent / "specs"
    problem = ltlsym.load_spec(root / "paper.yaml")
    nba = ltlsym.read_hoa((root / "paper-nba.hoa").read_text())
    out = symbolic.solve(problem, nba, alpha=alpha, limits=Limits())
    verify(problem, out.plan)
    assert close(out.plan.cost(alpha), cost)
    split = symbolic.solve(problem, objective(problem), alpha=alpha, limits=Limits())
    assert close(split.plan.cost(alpha), cost)


def test_a_cycle_through_its_entry_twice():
    """``F (r1@2 & F r1@4) & F (r1@1 & F r1@base)``, alpha 1/4: the optimum
    starts on its cycle 2 -> 3 -> 4 -> 2 -> 1, which passes its first state
    twice (a search that stops a cycle where it comes back to its first state
    finds only 1 + 1/4 x 1.5 = 1.375)."""
    problem = random_problem(random.Random(79), max_robots=2, max_regions=5)
    ex, sy = both(problem, objective(problem), problem.alpha)
    assert close(ex.cost(problem.alpha), 0.625), ex
    found = bf.cheapest_lasso(problem, problem.alpha, 3, 5)
    assert found is not None and close(found[0], 0.625)


@settings(max_examples=examples(40))
@given(tiny_problems(max_robots=2, max_regions=5, max_product=25), st.data())
def test_invariants_out_of_the_automaton_give_the_optimum_through_it(problem, data):
    """``phi & G !r@q``: the engines drop the joint states where ``r`` is at
    ``q`` (the invariant) instead of reading ``G !r@q`` through the automaton
    of the whole formula; one optimum, both engines."""
    r = data.draw(st.sampled_from(problem.robots))
    q = data.draw(st.sampled_from([x for x in problem.wts[r].regions
                                   if x != problem.wts[r].initial] or [None]))
    if q is None:
        return
    from ltlsym.ltl.syntax import G, Not, ap

    task = problem.task & G(Not(ap(f"{r}@{q}")))
    problem = dataclasses.replace(problem, task=task)
    split = objective(problem)
    assert split.invariant is not ltlsym.parse("true")
    ref, _ = both(problem, split, problem.alpha)
    plan, _ = both(problem, ltlsym.translate(problem.formula), problem.alpha)
    assert (plan is None) == (ref is None)
    if ref is not None:
        assert close(plan.cost(problem.alpha), ref.cost(problem.alpha))


def _split_and_one_way(problem):
    """The symbolic engine with its cycle search split at the frozen state
    and without; both verify and cost the same; which method ran."""
    alpha = problem.alpha
    obj = objective(problem)
    split = symbolic.solve(problem, obj, alpha=alpha, limits=Limits())
    one_way = symbolic.solve(problem, obj, alpha=alpha, limits=Limits(), split=False)
    assert (split.plan is None) == (one_way.plan is None)
    if split.plan is not None:
        verify(problem, split.plan)
        assert close(split.plan.cost(alpha), one_way.plan.cost(alpha)), (
            split.plan, one_way.plan)
    assert one_way.stats.get("cycle_method") != "meet"
    return split


@settings(max_examples=examples(150))
@given(tiny_problems(max_robots=2, max_regions=5, max_product=25, recurrence=True))
def test_the_split_cycle_search_is_exact(problem):
    """Recurrence-only tasks (no automaton left): the two half-searches that
    meet give the optimum of the one-way search, of the explicit engine and
    of the bounded team lassos."""
    alpha = problem.alpha
    split = _split_and_one_way(problem)
    ex, _ = both(problem, objective(problem), alpha)
    budget = math.inf if ex is None else ex.cost(alpha) + 1e-9
    found = bf.cheapest_lasso(problem, alpha, BOUND, BOUND, budget=budget)
    assert (found is None) or ex is not None and found[0] >= ex.cost(alpha) - 1e-9
    if split.plan is not None:
        assert close(split.plan.cost(alpha), ex.cost(alpha))


def test_the_split_search_runs_where_it_applies():
    """Seeded recurrence tasks: the split search is the one that ran on
    most of them (alpha > 0 and a required mark), and agrees each time."""
    ran = 0
    for seed in range(60):
        problem = random_problem(random.Random(seed), max_robots=2, max_regions=5,
                                 max_product=25, recurrence=True)
        out = _split_and_one_way(problem)
        ran += out.stats.get("cycle_method") == "meet"
    assert ran >= 20, ran


def _teams_on_a_grid(seed: int):
    """Three robots on a 3x3 grid with an obstacle (moves reversible at equal
    cost), each ``G F`` its own target, teams ``{r0, r1}`` and ``{r1, r2}``
    each meeting at one of two regions of their own."""
    from ltlsym.ltl.syntax import And, F, G, ap
    from ltlsym.model.builders import grid_wts, with_initial
    from ltlsym.model.wts import Group, Problem

    rng = random.Random(seed)
    free = [c for c in range(1, 10) if c != 5]
    base = grid_wts(3, 3, 1, obstacles=[5], stay_cost=rng.choice([1, 2]))
    names = ("r0", "r1", "r2")
    wts = {r: with_initial(base, rng.choice(free)) for r in names}
    task = And(*(G(F(ap(f"{r}@{rng.choice(free)}"))) for r in names))
    groups = (Group(("r0", "r1"), tuple(rng.sample(free, 2))),
              Group(("r1", "r2"), tuple(rng.sample(free, 2))))
    return Problem(names, wts, task, groups=groups, alpha=rng.choice([1, 2]))


@pytest.mark.parametrize("seed", range(4))
def test_the_mirrored_halves_give_the_optimum(seed):
    """Reversible moves: the backward half is the forward one (computed
    once), and the meeting is the optimum of the one-way search and of the
    explicit engine, with and without a cost bound."""
    problem = _teams_on_a_grid(seed)
    split = _split_and_one_way(problem)
    assert split.stats.get("cycle_mirrored") is True
    ex = explicit.solve(problem, objective(problem), alpha=problem.alpha,
                        limits=Limits())
    assert close(split.plan.cost(problem.alpha), ex.plan.cost(problem.alpha))
    bounded = symbolic.solve(problem, objective(problem), alpha=problem.alpha,
                             limits=Limits(), cost_bound=ex.plan.cost(problem.alpha))
    assert bounded.stats.get("cycle_bounded") and bounded.stats["cycle_mirrored"]
    verify(problem, bounded.plan)
    assert close(bounded.plan.cost(problem.alpha), ex.plan.cost(problem.alpha))


def test_one_way_moves_keep_two_halves():
    """A move without its reverse: the backward half is searched on its own."""
    from ltlsym.symbolic.halves import reversible

    problem = _teams_on_a_grid(0)
    assert reversible(problem)
    wts = problem.wts["r0"]
    oneway = dataclasses.replace(wts, moves=tuple(
        m for m in wts.moves if (m[0], m[1]) != (1, 2)))
    assert not reversible(dataclasses.replace(problem, wts={**problem.wts,
                                                            "r0": oneway}))
