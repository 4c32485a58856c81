"""Collision avoidance written by hand: translation time against the order
of the conjuncts, with the guards' BDD variable order by region then robot
beside the order in which the formula first names the propositions.

The family: ``G !(ri@k & rj@k)`` for every pair of ``robots`` and every one of
``cells`` cells (``pairs x cells`` conjuncts), written

- ``cell``: cell by cell (every pair at cell 1, then at cell 2, ...);
- ``pair``: pair by pair (robots 1 and 2 at every cell, then 1 and 3, ...);
- ``random-S``: the conjuncts shuffled with seed ``S``.

Each translation (``ltlsym.automata.translate.translate``) runs in a fresh
interpreter killed after ``--timeout`` seconds, once per guard order:
``region`` (the translator's) and ``formula`` (first appearance, the order
before; a shape that reached the limit is not run larger in that order).

With ``--solve``, the engines' side: teams on a grid whose task is a ``G F``
target per robot and the hand-written conjuncts over some cells, under
collision rules among a subset of the robots, solved by the symbolic engine
alone and wrapped in ``ltlsym.lazy.LazyCollisions`` (as ``ltlsym.solve`` runs
it), once per conjunct order: ``cell``, ``pair`` (the ``G F`` conjuncts
first, robot by robot, one rule's robots in problem order) and ``random-S``
(every conjunct shuffled, the atoms of each safety conjunct, the rules and the
robots of each rule too). Each run reports CPU seconds, the cost, the
engine's ``bdd_*`` statistics and its robot order (``--code DIR`` runs another
checkout's ltlsym, for a before and after).

Usage: ``python benchmarks/handwritten.py [--quick] [--solve] [--timeout S]
[--seeds N] [--code DIR] [--out FILE.json]``. Prints a table and writes
``benchmarks/results/handwritten.json`` (``handwritten-quick.json`` with
``--quick``, which runs only the smaller shapes; ``handwritten-solve.json``
with ``--solve``), with the git revision.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

from translate import write_json  # benchmarks/translate.py: whole or not at all

from ltlsym import api
from ltlsym.automata import _guards
from ltlsym.automata.translate import translate
from ltlsym.engines import engine_module
from ltlsym.lazy import LazyCollisions
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse
from ltlsym.model.builders import grid_wts
from ltlsym.model.collisions import Collisions
from ltlsym.model.wts import Problem
from ltlsym.symbolic.encoding import robot_order

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

# (robots, cells): 200 conjuncts or so at the largest, smaller ones to show growth
SHAPES = ((3, 8), (3, 20), (3, 67), (5, 4), (5, 6), (5, 8), (5, 12), (5, 20),
          (10, 2), (10, 4), (20, 1))
QUICK_SHAPES = ((3, 20), (5, 4), (5, 8), (5, 20))
GUARD_ORDERS = ("formula", "region")  # before, after
# (grid side, robots, hand-written cells, robots under the collision rules)
SOLVE_SHAPES = ((4, 3, 6, 2), (4, 4, 6, 3), (5, 4, 8, 3), (5, 5, 6, 3))
QUICK_SOLVE_SHAPES = ((4, 3, 6, 2), (4, 4, 6, 3))
SOLVERS = ("symbolic", "lazy")


def conjuncts(robots: int, cells: int, order: str) -> list[tuple[int, int, int]]:
    """``(i, j, k)`` for ``G !(ri@k & rj@k)``, in the ``order`` named."""
    pairs = list(itertools.combinations(range(1, robots + 1), 2))
    if order == "pair":
        return [(i, j, k) for i, j in pairs for k in range(1, cells + 1)]
    out = [(i, j, k) for k in range(1, cells + 1) for i, j in pairs]
    if order == "cell":
        return out
    kind, _, seed = order.partition("-")
    if kind != "random" or not seed.isdigit():
        raise ValueError(f"unknown conjunct order: {order!r}")
    random.Random(int(seed)).shuffle(out)
    return out


def formula_text(robots: int, cells: int, order: str) -> str:
    return " & ".join(f"G !(r{i}@{k} & r{j}@{k})"
                      for i, j, k in conjuncts(robots, cells, order))


def run_one(robots: int, cells: int, order: str, guard_order: str) -> dict:
    """Translate one formula in this process with the guards' order set."""
    _guards.ORDER = guard_order
    f = parse(formula_text(robots, cells, order))
    t0, c0 = time.perf_counter(), time.process_time()
    nba = translate(f)
    return {"status": "ok", "seconds": time.perf_counter() - t0,
            "cpu_s": time.process_time() - c0, "states": nba.num_states,
            "edges": len(nba.edges)}


