"""Collision rules enforced on demand (lazy constraint generation, as in
counterexample-guided refinement): an engine wrapped so that its ``solve``
starts with no collision rule and adds, conflict by conflict, only the parts
of the rules its plans break (docs/optimality.md, "Collision rules on
demand").

A conflict is two robots in one region, or two robots trading the regions of
an edge; its rule (:func:`~ltlsym.model.collisions.first_conflicts`) forbids just
that region, or that edge's regions, to just those two robots. A problem
with a subset of the rules' conflicts forbidden is a relaxation: each plan of
the full problem is one of the relaxation, so the relaxation's optimum is
``<=`` the full one, and a relaxation without a plan proves that the full
problem has none. When the relaxation's optimal plan keeps every rule, it is
a plan of the full problem of minimal cost: optimal. Otherwise the conflicts
at the plan's first collision are forbidden too and the relaxation solved
again; each round forbids a conflict the rules forbid and the relaxation did
not, so the loop ends, at worst with the rules whole. A vertex rule over many
robots and regions costs a BDD exponential in them (a node per set of regions
taken); the conflicts a plan actually meets are usually few.

Each round's optimum is a lower bound of the next: an engine that takes a
``cost_bound`` (``COST_BOUND``, :mod:`ltlsym.engines`) is given the last
optimum, and solves again without it when the bound was too low.
"""

from __future__ import annotations

import dataclasses
import time

from .cbs import Repair, conflict_free
from .errors import ResourceLimit, VerificationError
from .model.collisions import first_conflicts, merge_rules
from .model.costs import close
from .model.wts import Problem
from .plan import Outcome, Plan, verify


class LazyCollisions:
    """``engine`` (a module of the engine contract, :mod:`ltlsym.engines`)
    whose ``solve`` and ``nonempty`` enforce collision rules on demand; the
    rest is the engine's own."""

    def __init__(self, engine, search: bool = True, search_after: float | None = None):
        self.engine = engine
        self.search = search
        self.search_after = SEARCH_AFTER if search_after is None else search_after

    def __getattr__(self, name):
        return getattr(self.engine, name)

    def solve(self, problem: Problem, objective, *, alpha, limits, **options
              ) -> Outcome:
        """The engine's optimal plan of ``problem``, the rules' conflicts
        forbidden round by round, each round's plan first given to
        conflict-based search (:mod:`ltlsym.cbs`; with ``search``): a plan
        found at the round's optimum is optimal. When a limit ends the rounds,
        the cheapest plan the search found is returned with the last round's
        optimum as its lower bound. The rounds, conflicts and searches go
        into the stats."""
        if not problem.collisions:
            return self.engine.solve(problem, objective, alpha=alpha, limits=limits,
                                     **options)
        state = _Rounds(problem, time.perf_counter())
        try:
            return self._rounds(problem, objective, alpha, limits, options, state)
        except ResourceLimit:
            if state.best is None:
                raise
            return Outcome(state.best, state.stats(), lower_bound=state.low)

    def nonempty(self, problem: Problem, objective, *, limits, **options
                 ) -> tuple[bool, int | None]:
        """Whether ``problem`` has a plan, its collision rules enforced on
        demand too (pruning's emptiness checks ask this): none when the
        relaxation has none; else :meth:`solve`'s rounds up to the first plan
        that keeps every rule, the search's or a round's. The reachable
        states are the relaxation's."""
        free = dataclasses.replace(problem, collisions=())
        found, reachable = self.engine.nonempty(free, objective, limits=limits,
                                                **options)
        if not found or not problem.collisions:
            return found, reachable
        state = _Rounds(problem, time.perf_counter())
        out = self._rounds(problem, objective, problem.alpha, limits, options, state,
                           first=True)
        return out.plan is not None, reachable

    def _rounds(self, problem, objective, alpha, limits, options, state,
                first: bool = False) -> Outcome:
        """The rounds; with ``first``, up to the first plan that keeps the
        rules, optimal or not."""
        bound = None
        while True:
            limits.check()
            state.rounds += 1
            relaxed = dataclasses.replace(problem,
                                          collisions=merge_rules(state.enforced))
            began = time.perf_counter()
            out = self._bounded(relaxed, objective, bound, alpha, limits, options)
            if out.stats.get("beyond_bound"):
                state.misses += 1
                out = self._bounded(relaxed, objective, None, alpha, limits, options)
            plan = out.plan
            found = [] if plan is None else first_conflicts(
                problem, problem.collisions, plan.run() + plan.suffix[:1])
            if plan is None or not found:
                if plan is not None:
                    state.search["seconds_best_plan"] = time.perf_counter() - \
                        state.started
                out.stats.update(state.stats())
                return out
            bound = plan.cost(alpha)
            state.low = max(state.low, bound if out.lower_bound is None
                            else out.lower_bound)
            took = time.perf_counter() - began
            if self.search and out.lower_bound is None and took >= self.search_after:
                seconds = max(SEARCH_SECONDS, 2 * took)
                _search(problem, objective, plan, alpha, limits, seconds, state)
                best = state.best
                if best is not None and (first or best.cost(alpha) <= state.low):
                    low = None if best.cost(alpha) <= state.low else state.low
                    out = Outcome(best, dict(out.stats), lower_bound=low)
                    out.stats.update(state.stats())
                    return out
            state.enforced += dict.fromkeys(r for r in found
                                            if r not in state.enforced)

    def _bounded(self, problem, objective, bound, alpha, limits, options) -> Outcome:
        """The engine's solve, given ``bound`` if it takes one."""
        options = {k: v for k, v in options.items() if k != "cost_bound"}
        if bound is not None and getattr(self.engine, "COST_BOUND", False):
            options["cost_bound"] = bound
        return self.engine.solve(problem, objective, alpha=alpha, limits=limits,
                                 **options)


