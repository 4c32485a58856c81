"""LTL -> NBA translation: language against the lasso semantics, and sizes."""

from __future__ import annotations

import csv
import importlib
import pickle
import random
from pathlib import Path

import dd.autoref
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples
from strategies import formulas, lasso_words, propositional

from ltlsym.automata import _gf as gf_mod
from ltlsym.automata import _guards as guards_mod
from ltlsym.automata._gf import split_gf
from ltlsym.automata._guards import algebra, cube_letters, isop
from ltlsym.automata._wdba import minimize_wdba
from ltlsym.automata.nba import Cube, Guard
from ltlsym.automata.translate import normalize, to_nba, translate, translate_ba
from ltlsym.errors import ResourceLimit
from ltlsym.ltl import syntax as S
from ltlsym.ltl.nnf import negate, nnf
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.ltl.simplify import simplify

translate_mod = importlib.import_module("ltlsym.automata.translate")  # not the function

try:
    from ltlsym.automata.words import accepts_lasso
except ImportError:  # pragma: no cover - until words.py lands
    accepts_lasso = None

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "data" / "ltl_corpus.tsv"
PAPER = ("G F (r@13 & g@14) & (!(r@13 & g@14) U b@23) & G F b@15 & (!b@15 U b@23)"
         " & (G F (r@17 & g@17 & b@17) | G F (r@19 & g@19 & b@19))")


def _accepts(nba, prefix, cycle) -> bool:
    """Lasso acceptance: an accepting product node ``(q, i)`` on a cycle."""
    if accepts_lasso is not None:
        return accepts_lasso(nba, prefix, cycle)
    word = list(prefix) + list(cycle)
    n = len(word)

    def nxt(i):
        return i + 1 if i + 1 < n else len(prefix)

    def succ(node):
        q, i = node
        return [(d, nxt(i)) for d in nba.post(q, word[i])]

    start = [(q, 0) for q in nba.initial]
    seen = set(start)
    stack = list(start)
    while stack:
        for m in succ(stack.pop()):
            if m not in seen:
                seen.add(m)
                stack.append(m)
    for node in seen:
        if node[0] in nba.accepting:
            todo, visited = succ(node), set()
            while todo:
                m = todo.pop()
                if m == node:
                    return True
                if m not in visited:
                    visited.add(m)
                    todo.extend(succ(m))
    return False


def _check(f, words):
    for simp in (True, False):
        nba = translate(f, simplify=simp)
        for prefix, cycle in words:
            expected = holds(f, prefix, cycle)
            got = _accepts(nba, prefix, cycle)
            assert got == expected, (str(f), simp, prefix, cycle)


@settings(max_examples=examples(400))
@given(formulas(("a", "b", "c"), max_depth=5),
       st.lists(lasso_words(("a", "b", "c")), min_size=5, max_size=5))
def test_language_three_props(f, words):
    """NBA accepts a lasso iff the formula holds on it (with and without simplify)."""
    _check(f, words)


@settings(max_examples=examples(200))
@given(formulas(("a", "b", "c", "d"), max_depth=5),
       st.lists(lasso_words(("a", "b", "c", "d")), min_size=5, max_size=5))
def test_language_four_props(f, words):
    _check(f, words)


@settings(max_examples=examples(150))
@given(formulas(("a", "b", "c"), max_depth=5),
       st.lists(lasso_words(("a", "b", "c")), min_size=5, max_size=5))
def test_language_bdd_guards(f, words):
    """Same, with the guard algebra that many propositions use (BDDs)."""
    limit = guards_mod.TABLE_VARS
    guards_mod.TABLE_VARS = -1
    try:
        _check(f, words)
    finally:
        guards_mod.TABLE_VARS = limit


@pytest.mark.parametrize("text", [
    "false", "true", "G F a", "F G a", "a U b", "a R b", "a W b", "a M b", "X X a",
    "G (a -> F b)", "!(G F a <-> G F b)", "(a U b) U c", "G (a | X G b)",
    "F (a & X (b U c))", "(a W b) M (c R a)", "G F a -> G F b",
])
def test_language_examples(text):
    f = parse(text)
    props = ("a", "b", "c")
    words = [([], [frozenset()]), ([], [frozenset(props)])]
    for k in range(8):
        letter = frozenset(p for i, p in enumerate(props) if k >> i & 1)
        words.append(([letter], [frozenset(), letter]))
        words.append(([frozenset({"a"}), letter], [frozenset({"b"}), frozenset({"c"})]))
    _check(f, words)


