"""The explicit engine: build the reachable product, then the optimal team lasso.

``solve(problem, objective, *, alpha, limits) -> Outcome`` (docs/internals.md).
Phases, each timed in ``stats``: ``product`` (breadth-first construction of the
team's product with the objective's automaton, in numpy arrays, joint states
violating the invariant dropped), ``scc`` (prefix costs by multi-source
Dijkstra and the fair cores of :func:`~ltlsym.explicit.search.fair_cores`) and
``search`` (the exact cycle search of :class:`~ltlsym.explicit.search.CycleSearch`).
"""

from __future__ import annotations

import dataclasses
import logging
import time

import numpy as np

from ..engines import check_alpha
from ..limits import NO_LIMITS, Limits
from ..ltl.syntax import And, atoms
from ..model.collisions import constraints
from ..model.wts import Problem
from ..objective import Objective, as_objective
from ..plan import Outcome, canonical_plan
from ..transfer import Profiles
from .halves import MeetSearch
from .halves import applies as meet_applies
from .product import Product, ap_bits, build_product, compile_state
from .search import CycleSearch, Fair, fair_cores, graph, mark_bits, shortest_from
from .search import team_graph as _team_graph

log = logging.getLogger(__name__)

NAME = "explicit"
OPTIONS: dict = {}


def solve(problem: Problem, objective: Objective, *, alpha=1,
          limits: Limits = NO_LIMITS) -> Outcome:
    """The minimal ``prefix_cost + alpha * suffix_cost`` plan of ``problem``'s
    wTSs (as given) for ``objective`` (or an automaton for the whole of
    ``phi``), or ``Outcome(None, stats)``."""
    alpha = check_alpha(alpha)
    objective = as_objective(objective)
    stats: dict = {}
    t0 = time.perf_counter()
    prod, bit, words = product(problem, objective, limits)
    stats.update(reachable_states=prod.num_states, reachable_edges=prod.num_edges,
                 accepting_states=int(prod.accepting.sum()), product_layers=prod.layers,
                 seconds_product=time.perf_counter() - t0)
    limits.check()
    log.info("fair cores: start, %d product states", prod.num_states)
    t0 = time.perf_counter()
    g = graph(prod)
    d, d_pred = shortest_from(g, prod.initial)
    masks = prod.masks(words)
    marks = mark_bits(objective, masks, bit, words)
    fair = fair_cores(prod, g, marks, objective)
    stats.update(sccs=fair.sccs, fair_sccs=fair.cores, fair_states=int(fair.fair.sum()),
                 seconds_scc=time.perf_counter() - t0)
    limits.check()
    t0 = time.perf_counter()
    if not fair.fair[prod.initial].any():
        stats["seconds_search"] = time.perf_counter() - t0
        return Outcome(None, stats)
    log.info("cycle search: start")
    profiles = None if objective.universal else Profiles(objective.nba)
    if profiles is not None:
        marks, objective = accepting_mark(prod, fair, marks, objective)
    team = team_graph(prod, fair, objective, masks, marks, bit, profiles)
    stats["team_states"] = len(team.codes)
    search = CycleSearch(prod, team, objective, profiles, d, d_pred, fair, alpha,
                         limits)
    lasso = MeetSearch(search).run() if meet_applies(search) else search.run()
    stats.update({f"search_{k}": v for k, v in search.stats.items()})
    stats["seconds_search"] = time.perf_counter() - t0
    if lasso is None:
        raise AssertionError("explicit engine: a fair initial state but no cycle")
    prefix = [prod.joint(p) for p in lasso.prefix]
    cycle = [_joint(prod, team.regs[:, x]) for x in lasso.cycle]
    return Outcome(canonical_plan(problem, prefix, cycle), stats)


def nonempty(problem: Problem, objective: Objective, *,
             limits: Limits = NO_LIMITS) -> tuple[bool, int]:
    """Has ``problem`` a plan for ``objective``? ``(answer, reachable states)``.

    Emptiness only (for the growth loop of :mod:`ltlsym.prune`): the reachable
    product and its fair cores, without prefix costs or the cycle search.
    """
    objective = as_objective(objective)
    prod, bit, words = product(problem, objective, limits)
    limits.check()
    log.info("fair cores: start, %d product states", prod.num_states)
    marks = mark_bits(objective, prod.masks(words), bit, words)
    fair = fair_cores(prod, graph(prod), marks, objective)
    return bool(fair.fair[prod.initial].any()), prod.num_states


def product(problem: Problem, objective: Objective,
            limits: Limits) -> tuple[Product, dict[str, int], int]:
    """The reachable product of the team with the objective's automaton, over
    letters of every proposition the objective names; joint states that violate
    the invariant are not part of it."""
    rules = constraints(problem)
    invariant = And(objective.invariant, rules.invariant)
    aps = list(dict.fromkeys((*objective.nba.aps, *problem.aps, *atoms(invariant))))
    bit, words = ap_bits(aps)
    test = compile_state(invariant, bit, words)
    return build_product(problem, objective.nba, limits, aps,
                         lambda _regs, masks: test(masks), rules.swaps), bit, words


def accepting_mark(prod: Product, fair: Fair, marks: np.ndarray,
                   objective: Objective) -> tuple[np.ndarray, Objective]:
    """One more required mark, set at the joint states of accepting core
    states: the automaton's run on an accepted lasso enters accepting states
    infinitely often, on a cycle of the product inside a core, so every
    accepted cycle of the team visits such a joint state. Often few (a
    counter's last level), they are a good place to freeze the cycle."""
    bit = len(objective.marks)
    at = np.isin(prod.code, np.unique(prod.code[prod.accepting & fair.core]))
    if at[fair.core].all():
        return marks, objective
    if bit > 61 or marks.dtype == object:
        marks = marks.astype(object) | np.where(at, 1 << bit, 0).astype(object)
    else:
        marks = marks | (at.astype(np.int64) << bit)
    acceptance = tuple((need | 1 << bit, avoid) for need, avoid in objective.acceptance)
    return marks, dataclasses.replace(objective, acceptance=acceptance)


def team_graph(prod: Product, fair: Fair, objective: Objective, masks: np.ndarray,
               marks: np.ndarray, bit: dict[str, int], profiles: Profiles | None):
    """The team graph of the cores, with marks and automaton letters per state."""
    letters = np.zeros(prod.num_states, dtype=np.int64)
    if profiles is not None:
        nba_bits = [bit[a] for a in objective.nba.aps]
        sub = np.zeros(prod.num_states, dtype=object)
        for k, b in enumerate(nba_bits):
            on = ((masks[:, b // 64] >> np.uint64(b % 64)) & np.uint64(1)) == 1
            sub[on] += 1 << k
        for value in set(sub[fair.core].tolist()):
            letter = frozenset(a for k, a in enumerate(objective.nba.aps)
                               if value >> k & 1)
            letters[sub == value] = profiles.letter(letter)
    return _team_graph(prod, fair.core, marks, letters)


def _joint(prod: Product, regs: np.ndarray) -> tuple:
    return tuple(m.regions[int(regs[i])] for i, m in enumerate(prod.moves))
