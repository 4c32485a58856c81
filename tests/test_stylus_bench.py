"""benchmarks/stylus.py: STyLuS*'s case study as built from its definition
(graph, starts, propositions, formula, weight), the same instance from the
same seed, and the spec files it writes read back by ``load_spec``."""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ltlsym.ltl.parser import parse
from ltlsym.ltl.syntax import atoms
from ltlsym.model.spec import load_spec
from ltlsym.model.wts import split_ap

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import stylus  # noqa: E402

SMALL = stylus.SIZES[0]
SEEDS = (0, 7)


@pytest.fixture(scope="module", params=SEEDS)
def small(request):
    """(seed, the smallest instance of the family)."""
    return request.param, stylus.case_study(request.param, *SMALL)


def expected_degree(regions: int, draws: int = stylus.NEIGHBOURS) -> float:
    """Mean number of other regions joined to a region: a pair is joined when
    either of its two regions drew the other (``2 * draws`` tries)."""
    return (regions - 1) * (1 - (1 - 1 / regions) ** (2 * draws))


def test_regions_starts_and_weight(small):
    seed, p = small
    robots, regions = SMALL
    assert p.robots == tuple(f"r{i}" for i in range(1, robots + 1))
    assert p.alpha == stylus.ALPHA == 9 == pytest.approx(stylus.W / (1 - stylus.W))
    for i, r in enumerate(p.robots, start=1):
        assert p.wts[r].regions == tuple(range(1, regions + 1))
        assert p.wts[r].initial == i
    assert p.groups == () and p.collisions == ()


def test_graph_undirected_stays_free_degree(small):
    _, p = small
    w = p.wts["r1"]
    cost = {(s, d): c for s, d, c in w.moves}
    assert all(cost[(q, q)] == 0 for q in w.regions)
    assert all(cost[(d, s)] == c for (s, d), c in cost.items())
    others = [sum(1 for d, _ in w.post(q) if d != q) for q in w.regions]
    assert min(others) >= 1
    assert abs(sum(others) / len(others) - expected_degree(len(w.regions))) < 1.5


def test_costs_are_euclidean(small):
    _, p = small
    w = p.wts["r1"]
    xy = w.layout["coords"]
    lo, hi = 1, len(w.regions)
    assert all(lo <= x <= hi and lo <= y <= hi for x, y in xy.values())
    for s, d, c in w.moves:
        (x1, y1), (x2, y2) = xy[s], xy[d]
        assert math.isclose(c, math.hypot(x1 - x2, y1 - y2), rel_tol=1e-12)


def test_formula_propositions_follow_the_table(small):
    seed, p = small
    robots, regions = SMALL
    table = stylus.instance(seed, robots, regions)[2]
    assert set(table) == set(range(1, 9))
    for k, row in table.items():
        share = len(stylus.PUBLISHED[k]) / stylus.PUBLISHED_SIZE[0]
        assert max(1, math.floor(share * robots)) <= len(row) <= \
            math.ceil(share * robots) + 1
        for j, qs in row.items():
            assert len(qs) == len(set(qs)) and all(1 <= q <= regions for q in qs)
            if k == 6:  # G !p6 would fail at once
                assert j not in qs
    want = {(f"r{j}", frozenset(qs)) for row in table.values()
            for j, qs in row.items()}
    got = set()
    for a in atoms(p.task):
        robot, regs = p.ap_regions(a)
        assert robot == split_ap(a)[0]
        got.add((robot, frozenset(regs)))
    assert got == want
    shape = stylus.FORMULA
    for k in range(1, 9):
        shape = shape.replace(f"p{k}", stylus.proposition(k, table[k]))
    assert p.task == parse(shape)


def test_published_table_at_100_robots():
    p = stylus.case_study(3)
    counts = {k: len(row) for k, row in stylus.PUBLISHED.items()}
    assert counts == {1: 12, 2: 18, 3: 23, 4: 23, 5: 23, 6: 2, 7: 3, 8: 2}
    robot, regs = p.ap_regions("r4@p1_r4")
    assert robot == "r4" and set(regs) == {720, 340}
    robot, regs = p.ap_regions("r97@p6_r97")
    assert set(regs) == {7, 183, 850}  # 1010 is no region of 1,000
    names = {split_ap(a)[0] for a in atoms(p.task)}
    assert names == {f"r{j}" for row in stylus.PUBLISHED.values() for j in row}


