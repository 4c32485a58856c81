"""The public calls: ``translate``, ``read_hoa``, ``load_spec``, ``solve``.

Data flows one way: spec -> problem -> (prune) -> engine -> plan -> verify ->
result. Every CLI feature is one of these calls.
"""

from __future__ import annotations

import importlib
import time

from .errors import ResourceLimit
from .limits import Limits
from .ltl.syntax import Formula
from .plan import Outcome, Result

ENGINES = {"explicit": "ltlsym.explicit.engine", "symbolic": "ltlsym.symbolic.engine"}
DEFAULT_ENGINE = "symbolic"


def parse(text: str) -> Formula:
    """Parse an LTL formula (docs/semantics.md)."""
    from .ltl.parser import parse as _parse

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
    from .model.spec import load_spec as _load_spec

    return _load_spec(path)


def engine_module(name: str):
    """The engine module: it has ``solve(problem, nba, *, alpha, limits)``."""
    if name not in ENGINES:
        raise ValueError(f"unknown engine {name!r} (choose from {', '.join(ENGINES)})")
    return importlib.import_module(ENGINES[name])


def solve(problem, engine: str = DEFAULT_ENGINE, prune: bool = True, alpha=None,
          timeout: float | None = None, max_memory: int | None = None,
          compare_full: bool = False, nba=None, explain: bool = False,
          **engine_options) -> Result:
    """Minimal-cost plan for ``problem`` (or a proof that none exists).

    With ``prune`` the robots' wTSs are first reduced by Algorithm 1 of the paper
    and the optimum is over the reduced model; otherwise it is the exact optimum
    of the full model. Every plan returned has passed :func:`ltlsym.plan.verify`
    against the full model.
    """
    from .plan import verify

    alpha = problem.alpha if alpha is None else alpha
    limits = Limits(timeout, max_memory)
    started = time.perf_counter()
    t0 = time.perf_counter()
    try:
        nba = translate(problem.formula, limits=limits) if nba is None else nba
    except ResourceLimit as exc:  # the translation reached the limit: no automaton
        stats = {"seconds": time.perf_counter() - started,
                 "seconds_translate": time.perf_counter() - t0}
        return Result(problem.name, None, engine, prune, alpha, None, stats,
                      status="resource limit", message=str(exc))
    translate_s = time.perf_counter() - t0
    eng = engine_module(engine)
    try:
        outcome = _run(problem, nba, eng, alpha, limits, prune, engine_options)
        if compare_full and prune:
            t_full = time.perf_counter()
            full = eng.solve(problem, nba, alpha=alpha, limits=limits,
                             **_engine_only(engine_options))
            outcome.stats["full_seconds"] = time.perf_counter() - t_full
            full_cost = None if full.plan is None else full.plan.cost(alpha)
            outcome.stats["full_cost"] = full_cost
            if full_cost is not None and outcome.plan is not None:
                outcome.stats["optimality_gap"] = outcome.plan.cost(alpha) - full_cost
    except ResourceLimit as exc:
        stats = _base_stats(problem, nba, started, translate_s)
        return Result(problem.name, None, engine, prune, alpha, None, stats,
                      status="resource limit", message=str(exc))
    if outcome.plan is not None:
        verify(problem, outcome.plan)
    stats = _base_stats(problem, nba, started, translate_s)
    stats.update(outcome.stats)
    stats["seconds"] = time.perf_counter() - started
    result = Result(problem.name, outcome.plan is not None, engine, prune, alpha,
                    outcome.plan, stats)
    if explain and outcome.plan is None:
        from .explain import explained

        left = None if timeout is None else timeout - (time.perf_counter() - started)
        result = explained(problem, result, timeout=left)
    return result


def explain_unsat(problem, engine: str = DEFAULT_ENGINE,
                  timeout: float | None = None):
    """Why ``problem`` has no plan: the texts of a minimal set of ``phi``'s
    top-level conjuncts (task conjuncts, group requirements) that is already
    unsatisfiable; ``None`` when ``problem`` has a plan (see ltlsym.explain)."""
    from .explain import explain_unsat as _explain_unsat

    return _explain_unsat(problem, engine, timeout=timeout)


def _run(problem, nba, eng, alpha, limits, prune, options) -> Outcome:
    if prune:
        from .prune import solve_pruned

        return solve_pruned(problem, nba, eng, alpha=alpha, limits=limits, **options)
    return eng.solve(problem, nba, alpha=alpha, limits=limits, **_engine_only(options))


def _engine_only(options: dict) -> dict:
    """``options`` without the pruning ones (choice, order, ...) of ltlsym.prune."""
    from .prune import PRUNE_OPTIONS

    return {k: v for k, v in options.items() if k not in PRUNE_OPTIONS}


def _base_stats(problem, nba, started: float, translate_s: float) -> dict:
    return {"nba_states": nba.num_states,
            "product_states": problem.nominal_regions * nba.num_states,
            "seconds": time.perf_counter() - started,
            "seconds_translate": translate_s}
