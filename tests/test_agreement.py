"""The symbolic and explicit engines agree: satisfiability and optimal cost, on
every spec in ``specs/`` and on random small problems, for the objective the
API builds (invariants and recurrence marks split off, the rest through the
automaton); every plan passes the independent ``ltlsym.plan.verify``. (Whole
automata, unsplit: ``tests/test_optimality.py``.)"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import problems
from profiles import examples

from ltlsym.api import load_spec, objective
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.plan import verify
from ltlsym.symbolic import engine as symbolic
from ltlsym.symbolic.bdd import available_backends

SPECS = sorted((Path(__file__).resolve().parents[1] / "specs").glob("*.yaml"))
# autoref is several times slower than CUDD: one example in five uses it
BACKEND_MIX = [b for b in available_backends() for _ in range(4 if b == "cudd" else 1)]
AUTOREF_REGIONS = 40  # joint states: autoref is about 16 times slower than CUDD


def agree(problem, target, alpha, **options):
    """Solve with both engines for the same objective; assert they agree."""
    ex = explicit.solve(problem, target, alpha=alpha, limits=Limits())
    sy = symbolic.solve(problem, target, alpha=alpha, limits=Limits(), **options)
    assert (ex.plan is None) == (sy.plan is None), (ex.plan, sy.plan)
    if sy.plan is not None:
        verify(problem, sy.plan)
        verify(problem, ex.plan)
        assert math.isclose(sy.plan.cost(alpha), ex.plan.cost(alpha),
                            rel_tol=1e-9, abs_tol=1e-9), (sy.plan, ex.plan)
    if "reachable_states" in ex.stats:
        assert sy.stats["reachable_states"] == ex.stats["reachable_states"]
    return ex, sy


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_specs_agree(path):
    problem = load_spec(path)
    _, sy = agree(problem, objective(problem), problem.alpha)
    expect = problem.expect
    if expect is not None and expect.satisfiable is not None:
        assert (sy.plan is not None) == expect.satisfiable
    if expect is not None and expect.cost is not None:
        assert math.isclose(sy.plan.cost(problem.alpha), expect.cost, rel_tol=1e-9)


@settings(max_examples=examples(200))
@given(problem=problems(max_product=60, floats=False),
       backend=st.sampled_from(BACKEND_MIX), reorder=st.booleans())
def test_random_problems_agree(problem, backend, reorder):
    """Integer costs: up to 60 joint states."""
    if backend == "autoref" and problem.nominal_regions > AUTOREF_REGIONS:
        backend = "cudd"  # the pure-Python backend only on the smaller ones
    agree(problem, objective(problem), problem.alpha, backend=backend,
          reorder=reorder)


@settings(max_examples=examples(100))
@given(problem=problems(max_product=50), backend=st.sampled_from(BACKEND_MIX),
       reorder=st.booleans())
def test_random_problems_with_float_costs_agree(problem, backend, reorder):
    """Float costs (euclidean, 1.5, sqrt 2, a weighted suffix): the symbolic
    engine's Dijkstra has a layer per distinct cost, so these stay smaller."""
    if backend == "autoref" and problem.nominal_regions > AUTOREF_REGIONS:
        backend = "cudd"
    agree(problem, objective(problem), problem.alpha, backend=backend,
          reorder=reorder)
