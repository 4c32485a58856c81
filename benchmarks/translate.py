"""Translation quality and speed: ltlsym's NBA sizes beside ltl2ba's, ltl3ba's
and Spot's on a corpus, and translation times on scaling families.

Usage: ``python benchmarks/translate.py [CORPUS.tsv] [--quick] [--timeout S]
[--out FILE.json]`` (corpus default: ``tests/data/ltl_corpus.tsv``). Prints one
row per corpus formula and a summary, then the scaling families:

- ``gf_conjunction``: ``G F p1 & ... & G F pn``;
- ``team``: the engines benchmark's robot team, each robot ``G F`` its target,
  the team meeting ``G F`` at one of two places;
- ``collisions``: collision avoidance written by hand, ``G !(ri@k & rj@k)`` for
  every pair of robots and every cell (``n`` conjuncts: 3 robots on n/3 cells,
  5 robots on n/10 cells);
- ``collisions_meet``: the same with the team meeting ``G F (r1@m & ... )`` at
  one of two cells, which the collision conjuncts leave out;
- ``nested_next``: ``G (!p0 | X (!p0 | X (... X !p0)))`` with ``n`` nested
  ``X`` (no ``p0`` at ``n + 1`` consecutive steps; ``n + 1`` states).

Writes ``benchmarks/results/translate.json`` (``translate-quick.json`` with
``--quick``, which runs only the smaller family sizes), atomically.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from ltlsym.automata.translate import translate
from ltlsym.errors import ResourceLimit
from ltlsym.limits import Limits
from ltlsym.ltl.parser import parse

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "tests" / "data" / "ltl_corpus.tsv"
RESULTS = ROOT / "benchmarks" / "results"


def gf_conjunction(n: int) -> str:
    return " & ".join(f"G F p{i}" for i in range(1, n + 1))


def team(n: int) -> str:
    """Robot ``i`` visits ``t_i`` infinitely often; all meet at ``m1`` or ``m2``."""
    goals = " & ".join(f"G F r{i}@t{i}" for i in range(1, n + 1))
    meet = [" & ".join(f"r{i}@m{k}" for i in range(1, n + 1)) for k in (1, 2)]
    return f"{goals} & (G F ({meet[0]}) | G F ({meet[1]}))"


def _shape(n: int) -> tuple[int, int]:
    """Robots and cells for ``n`` collision conjuncts (3 robots: 3 pairs a cell,
    5 robots: 10 pairs a cell)."""
    return (5, n // 10) if n % 10 == 0 and n >= 100 else (3, n // 3)


def collisions(n: int, meet: bool = False) -> str:
    """``G !(ri@k & rj@k)`` for every pair of robots and every cell; with
    ``meet``, two more cells where the whole team meets ``G F``."""
    robots, cells = _shape(n)
    parts = [f"G !(r{i}@{k} & r{j}@{k})" for k in range(1, cells + 1)
             for i in range(1, robots + 1) for j in range(i + 1, robots + 1)]
    text = " & ".join(parts)
    if meet:
        places = [" & ".join(f"r{i}@{c}" for i in range(1, robots + 1))
                  for c in (cells + 1, cells + 2)]
        text += f" & (G F ({places[0]}) | G F ({places[1]}))"
    return text


def nested_next(k: int) -> str:
    text = "!p0"
    for _ in range(k):
        text = f"!p0 | X ({text})"
    return f"G ({text})"


FAMILIES = {  # name: (builder, sizes, quick sizes)
    "gf_conjunction": (gf_conjunction, (8, 16, 32, 64), (8, 16)),
    "team": (team, (4, 8, 16, 32), (4, 8)),
    "collisions": (collisions, (15, 24, 75, 200), (15, 24, 75)),
    "collisions_meet": (lambda n: collisions(n, meet=True), (15, 24, 75, 200),
                        (15, 75)),
    "nested_next": (nested_next, (5, 9, 10, 11, 15, 20), (5, 10, 20)),
}


def load(path: Path) -> list[dict]:
    if not path.exists():
        sys.exit(f"error: corpus not found: {path} (pass its path as the argument)")
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def measure(text: str, timeout: float | None = None) -> dict:
    """States, edges and translation time (seconds) of ``text``; ``states`` is
    ``None`` when the time limit was reached."""
    f = parse(text)
    t0 = time.perf_counter()
    try:
        nba = translate(f, limits=None if timeout is None else Limits(timeout))
    except ResourceLimit:
        return {"states": None, "edges": None, "seconds": time.perf_counter() - t0}
    return {"states": nba.num_states, "edges": len(nba.edges),
            "seconds": time.perf_counter() - t0}


def corpus(rows: list[dict], timeout: float | None) -> tuple[list[dict], dict]:
    """One record per formula, and the summary."""
    results = []
    print(f"{'ours':>4} {'l2ba':>4} {'l3ba':>4} {'spot':>4} {'ms':>8}  formula")
    for r in rows:
        m = measure(r["formula"], timeout)
        rec = {"family": r["family"], "formula": r["formula"], "ours": m["states"],
               "ltl2ba": int(r["ltl2ba_states"]), "ltl3ba": int(r["ltl3ba_states"]),
               "spot": int(r["spot_B_states"]), "seconds": m["seconds"]}
        results.append(rec)
        ours = "-" if rec["ours"] is None else rec["ours"]
        flag = "" if rec["ours"] is None else \
            {-1: " <", 0: "", 1: " >"}[(rec["ours"] > rec["ltl2ba"])
                                       - (rec["ours"] < rec["ltl2ba"])]
        print(f"{ours:>4} {rec['ltl2ba']:>4} {rec['ltl3ba']:>4} {rec['spot']:>4} "
              f"{rec['seconds'] * 1000:>8.1f}  {r['formula'][:70]}{flag}")
    done = [r for r in results if r["ours"] is not None]
    times = [r["seconds"] for r in results]
    summary = {
        "formulas": len(results),
        "limit_reached": len(results) - len(done),
        "ours_le_ltl2ba": sum(r["ours"] <= r["ltl2ba"] for r in done),
        "ours_lt_ltl2ba": sum(r["ours"] < r["ltl2ba"] for r in done),
        "ours_gt_ltl2ba": sum(r["ours"] > r["ltl2ba"] for r in done),
        "total_ours": sum(r["ours"] for r in done),
        "total_ltl2ba": sum(r["ltl2ba"] for r in done),
        "total_ltl3ba": sum(r["ltl3ba"] for r in done),
        "total_spot": sum(r["spot"] for r in done),
        "worst_ratio_vs_spot": max((r["ours"] / max(r["spot"], 1) for r in done),
                                   default=0.0),
        "over_2x_spot": sum(r["ours"] > 2 * r["spot"] for r in done),
        "median_ms": statistics.median(times) * 1000 if times else 0.0,
        "max_ms": max(times, default=0.0) * 1000,
    }
    print()
    for k, v in summary.items():
        print(f"{k:>22}: {v:.3f}" if isinstance(v, float) else f"{k:>22}: {v}")
    return results, summary


def scaling(quick: bool, timeout: float | None) -> list[dict]:
    """States, edges and translation time of every family size."""
    out = []
    print(f"\n{'family':>16} {'n':>4} {'states':>6} {'edges':>6} {'ms':>9}")
    for family, (make, sizes, quick_sizes) in FAMILIES.items():
        for n in quick_sizes if quick else sizes:
            m = measure(make(n), timeout)
            out.append({"family": family, "n": n, **m})
            states = "limit" if m["states"] is None else m["states"]
            edges = "-" if m["edges"] is None else m["edges"]
            print(f"{family:>16} {n:>4} {states:>6} {edges:>6} "
                  f"{m['seconds'] * 1000:>9.1f}")
    return out


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` whole or not at all (a rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps(data, indent=1) + "\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="benchmarks/translate.py",
        description="NBA sizes on the LTL corpus against ltl2ba, ltl3ba and Spot, "
        "and translation times on scaling families (table on stdout, JSON file).")
    ap.add_argument("corpus", nargs="?", type=Path, default=DEFAULT,
                    help=f"the corpus TSV (default: {DEFAULT.relative_to(ROOT)})")
    ap.add_argument("--quick", action="store_true",
                    help="only the smaller family sizes; writes translate-quick.json")
    ap.add_argument("--timeout", type=float, default=None, metavar="S",
                    help="time limit per translation in seconds (reported as "
                    "'limit')")
    ap.add_argument("--out", type=Path, default=None, metavar="FILE.json",
                    help="where to write the results (default: "
                    "benchmarks/results/translate.json)")
    return ap.parse_args(argv)


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    rows = load(args.corpus)
    results, summary = corpus(rows, args.timeout)
    families = scaling(args.quick, args.timeout)
    out = args.out or RESULTS / ("translate-quick.json" if args.quick
                                 else "translate.json")
    write_json(out, {"corpus": str(args.corpus), "quick": args.quick,
                     "summary": summary, "scaling": families, "results": results})
    shown = out.relative_to(ROOT) if out.is_relative_to(ROOT) else out
    print(f"\nwrote {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
