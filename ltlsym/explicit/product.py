"""The explicit product ``P = (wts_1 x ... x wts_N) x nba`` in numpy arrays.

Baier & Katoen's product with the initial label read (docs/semantics.md): the
initial states are ``(s0, q')`` with ``q0 --L(s0)--> q'``; ``(s, q) -> (s', q')``
needs a joint step ``s -> s'`` (every robot along one of its moves) and
``q --L(s')--> q'``. Only the part reachable from the initial states is built,
breadth first, one frontier at a time: joint successors come from vectorised
cartesian products of the robots' move lists (CSR per robot), letters are
proposition bitmasks (OR of the robots' region masks), guards are cube masks.
The result is a CSR successor list; no per-edge Python object is made.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import ResourceLimit
from ..limits import NO_LIMITS, Limits
from ..ltl import syntax as S
from ..model.collisions import SwapPair, swap_pairs, trade
from ..model.wts import Joint, Problem, split_ap
from ..progress import Progress

log = logging.getLogger(__name__)

DENSE_INDEX_LIMIT = 1 << 25
"""Nominal products up to this size index their states with a dense array."""

CHUNK_EDGES = 1 << 21
"""Joint-successor rows expanded at once (bounds the temporaries' memory)."""


@dataclass(frozen=True)
class RobotMoves:
    """One robot's wts as arrays: moves of region ``k`` are
    ``col[indptr[k]:indptr[k+1]]`` with costs ``cost[...]``; ``bits[k]`` is the
    proposition mask of region ``k``."""

    regions: tuple
    indptr: np.ndarray
    col: np.ndarray
    cost: np.ndarray
    bits: np.ndarray  # (n, words) uint64

    @property
    def degree(self) -> np.ndarray:
        return np.diff(self.indptr)


@dataclass(frozen=True)
class CompiledNBA:
    """The nba's edges grouped by source state, each guard a test on letters."""

    num_states: int
    initial: tuple[int, ...]
    accepting: np.ndarray  # bool per state
    edges: tuple[tuple[tuple[int, Callable[[np.ndarray], np.ndarray], bool], ...], ...]
    # per source state: (dst, test(masks) -> bool array, always)


@dataclass
class Product:
    """The reachable product: states ``0..n-1`` in breadth-first order.

    ``code[p]`` is the joint state's mixed-radix code, ``q[p]`` the nba state,
    ``regs[i, p]`` robot ``i``'s region index; ``indptr, succ, cost`` the CSR
    successor list with joint step costs.
    """

    robots: tuple[str, ...]
    moves: tuple[RobotMoves, ...]
    num_nba: int
    code: np.ndarray
    q: np.ndarray
    regs: np.ndarray
    indptr: np.ndarray
    succ: np.ndarray
    cost: np.ndarray
    initial: np.ndarray
    accepting: np.ndarray
    layers: int = 0
    stats: dict = field(default_factory=dict)
    step_ok: Callable | None = None  # the joint steps a swap rule allows

    @property
    def num_states(self) -> int:
        return len(self.code)

    @property
    def num_edges(self) -> int:
        return len(self.succ)

    def joint(self, p: int) -> Joint:
        """The joint state (one region per robot) of product state ``p``."""
        return tuple(m.regions[int(self.regs[i, p])] for i, m in enumerate(self.moves))

    def masks(self, words: int | None = None) -> np.ndarray:
        """The letter (proposition bitmask row) of every product state."""
        words = self.moves[0].bits.shape[1] if words is None else words
        out = np.zeros((self.num_states, words), dtype=np.uint64)
        for i, mv in enumerate(self.moves):
            out |= mv.bits[self.regs[i]]
        return out

    def src(self) -> np.ndarray:
        """The source state of every edge (CSR row index)."""
        return np.repeat(np.arange(self.num_states, dtype=np.int64),
                         np.diff(self.indptr))


def ap_bits(aps) -> tuple[dict[str, int], int]:
    """Bit position of every proposition and the number of 64-bit words."""
    pos = {a: k for k, a in enumerate(aps)}
    return pos, max(1, (len(pos) + 63) // 64)


def _mask(bit_ids, words: int) -> np.ndarray:
    out = np.zeros(words, dtype=np.uint64)
    for b in bit_ids:
        out[b // 64] |= np.uint64(1) << np.uint64(b % 64)
    return out


def robot_moves(problem: Problem, robot: str, bit: dict[str, int],
                words: int) -> RobotMoves:
    """Arrays for one robot's wts and its regions' proposition masks."""
    wts = problem.wts[robot]
    idx = wts.index
    n = len(wts.regions)
    src = np.array([idx[s] for s, _, _ in wts.moves], dtype=np.int64)
    dst = np.array([idx[d] for _, d, _ in wts.moves], dtype=np.int64)
    cst = np.array([c for _, _, c in wts.moves], dtype=np.float64)
    order = np.argsort(src, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    bits = np.zeros((n, words), dtype=np.uint64)
    for name, b in bit.items():
        try:
            owner, place = split_ap(name)
        except ValueError:
            continue
        if owner != robot:
            continue
        for region in wts.regions_of(place):
            bits[idx[region]] |= _mask([b], words)
    return RobotMoves(wts.regions, indptr, dst[order], cst[order], bits)


def compile_nba(nba, bit: dict[str, int], words: int) -> CompiledNBA:
    """Group the nba's edges by source and compile every guard's formula."""
    per_src: list[list] = [[] for _ in range(nba.num_states)]
    for e in nba.edges:
        per_src[e.src].append((e.dst, compile_state(e.guard.formula, bit, words),
                               e.guard.is_true))
    acc = np.zeros(nba.num_states, dtype=bool)
    acc[list(nba.accepting)] = True
    return CompiledNBA(nba.num_states, tuple(sorted(nba.initial)), acc,
                       tuple(tuple(es) for es in per_src))


def nba_post(cnba: CompiledNBA, qs: np.ndarray, masks: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """All nba moves ``qs[k] --masks[k]--> q'``, as (row ``k``, ``q'``) arrays."""
    order = np.argsort(qs, kind="stable")
    bounds = np.searchsorted(qs[order], np.arange(cnba.num_states + 1))
    rows, dsts = [], []
    for q in range(cnba.num_states):
        lo, hi = bounds[q], bounds[q + 1]
        if lo == hi or not cnba.edges[q]:
            continue
        sub = order[lo:hi]
        sub_masks = masks[sub]
        for dst, test, always in cnba.edges[q]:
            hit = sub if always else sub[test(sub_masks)]
            rows.append(hit)
            dsts.append(np.full(len(hit), dst, dtype=np.int64))
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(rows), np.concatenate(dsts)


def joint_post(moves: tuple[RobotMoves, ...], regs: np.ndarray, step_ok=None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every joint step out of the joint states ``regs`` (robots x m) that
    ``step_ok(src, dst)`` allows (default: all).

    Returns ``(row, new_regs, cost)``: row ``k`` steps from ``regs[:, row[k]]``
    to ``new_regs[:, k]`` at cost ``cost[k]`` (the sum of the robots' moves);
    ``row`` is non-decreasing.
    """
    m = regs.shape[1]
    row = np.arange(m, dtype=np.int64)
    new: list[np.ndarray] = []
    cost = np.zeros(m, dtype=np.float64)
    for i, mv in enumerate(moves):
        start = mv.indptr[regs[i, row]]
        deg = mv.indptr[regs[i, row] + 1] - start
        rep = np.repeat(np.arange(len(row), dtype=np.int64), deg)
        first = np.cumsum(deg) - deg
        pick = start[rep] + (np.arange(len(rep), dtype=np.int64) - first[rep])
        row, cost = row[rep], cost[rep] + mv.cost[pick]
        new = [a[rep] for a in new] + [mv.col[pick]]
    dst = np.array(new, dtype=np.int64).reshape(len(moves), -1)
    if step_ok is not None:
        ok = step_ok(regs[:, row], dst)
        row, dst, cost = row[ok], dst[:, ok], cost[ok]
    return row, dst, cost


def swap_filter(swaps: Sequence[SwapPair], robots: Sequence[str],
                moves: tuple[RobotMoves, ...]) -> Callable | None:
    """``ok(src, dst) -> bool array``: the joint steps (robots x m region
    indices each) that :func:`~ltlsym.model.collisions.step_allowed` allows
    under ``swaps``, :func:`~ltlsym.model.collisions.trade` evaluated on
    arrays (robot ``i``'s regions read as robot ``j``'s indices, ``-1`` for
    one ``j`` lacks); ``None`` without swap pairs."""
    if not swaps:
        return None
    pos = {r: k for k, r in enumerate(robots)}
    tables = []
    for i, j, exempt in swaps:
        there = {q: k for k, q in enumerate(moves[pos[j]].regions)}
        mine = moves[pos[i]].regions
        as_j = np.array([there.get(q, -1) for q in mine], dtype=np.int64)
        free = np.array([q in exempt for q in mine], dtype=bool)
        tables.append((pos[i], pos[j], as_j, free))

    def ok(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
        good = np.ones(src.shape[1], dtype=bool)
        for i, j, as_j, free in tables:
            a, b = src[i], dst[i]
            good &= ~trade(as_j[a], src[j], as_j[b], dst[j], ~(free[a] & free[b]))
        return good

    return ok


class _KeyIndex:
    """Product-state keys ``code * nq + q`` -> dense ids, in order of discovery."""

    def __init__(self, nominal: int):
        self.count = 0
        self.dense = (np.full(nominal, -1, dtype=np.int64)
                      if nominal <= DENSE_INDEX_LIMIT else None)
        self.table: dict[int, int] = {}

    def lookup(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ids of any ``keys`` (repeats allowed), numbering the unseen ones in
        increasing key order; and the sorted array of the new keys."""
        if self.dense is None:
            uniq, inv = np.unique(keys, return_inverse=True)
            ids, new = self.ids(uniq)
            return ids[inv], uniq[new]
        ids = self.dense[keys]
        fresh_keys = np.unique(keys[ids < 0])
        self.dense[fresh_keys] = np.arange(self.count, self.count + len(fresh_keys))
        self.count += len(fresh_keys)
        return self.dense[keys], fresh_keys

    def ids(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ids of ``keys`` (sorted, unique), numbering the unseen ones; and the
        mask of the new ones."""
        if self.dense is not None:
            ids = self.dense[keys]
            new = ids < 0
            fresh = np.arange(self.count, self.count + int(new.sum()), dtype=np.int64)
            ids[new] = fresh
            self.dense[keys[new]] = fresh
        else:
            ids = np.empty(len(keys), dtype=np.int64)
            new = np.zeros(len(keys), dtype=bool)
            table, count = self.table, self.count
            for k, key in enumerate(keys.tolist()):
                got = table.get(key)
                if got is None:
                    got = table[key] = count
                    count += 1
                    new[k] = True
                ids[k] = got
        self.count += int(new.sum())
        return ids, new


def build_product(problem: Problem, nba, limits: Limits = NO_LIMITS, aps=None,
                  keep=None, swaps: Sequence[SwapPair] | None = None) -> Product:
    """The part of the product reachable from its initial states (BFS).

    Letters are bitmasks over ``aps`` (default: the nba's; they must include
    them); ``keep(regs, masks) -> bool array`` (robots x m regions, m letters)
    drops the joint states it refuses (an invariant), the initial one included;
    the steps that break a swap pair of ``swaps`` (default: those of
    ``problem.collisions``) are not part of it (:func:`swap_filter`).
    """
    log.info("product build: start, %d robots, %d automaton states",
             len(problem.robots), nba.num_states)
    started = time.perf_counter()
    bit, words = ap_bits(nba.aps if aps is None else aps)
    built = []
    for r in problem.robots:
        limits.check()
        built.append(robot_moves(problem, r, bit, words))
    moves = tuple(built)
    step_ok = swap_filter(swap_pairs(problem) if swaps is None else swaps,
                          problem.robots, moves)
    cnba = compile_nba(nba, bit, words)
    nq = cnba.num_states
    sizes = [len(m.regions) for m in moves]
    strides = np.ones(len(sizes), dtype=np.int64)
    for i in range(len(sizes) - 2, -1, -1):
        strides[i] = strides[i + 1] * sizes[i + 1]
    nominal = int(np.prod(sizes, dtype=object)) * nq
    if nominal >= 1 << 62:
        raise ResourceLimit("resource limit reached: the explicit product cannot be "
                            f"indexed ({nominal} nominal states)")
    index = _KeyIndex(nominal)

    def encode(regs: np.ndarray) -> np.ndarray:
        return (regs * strides[:, None]).sum(axis=0) if len(sizes) else \
            np.zeros(regs.shape[1], dtype=np.int64)

    def letters(regs: np.ndarray) -> np.ndarray:
        out = np.zeros((regs.shape[1], words), dtype=np.uint64)
        for i, mv in enumerate(moves):
            out |= mv.bits[regs[i]]
        return out

    # initial states: q0 --L(s0)--> q'
    s0 = np.array([[problem.wts[r].index[problem.wts[r].initial]]
                   for r in problem.robots], dtype=np.int64).reshape(len(sizes), 1)
    q0 = np.array(cnba.initial, dtype=np.int64)
    if keep is not None and not keep(s0, letters(s0))[0]:
        q0 = q0[:0]
    rows, qdst = nba_post(cnba, q0, np.repeat(letters(s0), len(q0), axis=0))
    keys = np.unique(encode(s0)[0] * nq + qdst)
    init_ids, _ = index.ids(keys)
    code_parts, q_parts = [keys // nq], [keys % nq]
    srcs, dsts, costs = [], [], []
    lo, hi, layers = 0, index.count, 0
    progress = Progress(log, "product build", None, limits, unit="states")
    while lo < hi:
        layers += 1
        code_all, q_all = np.concatenate(code_parts), np.concatenate(q_parts)
        code_parts, q_parts = [code_all], [q_all]
        fcode, fq = code_all[lo:hi], q_all[lo:hi]
        for a, b in _chunks(fcode, moves, sizes, strides):
            progress(index.count, f"breadth-first layer {layers}")
            ids = np.arange(lo + a, lo + b, dtype=np.int64)
            e_src, e_key, e_cost = _expand(fcode[a:b], fq[a:b], ids, moves, cnba,
                                           sizes, strides, encode, letters, nq, keep,
                                           step_ok)
            e_dst, fresh = index.lookup(e_key)  # new ids ascend with the keys
            code_parts.append(fresh // nq)
            q_parts.append(fresh % nq)
            srcs.append(e_src)
            dsts.append(e_dst)
            costs.append(e_cost)
        lo, hi = hi, index.count
    codes, qs = code_parts, q_parts
    code = np.concatenate(codes)
    q = np.concatenate(qs)
    n = len(code)
    regs = np.array([(code // strides[i]) % sizes[i] for i in range(len(sizes))],
                    dtype=np.int64).reshape(len(sizes), n)
    src = np.concatenate(srcs) if srcs else np.zeros(0, dtype=np.int64)
    dst = np.concatenate(dsts) if dsts else np.zeros(0, dtype=np.int64)
    cst = np.concatenate(costs) if costs else np.zeros(0, dtype=np.float64)
    order = np.argsort(src, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    log.info("product build: done in %.3f s, %d states, %d edges",
             time.perf_counter() - started, n, len(dst))
    return Product(problem.robots, moves, nq, code, q, regs, indptr,
                   dst[order], cst[order], np.sort(init_ids),
                   cnba.accepting[q], layers, {"nominal": nominal}, step_ok)


def _chunks(fcode, moves, sizes, strides):
    """Split a frontier so that each chunk expands to about CHUNK_EDGES rows."""
    deg = np.ones(len(fcode), dtype=np.int64)
    for i, mv in enumerate(moves):
        deg *= mv.degree[(fcode // strides[i]) % sizes[i]]
    cum = np.cumsum(deg)
    total = int(cum[-1]) if len(cum) else 0
    cuts = np.searchsorted(cum, np.arange(CHUNK_EDGES, total, CHUNK_EDGES), "right")
    bounds = np.unique(np.concatenate([[0], cuts, [len(fcode)]]))
    return list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))


def _expand(fcode, fq, ids, moves, cnba, sizes, strides, encode, letters, nq,
            keep=None, step_ok=None):
    """Product edges out of the frontier states ``ids``: (src id, dst key, cost).

    Joint successors are computed once per distinct joint state, then joined
    with the nba states of the frontier states that share it.
    """
    ucode, inv = np.unique(fcode, return_inverse=True)
    uregs = np.array([(ucode // strides[i]) % sizes[i] for i in range(len(sizes))],
                     dtype=np.int64).reshape(len(sizes), len(ucode))
    urow, new_regs, jcost = joint_post(moves, uregs, step_ok)
    jmask = letters(new_regs)
    if keep is not None:
        ok = keep(new_regs, jmask)
        urow, new_regs, jcost, jmask = urow[ok], new_regs[:, ok], jcost[ok], jmask[ok]
    jcode = encode(new_regs)
    counts = np.bincount(urow, minlength=len(ucode))
    ptr = np.cumsum(counts) - counts
    cnt = counts[inv]
    rep = np.repeat(np.arange(len(fcode), dtype=np.int64), cnt)
    first = np.cumsum(cnt) - cnt
    row = ptr[inv][rep] + (np.arange(len(rep), dtype=np.int64) - first[rep])
    k, qdst = nba_post(cnba, fq[rep], jmask[row])
    return ids[rep[k]], jcode[row[k]] * nq + qdst, jcost[row[k]]


def compile_state(formula, bit: dict[str, int], words: int):
    """A state formula as a test on letters: ``test(masks) -> bool array``
    (``masks``: one row of proposition bits per joint state)."""
    def test(masks: np.ndarray, f=formula) -> np.ndarray:
        op = f.op
        if op == S.TRUE:
            return np.ones(len(masks), dtype=bool)
        if op == S.FALSE:
            return np.zeros(len(masks), dtype=bool)
        if op == S.AP:
            k = bit[f.name]
            return (masks[:, k // 64] >> np.uint64(k % 64)) & np.uint64(1) == 1
        if op == S.NOT:
            return ~test(masks, f.args[0])
        parts = (test(masks, a) for a in f.args)
        out = next(parts).copy()
        for p in parts:
            if op == S.AND:
                out &= p
            else:
                out |= p
        return out

    return test
