"""The symbolic engine against a brute-force reference on random small products.

The reference enumerates the product of the robots' wTSs with a random NBA
(docs/semantics.md) and computes
``min_v d(v) + alpha * C(v)`` with all-pairs shortest paths; the symbolic plan
must reach that optimum, be a lasso of the team, and be accepted by the NBA.
"""

from __future__ import annotations

import itertools
import math

import bruteforce as bf
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples

from ltlsym.automata.nba import NBA, Cube, Edge, Guard
from ltlsym.automata.words import accepts_lasso
from ltlsym.errors import ResourceLimit
from ltlsym.explicit import engine as explicit
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import F, G, ap
from ltlsym.model.wts import WTS, Problem
from ltlsym.symbolic import engine
from ltlsym.symbolic.bdd import available_backends, make_backend
from ltlsym.symbolic.encoding import CUR, FRZ, NXT, Encoding, bits_for, robot_order

BACKENDS = available_backends()
INF = math.inf


# -- reference ------------------------------------------------------------------

def product_graph(problem: Problem, nba: NBA):
    """Explicit product: states, initial states, weighted edges."""
    robots = problem.robots
    joints = list(itertools.product(*(problem.wts[r].regions for r in robots)))
    states = [(j, q) for j in joints for q in nba.states]
    index = {s: k for k, s in enumerate(states)}
    letter = {j: problem.letter(j, nba.aps) for j in joints}
    init = [index[problem.initial, q]
            for q in nba.post_set(nba.initial, letter[problem.initial])]
    edges = []
    for j in joints:
        for j2 in joints:
            c = problem.joint_cost(j, j2)
            if c is None:
                continue
            for q in nba.states:
                for q2 in nba.post(q, letter[j2]):
                    edges.append((index[j, q], index[j2, q2], c))
    return states, init, edges


def reference_optimum(problem: Problem, nba: NBA, alpha) -> float | None:
    """``min_v d(v) + alpha * C(v)``; ``None`` when no accepting lasso exists."""
    states, init, edges = product_graph(problem, nba)
    n = len(states)
    dist = [[INF] * n for _ in range(n)]
    for k in range(n):
        dist[k][k] = 0
    for a, b, c in edges:
        dist[a][b] = min(dist[a][b], c)
    for k in range(n):
        dk = dist[k]
        for i in range(n):
            dik = dist[i][k]
            if dik == INF:
                continue
            di = dist[i]
            for j in range(n):
                if dik + dk[j] < di[j]:
                    di[j] = dik + dk[j]
    accepting = [k for k, (_, q) in enumerate(states) if q in nba.accepting]
    best = INF
    for v in range(n):
        d = min((dist[i][v] for i in init), default=INF)
        if d == INF:
            continue
        cyc = min((c + dist[u][a] + dist[a][v] for a2, u, c in edges if a2 == v
                   for a in accepting), default=INF)
        if cyc < INF:
            best = min(best, d + alpha * cyc)
    return None if best == INF else best


def accepted(problem: Problem, nba: NBA, prefix, suffix) -> bool:
    """Does ``nba`` accept the word of ``prefix suffix^omega``? (Product search.)"""
    run = list(prefix) + list(suffix)
    n, m = len(run), len(prefix)
    letters = [problem.letter(j, nba.aps) for j in run]

    def nxt(i):
        return i + 1 if i + 1 < n else m

    start = {(0, q) for q in nba.post_set(nba.initial, letters[0])}
    seen, stack = set(start), list(start)
    edges = {}
    while stack:
        i, q = stack.pop()
        i2 = nxt(i)
        succ = [(i2, q2) for q2 in nba.post(q, letters[i2])]
        edges[i, q] = succ
        for s in succ:
            if s not in seen:
                seen.add(s)
                stack.append(s)
    # an accepting node on a cycle among the reachable nodes
    for node in seen:
        if node[1] not in nba.accepting:
            continue
        todo, back = list(edges[node]), set()
        while todo:
            x = todo.pop()
            if x == node:
                return True
            if x not in back:
                back.add(x)
                todo.extend(edges[x])
    return False


