"""The symbolic engine: ``solve(problem, objective, *, alpha, limits) -> Outcome``.

Phases: encode the team, the objective's automaton and the cycle search's
variables in BDDs; build the partitioned relation (joint states violating the
invariant are not part of the product); ``prefix`` Dijkstra from the initial
states (this is also forward reachability); Emerson–Lei ``fair_states`` for the
objective's acceptance inside the reachable set (satisfiable iff an initial
state is fair); the exact cycle search of :mod:`ltlsym.symbolic.cycle`; the
witness lasso, made canonical.
"""

from __future__ import annotations

import functools
import logging
import time

from ..engines import check_alpha
from ..limits import NO_LIMITS, memory_room, out_of_memory
from ..ltl.syntax import And
from ..model.collisions import constraints
from ..model.costs import slack
from ..objective import Objective, as_objective
from ..plan import Outcome, canonical_plan
from .bdd import make_backend
from .cycle import CycleSearch
from .encoding import CUR, Encoding, mark_robots
from .fixpoints import FixpointStats, fair_states, reachable
from .halves import MeetSearch
from .lasso import dijkstra, walk_back
from .relations import DEFAULT_CLUSTER_CLASSES, DEFAULT_CLUSTER_NODES, Transitions

log = logging.getLogger(__name__)

NAME = "symbolic"
COST_BOUND = True
"""``solve`` takes ``cost_bound`` (:mod:`ltlsym.engines`)."""
COST_LAYERS = True
"""The searches walk one layer per distinct cost: real-valued costs go through
:class:`ltlsym.quantize.CostGrid` (:mod:`ltlsym.engines`)."""
OPTIONS = {"backend": None, "reorder": False, "robot_order": None,
           "cluster_nodes": DEFAULT_CLUSTER_NODES,
           "cluster_classes": DEFAULT_CLUSTER_CLASSES, "split": True}
"""``backend`` ("cudd" | "autoref", default the best available), ``reorder``
(dynamic reordering, off by default), ``robot_order`` (the robots' BDD order,
default :func:`~ltlsym.symbolic.encoding.robot_order`), ``cluster_nodes`` /
``cluster_classes`` (threshold clustering of the robots' relations),
``split`` (the cycle search split at its frozen state where that applies,
:mod:`ltlsym.symbolic.halves`; off: the one-way search, for comparison)."""


def initial_states(enc: Encoding, keep):
    """``{(s0, q') : q0 --L(s0)--> q'}`` (the initial label is read), inside
    ``keep``."""
    problem, nba = enc.problem, enc.nba
    joint = problem.initial
    letter = problem.letter(joint, nba.aps)
    u = enc.bdd.false
    for q in sorted(nba.post_set(nba.initial, letter)):
        u |= enc.state(joint, q, CUR)
    return u & keep


class _Model:
    """The encoding, relation and initial states shared by solve and nonempty."""

    def __init__(self, problem, objective: Objective, options: dict, limits):
        objective = as_objective(objective)
        opts = {**OPTIONS, **options}
        log.info("encode: start, %d robots, %d automaton states",
                 len(problem.robots), objective.nba.num_states)
        self.be = make_backend(opts["backend"], opts["reorder"], memory_room(limits))
        self.universal = objective.universal
        owners = [mark_robots(t, problem) for t in objective.marks]
        if not self.universal:  # the accepting mark of the cycle search
            owners.append(frozenset(problem.robots))
        self.enc = Encoding.build(problem, objective.nba, self.be.bdd,
                                  opts["robot_order"], not self.universal, owners)
        rules = constraints(problem)
        keep = self.enc.formula(And(objective.invariant, rules.invariant), CUR)
        if limits is not None:
            limits.check()
        log.info("relation build: start, %d robots", len(problem.robots))
        self.trans = Transitions.build(self.enc, self.be.and_exists, keep,
                                       opts["cluster_nodes"], opts["cluster_classes"],
                                       limits, rules.swaps)
        log.info("relation build: %d clusters, %d nodes", len(self.trans.clusters),
                 self.trans.nodes())
        self.init = initial_states(self.enc, keep)
        self.objective = objective
        self.split = bool(opts["split"])

    def terms(self):
        """The acceptance condition as ``(allowed states, Büchi sets)`` terms."""
        enc, bdd, obj = self.enc, self.be.bdd, self.objective
        marks = [enc.formula(t, CUR) for t in obj.marks]
        accepting = enc.values(enc.q, sorted(enc.nba.accepting), CUR)
        out = []
        for need, avoid in obj.acceptance:
            within = bdd.true
            for j, m in enumerate(marks):
                if avoid >> j & 1:
                    within &= ~m
            buchi = [m for j, m in enumerate(marks) if need >> j & 1]
            if not self.universal:
                buchi.append(accepting)
            out.append((within, buchi or [bdd.true]))
        return out