SEARCH_AFTER = 0.1
"""The least time (s) a round's solve takes for its plan to go to the
search: rounds faster than this cost less than a search, so the rounds alone
go on (``LazyCollisions(..., search_after=0)``: every round's plan)."""


SEARCH_SECONDS = 1.0
"""The least time each round gives conflict-based search (twice the round's
own time when that is more), after the search's root: half on the plan's own
shape, a quarter on each wider shape tried."""


WIDER = ((0, 1), (1, 0), (1, 1), (0, 2), (2, 0), (1, 2), (2, 1), (2, 2), (3, 3),
         (4, 4))
"""The wider shapes tried, once per solve while no plan is known, ``(wait,
linger)``: the team waits that many steps more at the start and at the
cycle's end, which costs more but leaves the robots room to give way."""


def _search(problem, objective, plan, alpha, limits, seconds, state) -> None:
    """Conflict-based search on ``plan``'s shape (``seconds / 2`` after its
    root); in the first round that searches, while no plan is known, on ever
    wider shapes (:data:`WIDER`, ``seconds / 4`` each after its root), up to
    the first that keeps the rules: an upper bound above the round's optimum,
    which later rounds may improve on. (Later rounds' plans have much the
    same shape; where none has a plan, as when the rules leave none at all,
    the sweep is paid once.)"""
    state.searched(conflict_free(problem, objective, plan, alpha, limits,
                                 seconds / 2), alpha)
    if state.widened:
        return
    state.widened = True
    for wait, linger in WIDER:
        if state.best is not None:
            return
        state.searched(conflict_free(problem, objective, plan, alpha, limits,
                                     seconds / 4, wait=wait, linger=linger), alpha)


class _Rounds:
    """What the rounds have found so far: the conflicts forbidden, the last
    round's optimum (a lower bound), the cheapest plan the search found."""

    def __init__(self, problem: Problem, started: float):
        self.problem, self.started = problem, started
        self.enforced: list = []
        self.rounds = self.misses = 0
        self.low: float = 0
        self.best: Plan | None = None
        self.widened = False
        self.search: dict = {"cbs_searches": 0, "cbs_nodes": 0, "seconds_cbs": 0.0}

    def searched(self, repair: Repair, alpha: float) -> None:
        """Take in one search's plan and statistics (when the cheapest so far
        was found: ``seconds_best_plan``)."""
        self.search["cbs_searches"] += 1
        self.search["cbs_nodes"] += repair.stats["cbs_nodes"]
        self.search["seconds_cbs"] += repair.stats["seconds_cbs"]
        self.search["cbs_result"] = repair.stats["cbs_result"]
        plan = repair.plan
        if plan is not None and not _valid(self.problem, plan):
            self.search["cbs_rejected"] = self.search.get("cbs_rejected", 0) + 1
            plan = None
        if plan is not None and (self.best is None
                                 or plan.cost(alpha) < self.best.cost(alpha)):
            self.best = plan
            self.search["seconds_best_plan"] = time.perf_counter() - self.started
        if self.best is not None and close(self.best.cost(alpha), self.low):
            self.low = self.best.cost(alpha)

    def stats(self) -> dict:
        return {**_stats(self.problem, self.enforced, self.rounds, self.started),
                "collision_bound_misses": self.misses, **self.search}


def _valid(problem: Problem, plan: Plan) -> bool:
    """Whether ``plan`` passes the independent check (a search's plan that
    does not is dropped, and counted)."""
    try:
        verify(problem, plan)
    except VerificationError:
        return False
    return True


def _stats(problem: Problem, enforced: list, rounds: int, started: float) -> dict:
    """Rounds, robot pairs under a rule, pairs and conflicts forbidden."""
    pairs = {frozenset((i, j)) for r in problem.collisions
             for k, i in enumerate(r.robots) for j in r.robots[k + 1:]}
    return {"collision_rounds": rounds, "collision_pairs": len(pairs),
            "collision_pairs_enforced": len({frozenset(r.robots) for r in enforced}),
            "collision_conflicts_enforced": len(enforced),
            "seconds_collision_rounds": time.perf_counter() - started}