def test_same_seed_same_problem_other_seed_other_graph():
    a, b = (stylus.case_study(SEEDS[0], *SMALL) for _ in range(2))
    c = stylus.case_study(SEEDS[1], *SMALL)
    assert a.wts["r1"].moves == b.wts["r1"].moves and a.task == b.task
    assert a.wts["r1"].labels == b.wts["r1"].labels
    assert a.wts["r1"].moves != c.wts["r1"].moves


@pytest.mark.parametrize("seed", SEEDS)
def test_spec_round_trip(tmp_path, seed):
    path = stylus.write_spec(tmp_path, seed, *SMALL)
    got, want = load_spec(path), stylus.case_study(seed, *SMALL)
    assert got.robots == want.robots and got.task == want.task
    assert got.alpha == want.alpha
    for r in want.robots:
        g, w = got.wts[r], want.wts[r]
        assert (g.regions, g.initial, g.moves) == (w.regions, w.initial, w.moves)
        assert dict(g.labels) == dict(w.labels)


def test_sizes_and_table_printing():
    assert stylus.parse_size("25x250") == (25, 250)
    with pytest.raises(Exception, match="ROBOTSxREGIONS"):
        stylus.parse_size("250x25")
    row = {"method": "ltlsym full", "robots": 25, "regions": 250, "seed": 0,
           "status": "timeout", "wall_s": 150.0}
    line = stylus.table([row]).splitlines()[-1]
    assert "timeout" in line and line.count(" - ") >= 4
    assert stylus.fits_explicit_full(2, 10) and not stylus.fits_explicit_full(*SMALL)
    assert stylus.stylus_cost(10, 20) == pytest.approx(0.1 * 10 + 0.9 * 20)


def test_a_child_past_its_deadline_is_killed():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"],
                            start_new_session=True)
    t0 = time.perf_counter()
    code, usage, killed = stylus._wait(proc.pid, t0 + 0.3)
    proc.returncode = code
    assert killed and code == -9 and time.perf_counter() - t0 < 30
    assert usage.ru_maxrss > 0


def test_a_method_that_stopped_is_skipped_at_larger_sizes_only():
    failed = {"ltlsym full": (25, 250)}
    assert not stylus.skipped("ltlsym full", (25, 250), failed, False)
    assert stylus.skipped("ltlsym full", (50, 500), failed, False)
    assert not stylus.skipped("ltlsym full", stylus.PUBLISHED_SIZE, failed, False)
    assert not stylus.skipped("ltlsym full", (50, 500), failed, True)
    assert not stylus.skipped("NuSMV", (400, 4000), failed, False)


def test_stuck_in_names_the_innermost_frames_of_the_first_dump():
    dump = ('Timeout (0:02:10)!\nThread 0x01 (most recent call first):\n'
            f'  File "{ROOT}/ltlsym/symbolic/relations.py", line 234 in _move_robots\n'
            f'  File "{ROOT}/ltlsym/symbolic/lasso.py", line 91 in layers\n'
            '  File "<string>", line 6 in <module>\n'
            'Timeout (0:02:15)!\nThread 0x01 (most recent call first):\n'
            '  File "/elsewhere/x.py", line 1 in f\n')
    assert stylus.stuck_in(dump, frames=2) == (
        "ltlsym/symbolic/relations.py:234 _move_robots < "
        "ltlsym/symbolic/lasso.py:91 layers")
    assert stylus.stuck_in("Traceback (most recent call last): ...") is None


def test_a_solved_run_gives_a_verified_row():
    problem = load_spec(ROOT / "specs" / "paper.yaml")
    row = stylus.run_ltlsym(problem, {"engine": "explicit", "prune": False}, 60)
    assert row["status"] == "ok" and row["verified"] is True
    assert row["cost"] == row["prefix_cost"] + problem.alpha * row["suffix_cost"]
    assert row["stylus_cost"] == pytest.approx(
        0.1 * row["prefix_cost"] + 0.9 * row["suffix_cost"])
    assert "seconds_translate" in row["phases"]
    assert all(k.startswith("seconds_") for k in row["phases"])
    line = stylus.table([{**row, "method": "explicit full", "robots": 3,
                          "regions": 22, "seed": 0}]).splitlines()[-1]
    longest = max(row["phases"], key=row["phases"].get).removeprefix("seconds_")
    assert " ok " in line and f" {longest}=" in line
