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

from dataclasses import dataclass, field

from .encoding import CUR, NXT, Encoding

DEFAULT_CLUSTER_NODES = 2500
DEFAULT_CLUSTER_CLASSES = 4


def cost_key(c: float) -> float:
    """Bucket key of a cost: equal sums of floats merge (``round(c, 9)``)."""
    return round(c, 9)


@dataclass
class Cluster:
    """Robots moved together: relation per cost class, the bits it quantifies."""

    robots: tuple[str, ...]
    classes: list[tuple[float, object]]          # (cost, R(x, x'))
    union: object                                # OR of the classes
    qcur: frozenset[str]                         # current bits of these robots
    qnxt: frozenset[str]                         # next bits of these robots

    def nodes(self) -> int:
        return sum(len(r) for _, r in self.classes)


def robot_classes(enc: Encoding, robot: str) -> dict[float, tuple[float, object]]:
    """``{key: (cost, R)}``: robot ``robot``'s moves partitioned by cost."""
    wts = enc.problem.wts[robot]
    var = enc.robot_vars[robot]
    by_cost: dict[float, list] = {}
    for src in wts.regions:
        targets: dict[float, list] = {}
        for dst, c in wts.post(src):
            targets.setdefault(cost_key(c), [c, []])[1].append(dst)
        for k, (c, dsts) in targets.items():
            nxt = enc.values(var, [wts.index[d] for d in dsts], NXT)
            part = enc.code(var, wts.index[src], CUR) & nxt
            entry = by_cost.setdefault(k, [c, enc.bdd.false])
            entry[1] |= part
    return {k: (c, r) for k, (c, r) in by_cost.items()}


def combine(a: dict, b: dict, bdd) -> dict:
    """Classes of two independent relations moved together: costs add up."""
    out: dict[float, list] = {}
    for ca, ra in a.values():
        for cb, rb in b.values():
            c = ca + cb
            entry = out.setdefault(cost_key(c), [c, bdd.false])
            entry[1] |= ra & rb
    return {k: (c, r) for k, (c, r) in out.items()}


def cluster_robots(enc: Encoding, max_nodes: int = DEFAULT_CLUSTER_NODES,
                   max_classes: int = DEFAULT_CLUSTER_CLASSES) -> list[Cluster]:
    """Threshold clustering of the robots' relations in variable order."""
    groups: list[tuple[list[str], dict]] = []
    for r in enc.order:
        cls = robot_classes(enc, r)
        if groups:
            robots, prev = groups[-1]
            merged = combine(prev, cls, enc.bdd)
            size = sum(len(u) for _, u in merged.values())
            if size <= max_nodes and len(merged) <= max_classes:
                groups[-1] = (robots + [r], merged)
                continue
        groups.append(([r], cls))
    out = []
    for robots, cls in groups:
        vars_ = [enc.robot_vars[r] for r in robots]
        classes = sorted(cls.values(), key=lambda cr: cr[0])
        union = enc.bdd.false
        for _, u in classes:
            union |= u
        out.append(Cluster(tuple(robots), classes, union,
                           frozenset(enc.bits(CUR, vars_)),
                           frozenset(enc.bits(NXT, vars_))))
    return out


def nba_relation(enc: Encoding):
    """``N(q, L(s'), q')``: NBA edges, propositions read on the next state."""
    bdd = enc.bdd
    rel = bdd.false
    for e in enc.nba.edges:
        guard = enc.formula(e.guard.formula, NXT)
        rel |= enc.code(enc.q, e.src, CUR) & guard & enc.code(enc.q, e.dst, NXT)
    return rel


