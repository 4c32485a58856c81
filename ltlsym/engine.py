"""The engine contract: what :func:`ltlsym.solve` asks of an engine.

An engine is a module with ``NAME``, ``OPTIONS`` (its options and their
defaults), ``solve`` and ``nonempty`` (as dd's ``_abc.BDD`` states one
interface for several BDD backends). An engine with ``COST_BOUND = True``
also takes ``solve(..., cost_bound=B)``: it may leave out plans dearer than
``B``, and sets ``stats["beyond_bound"]`` when the plan it returns (or none)
may therefore not be the optimum. An engine with ``COST_LAYERS = True``
searches one cost layer per distinct cost: :func:`ltlsym.solve` hands it
real-valued costs on a grid (:mod:`ltlsym.quantize`), and its plan then
carries a lower bound. Both engines answer the same question
and must agree on every problem: the optimal plan for an
:class:`~ltlsym.objective.Objective` over the problem's wTSs as given (full or
reduced by pruning), and its emptiness.

An engine with ``EXACT = False`` (the events engine) returns plans with a
proven ``lower_bound`` and raises :class:`~ltlsym.errors.ResourceLimit` where
it finds none; the other engines are exact. The registry (:data:`ENGINES`,
:func:`register`, :func:`engine_module`) names the engines by module, so
that this layer, below the engines, never imports one;
tests/engine_contract.py checks every engine registered.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol, cast

from .options import (
    check_alpha,  # noqa: F401  (the engines' check of alpha)
    check_engine,
)

if TYPE_CHECKING:  # the contract's types; importing them would load the translator
    from .limits import Limits
    from .model.wts import Problem
    from .objective import Objective
    from .plan import Outcome

ENGINES: dict[str, str] = {"auto": "ltlsym.auto",
                           "events": "ltlsym.events",
                           "explicit": "ltlsym.explicit.engine",
                           "symbolic": "ltlsym.symbolic.engine"}
"""The registry: engine name -> the module that implements :class:`Engine`
(imported on first use, so that a run loads only the engine it asks for)."""

DEFAULT_ENGINE = "auto"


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
    """The engine module registered as ``name`` (an ``OptionError``, naming
    the choices, for any other)."""
    return cast(Engine, importlib.import_module(ENGINES[check_engine(name, ENGINES)]))


def is_exact(name: str) -> bool:
    """Does the engine registered as ``name`` answer exactly (optima and
    emptiness)? An engine with ``EXACT = False`` returns plans with a proven
    lower bound and never claims that no plan exists."""
    return getattr(engine_module(name), "EXACT", True)


def exact_engines() -> list[str]:
    """The exact engines of the registry, by name."""
    return [n for n in sorted(ENGINES) if is_exact(n)]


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