def run_child(robots: int, cells: int, order: str, guard_order: str,
              timeout: float) -> dict:
    """``run_one`` in a fresh interpreter, killed after ``timeout`` seconds."""
    cmd = [sys.executable, __file__, "--one", str(robots), str(cells), order,
           guard_order]
    rec = {"robots": robots, "cells": cells,
           "conjuncts": robots * (robots - 1) // 2 * cells, "order": order,
           "guard_order": guard_order}
    return in_child(cmd, rec, timeout, ROOT)


def in_child(cmd: list[str], rec: dict, timeout: float, code: Path,
             timed: bool = False) -> dict:
    """``rec`` with what ``cmd`` (a fresh interpreter, ``code`` on its path)
    prints last as JSON, or why it printed nothing (killed after ``timeout``
    seconds, or an error); with ``timed`` the child's wall seconds too."""
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=str(code))
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              cwd=ROOT, env=env)
    except subprocess.TimeoutExpired:
        return {**rec, "status": "timeout", "seconds": time.perf_counter() - t0}
    if proc.returncode != 0:
        tail = (proc.stderr or "").strip().splitlines()[-1:]
        return {**rec, "status": "error",
                "message": " | ".join(tail) or f"exit code {proc.returncode}"}
    seconds = {"seconds": time.perf_counter() - t0} if timed else {}
    return {**rec, **seconds, **json.loads(proc.stdout.strip().splitlines()[-1])}


# --- the engines' side: hand-written conjuncts beside collision rules ---------------

def team_problem(side: int, robots: int, cells: int, ruled: int,
                 order: str) -> Problem:
    """``robots`` on a ``side x side`` grid, starts and targets on the border
    (robot ``i`` starts where robot ``i+1`` wants to be, so that they cross),
    ``G F ri@t_i`` each, ``G !(ri@k & rj@k)`` for every pair and the ``cells``
    cells from 2 on, and a vertex and a swap rule among the first ``ruled``
    robots; written in ``order`` (module doc)."""
    n = side * side
    border = [1, n, side, n - side + 1, 2, n - 1, side + 1, n - side][:robots]
    names = [f"r{i}" for i in range(1, robots + 1)]
    wts = {r: grid_wts(side, side, s) for r, s in zip(names, border, strict=True)}
    targets = border[1:] + border[:1]
    live = [f"G F r{i}@{t}" for i, t in zip(range(1, robots + 1), targets,
                                             strict=True)]
    safe = [(i, j, k + 1) for i, j, k in conjuncts(robots, cells, order)]
    rules = [Collisions(tuple(names[:ruled]), True, False),
             Collisions(tuple(names[:ruled]), False, True)]
    if not order.startswith("random"):
        parts = live + [f"G !(r{i}@{k} & r{j}@{k})" for i, j, k in safe]
    else:
        rnd = random.Random(int(order.partition("-")[2]))
        flip = [rnd.random() < 0.5 for _ in safe]
        parts = live + [f"G !(r{j}@{k} & r{i}@{k})" if f else
                        f"G !(r{i}@{k} & r{j}@{k})"
                        for (i, j, k), f in zip(safe, flip, strict=True)]
        rnd.shuffle(parts)
        rules = [Collisions(tuple(rnd.sample(rule.robots, len(rule.robots))),
                            rule.vertex, rule.swap) for rule in rules]
        rnd.shuffle(rules)
    return Problem(tuple(names), wts, parse(" & ".join(parts)),
                   collisions=tuple(rules), name=f"{robots} robots, {order}")


