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


@settings(max_examples=examples(300))
@given(problem=problems(max_product=120), backend=st.sampled_from(BACKEND_MIX),
       reorder=st.booleans())
def test_random_problems_agree(problem, backend, reorder):
    agree(problem, objective(problem), problem.alpha, backend=backend,
          reorder=reorder)
