"""Spec loading: the bundled specs, hand-checked witnesses, and one test per
validation rule (each bad spec names the file and the exact key path)."""

import itertools
import os
from pathlib import Path

import pytest
import yaml

from ltlsym.engines import engine_names
from ltlsym.errors import InputError, ResourceLimit, SpecError, SpecErrors
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.model import Group, load_spec, problem_from_dict
from ltlsym.model.collisions import Collisions, collision
from ltlsym.model.spec import CAPS, Caps, problem_to_dict, validate_problem
from ltlsym.model.wts import Problem

SPECS = Path(__file__).resolve().parent.parent / "specs"
SPEC_FILES = sorted(SPECS.glob("*.yaml"))


# ---------------------------------------------------------------- bundled specs


def test_there_are_the_promised_specs():
    names = {p.stem for p in SPEC_FILES}
    assert {"paper", "warehouse", "heterogeneous", "relay", "euclidean", "walled",
            "oneway", "already-there", "passing"} <= names


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.stem)
def test_bundled_spec_loads_with_an_expectation(path):
    p = load_spec(path)
    assert p.expect is not None and p.expect.satisfiable in (True, False)
    assert p.source == str(path)
    assert 1 <= len(p.robots) <= 3
    assert p.nominal_regions <= 22 ** 3
    assert all(len(p.wts[r]) <= 25 for r in p.robots)


def test_paper_spec_is_the_section_v_case():
    p = load_spec(SPECS / "paper.yaml")
    assert p.name == "paper-case-study"
    assert p.robots == ("r", "g", "b") and p.initial == (1, 5, 21)
    assert p.groups == (Group(("r", "g", "b"), (17, 19)),)
    assert p.alpha == 1
    assert p.task is parse("G F (r@13 & g@14) & (!(r@13 & g@14) U b@23)"
                           " & G F b@15 & (!b@15 U b@23)")
    for r in p.robots:
        w = p.wts[r]
        assert len(w) == 22 and not {7, 8, 12} & set(w.regions)
        assert all(c == 1 for _, _, c in w.moves) and w.cost(13, 13) == 1
        assert {d for d, _ in w.post(13)} == {13, 14, 18}


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.stem)
def test_bundled_spec_round_trips_through_problem_to_dict(path, tmp_path):
    p = load_spec(path)
    out = tmp_path / path.name
    out.write_text(yaml.safe_dump(problem_to_dict(p), sort_keys=False))
    q = load_spec(out)
    assert q.robots == p.robots and q.formula is p.formula and q.groups == p.groups
    assert q.alpha == p.alpha and q.expect == p.expect and q.name == p.name
    for r in p.robots:
        a, b = p.wts[r], q.wts[r]
        assert (a.regions, a.initial, a.moves) == (b.regions, b.initial, b.moves)
        assert dict(a.labels) == dict(b.labels)


# Hand-made lassos (prefix, cycle) of joint states, one per satisfiable spec: the
# hand reasoning in each spec's comment, checked move by move and with the
# reference LTL semantics.
WITNESSES = {
    "paper": (
        [(1, 5, 21), (2, 10, 22), (3, 15, 23), (4, 14, 24), (9, 14, 19),
         (14, 14, 19)],
        [(13, 14, 19), (14, 19, 19), (19, 19, 19), (14, 14, 20), (13, 14, 15),
         (13, 14, 20)]),
    "warehouse": (
        [],
        [("dock", "charger"), ("aisle", "charger"), ("shelf_a", "charger"),
         ("aisle", "charger"), ("charger", "charger"), ("charger", "aisle"),
         ("dock", "shelf_b"), ("dock", "aisle")]),
    "heterogeneous": (
        [(1, 16, 6), (2, 15, 16), (3, 14, 11)],
        [(4, 13, 11), (8, 14, 11), (12, 15, 11), (11, 11, 11), (12, 15, 16),
         (8, 14, 11)]),
    "relay": (
        [(1, 18, 3), (2, 12, 9)],
        [(8, 12, 8), (7, 6, 9), (13, 5, 10), (14, 11, 11), (8, 12, 10),
         (8, 12, 9)]),
    "euclidean": (
        [(1, 25), (6, 19), (11, 18), (16, 13), (17, 13), (18, 13)],
        [(13, 13), (18, 18), (19, 22), (20, 21), (15, 22), (10, 18), (5, 13),
         (10, 13), (15, 13), (20, 13), (19, 13), (18, 13)]),
    "already-there": ([], [(5, 5)]),
    "passing": (
        [(1, 5, 3), (1, 5, 4), (1, 4, 9), (2, 3, 4), (7, 2, 3), (2, 1, 3),
         (3, 1, 4), (4, 1, 9)],
        [(5, 1, 9)]),
}


@pytest.mark.parametrize("stem", sorted(WITNESSES))
def test_satisfiable_spec_has_the_hand_witness(stem):
    p = load_spec(SPECS / f"{stem}.yaml")
    assert p.expect.satisfiable is True
    prefix, cycle = WITNESSES[stem]
    run = prefix + cycle + cycle[:1]
    assert run[0] == p.initial
    for a, b in itertools.pairwise(run):
        assert p.joint_cost(a, b) is not None, (a, b)
        assert collision(p, a, b) is None, (a, b)
    word = [p.letter(j) for j in prefix], [p.letter(j) for j in cycle]
    assert holds(p.formula, *word)


def lasso_exists(p) -> bool:
    """A second method for satisfiability: an accepting cycle reachable in the
    product of the team with the NBA (Baier & Katoen, initial label read)."""
    from ltlsym.automata.translate import translate

    nba = translate(p.formula)
    ws = [p.wts[r] for r in p.robots]
    letters: dict = {}

    def letter(joint):
        if joint not in letters:
            letters[joint] = p.letter(joint)
        return letters[joint]

    def post(state):
        joint, q = state
        for nxt in itertools.product(*(tuple(d for d, _ in w.post(s))
                                       for w, s in zip(ws, joint, strict=True))):
            for q2 in nba.post(q, letter(nxt)):
                yield nxt, q2

    init = [(p.initial, q) for q0 in nba.initial
            for q in nba.post(q0, p.letter(p.initial))]
    succ: dict = {s: None for s in init}
    todo = list(init)
    while todo:
        s = todo.pop()
        succ[s] = list(post(s))
        for t in succ[s]:
            if t not in succ:
                succ[t] = None
                todo.append(t)
    return any(s[1] in nba.accepting for s in cyclic_states(succ))


