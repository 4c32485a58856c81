"""HOA v1 (Hanoi Omega-Automata format) writer and reader for Büchi automata.

``to_hoa`` writes state-based Büchi automata with explicit transition labels.
``read_hoa`` reads what Spot's ``ltl2tgba -B`` and ``ltl2tgba`` print: one
acceptance set (``Inf(0)``, or ``t`` / ``f``), marks on states or on edges,
explicit, state or implicit labels, aliases, several ``Start:`` lines. Marks on
edges (transition-based acceptance) are moved to states by splitting each
state by whether it was entered through a marked edge.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import HoaError
from .nba import NBA, Cube, Edge, Guard

# --- writing ----------------------------------------------------------------


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _cube_label(cube: Cube, index: dict[str, int]) -> str:
    lits = [(index[p], str(index[p])) for p in cube.pos]
    lits += [(index[p], f"!{index[p]}") for p in cube.neg]
    return "&".join(s for _, s in sorted(lits)) or "t"


def guard_label(guard: Guard, index: dict[str, int]) -> str:
    """A guard as an HOA label expression over AP indices, e.g. ``0&!1 | 2``."""
    if guard.is_false:
        return "f"
    if guard.is_true:
        return "t"
    return " | ".join(_cube_label(c, index) for c in guard.cubes)


def _all_aps(nba: NBA) -> list[str]:
    aps = list(nba.aps)
    extra = sorted({p for e in nba.edges for p in e.guard.props()} - set(aps))
    return aps + extra


def to_hoa(nba: NBA, name: str | None = None) -> str:
    """The automaton in HOA v1: state-based Büchi, explicit transition labels."""
    aps = _all_aps(nba)
    index = {p: i for i, p in enumerate(aps)}
    lines = ["HOA: v1"]
    if name is not None:
        lines.append(f"name: {_quote(name)}")
    lines.append(f"States: {nba.num_states}")
    lines += [f"Start: {q}" for q in sorted(nba.initial)]
    lines.append(" ".join([f"AP: {len(aps)}"] + [_quote(p) for p in aps]))
    lines += ["acc-name: Buchi", "Acceptance: 1 Inf(0)",
              "properties: state-acc trans-labels explicit-labels", "--BODY--"]
    for q in nba.states:
        head = f"State: {q}"
        if nba.names[q] != str(q):
            head += " " + _quote(nba.names[q])
        if q in nba.accepting:
            head += " {0}"
        lines.append(head)
        for e in nba.out_edges(q):
            if not e.guard.is_false:
                lines.append(f"[{guard_label(e.guard, index)}] {e.dst}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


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


def _tokens(text: str) -> list[_Tok]:
    out: list[_Tok] = []
    pos, line = 0, 1
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise HoaError(f"line {line}: unexpected character {text[pos]!r}")
        kind = m.lastgroup
        if kind not in ("ws", "nl", "comment"):
            out.append(_Tok(kind, m.group(), line))
        line += m.group().count("\n")
        pos = m.end()
    out.append(_Tok("eof", "", line))
    return out


def _unquote(tok: _Tok) -> str:
    return re.sub(r"\\(.)", r"\1", tok.text[1:-1])


class _Stream:
    """A cursor over the token list, with error helpers that name the line."""

    def __init__(self, toks: list[_Tok]):
        self.toks, self.i = toks, 0

    def peek(self) -> _Tok:
        return self.toks[self.i]

    def next(self) -> _Tok:
        tok = self.toks[self.i]
        if tok.kind != "eof":
            self.i += 1
        return tok

    def error(self, message: str, tok: _Tok | None = None) -> HoaError:
        tok = tok or self.peek()
        found = tok.text or "end of input"
        return HoaError(f"line {tok.line}: {message} (found {found!r})")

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


# --- reading: label expressions as DNF ----------------------------------------------

DNF = frozenset  # of Cube


def _conj(x: DNF, y: DNF) -> DNF:
    out = set()
    for a in x:
        for b in y:
            pos, neg = a.pos | b.pos, a.neg | b.neg
            if pos.isdisjoint(neg):
                out.add(Cube(pos, neg))
    return frozenset(out)


def _negate(x: DNF) -> DNF:
    """De Morgan: the complement of a DNF, as a DNF."""
    out: DNF = frozenset({Cube()})
    for c in x:
        lits = [Cube(neg=frozenset({p})) for p in c.pos]
        lits += [Cube(pos=frozenset({p})) for p in c.neg]
        out = _conj(out, frozenset(lits))
    return out


class _LabelParser:
    """Label grammar: ``or := and ('|' and)*``, ``and := not ('&' not)*``,
    ``not := '!' not | atom``."""

    def __init__(self, stream: _Stream, aps: list[str], aliases: dict[str, DNF]):
        self.s, self.aps, self.aliases = stream, aps, aliases

    def parse(self) -> DNF:
        out = self._and()
        while self.s.accept("punct", "|"):
            out = out | self._and()
        return out

    def _and(self) -> DNF:
        out = self._not()
        while self.s.accept("punct", "&"):
            out = _conj(out, self._not())
        return out

    def _not(self) -> DNF:
        if self.s.accept("punct", "!"):
            return _negate(self._not())
        return self._atom()

    def _atom(self) -> DNF:
        tok = self.s.peek()
        if tok.kind == "int":
            self.s.next()
            k = int(tok.text)
            if k >= len(self.aps):
                raise HoaError(f"line {tok.line}: AP index {k} out of range "
                               f"(AP: {len(self.aps)})")
            return frozenset({Cube(pos=frozenset({self.aps[k]}))})
        if tok.kind == "ident" and tok.text in ("t", "f"):
            self.s.next()
            return frozenset({Cube()}) if tok.text == "t" else frozenset()
        if tok.kind == "alias":
            self.s.next()
            if tok.text not in self.aliases:
                raise HoaError(f"line {tok.line}: undefined alias {tok.text}")
            return self.aliases[tok.text]
        if self.s.accept("punct", "("):
            out = self.parse()
            self.s.expect("punct", ")", "')'")
            return out
        raise self.s.error("expected a label: an AP index, t, f, @alias or '('")


def _merge_cubes(cubes: set[Cube]) -> tuple[Cube, ...]:
    """Shrink a DNF: drop subsumed cubes, join cubes differing in one literal."""
    cubes = set(cubes)
    changed = True
    while changed:
        changed = False
        for a in sorted(cubes):
            for b in sorted(cubes):
                if a == b or a not in cubes or b not in cubes:
                    continue
                if a.pos <= b.pos and a.neg <= b.neg:
                    cubes.discard(b)
                    changed = True
                    continue
                flip = (a.pos ^ b.pos) | (a.neg ^ b.neg)
                if (len(flip) == 1 and a.pos - flip == b.pos - flip
                        and a.neg - flip == b.neg - flip):
                    cubes -= {a, b}
                    cubes.add(Cube(a.pos - flip, a.neg - flip))
                    changed = True
    return tuple(sorted(cubes))


# --- reading: header and body --------------------------------------------------------


@dataclass
class _Header:
    states: int | None = None
    start: list[int] | None = None
    aps: list[str] | None = None
    aliases: dict[str, DNF] | None = None
    num_sets: int = 0
    condition: str = "t"  # "t", "f" or "inf": Inf(mark)
    mark: int | None = None
    name: str | None = None


_KNOWN = {"HOA:", "States:", "Start:", "AP:", "Alias:", "Acceptance:", "acc-name:",
          "name:", "tool:", "properties:"}


def _read_header(s: _Stream) -> _Header:
    first = s.expect("header", "HOA:", "'HOA: v1'")
    version = s.next()
    if version.text != "v1":
        raise HoaError(f"line {first.line}: only HOA v1 is supported")
    h = _Header(start=[], aliases={})
    while s.peek().kind == "header":
        tok = s.next()
        key = tok.text
        if key == "States:":
            h.states = int(s.expect("int", what="a number of states").text)
        elif key == "Start:":
            h.start.append(int(s.expect("int", what="a state number").text))
            if s.peek().text == "&":
                raise s.error("alternating automata (Start: conjunctions) are "
                              "not supported")
        elif key == "AP:":
            n = int(s.expect("int", what="the number of APs").text)
            h.aps = [_unquote(s.expect("string", what="a quoted AP name"))
                     for _ in range(n)]
        elif key == "Alias:":
            alias = s.expect("alias", what="an @alias name").text
            h.aliases[alias] = _LabelParser(s, h.aps or [], h.aliases).parse()
        elif key == "Acceptance:":
            _read_acceptance(s, h)
        elif key == "name:":
            h.name = _unquote(s.expect("string", what="a quoted name"))
        elif key[0].isupper() and key not in _KNOWN:
            raise HoaError(f"line {tok.line}: unsupported header {key}")
        else:  # acc-name, tool, properties and other lower-case headers: ignored
            while s.peek().kind not in ("header", "sep", "eof"):
                s.next()
    if h.aps is None:
        h.aps = []
    return h


def _read_acceptance(s: _Stream, h: _Header) -> None:
    """Accept ``0 t``, ``n f``, ``n Inf(k)``: one Büchi set at most."""
    line = s.peek().line
    h.num_sets = int(s.expect("int", what="the number of acceptance sets").text)
    toks = []
    while s.peek().kind not in ("header", "sep", "eof"):
        toks.append(s.next().text)
    cond = "".join(toks)
    if cond in ("t", "f"):
        h.condition = cond
        return
    m = re.fullmatch(r"Inf\((\d+)\)", cond)
    if m is None:
        raise HoaError(f"line {line}: unsupported acceptance condition {cond!r}: "
                       "only Büchi (Inf(0)), t and f are supported")
    if int(m.group(1)) >= h.num_sets:
        raise HoaError(f"line {line}: acceptance set {m.group(1)} not declared")
    h.condition = "inf"
    h.mark = int(m.group(1))


def _read_marks(s: _Stream) -> set[int]:
    marks: set[int] = set()
    if s.accept("punct", "{"):
        while not s.accept("punct", "}"):
            marks.add(int(s.expect("int", what="an acceptance set or '}'").text))
    return marks


def _implicit_cube(k: int, aps: list[str], line: int) -> Cube:
    """The ``k``-th valuation of the APs (AP 0 is the least significant bit)."""
    if k >= 1 << len(aps):
        raise HoaError(f"line {line}: too many implicitly labelled edges")
    pos = frozenset(p for i, p in enumerate(aps) if k >> i & 1)
    return Cube(pos, frozenset(aps) - pos)


@dataclass
class _Raw:
    """Edges as read: (src, cubes, dst, marked), state marks and names."""

    edges: list[tuple[int, frozenset, int, bool]]
    marked_states: set[int]
    names: dict[int, str]
    seen: set[int]


def _read_body(s: _Stream, h: _Header) -> _Raw:
    s.expect("sep", "--BODY--", "'--BODY--'")
    raw = _Raw([], set(), {}, set())
    acc = h.mark if h.condition == "inf" else None
    while s.peek().kind == "header":
        tok = s.expect("header", "State:", "'State:'")
        label = None
        if s.accept("punct", "["):
            label = _LabelParser(s, h.aps, h.aliases).parse()
            s.expect("punct", "]", "']'")
        q = int(s.expect("int", what="a state number").text)
        if h.states is not None and q >= h.states:
            raise HoaError(f"line {tok.line}: state {q} out of range (States: "
                           f"{h.states})")
        if q in raw.seen:
            raise HoaError(f"line {tok.line}: state {q} defined twice")
        raw.seen.add(q)
        if s.peek().kind == "string":
            raw.names[q] = _unquote(s.next())
        if acc is not None and acc in _read_marks(s):
            raw.marked_states.add(q)
        _read_edges(s, h, raw, q, label, acc)
    if s.peek().kind == "sep" and s.peek().text == "--ABORT--":
        raise s.error("the automaton was aborted")
    s.expect("sep", "--END--", "'State:' or '--END--'")
    return raw


def _read_edges(s: _Stream, h: _Header, raw: _Raw, q: int, state_label, acc) -> None:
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
            label = frozenset({_implicit_cube(count, h.aps, line)})
        dst = int(s.expect("int", what="a destination state").text)
        if s.peek().text == "&":
            raise s.error("alternating automata (conjunctive edges) are not supported")
        if h.states is not None and dst >= h.states:
            raise HoaError(f"line {line}: state {dst} out of range (States: "
                           f"{h.states})")
        marked = acc is not None and acc in _read_marks(s)
        raw.edges.append((q, label, dst, marked))
        count += 1


# --- reading: to a state-based NBA -------------------------------------------------


def _build(edges: dict[tuple[int, int], set[Cube]]) -> tuple[Edge, ...]:
    out = []
    for (src, dst), cubes in sorted(edges.items()):
        merged = _merge_cubes(cubes)
        if merged:
            out.append(Edge(src, Guard(merged), dst))
    return tuple(out)


def _state_based(h: _Header, raw: _Raw, n: int, accepting: set[int]) -> NBA:
    edges: dict[tuple[int, int], set[Cube]] = {}
    for src, cubes, dst, _ in raw.edges:
        edges.setdefault((src, dst), set()).update(cubes)
    names = tuple(raw.names.get(q, str(q)) for q in range(n))
    return NBA(tuple(h.aps), n, frozenset(h.start), frozenset(accepting),
               _build(edges), names)


def _split(h: _Header, raw: _Raw, n: int) -> NBA:
    """Transition-based to state-based: state ``(q, b)``, b = entered by a mark."""
    out_edges: dict[int, list] = {q: [] for q in range(n)}
    for src, cubes, dst, marked in raw.edges:
        out_edges[src].append((cubes, dst, marked or src in raw.marked_states))
    number: dict[tuple[int, bool], int] = {}
    order: list[tuple[int, bool]] = []
    for q in sorted(set(h.start)):
        number[(q, False)] = len(order)
        order.append((q, False))
    edges: dict[tuple[int, int], set[Cube]] = {}
    i = 0
    while i < len(order):
        q, b = order[i]
        for cubes, dst, marked in out_edges[q]:
            key = (dst, marked)
            if key not in number:
                number[key] = len(order)
                order.append(key)
            edges.setdefault((i, number[key]), set()).update(cubes)
        i += 1
    names = tuple(raw.names.get(q, str(q)) + (" {0}" if b else "") for q, b in order)
    accepting = frozenset(k for k, (_, b) in enumerate(order) if b)
    return NBA(tuple(h.aps), len(order), frozenset(range(len(set(h.start)))),
               accepting, _build(edges), names)


def read_hoa(text: str) -> NBA:
    """Read one automaton in HOA v1 with Büchi (or t/f) acceptance as an NBA."""
    s = _Stream(_tokens(text))
    h = _read_header(s)
    raw = _read_body(s, h)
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
