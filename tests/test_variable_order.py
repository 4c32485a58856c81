"""The symbolic engine's BDD variable order: a function of the problem's
structure (robots, the robot sets its conjuncts and groups relate, the pairs
its collision rules relate), so that hand-written safety conjuncts beside
collision rules, written in any order, give the same variables in the same
order and the same optimum."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples

from ltlsym.api import objective
from ltlsym.engines import engine_module
from ltlsym.lazy import LazyCollisions
from ltlsym.limits import Limits
from ltlsym.ltl import syntax as S
from ltlsym.model.builders import grid_wts
from ltlsym.model.collisions import Collisions
from ltlsym.model.wts import Group, Problem
from ltlsym.symbolic.encoding import robot_order
from ltlsym.symbolic.engine import _Model

ROBOTS = ("r1", "r2", "r3")
STARTS = (1, 6, 3)  # on a 2 x 3 grid
PAIRS = tuple(itertools.combinations(range(len(ROBOTS)), 2))


def _at(robot: str, cell: int) -> S.Formula:
    return S.ap(f"{robot}@{cell}")


def _safety(i: int, j: int, cell: int, flip: bool) -> S.Formula:
    """``G !(ri@k & rj@k)``, its atoms in either order."""
    a, b = _at(ROBOTS[i], cell), _at(ROBOTS[j], cell)
    return S.G(S.Not(S.And(b, a) if flip else S.And(a, b)))


def _problem(parts, rules) -> Problem:
    wts = {r: grid_wts(2, 3, s) for r, s in zip(ROBOTS, STARTS, strict=True)}
    return Problem(ROBOTS, wts, S.And(*parts), collisions=tuple(rules))


def declared_order(problem: Problem) -> tuple[tuple[str, ...], list]:
    """The engine's BDD variables from the top level down, a robot's bits
    named by the robot and a mark's by its state formula (the names the
    engine gives them are positions in its order), and the swap conjuncts'
    robot pairs in the order the images conjoin them."""
    obj = objective(problem)
    model = _Model(problem, obj, {}, Limits())
    enc, bdd = model.enc, model.be.bdd
    names = {}
    for r, var in enc.robot_vars.items():
        for copy in var.copies:
            names.update({b: f"{r}:{b.partition('_')[2]}" for b in copy})
    for m, t in zip(enc.marks, obj.marks, strict=False):
        names[m], names[f"{m}c"] = str(t), f"{t}'"
    levels = sorted(bdd.vars, key=bdd.level_of_var)
    return (tuple(names.get(v, v) for v in levels),
            [(i, j) for i, j, _ in model.trans.pairs])


_targets = st.lists(st.integers(1, 6), min_size=3, max_size=3)
_cells = st.lists(st.tuples(st.sampled_from(PAIRS), st.integers(2, 5)),
                  min_size=1, max_size=8, unique=True)
_rule = st.builds(lambda robots, vertex, swap: (robots, vertex, swap),
                  st.sampled_from([(0, 1), (1, 2), (0, 2), (0, 1, 2)]),
                  st.booleans(), st.booleans())


@settings(max_examples=examples(30), deadline=None)
@given(_targets, _cells, st.lists(_rule, min_size=1, max_size=2),
       st.randoms(use_true_random=False))
def test_permuted_conjuncts_give_the_same_order_and_optimum(targets, cells, rules,
                                                            rnd):
    """The same ``G F`` targets, hand-written collision conjuncts and rules,
    once as drawn and once shuffled (conjuncts, the atoms of each, the rules
    and the robots of each rule): the same robot order, the same BDD
    variables level by level, the same optimum, alone and with the rules on
    demand."""
    live = [S.G(S.F(_at(r, t))) for r, t in zip(ROBOTS, targets, strict=True)]
    safe = [_safety(i, j, k, False) for (i, j), k in cells]
    given_rules = [Collisions(tuple(ROBOTS[k] for k in robots), vertex, swap)
                   for robots, vertex, swap in rules]
    parts = live + [_safety(i, j, k, rnd.random() < 0.5) for (i, j), k in cells]
    rnd.shuffle(parts)
    shuffled_rules = [Collisions(tuple(rnd.sample(r.robots, len(r.robots))),
                                 r.vertex, r.swap) for r in given_rules]
    rnd.shuffle(shuffled_rules)
    a = _problem(live + safe, given_rules)
    b = _problem(parts, shuffled_rules)
    assert robot_order(a) == robot_order(b)
    assert declared_order(a) == declared_order(b)
    symbolic = engine_module("symbolic")
    for engine in (symbolic, LazyCollisions(symbolic)):
        costs = []
        for p in (a, b):
            out = engine.solve(p, objective(p), alpha=1, limits=Limits())
            costs.append(None if out.plan is None else out.plan.cost(1))
        assert costs[0] == costs[1], (str(a.task), str(b.task))


def test_clusters_follow_problem_order_not_the_formula():
    """Conjuncts naming pairs (``G F (ri@k & rj@l)``, no robot alone) in
    either order, their atoms either way round: one order, and a group over
    a pair already placed leaves it as it is."""
    wts = {r: grid_wts(2, 2, 1) for r in ("a", "b", "c", "d")}
    pairs = [S.G(S.F(S.And(_at("c", 2), _at("a", 3)))),
             S.G(S.F(S.And(_at("d", 4), _at("b", 2))))]
    flipped = [S.G(S.F(S.And(*reversed(p.args[0].args[0].args)))) for p in pairs]
    one = Problem(tuple(wts), wts, S.And(*pairs))
    other = Problem(tuple(wts), wts, S.And(*reversed(flipped)))
    assert robot_order(one) == robot_order(other) == ("a", "c", "b", "d")
    grouped = Problem(tuple(wts), wts, S.And(*pairs), groups=(Group(("d", "b"), (4,)),))
    assert robot_order(grouped) == robot_order(one)
