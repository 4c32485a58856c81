"""The explicit engine: hand-checked cases, the paper case, the bundled specs,
and random problems against the independent solvers of ``tests/bruteforce.py``."""

from __future__ import annotations

import math
import random
from pathlib import Path

import bruteforce as bf
import pytest
from hypothesis import given, settings
from problems import random_problem, tiny_problem, tiny_problems
from profiles import examples

import ltlsym
from ltlsym.api import objective
from ltlsym.automata.nba import NBA, Cube, Edge, Guard
from ltlsym.explicit import engine
from ltlsym.ltl.syntax import And, F, G, Not, U, ap
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.wts import Group, Problem
from ltlsym.plan import verify

SPECS = sorted(Path(__file__).resolve().parent.parent.glob("specs/*.yaml"))


def close(a, b) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def gf_nba(name: str) -> NBA:
    """A hand-made two-state NBA for ``G F name``: state 1 (accepting) = just saw it."""
    yes, no = Guard((Cube(frozenset({name})),)), Guard((Cube(neg=frozenset({name})),))
    edges = (Edge(0, no, 0), Edge(0, yes, 1), Edge(1, no, 0), Edge(1, yes, 1))
    return NBA((name,), 2, frozenset({0}), frozenset({1}), edges)


def line(costs=(5, 1), stay=False) -> Problem:
    """One robot on ``1 -> 2 <-> 3`` (1 -> 2 one-way); task ``G F r@3``."""
    wts = graph_wts([1, 2, 3], [[1, 2, costs[0]], [2, 3, costs[1]], [3, 2, costs[1]]],
                    start=1, directed=True, stay=stay)
    return Problem(("r",), {"r": wts}, G(F(ap("r@3"))), name="line")


def test_cycle_entered_before_the_accepting_state():
    # enter at 2 (d = 5), cycle 2 -> 3 -> 2: J = 5 + 2; entering at 3 costs 6 + 2
    problem = line()
    out = engine.solve(problem, gf_nba("r@3"), alpha=1)
    assert out.plan.prefix == ((1,),)
    assert out.plan.suffix == ((2,), (3,))
    assert (out.plan.prefix_cost, out.plan.suffix_cost) == (5, 2)
    verify(problem, out.plan)


def test_alpha_weights_the_suffix():
    # stays cost 1: either enter at 2 (d = 1) and cycle 2 -> 3 -> 2 (6),
    # or walk to 3 (d = 4) and stay there (1)
    problem = line(costs=(1, 3), stay=True)
    for alpha, want in ((1, 4 + 1), (0.5, 1 + 0.5 * 6), (10, 4 + 10)):
        out = engine.solve(problem, gf_nba("r@3"), alpha=alpha)
        assert close(out.plan.cost(alpha), want)
        verify(problem, out.plan)


def test_alpha_zero_takes_the_cheapest_entry():
    out = engine.solve(line(), gf_nba("r@3"), alpha=0)
    assert out.plan.prefix_cost == 5 and out.plan.cost(0) == 5
    verify(line(), out.plan)


def test_zero_cost_moves():
    problem = line(costs=(0, 0))
    out = engine.solve(problem, gf_nba("r@3"), alpha=1)
    assert out.plan.cost(1) == 0
    verify(problem, out.plan)


def test_zero_cost_plateau_is_walked_depth_first():
    # every move and stay is free, so every bound is 0: breadth first the
    # cycle search popped 18,924 entries of the plateau before closing one
    wts = grid_wts(6, 6, 2, move_cost=0)
    problem = Problem(("r1", "r2"), {"r1": wts, "r2": wts},
                      F(And(ap("r2@10"), F(ap("r2@7")))),
                      groups=(Group(("r2", "r1"), (6, 7)),), name="plateau")
    out = ltlsym.solve(problem, engine="explicit", prune=False)
    assert out.cost == 0 and out.stats["search_frozen"] == "mark 0"
    assert out.stats["search_pops"] <= 50
    verify(problem, out.plan)


def test_ties_on_j_are_settled_by_a_bound_on_the_whole_cycle():
    # every move and stay costs 3, so many lassos tie on J = 21; ordered by the
    # cycle walked so far alone, the search popped 1,416 entries to prove that
    # none of them has a cycle cheaper than 30
    grid = {r: grid_wts(3, 4, s, moves=8, move_cost=3)
            for r, s in (("r1", 5), ("r2", 8))}
    task = And(G(Not(ap("r2@10"))), G(Not(ap("r1@8"))), U(Not(ap("r2@11")), ap("r2@1")))
    problem = Problem(("r1", "r2"), grid, task, groups=(Group(("r2", "r1"), (3,)),),
                      alpha=0.5, name="ties")
    out = ltlsym.solve(problem, engine="explicit", prune=False)
    assert (out.cost, out.plan.suffix_cost) == (21, 30)
    assert out.stats["search_pops"] <= 1300
    verify(problem, out.plan)


