"""Explicit vs symbolic engine on the scaling family, side by side.

The family: ``N`` robots on an obstacle-free ``n x n`` grid (4-neighbour moves
and stays, every move costing 1); robot ``i`` starts at a cell spread over the
grid and must visit its own target infinitely often, and the whole team must
meet infinitely often at one of two central regions:

    G F t_1 & ... & G F t_N & (G F meet_1 | G F meet_2)

Both engines solve the exact optimum of the full model (no pruning) over the
same automaton: by default the one ``ltlsym.translate`` builds, or with
``--hand-built`` a hand-built state-based Büchi automaton for this formula (a
counter over the ``N + 1`` recurrence conditions, ``N + 2`` states, since
``G F a | G F b == G F (a | b)``), for comparison only. It is passed to both
engines, so they search the same product. Each configuration runs in its own
subprocess with a time budget, so a blow-up cannot hang the benchmark. Prints a
table; writes ``benchmarks/results/engines.json``.

    python benchmarks/engines.py                  # default sizes
    python benchmarks/engines.py --sizes 2x5 16x10 --budget 120
    python benchmarks/engines.py --paper          # only specs/paper.yaml
    python benchmarks/engines.py --hand-built     # the hand-built automaton
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "engines.json"
DEFAULT_SIZES = ("1x5", "2x5", "3x5", "3x7", "3x8", "2x10", "3x10", "4x10", "8x10",
                 "16x10", "32x10")


# -- the family -----------------------------------------------------------------

def family_cells(robots: int, n: int) -> tuple[list[int], list[int], tuple[int, int]]:
    """Starts, targets and the two meeting regions on the ``n x n`` grid."""
    cells = n * n
    starts = [1 + (7 * i) % cells for i in range(robots)]
    targets = [cells - (5 * i) % cells for i in range(robots)]
    mid = (n // 2) * n + n // 2
    meet = (mid - n - 1 if n > 2 else 1, mid if mid <= cells else cells)
    if meet[0] == meet[1]:
        meet = (1, cells)
    return starts, targets, meet


def family_problem(robots: int, n: int):
    """The scaling family's ``Problem`` (task written out for reference)."""
    from ltlsym.ltl.syntax import And, F, G, Or, ap
    from ltlsym.model.builders import grid_wts
    from ltlsym.model.wts import Problem

    starts, targets, meet = family_cells(robots, n)
    names = tuple(f"r{i + 1}" for i in range(robots))
    wts = {r: grid_wts(n, n, s) for r, s in zip(names, starts, strict=True)}
    visits = [G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)]
    meets = [G(F(And(*(ap(f"{r}@{m}") for r in names)))) for m in meet]
    task = And(*visits, Or(*meets))
    return Problem(names, wts, task, name=f"family-{robots}x{n}")


def family_nba(robots: int, n: int):
    """A Büchi automaton for the family's formula: waiting state ``j`` expects
    condition ``c_j`` (``c_i = r_i@t_i``, ``c_N = meet_1 | meet_2``); a letter
    may satisfy several conditions in a row; state ``N + 1`` (accepting) is
    entered when all were seen and behaves like state 0 afterwards. Waiting is
    always allowed (nondeterministic), which keeps guards to single cubes."""
    from ltlsym.automata.nba import NBA, Cube, Edge, Guard

    _, targets, meet = family_cells(robots, n)
    names = [f"r{i + 1}" for i in range(robots)]
    conds = [frozenset({f"{r}@{t}"}) for r, t in zip(names, targets, strict=True)]
    meets = [frozenset(f"{r}@{m}" for r in names) for m in meet]
    acc = robots + 1
    edges = []
    for j in range(robots + 2):
        base = 0 if j == acc else j
        dsts: dict[int, list] = {}
        dsts.setdefault(base, []).append(Cube())
        pos: frozenset = frozenset()
        for k in range(base, robots):
            pos = pos | conds[k]
            dsts.setdefault(k + 1, []).append(Cube(pos))
        for m in meets:
            dsts.setdefault(acc, []).append(Cube(pos | m))
        for d, cubes in dsts.items():
            edges.append(Edge(j, Guard(tuple(sorted(set(cubes)))), d))
    aps = tuple(sorted({p for c in conds for p in c} | {p for m in meets for p in m}))
    return NBA(aps, robots + 2, frozenset({0}), frozenset({acc}), tuple(edges))


# -- one run (in a subprocess) -----------------------------------------------------

def run_one(engine: str, robots: int, n: int, options: dict) -> dict:
    """Solve one configuration here; the measurements as a dict."""
    from ltlsym.limits import Limits
    from ltlsym.plan import verify

    if robots == 0:
        from ltlsym.api import load_spec, translate

        problem = load_spec(ROOT / "specs" / "paper.yaml")
        nba = translate(problem.formula)
    else:
        problem = family_problem(robots, n)
        if options.pop("hand_built", False):
            nba = family_nba(robots, n)
        else:
            from ltlsym.api import translate

            nba = translate(problem.formula)
    mod = __import__(f"ltlsym.{engine}.engine", fromlist=["solve"])
    cpu0, wall0 = time.process_time(), time.perf_counter()
    out = mod.solve(problem, nba, alpha=1, limits=Limits(), **options)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if out.plan is not None:
        verify(problem, out.plan)
    stats = out.stats
    return {
        "engine": engine, "robots": robots, "grid": n, "status": "ok",
        "cpu_s": cpu, "wall_s": wall,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "nominal_states": problem.nominal_regions * nba.num_states,
        "nba_states": nba.num_states,
        "reachable_states": stats.get("reachable_states"),
        "bdd_peak_nodes": stats.get("bdd_peak_nodes"),
        "bdd_nodes": stats.get("bdd_nodes"),
        "cost": None if out.plan is None else out.plan.cost(1),
        "stats": {k: v for k, v in stats.items() if isinstance(v, (int, float, str))},
    }