def cyclic_states(succ: dict) -> set:
    """States on some cycle of the graph ``succ`` (Kosaraju's two passes)."""
    order, done = [], set()
    for root in succ:
        if root in done:
            continue
        done.add(root)
        stack = [(root, iter(succ[root]))]
        while stack:
            s, it = stack[-1]
            t = next(it, None)
            if t is None:
                stack.pop()
                order.append(s)
            elif t not in done:
                done.add(t)
                stack.append((t, iter(succ[t])))
    pred: dict = {s: [] for s in succ}
    for s, ts in succ.items():
        for t in ts:
            pred[t].append(s)
    out, comp = set(), {}
    for root in reversed(order):
        if root in comp:
            continue
        members, todo = [root], [root]
        comp[root] = root
        while todo:
            for t in pred[todo.pop()]:
                if t not in comp:
                    comp[t] = root
                    members.append(t)
                    todo.append(t)
        if len(members) > 1 or root in succ[root]:
            out.update(members)
    return out


@pytest.mark.parametrize("stem", ["walled", "oneway", "warehouse", "already-there",
                                  "heterogeneous", "euclidean", "relay", "passing"])
def test_expectation_agrees_with_product_search(stem):
    p = load_spec(SPECS / f"{stem}.yaml")
    assert lasso_exists(p) is p.expect.satisfiable


def test_random_tiny_problems_are_sometimes_unsatisfiable():
    import random

    from problems import tiny_problem

    answers = {lasso_exists(tiny_problem(random.Random(s))) for s in range(30)}
    assert answers == {True, False}


# ---------------------------------------------------------------- validation

BASE = """\
workspace:
  grid: {rows: 5, cols: 5, moves: 4, obstacles: [7, 8, 12]}
  move_cost: 1
robots:
  r: {start: 1}
  g: {start: 5}
groups:
  - robots: [r, g]
    meet_at: [17]
task: G F r@13 & G F g@14
"""

GRAPH = """\
workspace:
  regions: [a, b, c]
  edges: [[a, b], [b, c, 2]]
robots:
  r: {start: a}
task: G F r@c
"""


def spec_errors(tmp_path, text: str, name: str = "bad.yaml") -> list[SpecError]:
    """Load ``text`` as a spec file; return its errors (it must be refused)."""
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(SpecErrors) as info:
        load_spec(path)
    for e in info.value.errors:
        assert str(path) in str(e)
        assert e.file == str(path)
        assert str(e).startswith(f"{path}: {e.path + ': ' if e.path else ''}")
    assert isinstance(info.value, InputError)
    return info.value.errors


def one_error(tmp_path, text: str, path: str, *words: str) -> SpecError:
    errs = spec_errors(tmp_path, text)
    assert [e.path for e in errs] == [path], [str(e) for e in errs]
    for w in words:
        assert w in errs[0].reason, errs[0].reason
    return errs[0]


def test_base_specs_are_valid(tmp_path):
    for text in (BASE, GRAPH):
        (tmp_path / "ok.yaml").write_text(text)
        p = load_spec(tmp_path / "ok.yaml")
        assert p.name == "ok"                    # default: the file stem


def test_problem_from_dict_without_a_file():
    p = problem_from_dict(yaml.safe_load(BASE))
    assert p.name == "problem" and p.source is None
    with pytest.raises(SpecErrors) as info:
        problem_from_dict({"robots": {}, "task": 3})
    assert [e.path for e in info.value.errors] == ["robots", "task"]
    with pytest.raises(SpecErrors):
        problem_from_dict([1, 2])


def test_missing_file(tmp_path):
    with pytest.raises(SpecErrors) as info:
        load_spec(tmp_path / "nope.yaml")
    (e,) = info.value.errors
    assert e.file == str(tmp_path / "nope.yaml") and "no such file" in str(e)


def test_yaml_syntax_error_gives_line_and_column(tmp_path):
    one_error(tmp_path, "robots:\n  r: {start: 1\ntask: x\n", "",
                  "YAML syntax error", "line 3", "column")


@pytest.mark.parametrize("where, text, path", [
    ("top", BASE + "colour: red\n", "colour"),
    ("workspace", BASE.replace("  move_cost: 1", "  move_cost: 1\n  speed: 2"),
     "workspace.speed"),
    ("grid", BASE.replace("moves: 4,", "moves: 4, size: 3,"), "workspace.grid.size"),
    ("robot", BASE.replace("r: {start: 1}", "r: {start: 1, speed: 2}"),
     "robots.r.speed"),
    ("group", BASE.replace("    meet_at: [17]", "    meet_at: [17]\n    when: 3"),
     "groups[0].when"),
    ("expect", BASE + "expect: {satisfiable: true, costs: 3}\n", "expect.costs"),
])
def test_unknown_keys(tmp_path, where, text, path):
    e = one_error(tmp_path, text, path, "unknown key", "allowed keys")
    assert e.line is not None


def test_unknown_key_lists_the_allowed_ones(tmp_path):
    e = one_error(tmp_path, BASE + "colour: red\n", "colour")
    assert "name, workspace, robots, groups, task, alpha, expect" in e.reason
    assert e.line == 11 and "(line 11)" in str(e)


