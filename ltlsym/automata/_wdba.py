"""Minimal weak deterministic Büchi automaton of an obligation language.

Dax, Eisinger & Klaedtke (ATVA 2007), as Spot's ``minimize_wdba``: the subset
construction of the nba; an SCC of it is accepting when the product of the nba
with that SCC has an accepting cycle; Löding's colouring of the SCC DAG picks
the acceptance of transient states; then Moore's minimization as a DFA (two
states with the same finite-word language of the colouring accept the same
infinite words). The result equals the nba's language exactly when that
language is an obligation, so :func:`minimize_wdba` checks both inclusions
(against the nba and an nba of the negation) and returns ``None`` otherwise.
Guards are letter sets, so this is for few propositions only.
"""

from __future__ import annotations

from collections.abc import Callable

from ..ltl.budget import checkpoint
from .reduce import TA, group_edges, prune, sccs

WDBA_LETTERS = 7  # at most this many propositions
WDBA_STATES = 64  # give up when the subset construction grows beyond this
# (or beyond 4 n + 8 sets for an nba of n states)


def _bits(x: int):
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


def letter_edges(ta: TA) -> list[list[tuple[int, int]]]:
    """Per state, its edges as ``(dst, letter set)``."""
    return [[(d, ta.alg.letters(g)) for d, _, g in ta.edges[q]]
            for q in range(ta.n)]


def subsets(ta: TA, limit: int):
    """The subset construction: ``(sets, out)`` with ``out[i]`` the edges
    ``(j, letter set)`` of set ``i`` (letter sets partition all letters);
    ``None`` past ``limit`` sets."""
    lt = letter_edges(ta)
    full = (1 << (1 << ta.nvars)) - 1
    start = sum(1 << q for q in set(ta.init))
    sets, index, out = [start], {start: 0}, []
    i = 0
    while i < len(sets):
        checkpoint()
        blocks = {0: full}  # successor set -> letters leading there
        for q in _bits(sets[i]):
            for d, m in lt[q]:
                split: dict[int, int] = {}
                for succ, ls in blocks.items():
                    for key, part in ((succ | 1 << d, ls & m), (succ, ls & ~m)):
                        if part:
                            split[key] = split.get(key, 0) | part
                blocks = split
        row = []
        for succ, ls in blocks.items():
            j = index.get(succ)
            if j is None:
                if len(sets) >= limit:
                    return None
                j = index[succ] = len(sets)
                sets.append(succ)
            row.append((j, ls))
        out.append(row)
        i += 1
    return sets, out


def by_class(row, cls: list[int]) -> dict[int, int]:
    """Edges ``(dst, letter set)`` merged per class of their destination."""
    merged: dict[int, int] = {}
    for j, m in row:
        merged[cls[j]] = merged.get(cls[j], 0) | m
    return merged


def _nontrivial(comp: list[int], succ) -> set[int]:
    return {comp[v] for v in range(len(comp)) for w in succ(v) if comp[w] == comp[v]}


def accepting_subset_sccs(ta: TA, sets, sout, comp) -> set[int]:
    """SCCs of the subset construction holding a cycle of the product with the
    nba that passes an accepting state."""
    lt = letter_edges(ta)
    nodes = [(q, i) for i, s in enumerate(sets) for q in _bits(s)]
    index = {v: k for k, v in enumerate(nodes)}
    succ = []
    for q, i in nodes:
        out: set[int] = set()
        for j, lts in sout[i]:
            if comp[j] == comp[i]:
                out.update(index[(d, j)] for d, m in lt[q] if m & lts)
        succ.append(sorted(out))
    pc = sccs(len(nodes), lambda v: succ[v])
    good = _nontrivial(pc, lambda v: succ[v])
    return {comp[nodes[v][1]] for v in range(len(nodes))
            if pc[v] in good and nodes[v][0] in ta.acc}


def colouring(ncomp: int, comp_succ, nontrivial: set[int], accepting: set[int]
              ) -> list[int]:
    """Löding's colours, successors first (Tarjan numbers sinks first): an
    accepting SCC gets the largest even colour not above its successors',
    a rejecting one the largest odd one, a transient one their minimum."""
    top = 2 * ncomp + 2
    colour = [0] * ncomp
    for c in range(ncomp):
        low = min((colour[d] for d in comp_succ[c]), default=top)
        if c not in nontrivial:
            colour[c] = low
        elif c in accepting:
            colour[c] = low - (low & 1)
        else:
            colour[c] = low - (1 - (low & 1))
    return colour


