"""VWAA -> transition-based generalized Büchi -> state-based Büchi.

``build_gba`` is Gastin & Oddoux's section 4: GBA states are conjunctions of
VWAA states (bitmasks), built on the fly from the initial state; one acceptance
set per final (``U F M``, and ``G F p``) VWAA state. A GBA transition misses
set ``j`` when the final state ``u_j`` is in its source and stays in itself
(the run DAG has a ``u_j -> u_j`` edge), or is not in its source but in its
target (a fresh obligation: the next step decides). Either way a run meets set
``j`` infinitely often iff no DAG branch stays in ``u_j`` forever. Marks are
decided member by member, so letters that another transition reads with a
subset of the targets and no more missed sets are dropped during the product
already.
``degeneralize`` is their section 5 counter construction, made SCC-aware: the
counter only runs inside accepting SCCs, only over the sets that some inner edge
misses, and jumps over every set an edge satisfies at once.
"""

from __future__ import annotations

from ..ltl import syntax as S
from ..ltl.budget import checkpoint
from ..ltl.syntax import Formula
from ._vwaa import Vwaa, reduce_keyed
from .reduce import TA, group_edges, scc_info

GTrans = tuple[object, int, int]  # (guard, targets, missed sets)
NAME_LIMIT = 200  # characters of a state's name (the formulas it stands for)


def _complete(vwaa: Vwaa, f: Formula) -> None:
    """Create every VWAA state reachable from ``f`` (so all final states exist)."""
    vwaa.delta(f)
    i = 0
    while i < len(vwaa.states):
        checkpoint()
        vwaa.state_delta(i)
        i += 1


def _product(alg, ts: list[GTrans], us, fresh) -> list[GTrans]:
    """Conjoin a member's transitions into the partial product; ``fresh(e)``
    gives the sets missed because the target ``e`` newly enters final states."""
    out = []
    for ga, ea, ma in ts:
        checkpoint()
        for gb, eb, mb in us:
            g = ga & gb
            if not alg.is_false(g):
                e = ea | eb
                out.append((g, e, ma | mb | fresh(e)))
    return reduce_keyed(alg, out)


def build_gba(f: Formula, alg, delay: bool = False,
              max_states: int | None = None) -> TA | None:
    """The generalized Büchi automaton of the NNF formula ``f`` (guards in the
    algebra ``alg``); its initial states are the configurations of ``[f]``,
    one per disjunct. ``delay``: see :class:`._vwaa.Vwaa`; ``None`` when
    there would be more than ``max_states`` states."""
    vwaa = Vwaa(alg, delay)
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
        checkpoint()
        if max_states is not None and len(keys) > max_states:
            return None
        key = keys[i]
        i += 1
        ts = [(alg.true, 0, 0)]

        def fresh(e, src=key):
            return _final_bits(e & ~src & final_mask, final_index)

        for s in _bits(key):
            ts = _product(alg, ts, vwaa.state_delta(s), fresh)
        raw = []
        for g, e, miss in ts:
            if e not in index:
                index[e] = len(keys)
                keys.append(e)
            raw.append((index[e], full & ~miss, g))
        edges.append(group_edges(alg, raw))
    names = [_name(vwaa, k) for k in keys]
    ninit = len(vwaa.dnf(f))
    return TA(nacc, list(range(ninit)), edges, names, alg=alg)


def _final_bits(e: int, final_index: dict[int, int]) -> int:
    return sum(1 << final_index[u] for u in _bits(e))


def _name(vwaa: Vwaa, key: int) -> str:
    """The formulas a GBA state stands for, cut at ``NAME_LIMIT`` characters."""
    parts, length = [], 0
    for s in _bits(key):
        p = S.to_string(vwaa.states[s], NAME_LIMIT)
        parts.append(f"({p})" if " " in p else p)
        length += len(p)
        if length > NAME_LIMIT:
            parts.append("...")
            break
    return " & ".join(parts) or "true"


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
        checkpoint()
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
    out = [group_edges(ta.alg, ((d, int(s in accepting), g) for d, _, g in edges[s]))
           for s in range(len(keys))]
    return TA(1, init, out, names, accepting, ta.alg)
