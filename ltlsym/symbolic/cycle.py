"""The exact cycle search of the symbolic engine (docs/optimality.md).

The same search as the explicit engine's (:mod:`ltlsym.explicit.search`), over
sets of states: the team's joint state ``x`` (current bits), the frozen joint
state ``w`` (frozen bits), the automaton state ``q0`` where the prefix joined
(frozen automaton bits), the phase bit (joined yet?), two transfer profiles
(the walk before and after the join), the objective's marks, and a bit
``moved`` (the cycle has at least one step). When a required mark exists and
``alpha > 0``, ``w`` ranges over the states of the rarest required mark and the
walk starts in phase 1 at ``w``; joining at ``x`` costs the prefix cost
``d(x, q0)`` (the prefix Dijkstra's layers). Otherwise the cycle is frozen
where the prefix joins, seeded at ``d(v, q0)``. Moves cost ``alpha * w`` and
stay inside the joint states of the fair cores; the first Dijkstra layer that
meets the target (phase 2, back at ``w``, marks and profiles accepting) holds
the optimum. The witness walks the layers back one concrete state at a time.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..objective import Objective
from ..transfer import Profiles
from .encoding import CUR, FRZ, MOVED, NXT, PHASE, TAGS, Encoding
from .lasso import (
    Search,
    dijkstra,
    prefix_by_cost,
    robots_pre,
    split_by_cost,
    walk_back,
)
from .profiles import ProfileCodes


@dataclass(frozen=True)
class Point:
    """One concrete state of the cycle search, as its bits' values."""

    values: tuple[tuple[str, bool], ...]

    def get(self, name: str) -> bool:
        return dict(self.values)[name]


