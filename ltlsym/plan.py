"""Plans (prefix-suffix lassos of joint states), results, and their verification.

A plan's run is ``prefix + suffix + suffix + ...``; its first joint state is the
team's initial state (``prefix`` may be empty when that state lies on the cycle).
``prefix_cost`` is the cost of the steps from ``run[0]`` until ``suffix[0]`` is
entered; ``suffix_cost`` is the cost of one turn of the cycle back to
``suffix[0]`` (docs/semantics.md).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from itertools import pairwise

from .errors import VerificationError
from .ltl.semantics import holds
from .model.collisions import collision
from .model.costs import close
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
    world: dict | None = None  # map workspaces: the plan in metres (docs/maps.md)
    bound: float | None = None  # a proven lower bound below cost; None: optimal

    @property
    def optimal_over(self) -> str:
        return PRUNED_MODEL if self.pruned else FULL_MODEL

    @property
    def cost(self) -> float | None:
        return None if self.plan is None else self.plan.cost(self.alpha)

    @property
    def lower_bound(self) -> float | None:
        """A proven lower bound on the optimum over ``optimal_over`` (the cost
        itself when the plan is proven optimal); ``None`` without a plan."""
        if self.plan is None:
            return None
        cost = self.plan.cost(self.alpha)
        return cost if self.bound is None else min(self.bound, cost)

    @property
    def gap(self) -> float | None:
        """``(cost - lower_bound) / cost``: 0 for a proven optimum (docs/semantics.md,
        "Certified, not only exact"); ``None`` without a plan."""
        return optimality_gap(self.cost, self.lower_bound)

    @property
    def prefix_cost(self) -> float | None:
        return None if self.plan is None else self.plan.prefix_cost

    @property
    def suffix_cost(self) -> float | None:
        return None if self.plan is None else self.plan.suffix_cost

    def to_dict(self) -> dict:
        """The plan JSON of docs/plan-format.md, as a dict."""
        out = {"spec": self.spec, "satisfiable": self.satisfiable,
               "engine": self.engine, "pruned": self.pruned,
               "optimal_over": self.optimal_over, "alpha": _num(self.alpha),
               "cost": _num(self.cost), "prefix_cost": _num(self.prefix_cost),
               "suffix_cost": _num(self.suffix_cost),
               "lower_bound": _num(self.lower_bound), "gap": _num(self.gap)}
        if self.plan is not None:
            robots = list(self.plan.robots)
            out["robots"] = robots
            out["prefix"] = [_named(robots, j) for j in self.plan.prefix]
            out["suffix"] = [_named(robots, j) for j in self.plan.suffix]
        if self.status != "ok":
            out["status"] = self.status
        if self.message:
            out["message"] = self.message
        if self.explanation is not None:
            out["explanation"] = list(self.explanation)
        out["stats"] = self.stats
        if self.world is not None:
            out["world"] = self.world
        return out

    def to_json(self, indent: int | None = None) -> str:
        """The plan JSON of docs/plan-format.md."""
        return json.dumps(self.to_dict(), indent=indent, default=_plain)


def _named(robots: list[str], joint: Joint) -> dict:
    return dict(zip(robots, joint, strict=True))


def _plain(x):
    """JSON for numpy scalars and other number-likes an engine may leave in stats."""
    if hasattr(x, "item"):
        return x.item()
    if isinstance(x, (set, frozenset, tuple)):
        return list(x)
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def _num(x):
    """Integral floats print as integers (``30``, not ``30.0``) where that is
    exact (below 2**53: ``1e30`` stays ``1e+30``, not 31 digits of noise)."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 2**53:
        return int(x)
    return x


def optimality_gap(cost: float | None, lower_bound: float | None) -> float | None:
    """``(cost - lower_bound) / cost``, 0 when both are 0 (or the bound is the
    cost); ``None`` when either is unknown."""
    if cost is None or lower_bound is None:
        return None
    if cost <= lower_bound or cost == 0:
        return 0
    return (cost - lower_bound) / cost


@dataclass
class Outcome:
    """What an engine returns: a plan over the model it was given (or ``None``
    when that product has no accepting lasso) and its statistics.

    ``lower_bound`` is ``None`` when the plan is optimal over that model;
    otherwise a proven lower bound on that optimum, below the plan's cost
    (a method that cannot prove its plan optimal: docs/semantics.md)."""

    plan: Plan | None
    stats: dict = field(default_factory=dict)
    lower_bound: float | None = None