def moore(final: list[bool], out) -> list[int]:
    """The class of every state of the complete DFA (edges ``(dst, letter
    set)``) under language equivalence."""
    cls = [int(f) for f in final]
    while True:
        checkpoint()
        keys: dict[tuple, int] = {}
        new = [keys.setdefault((cls[i], tuple(sorted(by_class(row, cls).items()))),
                               len(keys))
               for i, row in enumerate(out)]
        if len(keys) == len(set(cls)):
            return new
        cls = new


def _product_has_cycle(succ, n: int, good_node: Callable[[int], bool]) -> bool:
    comp = sccs(n, lambda v: succ[v])
    nt = _nontrivial(comp, lambda v: succ[v])
    return any(comp[v] in nt and good_node(v) for v in range(n))


def _graph(a_out, b_out, a_start, b_start):
    """The reachable synchronous product of two automata given as
    ``(dst, letter set)`` lists: its node pairs and successor lists."""
    nodes = list(dict.fromkeys((a, b) for a in a_start for b in b_start))
    index = {v: k for k, v in enumerate(nodes)}
    succ = []
    k = 0
    while k < len(nodes):
        checkpoint()
        a, b = nodes[k]
        out = set()
        for da, la in a_out[a]:
            for db, lb in b_out[b]:
                if la & lb:
                    v = (da, db)
                    if v not in index:
                        index[v] = len(nodes)
                        nodes.append(v)
                    out.add(index[v])
        succ.append(sorted(out))
        k += 1
    return nodes, succ


def included_in_dba(ta: TA, d_out, d_final: list[bool]) -> bool:
    """Is L(nba) inside L(dba)? No product cycle through an accepting nba state
    that stays in non-final dba states (the complete dba's complement)."""
    nodes, succ = _graph(letter_edges(ta), d_out, ta.init, [0])
    stay = [[w for w in out if not d_final[nodes[w][1]]] if not d_final[b] else []
            for (_, b), out in zip(nodes, succ, strict=True)]
    return not _product_has_cycle(stay, len(nodes),
                                  lambda v: nodes[v][0] in ta.acc)


def disjoint(d_out, d_final: list[bool], neg: TA) -> bool:
    """Is L(dba) & L(neg) empty? No product cycle that is final in both."""
    nodes, succ = _graph(d_out, letter_edges(neg), [0], neg.init)
    comp = sccs(len(nodes), lambda v: succ[v])
    nt = _nontrivial(comp, lambda v: succ[v])
    fin = {comp[v] for v in range(len(nodes)) if d_final[nodes[v][0]]}
    acc = {comp[v] for v in range(len(nodes)) if nodes[v][1] in neg.acc}
    return not (nt & fin & acc)


def minimize_wdba(ta: TA, negation: Callable[[], TA],
                  worth: Callable[[TA], bool] = lambda _: True) -> TA | None:
    """The minimal weak deterministic Büchi automaton of the state-based nba
    ``ta`` when its language is an obligation (checked), else ``None``.
    ``negation()`` gives an nba of the complement language for the check,
    which is skipped (``None``) when the candidate is not ``worth`` it."""
    if ta.n == 0 or ta.nvars > WDBA_LETTERS or ta.accepting is None:
        return None
    built = subsets(ta, min(WDBA_STATES, 4 * ta.n + 8))
    if built is None:
        return None
    sets, sout = built
    succ = [[j for j, _ in row] for row in sout]
    comp = sccs(len(sets), lambda i: succ[i])
    ncomp = max(comp) + 1
    nontrivial = _nontrivial(comp, lambda i: succ[i])
    comp_succ: list[set[int]] = [set() for _ in range(ncomp)]
    for i, row in enumerate(succ):
        comp_succ[comp[i]].update(comp[j] for j in row if comp[j] != comp[i])
    acc = accepting_subset_sccs(ta, sets, sout, comp)
    colour = colouring(ncomp, comp_succ, nontrivial, acc)
    cls = moore([colour[comp[i]] % 2 == 0 for i in range(len(sets))], sout)
    k = max(cls) + 1
    reps = [cls.index(c) for c in range(k)]
    d_final = [colour[comp[r]] % 2 == 0 for r in reps]
    d_out = [list(by_class(sout[r], cls).items()) for r in reps]
    alg = ta.alg
    edges = [group_edges(alg, ((d, int(d_final[c]), alg.from_letters(lt))
                               for d, lt in d_out[c])) for c in range(k)]
    names = [" | ".join(ta.names[q] for q in _bits(sets[r])) if ta.names else str(r)
             for r in reps]
    out = prune(TA(1, [0], edges, names, {c for c in range(k) if d_final[c]}, alg))
    if not worth(out) or not included_in_dba(ta, d_out, d_final):
        return None
    if not disjoint(d_out, d_final, negation()):
        return None
    return out
