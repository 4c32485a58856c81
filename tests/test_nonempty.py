"""The engines' emptiness check ``nonempty(problem, nba, *, limits, **options)``:
the symbolic one (reachable states, Emerson–Lei fair states) against the
explicit one (reachable product, fair SCCs) and against each engine's solve."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from problems import problems
from profiles import examples

from ltlsym.automata.translate import translate
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.model.spec import load_spec
from ltlsym.objective import objective
from ltlsym.symbolic import engine as symbolic

SPECS = sorted((Path(__file__).resolve().parent.parent / "specs").glob("*.yaml"))


def agree(problem) -> bool:
    """Both ``nonempty`` answers and reachable counts agree; returns the answer."""
    answers = set()
    for target in (objective(problem.formula), translate(problem.formula)):
        a, ra = explicit.nonempty(problem, target, limits=Limits())
        b, rb = symbolic.nonempty(problem, target, limits=Limits())
        assert a == b
        assert ra == rb
        answers.add(a)
    assert len(answers) == 1  # split or whole, one answer
    return a


@settings(max_examples=examples(60))
@given(problems(max_product=400))
def test_symbolic_nonempty_agrees_with_explicit(problem):
    agree(problem)


@settings(max_examples=examples(60))
@given(problems(max_product=60))
def test_nonempty_agrees_with_solve(problem):
    """Emptiness and the optimal plan's existence (the cycle search is the dear
    part, so these problems are smaller)."""
    answer = agree(problem)
    target = objective(problem.formula)
    out = symbolic.solve(problem, target, alpha=problem.alpha, limits=Limits())
    assert answer == (out.plan is not None)
    assert symbolic.nonempty(problem, target, limits=Limits())[1] == \
        out.stats["reachable_states"]


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_nonempty_agrees_on_every_spec(path):
    problem = load_spec(path)
    answer = agree(problem)
    nba = objective(problem.formula)
    out = explicit.solve(problem, nba, alpha=problem.alpha, limits=Limits())
    assert answer == (out.plan is not None)
