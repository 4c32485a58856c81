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

The step-constraint hook: an engine applies the problem's collision rules
through :func:`ltlsym.model.collisions.constraints` alone, keeping its
``invariant`` (with the objective's) on every joint state and only the joint
steps that :func:`~ltlsym.model.collisions.step_allowed` allows under its
``swaps`` (each engine in its own form: the explicit one on arrays of steps,
the symbolic one as a BDD per swap pair, both evaluating
:func:`~ltlsym.model.collisions.trade`). A new kind of rule changes that
module, not the engines.

The registry (:data:`ENGINES`, :func:`register`, :func:`engine_module`,
:func:`engine_names`) names the engines by module, so that this layer, below
the engines, never imports one; tests/engine_contract.py checks every engine
registered, and a test or benchmark that must leave an engine out (the
``auto`` engine, which hands each problem to another; an engine that is not
exact) selects by a property of its :class:`Registration`, never by name.

An engine registered with ``exact=False`` (the events engine, module
attribute ``EXACT = False``) returns plans with a proven ``lower_bound`` and
raises :class:`~ltlsym.errors.ResourceLimit` where it finds none; the others
are exact: optima, and emptiness.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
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

@dataclass(frozen=True)
class Registration:
    """One registered engine: the dotted name of the module that implements
    :class:`Engine`, and what the registry knows of it without importing it."""

    module: str
    delegates: bool = False
    """It searches nothing itself: each problem goes to another registered
    engine, whose name its result carries (``auto``)."""
    exact: bool = True
    """Its plans are optimal and its "no plan" is a proof (else: plans with a
    lower bound, and :class:`~ltlsym.errors.ResourceLimit` where none is found)."""


ENGINES: dict[str, Registration] = {
    "auto": Registration("ltlsym.auto", delegates=True),
    "events": Registration("ltlsym.events", exact=False),
    "explicit": Registration("ltlsym.explicit.engine"),
    "symbolic": Registration("ltlsym.symbolic.engine")}
"""The registry: engine name -> its :class:`Registration` (the module imported
on first use, so that a run loads only the engine it asks for)."""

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


def register(name: str, module: str, *, delegates: bool = False,
             exact: bool = True) -> None:
    """Make the engine module ``module`` (a dotted name) known as ``name``:
    ``solve(..., engine=name)``, the command line's ``--engine`` choices and
    the engine-contract tests all read :data:`ENGINES`."""
    ENGINES[name] = Registration(module, delegates, exact)


def engine_names(*, delegates: bool | None = None,
                 exact: bool | None = None) -> tuple[str, ...]:
    """The registered names in name order; with ``delegates`` or ``exact``,
    only those whose registration says so (``delegates=False``: the engines
    that search; ``exact=True``: those that claim optima)."""
    return tuple(sorted(n for n, r in ENGINES.items()
                        if (delegates is None or r.delegates == delegates)
                        and (exact is None or r.exact == exact)))


def engine_module(name: str) -> Engine:
    """The engine module registered as ``name`` (an ``OptionError``, naming
    the choices, for any other)."""
    entry = ENGINES[check_engine(name, ENGINES)]
    return cast(Engine, importlib.import_module(entry.module))


def is_exact(name: str) -> bool:
    """Does the engine registered as ``name`` answer exactly (optima and
    emptiness)? One that does not returns plans with a proven lower bound and
    never claims that no plan exists."""
    return ENGINES[check_engine(name, ENGINES)].exact


def exact_engines() -> tuple[str, ...]:
    """The exact engines of the registry, by name."""
    return engine_names(exact=True)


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


