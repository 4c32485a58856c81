"""The conjunctively partitioned transition relation of the product, with costs.

Each robot's moves are one BDD per cost class (moves of equal cost) over its
current and next bits; consecutive robots are clustered while the clustered
relation stays small (threshold clustering, as in NuSMV), a cluster's classes
being the sums of its members' classes. The NBA relation relates ``q``, the
next-state propositions and ``q'``. ``image`` and ``preimage`` are relational
products with early quantification on a schedule fixed at construction: one
``and_exists`` per cluster (and cost class), never a monolithic relation.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..limits import NO_LIMITS, Limits, Ticker
from ..model.collisions import SwapPair, swap_forbidden, swap_pairs, trade
from ..progress import Progress
from .bdd import AndExists, Node
from .encoding import CUR, NXT, Encoding

log = logging.getLogger(__name__)

DEFAULT_CLUSTER_NODES = 2500
DEFAULT_CLUSTER_CLASSES = 4


def cost_key(c: float) -> float:
    """Bucket key of a cost: equal sums of floats merge (``round(c, 9)``)."""
    return round(c, 9)


@dataclass
class Cluster:
    """Robots moved together: relation per cost class (the bits each image
    quantifies are scheduled by :meth:`Transitions._schedule`)."""

    robots: tuple[str, ...]
    classes: list[tuple[float, Node]]    # (cost, R(x, x'))
    union: Node                          # OR of the classes

    def nodes(self) -> int:
        return sum(len(r) for _, r in self.classes)


def robot_classes(enc: Encoding, robot: str, limits: Limits | None = None
                  ) -> dict[float, tuple[float, Node]]:
    """``{key: (cost, R)}``: robot ``robot``'s moves partitioned by cost."""
    wts = enc.problem.wts[robot]
    var = enc.robot_vars[robot]
    by_cost: dict[float, list] = {}
    tick = Ticker(limits, 64)
    for src in wts.regions:
        tick()
        targets: dict[float, list] = {}
        for dst, c in wts.post(src):
            targets.setdefault(cost_key(c), [c, []])[1].append(dst)
        for k, (c, dsts) in targets.items():
            nxt = enc.values(var, [wts.index[d] for d in dsts], NXT)
            part = enc.code(var, wts.index[src], CUR) & nxt
            entry = by_cost.setdefault(k, [c, enc.bdd.false])
            entry[1] |= part
    return {k: (c, r) for k, (c, r) in by_cost.items()}


def combine(a: dict, b: dict, bdd, limits: Limits | None = None) -> dict:
    """Classes of two independent relations moved together: costs add up
    (``len(a) * len(b)`` conjunctions, the limits checked as they go)."""
    out: dict[float, list] = {}
    tick = Ticker(limits, 64)
    for ca, ra in a.values():
        for cb, rb in b.values():
            tick()
            c = ca + cb
            entry = out.setdefault(cost_key(c), [c, bdd.false])
            entry[1] |= ra & rb
    return {k: (c, r) for k, (c, r) in out.items()}


def cluster_robots(enc: Encoding, max_nodes: int = DEFAULT_CLUSTER_NODES,
                   max_classes: int = DEFAULT_CLUSTER_CLASSES,
                   limits: Limits | None = None) -> list[Cluster]:
    """Threshold clustering of the robots' relations in variable order.

    Two robots are not merged when their classes would give more than
    ``max_classes`` sums in any case (``max(len(a), len(b))`` is a lower bound
    on the sums' number), so that robots with many distinct move costs never
    pay for a product of their classes that the threshold would refuse.
    """
    groups: list[tuple[list[str], dict]] = []
    progress = Progress(log, "relation build", len(enc.order), limits, unit="robots")
    for k, r in enumerate(enc.order):
        progress(k, f"robot {r}")
        cls = robot_classes(enc, r, limits)
        if groups:
            robots, prev = groups[-1]
            if max(len(prev), len(cls)) > max_classes:
                groups.append(([r], cls))
                continue
            merged = combine(prev, cls, enc.bdd, limits)
            size = sum(len(u) for _, u in merged.values())
            if size <= max_nodes and len(merged) <= max_classes:
                groups[-1] = (robots + [r], merged)
                continue
        groups.append(([r], cls))
    out = []
    for robots, cls in groups:
        classes = sorted(cls.values(), key=lambda cr: cr[0])
        union = enc.bdd.false
        for _, u in classes:
            union |= u
        out.append(Cluster(tuple(robots), classes, union))
    return out


def no_swap(enc: Encoding, i: str, j: str, exempt: frozenset) -> Node:
    """``!swap(x, x')``: robots ``i`` and ``j`` do not trade regions along an
    edge in one step, unless both regions are ``exempt``: the steps of both
    robots' moves that :func:`~ltlsym.model.collisions.trade` finds, as one
    BDD over their current and next bits, negated."""
    bdd = enc.bdd
    wi, wj = enc.problem.wts[i], enc.problem.wts[j]
    vi, vj = enc.robot_vars[i], enc.robot_vars[j]
    bad = bdd.false
    for q in wi.regions:
        if q not in wj.index:
            continue
        for p, _ in wi.post(q):
            if p not in wj.index or wj.cost(p, q) is None or \
                    not trade(q, p, p, q, swap_forbidden(exempt, q, p)):
                continue
            bad |= (enc.code(vi, wi.index[q], CUR) & enc.code(vi, wi.index[p], NXT)
                    & enc.code(vj, wj.index[p], CUR) & enc.code(vj, wj.index[q], NXT))
    return ~bad


