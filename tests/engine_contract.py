"""The engine contract (ltlsym.engines): the checks every registered engine passes.

As dd's BDD backends share one test module, every engine of
``ltlsym.engines.ENGINES`` runs these checks: tests/test_engine_contract.py
parametrizes :data:`CHECKS` over the registry, so an engine registered with
``ltlsym.engines.register`` is tested by that alone (tests/test_toy_engine.py
registers a brute-force one). A check takes the engine's registered name.

The hand cases are robots on the line 1 - 2 - 3 (every move and every stay
costs 1); each optimum is worked out beside it and checked against the
brute-force reference too (tests/bruteforce.py), so that a wrong table fails.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping

import bruteforce as bf
import pytest
from hypothesis import given, settings
from problems import tiny_problems
from profiles import examples

import ltlsym
from ltlsym.engines import ENGINES, engine_module
from ltlsym.errors import ResourceLimit
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.model.builders import graph_wts
from ltlsym.model.costs import close, slack
from ltlsym.model.wts import Group, Problem
from ltlsym.objective import as_objective, problem_objective
from ltlsym.plan import canonical, verify, verify_bound

# (task, start of r, start of g or None for r alone, groups, alpha, optimum)
CASES = [
    # 1 -> 2 -> 3 (2), then stay at 3 (1 a turn); or 1 -> 2, then 2 -> 3 -> 2
    ("G F r@3", 1, None, (), 1, 2 + 1),
    # the cycle 1 -> 2 -> 3 -> 2 -> 1 (4 a turn) from 1, weighted by alpha
    ("G F r@1 & G F r@3", 1, None, (), 2, 0 + 2 * 4),
    # alpha 0: the turn 1 -> 2 -> 3 -> 2 -> 1 starts where r is, and is free
    ("G F r@3", 1, None, (), 0, 0),
    # 3 is reached only through 2
    ("F r@3 & G !r@2", 1, None, (), 1, None),
    # r 1 -> 3 and g 3 -> 1 (2 + 2), then both stay (2 a turn)
    ("G F (r@3 & g@1)", 1, 3, (), 1, 4 + 2),
    # no task; the group meets at 2: one move each (1 + 1), both stay (2 a turn),
    # or the turn there and back (2 + 2)
    ("true", 1, 3, (("r", "g"), (2,)), 1, 2 + 2),
    # g may never leave 3 but must meet r at 1
    ("G g@3", 1, 3, (("r", "g"), (1,)), 1, None),
]


def line(start: int):
    return graph_wts([1, 2, 3], [[1, 2], [2, 3]], start)


def case_problem(task: str, r: int, g: int | None, group, alpha) -> Problem:
    robots = ("r",) if g is None else ("r", "g")
    wts = {"r": line(r)} if g is None else {"r": line(r), "g": line(g)}
    groups = (Group(*group),) if group else ()
    return Problem(robots, wts, parse(task), groups, alpha, name=task)


def hand_cases():
    """``(problem, alpha, optimum or None)`` of :data:`CASES`."""
    for task, r, g, group, alpha, optimum in CASES:
        yield case_problem(task, r, g, group, alpha), alpha, optimum


def exact(name: str) -> bool:
    """Does the engine claim optima (and emptiness)? One that does not
    (``EXACT = False``) returns plans with a lower bound, and raises
    :class:`ResourceLimit` where it finds none."""
    return getattr(engine_module(name), "EXACT", True)


def solved(name: str, call, *args, **kwargs):
    """``call(*args, **kwargs)``; for an engine that is not exact, ``None``
    when it raises :class:`ResourceLimit` (it found no plan: no claim)."""
    if exact(name):
        return call(*args, **kwargs)
    try:
        return call(*args, **kwargs)
    except ResourceLimit:
        return None


def check_bounded(name: str, problem, out, alpha: float, optimum) -> None:
    """An exact engine's plan costs ``optimum`` (none when it is ``None``); any
    other's, when it returns one, is verified, with ``bound <= optimum <=
    cost``, and exists only if ``optimum`` does."""
    if out is None or out.plan is None:
        assert not exact(name) or optimum is None, problem.name
        assert out is None or optimum is None or exact(name), problem.name
        return
    assert optimum is not None, problem.name
    cost = check_plan(problem, out.plan, alpha)
    verify_bound(cost, out.lower_bound)
    if exact(name):
        assert close(cost, optimum), problem.name
    else:
        assert cost >= optimum - slack(optimum), problem.name
        bound = cost if out.lower_bound is None else out.lower_bound
        assert bound <= optimum + slack(optimum), problem.name


def check_plan(problem: Problem, plan, alpha: float) -> float:
    """``plan`` is a canonical plan of ``problem`` (``verify``); its cost."""
    verify(problem, plan)
    assert canonical(list(plan.prefix), list(plan.suffix)) == (
        list(plan.prefix), list(plan.suffix))
    return plan.cost(alpha)


# --- the checks ------------------------------------------------------------------

def check_module(name: str) -> None:
    """``NAME`` is its registered name; ``OPTIONS`` a mapping of option names;
    ``solve`` and ``nonempty`` take ``alpha`` and ``limits`` by keyword."""
    eng = engine_module(name)
    assert eng.NAME == name
    assert isinstance(eng.OPTIONS, Mapping)
    assert all(isinstance(k, str) for k in eng.OPTIONS)
    solve = inspect.signature(eng.solve).parameters
    nonempty = inspect.signature(eng.nonempty).parameters
    assert solve["alpha"].kind is inspect.Parameter.KEYWORD_ONLY
    assert solve["limits"].kind is inspect.Parameter.KEYWORD_ONLY
    assert nonempty["limits"].kind is inspect.Parameter.KEYWORD_ONLY


def check_hand_cases(name: str) -> None:
    """The optimum of every hand case, a canonical verified plan (with a
    lower bound, if one is claimed, below its cost), and ``nonempty`` agreeing
    with ``solve``."""
    eng = engine_module(name)
    for problem, alpha, optimum in hand_cases():
        reference = bf.cheapest_lasso(problem, alpha, 3, 4)
        assert (None if reference is None else reference[0]) == optimum, problem.name
        target = problem_objective(problem)
        out = solved(name, eng.solve, problem, target, alpha=alpha,
                     limits=Limits())
        assert out is None or isinstance(out.stats, dict)
        if not exact(name) and optimum is not None:
            assert out is not None, problem.name  # these small ones it must plan
        check_bounded(name, problem, out, alpha, optimum)
        found = solved(name, eng.nonempty, problem, target, limits=Limits())
        if found is not None:
            assert found[0] is (optimum is not None), problem.name


def check_user_automaton(name: str) -> None:
    """An automaton for the whole of ``phi`` (no split) gives the same optima."""
    eng = engine_module(name)
    for problem, alpha, optimum in hand_cases():
        nba = ltlsym.translate(problem.formula)
        out = solved(name, eng.solve, problem, as_objective(nba), alpha=alpha,
                     limits=Limits())
        check_bounded(name, problem, out, alpha, optimum)


def check_through_the_api(name: str) -> None:
    """``ltlsym.solve(engine=name)``: the full model's optimum; pruned, a plan
    exactly when there is one, never cheaper than the optimum."""
    for problem, alpha, optimum in hand_cases():
        full = ltlsym.solve(problem, engine=name, prune=False, alpha=alpha)
        # the engine that ran: this one, or the one it chose (auto)
        assert full.engine == name or full.engine in ENGINES
        if exact(name):
            assert full.satisfiable is (optimum is not None), problem.name
            assert optimum is None or close(full.cost, optimum), problem.name
        elif full.status == "ok":  # otherwise "resource limit": no claim
            assert full.satisfiable and optimum is not None, problem.name
            assert full.lower_bound <= optimum + slack(optimum) <= \
                full.cost + 2 * slack(optimum), problem.name
        pruned = ltlsym.solve(problem, engine=name, alpha=alpha)
        if exact(name) or pruned.status == "ok":
            assert pruned.satisfiable is (optimum is not None), problem.name
        assert optimum is None or not pruned.satisfiable or \
            pruned.cost >= optimum - slack(optimum)


def check_limits(name: str) -> None:
    """A time limit already reached ends ``solve`` and ``nonempty`` with
    :class:`ResourceLimit` (they call ``limits.check()``)."""
    eng = engine_module(name)
    problem, alpha, _ = next(hand_cases())
    target = problem_objective(problem)
    with pytest.raises(ResourceLimit):
        eng.solve(problem, target, alpha=alpha, limits=Limits(timeout=0))
    with pytest.raises(ResourceLimit):
        eng.nonempty(problem, target, limits=Limits(timeout=0))


def check_unknown_option(name: str) -> None:
    """An option the engine does not declare is refused at the API, by name."""
    problem, alpha, _ = next(hand_cases())
    with pytest.raises(ValueError, match="unknown option 'no_such_option'"):
        ltlsym.solve(problem, engine=name, prune=False, no_such_option=1)


def check_random_problems(name: str) -> None:
    """On random tiny problems: a plan exactly when ``nonempty`` says so, each
    plan verified and canonical, never dearer than the cheapest short lasso
    (the brute-force reference over lassos of at most 3 + 3 joint states)."""
    eng = engine_module(name)
    reference = engine_module("explicit")

    @settings(max_examples=examples(25))
    @given(tiny_problems(max_robots=2))
    def run(problem):
        alpha = problem.alpha
        target = problem_objective(problem)
        short = bf.cheapest_lasso(problem, alpha, 3, 3)
        if not exact(name):  # bound <= the exact optimum <= cost, always
            best = reference.solve(problem, target, alpha=alpha, limits=Limits())
            optimum = None if best.plan is None else best.plan.cost(alpha)
            out = solved(name, eng.solve, problem, target, alpha=alpha,
                         limits=Limits())
            check_bounded(name, problem, out, alpha, optimum)
            return
        out = eng.solve(problem, target, alpha=alpha, limits=Limits())
        found, _ = eng.nonempty(problem, target, limits=Limits())
        assert found is (out.plan is not None)
        if short is not None:
            assert out.plan is not None
        if out.plan is not None:
            cost = check_plan(problem, out.plan, alpha)
            assert short is None or cost <= short[0] + slack(short[0])

    run()


CHECKS: tuple[Callable[[str], None], ...] = (
    check_module, check_hand_cases, check_user_automaton, check_through_the_api,
    check_limits, check_unknown_option, check_random_problems)


def registered() -> list[str]:
    """The engines to check: every one in the registry, in name order."""
    return sorted(ENGINES)
