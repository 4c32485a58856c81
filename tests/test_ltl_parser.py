"""LTL parser: docs/semantics.md syntax, precedence, printing round trip, errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples
from strategies import formulas

from ltlsym.errors import InputError, LtlSyntaxError
from ltlsym.ltl import syntax as S
from ltlsym.ltl.parser import describe_expected, parse

a, b, c = S.ap("a"), S.ap("b"), S.ap("c")
CORPUS = Path(__file__).resolve().parent / "data" / "ltl_corpus.tsv"


@settings(max_examples=examples(400))
@given(formulas(("a", "b", "c", "r@13", "uav1@dock"), max_depth=5))
def test_print_parse_round_trip(f):
    assert parse(str(f)) is f


@settings(max_examples=examples(100))
@given(st.text(min_size=1, max_size=8), formulas(max_depth=2))
def test_round_trip_with_arbitrary_names(name, f):
    g = S.U(S.ap(name), S.Not(f))
    assert parse(str(g)) is g


@pytest.mark.parametrize("text, expected", [
    ("a U b & c", S.And(S.U(a, b), c)),
    ("a & b U c", S.And(a, S.U(b, c))),
    ("a -> b -> c", S.Implies(a, S.Implies(b, c))),
    ("a <-> b <-> c", S.Equiv(S.Equiv(a, b), c)),
    ("a | b -> c", S.Implies(S.Or(a, b), c)),
    ("a -> b <-> c", S.Equiv(S.Implies(a, b), c)),
    ("a & b | c", S.Or(S.And(a, b), c)),
    ("!a U b", S.U(S.Not(a), b)),
    ("a U b U c", S.U(a, S.U(b, c))),
    ("a R b W c M a", S.R(a, S.W(b, S.M(c, a)))),
    ("X a U b", S.U(S.X(a), b)),
    ("FGa", S.F(S.G(a))),
    ("GFXa", S.G(S.F(S.X(a)))),
    ("[]<>a", S.G(S.F(a))),
    ("<>[]a", S.F(S.G(a))),
    ("!!a", S.Not(S.Not(a))),
    ("((a))", a),
    ("true & false", S.And(S.true, S.false)),
    ("1 | 0", S.Or(S.true, S.false)),
])
def test_precedence(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text, expected", [
    ("!a", S.Not(a)), ("~a", S.Not(a)),
    ("a & b", S.And(a, b)), ("a && b", S.And(a, b)), ("a /\\ b", S.And(a, b)),
    ("a | b", S.Or(a, b)), ("a || b", S.Or(a, b)), ("a \\/ b", S.Or(a, b)),
    ("a -> b", S.Implies(a, b)), ("a => b", S.Implies(a, b)),
    ("a <-> b", S.Equiv(a, b)), ("a <=> b", S.Equiv(a, b)),
    ("G a", S.G(a)), ("[] a", S.G(a)), ("F a", S.F(a)), ("<> a", S.F(a)),
    ("X a", S.X(a)), ("a U b", S.U(a, b)), ("a R b", S.R(a, b)),
    ("a W b", S.W(a, b)), ("a M b", S.M(a, b)),
])
def test_operator_spellings(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text, name", [
    ("r@13", "r@13"), ("uav1@dock", "uav1@dock"), ("_x9", "_x9"), ("aU", "aU"),
    ("trueish", "trueish"), ('"any text"', "any text"), ('"G"', "G"),
    ('"say \\"hi\\""', 'say "hi"'), ('"back\\\\slash"', "back\\slash"),
])
def test_propositions(text, name):
    assert parse(text) is S.ap(name)


def test_keywords_and_flattening():
    assert parse("true") is S.true and parse("false") is S.false
    assert parse("a & (b & c)") is parse("(a & b) & c") is S.And(a, b, c)
    assert parse("  G\n  F a  ") is S.G(S.F(a))


def _error(text: str, source=None) -> LtlSyntaxError:
    with pytest.raises(LtlSyntaxError) as info:
        parse(text, source=source)
    return info.value


@pytest.mark.parametrize("text, line, column, found", [
    ("G (a &", 1, 7, "end of input"),
    ("a U U b", 1, 5, "'U'"),
    ("", 1, 1, "end of input"),
    ("a $ b", 1, 3, "'$'"),
    ("(a", 1, 3, "end of input"),
    ("a b", 1, 3, "'b'"),
    ("a )", 1, 3, "')'"),
    ("a & (b | c", 1, 11, "end of input"),
    ("G (a &\n  & b)", 2, 3, "'&'"),
    ("A", 1, 1, "'A'"),
    ('"open', 1, 1, "'\"'"),
])
def test_error_positions(text, line, column, found):
    err = _error(text)
    assert (err.line, err.column) == (line, column)
    assert err.expected.endswith(f"found {found}")


def test_error_message_lists_what_was_expected():
    err = _error("G (a &")
    assert err.expected.startswith("a proposition, '(' or a unary operator")
    err = _error("(a b")
    assert err.expected.startswith("a binary operator or ')'")
    err = _error("a b")
    assert err.expected.startswith("a binary operator or end of input")


def test_error_shows_caret_and_source():
    err = _error("a U U b", source="spec.yaml: task")
    text = str(err)
    assert text.startswith("spec.yaml: task: syntax error at line 1, column 5")
    assert "\n  a U U b\n      ^" in text
    assert isinstance(err, InputError) and err.exit_code == 2


def test_describe_expected():
    assert describe_expected({"PROP", "LPAR", "NOT"}) == (
        "a proposition, '(' or a unary operator")
    assert describe_expected({"RPAR"}) == "')'"
    assert describe_expected(set()) == ""


def test_corpus_parses_and_round_trips():
    rows = CORPUS.read_text().splitlines()[1:]
    for row in rows:
        f = parse(row.split("\t")[1])
        assert parse(str(f)) is f
