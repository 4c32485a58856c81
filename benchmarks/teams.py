"""Robots in several teams: ltlsym's engines and NuSMV side by side.

The team graphs, on a 12x12 grid with 10 % obstacles, ``N`` robots at seeded
random starts, each ``G F`` its own target, and teams that must each meet
infinitely often at one of two regions of their own (``Group``s of the
problem, ``phi_com``):

- ``chain``: ``{r0, r1}, {r1, r2}, ..., {r(N-2), r(N-1)}`` (with ``--seed 1``
  exactly ``benchmarks/auto.py``'s ``chain_instance``);
- ``star``: ``r0`` in a team with every other robot, ``{r0, ri}``;
- ``halves``: two teams of half the robots each, sharing the two middle ones;
- ``triad``: three teams, as the paper's group of three (specs/paper.yaml: one
  group ``{r, g, b}`` meeting at one of two regions) repeated round a ring:
  the robots split into thirds, each team a third and the first robot of the
  next third.

Methods, each configuration in its own subprocess with a CPU budget (the
child's own CPU seconds, ``RLIMIT_CPU`` and a wall timeout as backstops):
``ltlsym.solve`` on the full model (the exact optimum) with the symbolic,
explicit and auto engines, ``ltlsym.solve`` pruned (auto engine; the optimum
of the reduced model), and with ``--nusmv PATH`` NuSMV 2.6 on the SMV export
of ``benchmarks/nusmv.py`` (``-dynamic`` and ``-dynamic -dcx``; existence
only, no cost). A method that did not finish a size is not run on the larger
sizes of that family. Prints a table; writes ``benchmarks/results/teams.json``.

    python benchmarks/teams.py                              # chain, 4-32 robots
    python benchmarks/teams.py --family chain star --robots 4 6 --seed 2
    python benchmarks/teams.py --nusmv /path/to/NuSMV --budget 120
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "teams.json"
FAMILIES = ("chain", "star", "halves", "triad")
METHODS = ("symbolic", "explicit", "auto", "pruned")
"""ltlsym's methods: the full model with each engine, and pruned (auto)."""
NUSMV = ("NuSMV", "NuSMV -dcx")
GRID, OBSTACLES = 12, 0.10


# -- the family -------------------------------------------------------------------

def teams(family: str, names: tuple[str, ...]) -> list[tuple[str, ...]]:
    """The teams of ``family`` over the robots ``names`` (at least two)."""
    n = len(names)
    if family == "chain":
        return [names[i:i + 2] for i in range(n - 1)]
    if family == "star":
        return [(names[0], r) for r in names[1:]]
    if family == "halves":
        h = n // 2
        return [names[:h + 1], names[h - 1:]]
    if family == "triad":
        cut = [0, (n + 2) // 3, (2 * n + 2) // 3, n]
        thirds = [names[cut[k]:cut[k + 1]] for k in range(3)]
        out = []
        for k in range(3):
            team = thirds[k] + thirds[(k + 1) % 3][:1]
            out.append(tuple(dict.fromkeys(team)))
        return [t for t in dict.fromkeys(out) if len(t) > 1]
    raise ValueError(f"unknown family {family!r}")


def team_instance(family: str, robots: int, seed: int = 1, n: int = GRID):
    """The ``family``'s problem of ``robots`` robots on the ``n x n`` grid:
    obstacles, starts and targets drawn as ``chain_instance`` draws them, then
    two meeting regions per team."""
    from ltlsym.ltl.syntax import And, F, G, ap
    from ltlsym.model.builders import grid_wts, with_initial
    from ltlsym.model.wts import Group, Problem

    rng = random.Random(seed * 7919 + robots)
    cells = list(range(1, n * n + 1))
    obstacles = sorted(rng.sample(cells, int(n * n * OBSTACLES)))
    blocked = set(obstacles)
    free = [c for c in cells if c not in blocked]
    starts = rng.sample(free, robots)
    targets = [rng.choice(free) for _ in range(robots)]
    names = tuple(f"r{i}" for i in range(robots))
    base = grid_wts(n, n, starts[0], obstacles=obstacles)
    wts = {r: with_initial(base, s) for r, s in zip(names, starts, strict=True)}
    groups = tuple(Group(t, tuple(rng.sample(free, 2))) for t in teams(family, names))
    task = And(*(G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)))
    return Problem(names, wts, task, groups=groups,
                   name=f"{family}-{robots}-seed{seed}")


# -- one run (in a subprocess) ----------------------------------------------------

def run_one(method: str, family: str, robots: int, seed: int, budget: float) -> dict:
    """Solve one configuration here; the measurements as a dict."""
    import ltlsym

    problem = team_instance(family, robots, seed)
    engine, prune = ("auto", True) if method == "pruned" else (method, False)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    r = ltlsym.solve(problem, engine=engine, prune=prune, timeout=budget)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    return {"status": r.status, "cpu_s": cpu, "wall_s": wall, "ran": r.engine,
            "satisfiable": r.satisfiable, "cost": r.cost,
            "lower_bound": r.lower_bound, "gap": r.gap,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "reachable_states": r.stats.get("reachable_states"),
            "seconds": {k[8:]: v for k, v in r.stats.items()
                        if k.startswith("seconds_") and isinstance(v, float)}}


