"""Translation quality: ltlsym's NBA sizes beside ltl2ba's, ltl3ba's and Spot's.

Usage: ``python benchmarks/translate.py [CORPUS.tsv]`` (default:
``tests/data/ltl_corpus.tsv``). Prints one
row per formula and a summary, then the scaling families (``G F p1 & ... &
G F pn`` and the engines benchmark's robot team: each robot ``G F`` its
target, the team meeting ``G F`` at one of two places); writes
``benchmarks/results/translate.json``.
"""

from __future__ import annotations

import csv
import json
import statistics
import sys
import time
from pathlib import Path

from ltlsym.automata.translate import translate
from ltlsym.ltl.parser import parse

GF_SIZES = (8, 16, 32, 64)
TEAM_SIZES = (4, 8, 16, 32)

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "tests" / "data" / "ltl_corpus.tsv"
OUT = ROOT / "benchmarks" / "results" / "translate.json"


def load(path: Path) -> list[dict]:
    if not path.exists():
        sys.exit(f"error: corpus not found: {path} (pass its path as the argument)")
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def measure(text: str) -> tuple[int, float]:
    """States of our NBA for ``text`` and the translation time in seconds."""
    f = parse(text)
    t0 = time.perf_counter()
    nba = translate(f)
    return nba.num_states, time.perf_counter() - t0


def gf_conjunction(n: int) -> str:
    return " & ".join(f"G F p{i}" for i in range(1, n + 1))


def team(n: int) -> str:
    """Robot ``i`` visits ``t_i`` infinitely often; all meet at ``m1`` or ``m2``."""
    goals = " & ".join(f"G F r{i}@t{i}" for i in range(1, n + 1))
    meet = [" & ".join(f"r{i}@m{k}" for i in range(1, n + 1)) for k in (1, 2)]
    return f"{goals} & (G F ({meet[0]}) | G F ({meet[1]}))"


def scaling() -> list[dict]:
    """States, edges and translation time of the two scaling families."""
    out = []
    print(f"\n{'family':>14} {'n':>3} {'states':>6} {'edges':>6} {'ms':>8}")
    for family, sizes, make in (("gf_conjunction", GF_SIZES, gf_conjunction),
                                ("team", TEAM_SIZES, team)):
        for n in sizes:
            f = parse(make(n))
            t0 = time.perf_counter()
            nba = translate(f)
            secs = time.perf_counter() - t0
            out.append({"family": family, "n": n, "states": nba.num_states,
                        "edges": len(nba.edges), "seconds": secs})
            print(f"{family:>14} {n:>3} {nba.num_states:>6} {len(nba.edges):>6} "
                  f"{secs * 1000:>8.1f}")
    return out


def main(argv: list[str]) -> int:
    path = Path(argv[1]) if len(argv) > 1 else DEFAULT
    rows = load(path)
    results = []
    print(f"{'ours':>4} {'l2ba':>4} {'l3ba':>4} {'spot':>4} {'ms':>8}  formula")
    for r in rows:
        states, secs = measure(r["formula"])
        rec = {"family": r["family"], "formula": r["formula"], "ours": states,
               "ltl2ba": int(r["ltl2ba_states"]), "ltl3ba": int(r["ltl3ba_states"]),
               "spot": int(r["spot_B_states"]), "seconds": secs}
        results.append(rec)
        sign = (states > rec["ltl2ba"]) - (states < rec["ltl2ba"])
        flag = {-1: " <", 0: "", 1: " >"}[sign]
        print(f"{states:>4} {rec['ltl2ba']:>4} {rec['ltl3ba']:>4} {rec['spot']:>4} "
              f"{secs * 1000:>8.1f}  {r['formula'][:70]}{flag}")
    times = [r["seconds"] for r in results]
    summary = {
        "formulas": len(results),
        "ours_le_ltl2ba": sum(r["ours"] <= r["ltl2ba"] for r in results),
        "ours_lt_ltl2ba": sum(r["ours"] < r["ltl2ba"] for r in results),
        "ours_gt_ltl2ba": sum(r["ours"] > r["ltl2ba"] for r in results),
        "total_ours": sum(r["ours"] for r in results),
        "total_ltl2ba": sum(r["ltl2ba"] for r in results),
        "total_ltl3ba": sum(r["ltl3ba"] for r in results),
        "total_spot": sum(r["spot"] for r in results),
        "worst_ratio_vs_spot": max(r["ours"] / max(r["spot"], 1) for r in results),
        "over_2x_spot": sum(r["ours"] > 2 * r["spot"] for r in results),
        "median_ms": statistics.median(times) * 1000,
        "max_ms": max(times) * 1000,
    }
    print()
    for k, v in summary.items():
        print(f"{k:>22}: {v:.3f}" if isinstance(v, float) else f"{k:>22}: {v}")
    families = scaling()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"corpus": str(path), "summary": summary,
                               "scaling": families, "results": results},
                              indent=1) + "\n")
    print(f"\nwrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