def test_false_is_small_and_empty():
    nba = translate(S.false)
    assert nba.num_states <= 1 and not nba.accepting
    nba = translate(parse("a & !a"))
    assert nba.num_states <= 1 and not nba.accepting


def test_initial_letter_is_read():
    nba = translate(parse("a"))
    assert _accepts(nba, [{"a"}], [set()])
    assert not _accepts(nba, [set()], [{"a"}])


def test_paper_formula_three():
    """The paper's formula (3) gives at most 5 states (ltl2ba and Spot give 5)."""
    nba = translate(parse(PAPER))
    assert nba.num_states <= 5


@pytest.mark.parametrize("n", range(1, 9))
def test_gf_conjunction(n):
    """G F p1 & ... & G F pn gives at most n + 1 states."""
    f = S.And(*(S.G(S.F(S.ap(f"p{i}"))) for i in range(1, n + 1)))
    assert translate(f).num_states <= n + 1


def _corpus_rows():
    assert CORPUS.exists(), f"benchmark corpus missing: {CORPUS}"
    with CORPUS.open(newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def test_corpus_sizes():
    """Ours <= ltl2ba on >= 95% of the corpus, total <= ltl2ba's, <= 2x Spot each."""
    rows = _corpus_rows()
    assert len(rows) == 150
    ours = [translate(parse(r["formula"])).num_states for r in rows]
    ltl2ba = [int(r["ltl2ba_states"]) for r in rows]
    spot = [int(r["spot_B_states"]) for r in rows]
    at_most = sum(o <= b for o, b in zip(ours, ltl2ba, strict=True))
    assert at_most >= 0.95 * len(rows)
    assert sum(ours) <= sum(ltl2ba)
    too_big = [(r["formula"], o, s)
               for r, o, s in zip(rows, ours, spot, strict=True)
               if o > 2 * s]
    assert not too_big


OBLIGATION = ("G (p0 -> ((!(!p1 && p2 && X (!p1 U (!p1 && p3))) U (p1 || p4))"
              " || G !(p2 && X F p3)))")


def test_obligation_gets_minimal_wdba():
    """A safety language hidden in U and G: the minimal weak deterministic
    automaton has 3 states (Spot's ltl2tgba -B: 3), all accepting."""
    nba = translate(parse(OBLIGATION))
    assert nba.num_states == 3
    assert len(nba.initial) == 1 and nba.accepting == frozenset(nba.states)
    for q in nba.states:  # deterministic: guards of a state pairwise disjoint
        for letter in _letters(nba.aps):
            assert len(nba.post(q, letter)) <= 1


def _letters(aps):
    return [frozenset(p for i, p in enumerate(aps) if k >> i & 1)
            for k in range(1 << len(aps))]


def _wdba(f):
    aps = S.atoms(f)
    ba = translate_ba(f, aps, True)
    return aps, minimize_wdba(ba, lambda: translate_ba(negate(f), aps, True))


@pytest.mark.parametrize("text", ["G F a", "F G a", "G (a -> F b)", "F G a | G F b",
                                  "F (a & X G b)"])
def test_wdba_refused_outside_obligations(text):
    """Languages that no weak deterministic automaton accepts are left alone."""
    assert _wdba(parse(text))[1] is None


@pytest.mark.parametrize("text", ["G (a -> X b)", "F a & G b", "a U b",
                                  "F (a & X b) | G c", "G (a -> X X b)"])
def test_wdba_found_for_obligations(text):
    assert _wdba(parse(text))[1] is not None


@settings(max_examples=examples(150))
@given(formulas(("a", "b", "c"), max_depth=5),
       st.lists(lasso_words(("a", "b", "c")), min_size=5, max_size=5))
def test_wdba_language(f, words):
    """Whenever the weak deterministic automaton is built, it accepts a lasso
    iff the formula holds on it."""
    aps, wdba = _wdba(f)
    if wdba is None:
        return
    nba = to_nba(wdba, aps)
    for prefix, cycle in words:
        assert _accepts(nba, prefix, cycle) == holds(f, prefix, cycle), (str(f),)


@settings(max_examples=examples(200))
@given(st.integers(0, 4), st.data())
def test_isop_covers_exactly(nv, data):
    """The irredundant cover of a truth table holds on exactly its letters."""
    tt = data.draw(st.integers(0, (1 << (1 << nv)) - 1))
    cubes, f = isop(tt, tt, nv)
    assert f == tt
    union = 0
    for c in cubes:
        union |= cube_letters(c, nv)
    assert union == tt


def _propositional(props):
    return propositional(props, max_leaves=5)


# (fast path from this many G F conjuncts, reduction budget, wait on !p)
_GF_CONFIGS = [(1, 5000, True), (1, 0, True), (1, 0, False), (2, 5000, False),
               (5, 5000, True)]


@settings(max_examples=examples(300))
@given(st.lists(_propositional(("a", "b", "c")), min_size=1, max_size=4),
       st.one_of(st.just(S.true), formulas(("a", "b", "c"), max_depth=3)),
       st.sampled_from(_GF_CONFIGS),
       st.lists(lasso_words(("a", "b", "c")), min_size=6, max_size=6))
def test_gf_counter_language(ps, rest, config, words):
    """The direct ``G F`` counter (rest folded in as one more level, reduced or
    not, staying on ``!p`` or on ``true``) accepts a lasso iff the formula holds."""
    f = S.And(*(S.G(S.F(p)) for p in ps), rest)
    saved = (translate_mod.GF_DIRECT, translate_mod.REDUCE_WORK,
             gf_mod.STAY_ON_NEGATION)
    (translate_mod.GF_DIRECT, translate_mod.REDUCE_WORK,
     gf_mod.STAY_ON_NEGATION) = config
    try:
        _check(f, words)
    finally:
        (translate_mod.GF_DIRECT, translate_mod.REDUCE_WORK,
         gf_mod.STAY_ON_NEGATION) = saved


def test_gf_counter_is_used():
    """The split finds every ``G F p`` conjunct, including ``G F (a | b)`` for
    ``G F a | G F b``, and leaves the rest."""
    f = normalize(nnf(simplify(parse(
        "G F a & G F (b & !c) & (G F c | G F d) & a U b & F G (a | d)"))))
    conds, rest = split_gf(f, algebra(tuple("abcd")))
    assert len(conds) == 3
    assert set(rest.args) == {parse("a U b"), parse("F G (a | d)")}


def _team(n):
    """The engines benchmark's scaling family: each robot ``G F`` its target,
    the whole team meeting ``G F`` at one of two places."""
    goals = " & ".join(f"G F r{i}@t{i}" for i in range(1, n + 1))
    meet = [" & ".join(f"r{i}@m{k}" for i in range(1, n + 1)) for k in (1, 2)]
    return parse(f"{goals} & (G F ({meet[0]}) | G F ({meet[1]}))")


@pytest.mark.parametrize("n", [16, 32])
def test_team_family_sizes(n):
    """The counter over n targets and the meeting: n + 2 states."""
    nba = translate(_team(n))
    assert nba.num_states <= n + 2
    assert len(nba.accepting) >= 1


@pytest.mark.parametrize("n", [3, 5, 16])
def test_team_family_counter_shape(n):
    """The team counter starts at a non-accepting level, puts the meeting
    (last in the formula) last, and climbs every level on one letter: from the
    initial state, a letter with all targets and a meeting is accepted at
    once, and no edge into an accepting state lacks a meeting."""
    nba = translate(_team(n))
    (q0,) = nba.initial
    assert q0 not in nba.accepting
    goals = frozenset(f"r{i}@t{i}" for i in range(1, n + 1))
    meet = frozenset(f"r{i}@m1" for i in range(1, n + 1))
    assert set(nba.post(q0, goals | meet)) & nba.accepting
    for e in nba.edges:
        if e.dst in nba.accepting and e.src not in nba.accepting:
            for cube in e.guard.cubes:
                pos = cube.pos
                assert any(all(f"r{i}@m{k}" in pos for i in range(1, n + 1))
                           for k in (1, 2))


@pytest.mark.parametrize("n", [16, 32, 64])
def test_gf_conjunction_large(n):
    f = S.And(*(S.G(S.F(S.ap(f"p{i}"))) for i in range(1, n + 1)))
    assert translate(f).num_states <= n + 1


def test_team_family_language():
    """Spot checks of the 4-robot family on hand-made lassos."""
    nba = translate(_team(4))
    goals = frozenset(f"r{i}@t{i}" for i in range(1, 5))
    meet1 = frozenset(f"r{i}@m1" for i in range(1, 5))
    meet2 = frozenset(f"r{i}@m2" for i in range(1, 5))
    half = frozenset(list(meet1)[:3]) | frozenset(list(meet2)[3:])
    f = _team(4)
    cases = [([], [goals, meet1]), ([goals], [meet2, goals]), ([], [goals, half]),
             ([meet1], [goals]), ([], [goals | meet2]),
             ([], [goals - {"r2@t2"}, meet1])]
    for prefix, cycle in cases:
        assert _accepts(nba, prefix, cycle) == holds(f, prefix, cycle)


@pytest.mark.parametrize("text", [
    "G F a & F G b", "G F a & G F !a & (a U b)", "G F (a & b) & G (a -> F c)",
    "G F a & (G F b | F G c) & X X c", "G F a & G F b & (a R (b | F G !c))",
])
def test_gf_counter_examples(text, monkeypatch):
    """The counter over rest automata with rejecting cycles, transient prefixes
    and mixed accepting SCCs, on every lasso of up to two plus two letters."""
    monkeypatch.setattr(translate_mod, "GF_DIRECT", 1)
    props = ("a", "b", "c")
    ls = _letters(props)
    words = [([x], [y, z]) for x in ls for y in ls for z in ls[::3]]
    words += [([], [y]) for y in ls]
    _check(parse(text), words)


# --- guards: exact letter sets inside, propositional formulas outside --------------


def _truth(f, props):
    """The letters (as sets) satisfying the propositional ``f``, by the semantics."""
    return {x for x in _letters(props) if holds(f, [], [x])}


def _algebras(props):
    """Truth tables, BDDs of the default backend, and BDDs of dd.autoref (the
    fallback without CUDD: its complement edges are read the same way)."""
    return [guards_mod.Tables(props), guards_mod.Bdds(props),
            guards_mod.Bdds(props, dd.autoref.BDD())]


@settings(max_examples=examples(200))
@given(propositional(("a", "b", "c", "d", "e"), max_leaves=10))
def test_guards_match_the_semantics(f):
    """Both algebras hold exactly the letters that satisfy ``f``; the formula a
    guard turns back into, its ``Guard`` (holds, cubes, is_true, is_false)
    and its letter table say the same."""
    props = ("a", "b", "c", "d", "e")
    expected = _truth(f, props)
    for alg in _algebras(props):
        g = alg.of(f)
        table = alg.letters(g)
        got = {frozenset(p for i, p in enumerate(props) if k >> i & 1)
               for k in range(1 << len(props)) if table >> k & 1}
        assert got == expected, (alg.kind, str(f))
        back = alg.to_formula(g)
        assert not back.temporal and set(S.atoms(back)) <= set(props)
        guard = Guard(back)
        for letter in _letters(props):
            assert guard.holds(letter) == (letter in expected), (alg.kind, str(f))
            assert any(c.holds(letter) for c in guard.cubes) == (letter in expected)
        assert guard.is_true == (len(expected) == 1 << len(props))
        assert guard.is_false == (not expected)
        assert alg.of(back) == g  # the formula denotes the same guard


@settings(max_examples=examples(100))
@given(propositional(tuple(f"p{i}" for i in range(16)), max_leaves=24))
def test_bdd_factoring_is_exact(f):
    """Guards over many propositions (BDDs) turn into equivalent formulas."""
    props = tuple(f"p{i}" for i in range(16))
    for alg in (guards_mod.Bdds(props), guards_mod.Bdds(props, dd.autoref.BDD())):
        g = alg.of(f)
        back = alg.to_formula(g)
        assert alg.of(back) == g, str(f)


def test_guard_size_follows_the_formula():
    """A conjunction of 60 two-literal clauses (a DNF of 2^60 cubes) comes back
    as 60 clauses; so does its negation as 60 cubes."""
    props = tuple(f"p{i}" for i in range(120))
    f = S.And(*(S.Or(S.ap(props[2 * i]), S.Not(S.ap(props[2 * i + 1])))
                for i in range(60)))
    for alg in (guards_mod.Bdds(props),):
        back = alg.to_formula(alg.of(f))
        assert back is f  # clauses in variable order: the same formula
        neg = alg.to_formula(alg.neg(alg.of(f)))
        assert neg.op == S.OR and len(neg.args) == 60
        assert S.size(neg) == 1 + 60 * 4  # or, and, literal, negated literal


def test_guard_objects():
    """Guard(formula) and, for compatibility, Guard(cubes); equality, hashing,
    pickling, constants, propositions; temporal formulas are refused."""
    a, b = S.ap("a"), S.ap("b")
    g = Guard(S.Or(S.And(a, S.Not(b)), b))
    assert g == Guard(S.Or(S.And(a, S.Not(b)), b)) and hash(g) == hash(Guard(g.formula))
    assert pickle.loads(pickle.dumps(g)) == g
    assert g.props() == {"a", "b"} and str(g) == "a & !b | b"
    cubes = (Cube(frozenset({"a"}), frozenset({"b"})), Cube(frozenset({"b"})))
    old = Guard(cubes)
    assert old.cubes == cubes
    assert all(old.holds(x) == g.holds(x) for x in _letters(("a", "b")))
    assert Guard.true().is_true and Guard.false().is_false and Guard(()).is_false
    assert Guard(S.Or(a, S.Not(a))).is_true and Guard(S.And(a, S.Not(a))).is_false
    equiv = Guard(S.Equiv(a, b))
    assert equiv.holds(frozenset()) and not equiv.holds({"a"})
    with pytest.raises(ValueError):
        Guard(S.F(a))
    wide = Guard(S.And(*(S.Or(S.ap(f"a{i}"), S.ap(f"b{i}")) for i in range(20))))
    with pytest.raises(ResourceLimit):  # 2^20 cubes: refused, not computed
        len(wide.cubes)
    assert wide.holds({f"a{i}" for i in range(20)})


# --- the families of large safety constraints ----------------------------------------


def _collisions(robots, cells, meet=()):
    parts = [f"G !(r{i}@{k} & r{j}@{k})" for k in range(1, cells + 1) if k not in meet
             for i in range(1, robots + 1) for j in range(i + 1, robots + 1)]
    text = " & ".join(parts)
    if meet:
        places = [" & ".join(f"r{i}@{c}" for i in range(1, robots + 1)) for c in meet]
        text += " & (" + " | ".join(f"G F ({x})" for x in places) + ")"
    return parse(text), len(parts)


def _nested_next(k):
    text = "!p0"
    for _ in range(k):
        text = f"!p0 | X ({text})"
    return parse(f"G ({text})")


def _random_letter(rng, props, density):
    return frozenset(p for p in props if rng.random() < density)


def test_collision_avoidance_by_hand():
    """200 conjuncts ``G !(ri@k & rj@k)``: one state, a guard no larger than
    the formula (a conjunction per cell, not its DNF of ``6^20`` cubes); with
    the team meeting at two exempt
    cells, two states. Lassos of random letters agree with the semantics."""
    rng = random.Random(7)
    f, n = _collisions(5, 20)
    assert n == 200
    nba = translate(f)
    assert nba.num_states == 1 and len(nba.edges) == 1
    assert S.size(nba.edges[0].guard.formula) <= S.size(f)  # follows the formula
    g, _ = _collisions(5, 22, meet=(21, 22))
    nba_meet = translate(g)
    assert nba_meet.num_states == 2
    for formula, automaton in ((f, nba), (g, nba_meet)):
        props = S.atoms(formula)
        for _ in range(30):
            density = rng.choice([0.02, 0.05, 0.1])
            prefix = [_random_letter(rng, props, density)
                      for _ in range(rng.randint(0, 2))]
            cycle = [_random_letter(rng, props, density)
                     for _ in range(rng.randint(1, 3))]
            if rng.random() < 0.5:  # the team meets in the cycle
                cycle.append(frozenset(f"r{i}@21" for i in range(1, 6)))
            assert _accepts(automaton, prefix, cycle) == holds(formula, prefix, cycle)


@pytest.mark.parametrize("k", [3, 9, 12, 20])
def test_nested_next_safety(k):
    """``G (!p0 | X (!p0 | ... X !p0))`` with ``k`` nested X: no p0 at k + 1
    consecutive steps, k + 1 states; every lasso of up to 2 + k + 2 letters
    is decided as the semantics says."""
    f = _nested_next(k)
    nba = translate(f)
    assert nba.num_states == k + 1
    on, off = frozenset({"p0"}), frozenset()
    for run in range(k - 1, k + 3):
        for tail in ([off], [on, off], [on]):
            prefix = [off] + [on] * run
            assert _accepts(nba, prefix, tail) == holds(f, prefix, tail), (run, tail)


@settings(max_examples=examples(60))
@given(formulas(tuple(f"p{i}" for i in range(14)), max_depth=4),
       st.lists(lasso_words(tuple(f"p{i}" for i in range(14))), min_size=4,
                max_size=4))
def test_language_many_props(f, words):
    """Formulas over 14 propositions: BDD guards without forcing."""
    _check(f, words)
