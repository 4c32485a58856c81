"""A lower bound on the team's optimum, one robot at a time.

A team plan is a lasso of each robot, with the prefix and cycle lengths of
the team's, and costs the sum of theirs; so the sum over the robots of a
lower bound on what each pays in any team plan is a lower bound on the team's
optimum (:func:`lower_bound`). For one robot (:func:`robot_bound`): in ``phi``
every propositional part that names only other robots becomes a free
proposition, one per part (:func:`abstract`), the formula is translated, and
the free propositions are projected away letter by letter (:func:`project`):
the automaton accepts the robot's own word of every team run that satisfies
``phi``. Its exact optimum (the explicit engine's) over the robot's key wTS
(:func:`key_wts`), onto which every run of the robot maps step by step at no
more cost, bounds what the robot pays.
"""

from __future__ import annotations

import logging
import time
from functools import cache

import numpy as np

from ..automata.nba import NBA, Cube, Edge, Guard
from ..automata.translate import translate
from ..errors import ResourceLimit
from ..explicit import engine as explicit
from ..limits import NO_LIMITS, Limits
from ..ltl import syntax as S
from ..ltl.syntax import Formula, atoms
from ..model.wts import WTS, Problem, Region, split_ap
from ..objective import as_objective
from .moves import Robot

log = logging.getLogger(__name__)


FREE = "@free"  # prefix of the stand-ins for the other robots' propositions


def abstract(f: Formula, keep) -> Formula:
    """``f`` with every propositional subformula that names no proposition
    passing ``keep`` replaced by a fresh proposition, one per distinct
    subformula (``p1`` stays one proposition wherever it is written, negated
    or not), and such parts of a conjunction or disjunction grouped into one.
    A run satisfying ``f`` satisfies the result with each stand-in read as
    its subformula; the stand-ins are projected away after translation."""
    names: dict[Formula, Formula] = {}

    def stand_in(g: Formula) -> Formula:
        if g not in names:
            names[g] = S.ap(f"{FREE}{len(names)}")
        return names[g]

    @cache
    def go(g: Formula) -> Formula:
        if not g.temporal and not any(map(keep, atoms(g))):
            return g if g.op in (S.TRUE, S.FALSE) else stand_in(g)
        if g.op in (S.AND, S.OR) and not g.temporal:
            mine = [a for a in g.args if any(map(keep, atoms(a)))]
            other = [a for a in g.args if not any(map(keep, atoms(a)))]
            join = S.And if g.op == S.AND else S.Or
            parts = [go(a) for a in mine] + ([go(join(*other))] if other else [])
            return join(*parts)
        if not g.args:
            return g
        return S.Formula(g.op, tuple(go(a) for a in g.args))

    return go(f)


def project(nba: NBA, keep) -> NBA:
    """``nba`` with every proposition failing ``keep`` quantified away
    (existentially, letter by letter: the projection of its language)."""
    aps = tuple(a for a in nba.aps if keep(a))
    edges = []
    for e in nba.edges:
        cubes = {Cube(frozenset(c.pos & set(aps)), frozenset(c.neg & set(aps)))
                 for c in e.guard.cubes}
        edges.append(Edge(e.src, Guard(sorted(cubes)), e.dst))
    return NBA(aps, nba.num_states, nba.initial, nba.accepting, tuple(edges))


def robot_nba(problem: Problem, robot: str, limits: Limits = NO_LIMITS) -> NBA:
    """The automaton of ``phi`` seen by ``robot`` alone: the other robots'
    propositional parts as free stand-ins (:func:`abstract`), translated, the
    stand-ins projected away (:func:`project`)."""
    def mine(name: str) -> bool:
        return not name.startswith(FREE) and split_ap(name)[0] == robot

    f = abstract(problem.formula, mine)
    return project(translate(f, limits=limits), mine)


def robot_bound(problem: Problem, robot: str, alpha: float,
                limits: Limits = NO_LIMITS) -> float | None:
    """A lower bound on what ``robot`` pays in any team plan: the exact
    optimum of :func:`robot_nba` over the robot's key wTS (:func:`key_wts`),
    by the explicit engine; ``None`` when it has none (no team plan either)."""
    nba = robot_nba(problem, robot, limits)
    limits.check()
    alone = Problem((robot,), {robot: key_wts(problem, robot, nba.aps)}, S.true,
                    alpha=alpha, name=f"{problem.name}:{robot}")
    out = explicit.solve(alone, as_objective(nba), alpha=alpha, limits=limits)
    return None if out.plan is None else out.plan.cost(alpha)


def key_wts(problem: Problem, robot: str, props) -> WTS:
    """The robot's *key* wTS: its start and the regions where one of
    ``props`` holds (key regions, with their places), and for each key region
    ``v`` (and for none: staying among the others for good) a region ``> v``
    where no proposition holds, standing for every region of no proposition
    from which the robot goes on to ``v``.

    Every run of the robot maps onto a run here step by step, reading the
    same letters at no more cost: a move or a stay between key regions is
    one here; a way from ``u`` through regions of no proposition to ``v``
    enters ``> v`` (at the cost of ``u``'s cheapest move to such a region),
    stays there (free) and leaves for ``v`` (at the cost of the cheapest move
    into ``v`` from one) in as many steps. A region stands for where the run
    goes next, not where it came from, so a lasso of the robot maps to a
    lasso here with the same prefix and cycle lengths, even one whose cycle
    starts on such a way; the optimum here bounds what the robot pays. (What
    a way costs between its first and its last move is not counted: charged
    on entering, by where it came from, it would break that mapping.)"""
    rb = Robot(problem, robot, {p: problem.ap_regions(p)[1] for p in props},
               frozenset())
    w = problem.wts[robot]
    start = rb.index[w.initial]
    keys = sorted({start} | set(np.flatnonzero(rb.labelled).tolist()))
    name = {u: f"key:{u}" for u in keys}
    labels: dict[Region, frozenset[str]] = {name[u]: w.places(rb.regions[u])
                                            for u in keys}
    free = ~rb.labelled
    moves: list[tuple[str, str, float]] = []
    for u in keys:
        for c, v in rb.neighbours(u):
            if v in name:
                moves.append((name[u], name[v], c))
        stay = rb.stay_cost(u)
        if stay is not None:
            moves.append((name[u], name[u], stay))
        out = [c for c, x in rb.neighbours(u) if free[x]]
        if out:
            moves += [(name[u], f"way:>{v}", min(out)) for v in [*keys, None]]
    ends: list[int | None] = [*keys, None]
    for end in ends:
        via = f"way:>{end}"
        moves.append((via, via, 0.0))
        if end is None:
            continue
        into = [c for c, x in rb.neighbours_into(end) if free[x]]
        if into:
            moves.append((via, name[end], min(into)))
    regions = tuple(dict.fromkeys([name[start], *name.values(),
                                   *(m[0] for m in moves), *(m[1] for m in moves)]))
    return WTS(regions, name[start], tuple(dict.fromkeys(moves)), labels)


def lower_bound(problem: Problem, alpha: float, limits: Limits = NO_LIMITS,
                seconds: float | None = None) -> tuple[float, int]:
    """The sum of :func:`robot_bound` over the robots ``phi`` names, and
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
            best = robot_bound(problem, r, alpha, limits)
        except ResourceLimit:
            break
        if best is not None:  # None: no plan at all (the team's search found one)
            total += best
        done += 1
    return total, done