class CycleSearch:
    """The cycle search over ``enc``'s extended variables (see the module doc)."""

    def __init__(self, enc: Encoding, trans, objective: Objective, prefix: Search,
                 fair, cores, alpha, limits):
        self.enc, self.trans, self.obj, self.alpha = enc, trans, objective, alpha
        self.prefix, self.limits = prefix, limits
        self.codes = (ProfileCodes(enc, Profiles(objective.nba)) if enc.profile_bits
                      else None)
        bdd = enc.bdd
        self.bdd = bdd
        robots = enc.robot_list()
        self.walk = bdd.exist(set(enc.q.copies[CUR]), cores)
        self.walk_nxt = enc.let(enc.rename(CUR, NXT, robots), self.walk)
        self.to_cur = enc.rename(NXT, CUR, robots)
        self.q_to_frz = enc.rename(CUR, FRZ, [enc.q])
        self.eq = enc.equal(CUR, FRZ, robots)
        self.marks = [enc.formula(t, CUR) for t in objective.marks]
        if self.codes is not None:
            self._accepting_mark(cores)
        self.entries = [(d, enc.let(self.q_to_frz, u & fair))
                        for d, u in prefix_by_cost(prefix)]
        self.entries = [(d, u) for d, u in self.entries if u != bdd.false]
        self.frozen = self._frozen_mark()
        self.closing = (bdd.var(PHASE) & bdd.var(MOVED) & self.eq
                        & self._accepting_marks())
        self._accept_memo: dict = {}
        self._tags: dict = {}
        self._below = None
        self.stats: dict = {"frozen": "entry" if self.frozen is None
                            else f"mark {self.frozen}"}

    # -- the state space ---------------------------------------------------------
    def _accepting_mark(self, cores) -> None:
        """One more required mark, set at the joint states of accepting core
        states (as in the explicit engine): the automaton's run on an accepted
        lasso enters accepting states infinitely often, inside a core, so every
        accepted cycle of the team visits such a joint state."""
        enc, bdd = self.enc, self.bdd
        accepting = enc.values(enc.q, sorted(enc.nba.accepting), CUR)
        self.marks.append(bdd.exist(set(enc.q.copies[CUR]), cores & accepting))
        bit = 1 << (len(self.marks) - 1)
        self.obj = dataclasses.replace(self.obj, acceptance=tuple(
            (need | bit, avoid) for need, avoid in self.obj.acceptance))

    def _frozen_mark(self) -> int | None:
        """The required mark with the fewest joint states in the cores, when
        ``alpha > 0`` and that is fewer than the entries."""
        if self.alpha == 0:
            return None
        nbits = len(self.enc.bits(CUR, self.enc.robot_list()))
        best = None
        req = self.obj.required
        for j, t in enumerate(self.marks):
            if req >> j & 1:
                n = self.bdd.count(t & self.walk, nvars=nbits)
                if best is None or n < best[0]:
                    best = (n, j)
        if best is None:
            return None
        entries = self.bdd.false
        for _, u in self.entries:
            entries |= u
        care = nbits + len(self.enc.q.copies[FRZ])
        if best[0] >= self.bdd.count(entries, nvars=care):
            return None
        return best[1]

    def _blank(self):
        """Identity profiles, no mark set, not moved."""
        bdd = self.bdd
        u = ~bdd.var(MOVED)
        if self.codes is not None:
            ident = self.codes.profiles.identity
            u &= self.codes.code(0, ident) & self.codes.code(1, ident)
        for m in self.enc.marks:
            u &= ~bdd.var(m)
        return u

    def seeds(self) -> list[tuple[float, object]]:
        bdd, blank = self.bdd, self._blank()
        if self.frozen is None:
            return [(d, u & self.walk & self.eq & bdd.var(PHASE) & blank)
                    for d, u in self.entries]
        w = self.marks[self.frozen] & self.walk
        return [(0, w & self.eq & ~bdd.var(PHASE) & blank)]

    def hits(self, frontier):
        """The states of ``frontier`` that close an accepted cycle: joined,
        moved, back at ``w``, marks accepted, and the profile of the cycle seen
        from the join accepting from ``q0``. The profile test runs on the few
        profile values present (explicitly, :func:`ltlsym.transfer.lasso_in`),
        not as one BDD over every profile."""
        cand = frontier & self.closing
        if cand == self.bdd.false or self.codes is None:
            return cand
        return cand & self._accepted_profiles(cand)

    def _accepted_profiles(self, cand):
        bdd, enc, codes = self.bdd, self.enc, self.codes
        names = list(enc.q.copies[FRZ]) + [b for ns in enc.profile_bits for b in ns]
        proj = bdd.exist(set(bdd.support(cand)) - set(names), cand)
        prof = codes.profiles
        out = bdd.false
        # listed first: building cubes may reorder the variables (autoref),
        # which a live pick_iter does not survive
        for a in list(bdd.pick_iter(proj, care_vars=set(names))):
            q0 = enc.decode(a, FRZ)[1]
            first, then = codes.value(0, a), codes.value(1, a)
            if prof.accepts(q0, prof.compose(then, first)):
                out |= bdd.cube({n: a[n] for n in names})
        return out

    def _accepting_marks(self):
        bdd = self.bdd
        out = bdd.false
        for need, avoid in self.obj.acceptance:
            term = bdd.true
            for j, m in enumerate(self.enc.marks):
                if need >> j & 1:
                    term &= bdd.var(m)
                if avoid >> j & 1:  # a mark needed and avoided: no term
                    term &= ~bdd.var(m)
            out |= term
        return out

    # -- moves ------------------------------------------------------------------
    def step(self, frontier, _cost) -> list[tuple[float, object]]:
        """Every move of the team out of ``frontier`` (cost ``alpha * w``), and
        in phase 1 the joins (cost ``d(x, q0)``)."""
        bdd = self.bdd
        out = self.moves(self.trans.move_robots(frontier), self.walk_nxt, self.to_cur)
        if self.frozen is not None:
            waiting = frontier & ~bdd.var(PHASE)
            if waiting != bdd.false:
                for d, u in self.entries:
                    j = waiting & u
                    if j != bdd.false:
                        out.append((d, bdd.exist({PHASE}, j) & bdd.var(PHASE)))
        return out

    def moves(self, classes, inside, rename) -> list[tuple[float, object]]:
        """The image classes ``[(cost, X)]`` of one team step (robots' bits
        in the copy that ``rename`` takes to the current one), kept
        ``inside``: profiles stepped, marks updated, ``moved`` set."""
        bdd = self.bdd
        out = []
        classes = [(c, x & inside) for c, x in classes]
        classes = [(c, x) for c, x in classes if x != bdd.false]
        for k in range(0, len(classes), 1 << len(TAGS)):
            chunk = classes[k:k + (1 << len(TAGS))]
            tagged = bdd.false
            for j, (_, x) in enumerate(chunk):
                tagged |= x & self._tag(j)
            tagged = self._step_profiles(tagged)
            tagged = self._update_marks(self.enc.let(rename, tagged))
            tagged = bdd.exist({MOVED}, tagged) & bdd.var(MOVED)
            for j, (c, _) in enumerate(chunk):
                x = bdd.exist(set(TAGS), tagged & self._tag(j))
                out.append((self.alpha * c, x))
        return out

    def _tag(self, j: int):
        """Tag value ``j`` (the bits are quantified again before any state is kept)."""
        u = self._tags.get(j)
        if u is None:
            u = self._tags[j] = self.bdd.cube(
                {b: bool(j >> k & 1) for k, b in enumerate(TAGS)})
        return u

    def _step_profiles(self, x):
        """The phase-1 part steps the first profile, the phase-2 part the second."""
        if self.codes is None:
            return x
        bdd = self.bdd
        joined = bdd.var(PHASE)
        out = bdd.false
        for k, part in ((1, x & joined), (0, x & ~joined)):
            if part != bdd.false:
                out |= self.codes.step(part, k)
        return out

    def _update_marks(self, x):
        """``m_j := m_j | t_j(x)`` in place."""
        bdd = self.bdd
        for m, t in zip(self.enc.marks, self.marks, strict=True):
            hit = x & t
            if hit != bdd.false:
                x = (x & ~t) | (bdd.exist({m}, hit) & bdd.var(m))
        return x

    # -- running ----------------------------------------------------------------
    def run(self) -> Search | None:
        search = dijkstra(self.bdd, self.seeds(), self.step, self.limits, self.hits,
                          dominated=self._dominated)
        self.stats["layers"] = len(search.layers)
        return search if search.hit is not None else None

    def _dominated(self, frontier):
        """``frontier`` and the same states with fewer marks set, for the marks
        that only help (in no term's ``avoid``): whatever closes from those
        closes from these, at no higher cost. One relational product over the
        mark copies: ``exists M'. frontier(M') & M <= M'``."""
        if self._below is None:
            self._below = self._fewer_marks()
        enc = self.enc
        copies = dict(zip(enc.marks, enc.mark_copies, strict=True))
        return self.trans.and_exists(enc.let(copies, frontier), self._below,
                                     set(enc.mark_copies))

    def _fewer_marks(self):
        """``M <= M'`` (``M'`` the mark copies) on the marks that only help,
        ``M = M'`` on the others."""
        bdd, avoid = self.bdd, 0
        for _, a in self.obj.acceptance:
            avoid |= a
        out = bdd.true
        for j, (m, c) in enumerate(zip(self.enc.marks, self.enc.mark_copies,
                                       strict=True)):
            op = "<=>" if avoid >> j & 1 else "->"
            out &= bdd.apply(op, bdd.var(m), bdd.var(c))
        return out

    # -- the witness ------------------------------------------------------------
    def care(self) -> list[str]:
        enc = self.enc
        robots = enc.robot_list()
        names = enc.bits(CUR, robots) + enc.bits(FRZ, robots) + list(enc.q.copies[FRZ])
        names += [PHASE, MOVED, *enc.marks]
        for ns in enc.profile_bits:
            names += ns
        return names

    def pick(self, u) -> Point:
        a = self.bdd.pick(u, care_vars=set(self.care()))
        return Point(tuple(sorted((k, bool(a.get(k, False))) for k in self.care())))

    def joint(self, p: Point, copy: int = CUR) -> tuple:
        return self.enc.decode(dict(p.values), copy)[0]

    def witness(self, search: Search):
        """``(prefix entry (joint, q0), cycle joint states)`` of the optimum."""
        bdd, hit = self.bdd, search.hit
        assert hit is not None, "a witness of a search that met no target"
        t = self.pick(self.hits(search.layers[hit].states))
        path = walk_back(bdd, search, hit, t, self.predecessors,
                         lambda p: not p.get(MOVED) and self._is_seed(p), self.limits)
        if self.frozen is None:
            xs = [self.joint(p) for p in path]
            start = path[0]
            return (xs[0], self.enc.decode(dict(start.values), FRZ)[1]), xs[:-1]
        split = next(k for k, p in enumerate(path) if p.get(PHASE))
        before = [self.joint(p) for p in path[:split]]
        after = [self.joint(p) for p in path[split:]]
        q0 = self.enc.decode(dict(path[split].values), FRZ)[1]
        return (after[0], q0), after[:-1] + before[:-1]

    def _is_seed(self, p: Point) -> bool:
        return p.get(PHASE) == (self.frozen is None)

    def predecessors(self, t: Point) -> list:
        """``[(cost, BDD, pick)]``: the states one move (or one join) before ``t``."""
        bdd, enc = self.bdd, self.enc
        values = dict(t.values)
        joint = self.joint(t)
        out = []
        if values[MOVED]:
            keep = {k: v for k, v in values.items() if k not in self._free_on_move(t)}
            base = bdd.cube(keep) & self._marks_before(t, joint) & self._profile_before(
                t, joint) & self.trans.steps_into(joint)
            robots_u, robots = robots_pre(enc, joint)
            for c, u in split_by_cost(bdd, base & robots_u, robots):
                out.append((self.alpha * c, u, self.pick))
        if self.frozen is not None and values[PHASE] and self._fresh_second(t):
            q0 = enc.decode(values, FRZ)[1]
            here = enc.state(joint, None, CUR) & enc.code(enc.q, q0, FRZ)
            for d, u in self.entries:
                if (u & here) != bdd.false:
                    keep = {k: v for k, v in values.items()
                            if k != PHASE and k not in enc.q.copies[FRZ]}
                    out.append((d, bdd.cube(keep) & ~bdd.var(PHASE), self.pick))
                    break
        return out

    def _free_on_move(self, t: Point) -> set[str]:
        """Bits a move may have changed: the robots' current bits, ``moved``,
        the marks and the profile that steps in ``t``'s phase."""
        enc = self.enc
        free = set(enc.bits(CUR, enc.robot_list())) | {MOVED, *enc.marks}
        if enc.profile_bits:
            free |= set(enc.profile_bits[1 if t.get(PHASE) else 0])
        return free

    def _marks_before(self, t: Point, joint):
        """Marks one move before ``t``: those ``x_t`` sets may have been clear."""
        bdd, enc = self.bdd, self.enc
        here = enc.state(joint, None, CUR)
        u = bdd.true
        for m, cond in zip(enc.marks, self.marks, strict=True):
            if not t.get(m):
                u &= ~bdd.var(m)
            elif (here & cond) == bdd.false:
                u &= bdd.var(m)
        return u

    def _profile_before(self, t: Point, joint):
        """The ids the stepped profile may have had one move before ``t``."""
        if self.codes is None:
            return self.bdd.true
        k = 1 if t.get(PHASE) else 0
        pid = self.codes.value(k, dict(t.values))
        out = self.bdd.false
        for p in self.codes.before(k, pid, joint):
            out |= self.codes.code(k, p)
        return out

    def _fresh_second(self, t: Point) -> bool:
        """Is ``t``'s second profile the identity (as right after a join)?"""
        return self.codes is None or (
            self.codes.value(1, dict(t.values)) == self.codes.profiles.identity)
