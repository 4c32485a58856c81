"""``engine: auto`` against the explicit and the symbolic engine, side by side.

Instances: seeded random small problems (tests/problems.py: 1-4 robots, at most
``--max-product`` joint states, integer costs on even seeds and real-valued
costs on odd ones, a collision rule over all robots on every third seed), and
the chain of teams (each robot ``G F`` its own target, teams ``{r_i, r_i+1}``
meeting at one of two regions of their own; 12x12 grid, 10 % obstacles,
seeded starts), pruned. Every engine solves each instance with ``ltlsym.solve``
(the full model for the random ones), in CPU seconds, under ``--timeout``.
For each instance: the auto engine's choice, its time over the faster
engine's, and whether the answers agree (equal costs where both are proven
optimal; ``lower_bound <= optimum <= cost`` where one carries a gap).
Prints a table; writes ``benchmarks/results/auto.json``.

An engine whose solve took under ``REPEAT_BELOW`` CPU seconds solves the
instance ``REPEATS`` times in all, the engines taking turns, and its best time
is kept (``cpu_runs`` holds them all), the garbage of the solves before
collected first (untimed): most instances take a few milliseconds, where one
run's time is mostly noise, and the first engine to solve a problem (``auto``,
first in the row) also fills the caches the others then find warm (the wTSs'
tables, the robots' distance tables): 1-5 ms that made ``auto`` look up to 1.6
times slower than the very engine it ran.

    python benchmarks/auto.py                      # 40 random problems, chain 3-4
    python benchmarks/auto.py --seeds 100 --chain 3 4 5 --timeout 60
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from problems import random_problem  # noqa: E402

import ltlsym  # noqa: E402
from ltlsym.engines import engine_names  # noqa: E402
from ltlsym.ltl.syntax import And, F, G, ap  # noqa: E402
from ltlsym.model.builders import grid_wts, with_initial  # noqa: E402
from ltlsym.model.collisions import Collisions  # noqa: E402
from ltlsym.model.wts import Group, Problem  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "auto.json"
ENGINES = engine_names(exact=True)
"""Every exact registered engine: ``auto`` and those it hands problems to."""
SEARCHING = engine_names(delegates=False, exact=True)


def random_instance(seed: int, max_product: int) -> Problem:
    """Seed ``seed``'s random problem (real costs on odd seeds, a collision
    rule over every robot on each third)."""
    p = random_problem(random.Random(seed), max_product=max_product,
                       floats=seed % 2 == 1)
    if seed % 3 == 0 and len(p.robots) > 1:
        exempt = frozenset(m for g in p.groups for m in g.meet_at)
        p = Problem(p.robots, p.wts, p.task, p.groups, p.alpha, name=p.name,
                    collisions=(Collisions(p.robots, True, True, exempt),))
    return p


def chain_instance(robots: int, n: int = 12, seed: int = 1) -> Problem:
    """The chain of teams on an ``n x n`` grid with 10 % obstacles."""
    rng = random.Random(seed * 7919 + robots)
    cells = list(range(1, n * n + 1))
    obstacles = sorted(rng.sample(cells, n * n // 10))
    free = [c for c in cells if c not in set(obstacles)]
    starts = rng.sample(free, robots)
    targets = [rng.choice(free) for _ in range(robots)]
    names = tuple(f"r{i}" for i in range(robots))
    base = grid_wts(n, n, starts[0], obstacles=obstacles)
    wts = {r: with_initial(base, s) for r, s in zip(names, starts, strict=True)}
    groups = tuple(Group((names[i], names[i + 1]), tuple(rng.sample(free, 2)))
                   for i in range(robots - 1))
    task = And(*(G(F(ap(f"{r}@{t}"))) for r, t in zip(names, targets, strict=True)))
    return Problem(names, wts, task, groups=groups, name=f"chain-{robots}")


REPEAT_BELOW = 1.0
"""An engine whose first solve took less (CPU seconds) solves again ..."""
REPEATS = 3
"""... up to this many times in all, and its best time is kept."""


def run(problem: Problem, engine: str, prune: bool, timeout: float) -> dict:
    """One solve, the garbage of the ones before collected first (untimed):
    status, cost, bound, CPU seconds, the engine auto chose."""
    gc.collect()
    cpu = time.process_time()
    r = ltlsym.solve(problem, engine=engine, prune=prune, timeout=timeout)
    return {"engine": engine, "ran": r.engine, "status": r.status,
            "satisfiable": r.satisfiable, "cost": r.cost,
            "lower_bound": r.lower_bound, "gap": r.gap,
            "cpu_s": time.process_time() - cpu,
            "choice": r.stats.get("engine_choice")}


def solve_all(problem: Problem, prune: bool, timeout: float) -> list[dict]:
    """Every engine's solve, in turns: the engines whose first solve took
    less than ``REPEAT_BELOW`` solve again, up to ``REPEATS`` turns, and the
    best time is kept (``cpu_runs``: every time)."""
    first = [run(problem, e, prune, timeout) for e in ENGINES]
    times = [[r["cpu_s"]] for r in first]
    for _ in range(REPEATS - 1):
        for r, ts in zip(first, times, strict=True):
            if ts[0] < REPEAT_BELOW:
                ts.append(run(problem, r["engine"], prune, timeout)["cpu_s"])
    return [dict(r, cpu_s=min(ts), cpu_runs=ts)
            for r, ts in zip(first, times, strict=True)]


def agree(runs: list[dict]) -> bool:
    """The answers are consistent: the same satisfiability where decided, and
    every proven optimum inside every other answer's bound and cost."""
    done = [r for r in runs if r["status"] == "ok"]
    if len({r["satisfiable"] for r in done}) > 1:
        return False
    exact = [r["cost"] for r in done if r["cost"] is not None and r["gap"] == 0]
    for r in done:
        if r["cost"] is None:
            continue
        for c in exact:
            tol = 1e-9 * max(1.0, abs(c))
            if not r["lower_bound"] - tol <= c <= r["cost"] + tol:
                return False
    return True


