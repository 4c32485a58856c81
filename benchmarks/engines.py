"""Explicit vs symbolic engine on the scaling family, side by side.

The family: ``N`` robots on an obstacle-free ``n x n`` grid (4-neighbour moves
and stays, every move costing 1); robot ``i`` starts at a cell spread over the
grid and must visit its own target infinitely often, and the whole team must
meet infinitely often at one of two central regions:

    G F t_1 & ... & G F t_N & (G F meet_1 | G F meet_2)

Both engines solve the exact optimum of the full model (no pruning) for the
objective ``ltlsym.solve`` builds (docs/optimality.md: the ``G F`` part as
marks, no automaton left for this family); with ``--hand-built`` they are given
a hand-built Büchi automaton for the whole formula instead (a counter over the
``N + 1`` recurrence conditions, ``N + 2`` states), for comparison only.
``--previous REF`` also runs ltlsym as of the git revision ``REF`` (checked out
in a temporary worktree) on the same instances, for the objective as that
revision built it (over ``ltlsym.translate``'s automaton before objectives
existed), so that a change of method is measured side by side in one run.
Each run imports ``ltlsym`` from its own source tree, never an installed copy.

``--placement`` chooses where starts and targets lie: ``benchmark`` (the
original family), ``border`` (targets at ``(7919 i + 13) mod |cells|``, starts
spread along the border) or ``random`` (seeded by ``--seed``), so that the
numbers are not only those of the instances the code was tuned on.
``--nusmv PATH`` also checks each instance with NuSMV 2.6 (exported by
``benchmarks/nusmv.py``; ``-dynamic`` and ``-dynamic -dcx``, the CPU time of
the child), which decides existence only, against ltlsym's exact optimum.
``--collisions`` adds collision avoidance among all robots (vertex and swap,
the meeting regions exempt; docs/spec-format.md), and random starts are then
distinct. ``--timeout`` is the solve's own limit: a method that bounds its
optimum (collision rules at scale) returns its best plan then, and the table
gives the proven gap of each plan (0 when it is optimal). Each
configuration runs in its own subprocess with a time budget, so a blow-up
cannot hang the benchmark. Prints a table; writes
``benchmarks/results/engines.json``.

    python benchmarks/engines.py                  # default sizes
    python benchmarks/engines.py --sizes 2x5 16x10 --budget 120
    python benchmarks/engines.py --placement border --previous HEAD~3
    python benchmarks/engines.py --paper          # only specs/paper.yaml
    python benchmarks/engines.py --hand-built     # the hand-built automaton
    python benchmarks/engines.py --collisions --placement border --sizes 16x20 \
        --engines symbolic --timeout 55 --budget 90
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

PLACEMENT = {"name": "benchmark", "seed": 0, "collisions": False}  # set by main


def family_cells(robots: int, n: int) -> tuple[list[int], list[int], tuple[int, int]]:
    """Starts, targets and the two meeting regions on the ``n x n`` grid."""
    cells = n * n
    starts, targets = _placement(robots, n, PLACEMENT["name"], PLACEMENT["seed"],
                                 PLACEMENT["collisions"])
    mid = (n // 2) * n + n // 2
    meet = (mid - n - 1 if n > 2 else 1, mid if mid <= cells else cells)
    if meet[0] == meet[1]:
        meet = (1, cells)
    return starts, targets, meet


def _placement(robots: int, n: int, name: str, seed: int, distinct: bool = False):
    """Starts and targets; with ``distinct`` (collision rules) random starts
    are distinct cells, else two robots could start in one region."""
    cells = n * n
    if name == "benchmark":
        return ([1 + (7 * i) % cells for i in range(robots)],
                [cells - (5 * i) % cells for i in range(robots)])
    if name == "border":
        ring = ([c + 1 for c in range(n)] + [r * n + n for r in range(1, n)]
                + [n * n - c for c in range(1, n)] + [r * n + 1 for r in
                                                       range(n - 2, 0, -1)])
        starts = [ring[(i * len(ring)) // max(robots, 1) % len(ring)]
                  for i in range(robots)]
        return starts, [1 + (7919 * i + 13) % cells for i in range(robots)]
    if name == "random":
        import random

        rng = random.Random(seed * 1_000_003 + robots * 101 + n)
        if distinct:
            return (rng.sample(range(1, cells + 1), robots),
                    [rng.randrange(1, cells + 1) for _ in range(robots)])
        return ([rng.randrange(1, cells + 1) for _ in range(robots)],
                [rng.randrange(1, cells + 1) for _ in range(robots)])
    raise ValueError(f"unknown placement {name!r}")


def family_problem(robots: int, n: int):
    """The scaling family's ``Problem`` (task written out for reference)."""
    from ltlsym.ltl.syntax import And, F, G, Or, ap
    from ltlsym.model.builders import grid_wts
    from ltlsym.model.wts import Problem

    try:
        from ltlsym.model.collisions import Collisions
    except ImportError:  # a --previous revision, before model/collisions.py
        from ltlsym.model.wts import Collisions  # type: ignore[attr-defined,no-redef]

    starts, targets, meet = family_cells(robots, n)
    names = tuple(f"r{i + 1}" for i in range(robots))
    wts = {r: grid_wts(n, n, s) for r, s in zip(names, starts, strict=True)}
    visits = [G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)]
    meets = [G(F(And(*(ap(f"{r}@{m}") for r in names)))) for m in meet]
    task = And(*visits, Or(*meets))
    rules = (Collisions(names, True, True, frozenset(meet)),) if \
        PLACEMENT["collisions"] else ()
    return Problem(names, wts, task, name=f"family-{robots}x{n}", collisions=rules)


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
    import ltlsym.api as api
    from ltlsym.errors import ResourceLimit
    from ltlsym.limits import Limits
    from ltlsym.plan import verify

    previous = options.pop("previous", False)
    hand_built = options.pop("hand_built", False)
    timeout = options.pop("timeout", None)
    if robots == 0:
        problem = api.load_spec(ROOT / "specs" / "paper.yaml")
    else:
        problem = family_problem(robots, n)
    if hand_built and robots:
        target = nba = family_nba(robots, n)
    elif previous and not hasattr(api, "objective"):
        # an ltlsym before objectives: engines over the automaton of phi
        target = nba = api.translate(problem.formula)
    else:
        target = api.objective(problem)
        nba = target.nba
    try:
        from ltlsym.engines import engine_module
    except ImportError:  # a --previous revision before the engine registry
        mod = __import__(f"ltlsym.{engine}.engine", fromlist=["solve"])
    else:
        mod = engine_module(engine)
    if options.pop("lazy_collisions", True) and problem.collisions:
        try:
            from ltlsym.lazy import LazyCollisions
        except ImportError:  # a revision without collision rules on demand
            pass
        else:
            mod = LazyCollisions(mod)
    solve = mod.solve
    if options.pop("pruned", False):  # Algorithm 1 first, as ltlsym.solve's default
        from ltlsym.prune import solve_pruned

        def solve(problem, target, **kw):
            return solve_pruned(problem, target, mod, **kw)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    try:
        out = solve(problem, target, alpha=1, limits=Limits(timeout=timeout),
                    **options)
    except ResourceLimit as e:
        return {"engine": engine, "robots": robots, "grid": n, "status": "limit",
                "cpu_s": time.process_time() - cpu0,
                "wall_s": time.perf_counter() - wall0, "message": str(e)}
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if out.plan is not None:
        verify(problem, out.plan)
    stats = out.stats
    cost = None if out.plan is None else out.plan.cost(1)
    bound = cost if out.lower_bound is None else out.lower_bound
    return {
        "engine": engine, "robots": robots, "grid": n, "status": "ok",
        "cpu_s": cpu, "wall_s": wall,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "nominal_states": problem.nominal_regions * nba.num_states,
        "nba_states": nba.num_states,
        "reachable_states": stats.get("reachable_states"),
        "bdd_peak_nodes": stats.get("bdd_peak_nodes"),
        "bdd_nodes": stats.get("bdd_nodes"),
        "cost": cost, "lower_bound": bound,
        "gap": None if cost is None else (cost - bound) / cost if cost else 0.0,
        "stats": {k: v for k, v in stats.items() if isinstance(v, (int, float, str))},
    }


