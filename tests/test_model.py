"""wTS, workspace builders, Problem, phi_com and the random-problem generator."""

import math
import random

import pytest
from hypothesis import given, settings
from problems import problems, random_problem, tiny_problem, tiny_problems
from profiles import examples

from ltlsym.errors import SpecErrors
from ltlsym.ltl.parser import parse
from ltlsym.ltl.syntax import F, G, ap
from ltlsym.model import WTS, Group, Problem, graph_wts, grid_wts, phi_com, split_ap
from ltlsym.model.builders import grid_cell, grid_region
from ltlsym.model.spec import problem_from_dict, problem_to_dict, validate_problem


def posts(w: WTS, q) -> set:
    return {d for d, _ in w.post(q)}


# ---------------------------------------------------------------- grid builder


def test_grid_regions_row_major_and_obstacles_are_not_regions():
    w = grid_wts(5, 5, 1, obstacles=[7, 8, 12])
    assert w.regions == tuple(q for q in range(1, 26) if q not in (7, 8, 12))
    assert len(w) == 22
    assert all(7 not in (s, d) for s, d, _ in w.moves)
    assert w.layout == {"kind": "grid", "rows": 5, "cols": 5,
                        "obstacles": (7, 8, 12), "moves": 4}
    assert grid_region(5, 2, 2) == 13 and grid_cell(5, 13) == (2, 2)


def test_grid_four_neighbour_adjacency_with_stay():
    w = grid_wts(5, 5, 1, obstacles=[7, 8, 12])
    assert posts(w, 1) == {1, 2, 6}
    assert posts(w, 13) == {13, 14, 18}          # 8 and 12 are obstacles
    assert posts(w, 6) == {1, 6, 11}             # 7 is an obstacle
    assert posts(w, 25) == {20, 24, 25}
    assert {s for s, _ in w.pre(13)} == {13, 14, 18}
    assert w.cost(1, 2) == 1 and w.cost(1, 1) == 1 and w.cost(1, 7) is None
    # undirected: every move has its reverse
    assert all(w.cost(d, s) == c for s, d, c in w.moves)


def test_grid_without_stay_and_with_custom_costs():
    w = grid_wts(2, 3, 5, move_cost=3, stay=False)
    assert posts(w, 5) == {2, 4, 6}
    assert w.cost(5, 5) is None
    assert all(c == 3 for _, _, c in w.moves)
    w0 = grid_wts(2, 3, 5, move_cost=3, stay_cost=0)
    assert w0.cost(5, 5) == 0 and w0.cost(5, 4) == 3


def test_grid_eight_neighbour_euclidean_costs():
    w = grid_wts(3, 3, 5, moves=8, move_cost="euclidean")
    assert posts(w, 5) == set(range(1, 10))
    assert w.cost(5, 1) == pytest.approx(math.sqrt(2))
    assert w.cost(5, 2) == 1
    assert w.cost(5, 5) == 1                     # euclidean stay cost default: 1
    w2 = grid_wts(3, 3, 5, moves=8, move_cost=2)
    assert w2.cost(5, 1) == 2 and w2.cost(5, 5) == 2   # numbers: diagonal = move


def test_grid_diagonal_does_not_cut_obstacle_corners():
    # 1 2 3 / 4 5 6 / 7 8 9 with 2 blocked: 5 -> 1 and 5 -> 3 pass cell 2
    w = grid_wts(3, 3, 5, moves=8, obstacles=[2])
    assert posts(w, 5) == {4, 5, 6, 7, 8, 9}
    assert posts(w, 4) == {1, 4, 5, 7, 8}        # 4 -> 1 orthogonal is fine
    assert 3 not in posts(w, 4)                  # not adjacent at all
    # one free orthogonal cell is not enough: 5 -> 9 passes 6 (blocked) and 8
    w = grid_wts(3, 3, 5, moves=8, obstacles=[6])
    assert 9 not in posts(w, 5) and 7 in posts(w, 5)


def test_grid_labels_and_places():
    w = grid_wts(2, 2, 1, labels={4: ["dock", "goal"], 2: "base"})
    assert w.places(4) == {"4", "dock", "goal"}
    assert w.places(2) == {"2", "base"}
    assert w.regions_of("dock") == {4} and w.regions_of("3") == {3}
    assert w.regions_of("nowhere") == frozenset()


@pytest.mark.parametrize("kwargs", [
    {"start": 7, "obstacles": [7]},             # start on an obstacle
    {"start": 0},                               # outside the grid
    {"start": 1, "move_cost": -1},
    {"start": 1, "stay_cost": -0.5},
    {"start": 1, "moves": 6},
    {"start": 1, "obstacles": [26]},
    {"start": 1, "labels": {7: ["x"]}, "obstacles": [7]},
])
def test_grid_refuses_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        grid_wts(5, 5, **kwargs)


# ---------------------------------------------------------------- graph builder