@pytest.mark.parametrize("old, new, path", [
    ("rows: 5", "rows: five", "workspace.grid.rows"),
    ("moves: 4", "moves: 6", "workspace.grid.moves"),
    ("move_cost: 1", "move_cost: cheap", "workspace.move_cost"),
    ("move_cost: 1", "move_cost: 1\n  stay: maybe", "workspace.stay"),
    ("r: {start: 1}", "r: 1", "robots.r"),
    ("meet_at: [17]", "meet_at: 17", "groups[0].meet_at"),
    ("obstacles: [7, 8, 12]", "obstacles: [7, x, 12]", "workspace.grid.obstacles[1]"),
])
def test_wrong_types(tmp_path, old, new, path):
    one_error(tmp_path, BASE.replace(old, new), path, "must be" if "obst" not in path
              else "integer")


def test_wrong_types_top_level(tmp_path):
    one_error(tmp_path, BASE + "alpha: fast\n", "alpha", "number")
    one_error(tmp_path, BASE.replace("robots:\n  r: {start: 1}\n  g: {start: 5}",
                                     "robots: [r, g]"), "robots", "mapping")
    one_error(tmp_path, BASE + "name: [x]\n", "name", "text")
    one_error(tmp_path, BASE + "expect: {satisfiable: yes please}\n",
              "expect.satisfiable", "true or false")
    one_error(tmp_path, "- 1\n- 2\n", "", "mapping")


def test_yaml_booleans_get_a_hint(tmp_path):
    one_error(tmp_path, GRAPH.replace("[a, b, c]", "[a, b, c, on]"),
              "workspace.regions[3]", "boolean", "quote it")


def test_unknown_robot_in_formula(tmp_path):
    e = one_error(tmp_path, BASE.replace("G F g@14", "G F g@14 & F x@13"), "task",
                  "unknown robot 'x'", "column 25", "robots: r, g")
    assert e.line == 10


def test_unknown_place_in_formula(tmp_path):
    one_error(tmp_path, BASE.replace("G F r@13", "G F r@99"), "task",
              "no region or label '99'", "'r'", "column 5")
    one_error(tmp_path, BASE.replace("G F r@13", "G F r@7"), "task",
              "'7' (an obstacle)")
    one_error(tmp_path, BASE.replace("G F r@13", "G F r@dock"), "task", "'dock'")
    one_error(tmp_path, BASE.replace("G F r@13", "G F ready"), "task",
              "'ready' is not robot@place")


def test_formula_place_is_checked_in_the_robots_own_workspace(tmp_path):
    text = BASE.replace("g: {start: 5}", "g:\n    start: 5\n    workspace:\n"
                        "      regions: [5, 14, 17]\n      edges: [[5, 14], [14, 17]]")
    (tmp_path / "ok.yaml").write_text(text)
    assert len(load_spec(tmp_path / "ok.yaml").wts["g"]) == 3
    one_error(tmp_path, text.replace("G F g@14", "G F g@13"), "task",
              "no region or label '13'", "'g'")


def test_formula_syntax_error_names_task_line_column_and_caret(tmp_path):
    text = BASE.replace("task: G F r@13 & G F g@14",
                        "task: |\n  G F r@13 &\n  G F (g@14 &)")
    e = one_error(tmp_path, text, "task", "syntax error", "line 2, column 12",
                  "line 12 of the file", "found ')'")
    assert e.reason.endswith("\n    G F (g@14 &)\n" + " " * 15 + "^")


def test_unknown_robot_in_group(tmp_path):
    one_error(tmp_path, BASE.replace("robots: [r, g]", "robots: [r, g, x]"),
              "groups[0].robots[2]", "unknown robot 'x'")
    one_error(tmp_path, BASE.replace("robots: [r, g]", "robots: [r, g, r]"),
              "groups[0].robots[2]", "twice")


def test_unknown_meeting_region(tmp_path):
    one_error(tmp_path, BASE.replace("meet_at: [17]", "meet_at: [17, 7]"),
              "groups[0].meet_at[1]", "not a region", "r, g")
    one_error(tmp_path, BASE.replace("meet_at: [17]", "meet_at: [17, 17]"),
              "groups[0].meet_at[1]", "duplicate")


def test_meeting_region_must_be_in_every_members_workspace(tmp_path):
    text = BASE.replace("g: {start: 5}", "g:\n    start: 5\n    workspace:\n"
                        "      regions: [5, 14]\n      edges: [[5, 14]]")
    one_error(tmp_path, text, "groups[0].meet_at[0]", "workspace of g")


def test_start_on_an_obstacle_or_outside(tmp_path):
    one_error(tmp_path, BASE.replace("r: {start: 1}", "r: {start: 7}"),
              "robots.r.start", "obstacle")
    one_error(tmp_path, BASE.replace("r: {start: 1}", "r: {start: 26}"),
              "robots.r.start", "outside the grid", "1..25")
    one_error(tmp_path, GRAPH.replace("start: a", "start: z"), "robots.r.start",
              "not a region")
    one_error(tmp_path, BASE.replace("r: {start: 1}", "r: {}"), "robots.r",
              "missing key 'start'")


@pytest.mark.parametrize("text, path", [
    (BASE.replace("move_cost: 1", "move_cost: -1"), "workspace.move_cost"),
    (BASE.replace("move_cost: 1", "stay_cost: -0.5"), "workspace.stay_cost"),
    (GRAPH.replace("[b, c, 2]", "[b, c, -2]"), "workspace.edges[1][2]"),
    (BASE + "alpha: -1\n", "alpha"),
    (BASE + "expect: {cost: -3}\n", "expect.cost"),
])
def test_negative_costs(tmp_path, text, path):
    one_error(tmp_path, text, path, ">= 0")


def test_non_finite_cost(tmp_path):
    one_error(tmp_path, BASE.replace("move_cost: 1", "move_cost: .inf"),
              "workspace.move_cost", "finite")


def test_empty_group(tmp_path):
    one_error(tmp_path, BASE.replace("robots: [r, g]", "robots: []"),
              "groups[0].robots", "at least one robot")
    one_error(tmp_path, BASE.replace("meet_at: [17]", "meet_at: []"),
              "groups[0].meet_at", "at least one meeting region")
    one_error(tmp_path, BASE.replace("    meet_at: [17]\n", ""), "groups[0]",
              "missing key 'meet_at'")