def canonical(prefix: list[Joint], cycle: list[Joint]) -> tuple[list, list]:
    """The canonical lasso of the run ``prefix cycle^omega``: the primitive
    cycle (no shorter cycle repeats to it), then the shortest prefix (while the
    prefix ends with the cycle's last state, that state starts the cycle)."""
    prefix, cycle = list(prefix), list(cycle)
    n = len(cycle)
    for p in range(1, n + 1):
        if n % p == 0 and cycle == cycle[:p] * (n // p):
            cycle = cycle[:p]
            break
    while prefix and prefix[-1] == cycle[-1]:
        cycle = [prefix.pop()] + cycle[:-1]
    return prefix, cycle


def canonical_plan(problem, prefix: list[Joint], cycle: list[Joint]) -> Plan:
    """The plan of the lasso ``prefix cycle^omega`` in canonical form, with its
    costs added up from the wTSs (exact numbers)."""
    prefix, cycle = canonical(prefix, cycle)
    run = prefix + cycle[:1]
    loop = cycle + cycle[:1]
    return Plan(problem.robots, tuple(prefix), tuple(cycle),
                sum((problem.joint_cost(a, b) for a, b in pairwise(run)), 0),
                sum((problem.joint_cost(a, b) for a, b in pairwise(loop)), 0))


def _check_steps(problem, run: list[Joint], what: str) -> float:
    """Every step of ``run`` is a move of every robot; returns their cost."""
    total = 0
    for k, (a, b) in enumerate(pairwise(run)):
        for robot, qa, qb in zip(problem.robots, a, b, strict=True):
            c = problem.wts[robot].cost(qa, qb)
            if c is None:
                raise VerificationError(
                    f"{what} step {k} ({a} -> {b}): {robot} has no move "
                    f"{qa!r} -> {qb!r}")
            total += c
    return total


def _check_collisions(problem, run: list[Joint]) -> None:
    """Every joint state and step of ``run`` keeps ``problem.collisions``."""
    for k, a in enumerate(run[:-1]):
        broken = collision(problem, a, run[k + 1])
        if broken is not None:
            raise VerificationError(f"collision at step {k} ({a} -> {run[k + 1]}): "
                                    f"{broken}")


def verify_bound(cost: float, lower_bound: float | None) -> None:
    """A lower bound an engine claims is finite, non-negative and not above the
    cost of the plan it came with."""
    if lower_bound is None:
        return
    if not (math.isfinite(lower_bound) and lower_bound >= 0):
        raise VerificationError(f"the lower bound {lower_bound} is not a finite "
                                f"number >= 0")
    if lower_bound > cost and not close(lower_bound, cost):
        raise VerificationError(f"the lower bound {lower_bound} is above the "
                                f"plan's cost {cost}")


def verify(problem, plan: Plan) -> None:
    """Check ``plan`` against ``problem``, independently of any engine.

    The run starts at the initial joint state, every step (the cycle's closing
    step ``suffix[-1] -> suffix[0]`` included) is a move of every robot's wTS,
    ``phi`` holds on the lasso word (``ltl.semantics.holds``) and
    ``prefix_cost`` / ``suffix_cost`` are the sums of the move costs, no
    collision rule of the problem is broken and the lasso is canonical
    (:func:`canonical`). Raises
    :class:`VerificationError` naming the first failure.
    """
    if tuple(plan.robots) != tuple(problem.robots):
        raise VerificationError(f"plan robots {plan.robots} are not the problem's "
                                f"{problem.robots}")
    if not plan.suffix:
        raise VerificationError("the suffix (the cycle) is empty")
    for k, j in enumerate(tuple(plan.prefix) + tuple(plan.suffix)):
        if len(j) != len(problem.robots):
            raise VerificationError(f"joint state {k} {j} has {len(j)} regions for "
                                    f"{len(problem.robots)} robots")
        for robot, q in zip(problem.robots, j, strict=True):
            if q not in problem.wts[robot].index:
                raise VerificationError(f"joint state {k} {j}: {q!r} is not a region "
                                        f"of {robot}")
    start = (plan.prefix or plan.suffix)[0]
    if tuple(start) != tuple(problem.initial):
        raise VerificationError(f"the run starts at {start}, not at the initial "
                                f"joint state {problem.initial}")
    prefix_cost = _check_steps(problem, list(plan.prefix) + [plan.suffix[0]], "prefix")
    loop = list(plan.suffix) + [plan.suffix[0]]
    suffix_cost = _check_steps(problem, loop, "suffix")
    if not close(prefix_cost, plan.prefix_cost):
        raise VerificationError(f"prefix_cost is {plan.prefix_cost}, but its moves "
                                f"add up to {prefix_cost}")
    if not close(suffix_cost, plan.suffix_cost):
        raise VerificationError(f"suffix_cost is {plan.suffix_cost}, but its moves "
                                f"add up to {suffix_cost}")
    _check_collisions(problem, list(plan.prefix) + list(plan.suffix) + [plan.suffix[0]])
    prefix = [problem.letter(j) for j in plan.prefix]
    cycle = [problem.letter(j) for j in plan.suffix]
    if not holds(problem.formula, prefix, cycle):
        raise VerificationError(f"phi does not hold on the plan's lasso: "
                                f"{problem.formula}")
    if canonical(list(plan.prefix), list(plan.suffix)) != (list(plan.prefix),
                                                        list(plan.suffix)):
        raise VerificationError("the lasso is not canonical: its prefix could be "
                                "shorter or its cycle repeats a shorter one")