def run_subprocess(engine: str, robots: int, n: int, budget: float,
                   options: dict) -> dict:
    """``run_one`` in a fresh interpreter, killed after ``budget`` seconds."""
    cmd = [sys.executable, __file__, "--one", engine, str(robots), str(n),
           "--options", json.dumps(options)]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=budget,
                              cwd=ROOT, env=dict(os.environ, PYTHONHASHSEED="0"))
    except subprocess.TimeoutExpired:
        return {"engine": engine, "robots": robots, "grid": n, "status": "timeout",
                "wall_s": time.perf_counter() - t0, "budget_s": budget}
    if proc.returncode != 0:
        tail = (proc.stderr or "").strip().splitlines()[-3:]
        killed = proc.returncode in (-9, 137)
        return {"engine": engine, "robots": robots, "grid": n,
                "status": "killed" if killed else "error",
                "message": " | ".join(tail) or f"exit code {proc.returncode}"
                + (" (SIGKILL: out of memory?)" if killed else "")}
    return json.loads(proc.stdout.strip().splitlines()[-1])


# -- table ------------------------------------------------------------------------

def _fmt(x, spec="{:.3g}"):
    if x is None:
        return "-"
    return spec.format(x) if isinstance(x, float) else str(x)


def table(rows: list[dict]) -> str:
    head = (f"{'case':>10} {'engine':>9} {'status':>8} {'cpu_s':>8} {'wall_s':>8} "
            f"{'rss_MB':>7} {'nominal':>9} {'reachable':>9} {'bdd_peak':>9} "
            f"{'cost':>6}")
    lines = [head, "-" * len(head)]
    for r in rows:
        case = "paper" if r["robots"] == 0 else f"{r['robots']}x{r['grid']}^2"
        nominal = r.get("nominal_states")
        reach = r.get("reachable_states")
        lines.append(
            f"{case:>10} {r['engine']:>9} {r['status']:>8} "
            f"{_fmt(r.get('cpu_s')):>8} {_fmt(r.get('wall_s')):>8} "
            f"{_fmt(r.get('peak_rss_mb'), '{:.0f}'):>7} "
            f"{'-' if nominal is None else f'{nominal:.2e}':>9} "
            f"{'-' if reach is None else f'{reach:.2e}':>9} "
            f"{_fmt(r.get('bdd_peak_nodes')):>9} {_fmt(r.get('cost')):>6}")
    return "\n".join(lines)


def ratios(rows: list[dict]) -> list[str]:
    """explicit / symbolic CPU time where both finished."""
    out = []
    by = {(r["robots"], r["grid"], r["engine"]): r for r in rows}
    for (robots, n, eng), r in by.items():
        if eng != "explicit" or r["status"] != "ok":
            continue
        s = by.get((robots, n, "symbolic"))
        if s and s["status"] == "ok" and s["cpu_s"] > 0:
            agree = s.get("cost") is not None and r.get("cost") is not None and \
                math.isclose(s["cost"], r["cost"], rel_tol=1e-9, abs_tol=1e-9)
            out.append(f"{robots}x{n}: explicit/symbolic CPU = "
                       f"{r['cpu_s'] / s['cpu_s']:.1f} (costs agree: {agree})")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="*", default=list(DEFAULT_SIZES),
                    help="configurations ROBOTSxGRID (e.g. 16x10)")
    ap.add_argument("--engines", nargs="*", default=["explicit", "symbolic"])
    ap.add_argument("--budget", type=float, default=120.0,
                    help="seconds per run (subprocess killed after)")
    ap.add_argument("--paper", action="store_true", help="only specs/paper.yaml")
    ap.add_argument("--backend", default=None, help="symbolic BDD backend")
    ap.add_argument("--reorder", action="store_true", help="dynamic reordering on")
    ap.add_argument("--hand-built", action="store_true",
                    help="for comparison: the hand-built counter automaton, not "
                         "ltlsym.translate's (the default, whose optimum counts)")
    ap.add_argument("--no-skip", action="store_true",
                    help="run an engine on larger sizes after it timed out")
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--one", nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--options", default="{}", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        eng, robots, n = args.one[0], int(args.one[1]), int(args.one[2])
        print(json.dumps(run_one(eng, robots, n, json.loads(args.options))))
        return 0
    configs = [(0, 5)] if args.paper else \
        [(0, 5)] + [tuple(int(x) for x in s.split("x")) for s in args.sizes]
    rows, failed = [], set()
    for robots, n in configs:
        for eng in args.engines:
            if eng in failed and not args.no_skip:
                rows.append({"engine": eng, "robots": robots, "grid": n,
                             "status": "skipped"})
                continue
            options = {"hand_built": True} if args.hand_built else {}
            if eng == "symbolic":
                options.update(backend=args.backend, reorder=args.reorder)
            row = run_subprocess(eng, robots, n, args.budget, options)
            rows.append(row)
            if row["status"] != "ok" and robots > 0:
                failed.add(eng)
            print(table([row]).splitlines()[-1], flush=True)
    print()
    print(table(rows))
    for line in ratios(rows):
        print(line)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({
        "family": "N robots, obstacle-free n x n grid, G F own target & "
                  "(G F meet_1 | G F meet_2); alpha = 1; full model",
        "nba": "hand-built counter (comparison only)" if args.hand_built
               else "ltlsym.translate",
        "budget_s": args.budget, "runs": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
