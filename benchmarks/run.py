"""Run every ltlsym benchmark, then summarise: markdown tables and a plot.

Each benchmark script (translate, explicit, engines, paper, maps) runs as its own
subprocess, one after the other (the figures are measured side by side in one
run, on one machine), with its own flags; ``--budget`` (as the script's
``--budget`` or ``--timeout``) and ``--quick`` are passed on to the scripts
whose ``--help`` offers them (``engines`` gets small ``--sizes`` instead).
A script that is absent, fails or overruns its wall limit is reported in the
summary, and the rest still run. Afterwards every ``*.json`` of the results
folder is read and turned into ``summary.md`` (how each script ran is kept in
``run.json``), and ``engines.json`` into the log-log plot ``scaling.png``
(seconds against product size per engine).

The machine is never exceeded: every script runs in its own process group
with an address-space cap (``--max-memory``, default half the machine's
memory; its own subprocesses inherit it) and CPU seconds capped at the wall
limit, and the whole group is killed when the script overruns ``--wall`` or
this runner is stopped.

The results folder is ``benchmarks/results/`` (tracked: only a full run
changes it), or ``benchmarks/results-quick/`` with ``--quick`` (git-ignored),
or ``--results DIR``. Scripts that always write under ``benchmarks/results/``
are run from a scratch copy of the checkout whose ``benchmarks/results`` is
that folder, so a quick run never overwrites the tracked figures.

    python benchmarks/run.py [--budget S] [--quick] [--only NAME ...] [--summary-only]
        [--script-args NAME='FLAGS' ...] [--results DIR] [--max-memory SIZE]
        [--wall S]
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
QUICK_RESULTS = HERE / "results-quick"
SCRIPTS = ("translate", "explicit", "engines", "paper", "maps")
QUICK_ARGS = {"engines": ["--sizes", "1x5", "2x5", "2x10"]}
"""``--quick`` flags for the scripts that have no ``--quick`` of their own."""
QUICK_WALL = 90.0
"""``--quick``: wall (and CPU) seconds per script at most ..."""
QUICK_TOTAL = 285.0
"""... and all scripts together within this (under 5 minutes): each script gets
at most an equal share of what the scripts before it left."""
QUICK_BUDGET = 20.0
"""``--quick``: seconds per solve, passed on as the scripts' budget."""
SIZE_KEYS = ("product_states", "nominal_product", "nominal_states", "product",
             "reachable_states", "states")
TIME_KEYS = ("seconds", "wall_s", "seconds_total", "total_seconds", "time", "wall")
ENGINE_KEYS = ("engine", "method", "solver")


# --- running ---------------------------------------------------------------------


def script_flags(path: Path) -> str:
    """The ``--help`` text of a script (empty when it has none)."""
    try:
        out = subprocess.run([sys.executable, str(path), "--help"],
                             capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return out.stdout + out.stderr


def command_for(path: Path, budget: float | None, extra: Sequence[str] = (),
                quick: bool = False) -> list[str]:
    """The script's command line: the budget as ``--budget`` (or ``--timeout``)
    and ``--quick`` only when the script's ``--help`` offers them."""
    cmd = [sys.executable, str(path), *extra]
    if budget is None and not quick:
        return cmd
    flags = set(re.findall(r"--[a-z][a-z-]*", script_flags(path)))
    if budget is not None:
        flag = next((f for f in ("--budget", "--timeout") if f in flags), None)
        if flag and flag not in extra:
            cmd += [flag, f"{budget:g}"]
    if quick and "--quick" in flags:
        cmd.append("--quick")
    return cmd


def memory_default() -> int:
    """Half the machine's memory, and no more than is free now less 1 GiB."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    available = total
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    available = int(line.split()[1]) * 1024
    except OSError:
        pass
    return max(1 << 30, min(total // 2, available - (1 << 30)))


def parse_size(text: str) -> int:
    """``4G``, ``512M``, ``200MB`` -> bytes (powers of 1024)."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*([kmgt]?)(?:i?b)?\s*", text, re.I)
    if m is None or float(m.group(1)) <= 0:
        raise argparse.ArgumentTypeError(f"not a memory size: {text!r}")
    return int(float(m.group(1)) * 1024 ** " kmgt".index(m.group(2).lower() or " "))