def run_subprocess(engine: str, robots: int, n: int, budget: float,
                   options: dict, checkout: str | None = None) -> dict:
    """``run_one`` in a fresh interpreter, killed after ``budget`` seconds
    (``checkout``: the source tree whose ``ltlsym`` it imports)."""
    cmd = [sys.executable, __file__, "--one", engine, str(robots), str(n),
           "--options", json.dumps(options), "--placement", PLACEMENT["name"],
           "--seed", str(PLACEMENT["seed"])] + (
               ["--collisions"] if PLACEMENT["collisions"] else [])
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=checkout or str(ROOT))
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=budget,
                              cwd=checkout or ROOT, env=env)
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


def _gap(gap) -> str:
    return "-" if gap is None else f"{100 * gap:.1f}%"


def table(rows: list[dict]) -> str:
    head = (f"{'case':>10} {'engine':>16} {'status':>8} {'cpu_s':>8} {'wall_s':>8} "
            f"{'rss_MB':>7} {'nominal':>9} {'reachable':>9} {'bdd_peak':>9} "
            f"{'cost':>6} {'gap':>6}")
    lines = [head, "-" * len(head)]
    for r in rows:
        case = "paper" if r["robots"] == 0 else f"{r['robots']}x{r['grid']}^2"
        nominal = r.get("nominal_states")
        reach = r.get("reachable_states")
        lines.append(
            f"{case:>10} {r['engine']:>16} {r['status']:>8} "
            f"{_fmt(r.get('cpu_s')):>8} {_fmt(r.get('wall_s')):>8} "
            f"{_fmt(r.get('peak_rss_mb'), '{:.0f}'):>7} "
            f"{'-' if nominal is None else f'{nominal:.2e}':>9} "
            f"{'-' if reach is None else f'{reach:.2e}':>9} "
            f"{_fmt(r.get('bdd_peak_nodes')):>9} {_fmt(r.get('cost')):>6} "
            f"{_gap(r.get('gap')):>6}")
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
    for (robots, n, eng), r in by.items():
        peers = [by.get((robots, n, p)) for p in ("NuSMV", "NuSMV -dcx")]
        peers = [p for p in peers if p and p["status"] == "ok"]
        if eng == "symbolic" and r["status"] == "ok" and peers:
            fast = min(p["cpu_s"] for p in peers)
            out.append(f"{robots}x{n}: symbolic / faster NuSMV CPU = "
                       f"{r['cpu_s'] / max(fast, 1e-9):.2f} ({r['cpu_s']:.3g} s "
                       f"against {fast:.3g} s)")
    for (robots, n, eng), r in by.items():
        base = eng.split("@")[0]
        new = by.get((robots, n, base))
        if "@" in eng and r["status"] == "ok" and new and new["status"] == "ok":
            out.append(f"{robots}x{n}: {base} CPU now / at {eng.split('@')[1]} = "
                       f"{new['cpu_s'] / max(r['cpu_s'], 1e-9):.2f}, cost "
                       f"{new['cost']} vs {r['cost']}")
    return out


