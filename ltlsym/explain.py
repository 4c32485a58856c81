"""Explaining "no plan": a minimal unsatisfiable set of top-level conjuncts.

``phi = phi_task & phi_com``; its top-level conjuncts are the conjuncts of the
task and one requirement per communication group. Deletion-based core
extraction: drop one conjunct at a time and keep it dropped when the rest is
still unsatisfiable on the product with the full wTSs (no pruning: a reduced
model could lose plans). The result is irreducible: every conjunct in it is
needed, since dropping any one of them leaves a satisfiable remainder.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .engines import DEFAULT_ENGINE, engine_module
from .limits import Limits
from .ltl.syntax import AND, And, Formula
from .model.wts import Group, Problem, phi_com
from .objective import problem_objective


@dataclass(frozen=True)
class Conjunct:
    """One top-level conjunct: a task conjunct (``formula``) or a group's
    requirement (``group``); ``text`` is its formula in ltlsym's syntax."""

    text: str
    formula: Formula | None = None
    group: Group | None = None


def conjuncts(problem: Problem) -> tuple[Conjunct, ...]:
    """The task's top-level conjuncts, then each group's ``phi_com`` part."""
    task = problem.task
    parts = task.args if task.op == AND else (task,)
    out = [Conjunct(str(f), formula=f) for f in parts if f.op != "true"]
    out += [Conjunct(str(phi_com([g])), group=g) for g in problem.groups]
    return tuple(out)


def sub_problem(problem: Problem, keep) -> Problem:
    """``problem`` with only the conjuncts ``keep``: same robots and wTSs."""
    task = And(*(c.formula for c in keep if c.formula is not None))
    groups = tuple(c.group for c in keep if c.group is not None)
    return dataclasses.replace(problem, task=task, groups=groups)


def is_satisfiable(problem: Problem, engine: str, limits: Limits) -> bool:
    """Whether the full wTSs have a plan for ``phi`` (the engine's emptiness
    check on the objective ``solve`` builds, translated within ``limits``: no
    optimal lasso is needed)."""
    target = problem_objective(problem, limits=limits)
    limits.check()
    return engine_module(engine).nonempty(problem, target, limits=limits)[0]


def minimal_core(problem: Problem, engine: str, limits: Limits,
                 check_whole: bool = True) -> tuple[Conjunct, ...] | None:
    """Deletion-based minimal unsatisfiable subset of :func:`conjuncts`.

    ``None`` when the whole conjunction is satisfiable (``check_whole``).
    Raises :class:`~ltlsym.errors.ResourceLimit` when ``limits`` run out.
    """
    keep = list(conjuncts(problem))
    if check_whole and is_satisfiable(problem, engine, limits):
        return None
    for c in list(keep):
        trial = [k for k in keep if k is not c]
        if not is_satisfiable(sub_problem(problem, trial), engine, limits):
            keep = trial
    return tuple(keep)


def explain_unsat(problem: Problem, engine: str | None = None, *,
                  timeout: float | None = None,
                  check_whole: bool = True) -> tuple[str, ...] | None:
    """The texts of a minimal unsatisfiable set of ``phi``'s top-level
    conjuncts (empty when the team has no infinite run at all), or ``None``
    when ``phi`` is satisfiable on the full model."""
    core = minimal_core(problem, engine or DEFAULT_ENGINE, Limits(timeout),
                        check_whole)
    return None if core is None else tuple(c.text for c in core)


def explained(problem: Problem, result, *, timeout: float | None = None):
    """``result`` with its ``explanation`` set when it says "no plan"."""
    if result.satisfiable is not False:
        return result
    why = explain_unsat(problem, result.engine, timeout=timeout,
                        check_whole=result.pruned)
    return dataclasses.replace(result, explanation=why)