def solve_one(side: int, robots: int, cells: int, ruled: int, order: str,
              solver: str, timeout: float) -> dict:
    """Solve one team problem in this process: the symbolic engine alone, or
    wrapped in ``LazyCollisions``."""
    problem = team_problem(side, robots, cells, ruled, order)
    engine = engine_module("symbolic")
    if solver == "lazy":
        engine = LazyCollisions(engine)
    c0 = time.process_time()
    objective = api.objective(problem)
    out = engine.solve(problem, objective, alpha=1, limits=Limits(timeout=timeout))
    cpu = time.process_time() - c0
    plan = out.plan
    keep = ("bdd_", "collision_rounds", "clusters")
    return {"status": "ok" if plan is not None else "no plan", "cpu_s": cpu,
            "cost": None if plan is None else plan.cost(1),
            "robot_order": list(robot_order(problem)),
            "marks": [str(m) for m in objective.marks],
            **{k: v for k, v in out.stats.items() if k.startswith(keep)}}


def solve_child(shape: tuple[int, int, int, int], order: str, solver: str,
                timeout: float, code: Path) -> dict:
    """``solve_one`` in a fresh interpreter (``code`` on its path), killed
    after ``timeout`` seconds (the solve's own limit is that too)."""
    side, robots, cells, ruled = shape
    cmd = [sys.executable, __file__, "--one-solve", *map(str, shape), order, solver,
           str(timeout)]
    rec = {"side": side, "robots": robots, "cells": cells, "ruled": ruled,
           "conjuncts": robots * (robots - 1) // 2 * cells, "order": order,
           "solver": solver}
    return in_child(cmd, rec, timeout + 5, code, timed=True)


def solve_line(rec: dict | None) -> str:
    if rec is None:
        return (f"{'grid':>4} {'rob':>3} {'conj':>4} {'order':>9} {'solver':>8} "
                f"{'status':>8} {'cost':>5} {'cpu s':>7} {'rel':>6} {'peak':>9}  order")
    cpu = (f"{rec['cpu_s']:.2f}" if "cpu_s" in rec else
           f">{rec['seconds']:.0f}" if rec["status"] == "timeout" else "error")
    return (f"{rec['side']:>4} {rec['robots']:>3} {rec['conjuncts']:>4} "
            f"{rec['order']:>9} {rec['solver']:>8} {rec['status']:>8} "
            f"{rec.get('cost', '-')!s:>5} {cpu:>7} "
            f"{rec.get('bdd_relation_nodes', '-')!s:>6} "
            f"{rec.get('bdd_peak_nodes', '-')!s:>9}  "
            f"{' '.join(rec.get('robot_order', []))}")


def measure_solve(shapes, seeds: int, timeout: float, code: Path) -> list[dict]:
    """Every team shape in every conjunct order, by both solvers."""
    rows = []
    print(solve_line(None), flush=True)
    for shape in shapes:
        for order in orders(seeds):
            for solver in SOLVERS:
                rec = solve_child(shape, order, solver, timeout, code)
                rows.append(rec)
                print(solve_line(rec), flush=True)
    return rows


def solve_summary(rows: list[dict]) -> dict:
    """Per shape and solver: the CPU seconds' range over the orders, and
    whether every order gave the same cost, robot order and relation size."""
    out = {}
    for key in dict.fromkeys((r["side"], r["robots"], r["cells"], r["ruled"],
                              r["solver"]) for r in rows):
        runs = [r for r in rows if (r["side"], r["robots"], r["cells"], r["ruled"],
                                    r["solver"]) == key]
        ok = [r for r in runs if "cpu_s" in r]
        cpu = [r["cpu_s"] for r in ok]
        out["{0}x{0} {1} robots {2} cells {3} ruled {4}".format(*key)] = {
            "runs": len(runs), "ok": len(ok),
            "cpu_s_min": min(cpu, default=None), "cpu_s_max": max(cpu, default=None),
            "costs": sorted({r["cost"] for r in ok}, key=repr),
            "robot_orders": len({tuple(r["robot_order"]) for r in ok}),
            "relation_nodes": sorted({r.get("bdd_relation_nodes") for r in ok},
                                     key=repr)}
    return out


