"""LTL parser: docs/semantics.md syntax (Spot / ltl2ba compatible) to ``Formula``.

The grammar lives in ``grammar.lark``; lark's LALR parser with a contextual lexer
builds the tree bottom-up through an inline transformer, so no parse tree is
kept, and chains of ``&`` / ``|`` become one n-ary node at once. Errors become
:class:`ltlsym.errors.LtlSyntaxError` with the line, the column and a human
list of what was expected there; a formula nested deeper than
:data:`ltlsym.ltl.syntax.MAX_DEPTH` is refused at the operator that goes past
it (:class:`LtlDepthError`), since everything downstream recurses on the tree.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from typing import cast

from lark import Lark, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

from ..errors import LtlSyntaxError, caret, clip_repr
from . import syntax as S

_GRAMMAR = Path(__file__).with_name("grammar.lark")
_ESCAPE = re.compile(r"\\(.)", re.DOTALL)


class _TooDeep(Exception):
    """Raised inside the transformer; :func:`parse` turns it into an error."""

    def __init__(self, token, depth: int):
        super().__init__(depth)
        self.token, self.depth = token, depth


class LtlDepthError(LtlSyntaxError):
    """A formula nested more than :data:`~ltlsym.ltl.syntax.MAX_DEPTH` levels."""

    def _render(self) -> str:
        lines = self.text.splitlines() or [""]
        shown = lines[self.line - 1] if 0 < self.line <= len(lines) else ""
        where = f"{self.source}: " if self.source else ""
        return (f"{where}syntax error at line {self.line}, column {self.column}: "
                f"expected {self.expected}\n{caret(shown, self.column)}")


def _checked(node: S.Formula, token) -> S.Formula:
    if node.depth > S.MAX_DEPTH:
        raise _TooDeep(token, node.depth)
    return node


def _binary(make):
    return lambda self, args: _checked(make(args[0], args[2]), args[1])


def _nary(make):
    return lambda self, args: _checked(make(*args[::2]), args[1])


class _Build(Transformer):
    """Inline tree builder: each grammar rule returns a hash-consed Formula."""

    equiv = _binary(S.Equiv)
    implies = _binary(S.Implies)
    disj = _nary(S.Or)
    conj = _nary(S.And)
    until = _binary(S.U)
    release = _binary(S.R)
    weak_until = _binary(S.W)
    strong_release = _binary(S.M)

    def not_(self, args):
        return _checked(S.Not(args[1]), args[0])

    def next_(self, args):
        return _checked(S.X(args[1]), args[0])

    def finally_(self, args):
        return _checked(S.F(args[1]), args[0])

    def globally(self, args):
        return _checked(S.G(args[1]), args[0])

    def true_(self, args):
        return S.true

    def false_(self, args):
        return S.false

    def prop(self, args):
        return S.ap(str(args[0]))

    def qprop(self, args):
        return S.ap(_ESCAPE.sub(r"\1", str(args[0])[1:-1]))

    def group(self, args):
        return args[1]


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(_GRAMMAR.read_text(encoding="utf-8"), parser="lalr",
                lexer="contextual", transformer=_Build(), maybe_placeholders=False)


# What the user is told was expected, by terminal; categories in display order.
_CATEGORIES = (
    ("a proposition", {"PROP", "QPROP", "TRUE", "FALSE", "ONE", "ZERO"}),
    ("'('", {"LPAR"}),
    ("a unary operator", {"NOT", "NEXT", "FINALLY", "GLOBALLY"}),
    ("a binary operator", {"AND", "OR", "IMPLIES", "EQUIV", "UNTIL", "RELEASE",
                           "WEAK_UNTIL", "STRONG_RELEASE"}),
    ("')'", {"RPAR"}),
    ("end of input", {"$END"}),
)


def describe_expected(terminals) -> str:
    """A human list such as "a proposition, '(' or a unary operator"."""
    names = set(terminals)
    parts = [label for label, members in _CATEGORIES if names & members]
    if not parts:
        return ""
    if len(parts) == 1:
        return parts[0]
    return ", ".join(parts[:-1]) + " or " + parts[-1]


def _end_position(text: str) -> tuple[int, int]:
    """Line and column just after the last non-blank character."""
    body = text.rstrip()
    line = body.count("\n") + 1
    return line, len(body) - (body.rfind("\n") + 1) + 1


def _acceptable(err: Exception) -> set[str]:
    """Terminals the parser accepts where it stopped (exact, not LALR lookaheads)."""
    interactive = getattr(err, "interactive_parser", None)
    if interactive is not None:
        try:
            return set(interactive.accepts())
        except Exception:  # pragma: no cover - fall back to lark's own list
            pass
    return set(getattr(err, "expected", None) or getattr(err, "allowed", None) or ())


def _error(text: str, err: Exception, source: str | None) -> LtlSyntaxError:
    """The LtlSyntaxError for a lark error: where, what was expected, what was found."""
    expected = describe_expected(_acceptable(err)) or "a formula"
    if isinstance(err, UnexpectedCharacters):
        pos = err.pos_in_stream or 0
        char = text[pos] if pos < len(text) else ""
        return LtlSyntaxError(text, err.line, err.column,
                              f"{expected}, found {char!r}", source)
    token = getattr(err, "token", None)
    if isinstance(err, UnexpectedEOF) or token is None or token.type == "$END":
        line, column = _end_position(text)
        return LtlSyntaxError(text, line, column,
                              f"{expected}, found end of input", source)
    return LtlSyntaxError(text, token.line, token.column,
                          f"{expected}, found {clip_repr(str(token))}", source)


def parse(text: str, source: str | None = None) -> S.Formula:
    """Parse ``text`` (docs/semantics.md syntax) into a hash-consed ``Formula``.

    ``source`` (a file name or key path) prefixes error messages.
    """
    try:
        return cast(S.Formula, _parser().parse(text))  # built by the transformer
    except (UnexpectedCharacters, UnexpectedToken, UnexpectedEOF) as err:
        raise _error(text, err, source) from None
    except _TooDeep as err:
        tok = err.token
        raise LtlDepthError(text, tok.line, tok.column,
                            f"at most {S.MAX_DEPTH} levels of nested operators "
                            "(the formula is deeper)",
                            source) from None