def test_explicitly_empty_groups(tmp_path):
    text = BASE.replace("groups:\n  - robots: [r, g]\n    meet_at: [17]\n",
                        "groups: []\n")
    one_error(tmp_path, text, "groups", "empty", "leave the key out")


def test_no_groups_key_means_no_communication_requirement(tmp_path):
    text = BASE.replace("groups:\n  - robots: [r, g]\n    meet_at: [17]\n", "")
    (tmp_path / "ok.yaml").write_text(text)
    p = load_spec(tmp_path / "ok.yaml")
    assert p.groups == () and p.formula is p.task


def test_disconnected_group_graph(tmp_path):
    text = BASE.replace("  g: {start: 5}", "  g: {start: 5}\n  b: {start: 21}\n"
                        "  y: {start: 25}")
    text = text.replace("  - robots: [r, g]\n    meet_at: [17]",
                        "  - robots: [r, g]\n    meet_at: [17]\n"
                        "  - robots: [b, y]\n    meet_at: [19]")
    one_error(tmp_path, text, "groups", "disconnected", "groups[1]")
    linked = text.replace("robots: [b, y]", "robots: [b, y, g]")
    (tmp_path / "ok.yaml").write_text(linked)
    assert len(load_spec(tmp_path / "ok.yaml").groups) == 2


def test_every_robot_must_be_in_a_group(tmp_path):
    text = BASE.replace("  g: {start: 5}", "  g: {start: 5}\n  b: {start: 21}")
    one_error(tmp_path, text, "groups", "b in no group")


def test_duplicate_robot_names(tmp_path):
    text = BASE.replace("  g: {start: 5}", "  g: {start: 5}\n  r: {start: 2}")
    e = one_error(tmp_path, text, "robots.r", "duplicate robot name 'r'")
    assert e.line == 7


def test_duplicate_keys_elsewhere(tmp_path):
    one_error(tmp_path, BASE + "alpha: 1\nalpha: 2\n", "alpha", "duplicate key")


def test_duplicate_regions_edges_obstacles(tmp_path):
    one_error(tmp_path, GRAPH.replace("[a, b, c]", "[a, b, c, b]"),
              "workspace.regions[3]", "duplicate region 'b'")
    one_error(tmp_path, GRAPH.replace("[b, c, 2]]", "[b, c, 2], [c, b]]"),
              "workspace.edges[2]", "duplicate edge", "edges[1]")
    directed = GRAPH.replace("[b, c, 2]]", "[b, c, 2], [c, b]]\n  directed: true")
    (tmp_path / "ok.yaml").write_text(directed)
    assert load_spec(tmp_path / "ok.yaml").wts["r"].cost("c", "b") == 1
    one_error(tmp_path, BASE.replace("[7, 8, 12]", "[7, 8, 12, 8]"),
              "workspace.grid.obstacles[3]", "duplicate obstacle 8")
    one_error(tmp_path, BASE.replace("[7, 8, 12]", "[7, 8, 30]"),
              "workspace.grid.obstacles[2]", "outside")


def test_edge_naming_an_unknown_region(tmp_path):
    one_error(tmp_path, GRAPH.replace("[a, b]", "[a, d]"), "workspace.edges[0][1]",
              "unknown region 'd'")
    one_error(tmp_path, GRAPH.replace("[a, b]", "[a]"), "workspace.edges[0]",
              "[a, b] or [a, b, cost]")


def test_label_shadowing_a_region_id(tmp_path):
    text = BASE.replace("move_cost: 1", "move_cost: 1\n  labels: {13: [dock, '14']}")
    one_error(tmp_path, text, "workspace.labels.13[1]", "shadows the region id '14'")
    text = GRAPH.replace("  edges:", "  labels: {a: [c]}\n  edges:")
    one_error(tmp_path, text, "workspace.labels.a[0]", "shadows")
    text = BASE.replace("move_cost: 1", "move_cost: 1\n  labels: {7: [dock]}")
    one_error(tmp_path, text, "workspace.labels.7", "unknown region 7 (an obstacle)")


def test_labels_are_places(tmp_path):
    text = BASE.replace("move_cost: 1", "move_cost: 1\n  labels: {13: dock}")
    (tmp_path / "ok.yaml").write_text(text.replace("r@13", "r@dock"))
    p = load_spec(tmp_path / "ok.yaml")
    assert p.ap_regions("r@dock") == ("r", frozenset({13}))


def test_bad_robot_names(tmp_path):
    one_error(tmp_path, BASE.replace("g: {start: 5}", "Green: {start: 5}")
              .replace("[r, g]", "[r]").replace(" & G F g@14", ""),
              "robots.Green", "[a-z_][A-Za-z0-9_]*")
    one_error(tmp_path, BASE.replace("g: {start: 5}", "2nd: {start: 5}")
              .replace("[r, g]", "[r]").replace(" & G F g@14", ""),
              "robots.2nd", "robot name")


def test_robot_without_any_workspace(tmp_path):
    one_error(tmp_path, "robots:\n  r: {start: 1}\ntask: G F r@1\n", "robots.r",
              "no workspace")


def test_euclidean_needs_a_grid(tmp_path):
    one_error(tmp_path, GRAPH.replace("  edges:", "  move_cost: euclidean\n  edges:"),
              "workspace.move_cost", "grid")


def test_grid_and_graph_keys_do_not_mix(tmp_path):
    one_error(tmp_path, BASE.replace("move_cost: 1", "regions: [1, 2]"),
              "workspace", "either grid or regions")


def test_unsatisfiable_expectation_has_no_cost(tmp_path):
    one_error(tmp_path, BASE + "expect: {satisfiable: false, cost: 3}\n",
              "expect.cost", "no cost")


def test_all_problems_are_reported_together(tmp_path):
    text = (BASE.replace("r: {start: 1}", "r: {start: 7}")
            .replace("move_cost: 1", "move_cost: -1")
            .replace("G F g@14", "G F g@14 & F x@1")
            + "colour: red\n")
    errs = spec_errors(tmp_path, text)
    assert sorted(e.path for e in errs) == ["colour", "robots.r.start", "task",
                                             "workspace.move_cost"]
    lines = str(SpecErrors(errs)).splitlines()
    assert len(lines) == 4


