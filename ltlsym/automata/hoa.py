"""HOA v1 (Hanoi Omega-Automata format) writer and reader for Büchi automata.

``to_hoa`` writes state-based Büchi automata with explicit transition labels,
each guard as the Boolean expression it is (never expanded into a DNF).
``read_hoa`` reads what Spot's ``ltl2tgba -B`` and ``ltl2tgba`` print: one
acceptance set (``Inf(0)``, or ``t`` / ``f``), marks on states or on edges,
explicit, state or implicit labels, aliases, several ``Start:`` lines. Labels
become propositional formulas as written (constants folded, ``!!`` dropped),
parsed without recursion; parallel edges are joined into one disjunction.
Marks on edges (transition-based acceptance) are moved to states by splitting
each state by whether it was entered through a marked edge.

The work is bounded by the input: tokens are read one at a time, a header may
not announce more states than ``len(text) + MAX_EXTRA_STATES`` (states beyond
those the body names have no edges), numbers have at most 18 digits, and a
label may nest at most :data:`~ltlsym.ltl.syntax.MAX_DEPTH` levels of
operators. Every refusal is an :class:`~ltlsym.errors.HoaError` naming the line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..errors import HoaError, clip, clip_repr
from ..ltl import syntax as S
from ..ltl.budget import active, checkpoint
from ..ltl.syntax import Formula
from ._hoa_writer import guard_label, label, to_hoa
from .nba import NBA, Edge, Guard

__all__ = ["guard_label", "label", "read_hoa", "to_hoa"]

MAX_EXTRA_STATES = 1024  # states a header may announce beyond the input's length
MAX_DIGITS = 18

# --- reading: tokens --------------------------------------------------------------

_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+) | (?P<nl>\n) | (?P<comment>/\*.*?\*/)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<header>[A-Za-z_][A-Za-z0-9_.-]*:)
  | (?P<sep>--BODY--|--END--|--ABORT--)
  | (?P<int>\d+)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_-]*)
  | (?P<alias>@[A-Za-z0-9_-]+)
  | (?P<punct>[\[\]{}()!&|])
""", re.VERBOSE | re.DOTALL)


@dataclass(frozen=True)
class _Tok:
    kind: str
    text: str
    line: int


def _tokens(text: str):
    """The tokens of ``text``, one at a time, then an ``eof`` token."""
    pos, line, count = 0, 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise HoaError(f"line {line}: unexpected character {text[pos]!r}")
        kind = m.lastgroup
        if kind not in ("ws", "nl", "comment"):
            count += 1
            if count % 4096 == 0:
                checkpoint()
            yield _Tok(str(kind), m.group(), line)
        line += m.group().count("\n")
        pos = m.end()
    yield _Tok("eof", "", line)


def _unquote(tok: _Tok) -> str:
    return re.sub(r"\\(.)", r"\1", tok.text[1:-1])


def _int(tok: _Tok) -> int:
    if len(tok.text) > MAX_DIGITS:
        raise HoaError(f"line {tok.line}: number {tok.text[:20]}... is too large "
                       f"(at most {MAX_DIGITS} digits)")
    return int(tok.text)


class _Stream:
    """A cursor over the tokens (read lazily, one of lookahead), with error
    helpers that name the line."""

    def __init__(self, toks):
        self._it = iter(toks)
        self._head = next(self._it)

    def peek(self) -> _Tok:
        return self._head

    def next(self) -> _Tok:
        tok = self._head
        if tok.kind != "eof":
            self._head = next(self._it)
        return tok

    def error(self, message: str, tok: _Tok | None = None) -> HoaError:
        tok = tok or self.peek()
        found = tok.text or "end of input"
        return HoaError(f"line {tok.line}: {message} (found {clip_repr(found, 44)})")

    def expect(self, kind: str, text: str | None = None, what: str = "") -> _Tok:
        tok = self.peek()
        if tok.kind != kind or (text is not None and tok.text != text):
            raise self.error(f"expected {what or text or kind}")
        return self.next()

    def accept(self, kind: str, text: str | None = None) -> _Tok | None:
        tok = self.peek()
        if tok.kind == kind and (text is None or tok.text == text):
            return self.next()
        return None


# --- reading: label expressions -------------------------------------------------


def _and(terms: list[Formula]) -> Formula:
    if any(t is S.false for t in terms):
        return S.false
    return S.And(*(t for t in terms if t is not S.true))


