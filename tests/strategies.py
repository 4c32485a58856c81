"""Hypothesis strategies shared by the test suite: LTL formulas and lasso words."""

from __future__ import annotations

from functools import cache

from hypothesis import strategies as st

from ltlsym.ltl import syntax as S

_UNARY = (S.Not, S.X, S.F, S.G)
_BINARY = (S.And, S.Or, S.Implies, S.Equiv, S.U, S.R, S.W, S.M)


def atoms_and_constants(props=("a", "b", "c")):
    """Leaves: propositions (mostly) and the constants true/false."""
    aps = [S.ap(p) for p in props]
    return st.one_of(st.sampled_from(aps), st.sampled_from(aps),
                     st.sampled_from([S.true, S.false]))


@cache
def _formulas(props: tuple[str, ...], depth: int):
    leaves = atoms_and_constants(props)
    if depth <= 0:
        return leaves
    sub = _formulas(props, depth - 1)
    unary = st.builds(lambda op, a: op(a), st.sampled_from(_UNARY), sub)
    binary = st.builds(lambda op, a, b: op(a, b), st.sampled_from(_BINARY), sub, sub)
    return st.one_of(leaves, unary, binary, binary)


def formulas(props=("a", "b", "c"), max_depth=5):
    """Random formulas over ``props`` using every operator, of depth <= max_depth."""
    return _formulas(tuple(props), max_depth)


def letters(props=("a", "b", "c")):
    """A letter: the set of propositions true at one position."""
    return st.frozensets(st.sampled_from(tuple(props)))


def lasso_words(props=("a", "b", "c"), max_prefix=4, max_cycle=4):
    """A lasso word ``(prefix, cycle)`` of letter lists, the cycle non-empty."""
    letter = letters(props)
    return st.tuples(st.lists(letter, max_size=max_prefix),
                     st.lists(letter, min_size=1, max_size=max_cycle))


def propositional(props=("a", "b", "c"), max_leaves=8):
    """Random propositional formulas (``! & | -> <->``, constants) over ``props``."""
    leaves = atoms_and_constants(props)
    ops = (S.And, S.Or, S.Implies, S.Equiv)
    return st.recursive(
        leaves, lambda sub: st.one_of(
            st.builds(S.Not, sub),
            st.builds(lambda op, a, b: op(a, b), st.sampled_from(ops), sub, sub),
            st.builds(lambda op, xs: op(*xs), st.sampled_from((S.And, S.Or)),
                      st.lists(sub, min_size=2, max_size=4))),
        max_leaves=max_leaves)