def nusmv_rows(binary: str | None, robots: int, n: int, budget: float,
               skip: frozenset = frozenset()) -> list[dict]:
    """The instance exported to SMV (``benchmarks/nusmv.py``) and checked by
    NuSMV with ``-dynamic`` and ``-dynamic -dcx`` (CPU time of the child),
    except the configurations in ``skip``; NuSMV decides existence only, so a
    row has no cost."""
    if not binary:
        return []
    import nusmv

    if robots == 0:
        from ltlsym.api import load_spec

        problem = load_spec(ROOT / "specs" / "paper.yaml")
    else:
        problem = family_problem(robots, n)
    smv, out = nusmv.to_smv(problem), []
    for dcx in (False, True):
        label = "NuSMV -dcx" if dcx else "NuSMV"
        if label in skip:
            out.append({"engine": label, "robots": robots, "grid": n,
                        "status": "skipped"})
            continue
        got = nusmv.run_nusmv(binary, smv, budget, dcx)
        out.append({"engine": label, "robots": robots, "grid": n, **got,
                    "cost": None})
    return out


def previous_checkout(ref: str) -> str:
    """A temporary git worktree of ``ref`` (removed at exit)."""
    import atexit
    import tempfile

    where = tempfile.mkdtemp(prefix="ltlsym-previous-")
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q",
                    where, ref], check=True)
    atexit.register(subprocess.run, ["git", "-C", str(ROOT), "worktree", "remove",
                                     "--force", where], check=False)
    return where


