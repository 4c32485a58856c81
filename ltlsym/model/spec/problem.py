"""A whole spec: read, checked key by key, and built into a :class:`Problem`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ...errors import SpecError, SpecErrors
from ...limits import NO_LIMITS, Limits, out_of_memory
from ..wts import WTS, Expect, Problem
from .check import FLOAT_MAX, Checker
from .groups import check_groups
from .kinds import check_workspace
from .load import CAPS, Caps, Source, read_spec_text, read_yaml
from .robots import check_robots
from .rules import check_shared_starts, check_top_collisions
from .task import check_task
from .text import join, show
from .write import problem_to_dict

TOP_KEYS = ("name", "workspace", "robots", "groups", "task", "alpha", "expect",
            "collisions")
EXPECT_KEYS = ("satisfiable", "cost")


def _check_expect(chk: Checker, data: Mapping) -> Expect | None:
    if "expect" not in data:
        return None
    raw = data["expect"]
    if not chk.mapping(raw, "expect", "expect"):
        return None
    chk.keys(raw, "expect", EXPECT_KEYS)
    sat, cost = raw.get("satisfiable"), raw.get("cost")
    if sat is not None:
        chk.boolean(sat, "expect.satisfiable", "expect.satisfiable")
    if cost is not None:
        chk.number(cost, "expect.cost", "expect.cost", cap=FLOAT_MAX)
        if sat is False:
            chk.error("expect.cost", "an unsatisfiable spec has no cost")
    return Expect(sat, cost)


def problem_from_dict(data, source: str | None = None, info: Source | None = None,
                      *, limits: Limits | None = None, caps: Caps = CAPS) -> Problem:
    """A validated :class:`Problem` from spec data (as ``yaml.safe_load`` gives it).

    ``source`` names the file in error messages and gives the default name;
    ``info`` is what the YAML reader knew (:func:`read_yaml`: lines, duplicate
    keys).
    Raises :class:`SpecErrors` listing every problem found, or
    :class:`~ltlsym.errors.ResourceLimit` when ``limits`` are reached while
    the workspaces are built.
    """
    limits = NO_LIMITS if limits is None else limits
    chk = Checker(source, info, caps, limits)
    if not isinstance(data, Mapping):
        chk.error("", f"a spec is a mapping of keys ({', '.join(TOP_KEYS)}), "
                  f"got {show(data)}")
        chk.raise_errors()
    for parent, key, line in chk.info.duplicates:
        if parent != "robots":
            chk.error(join(parent, key), f"duplicate key {key!r}", line)
    chk.keys(data, "", TOP_KEYS, required=("robots",))
    name = data.get("name", Path(source).stem if source else "problem")
    if not isinstance(name, str) or not name:
        chk.error("name", f"name must be text, got {show(name)}")
    shared = check_workspace(chk, data["workspace"], "workspace") \
        if "workspace" in data else None
    robots = check_robots(chk, data, shared) if "robots" in data else None
    groups, rules = check_groups(chk, data, robots) if robots is not None \
        else ([], [])
    top = check_top_collisions(chk, data, robots, groups)
    rules = ([("collisions", top)] if top is not None else []) + rules
    if robots is not None:
        check_shared_starts(chk, robots, rules)
    task = check_task(chk, data, robots)
    alpha = data.get("alpha", 1)
    chk.number(alpha, "alpha", "alpha")
    expect = _check_expect(chk, data)
    chk.raise_errors()
    assert robots is not None and task is not None  # else there were errors
    try:
        wts = _build(robots, source)
    except MemoryError:
        raise out_of_memory(limits) from None
    return Problem(tuple(robots), wts, task, tuple(groups), alpha, name, expect,
                   source, tuple(rule for _, rule in rules))


def _build(robots: dict, source: str | None) -> dict[str, WTS]:
    wts = {}
    for r, (ws, start) in robots.items():
        try:
            wts[r] = ws.wts(start)
        except ValueError as err:  # a case the checks above missed: still no half-load
            raise SpecErrors([SpecError(source, join("robots", r), str(err))]) from None
    return wts


def validate_problem(problem: Problem) -> None:
    """Check a problem built in code by the rules a spec file obeys; raises
    :class:`SpecErrors` (key paths as in the equivalent spec) when it breaks one."""
    try:
        data = problem_to_dict(problem)
    except ValueError as err:
        raise SpecErrors([SpecError(problem.source, "collisions", str(err))]) from None
    problem_from_dict(data, problem.source)


def load_spec(path, *, limits: Limits | None = None, caps: Caps = CAPS) -> Problem:
    """Read, validate and build the spec file ``path`` (docs/spec-format.md).

    The file is read only if it is a regular file within ``caps.file_bytes``;
    YAML nesting, nodes and alias expansion, and what the spec asks for
    (regions, robots, formula size and depth, costs) are capped by ``caps``;
    ``limits`` (and any enforced by the process) are checked throughout.
    Raises :class:`SpecErrors` or :class:`~ltlsym.errors.ResourceLimit`.
    """
    limits = NO_LIMITS if limits is None else limits
    file = str(path)
    try:
        text = read_spec_text(path, caps)
        data, info = read_yaml(text, file, caps, limits)
        return problem_from_dict(data, file, info, limits=limits, caps=caps)
    except MemoryError:
        raise out_of_memory(limits) from None
    except RecursionError:
        raise SpecErrors([SpecError(file, "", "nested too deeply to read")]) from None