def _or(terms: list[Formula]) -> Formula:
    if any(t is S.true for t in terms):
        return S.true
    return S.Or(*(t for t in terms if t is not S.false))


def _not(f: Formula, negate: bool) -> Formula:
    if not negate:
        return f
    if f.op in (S.TRUE, S.FALSE):
        return S.false if f is S.true else S.true
    if f.op == S.NOT:
        return f.args[0]
    return S.Not(f)


class _Group:
    """One parenthesis level of a label being read: the disjuncts so far, the
    conjuncts of the current disjunct, pending ``!``s, and the ``!``s in front
    of the opening parenthesis."""

    __slots__ = ("ors", "ands", "neg", "outer", "tok")

    def __init__(self, outer: bool, tok):
        self.ors: list[Formula] = []
        self.ands: list[Formula] = []
        self.neg = False
        self.outer, self.tok = outer, tok

    def value(self) -> Formula:
        return _or(self.ors + [_and(self.ands)])


class _LabelParser:
    """Label grammar: ``or := and ('|' and)*``, ``and := not ('&' not)*``,
    ``not := '!' not | atom``, read with an explicit stack of parentheses."""

    def __init__(self, stream: _Stream, aps: list[str], aliases: dict[str, Formula]):
        self.s, self.aps, self.aliases = stream, aps, aliases

    def parse(self) -> Formula:
        first = self.s.peek()
        groups = [_Group(False, first)]
        while True:
            top = groups[-1]
            if self.s.accept("punct", "!"):
                top.neg = not top.neg
                continue
            tok = self.s.accept("punct", "(")
            if tok is not None:
                groups.append(_Group(top.neg, tok))
                top.neg = False
                continue
            value = self._atom()
            while True:  # after an operand: close groups, then an operator
                top = groups[-1]
                top.ands.append(_not(value, top.neg))
                top.neg = False
                if self.s.accept("punct", "&"):
                    break
                if self.s.accept("punct", "|"):
                    top.ors.append(_and(top.ands))
                    top.ands = []
                    break
                if len(groups) > 1 and self.s.accept("punct", ")"):
                    groups.pop()
                    value = _not(top.value(), top.outer)
                    self._check_depth(value, top.tok)
                    continue
                if len(groups) > 1:
                    raise self.s.error("expected ')'")
                value = groups[0].value()
                self._check_depth(value, first)
                return value

    def _check_depth(self, f: Formula, tok: _Tok) -> None:
        if f.depth > S.MAX_DEPTH:
            raise HoaError(f"line {tok.line}: label nested more than {S.MAX_DEPTH} "
                           "levels deep")

    def _atom(self) -> Formula:
        tok = self.s.peek()
        if tok.kind == "int":
            self.s.next()
            k = _int(tok)
            if k >= len(self.aps):
                raise HoaError(f"line {tok.line}: AP index {k} out of range "
                               f"(AP: {len(self.aps)})")
            return S.ap(self.aps[k])
        if tok.kind == "ident" and tok.text in ("t", "f"):
            self.s.next()
            return S.true if tok.text == "t" else S.false
        if tok.kind == "alias":
            self.s.next()
            if tok.text not in self.aliases:
                raise HoaError(f"line {tok.line}: undefined alias {clip(tok.text)}")
            return self.aliases[tok.text]
        raise self.s.error("expected a label: an AP index, t, f, @alias or '('")


# --- reading: header and body --------------------------------------------------------


@dataclass
class _Header:
    states: int | None = None
    start: list[int] = field(default_factory=list)
    aps: list[str] = field(default_factory=list)
    aliases: dict[str, Formula] = field(default_factory=dict)
    num_sets: int = 0
    condition: str = "t"  # "t", "f" or "inf": Inf(mark)
    mark: int | None = None
    name: str | None = None


_KNOWN = {"HOA:", "States:", "Start:", "AP:", "Alias:", "Acceptance:", "acc-name:",
          "name:", "tool:", "properties:"}