def solve_main(args: argparse.Namespace) -> int:
    shapes = QUICK_SOLVE_SHAPES if args.quick else SOLVE_SHAPES
    code = (args.code or ROOT).resolve()
    rows = measure_solve(shapes, args.seeds, args.timeout, code)
    stats = solve_summary(rows)
    print()
    for k, v in stats.items():
        print(f"{k}: {v}")
    out = args.out or RESULTS / ("handwritten-solve-quick.json" if args.quick
                                 else "handwritten-solve.json")
    write_json(out, {
        "family": "robots on a grid, G F a target each, G !(ri@k & rj@k) for "
                  "every pair over some cells, a vertex and a swap rule among "
                  "the first robots; conjuncts cell by cell, pair by pair, or "
                  "shuffled (seeded) with the atoms, rules and rule robots",
        "revision": revision(ROOT), "code": str(code),
        "code_revision": revision(code), "quick": args.quick,
        "timeout_s": args.timeout, "seeds": args.seeds,
        "solvers": {"symbolic": "engine_module('symbolic').solve",
                    "lazy": "LazyCollisions(symbolic).solve, as ltlsym.solve"},
        "summary": stats, "runs": rows})
    shown = out.relative_to(ROOT) if out.is_relative_to(ROOT) else out
    print(f"\nwrote {shown}")
    return 0


def orders(seeds: int) -> list[str]:
    return ["cell", "pair", *(f"random-{s}" for s in range(seeds))]


def measure(shapes, seeds: int, timeout: float) -> list[dict]:
    """Every shape in every conjunct order and guard order; a (robots, conjunct
    order, guard order) that reached the limit is skipped on more cells."""
    rows, failed = [], set()
    print(row_line(None), flush=True)
    for robots, cells in shapes:
        for order in orders(seeds):
            for guard_order in GUARD_ORDERS:
                key = (robots, order, guard_order)
                if key in failed:
                    rec = {"robots": robots, "cells": cells,
                           "conjuncts": robots * (robots - 1) // 2 * cells,
                           "order": order, "guard_order": guard_order,
                           "status": "skipped"}
                else:
                    rec = run_child(robots, cells, order, guard_order, timeout)
                    if rec["status"] != "ok":
                        failed.add(key)
                rows.append(rec)
                print(row_line(rec), flush=True)
    return rows


def _secs(rec: dict | None) -> str:
    if rec is None or rec["status"] == "skipped":
        return "-"
    if rec["status"] != "ok":
        return f">{rec['seconds']:.0f}" if rec["status"] == "timeout" else "error"
    return f"{rec['seconds']:.3f}"


def row_line(rec: dict | None) -> str:
    if rec is None:
        return (f"{'robots':>6} {'cells':>5} {'conj':>5} {'order':>9} "
                f"{'guards':>8} {'status':>8} {'states':>6} {'edges':>5} {'s':>8}")
    return (f"{rec['robots']:>6} {rec['cells']:>5} {rec['conjuncts']:>5} "
            f"{rec['order']:>9} {rec['guard_order']:>8} {rec['status']:>8} "
            f"{rec.get('states', '-'):>6} {rec.get('edges', '-'):>5} "
            f"{_secs(rec):>8}")


def table(rows: list[dict]) -> str:
    """Seconds per shape and conjunct order: first appearance, then region-major."""
    by = {(r["robots"], r["cells"], r["order"], r["guard_order"]): r for r in rows}
    cases = list(dict.fromkeys((r["robots"], r["cells"], r["order"]) for r in rows))
    head = (f"{'robots':>6} {'cells':>5} {'conj':>5} {'order':>9} "
            f"{'formula s':>10} {'region s':>9}")
    lines = [head, "-" * len(head)]
    for robots, cells, order in cases:
        before = by.get((robots, cells, order, "formula"))
        after = by.get((robots, cells, order, "region"))
        conj = robots * (robots - 1) // 2 * cells
        lines.append(f"{robots:>6} {cells:>5} {conj:>5} {order:>9} "
                     f"{_secs(before):>10} {_secs(after):>9}")
    return "\n".join(lines)


