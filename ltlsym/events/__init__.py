"""The events engine: plans for large teams on large graphs, with a bound.

The exact engines search the product of every robot's wTS with the
automaton, which no longer fits past a few dozen robots. This engine searches
the events the task asks for instead: the team moves from one configuration
to the next where a guard of the automaton, a recurrence mark, or both, hold,
each robot along a cheapest path that says nothing on the way
(:mod:`ltlsym.events.moves`), best first, a prefix and then a cycle back
(:mod:`ltlsym.events.search`). Every macro-move is checked joint state by
joint state, and the plan is verified on the full model as every plan is.

The plan is not proven optimal: the engine returns it with a proven lower
bound on the full model's optimum (:mod:`ltlsym.events.bound`: the robots'
optima, each alone on its wTS for ``phi`` with the other robots' literals made
true), so the result states its gap. When the search finds no plan within its
budget, that says nothing about the problem: the engine raises
:class:`~ltlsym.errors.ResourceLimit` (exit 3), never "no plan".
"""

from __future__ import annotations

import logging
import time
from itertools import pairwise

from ..engines import check_alpha
from ..errors import ResourceLimit, VerificationError
from ..limits import NO_LIMITS, Limits
from ..model.costs import close
from ..model.wts import Problem
from ..objective import Objective, as_objective
from ..plan import Outcome, Plan, canonical_plan, verify
from .bound import lower_bound
from .moves import Team
from .search import Budget, Search

log = logging.getLogger(__name__)

NAME = "events"
EXACT = False
"""Its plans carry a lower bound; it never decides emptiness."""
OPTIONS: dict = {"branching": Budget.branching, "cycle_nodes": Budget.cycle_nodes,
                 "prefix_nodes": Budget.prefix_nodes,
                 "cycle_starts": Budget.cycle_starts,
                 "search_seconds": Budget.search_seconds, "rounds": 3,
                 "bound_seconds": 30.0}
"""The search's budget (:class:`~ltlsym.events.search.Budget`: successors per
node, nodes per search, cycle starts, and the seconds it goes on once it holds
a plan), the rounds of prefix searches steered by the last cycle, and the
seconds the lower bound may take (the robots not reached by then count 0:
still a bound)."""


def solve(problem: Problem, objective: Objective, *, alpha=1,
          limits: Limits = NO_LIMITS, rounds: int = 3, bound_seconds: float = 30.0,
          **budget) -> Outcome:
    """A plan of ``problem`` for ``objective`` with a lower bound on the full
    model's optimum (``lower_bound`` ``None`` when the plan meets it)."""
    alpha = check_alpha(alpha)
    objective = as_objective(objective)
    t0 = time.perf_counter()
    search = Search(problem, objective, alpha, limits, Budget(**budget))
    found = _rounds(search, rounds)
    stats: dict = dict(search.stats, seconds_search=time.perf_counter() - t0)
    if found is None:
        raise ResourceLimit("the events search found no plan within its budget "
                            "(this says nothing of whether one exists)")
    team = search.team
    plan = canonical_plan(problem, [team.joint(x) for x in found.prefix],
                          [team.joint(x) for x in found.cycle])
    try:  # a limit reached while polishing keeps the plan in hand
        plan = polish(problem, plan, alpha, limits)
        plan = straighten(problem, plan, team, alpha, limits)
    except ResourceLimit:
        stats["polish"] = "stopped at the limit"
    t0 = time.perf_counter()
    bound, robots = lower_bound(problem, alpha, limits, seconds=bound_seconds)
    stats.update(seconds_bound=time.perf_counter() - t0, bound_robots=robots)
    cost = plan.cost(alpha)
    if bound >= cost or close(bound, cost):
        return Outcome(plan, stats, None)
    return Outcome(plan, stats, bound)


