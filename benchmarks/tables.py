"""The README's and docs' benchmark tables, rendered from benchmarks/results/*.json.

Each generated block of a markdown file sits between two marker comments, each
on a line of its own:

    <!-- table: paper -->
    | ... |
    <!-- /table: paper -->

and is exactly what the entry ``paper`` of ``TABLES`` renders from its JSON
file, so a figure in the docs is never typed by hand. An example's output is a
block too (``<!-- output: NAME -->``): what the command prints now. A new
table is one entry in ``TABLES`` (the JSON file's stem and a function of its
data) and one pair of markers where it goes.

    python benchmarks/tables.py            # rewrite every block from the JSON files
    python benchmarks/tables.py --check    # change nothing; exit 1 if one is stale

Exit codes: 0 every block is current (or was rewritten), 1 ``--check`` found a
stale block (each named by file, line and table), 2 bad input (an unknown,
unpaired or nested marker; a JSON file missing or unreadable).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import subprocess
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
BEGIN = re.compile(r"^<!-- (?:table|output): ([a-z0-9-]+) -->$")
END = re.compile(r"^<!-- /(?:table|output): ([a-z0-9-]+) -->$")


class TableError(Exception):
    """Bad input: a marker or a JSON file (its message names where)."""


# --- numbers as the docs print them ---------------------------------------------------


def secs(x: float) -> str:
    """Seconds to two significant digits below 1 s, three up to 100 s, whole
    seconds above (``0.095``, ``0.50``, ``1.04``, ``99.6``, ``138``)."""
    if x >= 99.95:
        return f"{x:.0f}"
    return f"{x:#.2g}" if x < 1 else f"{x:#.3g}"


def count(n: int) -> str:
    """An integer with thousands separators (``53,240``)."""
    return f"{n:,}"


def row(cells: Iterable[object]) -> str:
    """A markdown table row (an empty cell is ``| |``)."""
    return "|" + "|".join(f" {c} " if str(c) else " " for c in cells) + "|"


def table(head: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    return "\n".join([row(head), "|" + "---|" * len(head), *map(row, rows)])


# --- benchmarks/engines.py: the scaling family ----------------------------------------

ENGINE_COLUMNS = (("explicit", "explicit"), ("symbolic", "symbolic"),
                  ("explicit@", "previous: explicit"),
                  ("symbolic@", "previous: symbolic"),
                  ("NuSMV", "NuSMV `-dynamic`"),
                  ("NuSMV -dcx", "NuSMV `-dynamic -dcx`"))


def run_cell(run: dict | None, budget: float) -> str:
    """One engine's CPU seconds, or why there are none (empty: not run)."""
    if run is None or run["status"] == "skipped":
        return ""
    if run["status"] == "ok":
        return secs(run["cpu_s"])
    if run["status"] == "timeout":
        return f"> {run.get('budget_s', budget):g}"
    if run["status"] == "killed" and "memory" in run.get("message", ""):
        return "killed (memory)"
    return str(run["status"])


def _column(engine: str, previous: str | None) -> str | None:
    """The ``ENGINE_COLUMNS`` key of a run's engine (``symbolic@b52ba08`` is
    ``symbolic@`` when b52ba08 is the file's previous revision)."""
    if previous and engine.endswith("@" + previous):
        return engine[: -len(previous)]
    return engine if engine in dict(ENGINE_COLUMNS) else None


def _runs_by_size(data: dict) -> dict[int, dict[str, dict]]:
    """``robots -> column key -> run``, robots in the file's order."""
    out: dict[int, dict[str, dict]] = {}
    for run in data["runs"]:
        key = _column(run["engine"], data.get("previous"))
        if key is not None:
            out.setdefault(run["robots"], {})[key] = run
    return out


def _cost(runs: dict[str, dict], *keys: str) -> str:
    for key in keys:
        run = runs.get(key)
        if run is not None and run["status"] == "ok" and run.get("cost") is not None:
            return f"{run['cost']:g}"
    return ""