def instance_row(name: str, problem: Problem, prune: bool, timeout: float) -> dict:
    done = solve_all(problem, prune, timeout)
    by = {r["engine"]: r for r in done}
    fastest = min(by[e]["cpu_s"] for e in SEARCHING)
    return {"instance": name, "robots": len(problem.robots),
            "joint_states": problem.nominal_regions, "pruned": prune,
            "runs": done, "agree": agree(done),
            "auto_over_fastest": by["auto"]["cpu_s"] / max(fastest, 1e-3)}


def table(rows: list[dict]) -> str:
    seconds = " ".join(f"{e[:4] + ' s':>7}" for e in ENGINES)
    head = (f"{'instance':<12} {'N':>2} {'states':>7} {'auto ran':<9} "
            f"{seconds} {'ratio':>6} agree")
    lines = [head, "-" * len(head)]
    for row in rows:
        by = {r["engine"]: r for r in row["runs"]}

        cells = [f"{by[e]['cpu_s']:7.2f}" if by[e]["status"] == "ok"
                 else f"{'limit':>7}" for e in ENGINES]
        lines.append(f"{row['instance']:<12} {row['robots']:>2} "
                     f"{row['joint_states']:>7} {by['auto']['ran']:<9} "
                     f"{' '.join(cells)} "
                     f"{row['auto_over_fastest']:6.2f} {row['agree']}")
    ratios = [r["auto_over_fastest"] for r in rows]
    lines.append(f"{len(rows)} instances: auto / fastest engine, CPU: max "
                 f"{max(ratios):.2f}, geometric mean "
                 f"{math.exp(sum(map(math.log, ratios)) / len(ratios)):.2f}; "
                 f"all agree: {all(r['agree'] for r in rows)}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--seeds", type=int, default=40)
    ap_.add_argument("--max-product", type=int, default=200)
    ap_.add_argument("--chain", type=int, nargs="*", default=[3, 4])
    ap_.add_argument("--timeout", type=float, default=30)
    ap_.add_argument("--json", type=Path, default=RESULTS)
    args = ap_.parse_args(argv)
    warm = random_instance(0, args.max_product)  # imports and caches, not timed
    for e in ENGINES:
        run(warm, e, False, args.timeout)
    rows = [instance_row(f"random-{s}", random_instance(s, args.max_product), False,
                         args.timeout) for s in range(args.seeds)]
    rows += [instance_row(f"chain-{n}", chain_instance(n), True, args.timeout)
             for n in args.chain]
    print(table(rows))
    args.json.write_text(json.dumps({"timeout_s": args.timeout, "rows": rows},
                                    indent=1) + "\n")
    return 0 if all(r["agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