# ---------------------------------------------------------------- numbers and ids


@pytest.mark.parametrize("text, words", [
    ("1e308", ["got a string '1e308'", "YAML 1.1 reads 1e308 as text", "1.0e+308"]),
    ("1.5e3", ["1.5e+3"]),
    ("2e-3", ["2.0e-3"]),
    ("'12'", ["a quoted number is text: write 12 without quotes"]),
    ("9" * 400, ["must be at most 1e+15", "an integer of 400 digits"]),
    ("2.0e+15", ["must be at most 1e+15", "got 2e+15"]),
])
def test_costs_that_are_not_usable_numbers_get_a_hint(tmp_path, text, words):
    one_error(tmp_path, BASE.replace("move_cost: 1", f"move_cost: {text}"),
              "workspace.move_cost", *words)


def test_a_cost_of_one_e_fifteen_is_fine_and_a_plain_float_too(tmp_path):
    for cost in ("1.0e+15", "0.5", "1000000000000000"):
        (tmp_path / "ok.yaml").write_text(BASE.replace("move_cost: 1",
                                                       f"move_cost: {cost}"))
        assert load_spec(tmp_path / "ok.yaml").wts["r"].cost(1, 2) == float(cost)


def test_alpha_and_edge_costs_are_capped_and_expect_cost_only_finite(tmp_path):
    one_error(tmp_path, BASE + "alpha: 1.0e+16\n", "alpha", "at most 1e+15")
    one_error(tmp_path, GRAPH.replace("[b, c, 2]", "[b, c, 1e9]"),
              "workspace.edges[1][2]", "1.0e+9")
    (tmp_path / "ok.yaml").write_text(BASE + "expect: {cost: 1.0e+300}\n")
    assert load_spec(tmp_path / "ok.yaml").expect.cost == 1e300
    one_error(tmp_path, BASE + f"expect: {{cost: {'9' * 400}}}\n", "expect.cost",
              "finite", "400 digits")


@pytest.mark.parametrize("old, new, path", [
    ("[a, b, c, 4]", "[a, b, c, '4']", "workspace.regions[3]"),
    ("[[a, b]", "[[a, '4']", "workspace.edges[0][1]"),
    ("start: a", "start: '4'", "robots.r.start"),
])
def test_a_quoted_number_is_not_a_region_id(tmp_path, old, new, path):
    errs = spec_errors(tmp_path, GRAPH.replace("[a, b, c]", "[a, b, c, 4]")
                       .replace(old, new))
    assert path in [e.path for e in errs]
    e = next(e for e in errs if e.path == path)
    assert "a quoted number is not a region id: write 4 without quotes" in e.reason


def test_quoted_numbers_in_grids_meeting_regions_and_labels(tmp_path):
    one_error(tmp_path, BASE.replace("r: {start: 1}", "r: {start: '1'}"),
              "robots.r.start", "outside the grid", "write 1 without quotes")
    one_error(tmp_path, BASE.replace("meet_at: [17]", "meet_at: ['17']"),
              "groups[0].meet_at[0]", "write 17 without quotes")
    one_error(tmp_path, BASE.replace("move_cost: 1", "move_cost: 1\n  labels: "
                                     "{'13': dock}"),
              "workspace.labels.13", "write 13 without quotes")


# ---------------------------------------------------------------- caps


def test_workspace_robot_and_formula_caps_name_the_key_and_the_cap(tmp_path):
    def refused(text, caps, path, *words):
        (tmp_path / "c.yaml").write_text(text)
        with pytest.raises(SpecErrors) as info:
            load_spec(tmp_path / "c.yaml", caps=caps)
        (e,) = info.value.errors
        assert e.path == path and all(w in e.reason for w in words), e.reason

    refused(BASE, Caps(regions=24), "workspace.grid",
            "a 5x5 grid has 25 regions, more than the cap of 24 regions per workspace")
    refused(GRAPH, Caps(regions=2), "workspace.regions",
            "3 regions, more than the cap of 2")
    refused(BASE, Caps(robots=1), "robots", "2 robots, more than the cap of 1")
    refused(BASE, Caps(task_chars=10), "task", "19 characters, more than the cap "
            "of 10")
    refused(BASE, Caps(formula_depth=2), "task", "3 operators deep, more than the "
            "cap of 2")
    assert load_spec(tmp_path / "c.yaml", caps=Caps(formula_depth=3))
    refused(BASE.replace("move_cost: 1", "move_cost: 2"), Caps(cost=1.5),
            "workspace.move_cost", "at most 1.5")
    own = BASE.replace("g: {start: 5}", "g:\n    start: 5\n    workspace: {grid: "
                       "{rows: 3, cols: 3}}").replace("meet_at: [17]", "meet_at: [5]") \
        .replace("g@14", "g@4")
    refused(own, Caps(total_regions=30), "robots.g.workspace",
            "31 regions together with this one, more than the cap of 30 regions")
    assert load_spec(tmp_path / "c.yaml", caps=Caps(total_regions=31))


def test_yaml_caps(tmp_path):
    def refused(text, caps, *words):
        (tmp_path / "y.yaml").write_text(text)
        with pytest.raises(SpecErrors) as info:
            load_spec(tmp_path / "y.yaml", caps=caps)
        (e,) = info.value.errors
        assert e.path == "" and all(w in e.reason for w in words), e.reason

    refused(BASE, Caps(file_bytes=100), "is larger than the cap of 100 bytes")
    refused(BASE, Caps(yaml_depth=2), "YAML nested deeper than the cap of 2 levels",
            "(line 2)")
    refused(BASE, Caps(yaml_nodes=10), "more YAML nodes than the cap of 10")
    anchored = "ws: &ws " + "{regions: [a, b], edges: [[a, b]]}\n" \
        "robots:\n" + "".join(f"  r{i}: {{start: a, workspace: *ws}}\n"
                              for i in range(5))
    refused(anchored, Caps(alias_nodes=20), "YAML aliases expand the",
            "more than the cap of 20 nodes added by aliases")
    refused("a: &x {b: *x}\n", CAPS, "a YAML alias used inside its own anchor")