def engines_table(data: dict) -> str:
    """robots x engine, CPU seconds of the exact optimum (NuSMV: existence),
    then the optimum and the previous revision's optimum."""
    sizes = _runs_by_size(data)
    present = {k for runs in sizes.values() for k in runs}
    columns = [(k, label) for k, label in ENGINE_COLUMNS if k in present]
    previous = any(k.endswith("@") for k in present)
    head = ["robots"] + [label for _, label in columns]
    head += ["optimum"] + (["previous optimum"] if previous else [])
    budget = data.get("budget_s", 0)
    rows = []
    for robots, runs in sizes.items():
        cells = ["paper case" if robots == 0 else str(robots)]
        cells += [run_cell(runs.get(k), budget) for k, _ in columns]
        cells.append(_cost(runs, "symbolic", "explicit"))
        if previous:
            cells.append(_cost(runs, "symbolic@", "explicit@"))
        rows.append(cells)
    return table(head, rows)


def engines_random_text(data: dict) -> str:
    """The seeded random placements, in one sentence (the paper case left out)."""
    sizes = {r: runs for r, runs in _runs_by_size(data).items() if r > 0}
    budget = data.get("budget_s", 0)

    def series(key: str) -> str:
        return " / ".join(run_cell(runs.get(key), budget) or "-"
                          for runs in sizes.values())

    robots = " / ".join(str(r) for r in sizes)
    return (f"On seeded random placements (`--placement {data['placement']} "
            f"--seed {data['seed']}`): {robots} robots\n"
            f"take {series('symbolic')} CPU-s for the exact optimum, "
            f"NuSMV {series('NuSMV')} (`-dynamic`)\n"
            f"and {series('NuSMV -dcx')} (`-dynamic -dcx`) for existence "
            "(`benchmarks/results/engines-random.json`).")


# --- benchmarks/paper.py: the paper's case study --------------------------------------


def _variant(data: dict, variant: str, engine: str) -> dict:
    for r in data["paper"]:
        if r["variant"] == variant and r["engine"] == engine:
            return r
    raise TableError(f"paper.json: no {variant!r} row for engine {engine}")


def _sizes(regions: dict, robots: Sequence[str]) -> str:
    return ", ".join(str(regions[r]) for r in robots)


def cpu(r: dict) -> float:
    """A solve's CPU seconds (wall seconds in files written before they were
    measured)."""
    return r["cpu_seconds"] if r.get("cpu_seconds") is not None else r["seconds"]


def paper_table(data: dict) -> str:
    """The README's table: the paper's figures beside ours (default pruning)."""
    ref = data["paper_reference"]
    robots = list(ref["reduced_regions"])
    full = {e: _variant(data, "full", e) for e in ("explicit", "symbolic")}
    pruned = {e: _variant(data, "pruned", e) for e in ("explicit", "symbolic")}
    f, p = full["symbolic"], pruned["symbolic"]
    costs = {r["cost"] for r in (*full.values(), *pruned.values())}
    alike = ("pruned and full alike" if len(costs) == 1
             else f"full {f['cost']:g}, pruned {p['cost']:g}")
    q = "\\|Q~_{}\\|"
    rows = [
        ("NBA states for formula (3)", ref["nba_states"], p["nba_states"]),
        ("full product", f"{count(ref['product_states'])} (25 cells, obstacles "
         "counted)", f"{count(f['product_states'])} nominal "
         f"({f['regions'][robots[0]]} free regions), "
         f"{count(f['reachable_states'])} reachable"),
        ("reduced wTSs " + ", ".join(q.format(r) for r in robots),
         _sizes(ref["reduced_regions"], robots), _sizes(p["reduced_regions"], robots)),
        ("reduced product", count(ref["reduced_product_states"]),
         f"{count(p['reduced_product_states'])} nominal, "
         f"{count(p['reachable_states'])} reachable"),
        ("optimum", "(not reported)", f"{p['cost']:g} = {p['prefix_cost']:g} + "
         f"{p['suffix_cost']:g}, {alike} (optimal for the robots)"),
        ("CPU time, full model", "", f"explicit {secs(cpu(full['explicit']))} s, "
         f"symbolic {secs(cpu(full['symbolic']))} s"),
        ("CPU time, pruned", "", f"explicit {secs(cpu(pruned['explicit']))} s, "
         f"symbolic {secs(cpu(pruned['symbolic']))} s"),
    ]
    return table(("", "paper", "ltlsym"), rows)


