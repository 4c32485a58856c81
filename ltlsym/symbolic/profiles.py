"""Transfer profiles (:mod:`ltlsym.transfer`) numbered by BDD bits.

A cycle search meets few distinct profiles (they are functions of the walk's
word), while a profile as bits (two per pair of automaton states) makes BDDs
and relations exponential in the automaton's size. So profiles stay explicit,
interned by :class:`~ltlsym.transfer.Profiles`, and a state set carries each
profile's *id* in ``ID_BITS`` bits. Reading the next joint state's letter
splits a set by the ids it holds and by the letter classes of the next state
(joint states whose letters move the automaton alike), and gives each part the
stepped id.
"""

from __future__ import annotations

from typing import Any

from ..errors import ResourceLimit
from ..transfer import Profiles
from .encoding import ID_BITS, NXT, Encoding


class ProfileCodes:
    """Profile ids in ``enc``'s profile bits, and the symbolic step."""

    def __init__(self, enc: Encoding, profiles: Profiles):
        self.enc, self.profiles = enc, profiles
        self.names = enc.profile_bits
        self._codes: dict = {}
        self._by_target: dict[int, list] = {}
        self.letters = self._letter_classes()

    def code(self, k: int, pid: int):
        """Profile ``k`` (0: before the join, 1: after) has id ``pid``."""
        u = self._codes.get((k, pid))
        if u is None:
            if pid >= 1 << ID_BITS:
                raise ResourceLimit(f"resource limit reached: more than "
                                    f"{1 << ID_BITS} transfer profiles of the "
                                    "automaton")
            u = self._codes[k, pid] = self.enc.bdd.cube(
                {b: bool(pid >> j & 1) for j, b in enumerate(self.names[k])})
        return u

    def value(self, k: int, values: dict) -> int:
        """Profile ``k``'s id in an assignment."""
        return sum(1 << j for j, b in enumerate(self.names[k]) if values.get(b))

    def ids(self, u, k: int) -> list[int]:
        """The ids of profile ``k`` present in ``u``."""
        bdd = self.enc.bdd
        names = set(self.names[k])
        proj = bdd.exist(set(bdd.support(u)) - names, u)
        return [self.value(k, a) for a in bdd.pick_iter(proj, care_vars=names)]

    def _letter_classes(self) -> list[tuple[int, Any]]:
        """``[(letter id, joint states)]`` over the next robot bits: the joint
        states split by the automaton edges their letter enables, those with
        the same successors per state merged."""
        enc = self.enc
        bdd, nba = enc.bdd, enc.nba
        parts: dict[frozenset, Any] = {frozenset(): bdd.true}
        for k, e in enumerate(nba.edges):
            guard = enc.formula(e.guard.formula, NXT)
            nxt: dict[frozenset, Any] = {}
            for enabled, u in parts.items():
                for key, v in ((enabled | {k}, u & guard), (enabled, u & ~guard)):
                    if v != bdd.false:
                        nxt[key] = nxt[key] | v if key in nxt else v
            parts = nxt
        out: dict[int, Any] = {}
        for enabled, u in parts.items():
            succ = [0] * nba.num_states
            for k in enabled:
                e = nba.edges[k]
                succ[e.src] |= 1 << e.dst
            lid = self.profiles.letter_of(tuple(succ))
            out[lid] = out[lid] | u if lid in out else u
        return list(out.items())

    def step(self, x, k: int):
        """``x`` (next robot bits, profile ``k``'s current id) with profile
        ``k`` stepped by the letter of the next joint state."""
        bdd = self.enc.bdd
        out = bdd.false
        names = set(self.names[k])
        for pid in self.ids(x, k):
            part = bdd.exist(names, x & self.code(k, pid))
            for nxt, states in self._targets(pid):
                y = part & states
                if y != bdd.false:
                    out |= y & self.code(k, nxt)
        return out

    def _targets(self, pid: int) -> list[tuple[int, Any]]:
        """The ids ``pid`` steps to, each with the next states whose letter
        takes it there (letter classes with one target merged)."""
        out = self._by_target.get(pid)
        if out is None:
            merged: dict[int, Any] = {}
            for lid, states in self.letters:
                nxt = self.profiles.step(pid, lid)
                merged[nxt] = merged[nxt] | states if nxt in merged else states
            out = self._by_target[pid] = list(merged.items())
        return out

    def before(self, k: int, pid: int, joint) -> list[int]:
        """The ids that step to ``pid`` on the letter of ``joint`` (profile
        ``k`` one move before a witness state): among those the search met."""
        here = self.enc.state(joint, None, NXT)
        lid = next(lid for lid, u in self.letters if (u & here) != self.enc.bdd.false)
        return self.profiles.before(pid, lid)