def test_graph_undirected_costs_and_stays():
    w = graph_wts(["a", "b", "c"], [["a", "b"], ["b", "c", 2.5]], "a", move_cost=2)
    assert w.cost("a", "b") == w.cost("b", "a") == 2
    assert w.cost("c", "b") == 2.5
    assert w.cost("a", "c") is None
    assert w.cost("c", "c") == 2                 # stay cost default: move cost
    assert w.layout == {"kind": "graph", "coords": None}


def test_graph_directed_self_loop_overrides_stay_cost():
    w = graph_wts([1, 2, 3], [[1, 2], [2, 3, 4], [3, 3, 0]], 1, directed=True,
                  stay_cost=5, coords={1: [0, 0], 2: [1, 0], 3: [2, 0]})
    assert posts(w, 1) == {1, 2} and posts(w, 3) == {3}
    assert w.cost(2, 1) is None
    assert w.cost(3, 3) == 0 and w.cost(1, 1) == 5
    assert w.layout["coords"][2] == (1, 0)
    w = graph_wts([1, 2], [[1, 2]], 1, stay=False)
    assert w.cost(1, 1) is None and w.cost(2, 1) == 1


@pytest.mark.parametrize("regions, edges, start", [
    ([1, 2], [[1, 3]], 1),                      # unknown region
    ([1, 2], [[1, 2], [2, 1]], 1),              # duplicate undirected edge
    ([1, 1], [], 1),                            # duplicate region
    ([1, 2], [], 3),                            # start not a region
    ([1, 2], [[1, 2, -1]], 1),                  # negative cost
    ([1, 2], [[1]], 1),                         # malformed edge
])
def test_graph_refuses_bad_arguments(regions, edges, start):
    with pytest.raises(ValueError):
        graph_wts(regions, edges, start)


def test_wts_restrict_keeps_initial_and_moves_inside():
    w = grid_wts(3, 3, 1)
    sub = w.restrict({1, 2, 5})
    assert sub.regions == (1, 2, 5)
    assert posts(sub, 2) == {1, 2, 5} and posts(sub, 5) == {2, 5}
    with pytest.raises(ValueError):
        w.restrict({2, 5})


# ---------------------------------------------------------------- problem, phi_com


def paper_like() -> Problem:
    w = {r: grid_wts(5, 5, s, obstacles=[7, 8, 12]) for r, s in
         (("r", 1), ("g", 5), ("b", 21))}
    task = parse("G F (r@13 & g@14) & G F b@15")
    return Problem(("r", "g", "b"), w, task, (Group(("r", "g", "b"), (17, 19)),))


def test_phi_com_is_the_paper_formula_and_round_trips():
    groups = (Group(("r", "g", "b"), (17, 19)), Group(("b", "y"), ("dock",)))
    f = phi_com(groups)
    assert str(f) == ("(G F (r@17 & g@17 & b@17) | G F (r@19 & g@19 & b@19))"
                      " & G F (b@dock & y@dock)")
    assert parse(str(f)) is f
    assert phi_com(()) is parse("true")
    assert phi_com([Group(("a",), (3,))]) is G(F(ap("a@3")))


def test_problem_formula_letters_and_costs():
    p = paper_like()
    assert p.formula is parse(
        "G F (r@13 & g@14) & G F b@15 & (G F (r@17 & g@17 & b@17)"
        " | G F (r@19 & g@19 & b@19))")
    assert p.initial == (1, 5, 21)
    assert p.nominal_regions == 22 ** 3
    assert p.letter((13, 14, 19)) == {"r@13", "g@14", "b@19"}
    assert p.letter((17, 17, 17)) == {"r@17", "g@17", "b@17"}
    assert p.letter((1, 5, 21)) == frozenset()
    assert p.joint_cost((1, 5, 21), (2, 5, 16)) == 3
    assert p.joint_cost((1, 5, 21), (3, 5, 21)) is None
    assert p.ap_regions("g@14") == ("g", frozenset({14}))
    assert split_ap("uav1@dock") == ("uav1", "dock")
    with pytest.raises(ValueError):
        split_ap("plain")


def test_validate_problem_built_in_code():
    p = paper_like()
    validate_problem(p)
    bad = Problem(p.robots, p.wts, parse("G F r@7 & F x@1"),
                  (Group(("r", "g"), (17,)),))
    with pytest.raises(SpecErrors) as info:
        validate_problem(bad)
    assert [e.path for e in info.value.errors] == ["groups", "task", "task"]


def test_problem_restrict_reduces_named_robots_only():
    p = paper_like()
    q = p.restrict({"r": {1, 2, 3}})
    assert len(q.wts["r"]) == 3 and q.wts["g"] is p.wts["g"]
    assert q.formula is p.formula and q.groups == p.groups


# ---------------------------------------------------------------- random problems


