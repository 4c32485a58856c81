"""Collision-free teams at scale: the scaling family of ``benchmarks/engines.py``
with collision rules (vertex and swap among all robots, the meeting regions
exempt), over several grids and placements in one run.

Each configuration (placement, grid, robots) runs in its own subprocess, as
``engines.py --collisions`` runs it, with the solve's own timeout: 55 s up to
16 robots, 280 s above (the limits of 60 and 300 CPU-s, less the start-up),
so that a plan whose optimum is not proven comes back with its proven lower
bound and gap. The table gives, per configuration, the CPU seconds and the
gap (0: the exact optimum); JSON in ``benchmarks/results/collisions.json``.
``--previous REF`` runs ltlsym as of ``REF`` side by side (the same timeouts),
``--nusmv PATH`` NuSMV 2.6 on the SMV export (existence only), ``--pruned``
ltlsym's default solve, on the model pruning reduces (its optimum is over that
model, ``>=`` the full one). After a
method's first run without an answer, its larger teams of that column are
skipped.

    python benchmarks/collisions.py
    python benchmarks/collisions.py --grids 10 --robots 8 10 --placements border
    python benchmarks/collisions.py --previous d2e24d4 --nusmv ~/nusmv/bin/NuSMV
    python benchmarks/collisions.py --merge a.json b.json   # runs made in parallel
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import engines

RESULTS = Path(__file__).resolve().parent / "results" / "collisions.json"
ROBOTS = (8, 10, 12, 16, 24, 32)
PLACEMENTS = ("border", "random:1", "random:2")
LARGE = 16
"""Teams above this many robots get the longer timeout."""


def timeout_for(robots: int, short: float, long: float) -> float:
    """The solve's timeout for a team of ``robots``."""
    return short if robots <= LARGE else long


def placement(text: str) -> tuple[str, int]:
    """``border`` or ``random:SEED`` as ``(name, seed)``."""
    name, _, seed = text.partition(":")
    if name not in ("border", "random", "benchmark"):
        raise argparse.ArgumentTypeError(f"unknown placement {text!r}")
    return name, int(seed or 0)


def column_runs(name: str, seed: int, n: int, args, methods) -> list[dict]:
    """Every method on every team size of one placement and grid."""
    engines.PLACEMENT.update(name=name, seed=seed, collisions=True)
    rows, failed = [], set()
    for robots in args.robots:
        timeout = timeout_for(robots, args.timeout, args.timeout_large)
        for label, checkout in methods:
            row = {"engine": label, "robots": robots, "grid": n, "status": "skipped"}
            if label not in failed:
                options = {"timeout": timeout, **({"previous": True} if checkout
                                                  else {}),
                           **({"pruned": True} if label.endswith("pruned") else {})}
                row = engines.run_subprocess("symbolic", robots, n, timeout + 30,
                                             options, checkout)
                row["engine"] = label
            row.update(placement=name, seed=seed, timeout_s=timeout)
            failed |= {label} if row["status"] != "ok" or row.get("cost") is None \
                else set()
            rows.append(row)
            print(line(row), flush=True)
        for row in engines.nusmv_rows(args.nusmv, robots, n, args.nusmv_budget,
                                      frozenset(failed)):
            row.update(placement=name, seed=seed, timeout_s=args.nusmv_budget)
            failed |= {row["engine"]} if row["status"] not in ("ok",) else set()
            rows.append(row)
            print(line(row), flush=True)
    return rows


def line(r: dict) -> str:
    """One run as a table line."""
    gap = r.get("gap")
    where = r["placement"] + (f":{r['seed']}" if r["placement"] == "random" else "")
    return (f"{where:>9} {r['grid']:>3}x{r['grid']:<3} {r['robots']:>3} "
            f"{r['engine']:>16} {r['status']:>8} {engines._fmt(r.get('cpu_s')):>8} "
            f"{engines._fmt(r.get('cost')):>7} {engines._fmt(r.get('lower_bound')):>7} "
            f"{'-' if gap is None else f'{100 * gap:.1f}%':>6}")


def merge(files, out: str) -> int:
    """The runs of ``files`` in one results file (the first file's header)."""
    try:
        parts = [json.loads(Path(f).read_text()) for f in files]
    except (OSError, ValueError) as exc:
        print(f"collisions.py: --merge: {exc}", file=sys.stderr)
        return 2
    head = dict(parts[0], runs=[r for p in parts for r in p["runs"]])
    Path(out).write_text(json.dumps(head, indent=1))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", nargs="*", type=int, default=list(ROBOTS))
    ap.add_argument("--grids", nargs="*", type=int, default=[10, 20])
    ap.add_argument("--placements", nargs="*", type=placement,
                    default=[placement(p) for p in PLACEMENTS],
                    help="border, random:SEED")
    ap.add_argument("--timeout", type=float, default=55.0,
                    help=f"the solve's timeout up to {LARGE} robots (s)")
    ap.add_argument("--timeout-large", type=float, default=280.0,
                    help=f"the solve's timeout above {LARGE} robots (s)")
    ap.add_argument("--previous", metavar="REF",
                    help="also run ltlsym as of git revision REF, side by side")
    ap.add_argument("--nusmv", metavar="PATH", help="also run this NuSMV binary")
    ap.add_argument("--pruned", action="store_true",
                    help="also solve on the model Algorithm 1 reduces (ltlsym's "
                         "default), whose optimum is over that model")
    ap.add_argument("--nusmv-budget", type=float, default=120.0)
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--merge", nargs="*", metavar="FILE",
                    help="write the runs of these results files (of runs in "
                         "parallel, one grid each) to --out as one, and stop")
    args = ap.parse_args(argv)
    if args.merge:
        return merge(args.merge, args.out)
    methods = [("symbolic", None)] + ([("symbolic pruned", None)] if args.pruned
                                      else [])
    if args.previous:
        methods.append((f"symbolic@{args.previous}",
                        engines.previous_checkout(args.previous)))
    rows = []
    for n in args.grids:
        for name, seed in args.placements:
            rows += column_runs(name, seed, n, args, methods)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({
        "family": "N robots, obstacle-free n x n grid, G F own target & "
                  "(G F meet_1 | G F meet_2); vertex and swap rules among all "
                  "robots, the meeting regions exempt; alpha = 1; full model",
        "engine": "symbolic, collision rules on demand with conflict-based search",
        "previous": args.previous, "nusmv": args.nusmv,
        "timeout_s": args.timeout, "timeout_large_s": args.timeout_large,
        "large": LARGE, "runs": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
