"""The ``auto`` engine: the choice it makes, that it says so, and that its
answer is the engines' own."""

from __future__ import annotations

import json
import math
import random

from hypothesis import given, settings
from problems import problems, random_problem
from profiles import examples

import ltlsym
from ltlsym import auto
from ltlsym.engines import engine_names
from ltlsym.ltl.syntax import And, F, G, ap
from ltlsym.model.builders import grid_wts, with_initial
from ltlsym.model.wts import Problem
from ltlsym.running.cli import main


def visits(n: int, robots: int, grid: int) -> Problem:
    """``robots`` robots on a ``grid x grid`` grid, each ``G F`` of ``n`` cells."""
    base = grid_wts(grid, grid, 1)
    names = tuple(f"r{i}" for i in range(robots))
    wts = {r: with_initial(base, 1 + i) for i, r in enumerate(names)}
    task = And(*(G(F(ap(f"{names[k % robots]}@{1 + k}"))) for k in range(n)))
    return Problem(names, wts, task)


def test_small_products_with_few_marks_go_to_the_explicit_engine():
    p = visits(2, 2, 5)
    module, why = auto.choose(p, ltlsym.api.objective(p))
    assert module.NAME == "explicit" and "625 nominal" in why


def test_many_marks_or_a_large_product_go_to_the_symbolic_engine():
    many = visits(auto.EXPLICIT_MARKS + 1, 2, 5)
    module, why = auto.choose(many, ltlsym.api.objective(many))
    assert module.NAME == "symbolic" and "marks >" in why
    large = visits(1, 3, 40)
    module, why = auto.choose(large, ltlsym.api.objective(large))
    assert module.NAME == "symbolic" and "states >" in why
    assert auto.cost_layers(large, ltlsym.api.objective(large))
    wide = visits(1, 1, 50)  # 2,500 regions: all-pairs distances of 50 MB
    module, why = auto.choose(wide, ltlsym.api.objective(wide))
    assert module.NAME == "symbolic" and "regions >" in why


@settings(max_examples=examples(40))
@given(problems(max_robots=3, max_product=200))
def test_auto_gives_the_optimum_of_the_engine_it_names(problem):
    got = ltlsym.solve(problem, prune=False)
    assert got.engine in engine_names(delegates=False)
    assert got.stats["engine_choice"].startswith(got.engine)
    other = ltlsym.solve(problem, engine="explicit", prune=False)
    assert got.satisfiable == other.satisfiable
    if other.cost is not None:
        assert math.isclose(got.cost, other.cost, rel_tol=1e-9, abs_tol=1e-9) or (
            got.lower_bound <= other.cost + 1e-9 <= got.cost + 2e-9)


def test_auto_passes_symbolic_options_only_to_the_symbolic_engine():
    p = random_problem(random.Random(7), max_robots=2, max_product=30)
    got = ltlsym.solve(p, prune=False, split=False, backend="autoref")
    assert got.engine == "explicit"  # the options did not reach it


def test_the_command_says_which_engine_auto_chose(capsys):
    from pathlib import Path

    spec = str(Path(__file__).resolve().parents[1] / "specs" / "paper.yaml")
    assert main(["plan", spec]) == 0
    out = capsys.readouterr().out
    assert "(auto)" in out.splitlines()[0] and "engine auto chose explicit" in out
    assert main(["plan", spec, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"] == "explicit" and "engine_choice" in data["stats"]
