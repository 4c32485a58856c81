"""Random small planning problems for tests: plain generators and hypothesis
strategies built from one description, so both are deterministic (a seeded
``random.Random`` or a hypothesis draw) and shrink alike.

- ``random_problem(rng, ...)`` / ``tiny_problem(rng, ...)``: plain generators.
- ``problems(...)`` / ``tiny_problems(...)``: hypothesis strategies.

A problem has 1-4 robots on random connected graphs (undirected, or directed
with weakly connected, possibly dead-end, structure) or small grids; the
product of the robots' region counts is at most ``max_product`` (2,000 by
default, 60 for tiny problems). Costs are integers 0..5, sometimes quarters or
decimal floats, stays sometimes free or absent; labels ``base`` / ``goal`` are
optional. The task is a conjunction of 1-3 patterns (G F visit, F visit,
sequencing, avoidance, until, response, meeting) over the robots' propositions;
groups, when present, are valid for the spec loader (every robot in a group,
the group graph connected). Satisfiable and unsatisfiable problems both occur
(avoiding the start, dead ends, one-way edges, unreachable places).
"""

from __future__ import annotations

import random

from hypothesis import strategies as st

from ltlsym.ltl.syntax import And, F, Formula, G, Implies, Not, Or, U, ap
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.wts import WTS, Group, Problem

ROBOT_NAMES = ("r1", "r2", "r3", "r4")
LABELS = ("base", "goal")
ALPHAS = (0, 1, 1, 1, 0.5, 2, 10, 1.5, 0.25)
PATTERNS = ("visit", "eventually", "sequence", "avoid", "until", "response", "meet")


class _Rng:
    """The choices a generator makes, over a ``random.Random``."""

    def __init__(self, rng: random.Random):
        self.rng = rng

    def integer(self, lo: int, hi: int) -> int:
        return self.rng.randint(lo, hi)

    def choice(self, seq):
        return seq[self.integer(0, len(seq) - 1)]

    def chance(self, percent: int) -> bool:
        return self.integer(0, 99) < percent


class _Draw(_Rng):
    """The same choices, drawn by hypothesis (so examples shrink)."""

    def __init__(self, draw):
        self.draw = draw

    def integer(self, lo: int, hi: int) -> int:
        return self.draw(st.integers(lo, hi))


def _cost(ch: _Rng, floats: bool):
    """A move cost: an integer 0..5, or (with ``floats``) sometimes a float."""
    if floats and ch.chance(30):
        return ch.choice((0.25, 0.5, 1.25, 2.75, 0.1, 0.3, 1.7))
    return ch.integer(0, 5)


def _region_ids(ch: _Rng, n: int) -> list:
    """Region ids ``1..n`` or (sometimes) names ``p1..pn``, shared by every robot."""
    return [f"p{k}" for k in range(1, n + 1)] if ch.chance(25) else list(
        range(1, n + 1))


def _graph_edges(ch: _Rng, ids: list, directed: bool, floats: bool) -> list:
    """A random spanning tree (edges oriented at random when directed) plus extras."""
    pairs: dict[tuple, object] = {}
    for k in range(1, len(ids)):
        a, b = ids[ch.integer(0, k - 1)], ids[k]
        if directed and ch.chance(50):
            a, b = b, a
        pairs[(a, b)] = _cost(ch, floats)
        if directed and ch.chance(50):
            pairs.setdefault((b, a), _cost(ch, floats))
    for _ in range(ch.integer(0, len(ids))):
        a, b = ch.choice(ids), ch.choice(ids)
        if a == b:
            continue
        if not directed and (b, a) in pairs:
            continue
        pairs.setdefault((a, b), _cost(ch, floats))
    return [[a, b, c] for (a, b), c in pairs.items()]


def _labels(ch: _Rng, ids: list) -> dict:
    if not ch.chance(30):
        return {}
    out: dict = {}
    for name in LABELS:
        for _ in range(ch.integer(1, 2)):
            out.setdefault(ch.choice(ids), set()).add(name)
    return out


