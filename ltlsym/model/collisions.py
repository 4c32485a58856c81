"""Collision rules: what they forbid, their conflicts with a run, and the
constraints the engines apply (docs/spec-format.md, ``collisions``).

A rule (:class:`Collisions`) forbids joint states (vertex: two robots in one
region) and joint steps (swap: two robots trading regions along an edge).
:func:`constraints` is the step-constraint hook of the engine contract
(:mod:`ltlsym.engines`): the state formula every joint state satisfies and the
robot pairs that never swap, with :func:`step_allowed` the meaning of one
joint step under them and :func:`trade` the one statement of a swap, which
:func:`collision` (the verifier's check) and both engines' step constraints
evaluate. :func:`pair_rules`, :func:`first_conflicts` and :func:`merge_rules`
serve the rules on demand of :mod:`ltlsym.lazy`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..ltl.syntax import And, Formula, Not, ap

if TYPE_CHECKING:  # annotations only: wts imports this module
    from .wts import Joint, Problem, Region

SwapPair = tuple[str, str, frozenset]
"""``(i, j, exempt)``: robots ``i`` and ``j`` never trade two regions along an
edge in one joint step, unless both regions are in ``exempt``."""


@dataclass(frozen=True)
class Collisions:
    """Collision avoidance among ``robots`` (docs/spec-format.md, ``collisions``).

    ``vertex``: no two of them are ever in the same region; ``swap``: no two of
    them ever trade places along an edge (``a -> b`` and ``b -> a`` in one joint
    step, ``a != b``). Regions in ``exempt`` may be shared (a swap is allowed
    only when both of its regions are exempt). Both are constraints on every
    joint state and step of a plan, the initial state included.
    """

    robots: tuple[str, ...]
    vertex: bool = True
    swap: bool = True
    exempt: frozenset[Region] = frozenset()



def vertex_invariant(problem: Problem) -> Formula:
    """The vertex rules of ``problem.collisions`` as one state formula:
    ``!(i@q & j@q)`` for every pair of a rule's robots and every region ``q``
    both have, except the rule's exempt regions (the engines keep it as an
    invariant, with the task's own)."""
    parts = []
    for rule in problem.collisions:
        if not rule.vertex:
            continue
        for k, i in enumerate(rule.robots):
            for j in rule.robots[k + 1:]:
                common = set(problem.wts[i].regions) & set(problem.wts[j].regions)
                parts += [Not(And(ap(f"{i}@{q}"), ap(f"{j}@{q}")))
                          for q in sorted(common - rule.exempt, key=repr)]
    return And(*parts)


def swap_pairs(problem: Problem) -> list[SwapPair]:
    """``(i, j, exempt)`` for every pair of robots a swap rule of
    ``problem.collisions`` covers (the engines forbid their swapping steps)."""
    out = []
    for rule in problem.collisions:
        if rule.swap:
            out += [(i, j, rule.exempt) for k, i in enumerate(rule.robots)
                    for j in rule.robots[k + 1:]]
    return out


def trade(at_i, at_j, to_i, to_j, forbidden):
    """Whether robots ``i`` and ``j``, stepping ``at_i -> to_i`` and ``at_j ->
    to_j``, trade two distinct regions along an edge that their rule does not
    exempt (``forbidden``: not both regions exempt). Written with ``&`` so that
    it reads Python values and numpy arrays (elementwise) alike: the explicit
    engine evaluates it on arrays of steps, the symbolic one edge by edge."""
    return (at_i != at_j) & (to_i == at_j) & (to_j == at_i) & forbidden


def swap_forbidden(exempt: frozenset, a: Region, b: Region) -> bool:
    """Whether a swap rule exempting ``exempt`` forbids trading ``a`` and ``b``
    (it allows it only when both are exempt)."""
    return not (a in exempt and b in exempt)


@dataclass(frozen=True)
class Constraints:
    """What ``problem.collisions`` forbid, as data for the engines: every joint
    state satisfies ``invariant`` (the vertex rules, a state formula over
    ``i@q`` propositions) and no joint step is a swap of a pair of ``swaps``
    (:func:`step_allowed`). A state or step is allowed exactly when
    :func:`collision` finds nothing."""

    invariant: Formula
    swaps: tuple[SwapPair, ...]


def constraints(problem: Problem) -> Constraints:
    """The state and step constraints of ``problem.collisions``: the
    step-constraint hook of the engine contract (:mod:`ltlsym.engines`), which
    every engine applies to its product."""
    return Constraints(vertex_invariant(problem), tuple(swap_pairs(problem)))


