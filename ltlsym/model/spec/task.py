"""The ``task`` of a spec: an LTL formula over ``robot@place``, within the caps."""

from __future__ import annotations

import re
from collections.abc import Mapping

from ...errors import LtlSyntaxError, caret, clip_repr
from ...ltl.parser import parse
from ...ltl.syntax import Formula, atoms, true
from .check import Checker
from .text import name_list, short, show


def check_task(chk: Checker, data: Mapping, robots: dict | None) -> Formula | None:
    """The parsed task; syntax errors, unknown robots / places and formulas
    over the caps are reported."""
    if "task" not in data:
        return true
    text = data["task"]
    if isinstance(text, bool) and chk.info.task_written in ("true", "false"):
        text = chk.info.task_written  # the constants of LTL, as YAML reads them
    if not isinstance(text, str):
        written = chk.info.task_written
        shown = (f"the boolean {text} (YAML reads an unquoted {short(written)} "
                 "as one; quote the formula)") if isinstance(text, bool) \
            and written is not None else show(text)
        chk.error("task", f"task must be an LTL formula (text), got {shown}")
        return None
    if len(text) > chk.caps.task_chars:
        chk.error("task", f"the task has {len(text):,} characters, more than the cap "
                  f"of {chk.caps.task_chars:,}")
        return None
    try:
        f = parse(text)
    except LtlSyntaxError as err:
        chk.error("task", _syntax_error(chk, text, err), located=False)
        return None
    depth = formula_depth(f)
    if depth > chk.caps.formula_depth:
        chk.error("task", f"the task nests {depth:,} operators deep, more than the "
                  f"cap of {chk.caps.formula_depth}")
        return None
    if robots is None:  # robots: is broken; its own error says so
        return None
    return f if _check_atoms(chk, f, text, robots) else None


def _syntax_error(chk: Checker, text: str, err: LtlSyntaxError) -> str:
    at = chk.info.task_line
    where = f" (line {at + err.line - 1} of the file)" if at else ""
    expected = f": expected {err.expected}" if err.expected else ""
    lines = text.splitlines() or [""]
    shown = lines[err.line - 1] if 0 < err.line <= len(lines) else ""
    return (f"syntax error at line {err.line}, column {err.column} of the formula"
            f"{where}{expected}\n{caret(shown, err.column, '    ')}")


def formula_depth(f: Formula) -> int:
    """How deep ``f``'s operators nest (``X X p``: 2; a proposition: 0),
    computed without recursion."""
    depth: dict[int, int] = {}
    stack = [(f, False)]
    while stack:
        g, done = stack.pop()
        if done:
            depth[id(g)] = 1 + max(depth[id(a)] for a in g.args) if g.args else 0
        elif id(g) not in depth:
            stack.append((g, True))
            stack.extend((a, False) for a in g.args if id(a) not in depth)
    return depth[id(f)]


def _check_atoms(chk: Checker, f: Formula, text: str, robots: dict) -> bool:
    ok = True
    for name in atoms(f):
        robot, sep, place = name.partition("@")
        at, line = ("", None) if chk.full else _locate(text, name, chk.info.task_line)
        if not sep or not robot or not place:
            chk.error("task", f"{at}proposition {clip_repr(name)} is not "
                      "robot@place", line)
            ok = False
        elif robot not in robots:
            chk.error("task", f"{at}unknown robot {clip_repr(robot)} in "
                      f"{clip_repr(name)}; robots: " + name_list(robots), line)
            ok = False
        elif robots[robot][0].size and not robots[robot][0].has_place(place):
            ws = robots[robot][0]
            why = " (an obstacle)" if place in ws.obstacles else ""
            chk.error("task", f"{at}no region or label {clip_repr(place)}{why} in the "
                      f"workspace of {clip_repr(robot)} ({clip_repr(name)})", line)
            ok = False
    return ok


def _locate(text: str, name: str, first: int | None) -> tuple[str, int | None]:
    """``("line L, column C of the formula: ", file line)`` of the first occurrence
    of proposition ``name`` in ``text``; ``first`` is the file line of line 1."""
    m = re.search(r"(?<![A-Za-z0-9_@])" + re.escape(name) + r"(?![A-Za-z0-9_@])",
                  text)
    if not m:
        return "", None
    line = text.count("\n", 0, m.start()) + 1
    column = m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
    return (f"line {line}, column {column} of the formula: ",
            None if first is None else first + line - 1)
