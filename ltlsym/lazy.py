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

from .model.collisions import first_conflicts, merge_rules
from .model.wts import Problem
from .plan import Outcome


class LazyCollisions:
    """``engine`` (a module of the engine contract, :mod:`ltlsym.engines`)
    whose ``solve`` enforces collision rules on demand; ``nonempty`` and the
    rest are the engine's own."""

    def __init__(self, engine):
        self.engine = engine

    def __getattr__(self, name):
        return getattr(self.engine, name)

    def solve(self, problem: Problem, objective, *, alpha, limits, **options
              ) -> Outcome:
        """The engine's optimal plan of ``problem``, the rules' conflicts
        forbidden round by round; the rounds and conflicts go into the stats."""
        if not problem.collisions:
            return self.engine.solve(problem, objective, alpha=alpha, limits=limits,
                                     **options)
        enforced: list = []
        started = time.perf_counter()
        rounds = misses = 0
        bound = None
        while True:
            limits.check()
            rounds += 1
            relaxed = dataclasses.replace(problem, collisions=merge_rules(enforced))
            out = self._bounded(relaxed, objective, bound, alpha, limits, options)
            if out.stats.get("beyond_bound"):
                misses += 1
                out = self._bounded(relaxed, objective, None, alpha, limits, options)
            plan = out.plan
            found = [] if plan is None else first_conflicts(
                problem, problem.collisions, plan.run() + plan.suffix[:1])
            if plan is None or not found:
                out.stats.update(_stats(problem, enforced, rounds, started),
                                 collision_bound_misses=misses)
                return out
            enforced += dict.fromkeys(r for r in found if r not in enforced)
            bound = plan.cost(alpha)

    def _bounded(self, problem, objective, bound, alpha, limits, options) -> Outcome:
        """The engine's solve, given ``bound`` if it takes one."""
        options = {k: v for k, v in options.items() if k != "cost_bound"}
        if bound is not None and getattr(self.engine, "COST_BOUND", False):
            options["cost_bound"] = bound
        return self.engine.solve(problem, objective, alpha=alpha, limits=limits,
                                 **options)


def _stats(problem: Problem, enforced: list, rounds: int, started: float) -> dict:
    """Rounds, robot pairs under a rule, pairs and conflicts forbidden."""
    pairs = {frozenset((i, j)) for r in problem.collisions
             for k, i in enumerate(r.robots) for j in r.robots[k + 1:]}
    return {"collision_rounds": rounds, "collision_pairs": len(pairs),
            "collision_pairs_enforced": len({frozenset(r.robots) for r in enforced}),
            "collision_conflicts_enforced": len(enforced),
            "seconds_collision_rounds": time.perf_counter() - started}