def _child_limits(memory: int | None, cpu: float) -> None:
    """In the script's process: its own process group (killed as one), an
    address-space cap and a CPU-seconds cap, inherited by its subprocesses."""
    if memory:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    seconds = max(1, int(cpu))
    resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 5))


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_script(name: str, budget: float | None, wall: float,
               extra: Sequence[str] = (), quick: bool = False,
               memory: int | None = None, tree: Path = ROOT) -> dict:
    """Run one benchmark script under the limits; a record of what happened
    (never raises, but for an interrupt, after killing the script's group).
    ``tree``: the checkout (or scratch copy) whose ``benchmarks/`` to run."""
    path = tree / "benchmarks" / f"{name}.py"
    if not path.exists():
        return {"name": name, "status": "absent", "seconds": 0.0,
                "note": f"benchmarks/{name}.py does not exist"}
    cmd = command_for(path, budget, extra, quick)
    started = time.monotonic()
    print(f"== {name}: {' '.join(cmd[1:])}", flush=True)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(cmd, cwd=tree, stdout=out, stderr=err,
                                stdin=subprocess.DEVNULL, start_new_session=True,
                                preexec_fn=lambda: _child_limits(memory, wall))
        try:
            status, usage = _wait(proc, wall)
        except BaseException:
            _kill_group(proc.pid)
            os.waitpid(proc.pid, 0)
            proc.returncode = -9
            raise
        _kill_group(proc.pid)  # anything the script left behind
        out.seek(0)
        err.seek(0)
        stdout = out.read().decode(errors="replace")
        stderr = err.read().decode(errors="replace")
    seconds = time.monotonic() - started
    record = {"name": name, "seconds": seconds, "command": cmd[1:],
              "peak_rss_mb": round(usage.ru_maxrss / 1024, 1) if usage else None,
              "max_memory_mb": memory and memory >> 20}
    if status is None:
        return {**record, "status": "overran", "seconds": wall,
                "note": f"stopped after the wall limit of {wall:g} s",
                "output": stdout[-2000:]}
    sys.stdout.write(stdout)
    code = os.waitstatus_to_exitcode(status)
    proc.returncode = code
    record["status"] = "ok" if code == 0 else f"failed (exit {code})"
    record["note"] = failure_reason(code, stderr, stdout, wall) if code else ""
    if code and usage and memory and usage.ru_maxrss * 1024 > 0.9 * memory:
        record["note"] = f"memory cap of {memory >> 20} MB reached; " + record["note"]
    return record


def failure_reason(code: int, stderr: str, stdout: str, cpu: float) -> str:
    """Why a script failed, in one line: the signal that ended it, else the
    last line it wrote on stderr (a traceback's last line is the error), else
    on stdout."""
    if code == -signal.SIGXCPU:
        return f"CPU limit of {max(1, int(cpu))} s reached (SIGXCPU)"
    if code < 0:
        name = signal.Signals(-code).name if -code in signal.valid_signals() else ""
        return f"killed by signal {-code} {name}".rstrip()
    for text in (stderr, stdout):
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
        if lines:
            return lines[-1][:300]
    return f"exit {code} without a word on stdout or stderr"


def run_all(names: Sequence[str], budget: float | None, wall: float,
            extra: dict, quick: bool, memory: int | None, tree: Path,
            total: float | None = None) -> list[dict]:
    """Every script one after the other; with ``total``, each script's wall
    limit is at most an equal share of the seconds left for the rest."""
    started = time.monotonic()
    runs = []
    for k, name in enumerate(names):
        limit = wall
        if total is not None:
            left = total - (time.monotonic() - started)
            limit = max(1.0, min(wall, left / (len(names) - k)))
        runs.append(run_script(name, budget, limit, extra.get(name, ()), quick,
                               memory, tree))
    return runs


def _wait(proc: subprocess.Popen, wall: float):
    """``(wait status, rusage)`` of ``proc`` (its peak RSS covers the
    subprocesses it waited for), or ``(None, None)`` after killing its group
    at the wall limit."""
    deadline = time.monotonic() + wall
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            return status, usage
        if time.monotonic() > deadline:
            _kill_group(proc.pid)
            os.waitpid(proc.pid, 0)
            proc.returncode = -9
            return None, None
        time.sleep(0.1)


