"""VWAA -> transition-based generalized Büchi -> state-based Büchi.

``build_gba`` is Gastin & Oddoux's section 4: GBA states are conjunctions of
VWAA states (bitmasks), built on the fly from the initial state; one acceptance
set per final (``U F M``, and ``G F p``) VWAA state. A GBA transition misses
set ``j`` when the final state ``u_j`` is in its source and stays in itself
(the run DAG has a ``u_j -> u_j`` edge), or is not in its source but in its
target (a fresh obligation: the next step decides). Either way a run meets set
``j`` infinitely often iff no DAG branch stays in ``u_j`` forever. Marks are
decided member by member, so transitions implied by others (weaker cube, subset
of targets, no more missed sets) are dropped during the product already.
``degeneralize`` is their section 5 counter construction, made SCC-aware: the
counter only runs inside accepting SCCs, only over the sets that some inner edge
misses, and jumps over every set an edge satisfies at once.
"""

from __future__ import annotations

from ..ltl.syntax import Formula
from ._cubes import implies
from ._vwaa import Vwaa
from .reduce import TA, group_edges, scc_info

GTrans = tuple[int, int, int, int]  # (pos, neg, targets, marks)


def _complete(vwaa: Vwaa, f: Formula) -> None:
    """Create every VWAA state reachable from ``f`` (so all final states exist)."""
    vwaa.delta(f)
    i = 0
    while i < len(vwaa.states):
        vwaa.state_delta(i)
        i += 1


def _reduce_marked(ts, nacc: int) -> list[GTrans]:
    """Drop a transition when another has a weaker cube, fewer targets and
    misses no more acceptance sets (its target simulates ours: a subset of
    VWAA states, and a weaker cube)."""
    def weight(t):
        return (t[0] | t[1]).bit_count() + t[2].bit_count() + t[3].bit_count()

    kept: list[GTrans] = []
    for t in sorted(set(ts), key=weight):
        if not any(implies((t[0], t[1]), (k[0], k[1])) and not (k[2] & ~t[2])
                   and not (k[3] & ~t[3]) for k in kept):
            kept.append(t)
    return kept


def _product(ts: list[GTrans], us, nacc: int, fresh) -> list[GTrans]:
    """Conjoin a member's transitions into the partial product; ``fresh(e)``
    gives the sets missed because the target ``e`` newly enters final states."""
    out = []
    for a in ts:
        for b in us:
            pos, neg = a[0] | b[0], a[1] | b[1]
            if not pos & neg:
                e = a[2] | b[2]
                out.append((pos, neg, e, a[3] | b[3] | fresh(e)))
    return _reduce_marked(out, nacc)


def build_gba(f: Formula, bit: dict[str, int]) -> TA:
    """The generalized Büchi automaton of the NNF formula ``f``; its initial
    states are the configurations of ``[f]``, one per disjunct."""
    vwaa = Vwaa(bit)
    _complete(vwaa, f)
    final = list(vwaa.final)
    nacc = len(final)
    full = (1 << nacc) - 1
    final_index = {u: j for j, u in enumerate(final)}
    final_mask = sum(1 << u for u in final)
    keys: list[int] = list(vwaa.dnf(f))  # the initial configurations [f]
    index = {e: i for i, e in enumerate(keys)}
    edges = []
    i = 0
    while i < len(keys):
        key = keys[i]
        i += 1
        ts = [(0, 0, 0, 0)]

        def fresh(e, src=key):
            return _final_bits(e & ~src & final_mask, final_index)

        for s in _bits(key):
            ts = _product(ts, vwaa.state_delta(s), nacc, fresh)
        raw = []
        for pos, neg, e, miss in ts:
            if e not in index:
                index[e] = len(keys)
                keys.append(e)
            raw.append((index[e], full & ~miss, [(pos, neg)]))
        edges.append(group_edges(raw))
    names = [_name(vwaa, k) for k in keys]
    ninit = len(vwaa.dnf(f))
    return TA(nacc, list(range(ninit)), edges, names, nvars=len(bit))


def _final_bits(e: int, final_index: dict[int, int]) -> int:
    return sum(1 << final_index[u] for u in _bits(e))


def _name(vwaa: Vwaa, key: int) -> str:
    parts = [str(vwaa.states[s]) for s in _bits(key)]
    return " & ".join(f"({p})" if " " in p else p for p in parts) or "true"


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def degeneralize(ta: TA, order: list[int] | None = None, start_accepting: bool = True
                 ) -> TA:
    """The state-based Büchi automaton of the (pruned, cleaned) TGBA ``ta``.

    A state is ``(q, level)``; in an accepting SCC with ``r`` relevant sets the
    level counts the sets seen in ``order`` so far and level ``r`` is accepting.
    Initial states start at the accepting level (their first edge restarts the
    count), or at level 0 unless ``start_accepting``; entering an SCC reuses
    the first level its target was given.
    """
    comp, nontrivial, marks, _ = scc_info(ta)
    ncomp = len(nontrivial)
    order = list(range(ta.nacc)) if order is None else order
    inner_all = [ta.all_marks] * ncomp
    for q in range(ta.n):
        for d, m, _ in ta.edges[q]:
            if comp[d] == comp[q]:
                inner_all[comp[q]] &= m
    good = [nt and mk == ta.all_marks for nt, mk in zip(nontrivial, marks, strict=True)]
    relevant = [[j for j in order if not inner_all[c] >> j & 1] if good[c] else []
                for c in range(ncomp)]

    keys: list[tuple[int, int]] = []
    index: dict[tuple[int, int], int] = {}
    entry: dict[int, int] = {}

    def state(q: int, lvl: int) -> int:
        key = (q, lvl)
        if key not in index:
            index[key] = len(keys)
            keys.append(key)
            entry.setdefault(q, lvl)
        return index[key]

    init = [state(q, len(relevant[comp[q]]) if start_accepting else 0)
            for q in ta.init]
    edges = []
    i = 0
    while i < len(keys):
        q, lvl = keys[i]
        i += 1
        rel = relevant[comp[q]]
        raw = []
        for d, m, cs in ta.edges[q]:
            if comp[d] == comp[q]:
                nxt = 0 if lvl == len(rel) else lvl
                while nxt < len(rel) and m >> rel[nxt] & 1:
                    nxt += 1
                if not rel:
                    nxt = 0
            else:
                nxt = entry.get(d, len(relevant[comp[d]]))
            raw.append((state(d, nxt), 0, cs))
        edges.append(raw)
    accepting = set()
    for s, (q, lvl) in enumerate(keys):
        c = comp[q]
        if good[c] and lvl == len(relevant[c]):
            accepting.add(s)
    names = [ta.names[q] + (f" #{lvl}" if relevant[comp[q]] else "")
             for q, lvl in keys]
    out = [group_edges((d, int(s in accepting), cs) for d, _, cs in edges[s])
           for s in range(len(keys))]
    return TA(1, init, out, names, accepting, ta.nvars)