def test_random_problems_are_deterministic_and_small():
    for seed in range(40):
        a, b = random_problem(random.Random(seed)), random_problem(random.Random(seed))
        assert a.formula is b.formula and a.robots == b.robots and a.alpha == b.alpha
        assert all(a.wts[r].moves == b.wts[r].moves for r in a.robots)
        assert a.nominal_regions <= 2000
        assert 1 <= len(a.robots) <= 4
        t = tiny_problem(random.Random(seed))
        assert t.nominal_regions <= 60


def test_random_problems_cover_the_families():
    seen = {"directed": False, "groups": False, "labels": False, "floats": False,
            "grid": False, "named": False, "no_stay": False}
    for seed in range(200):
        p = random_problem(random.Random(seed))
        ws = [p.wts[r] for r in p.robots]
        seen["groups"] |= bool(p.groups)
        seen["labels"] |= any(w.labels for w in ws)
        seen["floats"] |= any(isinstance(c, float) for w in ws for _, _, c in w.moves)
        seen["grid"] |= any(w.layout["kind"] == "grid" for w in ws)
        seen["named"] |= any(isinstance(w.initial, str) for w in ws)
        seen["no_stay"] |= any(any(w.cost(q, q) is None for q in w.regions) for w in ws)
        seen["directed"] |= any(any(w.cost(d, s) is None for s, d, _ in w.moves)
                                for w in ws)
    assert all(seen.values()), seen


@settings(max_examples=examples(60))
@given(problems())
def test_hypothesis_problems_are_valid_specs(p):
    assert p.nominal_regions <= 2000
    # every proposition names a robot and a place of its workspace
    for name in p.aps:
        robot, regions = p.ap_regions(name)
        assert robot in p.robots and regions
    q = problem_from_dict(problem_to_dict(p))   # the spec loader accepts it
    assert q.formula is p.formula and q.robots == p.robots


@settings(max_examples=examples(30))
@given(tiny_problems())
def test_tiny_problems_are_tiny(p):
    assert p.nominal_regions <= 60
    assert all(len(p.wts[r]) >= 2 for r in p.robots)


def reference_grid_moves(rows, cols, moves, blocked):
    """Grid moves by the definition: free cells, one step in a direction, a
    diagonal only past two free orthogonal cells; sorted by (src, dst)."""
    free = {r * cols + c + 1 for r in range(rows) for c in range(cols)} - blocked
    out = []
    for q in sorted(free):
        r, c = grid_cell(cols, q)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= rr < rows and 0 <= cc < cols):
                    continue
                diagonal = dr != 0 and dc != 0
                d = grid_region(cols, rr, cc)
                if d not in free or (diagonal and moves == 4):
                    continue
                if diagonal and not {grid_region(cols, rr, c),
                                     grid_region(cols, r, cc)} <= free:
                    continue
                out.append((q, d, math.sqrt(2) if diagonal else 1))
    return out


@pytest.mark.parametrize("rows, cols, moves, blocked", [
    (1, 1, 4, set()), (1, 5, 8, {3}), (4, 1, 4, set()), (5, 5, 8, {7, 8, 12}),
    (6, 4, 8, {2, 6, 11, 24}), (3, 7, 4, {1, 21}),
])
def test_grid_moves_match_the_definition(rows, cols, moves, blocked):
    from ltlsym.model.builders import grid_moves

    assert grid_moves(rows, cols, moves, blocked) == \
        reference_grid_moves(rows, cols, moves, blocked)
    start = min(set(range(1, rows * cols + 1)) - blocked)
    w = grid_wts(rows, cols, start, moves=moves, obstacles=blocked,
                 move_cost="euclidean", stay=False)
    assert list(w.moves) == reference_grid_moves(rows, cols, moves, blocked)


def test_builders_check_the_limits_as_they_go():
    from ltlsym.errors import ResourceLimit
    from ltlsym.limits import Limits

    with pytest.raises(ResourceLimit, match="time limit"):
        grid_wts(300, 300, 1, limits=Limits(timeout=0))
    edges = [[k, k + 1] for k in range(9999)]
    with pytest.raises(ResourceLimit, match="time limit"):
        graph_wts(range(10000), edges, 0, limits=Limits(timeout=0))
    assert len(grid_wts(30, 30, 1, limits=Limits(timeout=60))) == 900


def test_a_huge_integer_cost_is_refused_not_overflowed():
    with pytest.raises(ValueError, match="finite and >= 0, got an integer of about "
                       "401 digits"):
        grid_wts(2, 2, 1, move_cost=10**400)
    with pytest.raises(ValueError, match="finite"):
        graph_wts([1, 2], [[1, 2, 10**400]], 1)


def test_with_initial_shares_the_wts_but_moves_the_start():
    from ltlsym.model.builders import with_initial

    w = grid_wts(3, 3, 1, labels={5: "dock"})
    v = with_initial(w, 5)
    assert (v.initial, w.initial) == (5, 1)
    assert v.regions is w.regions and v.moves is w.moves and v.index is w.index
    assert v.post(5) == w.post(5) and v.regions_of("dock") == frozenset({5})
    with pytest.raises(ValueError, match="not a region"):
        with_initial(w, 10)