def polish(problem: Problem, plan: Plan, alpha: float, limits: Limits) -> Plan:
    """``plan`` with every robot that need not move on the cycle kept at one
    of the regions it visits there, one robot at a time, the dearest first,
    each change kept when the plan still verifies and costs less."""
    order = sorted(range(len(problem.robots)),
                   key=lambda k: -_cycle_cost(problem, plan, k))
    for k in order:
        if _cycle_cost(problem, plan, k) <= 0:
            break
        for here in dict.fromkeys(j[k] for j in plan.suffix):
            limits.check()
            cycle = [j[:k] + (here,) + j[k + 1:] for j in plan.suffix]
            better = _checked(problem, list(plan.prefix), cycle)
            if better is not None and better.cost(alpha) < plan.cost(alpha):
                plan = better
                break
    return plan


def straighten(problem: Problem, plan: Plan, team: Team, alpha: float,
               limits: Limits) -> Plan:
    """``plan`` with each robot's prefix replaced by its cheapest path to
    where the cycle starts (leaving at once or as late as it can), one robot
    at a time, each change kept when the plan still verifies and costs less."""
    for k, rb in enumerate(team.robots):
        run = [j[k] for j in plan.prefix] + [plan.suffix[0][k]]
        a, b = rb.index[run[0]], rb.index[run[-1]]
        if a == b or not rb.reaches(a, b):
            continue
        path = [rb.regions[q] for q in rb.path(a, b)]
        pad = len(run) - len(path)
        if pad < 0 or _moved_cost(problem, k, run) <= _moved_cost(problem, k, path):
            continue
        for lane in (path + [path[-1]] * pad, [path[0]] * pad + path):
            limits.check()
            prefix = [j[:k] + (q,) + j[k + 1:] for j, q in zip(plan.prefix, lane,
                                                              strict=False)]
            better = _checked(problem, prefix, list(plan.suffix))
            if better is not None and better.cost(alpha) < plan.cost(alpha):
                plan = better
                break
    return plan


def _checked(problem: Problem, prefix: list, cycle: list) -> Plan | None:
    """The canonical plan of ``prefix cycle^omega`` if it is one of the
    problem's and verifies, else ``None``."""
    run = prefix + cycle + cycle[:1]
    if any(problem.joint_cost(a, b) is None for a, b in pairwise(run)):
        return None
    try:
        plan = canonical_plan(problem, prefix, cycle)
        verify(problem, plan)
    except VerificationError:
        return None
    return plan


def _moved_cost(problem: Problem, k: int, regions: list) -> float:
    w = problem.wts[problem.robots[k]]
    return sum((w.cost(a, b) or 0) for a, b in pairwise(regions))


def _cycle_cost(problem: Problem, plan: Plan, k: int) -> float:
    w = problem.wts[problem.robots[k]]
    loop = [j[k] for j in plan.suffix] + [plan.suffix[0][k]]
    return sum((w.cost(a, b) or 0) for a, b in zip(loop, loop[1:], strict=False))


def _rounds(search: Search, rounds: int):
    """The cheapest lasso of up to ``rounds`` prefix searches, each steered
    by the cycle of the one before (:meth:`Search.learn`); a limit reached
    after the first ends the rounds with what was found."""
    best = None
    for k in range(rounds):
        try:
            found = search.lasso()
        except ResourceLimit:
            if best is None:
                raise
            break
        log.info("events search round %d: %s", k + 1,
                 "no lasso" if found is None else f"cost {found.cost(search.alpha):g}")
        if found is None or (best is not None and
                             found.cost(search.alpha) >= best.cost(search.alpha)):
            break
        best = found
        search.learn(found)
    return best


def nonempty(problem: Problem, objective: Objective, *, limits: Limits = NO_LIMITS,
             **options) -> tuple[bool, int | None]:
    """A plan exists when the search finds one; otherwise the engine cannot
    tell (:class:`~ltlsym.errors.ResourceLimit`)."""
    out = solve(problem, objective, limits=limits, **options)
    return out.plan is not None, None
