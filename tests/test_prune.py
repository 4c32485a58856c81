"""Pruning (Algorithm 1 of the paper): propositions of phi, the initial reduced
wTSs, the growth loop, and the pruned planner against the full one (Prop. 4.4,
Remark 4.5 read the right way: pruned cost >= full cost)."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from problems import problems
from profiles import examples

from ltlsym import prune as P
from ltlsym.engines import engine_module, engine_names
from ltlsym.limits import Limits
from ltlsym.ltl.nnf import nnf
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.model.builders import graph_wts, grid_wts
from ltlsym.model.wts import Group, Problem

ROOT = Path(__file__).resolve().parent.parent


def engine():
    """The explicit engine, the baseline of these tests."""
    return engine_module("explicit")


def target(f):
    """What the engines search for ``f``: the split objective of the API."""
    from ltlsym.objective import objective

    return objective(f)


def check_plan(problem: Problem, plan, alpha) -> float:
    """Independent check against ``problem`` (the full model): every step a move
    of every robot, phi on the lasso, costs adding up. Returns the cost."""
    run = list(plan.prefix) + list(plan.suffix)
    assert run[0] == problem.initial
    steps = [problem.joint_cost(a, b) for a, b in zip(run, run[1:], strict=False)]
    steps.append(problem.joint_cost(plan.suffix[-1], plan.suffix[0]))
    assert all(c is not None for c in steps), "a step that is not a move"
    k = len(plan.prefix)
    assert math.isclose(sum(steps[:k]), plan.prefix_cost, abs_tol=1e-9)
    assert math.isclose(sum(steps[k:]), plan.suffix_cost, abs_tol=1e-9)
    word = [problem.letter(j) for j in run]
    assert holds(problem.formula, word[:k], word[k:])
    return plan.cost(alpha)


def f(text):
    return nnf(parse(text))


# --- propositions of phi ----------------------------------------------------


def test_literals_by_polarity_in_first_occurrence_order():
    lits = P.literals(f("G F r@3 & (!r@5 U r@4) & G !(r@3 & g@2) & F g@2"))
    assert lits.positive == ("r@3", "r@4", "g@2")
    assert lits.negative == ("r@5", "r@3", "g@2")


@pytest.mark.parametrize("text, never", [
    ("G !r@2", ("r@2",)),
    ("G (!r@2 & F r@3) & G F r@4", ("r@2",)),
    ("G (r@1 -> F r@3) & G !g@5 & G !r@6", ("g@5", "r@6")),
    ("G (!r@2 | !r@3)", ()),             # only one of them at a time
    ("F G !r@2", ()),                    # not from the start
    ("X G !r@2", ()),                    # not at position 0
    ("!r@2 U r@3", ()),
    ("G !r@2 | G !r@3", ()),             # either, not both
    ("G !r@2 | G (!r@2 & F r@3)", ("r@2",)),
    ("G (F r@1 & G !r@2)", ("r@2",)),
    ("!F r@2", ("r@2",)),
    ("!(r@3 U r@2) & !F r@3", ("r@3",)),
])
def test_never_visit_only_takes_global_avoidance(text, never):
    assert P.never_visit(f(text)) == never


def test_requirement_options_choose_one_disjunct():
    opts = P.requirement_options(f("G F r@1 & (G F (r@2 & g@2) | G F (r@3 & g@3))"))
    assert opts == [frozenset({"r@1", "r@2", "g@2"}), frozenset({"r@1", "r@3", "g@3"})]
    # a negated proposition is never required
    assert P.requirement_options(f("!r@1 | !r@2")) == [frozenset()]
    # minimal sets only: (a | a & b) needs just a
    assert P.requirement_options(f("F r@1 | F (r@1 & r@2)")) == [frozenset({"r@1"})]


def test_requirement_options_are_capped_by_the_union():
    text = " & ".join(f"(F r@{2 * k} | F r@{2 * k + 1})" for k in range(8))
    opts = P.requirement_options(f(text), cap=16)
    assert opts == [frozenset(f"r@{k}" for k in range(16))]


# --- shortest paths and initial domains --------------------------------------


def line(n, start=1, **kw):
    """Regions 1..n on a line (undirected unless ``directed``)."""
    return graph_wts(list(range(1, n + 1)), [[k, k + 1] for k in range(1, n)],
                     start, **kw)


def test_shortest_path_prefers_kept_regions_among_equal_costs():
    # a 3x3 grid: 1 -> 9 has six shortest paths; with 4 and 7 kept the one
    # through them wins
    w = grid_wts(3, 3, 1)
    path, cost = P.shortest_path(w, {1: 0}, frozenset({9}), kept=frozenset({4, 7}))
    assert cost == 4 and path == [1, 4, 7, 8, 9]
    # avoided regions are never entered
    path, _ = P.shortest_path(w, {1: 0}, frozenset({9}), avoid=frozenset({4, 5}))
    assert path == [1, 2, 3, 6, 9]
    assert P.shortest_path(w, {1: 0}, frozenset({9}),
                           avoid=frozenset({2, 4, 5})) is None


def reference_path(wts, sources, targets, avoid=frozenset(), kept=frozenset()):
    """The pure-Python Dijkstra on ``(cost, new regions, region index)`` that
    pruning used per pair of targets, kept as it was: the reference."""
    import heapq
    import itertools

    index = wts.index
    heap, tick, parent = [], itertools.count(), {}
    for q, c in sources.items():
        key = (c, 0 if q in kept else 1, index[q])
        heapq.heappush(heap, (key, next(tick), q, None))
    while heap:
        key, _, q, prev = heapq.heappop(heap)
        if q in parent:
            continue
        parent[q] = prev
        if q in targets:
            path = [q]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            return path[::-1], key[0]
        for q2, c in wts.post(q):
            if q2 in parent or q2 in avoid:
                continue
            nkey = (key[0] + c, key[1] + (0 if q2 in kept else 1), index[q2])
            heapq.heappush(heap, (nkey, next(tick), q2, q))
    return None


COSTS = {"unit": st.just(1), "small integers": st.integers(1, 3),
         "tenths": st.sampled_from([0.1, 0.2, 0.3, 0.7, 1.0]),  # 0.1 + 0.2 != 0.3
         "reals": st.floats(0.01, 100, allow_nan=False),
         "with zeros": st.sampled_from([0, 0, 1, 2, 0.5]),
         "absorbed": st.sampled_from([1e17, 1.0, 3.0])}  # 1e17 + 1 == 1e17


@st.composite
def path_queries(draw):
    """A random weighted graph (directed or not), sources with initial costs,
    targets, avoided and kept regions."""
    n = draw(st.integers(1, 14))
    directed = draw(st.booleans())
    cost = COSTS[draw(st.sampled_from(sorted(COSTS)))]
    pairs = draw(st.sets(st.tuples(st.integers(1, n), st.integers(1, n)),
                         max_size=4 * n))
    seen, edges = set(), []
    for a, b in sorted(pairs):
        key = (a, b) if directed else tuple(sorted((a, b)))
        if key not in seen:
            seen.add(key)
            edges.append([a, b, draw(cost)])
    w = graph_wts(list(range(1, n + 1)), edges, 1, directed=directed,
                  stay=draw(st.booleans()))
    regions = st.integers(1, n)
    if draw(st.booleans()):
        sources = {draw(regions): 0}
    else:
        sources = draw(st.dictionaries(regions, st.sampled_from([0, 1, 0.3, 2.5]),
                                       min_size=1, max_size=3))
    targets = frozenset(draw(st.sets(regions, min_size=1, max_size=3)))
    avoid = frozenset(draw(st.sets(regions, max_size=3)))
    kept = frozenset(draw(st.sets(regions, max_size=n)))
    return w, sources, targets, avoid, kept


@settings(max_examples=examples(300))
@given(path_queries())
def test_shortest_paths_equal_the_reference_dijkstra(query):
    """scipy's costs with the tie rule resolved afterwards give the reference's
    path and cost exactly: ties, float sums, zero costs, several sources."""
    w, sources, targets, avoid, kept = query
    want = reference_path(w, sources, targets, avoid, kept)
    small = P.SMALL_GRAPH
    try:
        for P.SMALL_GRAPH in (small, 0):  # walked in Python, then in arrays
            got = P.shortest_path(w, sources, targets, avoid, kept)
            assert (got is None) == (want is None)
            if got is not None:
                assert got[0] == want[0]
                assert got[1] == want[1]
    finally:
        P.SMALL_GRAPH = small


def test_shortest_paths_share_one_graph_per_workspace():
    from ltlsym.model.builders import with_initial

    w = grid_wts(6, 6, 1)
    robots = [with_initial(w, q) for q in (1, 6, 31)]
    assert len({id(P.graph_of(r)) for r in robots}) == 1
    for r in robots:
        for t in (1, 18, 36):
            query = ({r.initial: 0}, frozenset({t}), frozenset(), frozenset({8}))
            assert P.shortest_path(r, *query) == reference_path(r, *query)


@settings(max_examples=examples(60))
@given(problems(max_product=400), st.randoms(use_true_random=False))
def test_restrictions_equal_the_models(problem, rnd):
    """Pruning's restriction is ``Problem.restrict``: the same regions, moves
    (in order), labels and start."""
    domains = {r: [w.initial] + [q for q in w.regions if rnd.random() < 0.5]
               for r, w in problem.wts.items()}
    fast, slow = P.restrict(problem, domains), problem.restrict(domains)
    for r in problem.robots:
        a, b = fast.wts[r], slow.wts[r]
        assert (a.regions, a.initial, a.moves, dict(a.labels)) == \
            (b.regions, b.initial, b.moves, dict(b.labels))
    assert fast.formula == slow.formula and fast.robots == slow.robots


def test_paper_example_sets_of_section_4b():
    # formula (2) of the paper on a line, robot 1 starting at 1
    task = parse("G F r@12 & G F r@3 & G !r@10 & (!r@3 U r@5) & G F g@9")
    w = line(18)
    prob = Problem(("r", "g"), {"r": w, "g": line(18, start=9)}, task,
                   (Group(("r", "g"), (17, 16)),))
    props = P.robot_props(prob)["r"]
    assert props.targets == tuple(frozenset({q}) for q in (1, 12, 3, 5, 17, 16))
    assert props.negative == frozenset({3, 10})
    assert props.avoid == frozenset({10})
    # 10 can never be visited, so 12 and beyond are unreachable: skipped
    assert P.initial_domain(w, props, "given") == [1, 2, 3, 4, 5]


def test_directed_cycle_is_closed_when_missing():
    # one-way ring 1 -> 2 -> 3 -> 4 -> 1: the chain 1, 2, 3 has no cycle, so
    # 3 is joined back to 2 (through 4 and 1)
    ring = [[1, 2], [2, 3], [3, 4], [4, 1]]
    props = P.RobotProps((frozenset({1}), frozenset({2}), frozenset({3})),
                         frozenset(), frozenset())
    w = graph_wts([1, 2, 3, 4], ring, 1, directed=True, stay=False)
    assert P.initial_domain(w, props, "given") == [1, 2, 3, 4]
    # with a (costly) shortcut 3 -> 1 the kept regions already cycle
    w = graph_wts([1, 2, 3, 4], ring + [[3, 1, 5]], 1, directed=True, stay=False)
    assert P.initial_domain(w, props, "given") == [1, 2, 3]
    assert P._cycle_within(w, 3, 2, frozenset({1, 2, 3}))


def test_labels_all_or_nearest():
    w = line(7, start=4, labels={1: "dock", 7: "dock", 5: "dock"})
    prob = Problem(("r",), {"r": w}, parse("G F r@dock"))
    every = P.robot_props(prob, labels="all")["r"]
    assert every.targets == tuple(frozenset({q}) for q in (4, 1, 5, 7))
    nearest = P.robot_props(prob, labels="nearest")["r"]
    assert nearest.targets == (frozenset({4}), frozenset({1, 5, 7}))
    assert P.initial_domain(w, nearest, "given") == [4, 5]
    assert sorted(P.initial_domain(w, every, "given")) == list(range(1, 8))


@settings(max_examples=examples(40))
@given(problems(max_product=400))
def test_min_order_is_never_larger_than_given_order(problem):
    for r, props in P.robot_props(problem).items():
        w = problem.wts[r]
        given_order = P.initial_domain(w, props, "given")
        best = P.initial_domain(w, props, "min")
        assert len(best) <= len(given_order)
        for dom in (given_order, best):
            assert dom[0] == w.initial and len(set(dom)) == len(dom)
            assert set(dom) <= set(w.regions)


# --- the growth loop (against abstract emptiness oracles) --------------------


@settings(max_examples=examples(40))
@given(problems(max_product=400), st.sampled_from(P.CHOICES), st.integers(0, 5))
def test_growth_adds_one_touching_region_until_full(problem, choice, seed):
    r = problem.robots[0]
    w = problem.wts[r]
    props = P.robot_props(problem)[r]
    dom = P.initial_domain(w, props)
    g = P.Growth(w, list(dom), P.seed_set(dom, props.negative))
    rng = random.Random(seed)
    for _ in range(len(w) + 1):
        before = set(g.domain)
        q = g.grow(choice, rng)
        if q is None:
            break
        assert q not in before and set(g.domain) == before | {q}
        assert any(p in before for p in P.neighbours(w, q))
    assert g.exhausted and set(g.domain) == set(w.regions)
    assert len(g.domain) == len(w)
    assert g.grow(choice, rng) is None


def reference_growth(w, domain, seeds, rule, rng):
    """Lines 9-15 of Algorithm 1 written directly: full hop distances per seed,
    the candidates recomputed over every region at each step."""
    dist = {s: P.hop_distances(w, s) for s in seeds}
    component = set().union(*dist.values())
    kept, k, n = set(domain), 0, 1
    while len(kept) < len(w):
        if component <= kept:
            yield None
            return
        while True:
            d = dist[seeds[k]]
            cands = sorted((q for q, h in d.items() if h <= n and q not in kept
                            and any(p in kept for p in P.neighbours(w, q))),
                           key=lambda q: (d[q], w.index[q]))
            k += 1
            if k >= len(seeds):
                k, n = 0, n + 1
            if cands:
                q = P.choose(rule, w, cands, kept, rng)
                kept.add(q)
                yield q
                break


@settings(max_examples=examples(60))
@given(problems(max_product=400), st.sampled_from(P.CHOICES), st.integers(0, 5))
def test_growth_takes_the_steps_of_the_direct_algorithm(problem, choice, seed):
    r = problem.robots[0]
    w = problem.wts[r]
    props = P.robot_props(problem)[r]
    dom = P.initial_domain(w, props)
    seeds = P.seed_set(dom, props.negative)
    g = P.Growth(w, list(dom), seeds)
    fast_rng, ref_rng = random.Random(seed), random.Random(seed)
    expected = list(reference_growth(w, dom, seeds, choice, ref_rng))
    got = [g.grow(choice, fast_rng) for _ in expected]
    assert got == expected
    if expected[-1:] == [None]:
        assert g.exhausted


def test_growth_on_a_large_grid_looks_only_at_the_balls_it_needs(monkeypatch):
    w = grid_wts(300, 300, 1)
    calls = []
    real = P.neighbours
    monkeypatch.setattr(P, "neighbours", lambda w, q: calls.append(q) or real(w, q))
    g = P.Growth(w, [1, 2, 3], [1, 2, 3])
    picks = [g.grow("lowest_degree", random.Random(0)) for _ in range(3)]
    assert set(picks) <= {4, 301, 302, 303, 304}
    assert len(set(calls)) < 30  # not one BFS over the 90,000 regions


def test_choice_rules_pick_by_degree_and_weight():
    # a star centre 1 with leaves 2, 3 and a path 1 - 4 - 5 - 6
    w = graph_wts([1, 2, 3, 4, 5, 6],
                  [[1, 2, 3], [1, 3, 1], [1, 4, 2], [4, 5], [5, 6], [4, 6]], 1)
    rng = random.Random(0)
    cands = [2, 3, 4]
    assert P.choose("lowest_degree", w, cands, {1}, rng) == 2
    assert P.choose("highest_degree", w, cands, {1}, rng) == 4
    # adding 3 brings 1->3, 3->1 (cost 1 each) and its stay move (cost 1)
    assert P.choose("least_weight", w, cands, {1}, rng) == 3
    picks = {P.choose("random", w, cands, {1}, random.Random(s)) for s in range(20)}
    assert picks == set(cands)
    with pytest.raises(ValueError):
        P.choose("no such rule", w, cands, {1}, rng)


def test_seed_set_lines_1_to_5():
    assert P.seed_set([1, 2, 3, 4], frozenset({3, 9})) == [3]
    assert P.seed_set([1, 2, 3, 4], frozenset({9})) == [1, 2, 3, 4]


def test_loop_advances_k_then_n():
    # seeds 1 and 9 at the two ends of a line 1..9, kept {1, 2, 8, 9}
    w = line(9)
    g = P.Growth(w, [1, 2, 8, 9], [1, 9])
    rng = random.Random(0)
    # k=1, n=1: 1's 1-hop ball is kept: skip to k=2 (seed 9): also kept, so
    # n=2: the 2-hop ball of 1 gives 3; then k=2, n=2: 7
    assert [g.grow("lowest_degree", rng) for _ in range(2)] == [3, 7]
    assert (g.k, g.n) == (0, 3)


def test_growth_stops_as_soon_as_the_oracle_says_non_empty():
    w = grid_wts(4, 4, 1)
    prob = Problem(("r",), {"r": w}, parse("G F r@4"))
    seen = []

    def oracle(reduced):
        regions = set(reduced.wts["r"].regions)
        seen.append(len(regions))
        return 11 in regions, None

    red = P.grow_domains(prob, None, oracle)
    assert red.nonempty and 11 in red.domains["r"]
    assert red.initial_sizes == {"r": 4} and red.iterations == len(seen) - 1
    assert seen == list(range(4, 4 + len(seen)))


def test_growth_ends_full_when_the_oracle_never_agrees():
    prob = Problem(("r", "g"), {"r": grid_wts(3, 3, 1), "g": line(5, start=3)},
                   parse("G F r@9 & G F g@5"))
    red = P.grow_domains(prob, None, lambda reduced: (False, None))
    assert not red.nonempty
    assert {r: sorted(d) for r, d in red.domains.items()} == {
        "r": list(range(1, 10)), "g": list(range(1, 6))}


# --- emptiness and the pruned planner -----------------------------------------


@pytest.mark.parametrize("name", engine_names(exact=True))
def test_engine_nonempty_on_small_cases(name):
    eng = engine_module(name)
    w = line(4, stay=False)
    for text, expected in [("G F r@4", True), ("G F r@4 & G !r@3", False),
                           ("G F (r@1 & X r@1)", False), ("F G r@2", False),
                           ("G F r@1 & G F r@2", True)]:
        prob = Problem(("r",), {"r": w}, parse(text))
        nonempty, reachable = eng.nonempty(prob, target(prob.formula),
                                           limits=Limits())
        assert nonempty is expected, text
        assert reachable >= 1


@pytest.fixture(scope="module")
def paper():
    from ltlsym.model.spec import load_spec

    problem = load_spec(ROOT / "specs" / "paper.yaml")
    return problem, target(problem.formula)


def test_paper_case_study_is_no_larger_than_the_paper(paper):
    problem, obj = paper
    eng = engine()
    out = P.solve_pruned(problem, obj, eng, alpha=1, limits=Limits())
    st = out.stats
    assert st["reduced_product_states"] <= 2268
    assert st["reduced_product_states"] == math.prod(
        st["reduced_regions"].values()) * obj.nba.num_states
    assert set(st["reduced_regions"]) == {"r", "g", "b"}
    assert st["prune_iterations"] == 0
    assert "product_states" not in st
    assert out.plan is not None
    cost = check_plan(problem, out.plan, 1)
    full = eng.solve(problem, obj, alpha=1, limits=Limits())
    assert cost >= full.plan.cost(1) - 1e-9
    # choosing one meeting region is never larger than taking all (the paper's)
    sizes = {d: math.prod(map(len, P.initial_domains(problem, disjuncts=d)[0].values()))
             for d in P.DISJUNCTS}
    assert sizes["choose"] <= sizes["all"]


def test_unknown_options_are_refused(paper):
    problem, nba = paper
    for bad in ({"choice": "x"}, {"order": "x"}, {"labels": "x"},
                {"disjuncts": "x"}):
        with pytest.raises(ValueError):
            P.solve_pruned(problem, nba, engine(), alpha=1, limits=Limits(), **bad)


@settings(max_examples=examples(80))
@given(problems(max_product=500), st.sampled_from(P.CHOICES),
       st.sampled_from(P.ORDERS), st.sampled_from(P.DISJUNCTS))
def test_pruned_planner_agrees_with_the_full_one(problem, choice, order, disjuncts):
    """Prop. 4.4: a plan iff the full model has one; the plan is one of the full
    model; and its cost is >= the full optimum (Remark 4.5, corrected)."""
    eng = engine()
    nba = target(problem.formula)
    alpha = problem.alpha
    full = eng.solve(problem, nba, alpha=alpha, limits=Limits())
    out = P.solve_pruned(problem, nba, eng, alpha=alpha, limits=Limits(),
                         choice=choice, order=order, disjuncts=disjuncts, seed=1)
    assert (out.plan is None) == (full.plan is None)
    sizes = out.stats["reduced_regions"]
    assert all(1 <= sizes[r] <= len(problem.wts[r]) for r in problem.robots)
    if full.plan is None:
        assert sizes == {r: len(problem.wts[r]) for r in problem.robots}
        return
    cost = check_plan(problem, out.plan, alpha)
    assert cost >= full.plan.cost(alpha) - 1e-9 * max(1, abs(cost))


def test_full_check_cuts_an_empty_loop_short():
    # r2 can never reach 9 (walled off), so the team never meets there
    w1, w2 = grid_wts(3, 3, 1), grid_wts(3, 3, 1, obstacles=[6, 8])
    prob = Problem(("r1", "r2"), {"r1": w1, "r2": w2},
                   parse("G F (r1@9 & r2@9) & G F r1@5"))
    nba = target(prob.formula)
    outs = [P.solve_pruned(prob, nba, engine(), alpha=1, limits=Limits(),
                           full_check=check) for check in (True, False)]
    for out in outs:
        assert out.plan is None
        assert out.stats["reduced_regions"] == {"r1": 9, "r2": 7}
    assert outs[0].stats["prune_full_check"] == "empty"
    assert outs[0].stats["prune_iterations"] == 1
    assert outs[1].stats["prune_full_check"] is None
    assert outs[1].stats["prune_iterations"] > 1


@settings(max_examples=examples(15))
@given(problems(max_product=300), st.booleans())
def test_both_engines_give_the_same_reduction(problem, full_check):
    """The two engines' ``nonempty`` agree, so Algorithm 1 takes the same steps
    with either; their final lassos are optima over the same model: equal costs."""
    nba = target(problem.formula)
    outs = [P.solve_pruned(problem, nba, engine_module(name),
                           alpha=problem.alpha, limits=Limits(),
                           full_check=full_check)
            for name in engine_names(exact=True)]
    a = outs[0].stats
    for b in (o.stats for o in outs[1:]):  # every registered engine alike
        assert a["reduced_regions"] == b["reduced_regions"]
        assert a["prune_iterations"] == b["prune_iterations"]
        assert a["prune_full_check"] == b["prune_full_check"]
    costs = [None if o.plan is None else o.plan.cost(problem.alpha) for o in outs]
    if None in costs:
        assert costs == [None] * len(outs)
    else:
        assert all(math.isclose(costs[0], c, rel_tol=1e-9, abs_tol=1e-9)
                   for c in costs[1:])


def test_a_disagreeing_engine_is_an_internal_error(paper):
    """``nonempty`` says non-empty, ``solve`` finds nothing: raised, not hidden."""
    from types import SimpleNamespace

    from ltlsym.plan import Outcome

    problem, nba = paper
    liar = SimpleNamespace(__name__="liar",
                           nonempty=lambda *a, **k: (True, None),
                           solve=lambda *a, **k: Outcome(None, {}))
    with pytest.raises(P.EngineDisagreement, match="liar: nonempty"):
        P.solve_pruned(problem, nba, liar, alpha=1, limits=Limits())
    assert issubclass(P.EngineDisagreement, AssertionError)
