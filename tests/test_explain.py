"""Explaining "no plan": deletion-based minimal unsatisfiable conjunct sets."""

from __future__ import annotations

import textwrap

import pytest

import ltlsym
from ltlsym.explain import conjuncts, explain_unsat, is_satisfiable, sub_problem
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.model.builders import grid_wts
from ltlsym.model.wts import Group, Problem

ENGINE = "explicit"


def grid_problem(task: str, groups=(), starts=None) -> Problem:
    """Robots on a 3x3 grid (regions 1..9, stay moves, unit costs)."""
    starts = starts or {"a": 1, "b": 9}
    wts = {r: grid_wts(3, 3, s) for r, s in starts.items()}
    return Problem(tuple(starts), wts, parse(task), tuple(groups), name="t")


def test_two_of_three_conjuncts_conflict():
    # "G a@1" and "F a@9" cannot both hold; "G F b@5" is harmless.
    p = grid_problem("G a@1 & G F b@5 & F a@9")
    assert [c.text for c in conjuncts(p)] == ["G a@1", "G F b@5", "F a@9"]
    assert explain_unsat(p, ENGINE) == ("G a@1", "F a@9")


def test_conflict_with_a_group_requirement():
    # b must stay at 9, the group {a, b} must meet at 5 infinitely often.
    group = Group(("a", "b"), (5,))
    p = grid_problem("F a@3 & G b@9", groups=[group])
    why = explain_unsat(p, ENGINE)
    assert why == ("G b@9", "G F (a@5 & b@5)")


def test_core_is_unsatisfiable_and_irreducible():
    p = grid_problem("G !a@2 & G F a@3 & G !a@4 & G F b@1 & G !b@5")
    # a at 1 can only leave through 2 or 4, so G F a@3 is out of reach.
    core = explain_unsat(p, ENGINE)
    assert set(core) == {"G !a@2", "G F a@3", "G !a@4"}
    chosen = [c for c in conjuncts(p) if c.text in core]
    limits = Limits()
    assert not is_satisfiable(sub_problem(p, chosen), ENGINE, limits)
    for c in chosen:
        rest = [k for k in chosen if k is not c]
        assert is_satisfiable(sub_problem(p, rest), ENGINE, limits)


def test_satisfiable_spec_has_no_explanation():
    p = grid_problem("G F a@9 & G F b@1")
    assert explain_unsat(p, ENGINE) is None


def test_explain_through_the_api_and_the_json():
    p = grid_problem("G a@1 & G F b@5 & F a@9")
    assert ltlsym.explain_unsat(p, engine=ENGINE) == ("G a@1", "F a@9")
    result = ltlsym.solve(p, engine=ENGINE, prune=False, explain=True)
    assert result.satisfiable is False
    assert result.explanation == ("G a@1", "F a@9")
    assert result.to_dict()["explanation"] == ["G a@1", "F a@9"]


def test_batch_row_carries_the_explanation(tmp_path):
    from ltlsym.running.batch import format_rows, run_batch

    spec = tmp_path / "conflict.yaml"
    spec.write_text(textwrap.dedent("""\
        workspace:
          grid: {rows: 3, cols: 3}
        robots:
          a: {start: 1}
          b: {start: 9}
        task: G a@1 & G F b@5 & F a@9
        expect: {satisfiable: false}
        """))
    (row,) = run_batch([spec], engine=ENGINE, prune=False)
    assert row["satisfiable"] is False and row["exit_code"] == 0
    assert row["explanation"] == ["G a@1", "F a@9"]
    assert "(G a@1) & (F a@9)" in format_rows([row], "table")


def test_explanation_respects_the_time_limit():
    p = grid_problem("G a@1 & G F b@5 & F a@9")
    with pytest.raises(ltlsym.errors.ResourceLimit):
        explain_unsat(p, ENGINE, timeout=0)