def pruning_paper_table(data: dict) -> str:
    """docs/pruning.md: per quantity, the paper, our default pruning and the
    paper's own construction (every meeting region, targets in the order given)."""
    ref = data["paper_reference"]
    ours = _variant(data, "pruned", "symbolic")
    theirs = _variant(data, "pruned, paper's Pi", "symbolic")
    full = _variant(data, "full", "symbolic")
    costs_ours = {_variant(data, "pruned", e)["cost"] for e in ("explicit", "symbolic")}
    costs_theirs = {_variant(data, "pruned, paper's Pi", e)["cost"]
                    for e in ("explicit", "symbolic")}

    def cost(costs: set) -> str:
        text = " / ".join(f"{c:g}" for c in sorted(costs))
        return text + (" (= full optimum)" if costs == {full["cost"]} else "")

    rows = [(f"`|Q~_{r}|`", ref["reduced_regions"][r], ours["reduced_regions"][r],
             theirs["reduced_regions"][r]) for r in ref["reduced_regions"]]
    first = next(iter(ref["reduced_regions"]))
    rows += [
        ("`|Q_i|`", ref["regions"][first], f"{ours['regions'][first]} (free regions)",
         theirs["regions"][first]),
        ("NBA states", ref["nba_states"], ours["nba_states"], theirs["nba_states"]),
        ("full product (nominal)", count(ref["product_states"]),
         count(ours["product_states"]), count(theirs["product_states"])),
        ("reduced product (nominal)", count(ref["reduced_product_states"]),
         count(ours["reduced_product_states"]),
         count(theirs["reduced_product_states"])),
        ("reduced product (reachable)", "-", count(ours["reachable_states"]),
         count(theirs["reachable_states"])),
        ("growth iterations", "-", ours["prune_iterations"],
         theirs["prune_iterations"]),
        ("cost (both engines)", "-", cost(costs_ours), cost(costs_theirs)),
    ]
    return table(("quantity", "paper", "ltlsym (default)",
                  "ltlsym (paper's Pi, given order)"), rows)


def pruning_sizes_text(data: dict) -> str:
    """docs/pruning.md: the reduced product sizes as products of their factors."""
    nba = _variant(data, "pruned", "symbolic")["nba_states"]

    def product(variant: str) -> str:
        r = _variant(data, variant, "symbolic")
        factors = [*r["reduced_regions"].values(), nba]
        size = count(r["reduced_product_states"])
        return " * ".join(map(str, factors)) + f" = {size}"

    return ("With the paper's own construction (every meeting region) and the\n"
            f"minimising order our reduced product has {product(MIN_ORDER)} states, "
            f"with the\ndefault (one meeting region) {product('pruned')}.")


MIN_ORDER = "pruned, paper's Pi, min order"


def _solve_cell(r: dict) -> str:
    if r["status"] == "ok":
        return secs(cpu(r))
    if r["status"] == "skipped":
        return "skipped"
    return f"{r['status']} after {secs(r['seconds'])} s wall"


def _maybe(x: object) -> str:
    if x is None:
        return "-"
    if isinstance(x, int):
        return count(x)
    return f"{x:g}" if isinstance(x, float) else str(x)


def pruning_scaling_table(data: dict) -> str:
    """docs/pruning.md: the scaling family, full against pruned, per engine."""
    head = ("N x n", "engine", "full nominal", "reduced nominal", "full s",
            "pruned s", "full cost", "pruned cost")
    rows = [(r["size"], r["engine"], _maybe(r["full"]["product_states"]),
             _maybe(r["pruned"]["reduced_product_states"]), _solve_cell(r["full"]),
             _solve_cell(r["pruned"]), _maybe(r["full"]["cost"]),
             _maybe(r["pruned"]["cost"])) for r in data["scaling"]]
    return (table(head, rows) + "\n\n(CPU seconds of `ltlsym.solve`, at most "
            f"{data['budget_seconds']:g} s per solve; Python "
            f"{data['machine']['python']}.)")


# --- benchmarks/maps.py: map abstraction ----------------------------------------------


def maps_table(data: dict) -> str:
    """docs/maps.md: the abstraction's steps, best of the runs, per configuration."""
    head = ("pixels", "cell (m)", "inflate (m)", "moves", "read + classify s",
            "inflate s", "cells s", "abstract s", "wTS s", "regions")
    rows = [(r["pixels"], f"{r['cell_m']:g}", f"{r['inflate_m']:g}", r["moves"],
             secs(r["read_classify_s"]), secs(r["inflate_s"]), secs(r["cells_s"]),
             secs(r["abstract_s"]), secs(r["wts_s"]), count(r["regions"]))
            for r in data["rows"]]
    return (table(head, rows) + f"\n\n(Best of {data['repeat']} runs; target "
            f"{data['target_seconds']:g} s for read + classify + inflate + cells.)")


