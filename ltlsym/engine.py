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
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

from .limits import Limits
from .model.wts import Problem
from .objective import Objective
from .options import check_alpha  # noqa: F401  (the engines' check of alpha)
from .plan import Outcome


class Engine(Protocol):
    NAME: str
    OPTIONS: Mapping[str, object]

    def solve(self, problem: Problem, objective: Objective, *, alpha: float,
              limits: Limits, **options) -> Outcome:
        """The minimal-cost plan, or ``Outcome(None, stats)`` when none exists."""

    def nonempty(self, problem: Problem, objective: Objective, *, limits: Limits,
                 **options) -> tuple[bool, int | None]:
        """Whether a plan exists, and the reachable product states if known."""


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


