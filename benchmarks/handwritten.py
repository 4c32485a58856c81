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

Usage: ``python benchmarks/handwritten.py [--quick] [--timeout S] [--seeds N]
[--out FILE.json]``. Prints a table and writes
``benchmarks/results/handwritten.json`` (``handwritten-quick.json`` with
``--quick``, which runs only the smaller shapes), with the git revision.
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

from ltlsym.automata import _guards
from ltlsym.automata.translate import translate
from ltlsym.ltl.parser import parse

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

# (robots, cells): 200 conjuncts or so at the largest, smaller ones to show growth
SHAPES = ((3, 8), (3, 20), (3, 67), (5, 4), (5, 6), (5, 8), (5, 12), (5, 20),
          (10, 2), (10, 4), (20, 1))
QUICK_SHAPES = ((3, 20), (5, 4), (5, 8), (5, 20))
GUARD_ORDERS = ("formula", "region")  # before, after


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
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=str(ROOT))
    rec = {"robots": robots, "cells": cells,
           "conjuncts": robots * (robots - 1) // 2 * cells, "order": order,
           "guard_order": guard_order}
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
    return {**rec, **json.loads(proc.stdout.strip().splitlines()[-1])}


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


def revision() -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes to tracked files)."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "-uno"], cwd=ROOT,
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
    ap.add_argument("--timeout", type=float, default=20.0, metavar="S",
                    help="wall limit per translation in seconds (default 20)")
    ap.add_argument("--seeds", type=int, default=3, metavar="N",
                    help="random permutations per shape (seeds 0..N-1, default 3)")
    ap.add_argument("--out", type=Path, default=None, metavar="FILE.json",
                    help="where to write the results (default: "
                    "benchmarks/results/handwritten.json)")
    ap.add_argument("--one", nargs=4, help=argparse.SUPPRESS)
    return ap.parse_args(argv)


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    if args.one:
        robots, cells, order, guard_order = args.one
        print(json.dumps(run_one(int(robots), int(cells), order, guard_order)))
        return 0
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