# --- the registry ---------------------------------------------------------------------


def command_output(args: Sequence[str], lines: int, more: str = "  ...") -> str:
    """A fenced block of the first ``lines`` lines that ``ltlsym ARGS`` prints,
    run from the checkout on this tree's ltlsym (then ``more`` if it printed
    more)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    out = subprocess.run([sys.executable, "-m", "ltlsym", *args], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    printed = out.stdout.rstrip("\n").split("\n")
    if out.returncode not in (0, 1) or not out.stdout:
        raise TableError(f"ltlsym {' '.join(args)}: exit {out.returncode}: "
                         f"{out.stderr.strip()[-300:]}")
    shown = printed[:lines] + ([more] if len(printed) > lines else [])
    return "\n".join(["```", *shown, "```"])


def stylus_events_table(data: dict) -> str:
    """The STyLuS* family with the events engine: per size and seed, the plan's
    cost, the proven bound, the gap and the run's CPU seconds and peak memory."""
    rows = []
    for r in data["runs"]:
        size = f"{r['robots']} x {count(r['regions'])}"
        if r.get("status") != "ok":
            rows.append([size, r["seed"], r.get("status", "?"), "", "", "",
                         secs(r["cpu_s"]), ""])
            continue
        rows.append([size, r["seed"], "verified", f"{r['cost']:,.0f}",
                     f"{r['lower_bound']:,.0f}", f"{100 * r['gap']:.1f} %",
                     secs(r["cpu_s"]), f"{r['peak_rss_mb']:,.0f}"])
    return table(["robots x regions", "seed", "plan", "cost J", "lower bound",
                  "gap", "CPU s", "peak MB"], rows)


# --- benchmarks/collisions.py: collision-free teams at scale --------------------------


def _where(r: dict) -> str:
    seed = f" seed {r['seed']}" if r["placement"] == "random" else ""
    return f"{r['grid']}x{r['grid']} {r['placement']}{seed}"


def collision_cell(r: dict | None) -> str:
    """CPU seconds of one run and its plan's cost, with its proven gap when
    it is not 0 (an answer at the timeout); why there is none otherwise."""
    if r is None or r["status"] == "skipped":
        return ""
    if r["status"] == "ok" and r.get("cost") is None:
        return f"no plan, {secs(r['cpu_s'])}"
    if r["status"] == "ok":
        gap = r.get("gap") or 0.0
        return f"{secs(r['cpu_s'])} ({r['cost']:g}" + (
            f", gap {100 * gap:.1f} %)" if gap > 0 else ")")
    if r["status"] in ("timeout", "limit"):
        limit = r.get("timeout_s") or r.get("budget_s") or round(r["wall_s"])
        return f"no answer, {limit:g} s"
    return str(r["status"])


def collisions_table(data: dict) -> str:
    """Team size x (grid, placement): ltlsym's CPU seconds and gap, with the
    previous revision and NuSMV where the file has them."""
    ours = ("symbolic", "symbolic pruned")
    methods = sorted(dict.fromkeys(r["engine"] for r in data["runs"]),
                     key=lambda m: ours.index(m) if m in ours else len(ours))
    places = list(dict.fromkeys(_where(r) for r in data["runs"]))
    by = {(r["robots"], _where(r), r["engine"]): r for r in data["runs"]}
    labels = {"symbolic": "", f"symbolic@{data.get('previous')}": "previous: ",
              "symbolic pruned": "pruned: ",
              "NuSMV": "NuSMV: ", "NuSMV -dcx": "NuSMV -dcx: "}
    rows = []
    for robots in dict.fromkeys(r["robots"] for r in data["runs"]):
        for m in methods:
            cells = [collision_cell(by.get((robots, w, m))) for w in places]
            if any(cells):
                rows.append([f"{labels.get(m, m + ': ')}{robots}", *cells])
    return table(["robots", *places], rows)


@dataclasses.dataclass(frozen=True)
class Table:
    """A generated block: the stem of its JSON file in the results folder and
    the function that renders the file's data as markdown (``source`` None:
    the block is a command's output, ``render`` gets no data)."""

    source: str | None
    render: Callable[[dict], str]


