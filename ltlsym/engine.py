"""The engine contract: what :func:`ltlsym.solve` asks of an engine.

An engine is a module with ``NAME``, ``OPTIONS`` (its options and their
defaults), ``solve`` and ``nonempty`` (as dd's ``_abc.BDD`` states one
interface for several BDD backends). An engine with ``COST_BOUND = True``
also takes ``solve(..., cost_bound=B)``: it may leave out plans dearer than
``B``, and sets ``stats["beyond_bound"]`` when the plan it returns (or none)
may therefore not be the optimum. Both engines answer the same question
and must agree on every problem: the optimal plan for an
:class:`~ltlsym.objective.Objective` over the problem's wTSs as given (full or
reduced by pruning), and its emptiness.

The registry (:data:`ENGINES`, :func:`register`, :func:`engine_module`) names
the engines by module, so that this layer, below the engines, never imports
one; tests/engine_contract.py checks every engine registered.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from typing import Protocol, cast

from .limits import Limits
from .model.wts import Problem
from .objective import Objective
from .plan import Outcome

ENGINES: dict[str, str] = {"explicit": "ltlsym.explicit.engine",
                           "symbolic": "ltlsym.symbolic.engine"}
"""The registry: engine name -> the module that implements :class:`Engine`
(imported on first use, so that a run loads only the engine it asks for)."""

DEFAULT_ENGINE = "symbolic"


class Engine(Protocol):
    NAME: str
    OPTIONS: Mapping[str, object]

    def solve(self, problem: Problem, objective: Objective, *, alpha: float,
              limits: Limits, **options) -> Outcome:
        """The minimal-cost plan, or ``Outcome(None, stats)`` when none exists."""

    def nonempty(self, problem: Problem, objective: Objective, *, limits: Limits,
                 **options) -> tuple[bool, int | None]:
        """Whether a plan exists, and the reachable product states if known."""


def register(name: str, module: str) -> None:
    """Make the engine module ``module`` (a dotted name) known as ``name``:
    ``solve(..., engine=name)``, the command line's ``--engine`` choices and
    the engine-contract tests all read :data:`ENGINES`."""
    ENGINES[name] = module


def engine_module(name: str) -> Engine:
    """The engine module registered as ``name``."""
    if name not in ENGINES:
        raise ValueError(f"unknown engine {name!r} (choose from {', '.join(ENGINES)})")
    return cast(Engine, importlib.import_module(ENGINES[name]))


def check_options(engine: Engine, options: Mapping, extra: Mapping[str, object],
                  where: str) -> None:
    """Refuse an option that neither ``engine`` nor ``extra`` (pruning's
    options, when pruning) declares, naming the valid ones."""
    valid = {**engine.OPTIONS, **extra}
    unknown = sorted(set(options) - set(valid))
    if unknown:
        names = ", ".join(sorted(valid)) or "none"
        raise ValueError(f"unknown option {unknown[0]!r} for {where} "
                         f"(valid options: {names})")


def check_alpha(alpha) -> float:
    """``alpha`` (the suffix's weight) must be a finite number ``>= 0``."""
    if isinstance(alpha, bool) or not isinstance(alpha, int | float) \
            or not math.isfinite(alpha) or alpha < 0:
        raise ValueError(f"alpha must be a finite number >= 0, got {alpha!r}")
    return alpha
