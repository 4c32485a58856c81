"""The symbolic engine: ``solve(problem, nba, *, alpha, limits) -> Outcome``.

Phases: encode the product ``wts_1 x ... x wts_N x nba`` in BDD variables; build
the partitioned relation; ``prefix`` Dijkstra from the initial states (this is
also forward reachability); Emerson–Lei ``fair_states`` inside the reachable
set (satisfiable iff an initial state is fair); the frozen-copy cycle search
for the exact optimum ``J = min_v d(v) + alpha * C(v)``; the witness lasso.
"""

from __future__ import annotations

import time

from ..limits import NO_LIMITS
from ..plan import Outcome, Plan
from .bdd import make_backend
from .encoding import CUR, Encoding
from .fixpoints import FixpointStats, fair_states, reachable
from .lasso import (
    Point,
    accepting_states,
    best_cycle,
    cycle_target,
    dijkstra,
    pick_point,
    point_bdd,
    walk_back,
)
from .relations import Transitions


def initial_states(enc: Encoding):
    """``{(s0, q') : q0 --L(s0)--> q'}`` (the initial label is read)."""
    problem, nba = enc.problem, enc.nba
    joint = problem.initial
    letter = problem.letter(joint, nba.aps)
    u = enc.bdd.false
    for q in sorted(nba.post_set(nba.initial, letter)):
        u |= enc.state(joint, q, CUR)
    return u


def solve(problem, nba, *, alpha, limits=NO_LIMITS, backend=None, reorder=False,
          **options) -> Outcome:
    """The optimal lasso of the product of ``problem``'s wTSs with ``nba``.

    Options: ``backend`` ("cudd" | "autoref"), ``reorder`` (dynamic reordering,
    off by default), ``cluster_nodes`` / ``cluster_classes`` (threshold
    clustering), ``nba_first`` (NBA bits on top of the order), ``split_seeds``,
    ``bounds``, ``accepting_first`` (cycle-search strategy); others are ignored.
    """
    if alpha < 0:
        raise ValueError(f"alpha must be >= 0, got {alpha!r}")
    clock = _Clock()
    be = make_backend(backend, reorder)
    bdd = be.bdd
    enc = Encoding.build(problem, nba, bdd, options.get("order"),
                         options.get("nba_first", True))
    trans = Transitions.build(enc, be.and_exists, **options)
    init = initial_states(enc)
    stats = {"bdd_relation_nodes": trans.nodes(), "clusters": len(trans.clusters)}
    clock.lap(stats, "encode")

    prefix = dijkstra(bdd, [(0, init)], lambda f, _c: trans.post_by_cost(f), limits)
    reach = prefix.visited
    nbits = enc.num_state_bits
    stats["reachable_states"] = count_states(bdd, reach, nbits)
    stats["prefix_layers"] = len(prefix.layers)
    clock.lap(stats, "prefix")

    fp = FixpointStats()
    accepting = accepting_states(enc)
    fair = fair_states(trans, accepting & reach, reach, limits, fp)
    stats["fair_states"] = count_states(bdd, fair, nbits)
    stats["fixpoint_iterations"] = fp.iterations + prefix.iterations
    clock.lap(stats, "fair")

    plan = None
    if (init & fair) != bdd.false:
        cycle, layers = best_cycle(
            enc, trans, prefix, fair, accepting, alpha, limits,
            split=options.get("split_seeds", True), bounds=options.get("bounds", True),
            accepting_first=options.get("accepting_first", "upper"))
        stats["cycle_layers"] = layers
        stats["fixpoint_iterations"] += layers
        clock.lap(stats, "cycle")
        if cycle is None:
            raise AssertionError("symbolic engine: a fair initial state but no cycle")
        plan = witness(enc, prefix, cycle, init, alpha, limits)
        clock.lap(stats, "witness")
    stats["images"] = trans.images
    stats.update(be.statistics())
    return Outcome(plan, stats)