def test_lasso_at_the_initial_state():
    wts = graph_wts([1, 2], [[1, 2, 1]], start=1, stay_cost=1)
    problem = Problem(("r",), {"r": wts}, G(F(ap("r@1"))))
    out = engine.solve(problem, gf_nba("r@1"), alpha=1)
    assert out.plan.prefix == () and out.plan.suffix == ((1,),)
    assert out.plan.cost(1) == 1


def test_no_accepting_lasso_gives_no_plan_and_sizes():
    out = engine.solve(line(), gf_nba("r@1"), alpha=1)  # 1 is never revisited
    assert out.plan is None
    assert out.stats["reachable_states"] == 3  # (1, acc), (2, 0), (3, 0)
    assert out.stats["reachable_edges"] == 3
    assert out.stats["fair_sccs"] == 0
    assert {"seconds_product", "seconds_scc", "seconds_search"} <= set(out.stats)


def test_two_robots_must_meet():
    # a: 1 <-> 2, b: 3 <-> 2 (shared region 2); meet at 2 infinitely often
    wa = graph_wts([1, 2], [[1, 2, 1]], start=1, stay_cost=1)
    wb = graph_wts([2, 3], [[3, 2, 2]], start=3, stay_cost=1)
    task = G(F(ap("a@2") & ap("b@2")))
    problem = Problem(("a", "b"), {"a": wa, "b": wb}, task)
    nba = ltlsym.translate(task)
    out = engine.solve(problem, nba, alpha=1)
    # one joint step (1 + 2) into (2, 2), then both stay: 1 + 1 per turn
    assert (out.plan.prefix_cost, out.plan.suffix_cost) == (3, 2)
    verify(problem, out.plan)


PAPER_NBA = (Path(__file__).parent.parent / "specs" / "paper-nba.hoa").read_text()
"""A 5-state automaton for formula (3) & phi_com (an earlier ltlsym translation),
fixed here so that product sizes do not move with the translator."""


@pytest.fixture(scope="module")
def paper():
    return ltlsym.load_spec(SPECS[0].with_name("paper.yaml"))


def test_paper_case_fixed_automaton_product_size(paper):
    """The product with the fixed 5-state automaton has 42,571 reachable
    states (53,240 is the nominal size 22^3 x 5); its optimum (whole
    automaton, symbolic engine, 27 and 135) is checked in test_optimality."""
    nba = ltlsym.read_hoa(PAPER_NBA)
    ok, reachable = engine.nonempty(paper, nba)
    assert ok and reachable == 42571
    assert paper.nominal_regions * nba.num_states == 53240


@pytest.mark.parametrize("alpha, cost", [(1, 27), (10, 135), (0.5, 21), (0, 0)])
def test_paper_case(paper, alpha, cost):
    """prefix 15 + alpha x suffix 12 for alpha >= 1; with alpha 0.5 a longer
    prefix and a cheaper cycle win; with alpha 0 a free prefix and any cycle."""
    out = engine.solve(paper, objective(paper), alpha=alpha)
    assert close(out.plan.cost(alpha), cost)
    verify(paper, out.plan)


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_every_spec_solves_verifies_and_meets_its_expect(path):
    problem = ltlsym.load_spec(path)
    result = ltlsym.solve(problem, engine="explicit", prune=False)
    assert problem.expect is not None
    if result.plan is not None:
        verify(problem, result.plan)
    assert result.satisfiable == problem.expect.satisfiable
    if problem.expect.cost is not None:
        assert close(result.cost, problem.expect.cost)


@settings(max_examples=examples(40))
@given(tiny_problems())
def test_random_tiny_problems_beat_or_match_the_one_turn_product(problem):
    """The whole automaton and the split objective give one optimum, never
    above the textbook one-turn product optimum (one Dijkstra per accepting
    state), which has a plan exactly when one exists."""
    nba = ltlsym.translate(problem.formula)
    alpha = problem.alpha
    out = engine.solve(problem, nba, alpha=alpha)
    split = engine.solve(problem, objective(problem), alpha=alpha)
    ref = bf.product_optimum_by_accepting(problem, nba, alpha)
    assert (out.plan is None) == (ref is None) == (split.plan is None)
    if ref is None:
        return
    verify(problem, out.plan)
    assert close(out.plan.cost(alpha), split.plan.cost(alpha))
    assert out.plan.cost(alpha) <= ref + 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_random_problems_beat_or_match_the_per_entry_solver(seed):
    rng = random.Random(seed)
    problem = tiny_problem(rng, max_product=24)
    nba = ltlsym.translate(problem.formula)
    out = engine.solve(problem, nba, alpha=problem.alpha)
    ref = bf.product_optimum(problem, nba, problem.alpha)
    assert (out.plan is None) == (ref is None)
    if ref is not None:
        assert out.plan.cost(problem.alpha) <= ref + 1e-9


