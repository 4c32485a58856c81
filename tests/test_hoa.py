"""HOA v1 writing and reading (Spot's output verbatim), and dot output."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples
from strategies import lasso_words, propositional

from ltlsym.automata.dot import to_dot
from ltlsym.automata.hoa import label, read_hoa, to_hoa
from ltlsym.automata.nba import NBA, Cube, Edge, Guard
from ltlsym.automata.translate import translate
from ltlsym.automata.words import accepts_lasso
from ltlsym.errors import HoaError, InputError, ResourceLimit
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds

# --- fixtures: HOA text as Spot 2.x prints it -----------------------------------

SPOT_B_G_A_IMPLIES_F_B = """HOA: v1
name: "G(a -> Fb)"
States: 2
Start: 0
AP: 2 "a" "b"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc complete
properties: deterministic stutter-invariant
--BODY--
State: 0 {0}
[!0 | 1] 0
[0&!1] 1
State: 1
[1] 0
[!1] 1
--END--
"""

SPOT_TGBA_GF_A = """HOA: v1
name: "GFa"
States: 1
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels trans-acc complete
properties: deterministic stutter-invariant
--BODY--
State: 0
[0] 0 {0}
[!0] 0
--END--
"""

SPOT_TGBA_G_A = """HOA: v1
name: "Ga"
States: 1
Start: 0
AP: 1 "a"
acc-name: all
Acceptance: 0 t
properties: trans-labels explicit-labels state-acc deterministic
properties: stutter-invariant very-weak
--BODY--
State: 0
[0] 0
--END--
"""

SPOT_B_A_U_B = """HOA: v1
name: "a U b"
States: 2
Start: 1
AP: 2 "a" "b"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc deterministic
properties: stutter-invariant terminal
--BODY--
State: 0 {0}
[t] 0
State: 1
[1] 0
[0&!1] 1
--END--
"""

SPOT_B_FG_A = """HOA: v1
name: "FGa"
States: 2
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc stutter-invariant
properties: weak
--BODY--
State: 0
[t] 0
[0] 1
State: 1 {0}
[0] 1
--END--
"""

# GF(a & X b) as a transition-based automaton: marks on the edges that read b
# right after a (state 1 remembers that the last letter had a).
SPOT_TGBA_GF_A_AND_B = """HOA: v1
name: "GF(a & Xb)"
States: 2
Start: 0
AP: 2 "a" "b"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels trans-acc complete
--BODY--
State: 0
[!0] 0
[0] 1
State: 1
[!0&!1] 0
[0&1] 1 {0}
[!0&1] 0 {0}
[0&!1] 1
--END--
"""

ALIASES_AND_COMMENTS = """HOA: v1 /* written by hand */
tool: "spot" "2.11.6"
States: 1
Start: 0
AP: 2 "b" "a"
Alias: @a 1
Alias: @b 0
Alias: @ab @a & @b
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels trans-acc
spot.highlight.edges: 1 2 2 3
--BODY--
State: 0 "only"
[@ab] 0 {0}   /* both */
[!@ab] 0
--END--
"""

IMPLICIT_LABELS = """HOA: v1
States: 1
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: implicit-labels trans-acc
--BODY--
State: 0
0
0 {0}
--END--
"""

STATE_LABELS = """HOA: v1
States: 2
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: state-labels state-acc
--BODY--
State: [0] 0 {0}
0 1
State: [!0] 1
0 1
--END--
"""

TWO_STARTS = """HOA: v1
States: 2
Start: 0
Start: 1
AP: 2 "a" "b"
acc-name: all
Acceptance: 0 t
properties: trans-labels explicit-labels state-acc
--BODY--
State: 0
[0] 0
State: 1
[(1 | f) & t] 1
--END--
"""

FIXTURES = [
    (SPOT_B_G_A_IMPLIES_F_B, "G (a -> F b)", 2),
    (SPOT_TGBA_GF_A, "G F a", 2),
    (SPOT_TGBA_G_A, "G a", 1),
    (SPOT_B_A_U_B, "a U b", 2),
    (SPOT_B_FG_A, "F G a", 2),
    (SPOT_TGBA_GF_A_AND_B, "G F (a & X b)", None),
    (ALIASES_AND_COMMENTS, "G F (a & b)", 2),
    (IMPLICIT_LABELS, "G F a", 2),
    (STATE_LABELS, "a & G F a", 2),
    (TWO_STARTS, "G a | G b", 2),
]


@pytest.mark.parametrize("text, formula, states", FIXTURES)
@settings(max_examples=examples(60))
@given(word=lasso_words(("a", "b")))
def test_read_spot_output(text, formula, states, word):
    nba = read_hoa(text)
    if states is not None:
        assert nba.num_states == states
    prefix, cycle = word
    assert accepts_lasso(nba, prefix, cycle) == holds(parse(formula), prefix, cycle)


def test_transition_based_gfa_split_into_two_states():
    nba = read_hoa(SPOT_TGBA_GF_A)
    assert nba.aps == ("a",)
    assert nba.num_states == 2 and len(nba.initial) == 1 and len(nba.accepting) == 1
    (q0,) = nba.initial
    (acc,) = nba.accepting
    assert q0 != acc
    a, e = frozenset("a"), frozenset()
    assert nba.post(q0, a) == [acc] and nba.post(q0, e) == [q0]
    assert nba.post(acc, a) == [acc] and nba.post(acc, e) == [q0]


def test_state_based_input_keeps_states_and_names():
    nba = read_hoa(SPOT_B_G_A_IMPLIES_F_B)
    assert nba.initial == {0} and nba.accepting == {0}
    assert nba.aps == ("a", "b")
    read = read_hoa(ALIASES_AND_COMMENTS)
    assert read.aps == ("b", "a") and "only" in read.names


def test_parallel_edges_are_merged():
    nba = read_hoa(SPOT_B_A_U_B)
    pairs = [(e.src, e.dst) for e in nba.edges]
    assert len(pairs) == len(set(pairs))
    merged = read_hoa(IMPLICIT_LABELS.replace("0\n0 {0}", "0 {0}\n0 {0}"))
    # both valuations go to the accepting copy: one edge with guard true
    (acc,) = merged.accepting
    assert [e.guard.is_true for e in merged.out_edges(acc)] == [True]


# --- writing, and reading back ---------------------------------------------------


def _guards(aps):
    literal = st.sampled_from([(p, s) for p in aps for s in (True, False)])
    cube = st.lists(literal, max_size=2).map(
        lambda lits: Cube(frozenset(p for p, s in lits if s),
                          frozenset(p for p, s in lits if not s)))
    cube = cube.filter(lambda c: c.pos.isdisjoint(c.neg))
    return st.lists(cube, min_size=1, max_size=3).map(
        lambda cs: Guard(tuple(sorted(set(cs)))))


@st.composite
def nbas(draw, aps=("a", "b")):
    """Random NBAs with 1-4 states; at most one edge per state pair."""
    n = draw(st.integers(1, 4))
    states = st.integers(0, n - 1)
    initial = draw(st.frozensets(states, min_size=1))
    accepting = draw(st.frozensets(states))
    pairs = draw(st.lists(st.tuples(states, states), unique=True, max_size=8))
    edges = tuple(Edge(s, draw(_guards(aps)), d) for s, d in sorted(pairs))
    names = tuple(draw(st.sampled_from([str(q), f"s{q}", f'q "{q}"']))
                  for q in range(n))
    return NBA(aps, n, initial, accepting, edges, names)


@st.composite
def expression_nbas(draw, aps=("a", "b", "c")):
    """Random NBAs whose guards are arbitrary propositional formulas."""
    n = draw(st.integers(1, 3))
    states = st.integers(0, n - 1)
    pairs = draw(st.lists(st.tuples(states, states), unique=True, max_size=6))
    edges = tuple(Edge(s, Guard(draw(propositional(aps, max_leaves=8))), d)
                  for s, d in sorted(pairs))
    return NBA(aps, n, draw(st.frozensets(states, min_size=1)),
               draw(st.frozensets(states)), edges)


def _all_letters(aps):
    return [frozenset(p for i, p in enumerate(aps) if k >> i & 1)
            for k in range(1 << len(aps))]


@settings(max_examples=examples(150))
@given(expression_nbas())
def test_expression_labels_round_trip(nba):
    """Guards written as expressions (``->`` and ``<->`` spelt with ``! & |``)
    read back as equivalent guards on the same state pairs."""
    back = read_hoa(to_hoa(nba))
    assert back.num_states == nba.num_states and back.initial == nba.initial
    letters = _all_letters(nba.aps)
    for q in nba.states:
        for letter in letters:
            assert sorted(back.post(q, letter)) == sorted(nba.post(q, letter))


@settings(max_examples=examples(200))
@given(propositional(("a", "b", "c"), max_leaves=12), st.randoms())
def test_label_text_reads_back(f, rng):
    """A label printed with redundant parentheses and spaces, or as written by
    :func:`label`, reads as an equivalent guard."""
    index = {"a": 0, "b": 1, "c": 2}
    tight = label(f, index)
    loose = "".join(f"( {c} )" if c.isdigit() and rng.random() < 0.3 else c
                    for c in tight)
    for text in (tight, loose):
        hoa = SPOT_TGBA_G_A.replace('AP: 1 "a"', 'AP: 3 "a" "b" "c"').replace(
            "[0] 0", f"[{text}] 0")
        nba = read_hoa(hoa)
        for letter in _all_letters(("a", "b", "c")):
            assert bool(nba.post(0, letter)) == holds(f, [], [letter]), text


def test_labels_are_not_expanded():
    """The automaton of 60 two-literal clauses (a DNF of 2^60 cubes) is written
    with a label of 60 clauses, and read back with it."""
    clauses = [f"(p{2 * i} | !p{2 * i + 1})" for i in range(60)]
    nba = translate(parse("G (" + " & ".join(clauses) + ")"))
    text = to_hoa(nba)
    (line,) = [x for x in text.splitlines() if x.startswith("[")]
    assert line.count("|") == 60 and len(line) < 60 * 16
    back = read_hoa(text)
    assert back.edges[0].guard.formula is nba.edges[0].guard.formula


@settings(max_examples=examples(150))
@given(nbas(), st.lists(lasso_words(("a", "b")), min_size=4, max_size=4))
def test_write_read_round_trip(nba, words):
    back = read_hoa(to_hoa(nba, name="random"))
    assert back.num_states == nba.num_states
    assert back.initial == nba.initial and back.accepting == nba.accepting
    assert back.names == nba.names
    for prefix, cycle in words:
        assert accepts_lasso(back, prefix, cycle) == accepts_lasso(nba, prefix, cycle)


def test_written_header_and_labels():
    nba = read_hoa(SPOT_B_G_A_IMPLIES_F_B)
    text = to_hoa(nba, name="G(a -> Fb)")
    lines = text.splitlines()
    assert lines[:4] == ["HOA: v1", 'name: "G(a -> Fb)"', "States: 2", "Start: 0"]
    assert 'AP: 2 "a" "b"' in lines and "acc-name: Buchi" in lines
    assert "Acceptance: 1 Inf(0)" in lines
    assert "properties: state-acc trans-labels explicit-labels" in lines
    assert "State: 0 {0}" in lines and "[0&!1] 1" in lines
    assert "[!0 | 1] 0" in lines or "[1 | !0] 0" in lines
    assert lines[-1] == "--END--" and "--BODY--" in lines
    assert nba.to_hoa() == to_hoa(nba)


def test_write_quotes_odd_names():
    nba = NBA(('say "hi"',), 1, frozenset({0}), frozenset({0}),
              (Edge(0, Guard.true(), 0),), ('a "b"',))
    text = to_hoa(nba)
    assert 'AP: 1 "say \\"hi\\""' in text and 'State: 0 "a \\"b\\"" {0}' in text
    assert "[t] 0" in text
    assert read_hoa(text).aps == ('say "hi"',)


# --- errors ----------------------------------------------------------------------


@pytest.mark.parametrize("text, message", [
    ("States: 1\n", "line 1: expected 'HOA: v1'"),
    (SPOT_TGBA_GF_A.replace("Acceptance: 1 Inf(0)", "Acceptance: 2 Inf(0)&Inf(1)"),
     "line 7: unsupported acceptance condition"),
    (SPOT_TGBA_GF_A.replace("Acceptance: 1 Inf(0)", "Acceptance: 1 Fin(0)"),
     "line 7: unsupported acceptance condition"),
    (SPOT_TGBA_GF_A.replace("[!0] 0", "[!0] 0&0"), "line 13: alternating"),
    (SPOT_TGBA_GF_A.replace("[!0] 0", "[!0] 3"), "line 13: state 3 out of range"),
    (SPOT_TGBA_GF_A.replace("[!0] 0", "[!1] 0"), "line 13: AP index 1 out of range"),
    (SPOT_TGBA_GF_A.replace("[!0] 0", "[@x] 0"), "line 13: undefined alias @x"),
    (SPOT_TGBA_GF_A.replace("--END--", ""), "expected 'State:' or '--END--'"),
    (SPOT_TGBA_GF_A.replace("[0] 0", "[0 0"), "line 12: expected ']'"),
    (SPOT_TGBA_GF_A.replace("HOA: v1", "HOA: v2"), "only HOA v1"),
    (SPOT_TGBA_GF_A + "junk", "expected end of input"),
    (SPOT_TGBA_GF_A.replace("Start: 0", "Start: 0\nFoo: 1"), "unsupported header"),
    (SPOT_TGBA_GF_A.replace("State: 0", "State: 0 $"), "line 11: unexpected character"),
])
def test_errors_name_the_line(text, message):
    with pytest.raises(HoaError) as info:
        read_hoa(text)
    assert message in str(info.value)
    assert isinstance(info.value, InputError)


# --- dot -------------------------------------------------------------------------


def test_dot_output():
    nba = read_hoa(SPOT_B_FG_A)
    dot = to_dot(nba)
    assert dot.startswith("digraph nba {") and dot.rstrip().endswith("}")
    assert "init0 -> 0;" in dot
    assert '1 [label="1", shape=doublecircle];' in dot
    assert '0 [label="0", shape=circle];' in dot
    assert '0 -> 1 [label="a"];' in dot and '0 -> 0 [label="true"];' in dot
    assert nba.to_dot() == dot


# --- hostile input: bounded work, a clear error with the line ----------------------

HOSTILE_BASE = SPOT_TGBA_GF_A.replace("[0] 0 {0}", "[LABEL] 0 {0}")


@pytest.mark.parametrize("text, message", [
    (HOSTILE_BASE.replace("States: 1", "States: 1000000000000").replace(
        "LABEL", "0"), "line 3: States: 1000000000000 is more than an input of "
     "this length can describe"),
    (HOSTILE_BASE.replace("States: 1\n", "").replace("LABEL", "0").replace(
        "[!0] 0", "[!0] 99999999999"), "line 12: state 99999999999 is more than"),
    (HOSTILE_BASE.replace("LABEL", "(0 & (!0 | " * 3000 + "0" + "))" * 3000),
     "line 12: label nested more than"),
    (HOSTILE_BASE.replace("LABEL", "1" * 5000), "line 12: number 1111"),
    (HOSTILE_BASE.replace("LABEL", "(" * 10 + "0"), "line 12: expected ')'"),
    (HOSTILE_BASE.replace("LABEL", "0").replace('AP: 1 "a"', "AP: 99999999999"),
     "line 6: expected a quoted AP name"),
])
def test_hostile_input_is_refused_with_the_line(text, message):
    with pytest.raises(HoaError) as info:
        read_hoa(text)
    assert message in str(info.value)


def test_nested_parentheses_and_negations_read():
    """5000 nested parentheses or ``!`` are fine: no recursion, and they add no
    depth to the guard."""
    for lab in ("(" * 5000 + "0" + ")" * 5000, "!" * 5001 + "0"):
        nba = read_hoa(HOSTILE_BASE.replace("LABEL", lab))
        assert accepts_lasso(nba, [], [frozenset()]) == (lab[0] == "!")


def test_read_hoa_honours_limits():
    with pytest.raises(ResourceLimit):
        read_hoa(SPOT_TGBA_GF_A, limits=Limits(max_memory=1))


HOSTILE_CALL = """
import sys
import ltlsym
from ltlsym.errors import LtlsymError
try:
    ltlsym.read_hoa(open(sys.argv[1]).read())
except LtlsymError as err:
    print(err, file=sys.stderr)
    sys.exit(err.exit_code)
"""


@pytest.mark.parametrize("name, text", [
    ("huge header", HOSTILE_BASE.replace("States: 1", "States: 1000000000000")
     .replace("LABEL", "0")),
    ("5000 nested parentheses", HOSTILE_BASE.replace(
        "LABEL", "(" * 5000 + "0 & (!0 | " * 2500 + "0" + ")" * 7500)),
    ("a million states named", HOSTILE_BASE.replace("States: 1\n", "").replace(
        "LABEL", "0").replace("[!0] 0", "[!0] 999999")),
])
def test_hostile_input_in_bounded_time_and_memory(tmp_path, name, text):
    """``ltlsym.read_hoa`` on hostile text, in a child under limits: exit 2
    (bad input) with a one-line error, within 10 s and 300 MB."""
    from test_ltl_hostile import run_limited

    path = tmp_path / "hostile.hoa"
    path.write_text(text)
    code, _, err, seconds, rss = run_limited(["-c", HOSTILE_CALL, str(path)],
                                             wall=10, memory=1024 << 20)
    assert code == 2, (name, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert seconds < 10 and rss < 300 << 20