def nonempty(problem, nba, *, limits=NO_LIMITS, backend=None, reorder=False,
             **options) -> tuple[bool, int | None]:
    """Has the product an accepting lasso? ``(answer, reachable states)``.

    Emptiness only (for the growth loop of :mod:`ltlsym.prune`): the encoding
    and relation of :func:`solve`, forward ``reachable`` states, Emerson–Lei
    ``fair_states`` inside them; no prefix costs, no cycle search.
    """
    be = make_backend(backend, reorder)
    enc = Encoding.build(problem, nba, be.bdd, options.get("order"),
                         options.get("nba_first", True))
    trans = Transitions.build(enc, be.and_exists, **options)
    init = initial_states(enc)
    reach = reachable(trans, init, limits)
    fair = fair_states(trans, accepting_states(enc) & reach, reach, limits)
    count = count_states(be.bdd, reach, enc.num_state_bits)
    return (init & fair) != be.bdd.false, count


def witness(enc: Encoding, prefix, cycle, init, alpha, limits) -> Plan:
    """One optimal lasso: walk the cycle back to its seed, then the prefix back
    to an initial state; project to joint states."""
    bdd = enc.bdd
    hit = cycle.layers[cycle.hit]
    t = pick_point(enc, hit.states & cycle_target(enc), extended=True)

    def is_seed(p: Point) -> bool:
        return not p.acc and (p.joint, p.q) == p.frozen

    loop = walk_back(enc, cycle, cycle.hit, t, alpha, is_seed, limits)
    v = Point(loop[0].joint, loop[0].q)
    v_bdd = point_bdd(enc, v)
    start = next(j for j, layer in enumerate(prefix.layers)
                 if (layer.states & v_bdd) != bdd.false)

    def is_initial(p: Point) -> bool:
        return (point_bdd(enc, p) & init) != bdd.false

    path = walk_back(enc, prefix, start, v, 1, is_initial, limits)
    problem = enc.problem
    prefix_joints = [p.joint for p in path]
    suffix_joints = [p.joint for p in loop]
    return Plan(problem.robots, tuple(prefix_joints[:-1]), tuple(suffix_joints[:-1]),
                _path_cost(problem, prefix_joints), _path_cost(problem, suffix_joints))


def count_states(bdd, u, nbits: int, max_nodes: int = 200_000) -> int:
    """Product states in ``u`` (a BDD over the current bits), exactly.

    ``bdd.count`` is a float in CUDD (``1.7e33`` for 16 robots); an exact
    count walks the DAG once with Python integers (BDDs above ``max_nodes``
    fall back to the float count).
    """
    if u == bdd.false:
        return 0
    if len(u) > max_nodes:
        return int(bdd.count(u, nvars=nbits))
    total = len(bdd.vars)
    return _count(bdd, u, 0, total, {}) >> (total - nbits)


def _count(bdd, f, level: int, total: int, memo: dict) -> int:
    """Assignments of the variables at levels ``level..total-1`` satisfying ``f``
    (no closure: a reference cycle holding BDD nodes would outlive the manager)."""
    if f == bdd.true:
        return 1 << (total - level)
    if f == bdd.false:
        return 0
    key = (f, level)
    out = memo.get(key)
    if out is None:
        lo, hi = (~f.low, ~f.high) if f.negated else (f.low, f.high)
        below = f.level + 1
        out = (_count(bdd, lo, below, total, memo)
               + _count(bdd, hi, below, total, memo)) << (f.level - level)
        memo[key] = out
    return out


def _path_cost(problem, joints) -> float:
    total = 0
    for a, b in zip(joints, joints[1:], strict=False):
        c = problem.joint_cost(a, b)
        if c is None:
            raise AssertionError(f"symbolic witness: {a} -> {b} is not a joint step")
        total += c
    return total


class _Clock:
    """Seconds per phase into ``stats["seconds_<phase>"]``."""

    def __init__(self):
        self.t = time.perf_counter()

    def lap(self, stats: dict, phase: str) -> None:
        now = time.perf_counter()
        stats[f"seconds_{phase}"] = now - self.t
        self.t = now
