"""The events engine (ltlsym.events): plans verified, bound <= optimum <= cost.

The exact optimum comes from the explicit engine; the events engine must
never claim less than a plan can cost (its bound) nor more than a plan costs
(its plan), and never "no plan".
"""

from __future__ import annotations

import dataclasses
import random

import pytest
from problems import random_problem

import ltlsym
import ltlsym.events as events
from ltlsym.errors import ResourceLimit
from ltlsym.events import bound
from ltlsym.events.search import Search
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.model.builders import graph_wts
from ltlsym.model.costs import slack
from ltlsym.model.wts import Collisions, Problem
from ltlsym.objective import problem_objective
from ltlsym.plan import verify


def optimum(problem: Problem) -> float | None:
    out = explicit.solve(problem, problem_objective(problem), alpha=problem.alpha,
                         limits=Limits())
    return None if out.plan is None else out.plan.cost(problem.alpha)


def bounded(problem: Problem):
    """The events engine's outcome (``None``: it found no plan), checked."""
    try:
        out = events.solve(problem, problem_objective(problem), alpha=problem.alpha,
                           limits=Limits())
    except ResourceLimit:
        return None
    verify(problem, out.plan)
    return out


def check(problem: Problem, out, best: float | None) -> None:
    assert best is not None, "a plan where the exact engine has none"
    cost = out.plan.cost(problem.alpha)
    low = cost if out.lower_bound is None else out.lower_bound
    assert low <= best + slack(best) and best <= cost + slack(cost)


def test_random_problems_bound_optimum_and_cost():
    """On 60 seeded random problems (1-3 robots, integer and real costs):
    every plan verified, bound <= optimum <= cost, and a plan for at least
    four in five of those that have one."""
    feasible = planned = 0
    for seed in range(60):
        problem = random_problem(random.Random(seed), max_robots=3, max_product=600)
        best = optimum(problem)
        out = bounded(problem)
        feasible += best is not None
        if out is not None:
            check(problem, out, best)
            planned += 1
    assert feasible >= 20 and planned >= 0.8 * feasible


def test_random_problems_with_collision_rules():
    """Collision rules hold on the plan (verify checks every state and step,
    the closing one included) and the bound stays below the optimum."""
    planned = feasible = 0
    for seed in range(40):
        base = random_problem(random.Random(1000 + seed), min_robots=2,
                              max_robots=3, max_product=600)
        rule = Collisions(base.robots, True, seed % 2 == 0, frozenset())
        problem = dataclasses.replace(base, collisions=(rule,))
        out, best = bounded(problem), optimum(problem)
        feasible += best is not None
        if out is not None:
            check(problem, out, best)
            planned += 1
    assert feasible >= 5 and planned >= 0.5 * feasible


def corridor(task: str, start=1) -> Problem:
    """A short way 1 - 2 - 4 (cost 1 + 1) and a long one 1 - 3 - 5 - 4 (cost 3
    each); region 2 is labelled ``b`` and 4 ``c``."""
    w = graph_wts([1, 2, 3, 4, 5], [(1, 2, 1), (2, 4, 1), (1, 3, 3), (3, 5, 3),
                                    (5, 4, 3)], start, labels={2: ["b"], 4: ["c"]})
    return Problem(("r",), {"r": w}, parse(task), alpha=1, name=task)


@pytest.mark.parametrize("task", [
    "G !r@b & G F r@c",          # the shortest way crosses a forbidden region
    "!r@b U r@c & G F r@c",      # ... a region where a proposition holds
    "G (r@b -> G r@b) & F r@c",  # ... a region that would trap it
])
def test_a_shortest_path_through_a_labelled_region_is_not_taken(task):
    problem = corridor(task)
    out = bounded(problem)
    assert out is not None
    best = optimum(problem)
    check(problem, out, best)
    assert 2 not in [j[0] for j in out.plan.run()]
    assert out.plan.cost(1) == best  # the long way, at its cost


def test_a_region_on_the_way_that_the_task_needs_is_used():
    problem = corridor("F (r@b & F r@c) & G F r@c")
    out = bounded(problem)
    check(problem, out, optimum(problem))
    assert out.plan.cost(1) == optimum(problem) == 3  # through b, then stays


def test_the_bound_counts_what_only_the_team_forces():
    """``G F (a & b)`` with ``a`` of one robot, ``b`` of the other: each robot
    alone must reach its region and stay (a stay costs 1), so the bound is the
    sum of both; the optimum also pays g's wait for r."""
    w = graph_wts([1, 2, 3], [(1, 2, 2), (2, 3, 5)], 1)
    problem = Problem(("r", "g"), {"r": w, "g": w}, parse("G F (r@3 & g@2)"))
    assert bound.lower_bound(problem, 1.0) == ((2 + 5) + 1 + 2 + 1, 2)
    assert optimum(problem) == 12
    out = bounded(problem)
    check(problem, out, optimum(problem))