def _bounds(problem) -> tuple[int, int]:
    """Prefix and cycle bounds that keep the lasso enumeration small."""
    branching = max(sum(1 for _ in bf.joint_post(problem, s))
                    for s in [problem.initial])
    length = 2
    while branching ** (length + 1) <= 4000 and length < 6:
        length += 1
    return length // 2, length - length // 2


@pytest.mark.parametrize("seed", range(30))
def test_bounded_lassos_are_never_cheaper(seed):
    rng = random.Random(1000 + seed)
    problem = tiny_problem(rng)
    alpha = problem.alpha
    out = engine.solve(problem, objective(problem), alpha=alpha)
    P, C = _bounds(problem)
    if out.plan is not None:
        verify(problem, out.plan)
        J = out.plan.cost(alpha)
        found = bf.cheapest_lasso(problem, alpha, P, C, budget=J + 1e-9)
        assert found is None or found[0] >= J - 1e-9 * max(1, J)
        if len(out.plan.prefix) <= P and len(out.plan.suffix) <= C:
            assert found is not None and close(found[0], J)
    else:
        # no plan: then no bounded lasso satisfies phi at all
        assert bf.cheapest_lasso(problem, alpha, P, C) is None


@pytest.mark.parametrize("seed", range(8))
def test_random_small_problems_give_verified_plans(seed):
    problem = random_problem(random.Random(2000 + seed), max_robots=3, max_regions=12)
    result = ltlsym.solve(problem, engine="explicit", prune=False)
    assert result.satisfiable is not None
    if result.plan is not None:
        verify(problem, result.plan)
        assert result.stats["reachable_states"] <= result.stats["product_states"]


def test_more_than_64_propositions():
    """Letters span two 64-bit words: the guard reads proposition 70."""
    wts = graph_wts(list(range(1, 71)), [[k, k + 1, 1] for k in range(1, 70)],
                    start=68, stay=False)
    problem = Problem(("r",), {"r": wts}, G(F(ap("r@70"))))
    aps = tuple(f"r@{k}" for k in range(1, 71))
    small = gf_nba("r@70")
    nba = NBA(aps, 2, small.initial, small.accepting, small.edges)
    out = engine.solve(problem, nba, alpha=1)
    # 68 -> 69 -> 70, then 70 <-> 69 (enter at 69: d = 1, cycle 2)
    assert (out.plan.prefix_cost, out.plan.suffix_cost) == (1, 2)
    verify(problem, out.plan)


def test_resource_limit_is_raised_and_reported():
    from ltlsym.errors import ResourceLimit
    from ltlsym.limits import Limits

    problem = ltlsym.load_spec(SPECS[0].with_name("paper.yaml"))
    nba = ltlsym.translate(problem.formula)
    with pytest.raises(ResourceLimit):
        engine.solve(problem, nba, alpha=1, limits=Limits(timeout=0))
    result = ltlsym.solve(problem, engine="explicit", prune=False, timeout=1e-6,
                          nba=nba)
    assert result.status == "resource limit" and result.satisfiable is None


@pytest.mark.parametrize("seed", range(4))
def test_random_larger_problems_beat_or_match_the_textbook_solver(seed):
    problem = random_problem(random.Random(5000 + seed), max_product=300)
    nba = ltlsym.translate(problem.formula)
    out = engine.solve(problem, objective(problem), alpha=problem.alpha)
    ref = bf.product_optimum_by_accepting(problem, nba, problem.alpha)
    assert (out.plan is None) == (ref is None)
    if ref is not None:
        verify(problem, out.plan)
        assert out.plan.cost(problem.alpha) <= ref + 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_product_matches_a_dictionary_product(seed):
    """The numpy product (CSR) has exactly the states and weighted edges of a
    plain-dictionary product built from ``wts.post`` and ``nba.post``."""
    from ltlsym.explicit.product import build_product

    problem = tiny_problem(random.Random(3000 + seed))
    nba = ltlsym.translate(problem.formula)
    prod = build_product(problem, nba)
    states = [(prod.joint(p), int(prod.q[p])) for p in range(prod.num_states)]
    edges = {(states[s], states[int(t)], float(c))
             for s in range(prod.num_states)
             for t, c in zip(prod.succ[prod.indptr[s]:prod.indptr[s + 1]],
                             prod.cost[prod.indptr[s]:prod.indptr[s + 1]], strict=True)}
    succ, init = bf.product_graph(problem, nba)
    assert set(states) == set(succ)
    assert sorted(states[p] for p in prod.initial) == sorted(init)
    assert edges == {(s, t, float(c)) for s, out in succ.items() for t, c in out}
    assert len(edges) == prod.num_edges
    assert all(prod.accepting[p] == (states[p][1] in nba.accepting)
               for p in range(prod.num_states))