def random_wts(ch: _Rng, ids: list, start, floats: bool = True) -> WTS:
    """A random wTS on regions ``ids``: a small grid or a connected graph."""
    n = len(ids)
    shape = [(r, n // r) for r in range(2, n) if n % r == 0 and n // r > 1]
    if isinstance(ids[0], int) and shape and ch.chance(20):
        rows, cols = ch.choice(shape)
        moves = ch.choice((4, 8))
        cost = "euclidean" if moves == 8 and floats and ch.chance(50) else \
            ch.integer(0, 3)
        return grid_wts(rows, cols, start, moves=moves, move_cost=cost,
                        stay=ch.chance(85), labels=_labels(ch, ids))
    directed = ch.chance(50)
    stay = ch.chance(80)
    stay_cost = ch.choice((0, 1, 1, 2)) if stay else None
    return graph_wts(ids, _graph_edges(ch, ids, directed, floats), start,
                     directed=directed, stay=stay, stay_cost=stay_cost,
                     labels=_labels(ch, ids))


def _places(w: WTS) -> list[str]:
    """Place names of a wTS: region ids (as text), then labels."""
    labels = sorted(set().union(*w.labels.values())) if w.labels else []
    return [str(q) for q in w.regions] + labels


def _prop(ch: _Rng, robots, wts) -> Formula:
    r = ch.choice(robots)
    return ap(f"{r}@{ch.choice(_places(wts[r]))}")


def _meet(ch: _Rng, robots, common: list) -> Formula:
    """``G F (AND_i i@l)`` for 1-2 robots (or all) at a common region ``l``."""
    k = ch.integer(1, min(2, len(robots)))
    who = list(robots) if ch.chance(20) else [ch.choice(robots) for _ in range(k)]
    place = ch.choice(common)
    return G(F(And(*(ap(f"{r}@{place}") for r in dict.fromkeys(who)))))


def random_pattern(ch: _Rng, robots, wts, common: list) -> Formula:
    """One formula of the pattern families of issue 3."""
    kind = ch.choice(PATTERNS)
    a, b = _prop(ch, robots, wts), _prop(ch, robots, wts)
    if kind == "visit":
        return G(F(a))
    if kind == "eventually":
        return F(a)
    if kind == "sequence":
        return F(And(a, F(b)))
    if kind == "avoid":
        return G(Not(a))
    if kind == "until":
        return U(Not(a), b)
    if kind == "response":
        return G(Implies(a, F(b)))
    return _meet(ch, robots, common)


def random_recurrence(ch: _Rng, robots, wts, common: list) -> Formula:
    """One conjunct with no automaton left (docs/optimality.md): ``G F``,
    ``F G``, ``G`` of state formulas, or a disjunction of recurrences."""
    a, b = _prop(ch, robots, wts), _prop(ch, robots, wts)
    kind = ch.integer(0, 5)
    if kind == 0:
        return G(F(a))
    if kind == 1:
        return F(G(Not(a)))
    if kind == 2:
        return G(Not(a))
    if kind == 3:
        return Or(G(F(a)), G(F(b)))
    if kind == 4:
        return G(F(And(a, Not(b))))
    return _meet(ch, robots, common)


def random_groups(ch: _Rng, robots, common: list) -> tuple[Group, ...]:
    """Groups that cover every robot and overlap in a chain (so connected)."""
    order = list(robots)
    for k in range(len(order) - 1, 0, -1):  # Fisher-Yates over the chooser
        j = ch.integer(0, k)
        order[k], order[j] = order[j], order[k]
    if len(order) == 1 or ch.chance(40):
        chunks = [order]
    else:
        chunks = [order[k:k + 2] for k in range(len(order) - 1)]
    out = []
    for members in chunks:
        meet = list(dict.fromkeys(ch.choice(common) for _ in range(ch.integer(1, 2))))
        out.append(Group(tuple(members), tuple(meet)))
    return tuple(out)


def _region_counts(ch: _Rng, n_robots: int, max_regions: int, max_product: int,
                   shared: bool) -> list[int]:
    cap = 2
    while (cap + 1) ** n_robots <= max_product and cap + 1 <= max_regions:
        cap += 1
    if shared:
        return [ch.integer(2, cap)] * n_robots
    return [ch.integer(2, cap) for _ in range(n_robots)]


def build_problem(ch: _Rng, min_robots: int = 1, max_robots: int = 4,
                  max_regions: int = 12, max_product: int = 2000,
                  groups: bool | None = None, floats: bool = True,
                  recurrence: bool = False) -> Problem:
    """A random problem from the choices ``ch`` makes (see the module doc);
    ``recurrence``: a task of :func:`random_recurrence` conjuncts only."""
    n_robots = ch.integer(min_robots, max_robots)
    robots = ROBOT_NAMES[:n_robots]
    shared = ch.chance(50)
    counts = _region_counts(ch, n_robots, max_regions, max_product, shared)
    ids = _region_ids(ch, max(counts))
    wts = {}
    if shared:
        base = random_wts(ch, ids[:counts[0]], ids[0], floats)
    for r, n in zip(robots, counts, strict=True):
        start = ch.choice(ids[:n])
        if shared:
            wts[r] = WTS(base.regions, start, base.moves, base.labels, base.layout)
        else:
            wts[r] = random_wts(ch, ids[:n], start, floats)
    common = ids[:min(counts)]
    pattern = random_recurrence if recurrence else random_pattern
    task = And(*(pattern(ch, robots, wts, common) for _ in range(ch.integer(1, 3))))
    with_groups = ch.chance(40) if groups is None else groups
    grs = random_groups(ch, robots, common) if with_groups else ()
    return Problem(robots, wts, task, grs, ch.choice(ALPHAS), name="random")


def random_problem(rng: random.Random, **options) -> Problem:
    """A random small problem; ``options`` as for :func:`build_problem`."""
    return build_problem(_Rng(rng), **options)


def tiny_problem(rng: random.Random, **options) -> Problem:
    """A random problem of at most 60 joint states (for brute-force searches)."""
    options = {"max_robots": 3, "max_regions": 6, "max_product": 60, **options}
    return build_problem(_Rng(rng), **options)


def problems(max_robots: int = 4, max_regions: int = 12, max_product: int = 2000,
             **options) -> st.SearchStrategy[Problem]:
    """Hypothesis strategy of random small problems (see the module doc)."""
    opts = {"max_robots": max_robots, "max_regions": max_regions,
            "max_product": max_product, **options}
    return st.composite(lambda draw: build_problem(_Draw(draw), **opts))()


def tiny_problems(**options) -> st.SearchStrategy[Problem]:
    """Hypothesis strategy of problems with at most 60 joint states."""
    options = {"max_robots": 3, "max_regions": 6, "max_product": 60, **options}
    return problems(**options)