def scratch_tree(results: Path) -> Path:
    """A scratch copy of the checkout for scripts that write under
    ``benchmarks/results/``: the benchmark scripts copied (they find the
    checkout from their own path), everything else linked, and
    ``benchmarks/results`` a link to ``results``."""
    tree = Path(tempfile.mkdtemp(prefix="ltlsym-bench-"))
    for entry in ROOT.iterdir():
        if entry.name not in ("benchmarks", ".git"):
            (tree / entry.name).symlink_to(entry)
    (tree / "benchmarks").mkdir()
    for entry in HERE.iterdir():
        if entry.name.startswith("results"):
            continue
        if entry.suffix == ".py":
            shutil.copy2(entry, tree / "benchmarks" / entry.name)
        else:
            (tree / "benchmarks" / entry.name).symlink_to(entry)
    (tree / "benchmarks" / "results").symlink_to(results.resolve())
    return tree


# --- reading results -------------------------------------------------------------


def load_results(folder: Path = RESULTS) -> dict[str, object]:
    """Every ``*.json`` of ``folder`` by stem (unreadable files are skipped)."""
    out = {}
    for f in sorted(folder.glob("*.json")):
        try:
            out[f.stem] = json.loads(f.read_text())
        except (OSError, ValueError) as exc:
            out[f.stem] = {"error": f"unreadable: {exc}"}
    return out


def tables_of(data, title: str = "") -> list[tuple[str, list[dict]]]:
    """The tables inside a results document: every list of flat dicts, found
    anywhere in it, under the path of keys that leads to it."""
    found: list[tuple[str, list[dict]]] = []
    if isinstance(data, list) and data and all(isinstance(r, dict) for r in data):
        found.append((title, data))
    elif isinstance(data, dict) and data and all(_flat(v) for v in data.values()):
        found.append((title, [{"": k, **v} for k, v in data.items()]))
    elif isinstance(data, dict):
        scalars = {k: v for k, v in data.items() if not isinstance(v, (dict, list))}
        if scalars and len(scalars) == len(data):
            found.append((title, [scalars]))
        for k, v in data.items():
            if isinstance(v, (dict, list)):
                found.extend(tables_of(v, f"{title}.{k}" if title else str(k)))
        if scalars and len(scalars) != len(data):
            found.insert(0, (title, [scalars]))
    return found


def _flat(v) -> bool:
    return isinstance(v, dict) and bool(v) and not any(
        isinstance(x, (dict, list)) for x in v.values())


def markdown_table(rows: list[dict], max_rows: int = 60) -> str:
    """A markdown table over the union of the rows' keys (first-seen order)."""
    keys: list[str] = []
    for r in rows:
        keys.extend(k for k in r if k not in keys)
    nested = {k for k in keys
              if all(isinstance(r.get(k), (dict, list, type(None))) for r in rows)
              and any(r.get(k) is not None for r in rows)}
    keys = [k for k in keys if k not in nested]  # details stay in the JSON
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows[:max_rows]:
        lines.append("| " + " | ".join(cell(r.get(k)) for k in keys) + " |")
    if len(rows) > max_rows:
        lines.append(f"\n({len(rows) - max_rows} more rows in the JSON file)")
    return "\n".join(lines)


def cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v) or math.isinf(v):
            return str(v)
        return str(int(v)) if v.is_integer() and abs(v) < 1e15 else f"{v:.4g}"
    if isinstance(v, int) and abs(v) >= 10**9:
        return f"{v:.3g}"
    if isinstance(v, (dict, list)):
        return json.dumps(v, separators=(",", ":"))[:80].replace("|", "\\|")
    return str(v).replace("|", "\\|").replace("\n", " ")


# --- the scaling plot ------------------------------------------------------------


