"""Conflict-based search on one word (ltlsym.cbs): conflicts on the prefix,
the cycle and its closing step are found; its plans keep every rule and
satisfy phi; a plan at the relaxation's optimum is returned as optimal, equal
to the optimum of the rules enforced from the start (and to a brute-force
search that enforces the rules itself)."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest
from bruteforce import lassos
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import random_problem
from profiles import examples
from test_lazy import ruled

from ltlsym import lazy
from ltlsym.api import objective
from ltlsym.cbs import (
    Repair,
    Shape,
    Walker,
    conflict_free,
    conflicts,
    crowd_of,
    observations,
    pair_rules,
    polarity,
)
from ltlsym.engines import engine_module
from ltlsym.errors import ResourceLimit
from ltlsym.lazy import LazyCollisions
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.ltl.syntax import And, F, G, ap
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.collisions import Collisions, collision
from ltlsym.model.wts import Problem
from ltlsym.plan import Plan, verify
from ltlsym.quantize import CostGrid


def test_polarity_splits_the_atoms_by_sign_in_negation_normal_form():
    pos, neg = polarity(parse("G F a & !(b U c) & (d -> X d) & G !e"))
    assert pos == {"a"}
    assert neg == {"b", "c", "e"}  # !(b U c) is !b R !c


def ring_pair() -> Problem:
    """Two robots on a directed 3-ring a -> b -> c -> a with stays."""
    moves = [("a", "b", 1), ("b", "c", 1), ("c", "a", 1)]
    wts = {"r1": graph_wts(["a", "b", "c"], moves, "a", stay_cost=1),
           "r2": graph_wts(["a", "b", "c"], moves, "b", stay_cost=1)}
    rule = Collisions(("r1", "r2"), True, True, frozenset())
    return Problem(("r1", "r2"), wts, And(G(F(ap("r1@c"))), G(F(ap("r2@a")))),
                   collisions=(rule,))


def test_a_conflict_on_the_closing_step_is_found():
    """r1 a -> b, r2 b -> a only on the step from the cycle's end back to its
    start: the closing step is a swap, found as a conflict of that step."""
    problem = ring_pair()
    rules = pair_rules(problem)
    shape = Shape(0, 2)
    tracks = [("a", "b"), ("b", "a")]  # times 0, 1, and back to time 0
    found = conflicts(tracks, shape, rules)
    assert [(c.t, c.i, c.j) for c in found] == [(0, 0, 1), (1, 0, 1)]
    assert all(c.b is not None for c in found)
    assert conflicts([("a", "b"), ("b", "c")], shape, rules) == []


def test_a_swap_only_on_the_closing_step_is_found_there():
    """r1 goes y -> p -> x and back to y, r2 x -> q -> y and back to x: no two
    share a region and no step trades regions, except the closing step from
    the last time back to the first."""
    rules = pair_rules(ring_pair())
    found = conflicts([("y", "p", "x"), ("x", "q", "y")], Shape(0, 3), rules)
    assert [(c.t, c.a, c.b) for c in found] == [(2, "x", "y")]
    assert conflicts([("y", "p", "x"), ("x", "q", "x")], Shape(0, 3), rules)[0].b \
        is None


def test_a_vertex_conflict_at_an_exempt_region_is_none():
    problem = ring_pair()
    exempt = dataclasses.replace(problem, collisions=(
        Collisions(("r1", "r2"), True, False, frozenset({"b"})),))
    shape = Shape(0, 1)
    assert conflicts([("b",), ("b",)], shape, pair_rules(exempt)) == []
    assert len(conflicts([("c",), ("c",)], shape, pair_rules(exempt))) == 1


def corridor_family(robots: int) -> Problem:
    """Robots on a 4x4 grid, each G F its own target, the team meeting at one
    exempt region; vertex and swap rules."""
    names = tuple(f"r{k}" for k in range(robots))
    starts, targets = [1, 4, 13, 16][:robots], [16, 13, 4, 1][:robots]
    wts = {r: grid_wts(4, 4, s) for r, s in zip(names, starts, strict=True)}
    task = And(*(G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)),
               G(F(And(*(ap(f"{r}@6") for r in names)))))
    return Problem(names, wts, task, collisions=(
        Collisions(names, True, True, frozenset({6})),))


def test_the_search_finds_the_optimum_of_the_rules_in_the_first_round():
    """Four robots crossing a 4x4 grid: the relaxed plan collides; the search
    repairs it at the relaxation's cost, so the first round ends with the
    optimum (the rules enforced from the start give the same cost)."""
    problem = corridor_family(4)
    obj = objective(problem)
    eng = engine_module("symbolic")
    out = LazyCollisions(eng, search_after=0).solve(problem, obj, alpha=1,
                                                      limits=Limits())
    verify(problem, out.plan)
    assert out.lower_bound is None
    assert out.stats["cbs_searches"] >= 1 and "cbs_rejected" not in out.stats
    eager = eng.solve(problem, obj, alpha=1, limits=Limits())
    assert math.isclose(out.plan.cost(1), eager.plan.cost(1))
    without = LazyCollisions(eng, search=False).solve(problem, obj, alpha=1,
                                                      limits=Limits())
    assert math.isclose(without.plan.cost(1), out.plan.cost(1))


def test_a_search_plan_keeps_every_rule_and_phi():
    problem = corridor_family(4)
    relaxed = dataclasses.replace(problem, collisions=())
    obj = objective(relaxed)
    plan = engine_module("explicit").solve(relaxed, obj, alpha=1, limits=Limits()).plan
    run = plan.run() + plan.suffix[:1]
    assert any(collision(problem, a, b) for a, b in zip(run, run[1:], strict=False))
    for wait in (0, 1):
        got = conflict_free(problem, obj, plan, 1, Limits(), 30, wait=wait)
        assert got.stats["cbs_result"] == "found"
        assert isinstance(got.plan, Plan)
        verify(problem, got.plan)
        assert got.plan.cost(1) >= plan.cost(1) - 1e-9


def ruled_lasso(problem, alpha, max_prefix=3, max_cycle=3):
    """The cheapest bounded lasso on which ``phi`` holds and which keeps every
    collision rule on each state and step, the closing step included (checked
    here, not by ltlsym's verifier): its cost, or ``None``."""
    best = None
    for prefix, cycle, pc, sc in lassos(problem, max_prefix, max_cycle, alpha):
        cost = pc + alpha * sc
        if best is not None and cost >= best:
            continue
        run = list(prefix) + list(cycle) + [cycle[0]]
        if any(_breaks(problem, a, b) for a, b in zip(run, run[1:], strict=False)):
            continue
        if holds(problem.formula, [problem.letter(j) for j in prefix],
                 [problem.letter(j) for j in cycle]):
            best = cost
    return best


def _breaks(problem, a, b) -> bool:
    """Two robots of one rule in one region of ``a`` it does not exempt, or
    trading two regions from ``a`` to ``b`` that it does not both exempt."""
    for rule in problem.collisions:
        at = {r: a[problem.robots.index(r)] for r in rule.robots}
        to = {r: b[problem.robots.index(r)] for r in rule.robots}
        for i in rule.robots:
            for j in rule.robots:
                if i >= j:
                    continue
                if rule.vertex and at[i] == at[j] and at[i] not in rule.exempt:
                    return True
                if (rule.swap and at[i] != at[j] and to[i] == at[j] and to[j] == at[i]
                        and not {at[i], at[j]} <= rule.exempt):
                    return True
    return False


@settings(max_examples=examples(40), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_rules_with_the_search_against_brute_force(seed):
    """Random tiny problems with collision rules: the wrapped engines' plan
    keeps every rule (prefix, cycle, closing step: ``verify``), is optimal
    against a brute-force search that enforces the rules itself, and no plan
    is missed."""
    rng = random.Random(seed)
    problem = random_problem(rng, min_robots=2, max_robots=3, max_regions=4,
                             max_product=40)
    problem = ruled(problem, rng)
    if collision(problem, problem.initial, None) is not None:
        return
    alpha = problem.alpha
    brute = ruled_lasso(problem, alpha)
    for name in ("explicit", "symbolic"):
        out = LazyCollisions(engine_module(name), search_after=0).solve(
            problem, objective(problem), alpha=alpha, limits=Limits())
        assert "cbs_rejected" not in out.stats
        if out.plan is None:
            assert brute is None
            continue
        verify(problem, out.plan)
        assert out.lower_bound is None
        if brute is not None:
            assert out.plan.cost(alpha) <= brute + 1e-9


class _FailsLater:
    """An engine that solves its first problem and hits a limit on the next."""

    def __init__(self, engine):
        self.engine, self.calls = engine, 0

    def solve(self, problem, objective, **kw):
        self.calls += 1
        if self.calls > 1:
            raise ResourceLimit("time limit (test)")
        return self.engine.solve(problem, objective, **kw)


def test_a_limit_returns_the_plan_found_with_the_round_optimum_as_bound(monkeypatch):
    """When the rounds end on a limit, the cheapest plan the search found is
    returned with the last round's optimum as its lower bound (here the search
    is handed a plan of the rules' optimum, above the first round's)."""
    explicit = engine_module("explicit")
    for seed in range(400):
        rng = random.Random(seed)
        problem = ruled(random_problem(rng, min_robots=2, max_robots=3,
                                       max_regions=4, max_product=40), rng)
        if collision(problem, problem.initial, None) is not None:
            continue
        obj, alpha = objective(problem), problem.alpha
        eager = explicit.solve(problem, obj, alpha=alpha, limits=Limits()).plan
        free = dataclasses.replace(problem, collisions=())
        relaxed = explicit.solve(free, obj, alpha=alpha, limits=Limits()).plan
        if eager is not None and eager.cost(alpha) > relaxed.cost(alpha) + 1e-6:
            break
    else:
        raise AssertionError("no problem whose rules raise the optimum")
    monkeypatch.setattr(lazy, "conflict_free",
                        lambda *a, **k: Repair(eager, {"cbs_nodes": 1,
                                                       "seconds_cbs": 0.0,
                                                       "cbs_result": "found"}))
    wrapped = LazyCollisions(_FailsLater(explicit), search_after=0)
    out = wrapped.solve(problem, obj, alpha=alpha, limits=Limits())
    verify(problem, out.plan)
    assert out.plan.cost(alpha) == eager.cost(alpha)
    assert math.isclose(out.lower_bound, relaxed.cost(alpha))
    assert out.stats["cbs_searches"] >= 1
    with pytest.raises(ResourceLimit):  # nothing found: the limit stands
        monkeypatch.setattr(lazy, "conflict_free",
                            lambda *a, **k: Repair(None, {"cbs_nodes": 1,
                                                          "seconds_cbs": 0.0,
                                                          "cbs_result": "budget"}))
        LazyCollisions(_FailsLater(explicit), search_after=0).solve(
            problem, obj, alpha=alpha, limits=Limits())


def test_crowding_counts_only_what_the_rules_forbid():
    """Another robot in an exempt region (a meeting region) is no possible
    conflict, so a path may wait there for free; elsewhere it counts."""
    problem = ring_pair()
    exempt = dataclasses.replace(problem, collisions=(
        Collisions(("r1", "r2"), True, True, frozenset({"b"})),))
    crowd = crowd_of([("a", "b"), ("b", "a")], Shape(0, 2), 0, pair_rules(exempt))
    assert (0, "b") not in crowd and crowd[(1, "a")] == 1
    assert crowd[(0, "b", "a")] == 1  # the trade b -> a leaves the exempt set
    assert crowd_of([("a", "b"), ("b", "a")], Shape(0, 2), 0, {}) == {}


def line_walker(prefix: int) -> Walker:
    """A robot on the line 1 - 2 - 3 - 4 from 1 that must be at 4 at time
    ``prefix``, the cycle's one time."""
    problem = Problem(("r",), {"r": grid_wts(1, 4, 1)}, G(F(ap("r@4"))))
    want = (frozenset(),) * prefix + (frozenset({"r@4"}),)
    return Walker(problem.wts["r"], observations(problem)[0], want,
                  Shape(prefix, prefix + 1), 1.0)


def test_a_robots_slack_is_the_steps_it_can_stand_still():
    assert line_walker(3).idle() == 1  # three moves, and the closing stay
    assert line_walker(5).idle() == 3


def sharing_a_corridor() -> Problem:
    """Two robots at the exempt end 3 of the line 1 - 2 - 3, each to visit 1
    again and again and both to meet at 3: the relaxation sends them down the
    line together; the rules make them take turns, a cycle twice as long."""
    moves = [("1", "2", 1), ("2", "3", 1)]
    names = ("a", "b")
    wts = {r: graph_wts(["1", "2", "3"], moves, "3", stay_cost=1) for r in names}
    task = And(G(F(ap("a@1"))), G(F(ap("b@1"))), G(F(And(ap("a@3"), ap("b@3")))))
    return Problem(names, wts, task, collisions=(
        Collisions(names, True, True, frozenset({"3"})),))


def test_a_shape_too_short_for_the_rules_is_widened():
    """No plan of the relaxed plan's shape keeps the rules; one with a longer
    cycle does (the search on wider shapes, lazy.WIDER), and the rounds
    still end at the optimum of the rules enforced from the start."""
    problem = sharing_a_corridor()
    free = dataclasses.replace(problem, collisions=())
    obj = objective(problem)
    explicit = engine_module("explicit")
    plan = explicit.solve(free, obj, alpha=1, limits=Limits()).plan
    assert len(plan.suffix) == 4
    assert conflict_free(problem, obj, plan, 1, Limits(), 30).plan is None
    wide = conflict_free(problem, obj, plan, 1, Limits(), 30, linger=4)
    verify(problem, wide.plan)
    assert wide.plan.cost(1) == 2 * plan.cost(1)
    out = LazyCollisions(explicit, search_after=0).solve(problem, obj, alpha=1,
                                                       limits=Limits())
    eager = explicit.solve(problem, obj, alpha=1, limits=Limits()).plan
    assert out.plan.cost(1) == eager.cost(1) == wide.plan.cost(1)
    assert out.stats["cbs_searches"] > 1


class _RunsOut:
    """Limits that are reached once ``spent`` is set."""

    spent = False

    def check(self):
        if self.spent:
            raise ResourceLimit("time limit (test)")


def test_the_root_heeds_a_limit_between_robots_slack(monkeypatch):
    """Each robot's slack is a path of its own: a limit reached during the
    first is seen before the next is taken."""
    problem = sharing_a_corridor()
    free = dataclasses.replace(problem, collisions=())
    obj = objective(problem)
    plan = engine_module("explicit").solve(free, obj, alpha=1, limits=Limits()).plan
    limits, taken = _RunsOut(), []
    idle = Walker.idle

    def timed_idle(self, prefer=None):
        taken.append(self)
        limits.spent = True
        return idle(self, prefer)

    monkeypatch.setattr(Walker, "idle", timed_idle)
    with pytest.raises(ResourceLimit):
        conflict_free(problem, obj, plan, 1, limits, 30)
    assert len(taken) == 1


class _LayeredFailsLater(_FailsLater):
    """:class:`_FailsLater` for an engine that walks cost layers (the cost
    grid solves on it)."""

    COST_LAYERS = True


def test_a_bound_from_the_rounds_survives_an_exact_cost_grid(monkeypatch):
    """A cost grid that holds every cost adds no gap, but keeps the one the
    rounds return when a limit ends them: the plan is not proven optimal."""
    problem = sharing_a_corridor()
    free = dataclasses.replace(problem, collisions=())
    obj = objective(problem)
    explicit = engine_module("explicit")
    eager = explicit.solve(problem, obj, alpha=1, limits=Limits()).plan
    relaxed = explicit.solve(free, obj, alpha=1, limits=Limits()).plan
    assert eager.cost(1) > relaxed.cost(1)
    monkeypatch.setattr(lazy, "conflict_free",
                        lambda *a, **k: Repair(eager, {"cbs_nodes": 1,
                                                       "seconds_cbs": 0.0,
                                                       "cbs_result": "found"}))
    wrapped = LazyCollisions(_LayeredFailsLater(explicit), search_after=0)
    out = CostGrid(wrapped, 1.0).solve(problem, obj, alpha=1, limits=Limits())
    assert out.plan.cost(1) == eager.cost(1)
    assert out.lower_bound is not None
    assert math.isclose(out.lower_bound, relaxed.cost(1))


def test_rounds_faster_than_a_search_go_on_alone():
    """A round solved in less than lazy.SEARCH_AFTER seconds is cheaper than a
    search: the rounds alone go on, to the same optimum."""
    problem = sharing_a_corridor()
    obj = objective(problem)
    explicit = engine_module("explicit")
    alone = LazyCollisions(explicit, search_after=math.inf).solve(
        problem, obj, alpha=1, limits=Limits())
    searched = LazyCollisions(explicit, search_after=0).solve(problem, obj, alpha=1,
                                                              limits=Limits())
    assert alone.stats["cbs_searches"] == 0 < searched.stats["cbs_searches"]
    assert alone.plan.cost(1) == searched.plan.cost(1)
    assert lazy.SEARCH_AFTER > 0