def _bdd_memory(fn):
    """CUDD past its ``max_memory`` returns NULL nodes, which dd reports as a
    ``ValueError``: that is the memory limit, reported as such."""

    @functools.wraps(fn)
    def run(problem, objective, *, limits=NO_LIMITS, **kwargs):
        try:
            return fn(problem, objective, limits=limits, **kwargs)
        except ValueError as e:
            if "NULL" not in str(e):
                raise
            raise out_of_memory(limits) from None

    return run


@_bdd_memory
def solve(problem, objective: Objective, *, alpha, limits=NO_LIMITS,
          cost_bound: float | None = None, **options) -> Outcome:
    """The minimal-cost plan of ``problem``'s wTSs (as given) for ``objective``
    (or an automaton for the whole of ``phi``). ``options``: :data:`OPTIONS`;
    an unknown one is refused. ``cost_bound``: the split cycle search leaves
    out plans dearer than it (``stats["cycle_bounded"]``), and
    ``stats["beyond_bound"]`` says when the plan returned (or none) may
    therefore not be the optimum, which is then above the bound."""
    alpha = check_alpha(alpha)
    _check(options)
    clock = _Clock()
    m = _Model(problem, objective, options, limits)
    objective = m.objective
    bdd, enc, trans = m.be.bdd, m.enc, m.trans
    stats = {"bdd_relation_nodes": trans.nodes(), "clusters": len(trans.clusters)}
    clock.lap(stats, "encode")

    log.info("prefix search: start")
    prefix = dijkstra(bdd, [(0, m.init)], lambda f, _c: trans.post_by_cost(f), limits)
    reach = prefix.visited
    nbits = enc.num_state_bits
    stats["reachable_states"] = count_states(bdd, reach, nbits)
    stats["prefix_layers"] = len(prefix.layers)
    clock.lap(stats, "prefix")

    fp = FixpointStats()
    log.info("fair states: start")
    if cost_bound is not None and _bound_replaces_fair(m, objective, alpha):
        # the cycle search tests the marks itself and the bound prunes the
        # split search's layers; fair states would only prune too
        fair = cores = reach
    else:
        fair, cores = fair_states(trans, m.terms(), reach, limits, fp)
        stats["fair_states"] = count_states(bdd, fair, nbits)
    stats["fixpoint_iterations"] = fp.iterations + prefix.iterations
    clock.lap(stats, "fair")

    plan = None
    if (m.init & fair) != bdd.false:
        log.info("cycle search: start")
        found = cheapest_cycle(m, prefix, fair, cores, alpha, limits, stats, clock,
                               cost_bound)
        if found is not None:
            (v, q0), cycle = found
            path = prefix_path(enc, trans, prefix, v, q0, m.init, limits)
            plan = canonical_plan(problem, path[:-1], cycle)
            clock.lap(stats, "witness")
        if cost_bound is not None and stats.get("cycle_bounded"):
            stats["beyond_bound"] = plan is None or \
                plan.cost(alpha) > cost_bound + slack(cost_bound)
    stats["images"] = trans.images
    stats.update(m.be.statistics())
    return Outcome(plan, stats)


