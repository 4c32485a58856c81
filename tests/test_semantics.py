"""The lasso oracles: LTL semantics ``holds`` and NBA acceptance ``accepts_lasso``."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples
from strategies import formulas, lasso_words

from ltlsym.automata.nba import NBA, Cube, Edge, Guard
from ltlsym.automata.words import accepts_lasso
from ltlsym.ltl import syntax as S
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds, holds_at

E = frozenset()
A, B, AB = frozenset("a"), frozenset("b"), frozenset("ab")

SETTINGS = settings(max_examples=examples(200))


@pytest.mark.parametrize("text, prefix, cycle, expected", [
    ("G F a", [E], [A, E], True),
    ("F G a", [E], [A, E], False),
    ("F G a", [E, E], [A], True),
    ("G a", [A], [A, A], True),
    ("G a", [A], [A, E], False),
    ("F a", [E, E, E], [E, A], True),
    ("F a", [A], [E], True),
    ("F a", [E], [E], False),
    ("X a", [], [E, A], True),
    ("X a", [], [A, E], False),
    ("X X a", [], [E, A], False),
    ("X X a", [], [A, E], True),
    ("X X X a", [E], [E, A], False),
    ("X X X a", [E], [A, E], True),
    ("a U b", [A, A], [B], True),
    ("a U b", [A, E], [B], False),
    ("a U b", [B], [E], True),
    ("a U b", [], [A], False),
    ("a W b", [], [A], True),
    ("a W b", [A, E], [B], False),
    ("b R a", [], [A], True),
    ("b R a", [A], [AB, E], True),
    ("b R a", [A], [B, E], False),
    ("b M a", [], [A], False),
    ("b M a", [A], [AB], True),
    ("b M a", [A], [B], False),
    ("G (a -> X b)", [A, B], [E], True),
    ("G (a -> X b)", [A, E], [E], False),
    ("a <-> X a", [A, A], [E], True),
    ("a <-> X a", [A, E], [E], False),
    ("G (a | b) & G F !a", [], [A, B], True),
    ("true", [], [E], True),
    ("false", [], [E], False),
    ('"x y" & !r@13', [frozenset({"x y"})], [E], True),
])
def test_hand_checked_cases(text, prefix, cycle, expected):
    assert holds(parse(text), prefix, cycle) is expected


def test_holds_at_positions():
    f = parse("a")
    prefix, cycle = [E], [A, E]
    assert [holds_at(f, prefix, cycle, i) for i in range(3)] == [False, True, False]
    g = parse("G F a")
    assert all(holds_at(g, prefix, cycle, i) for i in range(3))


def test_empty_cycle_is_refused():
    with pytest.raises(ValueError):
        holds(parse("a"), [A], [])


@SETTINGS
@given(formulas(), lasso_words(), st.integers(0, 2), st.integers(1, 3))
def test_same_word_written_differently(f, word, extra_turns, repeat):
    """``u v^omega`` equals ``u v^k (v^m)^omega``: the oracle must agree."""
    prefix, cycle = word
    longer = list(prefix) + list(cycle) * extra_turns
    assert holds(f, prefix, cycle) == holds(f, longer, list(cycle) * repeat)


@SETTINGS
@given(formulas(max_depth=3), formulas(max_depth=3), lasso_words())
def test_expansion_laws(a, b, word):
    """Fixpoint characterisations and dualities, checked position-independently."""
    p, c = word
    h = lambda f: holds(f, p, c)  # noqa: E731
    assert h(S.U(a, b)) == h(S.Or(b, S.And(a, S.X(S.U(a, b)))))
    assert h(S.R(a, b)) == h(S.And(b, S.Or(a, S.X(S.R(a, b)))))
    assert h(S.Not(S.U(a, b))) == h(S.R(S.Not(a), S.Not(b)))
    assert h(S.W(a, b)) == h(S.Or(S.U(a, b), S.G(a)))
    assert h(S.M(a, b)) == h(S.U(b, S.And(a, b)))
    assert h(S.F(a)) == h(S.U(S.true, a))
    assert h(S.G(a)) == h(S.Not(S.F(S.Not(a))))
    assert h(S.Not(S.X(a))) == h(S.X(S.Not(a)))


# --- the NBA oracle on hand-built automata --------------------------------------


def _lit(p: str, positive: bool = True) -> Guard:
    cube = Cube(frozenset({p})) if positive else Cube(neg=frozenset({p}))
    return Guard((cube,))


def _nba(n, initial, accepting, edges, aps=("a",)) -> NBA:
    return NBA(aps, n, frozenset(initial), frozenset(accepting),
               tuple(Edge(s, g, d) for s, g, d in edges))


GF_A = _nba(2, [0], [1], [(0, _lit("a", False), 0), (0, _lit("a"), 1),
                          (1, _lit("a", False), 0), (1, _lit("a"), 1)])
FG_A = _nba(2, [0], [1], [(0, Guard.true(), 0), (0, _lit("a"), 1), (1, _lit("a"), 1)])
A_U_B = _nba(2, [0], [1], [(0, Guard((Cube(frozenset("a"), frozenset("b")),)), 0),
                           (0, _lit("b"), 1), (1, Guard.true(), 1)], aps=("a", "b"))
NO_ACCEPTING = _nba(1, [0], [], [(0, Guard.true(), 0)])
NO_INITIAL = _nba(1, [], [0], [(0, Guard.true(), 0)])
DEAD_END = _nba(2, [0], [1], [(0, _lit("a"), 1)])  # accepting state without a cycle


@pytest.mark.parametrize("nba, formula", [
    (GF_A, "G F a"), (FG_A, "F G a"), (A_U_B, "a U b"), (NO_ACCEPTING, "false"),
    (NO_INITIAL, "false"), (DEAD_END, "false"),
])
@settings(max_examples=examples(120))
@given(word=lasso_words(("a", "b")))
def test_accepts_lasso_on_hand_built_nbas(nba, formula, word):
    prefix, cycle = word
    assert accepts_lasso(nba, prefix, cycle) == holds(parse(formula), prefix, cycle)


def test_accepts_lasso_hand_cases():
    assert accepts_lasso(GF_A, [E], [A, E])
    assert not accepts_lasso(GF_A, [A, A], [E])
    assert accepts_lasso(FG_A, [E, E, A], [A])
    assert not accepts_lasso(FG_A, [A], [A, E])
    assert GF_A.accepts([], [A])
    with pytest.raises(ValueError):
        accepts_lasso(GF_A, [A], [])