def step_allowed(swaps: Iterable[SwapPair], robots: Sequence[str], src: Joint,
                 dst: Joint) -> bool:
    """Whether the joint step ``src -> dst`` (regions in ``robots`` order)
    keeps every swap pair of ``swaps``: no pair :func:`trade` regions."""
    pos = {r: k for k, r in enumerate(robots)}
    for i, j, exempt in swaps:
        a, b = src[pos[i]], src[pos[j]]
        if trade(a, b, dst[pos[i]], dst[pos[j]], swap_forbidden(exempt, a, b)):
            return False
    return True


def collision(problem: Problem, a: Joint, b: Joint | None) -> str | None:
    """What the joint state ``a`` (and the step ``a -> b``, if given) breaks
    of ``problem.collisions``, or ``None``."""
    pos = dict(zip(problem.robots, a, strict=True))
    nxt = None if b is None else dict(zip(problem.robots, b, strict=True))
    for rule in problem.collisions:
        broken = _broken(rule, pos, nxt)
        if broken is not None:
            return broken
    return None


def _broken(rule: Collisions, pos: Mapping, nxt: Mapping | None) -> str | None:
    """What ``rule`` forbids of the positions ``pos`` (and the step into
    ``nxt``), or ``None``."""
    for k, i in enumerate(rule.robots):
        for j in rule.robots[k + 1:]:
            if rule.vertex and pos[i] == pos[j] and pos[i] not in rule.exempt:
                return f"{i} and {j} are both in {pos[i]!r}"
            if rule.swap and nxt is not None and trade(
                    pos[i], pos[j], nxt[i], nxt[j],
                    swap_forbidden(rule.exempt, pos[i], pos[j])):
                return f"{i} and {j} swap {pos[i]!r} and {pos[j]!r}"
    return None


def pair_rules(problem: Problem) -> tuple[Collisions, ...]:
    """``problem.collisions`` as rules over two robots each (the same vertex,
    swap and exempt parts): together they forbid exactly what the rules do."""
    out: dict[Collisions, None] = {}
    for rule in problem.collisions:
        for k, i in enumerate(rule.robots):
            for j in rule.robots[k + 1:]:
                out.setdefault(Collisions((i, j), rule.vertex, rule.swap,
                                          rule.exempt), None)
    return tuple(out)


def first_conflicts(problem: Problem, rules: Iterable[Collisions],
                    run: Sequence[Joint]) -> list[Collisions]:
    """At the first state (or step) of ``run`` that breaks one of ``rules``,
    each conflict as a rule of its own over the two robots: a vertex rule for
    the shared region, every other region exempt, or a swap rule for the
    edge's regions the broken rule does not exempt. Each forbids what ``run``
    does there and only what its rule forbids (empty: ``run`` keeps them all)."""
    rules = list(rules)
    for k, a in enumerate(run):
        pos = dict(zip(problem.robots, a, strict=True))
        nxt = (dict(zip(problem.robots, run[k + 1], strict=True))
               if k + 1 < len(run) else None)
        out = [c for r in rules for c in _conflicts(problem, r, pos, nxt)]
        if out:
            return out
    return []


def _conflicts(problem: Problem, rule: Collisions, pos: Mapping,
               nxt: Mapping | None) -> list[Collisions]:
    """The conflicts of ``pos`` (and the step into ``nxt``) with ``rule``,
    each as a rule over two robots that forbids just that conflict's regions."""
    out = []
    for k, i in enumerate(rule.robots):
        for j in rule.robots[k + 1:]:
            one = Collisions((i, j), rule.vertex, rule.swap, rule.exempt)
            if _broken(one, pos, None) is not None:
                out.append(_only(problem, (i, j), True, {pos[i]}))
            elif _broken(one, pos, nxt) is not None:
                out.append(_only(problem, (i, j), False,
                                 {pos[i], pos[j]} - rule.exempt))
    return out


def _only(problem: Problem, robots: tuple[str, str], vertex: bool,
          regions) -> Collisions:
    """A vertex (or swap) rule over ``robots`` for ``regions`` alone."""
    every = set(problem.wts[robots[0]].regions) | set(problem.wts[robots[1]].regions)
    return Collisions(robots, vertex, not vertex, frozenset(every - set(regions)))


def merge_rules(rules: Iterable[Collisions]) -> tuple[Collisions, ...]:
    """``rules`` with the same robots and parts merged into one, exempt where
    all of them are: it forbids what one of them does (a region or swap is
    forbidden unless every rule exempts it)."""
    out: dict[tuple, frozenset] = {}
    for r in rules:
        key = (r.robots, r.vertex, r.swap)
        out[key] = out[key] & r.exempt if key in out else r.exempt
    return tuple(Collisions(robots, vertex, swap, exempt)
                 for (robots, vertex, swap), exempt in out.items())
