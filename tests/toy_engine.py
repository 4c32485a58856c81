"""A toy engine: the cheapest bounded lasso by brute force (tests/bruteforce.py).

It follows the engine contract (ltlsym.engines) and nothing else of ltlsym's
engines: no product, no automaton for a split objective (``phi`` is evaluated
on each lasso word; a user's automaton for the whole of ``phi`` is run on the
word instead), lassos of at most ``max_prefix`` and ``max_cycle`` joint states.
Exact on the problems whose optimal lasso fits in those bounds, as the
contract's cases do; tests/test_toy_engine.py registers it.
"""

from __future__ import annotations

import bruteforce as bf

from ltlsym.automata.words import accepts_lasso
from ltlsym.limits import NO_LIMITS, Limits
from ltlsym.objective import Objective, as_objective
from ltlsym.plan import Outcome, canonical_plan

NAME = "toy"
OPTIONS = {"max_prefix": 4, "max_cycle": 4}


def _cheapest(problem, objective, alpha, limits: Limits, options):
    opts = {**OPTIONS, **options}
    limits.check()
    target = as_objective(objective)
    accepts = aps = None
    if target.rest is None and not target.marks:  # an automaton for all of phi
        nba = target.nba
        aps = nba.aps

        def accepts(prefix, cycle):
            limits.check()
            return accepts_lasso(nba, prefix, cycle)

    return bf.cheapest_lasso(problem, alpha, opts["max_prefix"], opts["max_cycle"],
                             accepts=accepts, aps=aps)


def solve(problem, objective: Objective, *, alpha, limits: Limits = NO_LIMITS,
          **options) -> Outcome:
    """The cheapest bounded lasso on which ``phi`` holds, canonical."""
    found = _cheapest(problem, objective, alpha, limits, options)
    if found is None:
        return Outcome(None, {"reachable_states": None})
    _, prefix, cycle = found
    return Outcome(canonical_plan(problem, list(prefix), list(cycle)),
                   {"reachable_states": None})


def nonempty(problem, objective: Objective, *, limits: Limits = NO_LIMITS,
             **options) -> tuple[bool, int | None]:
    """Whether a bounded lasso satisfies ``phi`` (the costs do not matter)."""
    return _cheapest(problem, objective, 1, limits, options) is not None, None
