"""The public calls: ``translate``, ``read_hoa``, ``load_spec``, ``solve``.

Data flows one way: spec -> problem -> (prune) -> engine -> plan -> verify ->
result. Every CLI feature is one of these calls.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping

from .engines import DEFAULT_ENGINE, ENGINES, check_options, engine_module
from .errors import ResourceLimit
from .lazy import LazyCollisions
from .limits import Limits, out_of_memory
from .ltl.parser import parse as _parse
from .ltl.syntax import Formula
from .model.spec import load_spec as _load_spec
from .options import (
    check_declared,
    check_solve_options,
    check_timeout,
)
from .outputs.waypoints import world_steps
from .plan import Outcome, Result, verify, verify_bound
from .progress import count_text, phase
from .prune import PRUNE_OPTIONS, solve_pruned
from .quantize import CostGrid

log = logging.getLogger(__name__)

__all__ = ["DEFAULT_ENGINE", "ENGINES", "engine_module", "explain_unsat",
           "load_spec", "objective", "parse", "read_hoa", "solve", "translate"]


def parse(text: str) -> Formula:
    """Parse an LTL formula (docs/semantics.md)."""
    return _parse(text)


def translate(formula, **options):
    """LTL -> state-based Büchi automaton (``formula``: text or :class:`Formula`)."""
    from .automata.translate import translate as _translate

    f = parse(formula) if isinstance(formula, str) else formula
    return _translate(f, **options)


def read_hoa(text: str, limits=None):
    """Read a one-acceptance-set Büchi automaton in HOA v1 (as Spot prints it)."""
    from .automata.hoa import read_hoa as _read_hoa

    return _read_hoa(text, limits=limits)


def load_spec(path):
    """Load and validate a spec file into a :class:`~ltlsym.model.Problem`."""
    return _load_spec(path)


def objective(problem, nba=None, limits: Limits | None = None):
    """``phi`` of ``problem`` as the engines check it (:mod:`ltlsym.objective`):
    invariants and recurrence marks split off, the rest translated (within
    ``limits``); or, with ``nba`` (an automaton for the whole of ``phi``), that
    automaton alone."""
    from .objective import problem_objective

    return problem_objective(problem, nba, limits)


def solve(problem, engine: str = DEFAULT_ENGINE, prune: bool = True, alpha=None,
          timeout: float | None = None, max_memory: int | str | None = None,
          compare_full: bool = False, nba=None, explain: bool = False,
          lazy_collisions: bool = True, cost_resolution="auto", **options
          ) -> Result:
    """Minimal-cost plan for ``problem`` (or a proof that none exists).

    The optimum is over every plan of the team (docs/semantics.md), whatever
    automaton ``phi`` becomes (``nba``: a user's automaton for ``phi``). With
    ``prune`` the robots' wTSs are first reduced by Algorithm 1 of the paper
    and the optimum is over the reduced model; otherwise it is the exact
    optimum of the full model (an engine that is not exact, such as
    ``"events"``, always plans on the full model and bounds its optimum).
    ``options`` are the engine's (``OPTIONS`` of
    its module) and, with ``prune``, pruning's; any other is refused. With
    ``lazy_collisions`` the engine forbids the collision rules' conflicts
    (two robots in one region, or trading one edge) as its plans meet them
    (:mod:`ltlsym.lazy`: the same optimum, with far smaller BDDs than the
    rules whole). ``cost_resolution`` (``"auto"``, ``"exact"`` or a grid
    step) is for engines whose search walks cost layers (the symbolic one):
    with many distinct real-valued costs, ``"auto"`` solves on refined cost
    grids and returns the best plan with a proven ``lower_bound``
    (:mod:`ltlsym.quantize`). Every plan returned has passed
    :func:`ltlsym.plan.verify` against the full model. Every option is
    checked first (:mod:`ltlsym.options`: ``OptionError``, the command's
    words); ``max_memory`` is bytes or a size such as ``"2G"``.
    """
    checked = check_solve_options({
        "alpha": problem.alpha if alpha is None else alpha, "timeout": timeout,
        "max_memory": max_memory, "prune": prune, "compare_full": compare_full,
        "explain": explain, "lazy_collisions": lazy_collisions,
        "cost_resolution": cost_resolution})
    alpha, timeout = checked["alpha"], checked["timeout"]
    memory: int | None = checked["max_memory"]
    eng = engine_module(engine)
    routed = getattr(eng, "whole_problem", lambda _: None)(problem)
    if routed is not None:  # auto: all of it to one engine, before pruning
        engine, eng = routed[0], engine_module(routed[0])
    if not getattr(eng, "EXACT", True):
        # a plan with a bound on the full model: neither pruning's emptiness
        # checks nor collision rules on demand ask it anything it can answer
        prune = lazy_collisions = False
    _check_options(eng, engine, prune, options)
    if lazy_collisions:
        eng = LazyCollisions(eng)
    eng = CostGrid(eng, checked["cost_resolution"])
    limits = Limits(timeout, memory)
    started = time.perf_counter()
    try:
        obj = objective(problem, nba, limits)
    except ResourceLimit as exc:  # the translation reached the limit: no automaton
        stats = {"seconds": time.perf_counter() - started,
                 "seconds_translate": time.perf_counter() - started}
        return Result(problem.name, None, engine, prune, alpha, None, stats,
                      status="resource limit", message=str(exc))
    translate_s = time.perf_counter() - started
    try:
        outcome = _run(problem, obj, eng, alpha, limits, prune, options)
        if compare_full and prune:
            _compare_full(problem, obj, eng, alpha, limits, options, outcome)
    except (ResourceLimit, MemoryError) as exc:
        if isinstance(exc, MemoryError):
            exc.__traceback__ = None  # let go of the frames that hold the memory
            exc = out_of_memory(limits)
        stats = _base_stats(problem, obj, started, translate_s)
        return Result(problem.name, None, engine, prune, alpha, None, stats,
                      status="resource limit", message=str(exc))
    if outcome.plan is not None:
        verify(problem, outcome.plan)
        verify_bound(outcome.plan.cost(alpha), outcome.lower_bound)
    stats = _base_stats(problem, obj, started, translate_s)
    stats.update(outcome.stats)
    stats["seconds"] = time.perf_counter() - started
    if routed is not None:
        stats["engine_choice"] = routed[1]
    ran = outcome.stats.get("engine", engine)  # auto: the engine it chose
    result = Result(problem.name, outcome.plan is not None, ran, prune, alpha,
                    outcome.plan, stats,
                    world=None if outcome.plan is None else world_steps(problem,
                                                                        outcome.plan),
                    bound=outcome.lower_bound)
    if explain and outcome.plan is None:
        from .explain import explained

        left = None if timeout is None else max(
            timeout - (time.perf_counter() - started), 0.0)
        result = explained(problem, result, timeout=left)
    return result


def explain_unsat(problem, engine: str = DEFAULT_ENGINE,
                  timeout: float | None = None):
    """Why ``problem`` has no plan: the texts of a minimal set of ``phi``'s
    top-level conjuncts (task conjuncts, group requirements) that is already
    unsatisfiable; ``None`` when ``problem`` has a plan (see ltlsym.explain).
    ``engine`` and ``timeout`` are checked as :func:`solve` checks them."""
    from .explain import explain_unsat as _explain_unsat

    engine_module(engine)
    return _explain_unsat(problem, engine, timeout=check_timeout(timeout))


def _check_options(eng, name: str, prune: bool, options: dict) -> None:
    extra: Mapping[str, object] = PRUNE_OPTIONS if prune else {}
    where = f"engine {name!r}" + (" with pruning" if prune else "")
    check_options(eng, options, extra, where)
    check_declared(options, {**eng.OPTIONS, **extra})


def _run(problem, obj, eng, alpha, limits, prune, options) -> Outcome:
    name = getattr(eng, "NAME", "engine")
    if prune:
        return solve_pruned(problem, obj, eng, alpha=alpha, limits=limits, **options)
    nominal = count_text(problem.nominal_regions * obj.nba.num_states)
    with phase(log, "solve", f"{name} engine, full model, {nominal} nominal "
                             "product states"):
        return eng.solve(problem, obj, alpha=alpha, limits=limits, **options)


def _compare_full(problem, obj, eng, alpha, limits, options, outcome) -> None:
    """``compare_full``: the full model's optimum and pruning's gap, in stats."""

    t_full = time.perf_counter()
    full = eng.solve(problem, obj, alpha=alpha, limits=limits,
                     **{k: v for k, v in options.items() if k not in PRUNE_OPTIONS})
    outcome.stats["full_seconds"] = time.perf_counter() - t_full
    full_cost = None if full.plan is None else full.plan.cost(alpha)
    outcome.stats["full_cost"] = full_cost
    if full_cost is not None and outcome.plan is not None:
        outcome.stats["optimality_gap"] = outcome.plan.cost(alpha) - full_cost


def _base_stats(problem, obj, started: float, translate_s: float) -> dict:
    stats = obj.stats()
    stats.update(product_states=problem.nominal_regions * obj.nba.num_states,
                 seconds=time.perf_counter() - started,
                 seconds_translate=translate_s)
    return stats
