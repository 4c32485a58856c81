"""Limits and progress in every phase: the timeout ends a solve inside the
symbolic relation build and inside pruning's loop (child processes on
generated large problems; a bound on the child's wall time with generous
slack: limit tests, not speed tests), ``-v`` logs a line per phase, and the
progress reporter itself."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import pytest
from conftest import ltlsym_argv, run_child

from ltlsym.errors import ResourceLimit
from ltlsym.limits import Limits
from ltlsym.progress import Progress, count_text, phase, progress_text

ROOT = Path(__file__).resolve().parent.parent
PAPER = str(ROOT / "specs" / "paper.yaml")
SLACK = 30.0
"""Seconds a child may take beyond its timeout (start-up, a loaded machine);
without the checks these children run for minutes."""

CHILD = r'''
import logging, math, random, sys
import ltlsym
from ltlsym.ltl.parser import parse
from ltlsym.model.builders import graph_wts, grid_wts, with_initial
from ltlsym.model.wts import Problem

logging.basicConfig(stream=sys.stderr, level=logging.INFO,
                    format="%(name)s: %(message)s")
mode, timeout = sys.argv[1], float(sys.argv[2])
if mode == "full":
    # STyLuS*-like: 1,000 regions, 14 random neighbours each, Euclidean
    # costs (about 28 distinct costs out of every region), 100 robots
    rng = random.Random(1)
    n = 1000
    pos = [(rng.uniform(1, 1000), rng.uniform(1, 1000)) for _ in range(n)]
    edges = {}
    for a in range(n):
        for b in rng.sample(range(n), 14):
            if a != b and (b, a) not in edges:
                edges[a, b] = math.dist(pos[a], pos[b])
    base = graph_wts(list(range(n)), [[a, b, c] for (a, b), c in edges.items()], 0)
    names = [f"r{i}" for i in range(100)]
    team = " & ".join(f"r{i}@{rng.randrange(n)}" for i in range(0, 100, 5))
    task = parse(f"G F ({team}) & G F r1@{rng.randrange(n)}")
    wts = {r: with_initial(base, i) for i, r in enumerate(names)}
    problem = Problem(tuple(names), wts, task)
    result = ltlsym.solve(problem, engine="symbolic", prune=False, timeout=timeout)
else:
    # no stay moves on a bipartite grid: r can never be at 1 twice in a row,
    # so Algorithm 1 grows region by region (the full check is off)
    w = grid_wts(150, 150, 1, stay=False)
    problem = Problem(("r",), {"r": w}, parse("G F (r@1 & X r@1)"))
    result = ltlsym.solve(problem, engine="explicit", timeout=timeout,
                          full_check=False)
print(result.status, result.message)
sys.exit(3 if result.status == "resource limit" else 0)
'''


def solve_child(mode: str, timeout: float):
    return run_child([sys.executable, "-c", CHILD, mode, str(timeout)], timeout=240)


def started(err: str) -> list[str]:
    return [x for x in err.splitlines() if ": start" in x]


def test_timeout_ends_the_relation_build():
    # 8 s: the encoding before it takes 1-4 s on a loaded machine; the
    # relation build, past 900 s
    run = solve_child("full", 8)
    assert run.code == 3, run.err[-2000:]
    assert "time limit of 8 s" in run.out
    assert started(run.err)[-1].endswith("relation build: start, 100 robots")
    assert run.seconds < 8 + SLACK


def test_timeout_ends_the_growth_loop_of_pruning():
    run = solve_child("grow", 3)
    assert run.code == 3, run.err[-2000:]
    assert "time limit of 3 s" in run.out
    lines = run.err.splitlines()
    assert any("prune: iteration 10:" in x for x in lines)
    assert not any("prune: done" in x for x in lines)
    assert run.seconds < 3 + SLACK


PHASES_PRUNED = ("load", "objective", "translate", "prune",
                 "prune: initial reduced wTSs", "solve", "relation build",
                 "reachability", "fair states", "prefix search", "cycle search")
PHASES_EXPLICIT = ("load", "objective", "translate", "solve", "product build",
                   "fair cores", "cycle search")


@pytest.mark.parametrize("args, phases", [
    (("--engine", "symbolic"), PHASES_PRUNED),
    (("--no-prune", "--engine", "explicit"), PHASES_EXPLICIT)])
def test_verbose_logs_a_line_per_phase(args, phases):
    run = run_child(ltlsym_argv("plan", PAPER, "-v", *args), timeout=120)
    assert run.code == 0, run.err
    said = [x.split(": ", 1)[1] for x in run.err.splitlines() if "s ltlsym." in x]
    for name in phases:
        assert any(x.startswith(f"{name}: start") for x in said), (name, run.err)
    if not args:
        assert any(x.startswith("prune: candidate 1: ") for x in said)
        assert any(x.startswith("prune: done in ") for x in said)
    quiet = run_child(ltlsym_argv("plan", PAPER, *args), timeout=120)
    assert quiet.code == 0 and quiet.err == ""


# --- the reporter -----------------------------------------------------------


def test_progress_lines_come_at_most_every_period(caplog):
    logger = logging.getLogger("ltlsym.test")
    with caplog.at_level(logging.INFO, logger="ltlsym"):
        eager = Progress(logger, "build", 10, every=0)
        for k in range(3):
            eager(k, f"robot {k}")
        lazy = Progress(logger, "other", None, every=3600)
        for k in range(100):
            lazy(k)
    lines = [r.getMessage() for r in caplog.records]
    assert [x.rsplit(",", 1)[0] for x in lines] == [
        "build: 0/10 (0 %), robot 0", "build: 1/10 (10 %), robot 1",
        "build: 2/10 (20 %), robot 2"]
    assert eager.lines == 3 and lazy.lines == 0


def test_progress_checks_the_limits():
    progress = Progress(logging.getLogger("ltlsym.test"), "x", limits=Limits(0))
    with pytest.raises(ResourceLimit):
        progress(1)


def test_phase_logs_its_start_and_its_end(caplog):
    logger = logging.getLogger("ltlsym.test")
    with caplog.at_level(logging.INFO, logger="ltlsym"):
        with phase(logger, "walk", "3 robots"):
            pass
        with pytest.raises(ResourceLimit), phase(logger, "run"):
            raise ResourceLimit("time")
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0] == "walk: start, 3 robots"
    assert lines[1].startswith("walk: done in ") and lines[1].endswith(" s")
    assert lines[2] == "run: start"
    assert lines[3].startswith("run: stopped after ")


def test_counts_and_fractions_read_well():
    assert progress_text(3, 4) == "3/4 (75 %)"
    assert progress_text(3, None) == "3"
    assert progress_text(3, 4, "robots") == "3/4 robots (75 %)"
    assert progress_text(3, None, "layers") == "3 layers"
    assert count_text(999_999) == "999999"
    assert count_text(7 * 10**301) == "7.0e301"  # beyond the floats


# --- every loop of the relation build checks the limits -----------------------


def test_relation_build_checks_the_limits():
    from ltlsym.ltl.parser import parse
    from ltlsym.model.builders import graph_wts
    from ltlsym.model.wts import Problem
    from ltlsym.objective import objective
    from ltlsym.symbolic import relations
    from ltlsym.symbolic.bdd import make_backend
    from ltlsym.symbolic.encoding import Encoding

    n = 70
    edges = [[a, b, a * n + b + 1] for a in range(n) for b in range(a + 1, n)]
    w = graph_wts(list(range(n)), edges, 0)
    problem = Problem(("a", "b"), {"a": w, "b": w}, parse("G F a@3 & G F b@4"))
    enc = Encoding.build(problem, objective(problem.formula).nba,
                         make_backend(None, False, None).bdd)
    a = relations.robot_classes(enc, "a")
    assert len(a) > 64  # every move has a cost of its own
    with pytest.raises(ResourceLimit):
        relations.robot_classes(enc, "b", Limits(0))
    with pytest.raises(ResourceLimit):
        relations.combine(a, a, enc.bdd, Limits(0))
    with pytest.raises(ResourceLimit):
        relations.cluster_robots(enc, limits=Limits(0))


def test_timeout_ends_the_events_search_with_a_plan_or_a_limit():
    """The same team by default (auto: the events engine): within the limit
    it returns a verified plan with a bound, or the limit (exit 3)."""
    run = run_child([sys.executable, "-c", CHILD.replace(
        'engine="symbolic", ', ''), "full", "8"], timeout=240)
    assert run.code in (0, 3), run.err[-2000:]
    assert run.seconds < 8 + SLACK
