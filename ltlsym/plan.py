"""Plans (prefix-suffix lassos of joint states), results, and their verification.

A plan's run is ``prefix + suffix + suffix + ...``; its first joint state is the
team's initial state (``prefix`` may be empty when that state lies on the cycle).
``prefix_cost`` is the cost of the steps from ``run[0]`` until ``suffix[0]`` is
entered; ``suffix_cost`` is the cost of one turn of the cycle back to
``suffix[0]`` (DESIGN section 1).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from .model.wts import Joint

FULL_MODEL = "full model"
PRUNED_MODEL = "pruned model"


@dataclass(frozen=True)
class Plan:
    robots: tuple[str, ...]
    prefix: tuple[Joint, ...]
    suffix: tuple[Joint, ...]
    prefix_cost: float
    suffix_cost: float

    def cost(self, alpha: float) -> float:
        """``J = prefix_cost + alpha * suffix_cost``."""
        return self.prefix_cost + alpha * self.suffix_cost

    def run(self, turns: int = 1) -> tuple[Joint, ...]:
        """``prefix`` followed by ``turns`` turns of the suffix."""
        return tuple(self.prefix) + tuple(self.suffix) * turns

    def path_of(self, robot: str) -> tuple[list, list]:
        """One robot's ``(prefix, suffix)`` region sequences."""
        k = self.robots.index(robot)
        return [j[k] for j in self.prefix], [j[k] for j in self.suffix]


@dataclass(frozen=True)
class Result:
    """The answer of :func:`ltlsym.solve`.

    ``status`` is ``"ok"`` (``satisfiable`` is then decided) or
    ``"resource limit"`` (``satisfiable`` is ``None``). ``optimal_over`` is
    ``"full model"`` or ``"pruned model"``: the model whose optimum ``cost`` is.
    """

    spec: str
    satisfiable: bool | None
    engine: str
    pruned: bool
    alpha: float
    plan: Plan | None = None
    stats: dict = field(default_factory=dict)
    status: str = "ok"
    message: str = ""
    explanation: tuple[str, ...] | None = None

    @property
    def optimal_over(self) -> str:
        return PRUNED_MODEL if self.pruned else FULL_MODEL

    @property
    def cost(self) -> float | None:
        return None if self.plan is None else self.plan.cost(self.alpha)

    @property
    def prefix_cost(self) -> float | None:
        return None if self.plan is None else self.plan.prefix_cost

    @property
    def suffix_cost(self) -> float | None:
        return None if self.plan is None else self.plan.suffix_cost

    def to_dict(self) -> dict:
        """The plan JSON of DESIGN section 4, as a dict."""
        out = {"spec": self.spec, "satisfiable": self.satisfiable,
               "engine": self.engine, "pruned": self.pruned,
               "optimal_over": self.optimal_over, "alpha": _num(self.alpha),
               "cost": _num(self.cost), "prefix_cost": _num(self.prefix_cost),
               "suffix_cost": _num(self.suffix_cost)}
        if self.plan is not None:
            robots = list(self.plan.robots)
            out["robots"] = robots
            out["prefix"] = [dict(zip(robots, j)) for j in self.plan.prefix]
            out["suffix"] = [dict(zip(robots, j)) for j in self.plan.suffix]
        if self.status != "ok":
            out["status"] = self.status
        if self.message:
            out["message"] = self.message
        if self.explanation is not None:
            out["explanation"] = list(self.explanation)
        out["stats"] = self.stats
        return out

    def to_json(self, indent: int | None = None) -> str:
        """The plan JSON of DESIGN section 4."""
        return json.dumps(self.to_dict(), indent=indent)


def _num(x):
    """Integral floats print as integers (``30``, not ``30.0``)."""
    if isinstance(x, float) and x.is_integer():
        return int(x)
    return x


@dataclass
class Outcome:
    """What an engine returns: an optimal plan over the model it was given (or
    ``None`` when that product has no accepting lasso) and its statistics."""

    plan: Plan | None
    stats: dict = field(default_factory=dict)