def check_plan(problem: Problem, nba: NBA, plan, alpha, expected):
    run = plan.run(2)
    assert run[0] == problem.initial
    assert len(plan.suffix) >= 1
    total = [problem.joint_cost(a, b) for a, b in zip(run, run[1:], strict=False)]
    assert None not in total
    m = len(plan.prefix)
    assert math.isclose(sum(total[:m]), plan.prefix_cost, abs_tol=1e-9)
    assert math.isclose(sum(total[m:m + len(plan.suffix)]), plan.suffix_cost,
                        abs_tol=1e-9)
    assert accepted(problem, nba, plan.prefix, plan.suffix)
    assert math.isclose(plan.cost(alpha), expected, rel_tol=1e-9, abs_tol=1e-9)


# -- random problems --------------------------------------------------------------

COSTS = [0, 1, 1, 2, 3, 1.5, math.sqrt(2)]
ALPHAS = [0, 1, 1, 2, 0.5, 1 / 3, 10]


@st.composite
def wts_strategy(draw):
    n = draw(st.integers(1, 4))
    regions = tuple(range(1, n + 1))
    moves = []
    for s in regions:
        for d in regions:
            if draw(st.integers(0, 2)) > 0:
                moves.append((s, d, draw(st.sampled_from(COSTS))))
    return WTS(regions, draw(st.sampled_from(regions)), tuple(moves))


@st.composite
def guard_strategy(draw, aps):
    cubes = []
    for _ in range(draw(st.integers(0, 2))):
        pos, neg = set(), set()
        for p in aps:
            k = draw(st.integers(0, 3))
            if k == 1:
                pos.add(p)
            elif k == 2:
                neg.add(p)
        cubes.append(Cube(frozenset(pos), frozenset(neg)))
    if draw(st.booleans()):
        cubes.append(Cube())
    return Guard(tuple(cubes))


@st.composite
def problem_strategy(draw, max_robots=3):
    k = draw(st.integers(1, max_robots))
    robots = tuple(f"r{i}" for i in range(k))
    wts = {r: draw(wts_strategy()) for r in robots}
    props = sorted({f"{r}@{q}" for r in robots for q in wts[r].regions})
    aps = tuple(draw(st.lists(st.sampled_from(props), min_size=1, max_size=3,
                              unique=True)))
    m = draw(st.integers(1, 3))
    edges = []
    for s in range(m):
        for d in range(m):
            if draw(st.booleans()):
                edges.append(Edge(s, draw(guard_strategy(aps)), d))
    initial = frozenset(draw(st.lists(st.integers(0, m - 1), min_size=1,
                                      max_size=2)))
    accepting = frozenset(draw(st.lists(st.integers(0, m - 1), max_size=2)))
    nba = NBA(aps, m, initial, accepting, tuple(edges))
    problem = Problem(robots, wts, ap(aps[0]))
    return problem, nba, draw(st.sampled_from(ALPHAS))


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=examples(150))
@given(case=problem_strategy(), reorder=st.booleans())
def test_random_automata_give_the_exact_optimum(backend, case, reorder):
    """Random automata over random wTSs: the symbolic plan is accepted, agrees
    with the explicit engine, is never dearer than the one-turn product optimum
    (``reference_optimum``, which has a plan exactly when one exists), and no
    bounded lasso of the team that the automaton accepts is cheaper."""
    problem, nba, alpha = case
    one_turn = reference_optimum(problem, nba, alpha)
    out = engine.solve(problem, nba, alpha=alpha, limits=Limits(), backend=backend,
                       reorder=reorder)
    ex = explicit.solve(problem, nba, alpha=alpha, limits=Limits())
    assert (out.plan is None) == (one_turn is None) == (ex.plan is None)
    if out.plan is None:
        return
    J = ex.plan.cost(alpha)
    check_plan(problem, nba, out.plan, alpha, J)
    check_plan(problem, nba, ex.plan, alpha, J)
    assert J <= one_turn + 1e-9
    found = bf.cheapest_lasso(problem, alpha, 3, 3, budget=J + 1e-9, accepts=(
        lambda u, v: accepts_lasso(nba, u, v)), aps=nba.aps)
    assert found is None or found[0] >= J - 1e-9, (found, out.plan)