def test_the_letter_of_a_configuration_is_computed_once(monkeypatch):
    """Every macro-move from a node starts from its letter: the robots'
    propositions are read once per configuration."""
    w = graph_wts([1, 2, 3], [(1, 2, 2), (2, 3, 5)], 1)
    problem = Problem(("r", "g"), {"r": w, "g": w}, parse("G F (r@3 & g@2)"))
    search = Search(problem, problem_objective(problem), 1.0)
    reads = []
    atoms = search.team.atoms
    monkeypatch.setattr(search.team, "atoms",
                        lambda k, q: reads.append(k) or atoms(k, q))
    x = (w.index[3], w.index[2])
    assert search.letter(x) == {"r@3", "g@2"}
    assert search.letter(x) == {"r@3", "g@2"} and reads == [0, 1]
    assert search.lasso() is not None


def test_a_free_proposition_keeps_its_negation():
    """``p`` stands for the same part wherever it is written, so ``G (p ->
    X !p)`` with ``G F p`` still forces the robot to leave and come back."""
    f = parse("G ((r@2 & g@1) -> X !(r@2 & g@1)) & G F (r@2 & g@1)")
    mine = lambda n: not n.startswith(bound.FREE) and n.startswith("r@")  # noqa: E731
    free = bound.abstract(f, mine)
    assert len([a for a in ltlsym.ltl.syntax.atoms(free) if not mine(a)]) == 1
    w = graph_wts([1, 2, 3], [(1, 2, 2), (2, 3, 5)], 1)
    problem = Problem(("r", "g"), {"r": w, "g": w}, f, alpha=3)
    # alone, r's cheapest lasso turns 1 -> 2 -> 1 (4 a turn) from its start;
    # had p's two places been two propositions, r could sit at 2 forever
    r_alone = bound.robot_bound(problem, "r", 3.0)
    assert 2 < r_alone <= 3 * 4
    check(problem, bounded(problem), optimum(problem))


def test_the_api_plans_on_the_full_model_with_a_gap():
    problem = corridor("G F r@b & G F r@c")
    res = ltlsym.solve(problem, engine="events")
    assert res.status == "ok" and res.engine == "events"
    assert res.optimal_over == "full model"
    assert res.lower_bound is not None and 0 <= res.gap <= 1
    assert res.lower_bound <= optimum(problem) <= res.cost


def test_a_limit_reached_ends_the_search():
    problem = corridor("G F r@b & G F r@c")
    with pytest.raises(ResourceLimit):
        events.solve(problem, problem_objective(problem), alpha=1,
                     limits=Limits(timeout=0))


def ring_team(robots: int, regions: int) -> Problem:
    ids = list(range(1, regions + 1))
    edges = [(a, a % regions + 1) for a in ids]
    wts = {f"r{k}": graph_wts(ids, edges, 1 + k) for k in range(robots)}
    return Problem(tuple(wts), wts, parse("G F (r0@5 & r1@9) & G !r2@4"),
                   name="ring")


def test_auto_hands_a_large_team_on_a_large_graph_to_events():
    from ltlsym import auto

    assert auto.whole_problem(ring_team(19, 400)) is None
    assert auto.whole_problem(ring_team(20, 199)) is None
    problem = ring_team(20, 200)
    assert auto.whole_problem(problem)[0] == "events"
    res = ltlsym.solve(problem)  # the default engine, pruning asked for
    assert res.engine == "events" and res.optimal_over == "full model"
    assert "events: 20 robots" in res.stats["engine_choice"]
    verify(problem, res.plan)
    # 7 steps until r1 is at 9 and a turn of 1, every robot paying 1 a step,
    # moving or staying; the bound counts the named robots alone
    assert res.cost == 20 * (7 + 1) and 0 < res.lower_bound <= res.cost


def test_a_limit_reached_while_polishing_keeps_the_plan(monkeypatch):
    """Once the search holds a plan, a limit reached later returns that plan
    (verified, with the bound summed so far) instead of nothing."""
    problem = corridor("G F r@b & G F r@c")

    def stop(*args):
        raise ResourceLimit("time limit")

    monkeypatch.setattr(events, "straighten", stop)
    out = bounded(problem)
    assert out is not None and out.stats["polish"] == "stopped at the limit"
    check(problem, out, optimum(problem))


@pytest.mark.parametrize("task, alpha", [
    ("X r1@a", 0), ("X X X r1@a", 0.5), ("X r1@a", 3),
])
def test_the_bound_holds_when_the_automaton_settles_late(task, alpha):
    """The automaton's run may reach its cycle turns after the robot's lasso
    does: the bound still stays at or below the optimum."""
    w = graph_wts(["a"], [], "a", stay=True, stay_cost=1)
    problem = Problem(("r1",), {"r1": w}, parse(task), alpha=alpha)
    assert bound.lower_bound(problem, alpha)[0] <= optimum(problem) + 1e-9


def test_the_bound_holds_when_the_cycle_starts_on_the_way():
    """A directed ring s -> m -> a -> b -> m with no stays: the cheapest lasso
    enters its cycle at m, a region of no proposition, between b and a; the
    recurrences are written in the order opposite to the cycle's."""
    w = graph_wts(["s", "m", "a", "b"], [("s", "m", 0), ("m", "a", 1),
                                         ("a", "b", 0), ("b", "m", 1)], "s",
                  directed=True, stay=False)
    for task in ("G F r1@b & G F r1@a", "G F r1@a & G F r1@b"):
        problem = Problem(("r1",), {"r1": w}, parse(task), alpha=1)
        assert optimum(problem) == 2
        assert bound.lower_bound(problem, 1.0)[0] <= 2 + 1e-9