def _read_header(s: _Stream, max_states: int) -> _Header:
    first = s.expect("header", "HOA:", "'HOA: v1'")
    version = s.next()
    if version.text != "v1":
        raise HoaError(f"line {first.line}: only HOA v1 is supported")
    h = _Header()
    while s.peek().kind == "header":
        tok = s.next()
        key = tok.text
        if key == "States:":
            h.states = _int(s.expect("int", what="a number of states"))
            if h.states > max_states:
                raise HoaError(f"line {tok.line}: States: {h.states} is more than "
                               f"an input of this length can describe (at most "
                               f"{max_states})")
        elif key == "Start:":
            h.start.append(_int(s.expect("int", what="a state number")))
            if s.peek().text == "&":
                raise s.error("alternating automata (Start: conjunctions) are "
                              "not supported")
        elif key == "AP:":
            n = _int(s.expect("int", what="the number of APs"))
            h.aps = []
            while len(h.aps) < n:
                h.aps.append(_unquote(s.expect("string", what="a quoted AP name")))
        elif key == "Alias:":
            alias = s.expect("alias", what="an @alias name").text
            h.aliases[alias] = _LabelParser(s, h.aps, h.aliases).parse()
        elif key == "Acceptance:":
            _read_acceptance(s, h)
        elif key == "name:":
            h.name = _unquote(s.expect("string", what="a quoted name"))
        elif key[0].isupper() and key not in _KNOWN:
            raise HoaError(f"line {tok.line}: unsupported header {clip(key)}")
        else:  # acc-name, tool, properties and other lower-case headers: ignored
            while s.peek().kind not in ("header", "sep", "eof"):
                s.next()
    return h


def _read_acceptance(s: _Stream, h: _Header) -> None:
    """Accept ``0 t``, ``n f``, ``n Inf(k)``: one Büchi set at most."""
    line = s.peek().line
    h.num_sets = _int(s.expect("int", what="the number of acceptance sets"))
    toks = []
    while s.peek().kind not in ("header", "sep", "eof"):
        toks.append(s.next().text)
    cond = "".join(toks)
    if cond in ("t", "f"):
        h.condition = cond
        return
    m = re.fullmatch(r"Inf\((\d+)\)", cond)
    if m is None:
        raise HoaError(f"line {line}: unsupported acceptance condition "
                       f"{clip_repr(cond)}: only Büchi (Inf(0)), t and f are supported")
    if len(m.group(1)) > MAX_DIGITS or int(m.group(1)) >= h.num_sets:
        raise HoaError(f"line {line}: acceptance set {m.group(1)[:20]} not declared")
    h.condition = "inf"
    h.mark = int(m.group(1))


def _read_marks(s: _Stream) -> set[int]:
    marks: set[int] = set()
    if s.accept("punct", "{"):
        while not s.accept("punct", "}"):
            marks.add(_int(s.expect("int", what="an acceptance set or '}'")))
    return marks


def _implicit_label(k: int, aps: list[str], line: int) -> Formula:
    """The ``k``-th valuation of the APs (AP 0 is the least significant bit)."""
    if k >= 1 << len(aps):
        raise HoaError(f"line {line}: too many implicitly labelled edges")
    return S.And(*(S.ap(p) if k >> i & 1 else S.Not(S.ap(p))
                   for i, p in enumerate(aps)))


@dataclass
class _Raw:
    """Edges as read: (src, label, dst, marked), state marks and names."""

    edges: list[tuple[int, Formula, int, bool]]
    marked_states: set[int]
    names: dict[int, str]
    seen: set[int]


def _read_body(s: _Stream, h: _Header, max_states: int) -> _Raw:
    s.expect("sep", "--BODY--", "'--BODY--'")
    raw = _Raw([], set(), {}, set())
    acc = h.mark if h.condition == "inf" else None
    limit = h.states if h.states is not None else max_states
    while s.peek().kind == "header":
        checkpoint()
        tok = s.expect("header", "State:", "'State:'")
        label = None
        if s.accept("punct", "["):
            label = _LabelParser(s, h.aps, h.aliases).parse()
            s.expect("punct", "]", "']'")
        q = _state_number(s.expect("int", what="a state number"), h, limit)
        if q in raw.seen:
            raise HoaError(f"line {tok.line}: state {q} defined twice")
        raw.seen.add(q)
        if s.peek().kind == "string":
            raw.names[q] = _unquote(s.next())
        if acc is not None and acc in _read_marks(s):
            raw.marked_states.add(q)
        _read_edges(s, h, raw, q, label, acc, limit)
    if s.peek().kind == "sep" and s.peek().text == "--ABORT--":
        raise s.error("the automaton was aborted")
    s.expect("sep", "--END--", "'State:' or '--END--'")
    return raw