# -- hand-made cases ----------------------------------------------------------------

def gf_nba(a: str) -> NBA:
    """``G F a``: state 1 (accepting) is entered reading ``a``."""
    yes = Guard((Cube(frozenset({a})),))
    no = Guard((Cube(neg=frozenset({a})),))
    return NBA((a,), 2, frozenset({0}), frozenset({1}),
               (Edge(0, yes, 1), Edge(0, no, 0), Edge(1, yes, 1), Edge(1, no, 0)))


def line_wts(n: int, start: int = 1, cost=1, stay=1) -> WTS:
    moves = []
    for q in range(1, n + 1):
        if stay is not None:
            moves.append((q, q, stay))
        if q < n:
            moves += [(q, q + 1, cost), (q + 1, q, cost)]
    return WTS(tuple(range(1, n + 1)), start, tuple(moves))


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_robots_visit(backend):
    w = line_wts(4)
    problem = Problem(("a", "b"), {"a": w, "b": w}, G(F(ap("a@4"))))
    nba = gf_nba("a@4")
    out = engine.solve(problem, nba, alpha=1, limits=Limits(), backend=backend)
    # a walks 1->4 (3 + b stays 3 = 6) then cycles 4 -> 4 (a stay 1 + b stay 1)
    check_plan(problem, nba, out.plan, 1, 8)
    # the NBA state is 1 exactly where a@4 holds: 12 + 4 reachable states
    assert out.stats["reachable_states"] == 16


@pytest.mark.parametrize("backend", BACKENDS)
def test_alpha_zero_and_zero_costs(backend):
    w = line_wts(3, cost=2, stay=0)
    problem = Problem(("a",), {"a": w}, G(F(ap("a@3"))))
    nba = gf_nba("a@3")
    # stays are free: walk to 3 (cost 4) and stay; alpha = 0 makes a cycle through
    # the start free too
    for alpha, expected in ((0, 0), (1, 4), (2.5, 4)):
        out = engine.solve(problem, nba, alpha=alpha, limits=Limits(), backend=backend)
        check_plan(problem, nba, out.plan, alpha, expected)
        assert math.isclose(reference_optimum(problem, nba, alpha), expected)


def test_unsatisfiable_has_no_plan():
    w = WTS((1, 2), 1, ((1, 1, 1),))
    problem = Problem(("a",), {"a": w}, G(F(ap("a@2"))))
    out = engine.solve(problem, gf_nba("a@2"), alpha=1, limits=Limits())
    assert out.plan is None
    assert out.stats["fair_states"] == 0


def test_timeout_is_a_resource_limit():
    w = line_wts(30)
    robots = tuple(f"r{i}" for i in range(6))
    problem = Problem(robots, {r: w for r in robots}, G(F(ap("r0@30"))))
    limits = Limits(timeout=0.0)
    with pytest.raises(ResourceLimit):
        engine.solve(problem, gf_nba("r0@30"), alpha=1, limits=limits)


def test_memory_limit_is_a_resource_limit():
    w = line_wts(5)
    problem = Problem(("a",), {"a": w}, G(F(ap("a@5"))))
    with pytest.raises(ResourceLimit):
        engine.solve(problem, gf_nba("a@5"), alpha=1, limits=Limits(max_memory=1))


# -- encoding -----------------------------------------------------------------------

def test_bits_for():
    assert [bits_for(n) for n in (1, 2, 3, 4, 5, 8, 9, 100)] == [0, 1, 2, 2, 3, 3, 4, 7]