def scaling_points(data) -> dict[str, list[tuple[float, float, str]]]:
    """``engine -> [(product size, seconds, case)]`` from engines.json rows: either
    long rows (an ``engine`` key, a size key and a time key) or wide rows (a
    size key and ``<engine>_seconds`` / ``seconds_<engine>`` keys)."""
    points: dict[str, list[tuple[float, float]]] = {}
    for _, rows in tables_of(data):
        for r in rows:
            if r.get("status", "ok") != "ok":
                continue
            size = _first_number(r, SIZE_KEYS)
            if size is None or size <= 0:
                continue
            engine = next((str(r[k]) for k in ENGINE_KEYS if k in r), None)
            if engine is not None:
                if r.get("pruned") is True:
                    engine += "+prune"
                t = _first_number(r, TIME_KEYS)
                if t is not None and t > 0:
                    points.setdefault(engine, []).append((size, t, _label(r)))
                continue
            for k, v in r.items():
                m = re.fullmatch(r"(?:seconds_(\w+)|(\w+?)_seconds)", k)
                if m and _is_number(v) and v > 0:
                    points.setdefault(m.group(1) or m.group(2), []).append(
                        (size, v, _label(r)))
    return {e: sorted(p) for e, p in points.items()}


def _label(row: dict) -> str:
    """A short name for a benchmark case: its name, else robots x grid side."""
    for key in ("name", "case", "spec"):
        if row.get(key):
            return str(row[key])
    robots, grid = row.get("robots"), row.get("grid")
    if robots == 0:
        return "paper"
    if robots is not None and grid is not None:
        return f"{robots}r {grid}x{grid}"
    return ""


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _first_number(row: dict, keys) -> float | None:
    for k in keys:
        if _is_number(row.get(k)):
            return float(row[k])
    return None