def _state_number(tok: _Tok, h: _Header, limit: int) -> int:
    q = _int(tok)
    if q >= limit:
        if h.states is not None:
            raise HoaError(f"line {tok.line}: state {q} out of range (States: "
                           f"{h.states})")
        raise HoaError(f"line {tok.line}: state {q} is more than an input of this "
                       f"length can describe (at most {limit - 1})")
    return q


def _read_edges(s: _Stream, h: _Header, raw: _Raw, q: int, state_label, acc,
                limit: int) -> None:
    count = 0
    while s.peek().kind == "int" or s.peek().text == "[":
        line = s.peek().line
        label = state_label
        if s.accept("punct", "["):
            if state_label is not None:
                raise s.error("edge label on a state that has a label")
            label = _LabelParser(s, h.aps, h.aliases).parse()
            s.expect("punct", "]", "']'")
        elif label is None:
            label = _implicit_label(count, h.aps, line)
        dst = _state_number(s.expect("int", what="a destination state"), h, limit)
        if s.peek().text == "&":
            raise s.error("alternating automata (conjunctive edges) are not supported")
        marked = acc is not None and acc in _read_marks(s)
        raw.edges.append((q, label, dst, marked))
        count += 1


# --- reading: to a state-based NBA -------------------------------------------------


def _build(edges: dict[tuple[int, int], list[Formula]]) -> tuple[Edge, ...]:
    out = []
    for (src, dst), labels in sorted(edges.items()):
        checkpoint()
        guard = Guard(_or(list(dict.fromkeys(labels))))
        if not guard.is_false:
            out.append(Edge(src, guard, dst))
    return tuple(out)


def _state_based(h: _Header, raw: _Raw, n: int, accepting: set[int]) -> NBA:
    edges: dict[tuple[int, int], list[Formula]] = {}
    for src, f, dst, _ in raw.edges:
        edges.setdefault((src, dst), []).append(f)
    names = tuple(raw.names.get(q, str(q)) for q in range(n))
    return NBA(tuple(h.aps), n, frozenset(h.start), frozenset(accepting),
               _build(edges), names)


def _split(h: _Header, raw: _Raw, n: int) -> NBA:
    """Transition-based to state-based: state ``(q, b)``, b = entered by a mark."""
    out_edges: dict[int, list] = {q: [] for q in range(n)}
    for src, f, dst, marked in raw.edges:
        out_edges[src].append((f, dst, marked or src in raw.marked_states))
    number: dict[tuple[int, bool], int] = {}
    order: list[tuple[int, bool]] = []
    for q in sorted(set(h.start)):
        number[(q, False)] = len(order)
        order.append((q, False))
    edges: dict[tuple[int, int], list[Formula]] = {}
    i = 0
    while i < len(order):
        checkpoint()
        q, b = order[i]
        for f, dst, marked in out_edges[q]:
            key = (dst, marked)
            if key not in number:
                number[key] = len(order)
                order.append(key)
            edges.setdefault((i, number[key]), []).append(f)
        i += 1
    names = tuple(raw.names.get(q, str(q)) + (" {0}" if b else "") for q, b in order)
    accepting = frozenset(k for k, (_, b) in enumerate(order) if b)
    return NBA(tuple(h.aps), len(order), frozenset(range(len(set(h.start)))),
               accepting, _build(edges), names)


def read_hoa(text: str, limits=None) -> NBA:
    """Read one automaton in HOA v1 with Büchi (or t/f) acceptance as an NBA.

    Raises :class:`~ltlsym.errors.HoaError` (with the line) for input it cannot
    read and :class:`~ltlsym.errors.ResourceLimit` when ``limits`` (an
    :class:`ltlsym.limits.Limits`) are reached."""
    max_states = len(text) + MAX_EXTRA_STATES
    with active(limits):
        s = _Stream(_tokens(text))
        h = _read_header(s, max_states)
        raw = _read_body(s, h, max_states)
        if s.peek().kind != "eof":
            raise s.error("expected end of input after '--END--'")
        used = raw.seen | {d for _, _, d, _ in raw.edges} | set(h.start)
        n = h.states if h.states is not None else (max(used) + 1 if used else 0)
        for q in h.start:
            if q >= n:
                raise HoaError(f"start state {q} out of range (States: {n})")
        if h.condition == "t":
            return _state_based(h, raw, n, set(range(n)))
        if h.condition == "f":
            return _state_based(h, raw, n, set())
        if not any(marked for *_, marked in raw.edges):
            return _state_based(h, raw, n, raw.marked_states)
        return _split(h, raw, n)