def test_an_aliased_workspace_is_checked_and_built_once(tmp_path):
    text = ("shared: &ws {regions: [a, b, c], edges: [[a, b], [b, c]]}\n"
            "robots:\n  r: {start: a, workspace: *ws}\n"
            "  s: {start: c, workspace: *ws}\ntask: G F r@c\n")
    errs = spec_errors(tmp_path, text)  # the anchor's key is not a spec key
    assert [e.path for e in errs] == ["shared"]
    text = text.replace("shared: &ws {", "workspace: &ws {")
    (tmp_path / "a.yaml").write_text(text)
    p = load_spec(tmp_path / "a.yaml")
    assert p.wts["r"].moves is p.wts["s"].moves
    assert (p.wts["r"].initial, p.wts["s"].initial) == ("a", "c")
    bad = text.replace("[b, c]]", "[b, d]]")
    errs = spec_errors(tmp_path, bad)
    assert [e.path for e in errs] == ["workspace.edges[1][1]"]  # once, not per robot


def test_yaml_merge_keys_override_without_a_duplicate(tmp_path):
    text = ("workspace: &ws {regions: [a, b], edges: [[a, b]], stay: true}\n"
            "robots:\n  r: {start: a}\n"
            "  s: {start: a, workspace: {<<: *ws, stay: false}}\ntask: G F r@b\n")
    (tmp_path / "m.yaml").write_text(text)
    p = load_spec(tmp_path / "m.yaml")
    assert p.wts["r"].cost("a", "a") == 1 and p.wts["s"].cost("a", "a") is None


def test_many_errors_are_counted_beyond_the_first_hundred(tmp_path):
    text = BASE.replace("obstacles: [7, 8, 12]",
                        "obstacles: [" + ", ".join(["x"] * 250) + "]")
    errs = spec_errors(tmp_path, text)
    assert len(errs) == 101
    assert errs[-1].path == "" and "and 150 more problems" in errs[-1].reason