def _child_cpu() -> float:
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def run_subprocess(method: str, family: str, robots: int, seed: int,
                   budget: float) -> dict:
    """``run_one`` in a fresh interpreter: ``RLIMIT_CPU`` a little over
    ``budget`` CPU seconds, killed after twice ``budget`` of wall time."""
    cmd = [sys.executable, __file__, "--one", method, family, str(robots),
           "--seed", str(seed), "--budget", str(budget)]
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=str(ROOT))
    limit = int(budget) + 5

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_CPU, (limit, limit + 5))

    cpu0, t0 = _child_cpu(), time.perf_counter()
    base = {"method": method, "family": family, "robots": robots, "seed": seed}
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT,
                              env=env, timeout=2 * budget + 10, preexec_fn=cap)
    except subprocess.TimeoutExpired:
        return {**base, "status": "timeout", "wall_s": time.perf_counter() - t0}
    cpu = _child_cpu() - cpu0
    if proc.returncode != 0:
        tail = " | ".join((proc.stderr or "").strip().splitlines()[-2:])
        out_of_cpu = proc.returncode in (-24, -9) or "ResourceLimit" in tail or \
            "time limit" in tail.lower()
        return {**base, "status": "timeout" if out_of_cpu else "error",
                "cpu_s": cpu, "message": tail or f"exit code {proc.returncode}"}
    row = {**base, **json.loads(proc.stdout.strip().splitlines()[-1])}
    if row["status"] != "ok" or row["cpu_s"] > budget:
        row["solve_status"], row["status"] = row["status"], "timeout"
    return row


def nusmv_runs(binary: str, family: str, robots: int, seed: int, budget: float,
               skip: set) -> list[dict]:
    """The instance exported to SMV and checked with ``-dynamic`` and
    ``-dynamic -dcx`` (CPU of the child), except the labels in ``skip``."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import nusmv

    smv = nusmv.to_smv(team_instance(family, robots, seed))
    out = []
    for label in NUSMV:
        base = {"method": label, "family": family, "robots": robots, "seed": seed}
        if label in skip:
            out.append({**base, "status": "skipped"})
            continue
        got = nusmv.run_nusmv(binary, smv, budget, label.endswith("-dcx"))
        if got["status"] == "ok" and got["cpu_s"] > budget:
            got["status"] = "timeout"
        out.append({**base, **got})
    return out


# -- table ------------------------------------------------------------------------

def cell(row: dict | None) -> str:
    if row is None:
        return f"{'':>10}"
    if row["status"] == "ok":
        return f"{row['cpu_s']:10.2f}"
    return f"{row['status'][:7]:>10}"


def table(rows: list[dict], methods: list[str]) -> str:
    """CPU seconds per family, size and method; the optimum (full model),
    the pruned model's cost and whether the full-model engines agree."""
    by = {(r["family"], r["robots"], r["method"]): r for r in rows}
    keys = list(dict.fromkeys((r["family"], r["robots"]) for r in rows))
    head = (f"{'family':<7} {'N':>3} " + " ".join(f"{m[:10]:>10}" for m in methods)
            + f" {'optimum':>8} {'pruned':>7} agree")
    lines = [head, "-" * len(head)]
    for fam, n in keys:
        got = [by.get((fam, n, m)) for m in methods]
        full = [r for r in got if r and r["method"] in METHODS[:3]
                and r["status"] == "ok" and r.get("gap") == 0]
        costs = {round(r["cost"], 6) for r in full if r["cost"] is not None}
        sat = {r["satisfiable"] for r in full}
        pr = by.get((fam, n, "pruned"))
        opt = "-" if not full else ("unsat" if sat == {False} else
                                    f"{min(costs):g}" if costs else "?")
        pruned = f"{pr['cost']:g}" if pr and pr["status"] == "ok" and \
            pr.get("cost") is not None else "-"
        agree = "-" if not full else str(len(costs) <= 1 and len(sat) == 1)
        lines.append(f"{fam:<7} {n:>3} " + " ".join(cell(r) for r in got)
                     + f" {opt:>8} {pruned:>7} {agree}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--family", nargs="*", default=["chain"], choices=FAMILIES)
    ap.add_argument("--robots", nargs="*", type=int, default=[4, 6, 8, 12, 16, 32])
    ap.add_argument("--seed", type=int, default=2,
                    help="placement seed (1 is benchmarks/auto.py's chain)")
    ap.add_argument("--methods", nargs="*", default=list(METHODS), choices=METHODS)
    ap.add_argument("--budget", type=float, default=60.0,
                    help="CPU seconds per run")
    ap.add_argument("--nusmv", metavar="PATH",
                    help="also check each instance with this NuSMV binary")
    ap.add_argument("--json", type=Path, default=RESULTS)
    ap.add_argument("--one", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        method, family, robots = args.one[0], args.one[1], int(args.one[2])
        print(json.dumps(run_one(method, family, robots, args.seed, args.budget)))
        return 0
    methods = list(args.methods) + (list(NUSMV) if args.nusmv else [])
    rows: list[dict] = []
    for family in args.family:
        failed: set[str] = set()
        for n in sorted(args.robots):
            for m in args.methods:
                if m in failed:
                    rows.append({"method": m, "family": family, "robots": n,
                                 "seed": args.seed, "status": "skipped"})
                    continue
                rows.append(run_subprocess(m, family, n, args.seed, args.budget))
            if args.nusmv:
                rows += nusmv_runs(args.nusmv, family, n, args.seed, args.budget,
                                   failed)
            failed |= {r["method"] for r in rows if r["family"] == family
                       and r["robots"] == n and r["status"] != "ok"}
            print(table([r for r in rows if r["family"] == family
                         and r["robots"] == n], methods).splitlines()[-1],
                  flush=True)
    print()
    print(table(rows, methods))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({
        "family": "12x12 grid, 10 % obstacles, seeded starts, G F own target, "
                  "teams meeting at one of two regions each",
        "seed": args.seed, "budget_cpu_s": args.budget, "nusmv": args.nusmv,
        "methods": methods, "runs": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
