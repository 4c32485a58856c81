"""The guards' BDD variable order: a function of the set of propositions, so
that the order of a formula's conjuncts changes neither the automaton's
language nor the size of its guards."""

from __future__ import annotations

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples

from ltlsym.automata import _guards as guards_mod
from ltlsym.automata._guards import algebra, ap_key, guard_order
from ltlsym.automata.translate import translate
from ltlsym.automata.words import accepts_lasso
from ltlsym.ltl import syntax as S
from ltlsym.ltl.semantics import holds

ROBOTS = ("r1", "r2", "r3")
REGIONS = ("c1", "c2", "c3", "c4", "c5")  # 15 propositions: BDD guards
PROPS = tuple(f"{r}@{c}" for r in ROBOTS for c in REGIONS)


def _at(robot: str, region: str) -> S.Formula:
    return S.ap(f"{robot}@{region}")


def collision_conjuncts(robots: int, cells: int) -> list[S.Formula]:
    """``G !(ri@k & rj@k)`` for every pair of robots and every cell, pair by pair."""
    return [S.G(S.Not(S.And(_at(f"r{i}", f"c{k}"), _at(f"r{j}", f"c{k}"))))
            for i, j in itertools.combinations(range(1, robots + 1), 2)
            for k in range(1, cells + 1)]


def test_order_is_region_major_and_ignores_the_given_order():
    aps = ("r2@c10", "b", "r1@c2", "r10@c2", "r2@c2", "a", "r1@c10")
    want = ("a", "b", "r1@c2", "r2@c2", "r10@c2", "r1@c10", "r2@c10")
    assert guard_order(aps) == want
    for seed in range(5):
        shuffled = list(aps)
        random.Random(seed).shuffle(shuffled)
        assert guard_order(shuffled) == want
    assert guard_order(aps, "robot")[2:] == ("r1@c2", "r1@c10", "r2@c2", "r2@c10",
                                             "r10@c2")
    assert guard_order(aps, "formula") == aps
    with pytest.raises(ValueError, match="unknown variable order"):
        guard_order(aps, "alphabetical")
    assert ap_key("r1@") == ap_key("r1@")  # no region: a plain name
    assert ap_key("@c1")[0] == 0 == ap_key("r1@")[0]


def test_collision_conjunction_is_linear_in_the_cells():
    """Written pair by pair (the formula names the cells before the robots),
    the conjunction of 5 robots' collision rules over 20 cells is a BDD of a
    few nodes per cell; in order of first appearance it grows as ``2^cells``."""
    parts = collision_conjuncts(5, 20)
    aps = S.atoms(S.And(*parts))
    alg = algebra(aps)
    assert alg.kind == "bdds" and alg.aps == guard_order(aps)
    g = alg.of(S.And(*(p.args[0] for p in parts)))
    assert g.dag_size <= 20 * 12  # 9 nodes a cell for 5 robots, "at most one"
    first = guards_mod.Bdds(guard_order(aps, "formula"))
    small = S.And(*(p.args[0] for p in collision_conjuncts(5, 6)))
    assert first.of(small).dag_size > 3 * alg.of(small).dag_size


def test_automaton_propositions_keep_the_formula_order():
    """Only the guards' inside order changes: the automaton (and its HOA
    output) lists the propositions as the formula names them."""
    f = S.And(*collision_conjuncts(3, 5))
    nba = translate(f)
    assert nba.aps == S.atoms(f) and nba.aps != guard_order(nba.aps)


# --- permuted safety conjuncts: the same language ----------------------------------

_robot = st.sampled_from(ROBOTS)
_region = st.sampled_from(REGIONS)


def _safety(r1: str, r2: str, c1: str, c2: str, kind: int) -> S.Formula:
    a, b = _at(r1, c1), _at(r2, c2)
    return (S.G(S.Not(S.And(_at(r1, c1), _at(r2, c1)))),  # no collision
            S.G(S.Implies(a, S.X(S.Not(_at(r2, c1))))),  # no following
            S.G(S.Implies(a, S.X(S.Or(a, b)))),  # stay or move on
            S.W(S.Not(a), b),  # not there before
            S.G(S.Or(S.Not(a), S.Not(b))))[kind]


safety_conjuncts = st.lists(
    st.builds(_safety, _robot, _robot, _region, _region, st.integers(0, 4)),
    min_size=2, max_size=8)


def _letter():
    """Each robot in at most one region."""
    return st.tuples(*(st.sampled_from((None,) + REGIONS) for _ in ROBOTS)).map(
        lambda where: frozenset(f"{r}@{c}" for r, c in zip(ROBOTS, where, strict=True)
                                if c is not None))


_lasso = st.tuples(st.lists(_letter(), max_size=4),
                   st.lists(_letter(), min_size=1, max_size=4))


@settings(max_examples=examples(60), deadline=None)
@given(safety_conjuncts, st.randoms(use_true_random=False),
       st.lists(_lasso, min_size=6, max_size=6))
def test_permuted_conjuncts_give_the_same_language(parts, rnd, words):
    """Two orders of the same conjuncts (so of their first appearances): both
    automata accept exactly the lasso words on which the formula holds."""
    shuffled = list(parts)
    rnd.shuffle(shuffled)
    f, g = S.And(*parts), S.And(*shuffled)
    limit = guards_mod.TABLE_VARS
    guards_mod.TABLE_VARS = -1  # BDD guards however few propositions are named
    try:
        a, b = translate(f), translate(g)
    finally:
        guards_mod.TABLE_VARS = limit
    for prefix, cycle in words:
        expected = holds(f, prefix, cycle)
        assert accepts_lasso(a, prefix, cycle) == expected, (str(f), prefix, cycle)
        assert accepts_lasso(b, prefix, cycle) == expected, (str(g), prefix, cycle)