TABLES: dict[str, Table] = {
    "engines": Table("engines", engines_table),
    "engines-random": Table("engines-random", engines_random_text),
    "paper": Table("paper", paper_table),
    "pruning-paper": Table("paper", pruning_paper_table),
    "pruning-sizes": Table("paper", pruning_sizes_text),
    "pruning-scaling": Table("paper", pruning_scaling_table),
    "maps": Table("maps", maps_table),
    "stylus-events": Table("stylus-events", stylus_events_table),
    "collisions": Table("collisions", collisions_table),
    "collisions-pruned": Table("collisions-pruned", collisions_table),
    "plan-paper": Table(None, lambda _: command_output(["plan", "specs/paper.yaml"],
                                                       8)),
}


def documents(root: Path = ROOT) -> list[Path]:
    """The markdown files that may hold generated blocks."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


@dataclasses.dataclass(frozen=True)
class Block:
    """A generated block of a document: its table's name, the line numbers
    (0-based) of its two markers, and the text between them."""

    name: str
    begin: int
    end: int
    text: str


def blocks(text: str, where: str = "") -> list[Block]:
    """The generated blocks of a markdown text, in order; ``TableError`` (with
    ``where`` and the line) on an unknown name, a block left open, an end
    without a begin, or a block inside another."""
    lines = text.split("\n")
    found, open_at, name = [], None, ""
    for i, line in enumerate(lines):
        begin, end = BEGIN.match(line), END.match(line)
        if begin:
            if open_at is not None:
                raise TableError(f"{where}:{i + 1}: table {begin[1]!r} begins inside "
                                 f"table {name!r} (line {open_at + 1})")
            name, open_at = begin[1], i
            if name not in TABLES:
                raise TableError(f"{where}:{i + 1}: unknown table {name!r} (known: "
                                 f"{', '.join(TABLES)})")
        elif end:
            if open_at is None or end[1] != name:
                raise TableError(f"{where}:{i + 1}: end of table {end[1]!r} without "
                                 "its begin marker")
            found.append(Block(name, open_at, i, "\n".join(lines[open_at + 1:i])))
            open_at = None
    if open_at is not None:
        raise TableError(f"{where}:{open_at + 1}: table {name!r} has no end marker "
                         f"<!-- /table: {name} -->")
    return found


def load(source: str, results: Path) -> dict:
    """The data of ``results/SOURCE.json``; ``TableError`` naming the file."""
    path = results / f"{source}.json"
    try:
        return json.loads(path.read_text())
    except OSError as exc:
        raise TableError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise TableError(f"{path}: not JSON: {exc}") from None


def render(name: str, results: Path = RESULTS) -> str:
    """What the block ``name`` holds, rendered from its JSON file."""
    entry = TABLES[name]
    if entry.source is None:
        return entry.render({})
    data = load(entry.source, results)
    try:
        return entry.render(data).rstrip("\n")
    except (KeyError, TypeError, ValueError, StopIteration) as exc:
        raise TableError(f"{results / (entry.source + '.json')}: table {name!r}: "
                         f"missing or bad field ({type(exc).__name__}: {exc})"
                         ) from None


def regenerate(text: str, results: Path = RESULTS, where: str = "") -> str:
    """``text`` with every generated block rendered anew."""
    lines = text.split("\n")
    for block in reversed(blocks(text, where)):
        lines[block.begin + 1:block.end] = render(block.name, results).split("\n")
    return "\n".join(lines)


def stale(paths: Iterable[Path], results: Path = RESULTS) -> list[str]:
    """``FILE:LINE: table NAME is stale`` for every block that differs from
    its rendering."""
    out = []
    for path in paths:
        text = path.read_text()
        for block in blocks(text, str(path)):
            if block.text != render(block.name, results):
                out.append(f"{path}:{block.begin + 1}: table {block.name!r} is "
                           f"stale (run python benchmarks/tables.py)")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="change nothing; exit 1 when a table is stale")
    ap.add_argument("--results", type=Path, default=RESULTS, metavar="DIR",
                    help="the JSON files (default benchmarks/results)")
    ap.add_argument("files", nargs="*", type=Path,
                    help="markdown files (default README.md and docs/*.md)")
    args = ap.parse_args(argv)
    paths = args.files or documents()
    try:
        if args.check:
            problems = stale(paths, args.results)
            for line in problems:
                print(line, file=sys.stderr)
            return 1 if problems else 0
        for path in paths:
            text = path.read_text()
            new = regenerate(text, args.results, str(path))
            if new != text:
                path.write_text(new)
                print(f"rewrote {path}")
    except (TableError, OSError) as exc:
        print(f"tables.py: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