@_bdd_memory
def nonempty(problem, objective: Objective, *, limits=NO_LIMITS,
             **options) -> tuple[bool, int | None]:
    """Has ``problem`` a plan for ``objective``? ``(answer, reachable states)``.

    Emptiness only (for the growth loop of :mod:`ltlsym.prune`): the encoding
    and relation of :func:`solve`, forward ``reachable`` states, Emerson–Lei
    ``fair_states`` inside them; no prefix costs, no cycle search.
    """
    _check(options)
    m = _Model(problem, objective, options, limits)
    log.info("reachability: start")
    reach = reachable(m.trans, m.init, limits)
    log.info("fair states: start")
    fair, _ = fair_states(m.trans, m.terms(), reach, limits)
    count = count_states(m.be.bdd, reach, m.enc.num_state_bits)
    return (m.init & fair) != m.be.bdd.false, count


def _bound_replaces_fair(m: _Model, objective: Objective, alpha) -> bool:
    """No automaton, no mark to avoid, and a required mark to split the cycle
    search at (``alpha > 0``): the bound will prune the halves."""
    return (m.universal and m.split and alpha > 0 and objective.required != 0
            and not any(avoid for _, avoid in objective.acceptance))


def cheapest_cycle(m: _Model, prefix, fair, cores, alpha, limits, stats: dict,
                   clock: _Clock, cost_bound: float | None = None):
    """The entry ``(joint, q0)`` and the cycle of the optimum: the search split
    at its frozen state where that applies (:mod:`ltlsym.symbolic.halves`, within
    ``cost_bound``), else the one-way search (:mod:`ltlsym.symbolic.cycle`);
    ``None`` when a bound is given and neither finds a plan."""
    cycle = CycleSearch(m.enc, m.trans, m.objective, prefix, fair, cores, alpha, limits)
    if cycle.codes is not None:
        stats["cycle_profiles"] = len(cycle.codes.profiles.table)
    if m.split and MeetSearch.applies(cycle):
        split = MeetSearch(cycle, cost_bound)
        log.info("cycle search: split at the frozen state")
        met = split.run()
        witness = None if met is None else (lambda: split.witness(met))
    else:
        log.info("cycle search: one way")
        search = cycle.run()
        witness = None if search is None else (lambda: cycle.witness(search))
    stats.update({f"cycle_{k}": v for k, v in cycle.stats.items()})
    clock.lap(stats, "cycle")
    if witness is None and cost_bound is not None:
        return None
    if witness is None:
        raise AssertionError("symbolic engine: a fair initial state but no cycle")
    return witness()


def _check(options: dict) -> None:
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"unknown option {unknown[0]!r} for engine 'symbolic' "
                         f"(valid options: {', '.join(sorted(OPTIONS))})")


def prefix_path(enc: Encoding, trans, prefix, joint, q0, init, limits) -> list:
    """The joint states of a cheapest path from an initial state to ``(joint,
    q0)`` through the prefix layers (``joint`` last)."""
    bdd = enc.bdd
    care = set(enc.bits(CUR))
    point = enc.state(joint, q0, CUR)
    index = next(j for j, layer in enumerate(prefix.layers)
                 if (layer.states & point) != bdd.false)

    def pick(u):
        return enc.state(*enc.decode(bdd.pick(u, care_vars=care), CUR), CUR)

    def predecessors(u):
        return [(c, s, pick) for c, s in trans.pre_by_cost(u)]

    path = walk_back(bdd, prefix, index, point, predecessors,
                     lambda u: (u & init) != bdd.false, limits)
    return [enc.decode(bdd.pick(u, care_vars=care), CUR)[0] for u in path]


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


class _Clock:
    """Seconds per phase into ``stats["seconds_<phase>"]``."""

    def __init__(self):
        self.t = time.perf_counter()

    def lap(self, stats: dict, phase: str) -> None:
        now = time.perf_counter()
        stats[f"seconds_{phase}"] = now - self.t
        log.info("%s: done in %.3f s", phase, now - self.t)
        self.t = now
