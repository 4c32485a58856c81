"""Explicit engine benchmark: product sizes and seconds per phase.

Cases: the paper's Section V case (alpha 1 and 10) and the scaling family of
N robots on n x n grids (4-neighbour, unit moves and stays), each robot
``G F`` its own target region, the whole team meeting ``G F`` at one of two
regions. Prints a table and writes ``benchmarks/results/explicit.json``.

    python benchmarks/explicit.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import ltlsym
from ltlsym.explicit import engine
from ltlsym.limits import Limits
from ltlsym.ltl.syntax import And, F, G, ap
from ltlsym.model.builders import grid_wts
from ltlsym.model.wts import Group, Problem
from ltlsym.plan import verify

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "explicit.json"
NAMES = ("r1", "r2", "r3", "r4", "r5")
MAX_JOINT_EDGES = 4e7  # nominal joint steps; bigger cases are skipped
PAPER_NBA = (ROOT / "specs" / "paper-nba.hoa").read_text()
"""A fixed 5-state automaton for the paper formula (case suffix ``/hoa5``), so
that its product sizes do not move with the translator."""


def corners(n: int) -> list[int]:
    return [1, n * n, n, n * n - n + 1]


def grid_problem(robots: int, n: int) -> Problem:
    """N robots on an n x n grid: start at a corner, G F the opposite corner,
    all meet G F at one of the two middle cells of the centre row."""
    starts = corners(n)
    names = NAMES[:robots]
    wts, task = {}, []
    for k, r in enumerate(names):
        start = starts[k % 4]
        target = n * n + 1 - start
        wts[r] = grid_wts(n, n, start, moves=4, move_cost=1, stay=True, stay_cost=1)
        task.append(G(F(ap(f"{r}@{target}"))))
    row = (n - 1) // 2
    meet = (row * n + (n - 1) // 2 + 1, row * n + n // 2 + 1 + (n % 2))
    meet = tuple(dict.fromkeys(min(m, n * n) for m in meet))
    return Problem(names, wts, And(*task), (Group(names, meet),), 1,
                   name=f"grid-{robots}x{n}x{n}")


def joint_edges(problem: Problem) -> float:
    total = 1.0
    for r in problem.robots:
        w = problem.wts[r]
        total *= len(w.moves)
    return total


def run(problem: Problem, alpha, timeout: float, hoa: str | None = None) -> dict:
    t0 = time.perf_counter()
    nba = ltlsym.translate(problem.formula) if hoa is None else ltlsym.read_hoa(hoa)
    t_translate = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        out = engine.solve(problem, nba, alpha=alpha, limits=Limits(timeout))
    except ltlsym.errors.ResourceLimit as exc:
        return {"case": problem.name, "alpha": alpha, "status": str(exc)}
    total = time.perf_counter() - t0
    if out.plan is not None:
        verify(problem, out.plan)
    s = out.stats
    return {"case": problem.name + ("" if hoa is None else "/hoa5"), "alpha": alpha,
            "status": "ok",
            "robots": len(problem.robots), "nba_states": nba.num_states,
            "nominal_states": problem.nominal_regions * nba.num_states,
            "reachable_states": s["reachable_states"],
            "reachable_edges": s["reachable_edges"],
            "cost": None if out.plan is None else out.plan.cost(alpha),
            "prefix_cost": None if out.plan is None else out.plan.prefix_cost,
            "suffix_cost": None if out.plan is None else out.plan.suffix_cost,
            "seconds_translate": round(t_translate, 4),
            "seconds_product": round(s["seconds_product"], 4),
            "seconds_scc": round(s["seconds_scc"], 4),
            "seconds_search": round(s["seconds_search"], 4),
            "seconds_solve": round(total, 4),
            "search_pops": s.get("search_pops")}


def cases(quick: bool):
    """The paper's case (both alphas, both automata) and the family; with
    ``quick`` one paper case and two small family members, seconds each."""
    paper = ltlsym.load_spec(ROOT / "specs" / "paper.yaml")
    yield paper, 1, None
    if quick:
        yield grid_problem(2, 4), 1, None
        yield grid_problem(3, 3), 1, None
        return
    yield paper, 10, None
    yield paper, 1, PAPER_NBA
    yield paper, 10, PAPER_NBA
    family = [(2, 4), (2, 6), (2, 8), (3, 3), (3, 4), (3, 5), (2, 10), (2, 12),
              (4, 3), (3, 6)]
    for robots, n in family:
        yield grid_problem(robots, n), 1, None


def main(argv=None) -> None:
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--quick", action="store_true")
    ap_.add_argument("--timeout", type=float, default=None,
                     help="seconds per case (default 120, quick 30)")
    ap_.add_argument("--out", type=Path, default=OUT)
    args = ap_.parse_args(argv)
    if args.timeout is None:
        args.timeout = 30.0 if args.quick else 120.0
    rows = []
    head = (f"{'case':<23} {'alpha':>5} {'nba':>4} {'reachable':>10} {'edges':>11} "
            f"{'cost':>7} {'product':>8} {'scc':>6} {'search':>7} {'total':>7}")
    print(head)
    print("-" * len(head))
    for problem, alpha, hoa in cases(args.quick):
        if joint_edges(problem) > MAX_JOINT_EDGES:
            rows.append({"case": problem.name, "alpha": alpha, "status": "skipped"})
            print(f"{problem.name:<23} skipped (too many joint steps)")
            continue
        row = run(problem, alpha, args.timeout, hoa)
        rows.append(row)
        if row["status"] != "ok":
            print(f"{row['case']:<23} {alpha:>5} {row['status']}")
            continue
        cost = "-" if row["cost"] is None else f"{row['cost']:g}"
        print(f"{row['case']:<23} {alpha:>5} {row['nba_states']:>4} "
              f"{row['reachable_states']:>10} {row['reachable_edges']:>11} {cost:>7} "
              f"{row['seconds_product']:>8.3f} {row['seconds_scc']:>6.3f} "
              f"{row['seconds_search']:>7.3f} {row['seconds_solve']:>7.3f}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"benchmark": "explicit", "rows": rows}, indent=1)
                        + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
