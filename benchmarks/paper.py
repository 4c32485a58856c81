"""Pruning (Algorithm 1) on the paper's case study and on the scaling family.

Part 1, ``specs/paper.yaml`` (Section V of the paper): both engines, on the full
model and pruned (our default: one meeting region chosen, targets ordered to
minimise ``|Q~_i|``; and the paper's own construction: every positive
proposition, targets in the order given), with our sizes beside the paper's
(``|Q~_r| = 7, |Q~_g| = 6, |Q~_b| = 9``, 2,268 reduced product states instead
of 93,750; their NBA had 6 states and their 93,750 = 25^3 * 6 counts the three
obstacle cells, ours counts the 22 free regions only).

Part 2, the scaling family of ``benchmarks/engines.py`` (N robots on an ``n x n``
grid, ``G F own target & (G F meet_1 | G F meet_2)``, solved for the objective
``ltlsym.solve`` builds, as engines.py does by default): per engine the full
and the pruned solve, pruning's speed-up and its optimality gap.

Prints tables; writes ``benchmarks/results/paper.json``.

    python benchmarks/paper.py [--budget S] [--quick] [--sizes 2x5 3x10 ...]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
RESULTS = ROOT / "benchmarks" / "results" / "paper.json"
SPEC = ROOT / "specs" / "paper.yaml"
PAPER = {"reduced_regions": {"r": 7, "g": 6, "b": 9}, "nba_states": 6,
         "reduced_product_states": 2268, "product_states": 93750,
         "regions": {"r": 25, "g": 25, "b": 25}}
VARIANTS = {  # name -> solve options
    "full": {"prune": False},
    "pruned": {"prune": True},
    "pruned, paper's Pi": {"prune": True, "disjuncts": "all", "order": "given"},
    "pruned, paper's Pi, min order": {"prune": True, "disjuncts": "all",
                                      "order": "min"},
}
MAX_MEMORY = 6 * 2**30  # bytes per solve
SKIPPED = {"status": "skipped", "seconds": None, "cost": None,
           "reduced_regions": None, "prune_iterations": None,
           "product_states": None, "reduced_product_states": None}
DEFAULT_SIZES = ("1x5", "2x5", "3x5", "2x10", "3x10", "4x10")
QUICK_SIZES = ("1x5", "2x5", "2x10")  # seconds each (3x5: explicit full ~9 s)


def run(problem, engine: str, options: dict, budget: float, nba=None) -> dict:
    """One solve through the public API; the row of the tables."""
    import ltlsym

    t0, c0 = time.perf_counter(), time.process_time()
    try:
        res = ltlsym.solve(problem, engine=engine, timeout=budget, nba=nba,
                           max_memory=MAX_MEMORY, **options)
    except MemoryError:
        return {"engine": engine, "pruned": options.get("prune", True),
                "status": "out of memory", "seconds": time.perf_counter() - t0,
                "cpu_seconds": time.process_time() - c0,
                **dict.fromkeys(("satisfiable", "cost", "prefix_cost", "suffix_cost",
                                 "reduced_regions", "prune_iterations",
                                 "product_states", "reduced_product_states",
                                 "reachable_states")),
                "regions": {r: len(problem.wts[r]) for r in problem.robots}}
    st = res.stats
    pruned = res.pruned
    return {
        "engine": engine, "pruned": pruned, "status": res.status,
        "satisfiable": res.satisfiable, "cost": res.cost,
        "prefix_cost": res.prefix_cost, "suffix_cost": res.suffix_cost,
        "optimal_over": res.optimal_over,
        "nba_states": st.get("nba_states"),
        "regions": {r: len(problem.wts[r]) for r in problem.robots},
        "reduced_regions": st.get("reduced_regions"),
        "initial_reduced_regions": st.get("initial_reduced_regions"),
        "prune_iterations": st.get("prune_iterations"),
        "product_states": st.get("product_states"),
        "reduced_product_states": st.get("reduced_product_states"),
        "reachable_states": st.get("reachable_states"),
        "seconds_prune": st.get("seconds_prune"),
        "seconds": time.perf_counter() - t0,
        "cpu_seconds": time.process_time() - c0,
    }


def _fmt(x, spec="{:.3g}") -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return str(int(x)) if x.is_integer() else spec.format(x)
    if isinstance(x, dict):
        return " ".join(f"{k}{v}" for k, v in x.items())
    return str(x)


def paper_table(rows: list[dict]) -> str:
    head = ("variant", "engine", "cost", "pre+suf", "|Q~_i|", "iter", "nominal",
            "reachable", "seconds")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        nominal = r["reduced_product_states"] if r["pruned"] else r["product_states"]
        cells = (r["variant"], r["engine"], _fmt(r["cost"]),
                 f"{_fmt(r['prefix_cost'])}+{_fmt(r['suffix_cost'])}",
                 _fmt(r["reduced_regions"] if r["pruned"] else r["regions"]),
                 _fmt(r["prune_iterations"]), _fmt(nominal),
                 _fmt(r["reachable_states"]), _fmt(r["seconds"]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def comparison(rows: list[dict]) -> str:
    """Our sizes beside the paper's (from the default pruned symbolic run)."""
    ours = next(r for r in rows if r["variant"] == "pruned")
    paper_pi = next(r for r in rows if r["variant"] == "pruned, paper's Pi")
    q = ours["reduced_regions"]
    qp = paper_pi["reduced_regions"]
    lines = ["| quantity | paper | ltlsym (default) | ltlsym (paper's Pi) |",
             "|---|---|---|---|"]
    for robot in ("r", "g", "b"):
        lines.append(f"| |Q~_{robot}| | {PAPER['reduced_regions'][robot]} | "
                     f"{q[robot]} | {qp[robot]} |")
    lines.append(f"| |Q_i| | 25 | {ours['regions']['r']} (free regions) | |")
    lines.append(f"| NBA states | {PAPER['nba_states']} | {ours['nba_states']} | |")
    lines.append(f"| full product | {PAPER['product_states']:,} | "
                 f"{ours['product_states']:,} | |")
    lines.append(f"| reduced product (nominal) | {PAPER['reduced_product_states']:,} | "
                 f"{ours['reduced_product_states']:,} | "
                 f"{paper_pi['reduced_product_states']:,} |")
    lines.append(f"| reduced product (reachable) | - | {ours['reachable_states']} | "
                 f"{paper_pi['reachable_states']} |")
    return "\n".join(lines)