def test_not_a_regular_file(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    with pytest.raises(SpecErrors, match="is a named pipe"):
        load_spec(fifo)
    with pytest.raises(SpecErrors, match="is a directory"):
        load_spec(tmp_path)
    (tmp_path / "latin1.yaml").write_bytes(b"name: caf\xe9\n")
    with pytest.raises(SpecErrors, match="not UTF-8 text"):
        load_spec(tmp_path / "latin1.yaml")


def test_loading_checks_the_limits(tmp_path):
    (tmp_path / "big.yaml").write_text(BASE.replace("rows: 5, cols: 5",
                                                    "rows: 400, cols: 400"))
    with pytest.raises(ResourceLimit, match="time limit of 0 s"):
        load_spec(tmp_path / "big.yaml", limits=Limits(timeout=0))


# ---------------------------------------------------------------- collisions

COLLIDE = BASE.replace("  g: {start: 5}", "  g: {start: 5}\n  b: {start: 21}") \
    .replace("robots: [r, g]\n    meet_at: [17]",
             "robots: [r, g]\n    meet_at: [17]\n  - robots: [g, b]\n"
             "    meet_at: [19, 13]")


def load_text(tmp_path, text, name="ok.yaml"):
    (tmp_path / name).write_text(text)
    return load_spec(tmp_path / name)


def test_no_collisions_key_means_no_collision_rule(tmp_path):
    assert load_text(tmp_path, COLLIDE).collisions == ()


def test_top_level_collisions_cover_every_robot_and_exempt_every_meeting_region(
        tmp_path):
    p = load_text(tmp_path, COLLIDE + "collisions: {}\n")
    assert p.collisions == (Collisions(("r", "g", "b"), True, True,
                                       frozenset({17, 19, 13})),)
    p = load_text(tmp_path, COLLIDE + "collisions: {swap: false, except: []}\n")
    assert p.collisions == (Collisions(("r", "g", "b"), True, False, frozenset()),)


def test_group_collisions_cover_the_group_and_exempt_its_meeting_regions(tmp_path):
    text = COLLIDE.replace("    meet_at: [19, 13]",
                           "    meet_at: [19, 13]\n    collisions: {vertex: false}")
    text = text.replace("    meet_at: [17]\n",
                        "    meet_at: [17]\n    collisions: {except: [3, 17]}\n")
    p = load_text(tmp_path, text + "collisions: {except: [1]}\n")
    assert p.collisions == (
        Collisions(("r", "g", "b"), True, True, frozenset({1})),
        Collisions(("r", "g"), True, True, frozenset({3, 17})),
        Collisions(("g", "b"), False, True, frozenset({19, 13})))


@pytest.mark.parametrize("rule, path, words", [
    ("[vertex]", "collisions", ["must be a mapping"]),
    ("{vertex: true, edges: true}", "collisions.edges", ["unknown key 'edges'",
                                                         "vertex, swap, except"]),
    ("{vertex: maybe}", "collisions.vertex", ["true or false"]),
    ("{swap: 1}", "collisions.swap", ["true or false"]),
    ("{except: 17}", "collisions.except", ["must be a list"]),
    ("{except: [17, 17]}", "collisions.except[1]", ["twice"]),
    ("{except: [99]}", "collisions.except[0]", ["not a region of the workspace of "
                                               "any of r, g, b"]),
    ("{except: [7]}", "collisions.except[0]", ["(an obstacle)"]),
    ("{except: [dock]}", "collisions.except[0]", ["(a label: except takes region "
                                                 "ids)"]),
    ("{except: ['17']}", "collisions.except[0]", ["write 17 without quotes"]),
])
def test_bad_collision_rules(tmp_path, rule, path, words):
    text = COLLIDE.replace("move_cost: 1", "move_cost: 1\n  labels: {3: dock}")
    one_error(tmp_path, text + f"collisions: {rule}\n", path, *words)


def test_a_group_rule_is_checked_too(tmp_path):
    text = COLLIDE.replace("    meet_at: [17]\n",
                           "    meet_at: [17]\n    collisions: {except: [x]}\n")
    one_error(tmp_path, text, "groups[0].collisions.except[0]", "'x'", "of any of r, g")


def test_robots_may_not_start_together_where_a_vertex_rule_forbids_it(tmp_path):
    text = COLLIDE.replace("b: {start: 21}", "b: {start: 5}")
    e = one_error(tmp_path, text + "collisions: {}\n", "robots.b.start",
                  "b starts in region 5 with g", "collisions forbids",
                  "exempt: 13, 17, 19")
    assert e.line == 7
    assert load_text(tmp_path, text + "collisions: {vertex: false}\n").collisions
    assert load_text(tmp_path, text + "collisions: {except: [5]}\n").collisions
    group = text.replace("    meet_at: [19, 13]",
                         "    meet_at: [19, 13]\n    collisions: {}")
    one_error(tmp_path, group, "robots.b.start", "groups[1].collisions forbids")
    assert load_text(tmp_path, group.replace("[19, 13]", "[19, 13, 5]")).collisions


def test_collisions_round_trip_through_problem_to_dict(tmp_path):
    text = COLLIDE.replace("    meet_at: [19, 13]",
                           "    meet_at: [19, 13]\n    collisions: {swap: false}")
    p = load_text(tmp_path, text + "collisions: {except: [1, 13]}\n")
    data = problem_to_dict(p)
    assert data["collisions"] == {"vertex": True, "swap": True, "except": [1, 13]}
    assert data["groups"][1]["collisions"] == {"vertex": True, "swap": False,
                                               "except": [13, 19]}
    assert "collisions" not in data["groups"][0]
    q = load_text(tmp_path, yaml.safe_dump(data, sort_keys=False), "back.yaml")
    assert q.collisions == p.collisions
    validate_problem(p)


def test_a_rule_no_spec_can_state_is_refused_by_validate_problem(tmp_path):
    p = load_text(tmp_path, COLLIDE)
    odd = Problem(p.robots, p.wts, p.task, p.groups, collisions=(
        Collisions(("r", "b")),))
    with pytest.raises(ValueError, match="collisions among r, b"):
        problem_to_dict(odd)
    with pytest.raises(SpecErrors) as info:
        validate_problem(odd)
    assert [e.path for e in info.value.errors] == ["collisions"]
    same_set = Problem(p.robots, p.wts, p.task, p.groups, collisions=(
        Collisions(("b", "g"), swap=False, exempt=frozenset({19})),))
    back = problem_from_dict(problem_to_dict(same_set))
    assert back.collisions == (Collisions(("g", "b"), True, False, frozenset({19})),)


def test_the_pure_python_yaml_reader_has_the_same_caps(tmp_path, monkeypatch):
    from ltlsym.model.spec import load

    monkeypatch.setattr(load, "LOADER", load.PyLoader)
    (tmp_path / "ok.yaml").write_text(BASE)
    assert load_spec(tmp_path / "ok.yaml").robots == ("r", "g")
    bomb = "a: &a [x, x, x, x]\n" + "".join(
        f"a{k}: &a{k} [{', '.join([f'*a{k - 1}' if k > 1 else '*a'] * 4)}]\n"
        for k in range(1, 12))
    for text, words in ((bomb, "YAML aliases expand"),
                        ("a: " + "[" * 40 + "]" * 40, "nested deeper than the cap"),
                        ("a: &a [*a]\n", "inside its own anchor")):
        (tmp_path / "bad.yaml").write_text(text)
        with pytest.raises(SpecErrors, match=words):
            load_spec(tmp_path / "bad.yaml")


# ---------------------------------------------------------------- the task's type


@pytest.mark.parametrize("written", ["off", "no", "yes", "on", "True", "FALSE",
                                     "Off", "NO", "On"])
def test_a_task_yaml_reads_as_a_boolean_is_refused(tmp_path, written):
    """YAML 1.1 reads off / no / yes / on (any case) as booleans: a task written
    so is refused with its key path and line, not planned as ``false``."""
    text = BASE.replace("task: G F r@13 & G F g@14", f"task: {written}")
    data = yaml.safe_load(text)
    e = one_error(tmp_path, text, "task", "must be an LTL formula (text)")
    if isinstance(data["task"], bool):
        assert f"the boolean {data['task']}" in e.reason and repr(written) in e.reason
        assert "quote the formula" in e.reason
    assert e.line == text.splitlines().index(f"task: {written}") + 1


@pytest.mark.parametrize("written, want", [("true", "true"), ("false", "false"),
                                           ("'true'", "true")])
def test_the_constants_true_and_false_are_tasks(tmp_path, written, want):
    path = tmp_path / "ok.yaml"
    path.write_text(BASE.replace("task: G F r@13 & G F g@14", f"task: {written}"))
    assert str(load_spec(path).task) == want


@pytest.mark.parametrize("task", [12, 1.5, [1], {"a": 1}, None, True])
def test_a_task_that_is_not_text_is_refused_from_a_dict(task):
    data = yaml.safe_load(BASE)
    data["task"] = task
    with pytest.raises(SpecErrors) as info:
        problem_from_dict(data, "mem")
    (e,) = info.value.errors
    assert e.path == "task" and "must be an LTL formula (text)" in e.reason


def test_a_long_formula_with_a_syntax_error_echoes_a_window(tmp_path):
    """90k characters with an error near the end: the message shows a few
    hundred characters around the column and the caret under the culprit."""
    body = " & ".join(f"G F r@{13 + k % 2}" for k in range(7000))
    text = BASE.replace("task: G F r@13 & G F g@14", f"task: {body} & & G F g@14")
    e = one_error(tmp_path, text, "task", "syntax error", "found '&'")
    head, shown, mark = e.reason.split("\n")
    column = len(body) + 4
    assert f"column {column} of the formula" in head
    assert len(e.reason) < 600 and len(shown) < 200
    assert shown[mark.index("^")] == "&" and shown[mark.index("^") - 2] == "&"
    assert shown.strip().startswith("...")


def test_a_huge_proposition_is_echoed_short(tmp_path):
    name = "x" * 50_000
    text = BASE.replace("G F g@14", f"G F {name}@14")
    e = one_error(tmp_path, text, "task", "unknown robot")
    assert len(str(e)) < 400


# ---------------------------------------------------------------- meet_at labels

HETERO = (SPECS / "heterogeneous.yaml").read_text()


def hetero(tmp_path, meet_at: str, ground_labels: str = "",
           drone_labels: str = "{16: [roof]}", name: str = "meet.yaml"):
    """heterogeneous.yaml with other meeting places and labels."""
    text = HETERO.replace("meet_at: [6, 11]", f"meet_at: {meet_at}")
    text = text.replace("labels: {16: [roof]}", f"labels: {drone_labels}")
    if ground_labels:
        text = text.replace("  move_cost: 1\n", f"  move_cost: 1\n  labels: "
                            f"{ground_labels}\n", 1)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_label_in_meet_at_stands_for_its_regions(tmp_path):
    """``door`` labels 6, 11 and 2 on the ground and 6, 11 on the drone's
    graph (which has no 2): the group meets in 6 or 11, as written by id."""
    labelled = load_spec(hetero(tmp_path, "[door]", "{2: [door], 6: [door], "
                                "11: [door]}", "{16: [roof], 6: [door], 11: [door]}"))
    by_id = load_spec(SPECS / "heterogeneous.yaml")
    assert labelled.groups == by_id.groups == (Group(("u", "v", "d"), (6, 11)),)
    assert labelled.formula is by_id.formula  # phi_com is the same formula


def test_labels_and_ids_mix_in_meet_at_without_duplicates(tmp_path):
    p = load_spec(hetero(tmp_path, "[11, door]", "{6: [door], 11: [door]}",
                         "{16: [roof], 6: [door], 11: [door]}"))
    assert p.groups[0].meet_at == (11, 6)


def test_a_label_only_some_members_have_is_refused(tmp_path):
    e = one_error(tmp_path, hetero(tmp_path, "[door]", "{6: [door]}").read_text(),
                  "groups[0].meet_at[0]", "meeting place 'door'",
                  "workspace of d")
    assert e.line is not None


def test_a_label_with_no_region_in_common_is_refused(tmp_path):
    one_error(tmp_path, hetero(tmp_path, "[door]", "{2: [door]}",
                               "{16: [roof], 1: [door]}").read_text(),
              "groups[0].meet_at[0]", "label 'door' names no region that every "
              "member has", "u: 2", "d: 1")


def test_a_label_written_twice_is_a_duplicate(tmp_path):
    one_error(tmp_path, hetero(tmp_path, "[door, door]", "{6: [door]}",
                               "{16: [roof], 6: [door]}").read_text(),
              "groups[0].meet_at[1]", "duplicate meeting region 'door'")


def test_an_unknown_meeting_name_is_still_refused(tmp_path):
    one_error(tmp_path, hetero(tmp_path, "[window]").read_text(),
              "groups[0].meet_at[0]", "meeting region 'window' is not a region")


@pytest.mark.parametrize("engine", engine_names(exact=True))
@pytest.mark.parametrize("prune", [False, True])
def test_every_engine_and_pruning_meet_at_a_label(tmp_path, engine, prune):
    """The label spec and the spec with its regions by id give one optimum,
    whichever registered engine, pruned or not; the plan meets in a labelled region."""
    import ltlsym

    labelled = load_spec(hetero(tmp_path, "[door]", "{6: [door], 11: [door]}",
                                "{16: [roof], 6: [door], 11: [door]}"))
    by_id = load_spec(SPECS / "heterogeneous.yaml")
    got = ltlsym.solve(labelled, engine=engine, prune=prune)
    want = ltlsym.solve(by_id, engine=engine, prune=prune)
    assert got.satisfiable and got.cost == want.cost
    if not prune:
        assert got.cost == 29
    assert any(len(set(s)) == 1 and s[0] in (6, 11) for s in got.plan.suffix)


def test_a_label_meeting_on_one_grid_for_everyone(tmp_path):
    """Robots sharing a workspace: a label in meet_at is every region of it;
    the bundled paper spec with its meeting regions labelled is the same
    problem."""
    text = (SPECS / "paper.yaml").read_text()
    assert "meet_at: [17, 19]" in text
    text = text.replace("meet_at: [17, 19]", "meet_at: [hub]").replace(
        "  stay_cost: 1\n", "  stay_cost: 1\n  labels: {17: [hub], 19: [hub]}\n", 1)
    path = tmp_path / "paper-hub.yaml"
    path.write_text(text)
    assert load_spec(path).groups == load_spec(SPECS / "paper.yaml").groups


def test_a_map_place_in_meet_at_is_every_region_in_it(tmp_path):
    """A box place of a map workspace as meeting place: any one of its free
    cells, all robots in the same one."""
    maps = SPECS / "maps"
    floor = maps / "floorplan" / "floorplan.yaml"
    text = (maps / "patrol.yaml").read_text().replace(
        "map: floorplan/floorplan.yaml", f"map: {floor}")
    text = text.replace("    desk_b: [4.5, 3.5]\n",
                        "    desk_b: [4.5, 3.5]\n    hall: [[2.0, 1.0], [5.0, 2.0]]\n")
    path = tmp_path / "hall.yaml"
    path.write_text(text.replace("meet_at: [[3.5, 1.5]]", "meet_at: [hall]"))
    p = load_spec(path)
    hall = p.wts["a"].regions_of("hall")
    assert len(hall) >= 2 and 61 in hall
    assert set(p.groups[0].meet_at) == set(hall)
    assert len(p.groups[0].meet_at) == len(hall)