def plot_scaling(points: dict[str, list[tuple[float, float, str]]],
                 path: Path) -> bool:
    """Log-log plot of seconds against product size, one line per engine."""
    if not points:
        return False
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return False
    fig = Figure(figsize=(7, 5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for k, (engine, pts) in enumerate(sorted(points.items())):
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "os^dv"[k % 5],
                linestyle="none", markersize=7, alpha=0.8, label=engine)
        for x, y, label in pts:
            if label:
                ax.annotate(label, (x, y), xytext=(5, -3 + 8 * (k % 2)),
                            textcoords="offset points", fontsize=7, alpha=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("product states (nominal)")
    ax.set_ylabel("seconds (whole solve)")
    ax.set_title("ltlsym: time against product size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    return True


# --- the summary -----------------------------------------------------------------


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            names = [ln.split(":", 1)[1].strip() for ln in fh
                     if ln.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} logical CPUs, {platform.system()} "
            f"{platform.release()}, Python {platform.python_version()}")


def utc_now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def summary(runs: list[dict], results: dict, plotted: bool,
            settings: str = "", when: str | None = None, fresh: bool = True) -> str:
    """The markdown summary: how each script ran, then each result's tables.

    ``fresh``: the results were all measured by this run; otherwise (``--summary-
    only``) they are the JSON files as found, each from its script's last run.
    """
    out = ["# ltlsym benchmarks", ""]
    if fresh:
        out += [f"Run {when or utc_now()} on {machine()}.", ""]
    else:
        out += [f"Summarised {utc_now()} on {machine()} from the JSON files in "
                "benchmarks/results, each as its script last wrote it."]
        if when:
            out[-1] += f" The last run of every script by run.py was at {when}:"
        out.append("")
    if settings:
        out += [settings, ""]
    if runs:
        out += ["| benchmark | status | seconds | note |", "|---|---|---|---|"]
        for r in runs:
            out.append(f"| {r['name']} | {r['status']} | {r['seconds']:.1f} | "
                       f"{cell(r.get('note', ''))} |")
        out.append("")
    absent = [r["name"] for r in runs if r["status"] == "absent"]
    if absent:
        out += [f"Not run (script absent): {', '.join(absent)}.", ""]
    if plotted:
        out += ["![time against product size](scaling.png)", ""]
    for name, data in results.items():
        if name == "summary":
            continue
        out += [f"## {name}", ""]
        tables = tables_of(data)
        if not tables:
            out += ["(no tables in this file)", ""]
        for title, rows in tables:
            if title:
                out += [f"### {title}", ""]
            out += [markdown_table(rows), ""]
    return "\n".join(out).rstrip() + "\n"


def _settings(record: dict) -> str:
    """How the figures were measured, as one sentence."""
    if not record.get("runs"):
        return ""
    budget = record.get("budget")
    parts = [f"budget {budget:g} s per solve" if budget else "each script's own budget"]
    if record.get("quick"):
        parts.append("the scripts' --quick sizes")
    if record.get("max_memory_mb"):
        parts.append(f"at most {record['max_memory_mb']} MB of address space and "
                     f"{record.get('wall_s', 0):g} s per script")
    return "Settings: " + ", ".join(parts) + "; one script after the other."


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=float, default=None,
                    help="per-solve budget in seconds, passed as --budget or "
                    f"--timeout (default: the scripts' own; quick {QUICK_BUDGET:g})")
    ap.add_argument("--quick", action="store_true",
                    help="small sizes (the scripts' --quick); results go to "
                    "benchmarks/results-quick/")
    ap.add_argument("--wall", type=float, default=None,
                    help="wall limit per script in seconds (default 1800, "
                    f"quick {QUICK_WALL:g}); CPU seconds are capped at it too")
    ap.add_argument("--max-memory", type=parse_size, default=None, metavar="SIZE",
                    help="address-space cap per script process, e.g. 8G "
                    "(default: half the machine's memory)")
    ap.add_argument("--results", type=Path, default=None, metavar="DIR",
                    help="where results go (default benchmarks/results, with "
                    "--quick benchmarks/results-quick)")
    ap.add_argument("--only", nargs="+", choices=SCRIPTS, help="run only these")
    ap.add_argument("--script-args", action="append", default=[],
                    metavar="NAME=ARGS", help="extra flags for one script, e.g. "
                    "engines='--sizes 1x5 2x5' (repeatable)")
    ap.add_argument("--summary-only", action="store_true",
                    help="do not run anything; summarise the JSON files there")
    args = ap.parse_args(argv)
    results = args.results or (QUICK_RESULTS if args.quick else RESULTS)
    results.mkdir(parents=True, exist_ok=True)
    wall = args.wall or (QUICK_WALL if args.quick else 1800.0)
    if args.quick and args.budget is None:
        args.budget = QUICK_BUDGET
    memory = args.max_memory or memory_default()
    extra = {n: shlex.split(a) for n, a in
             (x.split("=", 1) for x in args.script_args if "=" in x)}
    if args.quick:
        extra = {**QUICK_ARGS, **extra}
    log = results / "run.json"
    if args.summary_only:
        record = json.loads(log.read_text()) if log.exists() else {}
    else:
        signal.signal(signal.SIGTERM, _raise_interrupt)
        same = results.resolve() == RESULTS.resolve()
        tree = ROOT if same else scratch_tree(results)
        started = utc_now()
        try:
            runs = run_all(args.only or SCRIPTS, args.budget, wall, extra,
                           args.quick, memory, tree,
                           QUICK_TOTAL if args.quick else None)
        except KeyboardInterrupt:
            print("run.py: stopped; the script running was killed", file=sys.stderr)
            return 130
        finally:
            if tree != ROOT:
                shutil.rmtree(tree, ignore_errors=True)
        record = {"when": started, "machine": machine(), "budget": args.budget,
                  "quick": args.quick, "wall_s": wall, "max_memory_mb": memory >> 20,
                  "runs": runs}
        log.write_text(json.dumps(record, indent=1))
    runs = record.get("runs", [])
    found = load_results(results)
    found.pop("run", None)
    plotted = plot_scaling(scaling_points(found.get("engines", {})),
                           results / "scaling.png")
    text = summary(runs, found, plotted, _settings(record), record.get("when"),
                   fresh=not args.summary_only)
    (results / "summary.md").write_text(text)
    print(f"wrote {results / 'summary.md'}" + (" and scaling.png" if plotted else ""))
    failed = [r for r in runs if r["status"] not in ("ok", "absent")]
    for r in failed:
        reason = r.get("note") or "no reason given"
        print(f"run.py: {r['name']}: {r['status']}: {reason}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