@dataclass
class Transitions:
    """The product's partitioned relation and its image operators; states
    outside ``keep`` (the invariant, over the current bits) are not part of
    the product."""

    enc: Encoding
    clusters: list[Cluster]
    nba_rel: object
    and_exists: object
    keep: object = None
    images: int = 0
    _to_cur: dict = field(default_factory=dict)
    _to_nxt: dict = field(default_factory=dict)
    _q_cur: frozenset = frozenset()
    _q_nxt: frozenset = frozenset()

    @classmethod
    def build(cls, enc: Encoding, and_exists, keep=None,
              cluster_nodes: int = DEFAULT_CLUSTER_NODES,
              cluster_classes: int = DEFAULT_CLUSTER_CLASSES) -> Transitions:
        clusters = cluster_robots(enc, cluster_nodes, cluster_classes)
        keep = enc.bdd.true if keep is None else keep
        t = cls(enc, clusters, nba_relation(enc), and_exists, keep)
        t._to_cur = enc.rename(NXT, CUR)
        t._to_nxt = enc.rename(CUR, NXT)
        t._q_cur = frozenset(enc.q.copies[CUR])
        t._q_nxt = frozenset(enc.q.copies[NXT])
        return t

    def nodes(self) -> int:
        return sum(c.nodes() for c in self.clusters) + len(self.nba_rel)

    def post(self, s):
        """``post(S)``: successors of ``S`` (every cost)."""
        self.images += 1
        x = s
        for c in self.clusters:
            x = self.and_exists(x, c.union, c.qcur)
        x = self.and_exists(x, self.nba_rel, self._q_cur)
        return self.enc.let(self._to_cur, x) & self.keep

    def pre(self, s):
        """``pre(S)``: predecessors of ``S`` (every cost)."""
        self.images += 1
        x = self.enc.let(self._to_nxt, s)
        x = self.and_exists(x, self.nba_rel, self._q_nxt)
        for c in reversed(self.clusters):
            x = self.and_exists(x, c.union, c.qnxt)
        return x & self.keep

    def post_by_cost(self, s, scale=1) -> list[tuple[float, object]]:
        """Successors of ``S`` split by step cost: ``[(scale * cost, S_c)]``.

        Robots move cluster by cluster (micro-steps); partial results are keyed
        by the cost accumulated so far, so only distinct sums are kept.
        """
        false = self.enc.bdd.false
        out = []
        for tot, x in self._move_robots(s, self.clusters, "qcur"):
            x = self.and_exists(x, self.nba_rel, self._q_cur)
            if x != false:
                x = self.enc.let(self._to_cur, x) & self.keep
                if x != false:
                    out.append((scale * tot, x))
        return out

    def pre_by_cost(self, s, scale=1) -> list[tuple[float, object]]:
        """Predecessors of ``S`` split by step cost: ``[(scale * cost, S_c)]``."""
        x = self.enc.let(self._to_nxt, s)
        x = self.and_exists(x, self.nba_rel, self._q_nxt)
        if x == self.enc.bdd.false:
            return []
        out = []
        for tot, y in self._move_robots(x, list(reversed(self.clusters)), "qnxt"):
            y &= self.keep
            if y != self.enc.bdd.false:
                out.append((scale * tot, y))
        return out

    def move_robots(self, s) -> list[tuple[float, object]]:
        """The robots' joint step from ``s`` (current robot bits) into the next
        robot bits, split by cost: ``[(cost, S')]`` (the automaton untouched)."""
        return self._move_robots(s, self.clusters, "qcur")

    def move_robots_back(self, s) -> list[tuple[float, object]]:
        """The robots' joint steps into ``s`` (current robot bits), split by
        cost: ``[(cost, S)]``, ``S`` the predecessors' current robot bits (the
        automaton untouched)."""
        robots = self.enc.robot_list()
        x = self.enc.let(self.enc.rename(CUR, NXT, robots), s)
        return self._move_robots(x, list(reversed(self.clusters)), "qnxt")

    def _move_robots(self, s, clusters, quantify: str) -> list[tuple[float, object]]:
        """Conjoin each cluster's classes in turn, quantifying its ``quantify``
        bits; partial results are keyed by the cost accumulated so far."""
        false = self.enc.bdd.false
        parts: dict[float, list] = {0.0: [0, s]}
        for c in clusters:
            qvars = getattr(c, quantify)
            new: dict[float, list] = {}
            for acc, x in parts.values():
                self.images += 1
                for w, r in c.classes:
                    y = self.and_exists(x, r, qvars)
                    if y == false:
                        continue
                    tot = acc + w
                    entry = new.setdefault(cost_key(tot), [tot, false])
                    entry[1] = entry[1] | y
            parts = new
        return [(tot, x) for tot, x in parts.values()]
