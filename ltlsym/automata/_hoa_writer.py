"""HOA v1 writing (see :mod:`ltlsym.automata.hoa`): state-based Büchi, explicit
transition labels, each guard as the Boolean expression it is.

Below :mod:`ltlsym.automata.nba` (``NBA.to_hoa`` writes through it), so it names
the automaton types for annotations only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..ltl import syntax as S
from ..ltl.syntax import Formula

if TYPE_CHECKING:
    from .nba import NBA, Guard


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


_HOA_LEVEL = {S.OR: 1, S.AND: 2, S.NOT: 3}


def label(f: Formula, index: dict[str, int]) -> str:
    """A propositional formula as an HOA label expression over AP indices, e.g.
    ``0&!1 | 2`` (``->``, ``<->`` spelt with ``! & |``). Iterative."""
    out: list[str] = []
    stack: list = [f]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        stack.extend(reversed(_label_pieces(item, index)))
    return "".join(out)


def _label_pieces(f: Formula, index: dict[str, int]) -> list:
    op = f.op
    if op == S.TRUE:
        return ["t"]
    if op == S.FALSE:
        return ["f"]
    if op == S.AP:
        return [str(index[str(f.name)])]
    if op == S.IMPLIES:
        return _label_pieces(S.Or(S.Not(f.args[0]), f.args[1]), index)
    if op == S.EQUIV:
        a, b = f.args
        return _label_pieces(S.Or(S.And(a, b), S.And(S.Not(a), S.Not(b))), index)
    level = _HOA_LEVEL[op]

    def wrap(g: Formula) -> list:
        inner = _HOA_LEVEL.get(g.op, 4 if g.op in (S.TRUE, S.FALSE, S.AP) else 0)
        return [g] if inner > level or (inner == level and op == S.NOT) else \
            ["(", g, ")"]

    if op == S.NOT:
        return ["!", *wrap(f.args[0])]
    sep = "&" if op == S.AND else " | "
    out: list = []
    for i, a in enumerate(f.args):
        if i:
            out.append(sep)
        out.extend(wrap(a))
    return out


def guard_label(guard: Guard, index: dict[str, int]) -> str:
    """A guard as an HOA label expression over AP indices, e.g. ``0&!1 | 2``."""
    if guard.is_false:
        return "f"
    if guard.is_true:
        return "t"
    return label(guard.formula, index)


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
