"""Negation normal form and the simplifier: language preservation and the rules."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples
from strategies import formulas, lasso_words, letters

from ltlsym.ltl import syntax as S
from ltlsym.ltl.nnf import is_nnf, negate, nnf
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.ltl.simplify import implies, is_eventual, is_universal, simplify

SETTINGS = settings(max_examples=examples(300))
WORDS = st.lists(lasso_words(), min_size=4, max_size=4)


def _same_language(f, g, words) -> None:
    for prefix, cycle in words:
        assert holds(f, prefix, cycle) == holds(g, prefix, cycle), (f, g, prefix, cycle)


@SETTINGS
@given(formulas(), WORDS)
def test_nnf_preserves_language(f, words):
    g = nnf(f)
    assert is_nnf(g)
    _same_language(f, g, words)
    _same_language(S.Not(f), negate(f), words)


@SETTINGS
@given(formulas(), WORDS)
def test_simplify_preserves_language(f, words):
    g = simplify(f)
    assert is_nnf(g)
    _same_language(f, g, words)


@settings(max_examples=examples(200))
@given(formulas(("a", "b", "c", "d"), max_depth=6))
def test_simplify_is_idempotent_and_never_grows(f):
    g = simplify(f)
    assert simplify(g) is g
    assert S.size(g) <= S.size(nnf(f))


def test_nnf_duals():
    cases = {
        "!X a": "X !a", "!F a": "G !a", "!G a": "F !a", "!(a U b)": "!a R !b",
        "!(a R b)": "!a U !b", "!(a W b)": "!a M !b", "!(a M b)": "!a W !b",
        "a -> b": "!a | b", "!(a -> b)": "a & !b", "!!a": "a", "!true": "false",
        "a <-> b": "a & b | !a & !b", "!(a <-> b)": "a & !b | !a & b",
        "F G a": "F G a", "a W b": "a W b",
    }
    for text, expected in cases.items():
        assert nnf(parse(text)) is parse(expected), text


# --- the rules, on propositions: what they produce -------------------------------

@pytest.mark.parametrize("text, expected", [
    ("F F a", "F a"), ("G G a", "G a"), ("X true", "true"), ("X false", "false"),
    ("F a | F b", "F (a | b)"), ("G a & G b", "G (a & b)"),
    ("G F a | G F b", "G F (a | b)"), ("F G a & F G b", "F G (a & b)"),
    ("X a U X b", "X (a U b)"), ("X a & X b", "X (a & b)"), ("X a | X b", "X (a | b)"),
    ("X a R X b", "X (a R b)"),
    ("a U (a U b)", "a U b"), ("(a U b) U b", "a U b"),
    ("F G F a", "G F a"), ("G F G a", "F G a"), ("X G F a", "G F a"),
    ("X F G a", "F G a"), ("a U F b", "F b"), ("a U G F b", "G F b"),
    ("a R G b", "G b"), ("a R F G b", "F G b"),
    ("a U false", "false"), ("a U true", "true"), ("true U b", "F b"),
    ("false U b", "b"), ("false R b", "G b"), ("true R b", "b"), ("a R false", "false"),
    ("a W false", "G a"), ("false W b", "b"), ("true W b", "true"),
    ("a M true", "F a"), ("true M b", "b"), ("a M false", "false"),
    ("a & a", "a"), ("a | a", "a"), ("a & !a", "false"), ("a | !a", "true"),
    ("a & (a | b)", "a"), ("a | (a & b)", "a"), ("a | F a", "F a"),
    ("a & G a", "G a"), ("b | a U b", "a U b"), ("F (a U b)", "F b"),
    ("G (a R b)", "G b"), ("(a U c) & (b U c)", "(a & b) U c"),
    ("(a U b) | (a U c)", "a U (b | c)"), ("G a & F !a", "false"),
    ("b & a", "a & b"), ("G F a & G F b", "G (F a & F b)"),
    ("F X a", "X F a"), ("G X a", "X G a"), ("G F X X a", "G F a"),
    ("F G X a", "F G a"), ("a U a", "a"), ("X (G F a & F G b)", "F G b & G F a"),
])
def test_rule_results(text, expected):
    assert simplify(parse(text)) is parse(expected)


def test_canonical_order_makes_equal_conjunctions_one_object():
    assert simplify(parse("c & (b | a) & X d")) is simplify(parse("X d & (a | b) & c"))
    assert simplify(parse("G F b | G F a")) is simplify(parse("G F a | G F b"))


# --- every rule, on random subformulas: language preserved --------------------------

RULES = {
    "FF": lambda x, y, z: (S.F(S.F(x)), S.F(x)),
    "GG": lambda x, y, z: (S.G(S.G(x)), S.G(x)),
    "F|F": lambda x, y, z: (S.Or(S.F(x), S.F(y)), S.F(S.Or(x, y))),
    "G&G": lambda x, y, z: (S.And(S.G(x), S.G(y)), S.G(S.And(x, y))),
    "GF|GF": lambda x, y, z: (S.Or(S.G(S.F(x)), S.G(S.F(y))), S.G(S.F(S.Or(x, y)))),
    "FG&FG": lambda x, y, z: (S.And(S.F(S.G(x)), S.F(S.G(y))), S.F(S.G(S.And(x, y)))),
    "XUX": lambda x, y, z: (S.U(S.X(x), S.X(y)), S.X(S.U(x, y))),
    "XRX": lambda x, y, z: (S.R(S.X(x), S.X(y)), S.X(S.R(x, y))),
    "XWX": lambda x, y, z: (S.W(S.X(x), S.X(y)), S.X(S.W(x, y))),
    "XMX": lambda x, y, z: (S.M(S.X(x), S.X(y)), S.X(S.M(x, y))),
    "X&X": lambda x, y, z: (S.And(S.X(x), S.X(y)), S.X(S.And(x, y))),
    "X|X": lambda x, y, z: (S.Or(S.X(x), S.X(y)), S.X(S.Or(x, y))),
    "aU(aUb)": lambda x, y, z: (S.U(x, S.U(x, y)), S.U(x, y)),
    "(aUb)Ub": lambda x, y, z: (S.U(S.U(x, y), y), S.U(x, y)),
    "FGF": lambda x, y, z: (S.F(S.G(S.F(x))), S.G(S.F(x))),
    "GFG": lambda x, y, z: (S.G(S.F(S.G(x))), S.F(S.G(x))),
    "XGF": lambda x, y, z: (S.X(S.G(S.F(x))), S.G(S.F(x))),
    "XFG": lambda x, y, z: (S.X(S.F(S.G(x))), S.F(S.G(x))),
    "F(aUb)": lambda x, y, z: (S.F(S.U(x, y)), S.F(y)),
    "G(aRb)": lambda x, y, z: (S.G(S.R(x, y)), S.G(y)),
    "F(aMb)": lambda x, y, z: (S.F(S.M(x, y)), S.F(S.And(x, y))),
    "G(aWb)": lambda x, y, z: (S.G(S.W(x, y)), S.G(S.Or(x, y))),
    "U&U": lambda x, y, z: (S.And(S.U(x, z), S.U(y, z)), S.U(S.And(x, y), z)),
    "U|U": lambda x, y, z: (S.Or(S.U(x, y), S.U(x, z)), S.U(x, S.Or(y, z))),
    "R&R": lambda x, y, z: (S.And(S.R(x, y), S.R(x, z)), S.R(x, S.And(y, z))),
    "R|R": lambda x, y, z: (S.Or(S.R(x, z), S.R(y, z)), S.R(S.Or(x, y), z)),
    "W&W": lambda x, y, z: (S.And(S.W(x, z), S.W(y, z)), S.W(S.And(x, y), z)),
    "W|W": lambda x, y, z: (S.Or(S.W(x, y), S.W(x, z)), S.W(x, S.Or(y, z))),
    "M&M": lambda x, y, z: (S.And(S.M(x, y), S.M(x, z)), S.M(x, S.And(y, z))),
    "M|M": lambda x, y, z: (S.Or(S.M(x, z), S.M(y, z)), S.M(S.Or(x, y), z)),
    "aU(Fb)": lambda x, y, z: (S.U(x, S.F(y)), S.F(y)),
    "aU(GFb)": lambda x, y, z: (S.U(x, S.G(S.F(y))), S.G(S.F(y))),
    "aR(Gb)": lambda x, y, z: (S.R(x, S.G(y)), S.G(y)),
    "aR(FGb)": lambda x, y, z: (S.R(x, S.F(S.G(y))), S.F(S.G(y))),
    "X(GFa&FGb)": lambda x, y, z: (S.X(S.And(S.G(S.F(x)), S.F(S.G(y)))),
                                   S.And(S.G(S.F(x)), S.F(S.G(y)))),
    "FX": lambda x, y, z: (S.F(S.X(x)), S.X(S.F(x))),
    "GX": lambda x, y, z: (S.G(S.X(x)), S.X(S.G(x))),
    "GFX": lambda x, y, z: (S.G(S.F(S.X(x))), S.G(S.F(x))),
    "trueUb": lambda x, y, z: (S.U(S.true, y), S.F(y)),
    "falseRb": lambda x, y, z: (S.R(S.false, y), S.G(y)),
    "aWfalse": lambda x, y, z: (S.W(x, S.false), S.G(x)),
    "aMtrue": lambda x, y, z: (S.M(x, S.true), S.F(x)),
    "a|Fa": lambda x, y, z: (S.Or(x, S.F(x)), S.F(x)),
    "a&(a|b)": lambda x, y, z: (S.And(x, S.Or(x, y)), x),
}


@pytest.mark.parametrize("rule", sorted(RULES))
@settings(max_examples=examples(20))
@given(x=formulas(max_depth=2), y=formulas(max_depth=2), z=formulas(max_depth=2),
       words=WORDS)
def test_rule_preserves_language(rule, x, y, z, words):
    lhs, rhs = RULES[rule](x, y, z)
    _same_language(lhs, rhs, words)
    _same_language(lhs, simplify(lhs), words)


# --- the classes the suffix rules rest on --------------------------------------------

@SETTINGS
@given(formulas(max_depth=4), lasso_words(), letters())
def test_eventual_and_universal_classes(f, word, letter):
    """Eventual: closed under prepending a letter; universal: under dropping one."""
    prefix, cycle = word
    longer = [letter] + list(prefix)
    g = nnf(f)
    if is_eventual(g) and holds(g, prefix, cycle):
        assert holds(g, longer, cycle)
    if is_universal(g) and holds(g, longer, cycle):
        assert holds(g, prefix, cycle)


@SETTINGS
@given(formulas(max_depth=3), formulas(max_depth=3), WORDS)
def test_syntactic_implication_is_sound(f, g, words):
    x, y = nnf(f), nnf(g)
    if implies(x, y):
        for prefix, cycle in words:
            assert not holds(x, prefix, cycle) or holds(y, prefix, cycle)