def summary(rows: list[dict]) -> dict:
    """The worst region-major time, and the worst at or below 200 conjuncts."""
    after = [r for r in rows if r["guard_order"] == "region"]
    ok = [r for r in after if r["status"] == "ok"]
    upto = [r["seconds"] for r in ok if r["conjuncts"] <= 200]
    return {"region_runs": len(after), "region_ok": len(ok),
            "region_max_s": max((r["seconds"] for r in ok), default=None),
            "region_max_s_upto_200": max(upto, default=None),
            "formula_limit_reached": sum(r["guard_order"] == "formula"
                                         and r["status"] in ("timeout", "skipped")
                                         for r in rows)}


def revision(root: Path = ROOT) -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes to tracked files)."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root,
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "-uno"], cwd=root,
                               capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return rev + ("+dirty" if dirty.strip() else "")


def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="benchmarks/handwritten.py",
        description="Translation times of hand-written collision conjuncts in "
        "three orders, guards by first appearance and by region (table on "
        "stdout, JSON file).")
    ap.add_argument("--quick", action="store_true",
                    help="only the smaller shapes; writes handwritten-quick.json")
    ap.add_argument("--timeout", type=float, default=None, metavar="S",
                    help="wall limit per translation in seconds (default 20), "
                    "per solve with --solve (default 120)")
    ap.add_argument("--seeds", type=int, default=3, metavar="N",
                    help="random permutations per shape (seeds 0..N-1, default 3)")
    ap.add_argument("--out", type=Path, default=None, metavar="FILE.json",
                    help="where to write the results (default: "
                    "benchmarks/results/handwritten.json)")
    ap.add_argument("--solve", action="store_true",
                    help="solve teams with the conjuncts beside collision rules "
                    "(symbolic engine, alone and lazy); writes handwritten-solve.json")
    ap.add_argument("--code", type=Path, default=None, metavar="DIR",
                    help="with --solve: the checkout whose ltlsym the runs use "
                    "(default this one)")
    ap.add_argument("--one", nargs=4, help=argparse.SUPPRESS)
    ap.add_argument("--one-solve", nargs=7, help=argparse.SUPPRESS)
    return ap.parse_args(argv)


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    if args.one:
        robots, cells, order, guard_order = args.one
        print(json.dumps(run_one(int(robots), int(cells), order, guard_order)))
        return 0
    if args.one_solve:
        *shape, order, solver, timeout = args.one_solve
        print(json.dumps(solve_one(*map(int, shape), order, solver, float(timeout))))
        return 0
    if args.solve:
        args.timeout = 120.0 if args.timeout is None else args.timeout
        return solve_main(args)
    args.timeout = 20.0 if args.timeout is None else args.timeout
    shapes = QUICK_SHAPES if args.quick else SHAPES
    rows = measure(shapes, args.seeds, args.timeout)
    print()
    print(table(rows))
    stats = summary(rows)
    print()
    for k, v in stats.items():
        print(f"{k:>24}: {v:.3f}" if isinstance(v, float) else f"{k:>24}: {v}")
    out = args.out or RESULTS / ("handwritten-quick.json" if args.quick
                                 else "handwritten.json")
    write_json(out, {
        "family": "G !(ri@k & rj@k) for every pair of robots and every cell; "
                  "conjuncts cell by cell, pair by pair, or shuffled (seeded)",
        "revision": revision(), "quick": args.quick, "timeout_s": args.timeout,
        "seeds": args.seeds, "guard_orders": {
            "formula": "first appearance in the formula (before)",
            "region": "region-major, then robot (ltlsym.automata._guards)"},
        "summary": stats, "runs": rows})
    shown = out.relative_to(ROOT) if out.is_relative_to(ROOT) else out
    print(f"\nwrote {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