def searching_engines() -> list[str]:
    """The default ``--engines``: every engine this source tree registers that
    searches itself (``ltlsym.engines.engine_names(delegates=False, exact=True)``)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from ltlsym.engines import engine_names

    return list(engine_names(delegates=False, exact=True))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="*", default=list(DEFAULT_SIZES),
                    help="configurations ROBOTSxGRID (e.g. 16x10)")
    ap.add_argument("--engines", nargs="*", default=None,
                    help="engines to run (default: every registered engine "
                         "that searches, the auto engine left out)")
    ap.add_argument("--budget", type=float, default=120.0,
                    help="seconds per run (subprocess killed after)")
    ap.add_argument("--timeout", type=float, default=None,
                    help="the solve's own timeout (seconds): a method that "
                         "bounds its optimum returns its best plan and "
                         "lower bound then")
    ap.add_argument("--paper", action="store_true", help="only specs/paper.yaml")
    ap.add_argument("--backend", default=None, help="symbolic BDD backend")
    ap.add_argument("--reorder", action="store_true", help="dynamic reordering on")
    ap.add_argument("--hand-built", action="store_true",
                    help="for comparison: the hand-built counter automaton, not "
                         "ltlsym.translate's (the default, whose optimum counts)")
    ap.add_argument("--no-skip", action="store_true",
                    help="run an engine on larger sizes after it timed out")
    ap.add_argument("--placement", choices=["benchmark", "border", "random"],
                    default="benchmark", help="where starts and targets lie")
    ap.add_argument("--seed", type=int, default=0, help="for --placement random")
    ap.add_argument("--collisions", action="store_true",
                    help="robots never share a region nor swap along an edge "
                         "(the meeting regions exempt)")
    ap.add_argument("--previous", metavar="REF",
                    help="also run ltlsym as of git revision REF, side by side")
    ap.add_argument("--nusmv", metavar="PATH",
                    help="also check each instance with this NuSMV binary "
                         "(-dynamic, and -dynamic -dcx), side by side")
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--one", nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--options", default="{}", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    PLACEMENT.update(name=args.placement, seed=args.seed, collisions=args.collisions)
    if args.one:
        eng, robots, n = args.one[0], int(args.one[1]), int(args.one[2])
        print(json.dumps(run_one(eng, robots, n, json.loads(args.options))))
        return 0
    configs = [(0, 5)] if args.paper else \
        [(0, 5)] + [tuple(int(x) for x in s.split("x")) for s in args.sizes]
    engines = searching_engines() if args.engines is None else args.engines
    methods = [(eng, None) for eng in engines]
    if args.previous:
        where = previous_checkout(args.previous)
        methods += [(f"{eng}@{args.previous}", where) for eng in engines]
    rows, failed = [], set()
    for robots, n in configs:
        for label, checkout in methods:
            eng = label.split("@")[0]
            if label in failed and not args.no_skip:
                rows.append({"engine": label, "robots": robots, "grid": n,
                             "status": "skipped"})
                continue
            options: dict = {"hand_built": True} if args.hand_built else {}
            if checkout:
                options["previous"] = True
            if eng == "symbolic":
                options.update(backend=args.backend, reorder=args.reorder)
            if args.timeout is not None:
                options["timeout"] = args.timeout
            row = run_subprocess(eng, robots, n, args.budget, options, checkout)
            row["engine"] = label
            rows.append(row)
            if row["status"] != "ok" and robots > 0:
                failed.add(label)
            print(table([row]).splitlines()[-1], flush=True)
        skip = frozenset() if args.no_skip else frozenset(failed)
        for row in nusmv_rows(args.nusmv, robots, n, args.budget, skip):
            rows.append(row)
            if row["status"] not in ("ok", "skipped") and robots > 0:
                failed.add(row["engine"])
            print(table([row]).splitlines()[-1], flush=True)
    print()
    print(table(rows))
    for line in ratios(rows):
        print(line)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({
        "family": "N robots, obstacle-free n x n grid, G F own target & "
                  "(G F meet_1 | G F meet_2); alpha = 1; full model",
        "placement": args.placement, "seed": args.seed,
        "collisions": args.collisions, "nusmv": args.nusmv,
        "previous": args.previous,
        "target": "hand-built counter automaton (comparison only)"
                  if args.hand_built else "ltlsym.solve's objective (marks)",
        "budget_s": args.budget, "timeout_s": args.timeout, "runs": rows},
        indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
