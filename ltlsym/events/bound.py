"""A lower bound on the team's optimum, one robot at a time.

In negation normal form every LTL operator is monotone in its literals, so
replacing the literals of every other robot by ``true`` gives a formula
``phi_i`` over robot ``i``'s propositions alone that every run satisfying
``phi`` also satisfies, projected on robot ``i`` (:func:`relax`). A team plan
is a lasso of each robot with the same prefix and cycle lengths, and its cost
is the sum of theirs; so the sum over the robots of each robot's optimum for
``phi_i``, alone on its wTS with no collision rule, is at most the team's
optimum (:func:`lower_bound`). Each robot's optimum is the explicit engine's,
exact over its full wTS.
"""

from __future__ import annotations

import logging
import time
from functools import cache

from ..errors import ResourceLimit
from ..explicit import engine as explicit
from ..limits import NO_LIMITS, Limits
from ..ltl import syntax as S
from ..ltl.nnf import nnf
from ..ltl.syntax import Formula
from ..model.wts import Problem, split_ap
from ..objective import objective

log = logging.getLogger(__name__)


def relax(f: Formula, keep) -> Formula:
    """``f`` (any LTL formula) with every literal whose proposition fails
    ``keep(name)`` replaced by ``true``, in negation normal form: implied by
    ``f`` on every word."""

    @cache
    def go(g: Formula) -> Formula:
        if g.op == S.AP:
            return g if keep(g.name) else S.true
        if g.op == S.NOT:  # NNF: negations sit on propositions
            return g if keep(g.args[0].name) else S.true
        if not g.args:
            return g
        return _rebuild(g, tuple(go(a) for a in g.args))

    return go(nnf(f))


def _rebuild(g: Formula, args: tuple[Formula, ...]) -> Formula:
    """``g``'s operator over ``args``, with ``true`` folded away."""
    if g.op == S.AND:
        return S.And(*(a for a in args if a is not S.true))
    if g.op == S.OR:
        return S.true if any(a is S.true for a in args) else S.Or(*args)
    if args[-1] is S.true and g.op in (S.UNTIL, S.RELEASE, S.WEAK_UNTIL,
                                       S.FINALLY, S.GLOBALLY, S.NEXT):
        return S.true  # a U true, a R true, a W true, F true, G true, X true
    return S.Formula(g.op, args)


def robot_formula(problem: Problem, robot: str) -> Formula:
    """``phi_i``: ``phi`` with the literals of every other robot made true."""
    return relax(problem.formula, lambda name: split_ap(name)[0] == robot)


def robot_optimum(problem: Problem, robot: str, alpha: float,
                  limits: Limits = NO_LIMITS) -> float | None:
    """The optimum of ``robot`` alone on its wTS for ``phi_i`` (``None``: no
    plan, so the team has none either); 0 when ``phi_i`` is ``true`` and
    staying is free."""
    f = robot_formula(problem, robot)
    alone = Problem((robot,), {robot: problem.wts[robot]}, f, alpha=alpha,
                    name=f"{problem.name}:{robot}")
    out = explicit.solve(alone, objective(f), alpha=alpha, limits=limits)
    return None if out.plan is None else out.plan.cost(alpha)


def lower_bound(problem: Problem, alpha: float, limits: Limits = NO_LIMITS,
                seconds: float | None = None) -> tuple[float, int]:
    """The sum of :func:`robot_optimum` over the robots ``phi`` names, and
    how many were summed: those with the most propositions first, until
    ``seconds`` or ``limits`` run out (a robot left out counts 0, which keeps
    the sum a bound)."""
    named: dict[str, int] = {}
    for a in problem.aps:
        robot = split_ap(a)[0]
        if robot in problem.wts:
            named[robot] = named.get(robot, 0) + 1
    order = sorted(named, key=lambda r: (-named[r], problem.robots.index(r)))
    stop = None if seconds is None else time.monotonic() + seconds
    total, done = 0.0, 0
    for r in order:
        if stop is not None and time.monotonic() > stop:
            break
        try:
            limits.check()
            best = robot_optimum(problem, r, alpha, limits)
        except ResourceLimit:
            break
        if best is not None:  # None: no plan at all (the team's search found one)
            total += best
        done += 1
    return total, done