@pytest.mark.parametrize("backend", BACKENDS)
def test_encoding_round_trip_and_domain(backend):
    w5 = line_wts(5)
    w1 = WTS(("x",), "x", (("x", "x", 1),))
    problem = Problem(("a", "b"), {"a": w5, "b": w1}, G(F(ap("a@3"))))
    nba = gf_nba("a@3")
    be = make_backend(backend)
    enc = Encoding.build(problem, nba, be.bdd)
    for q in range(1, 6):
        for k in nba.states:
            u = enc.state((q, "x"), k)
            a = be.bdd.pick(u, care_vars=set(enc.bits(CUR)))
            assert enc.decode(a) == ((q, "x"), k)
    dom = enc.domain(enc.robot_vars["a"])
    assert be.bdd.count(dom, nvars=3) == 5
    # bits are interleaved current / next / frozen
    levels = [be.bdd.level_of_var(b) for b in
              (enc.robot_vars["a"].copies[CUR][0], enc.robot_vars["a"].copies[NXT][0],
               enc.robot_vars["a"].copies[FRZ][0])]
    assert levels == [levels[0], levels[0] + 1, levels[0] + 2]


def test_robot_order_keeps_conjunct_partners_adjacent():
    w = line_wts(2)
    task = G(F(ap("a@1") & ap("c@1"))) & G(F(ap("b@2") & ap("d@2")))
    problem = Problem(("a", "b", "c", "d"), {r: w for r in "abcd"}, task)
    order = robot_order(problem)
    assert abs(order.index("a") - order.index("c")) == 1
    assert abs(order.index("b") - order.index("d")) == 1


@pytest.mark.parametrize("cluster_nodes", [0, 10**6])
def test_clustering_does_not_change_the_optimum(cluster_nodes):
    w = line_wts(4, cost=1.5, stay=1)
    problem = Problem(("a", "b", "c"), {r: w for r in "abc"}, G(F(ap("b@4"))))
    nba = gf_nba("b@4")
    expected = reference_optimum(problem, nba, 1)
    out = engine.solve(problem, nba, alpha=1, limits=Limits(),
                       cluster_nodes=cluster_nodes)
    check_plan(problem, nba, out.plan, 1, expected)
    assert out.stats["clusters"] == (3 if cluster_nodes == 0 else 1)


def test_negative_alpha_is_refused():
    w = line_wts(2)
    problem = Problem(("a",), {"a": w}, G(F(ap("a@2"))))
    with pytest.raises(ValueError):
        engine.solve(problem, gf_nba("a@2"), alpha=-1, limits=Limits())


@pytest.mark.parametrize("flags, code", [
    ([], 0), (["--backend", "autoref", "--reorder"], 0),
    (["--timeout", "1e-9"], 3), (["--max-memory", "1K"], 3)])
def test_cli_engine_flags(tmp_path, flags, code):
    from ltlsym.running.cli import main

    spec = tmp_path / "line.yaml"
    spec.write_text("workspace:\n  regions: [a, b, c]\n  edges: [[a, b], [b, c]]\n"
                    "robots:\n  r: {start: a}\ntask: G F r@c\n")
    args = ["plan", str(spec), "--no-prune", "--engine", "symbolic", *flags]
    assert main(args) == code


def test_a_cycle_the_automaton_needs_two_turns_of_is_one_turn_for_the_robots():
    """``G F a@1 & G F a@2`` as a counter automaton (wait for 1, then for 2):
    the robot's cycle 1 <-> 2 costs 2 per turn; the counter reads it in one
    turn only when entered at the right level, and the plan is the team's
    two-step cycle, whatever the automaton."""
    w = line_wts(2, stay=None)
    problem = Problem(("a",), {"a": w}, G(F(ap("a@1"))) & G(F(ap("a@2"))))
    one, two = Guard((Cube(frozenset({"a@1"})),)), Guard((Cube(frozenset({"a@2"})),))
    other1, other2 = (Guard((Cube(neg=frozenset({"a@1"})),)),
                      Guard((Cube(neg=frozenset({"a@2"})),)))
    nba = NBA(("a@1", "a@2"), 3, frozenset({0}), frozenset({2}),
              (Edge(0, one, 1), Edge(0, other1, 0), Edge(1, two, 2),
               Edge(1, other2, 1), Edge(2, one, 1), Edge(2, other1, 0)))
    out = engine.solve(problem, nba, alpha=1, limits=Limits())
    check_plan(problem, nba, out.plan, 1, 2)
    assert len(out.plan.suffix) == 2
