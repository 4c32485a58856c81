"""Collision rules enforced on demand (lazy constraint generation, as in
counterexample-guided refinement): an engine wrapped so that its ``solve``
starts with no collision rule and adds, pair of robots by pair, only the rules
its plans break (docs/optimality.md, "Collision rules on demand").

Every rule of ``problem.collisions`` is one conjunction of rules over two
robots (:func:`~ltlsym.model.wts.pair_rules`). A problem with a subset of them
is a relaxation: each plan of the full problem is one of the relaxation, so
the relaxation's optimum is ``<=`` the full one, and a relaxation without a
plan proves that the full problem has none. When the relaxation's optimal
plan keeps every rule, it is a plan of the full problem of minimal cost:
optimal. Otherwise the rules broken at the plan's first collision are added
and the relaxation solved again; each round adds a rule, so the loop ends,
at worst with every rule in force. A rule over many robots costs a BDD
exponential in them (a vertex rule needs a node per set of regions taken);
the pairs a plan actually meets are usually few.
"""

from __future__ import annotations

import dataclasses
import time

from .model.wts import Problem, first_broken, pair_rules
from .plan import Outcome


class LazyCollisions:
    """``engine`` (a module of the engine contract, :mod:`ltlsym.engine`)
    whose ``solve`` enforces collision rules on demand; ``nonempty`` and the
    rest are the engine's own."""

    def __init__(self, engine):
        self.engine = engine

    def __getattr__(self, name):
        return getattr(self.engine, name)

    def solve(self, problem: Problem, objective, *, alpha, limits, **options
              ) -> Outcome:
        """The engine's optimal plan of ``problem``, collision rules added
        round by round; the rounds and pairs enforced go into the stats."""
        if not problem.collisions:
            return self.engine.solve(problem, objective, alpha=alpha, limits=limits,
                                     **options)
        rules = pair_rules(problem)
        enforced: list = []
        started = time.perf_counter()
        rounds = 0
        while True:
            limits.check()
            rounds += 1
            relaxed = dataclasses.replace(problem, collisions=tuple(enforced))
            out = self.engine.solve(relaxed, objective, alpha=alpha, limits=limits,
                                    **options)
            broken = [] if out.plan is None else first_broken(
                problem, (r for r in rules if r not in enforced),
                out.plan.run() + out.plan.suffix[:1])
            if not broken:
                out.stats.update(collision_rounds=rounds,
                                 collision_pairs=len(rules),
                                 collision_pairs_enforced=len(enforced),
                                 seconds_collision_rounds=time.perf_counter() - started)
                return out
            enforced += broken