def nba_relation(enc: Encoding):
    """``N(q, L(s'), q')``: NBA edges, propositions read on the next state."""
    bdd = enc.bdd
    rel = bdd.false
    for e in enc.nba.edges:
        guard = enc.formula(e.guard.formula, NXT)
        rel |= enc.code(enc.q, e.src, CUR) & guard & enc.code(enc.q, e.dst, NXT)
    return rel


def in_order(enc: Encoding, swaps: Sequence[SwapPair]) -> list[SwapPair]:
    """``swaps`` by the robots' places in ``enc``'s order (each pair's first
    robot the earlier one, pairs by their later robot, then their earlier),
    not by the order of the rules: the images conjoin a cluster's swap
    conjuncts in this order, so that rules and the robots in them, listed in
    any order, cost the same."""
    rank = {r: k for k, r in enumerate(enc.order)}
    out = [(i, j, ex) if rank[i] <= rank[j] else (j, i, ex) for i, j, ex in swaps]
    return sorted(out, key=lambda p: (rank[p[1]], rank[p[0]],
                                      sorted(map(repr, p[2]))))


@dataclass
class Transitions:
    """The product's partitioned relation and its image operators; states
    outside ``keep`` (the invariant, over the current bits) are not part of
    the product."""

    enc: Encoding
    clusters: list[Cluster]
    nba_rel: Node
    and_exists: AndExists
    keep: Node = None
    pairs: list = field(default_factory=list)  # (i, j, !swap_ij) per swap rule pair
    images: int = 0
    limits: Limits = field(default_factory=lambda: NO_LIMITS)
    _to_cur: dict = field(default_factory=dict)
    _to_nxt: dict = field(default_factory=dict)
    _robots_to_nxt: dict = field(default_factory=dict)
    _q_cur: frozenset = frozenset()
    _q_nxt: frozenset = frozenset()
    _plans: dict = field(default_factory=dict)

    @classmethod
    def build(cls, enc: Encoding, and_exists, keep=None,
              cluster_nodes: int = DEFAULT_CLUSTER_NODES,
              cluster_classes: int = DEFAULT_CLUSTER_CLASSES,
              limits: Limits | None = None,
              swaps: Sequence[SwapPair] | None = None) -> Transitions:
        """The relation of ``enc``'s product, its steps kept to those no pair
        of ``swaps`` (default: those of the problem's collision rules) trades
        in; ``limits`` are checked while it is built and in every image after."""
        limits = NO_LIMITS if limits is None else limits
        clusters = cluster_robots(enc, cluster_nodes, cluster_classes, limits)
        keep = enc.bdd.true if keep is None else keep
        pairs = []
        for i, j, ex in in_order(enc, swap_pairs(enc.problem) if swaps is None
                                 else swaps):
            limits.check()
            pairs.append((i, j, no_swap(enc, i, j, ex)))
        limits.check()
        t = cls(enc, clusters, nba_relation(enc), and_exists, keep, pairs,
                limits=limits)
        t._to_cur = enc.rename(NXT, CUR)
        t._to_nxt = enc.rename(CUR, NXT)
        t._robots_to_nxt = enc.rename(CUR, NXT, enc.robot_list())
        t._q_cur = frozenset(enc.q.copies[CUR])
        t._q_nxt = frozenset(enc.q.copies[NXT])
        return t

    def nodes(self) -> int:
        return (sum(c.nodes() for c in self.clusters) + len(self.nba_rel)
                + sum(len(u) for _, _, u in self.pairs))

    def post(self, s):
        """``post(S)``: successors of ``S`` (every cost)."""
        self.images += 1
        x = s
        for c, (now, after) in zip(self.clusters, self._schedule(self.clusters, CUR),
                                   strict=True):
            x = self._pairs(self.and_exists(x, c.union, now), after)
        x = self.and_exists(x, self.nba_rel, self._q_cur)
        return self.enc.let(self._to_cur, x) & self.keep

    def pre(self, s):
        """``pre(S)``: predecessors of ``S`` (every cost)."""
        self.images += 1
        x = self.enc.let(self._to_nxt, s)
        x = self.and_exists(x, self.nba_rel, self._q_nxt)
        back = list(reversed(self.clusters))
        for c, (now, after) in zip(back, self._schedule(back, NXT), strict=True):
            x = self._pairs(self.and_exists(x, c.union, now), after)
        return x & self.keep

    def post_by_cost(self, s, scale=1) -> list[tuple[float, Node]]:
        """Successors of ``S`` split by step cost: ``[(scale * cost, S_c)]``.

        Robots move cluster by cluster (micro-steps); partial results are keyed
        by the cost accumulated so far, so only distinct sums are kept.
        """
        false = self.enc.bdd.false
        out = []
        for tot, x in self._move_robots(s, self.clusters, CUR):
            x = self.and_exists(x, self.nba_rel, self._q_cur)
            if x != false:
                x = self.enc.let(self._to_cur, x) & self.keep
                if x != false:
                    out.append((scale * tot, x))
        return out

    def pre_by_cost(self, s, scale=1) -> list[tuple[float, Node]]:
        """Predecessors of ``S`` split by step cost: ``[(scale * cost, S_c)]``."""
        x = self.enc.let(self._to_nxt, s)
        x = self.and_exists(x, self.nba_rel, self._q_nxt)
        if x == self.enc.bdd.false:
            return []
        out = []
        for tot, y in self._move_robots(x, list(reversed(self.clusters)), NXT):
            y &= self.keep
            if y != self.enc.bdd.false:
                out.append((scale * tot, y))
        return out

    def move_robots(self, s) -> list[tuple[float, Node]]:
        """The robots' joint step from ``s`` (current robot bits) into the next
        robot bits, split by cost: ``[(cost, S')]`` (the automaton untouched)."""
        return self._move_robots(s, self.clusters, CUR)

    def move_robots_back(self, s) -> list[tuple[float, Node]]:
        """The robots' joint steps into ``s`` (current robot bits), split by
        cost: ``[(cost, S)]``, ``S`` the predecessors' current robot bits (the
        automaton untouched)."""
        x = self.enc.let(self._robots_to_nxt, s)
        return self._move_robots(x, list(reversed(self.clusters)), NXT)

    def _move_robots(self, s, clusters, copy: int) -> list[tuple[float, Node]]:
        """Conjoin each cluster's classes in turn, quantifying the bits of
        ``copy`` that no pending swap conjunct needs; partial results are
        keyed by the cost accumulated so far."""
        false = self.enc.bdd.false
        parts: dict[float, list] = {0.0: [0, s]}
        plan = self._schedule(clusters, copy)
        tick = Ticker(self.limits, 16)
        for c, (now, after) in zip(clusters, plan, strict=True):
            new: dict[float, list] = {}
            for acc, x in parts.values():
                self.images += 1
                for w, r in c.classes:
                    tick()
                    y = self._pairs(self.and_exists(x, r, now), after)
                    if y == false:
                        continue
                    tot = acc + w
                    entry = new.setdefault(cost_key(tot), [tot, false])
                    entry[1] = entry[1] | y
            parts = new
        return [(tot, x) for tot, x in parts.values()]

    def steps_into(self, joint):
        """The states (current bits) whose step into ``joint`` no swap rule
        forbids (every state without swap rules), for witnesses walked back
        one concrete state at a time."""
        enc = self.enc
        u = enc.bdd.true
        at = enc.state(joint, None, NXT)
        for _, _, ok in self.pairs:
            u &= enc.bdd.exist(set(enc.bits(NXT)), ok & at)
        return u

    def steps_from(self, joint):
        """The states (current bits) that a step out of ``joint`` no swap rule
        forbids can reach."""
        enc = self.enc
        u = enc.bdd.true
        at = enc.state(joint, None, CUR)
        for _, _, ok in self.pairs:
            u &= enc.bdd.exist(set(enc.bits(CUR)), ok & at)
        return enc.let(self._to_cur, u) if self.pairs else u

    def _pairs(self, x, after):
        """Conjoin the swap conjuncts due after a cluster, each with the bits
        it is the last to need quantified."""
        for u, ready in after:
            if x == self.enc.bdd.false:
                break
            x = self.and_exists(x, u, ready)
        return x

    def _schedule(self, clusters: list[Cluster], copy: int) -> list[tuple]:
        """Per cluster in ``clusters``' order: the bits of ``copy`` (of its
        robots) quantified with its relation, and ``[(!swap_ij, bits)]`` to
        conjoin after it (a pair once both robots have moved), each with the
        bits no later conjunct needs. Without swap rules: each cluster's
        bits, nothing after."""
        key = (tuple(id(c) for c in clusters), copy)
        plan = self._plans.get(key)
        if plan is not None:
            return plan
        enc = self.enc
        pos = {r: k for k, c in enumerate(clusters) for r in c.robots}
        pending = {r: 0 for r in pos}
        due: dict[int, list] = {}
        for i, j, u in self.pairs:
            pending[i] += 1
            pending[j] += 1
            due.setdefault(max(pos[i], pos[j]), []).append((i, j, u))

        def bits(robots) -> frozenset[str]:
            return frozenset(b for r in robots for b in enc.robot_vars[r].copies[copy])

        plan = []
        for k, c in enumerate(clusters):
            now = bits(r for r in c.robots if not pending[r])
            after = []
            for i, j, u in due.get(k, []):
                pending[i] -= 1
                pending[j] -= 1
                after.append((u, bits(r for r in (i, j) if not pending[r])))
            plan.append((now, after))
        self._plans[key] = plan
        return plan