def engines() -> tuple[str, ...]:
    """The engines of every row: each registered one that searches itself (the
    auto engine hands its problems to them)."""
    from ltlsym.engines import engine_names

    return engine_names(delegates=False, exact=True)


def scaling_rows(sizes, budget: float) -> list[dict]:
    from engines import family_problem

    from ltlsym.api import objective

    rows, failed = [], set()
    for size in sizes:
        robots, n = (int(x) for x in size.split("x"))
        problem = family_problem(robots, n)
        nominal = problem.nominal_regions * objective(problem).nba.num_states
        for eng in engines():
            if (eng, "full") in failed:
                full = {**SKIPPED, "product_states": nominal}
            else:
                full = run(problem, eng, {"prune": False}, budget)
            pruned = (SKIPPED if (eng, "pruned") in failed
                      else run(problem, eng, {"prune": True}, budget))
            for kind, r in (("full", full), ("pruned", pruned)):
                if r["status"] != "ok":
                    failed.add((eng, kind))  # larger sizes would fail too
            both = full["cost"] is not None and pruned["cost"] is not None
            row = {"size": size, "robots": robots, "grid": n, "engine": eng,
                   "full": full, "pruned": pruned,
                   "speedup": (full["seconds"] / pruned["seconds"]
                               if full["status"] == pruned["status"] == "ok"
                               else None),
                   "gap": pruned["cost"] - full["cost"] if both else None}
            rows.append(row)
            print(scaling_table([row]).splitlines()[-1], flush=True)
    return rows


def scaling_table(rows: list[dict]) -> str:
    head = ("N x n", "engine", "full nominal", "reduced nominal", "|Q~_i| max",
            "iter", "full s", "pruned s", "speed-up", "full cost", "pruned cost",
            "gap")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        f, p = r["full"], r["pruned"]
        qmax = max(p["reduced_regions"].values()) if p["reduced_regions"] else None
        full_s = _fmt(f["seconds"])
        if f["status"] not in ("ok", "skipped"):
            full_s = f"{f['status']} ({full_s} s)"
        elif f["status"] == "skipped":
            full_s = "skipped"
        pruned_s = _fmt(p["seconds"]) if p["status"] == "ok" else p["status"]
        cells = (r["size"], r["engine"], _fmt(f["product_states"]),
                 _fmt(p["reduced_product_states"]), _fmt(qmax),
                 _fmt(p["prune_iterations"]), full_s, pruned_s,
                 _fmt(r["speedup"]), _fmt(f["cost"]), _fmt(p["cost"]), _fmt(r["gap"]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=float, default=120.0, help="seconds per solve")
    ap.add_argument("--quick", action="store_true", help="fewer scaling sizes")
    ap.add_argument("--sizes", nargs="*", default=None,
                    help="scaling configurations ROBOTSxGRID (default: "
                    + " ".join(DEFAULT_SIZES) + ")")
    ap.add_argument("--out", default=str(RESULTS))
    args = ap.parse_args(argv)
    import ltlsym

    problem = ltlsym.load_spec(SPEC)
    rows = []
    for variant, options in VARIANTS.items():
        for eng in engines():
            row = run(problem, eng, options, args.budget)
            row["variant"] = variant
            rows.append(row)
    print("paper case study (specs/paper.yaml)\n")
    print(paper_table(rows))
    print()
    print(comparison(rows))
    ok = all(r["reduced_product_states"] <= PAPER["reduced_product_states"]
             for r in rows if r["variant"] == "pruned")
    print(f"\nreduced product no larger than the paper's 2,268: {ok}")
    costs = {r["cost"] for r in rows if r["variant"] == "full"}
    print(f"full-model optimum (both engines): {sorted(costs)}")
    sizes = args.sizes if args.sizes is not None else (
        QUICK_SIZES if args.quick else DEFAULT_SIZES)
    print("\nscaling family (benchmarks/engines.py), full vs pruned\n")
    scale = scaling_rows(sizes, args.budget)
    print()
    print(scaling_table(scale))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({
        "paper_reference": PAPER,
        "paper": rows,
        "paper_reduced_no_larger": ok,
        "scaling": scale,
        "budget_seconds": args.budget,
        "machine": {"python": platform.python_version(),
                    "platform": platform.platform()},
    }, indent=1, default=_json_default))
    print(f"\nwrote {out}")
    return 0


def _json_default(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return str(x)


if __name__ == "__main__":
    sys.exit(main())
