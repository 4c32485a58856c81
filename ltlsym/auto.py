"""The ``auto`` engine: each problem to the engine that suits its size.

The explicit engine builds the reachable product in arrays and searches it
with A*: on small products it answers in a fraction of the symbolic engine's
time, which pays a fixed price per cost layer for its BDDs. With many
recurrence marks the explicit cycle search carries every set of marks in its
keys, and on large teams the product no longer fits in arrays: both go to the
symbolic engine. The choice is made per call, on the model given (full, or
reduced by pruning), and recorded in the outcome's stats (``engine``,
``engine_choice``), so a result says which engine ran and why.
"""

from __future__ import annotations

import math
from types import ModuleType

from . import events
from .explicit import engine as explicit
from .limits import Limits
from .model.wts import Problem
from .objective import Objective, as_objective
from .plan import Outcome
from .symbolic import engine as symbolic

NAME = "auto"
COST_BOUND = True
"""``cost_bound`` is passed on to the symbolic engine, dropped for the explicit
one (which never needs it: its search is exact without)."""
OPTIONS = dict(symbolic.OPTIONS)
"""The symbolic engine's options (the explicit engine has none): they apply
when it is chosen."""
EXPLICIT_STATES = 50_000
"""At most this many nominal product states (the robots' region counts times
the automaton's states) go to the explicit engine ..."""
EXPLICIT_MARKS = 5
"""... when the objective has at most this many recurrence marks ..."""
EXPLICIT_REGIONS = 2_000
"""... and no robot has more regions than this: the explicit search's bounds
hold each robot's all-pairs distances (``|Q_i|^2`` floats: 32 MB at 2,000)."""


EVENTS_ROBOTS = 20
"""A team of at least this many robots ..."""
EVENTS_REGIONS = 200
"""... where a robot has at least this many regions goes, whole and unpruned,
to the events engine: no exact search reaches such products (the grid
families the symbolic engine solves exactly have at most 144 regions a robot,
the STyLuS* family at least 250)."""


def whole_problem(problem: Problem) -> tuple[str, str] | None:
    """The engine for all of ``problem``, chosen before pruning (which asks
    an exact engine), and why; ``None``: choose per model (:func:`choose`)."""
    robots = len(problem.robots)
    regions = max(len(w.regions) for w in problem.wts.values())
    if robots >= EVENTS_ROBOTS and regions >= EVENTS_REGIONS:
        return events.NAME, (f"events: {robots} robots >= {EVENTS_ROBOTS} and a "
                             f"robot with {regions:,} regions >= {EVENTS_REGIONS}: "
                             f"a plan with a bound on the full model")
    return None


def choose(problem: Problem, objective: Objective) -> tuple[ModuleType, str]:
    """The engine module for ``problem`` and why, in words."""
    objective = as_objective(objective)
    states = math.prod(len(w.regions) for w in problem.wts.values()) \
        * objective.nba.num_states
    marks = len(objective.marks)
    regions = max(len(w.regions) for w in problem.wts.values())
    if states > EXPLICIT_STATES:
        return symbolic, (f"symbolic: {states:,} nominal product states > "
                          f"{EXPLICIT_STATES:,}")
    if marks > EXPLICIT_MARKS:
        return symbolic, f"symbolic: {marks} marks > {EXPLICIT_MARKS}"
    if regions > EXPLICIT_REGIONS:
        return symbolic, (f"symbolic: a robot has {regions:,} regions > "
                          f"{EXPLICIT_REGIONS:,}")
    return explicit, (f"explicit: {states:,} nominal product states <= "
                      f"{EXPLICIT_STATES:,}, {marks} marks <= {EXPLICIT_MARKS}")


def cost_layers(problem: Problem, objective: Objective) -> bool:
    """Whether the engine chosen for ``problem`` walks cost layers
    (:mod:`ltlsym.quantize`)."""
    return getattr(choose(problem, objective)[0], "COST_LAYERS", False)


def _options(module, options: dict) -> dict:
    return options if module is symbolic else {}


def solve(problem: Problem, objective: Objective, *, alpha=1,
          limits: Limits | None = None, **options) -> Outcome:
    """The chosen engine's optimal plan; ``stats`` says which and why."""
    module, why = choose(problem, objective)
    out = module.solve(problem, objective, alpha=alpha,
                       limits=limits or Limits(), **_options(module, options))
    out.stats.update(engine=module.NAME, engine_choice=why)
    return out


def nonempty(problem: Problem, objective: Objective, *, limits: Limits | None = None,
             **options) -> tuple[bool, int | None]:
    """The chosen engine's emptiness check."""
    module, _ = choose(problem, objective)
    return module.nonempty(problem, objective, limits=limits or Limits(),
                           **_options(module, options))
