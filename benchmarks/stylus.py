"""STyLuS*'s default case study, rebuilt from its published definition.

The case study is the one ``functions/DefineInputs.m`` of the public STyLuS*
code defines (Kantaros & Zavlanos, "STyLuS*: A Temporal Logic Optimal Control
Synthesis Algorithm for Large-Scale Multi-Robot Systems", IJRR 2020); nothing of
that code is used here, only what it defines:

- **Graph** (``createFTS(1000, 14)``, ``DistanceMatrixA``): ``S = 1000``
  regions at positions drawn uniformly in ``[1, S]^2``; every region draws
  ``14`` neighbours uniformly from all ``S`` regions (with replacement, itself
  possible); adjacency is made symmetric (undirected edges, average degree about
  28) and every region has a self-loop. A move costs the Euclidean distance of
  its two positions, so a stay costs 0. One graph is shared by all robots.
- **Team**: ``N = 100`` robots; robot ``i`` starts in region ``i``.
- **Formula** (``N_p = 8`` propositions)::

      G (p1 -> X (!p1 U p2)) & G F p1 & G F p3 & G F p4 & (!p1 U p5)
      & G !p6 & F (p7 | p8) & G F p5

  where ``p_k`` is the conjunction (for ``p6`` the disjunction) over the robots
  ``j`` of its row of the table ``AP`` of "robot ``j`` is in one of its regions
  ``AP{k, j}``": ``p1`` robots 1-12, ``p2`` 12-29, ``p3`` 29-51, ``p4`` 52-74,
  ``p5`` 74-96, ``p6`` 97-98, ``p7`` 96-98, ``p8`` 99-100 (``PUBLISHED``
  below). Robot 97's region 1010 in ``p6`` does not exist in a 1,000-region
  graph (the MATLAB test ``xNew(rbt) == loc`` never holds for it): it is
  dropped.
- **Cost**: ``(1 - w) prefix + w suffix`` with ``w = 0.9``; ltlsym's
  ``J = prefix + alpha suffix`` with ``alpha = w / (1 - w) = 9`` is ten times
  that and has the same optimal plans (rows give both).

``case_study(seed, robots, regions)`` builds it as an ``ltlsym.Problem`` through
the spec loader (``problem_from_dict``): a graph workspace (``regions``,
undirected ``edges`` with their costs, stays at cost 0, ``coords``), one robot
``r<i>`` per robot of the file, and a proposition "robot ``j`` in one of
several regions" as the label ``p<k>_r<j>`` of those regions (``r<j>@p<k>_r<j>``).
The seed drives a numpy ``Generator`` (the graph); the table is the published
one for 100 robots on 1,000 regions. The scaled family (25, 50, 100, 200, 400
robots on 10 times as many regions, ``SIZES``) keeps the construction and the
formula and scales the table with the team (``scaled_table``): published robot
``j`` becomes the scaled robots ``floor((j - 1) s) + 1 .. floor(j s)`` (at
least one) for ``s = N / 100``, so each proposition keeps its share of the team
and neighbouring propositions keep sharing robots; each scaled robot of a
proposition gets as many regions as its published robot had, drawn uniformly
without replacement (for ``p6``, never its own start: ``G !p6`` would fail at
once).

The runner solves each instance side by side, each run in its own child process
under its time limit: ltlsym pruned (symbolic), ltlsym full (symbolic), the
explicit engine pruned, and full where the full product fits (``FIT_STATES``),
and NuSMV 2.6 on the SMV export of ``benchmarks/nusmv.py`` (``-dynamic``,
``-dynamic -dcx``; existence only). A child is killed ``GRACE_S`` after its
limit (an ltlsym child dumps its stack before, and the row names the innermost
frames, ``stuck_in``); its data segment is capped (``DATA_CAP``). A method that
did not finish is skipped at the larger sizes (never on the published 100
robots on 1,000 regions). Per run: status, cost, the lower bound and gap where
the result has them, wall seconds, CPU seconds and peak memory of the child and
its children (``wait4``), and the phases' seconds (``seconds_*`` of the
result's stats). Every plan is checked with ``ltlsym.plan.verify`` on the full
graph. Prints a table; writes ``benchmarks/results/stylus.json``.

    python benchmarks/stylus.py --sizes 25x250 100x1000 --seeds 0 1 --timeout 120
    python benchmarks/stylus.py --nusmv /path/to/NuSMV
    python benchmarks/stylus.py --write-spec specs/stylus --sizes 100x1000
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import math
import os
import platform
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
RESULTS = ROOT / "benchmarks" / "results" / "stylus.json"

SIZES = ((25, 250), (50, 500), (100, 1000), (200, 2000), (400, 4000))
NEIGHBOURS = 14        # createFTS(numOfStates, degree / 2) with degree 28
W = 0.9                # DefineInputs.m: cost (1 - w) prefix + w suffix
ALPHA = 9              # w / (1 - w)
FORMULA = ("G (p1 -> X (!p1 U p2)) & G F p1 & G F p3 & G F p4 & (!p1 U p5)"
           " & G !p6 & F (p7 | p8) & G F p5")
DISJUNCTIVE = frozenset({6})  # AP(k, N+3) = 1: p6 is an OR, every other an AND
FIT_STATES = 10**7     # the explicit engine's full product at most this big
MAX_MEMORY = 4 * 2**30  # bytes per ltlsym run
DATA_CAP = 8 * 2**30   # RLIMIT_DATA of every child, NuSMV included
GRACE_S = 30.0         # a child is killed this long after its time limit
STACK_AFTER_S = 10.0   # and dumps its stack this long after it

# AP{k, j} of DefineInputs.m: proposition k -> robot j -> its regions
# (1-based, as in the file); robot 97's region 1010 of p6 dropped (see above).
PUBLISHED: dict[int, dict[int, tuple[int, ...]]] = {
    1: {4: (720, 340), 3: (110, 330), 1: (110, 980), 2: (210,), 5: (172,),
        6: (10,), 7: (107,), 8: (501,), 9: (104,), 10: (71,), 11: (900, 800),
        12: (11,)},
    2: {12: (191,), 13: (101,), 14: (110,), 15: (20,), 16: (100,), 17: (419,),
        18: (770,), 19: (990,), 20: (500,), 21: (920,), 22: (77,), 23: (820,),
        24: (43,), 25: (100,), 26: (210,), 27: (710,), 28: (890,), 29: (581,)},
    3: {29: (201,), 30: (950,), 31: (29,), 32: (63,), 33: (391,), 34: (265,),
        35: (827,), 36: (738,), 37: (661,), 38: (562,), 39: (489,), 40: (111,),
        41: (171,), 42: (320,), 43: (21,), 44: (3,), 45: (105,), 46: (801,),
        47: (199,), 48: (101,), 49: (770,), 50: (690,), 51: (44,)},
    4: {52: (34,), 53: (350,), 54: (390,), 55: (430,), 56: (510,), 57: (155,),
        58: (157,), 59: (180,), 60: (1,), 61: (620,), 62: (890,), 63: (911,),
        64: (974,), 65: (112,), 66: (191,), 67: (232,), 68: (252,), 69: (281,),
        70: (178,), 71: (229,), 72: (373,), 73: (591,), 74: (548,)},
    5: {74: (841,), 75: (732,), 76: (409,), 77: (931,), 78: (510,), 79: (651,),
        80: (167,), 81: (178,), 82: (640,), 83: (221,), 84: (905,), 85: (111,),
        86: (675,), 87: (312,), 88: (215,), 89: (229,), 90: (607,), 91: (800,),
        92: (911,), 93: (982,), 94: (710,), 95: (719,), 96: (772,)},
    6: {97: (7, 183, 850), 98: (650, 777, 888, 999, 111, 222, 333, 444, 555)},
    7: {96: (2,), 97: (110,), 98: (831,)},
    8: {99: (254,), 100: (690,)},
}
PUBLISHED_SIZE = (100, 1000)

Table = dict[int, dict[int, tuple[int, ...]]]


# -- the instance -------------------------------------------------------------------

def random_graph(rng: np.random.Generator, regions: int,
                 draws: int = NEIGHBOURS) -> tuple[np.ndarray, list[list]]:
    """``createFTS``: positions uniform in ``[1, regions]^2`` and the undirected
    edges ``[a, b, cost]`` (``a < b``, regions numbered from 1) of each region to
    ``draws`` neighbours drawn with replacement, cost the Euclidean distance."""
    pos = 1.0 + (regions - 1.0) * rng.random((regions, 2))
    src = np.repeat(np.arange(regions), draws)
    dst = rng.integers(0, regions, size=regions * draws)
    pairs = np.sort(np.stack([src, dst], axis=1), axis=1)
    pairs = np.unique(pairs[pairs[:, 0] != pairs[:, 1]], axis=0)
    cost = np.hypot(*(pos[pairs[:, 0]] - pos[pairs[:, 1]]).T)
    edges = [[int(a) + 1, int(b) + 1, float(c)]
             for (a, b), c in zip(pairs.tolist(), cost.tolist(), strict=True)]
    return pos, edges


def scaled_robots(j: int, scale: float) -> range:
    """The scaled robots (1-based) that published robot ``j`` becomes."""
    first = math.floor((j - 1) * scale) + 1
    return range(first, max(first, math.floor(j * scale)) + 1)


def scaled_table(rng: np.random.Generator, robots: int, regions: int) -> Table:
    """The proposition table for ``robots`` on ``regions``: the published one at
    100 on 1,000, else scaled with the team (module docstring)."""
    if (robots, regions) == PUBLISHED_SIZE:
        return {k: dict(row) for k, row in PUBLISHED.items()}
    scale = robots / PUBLISHED_SIZE[0]
    table: Table = {}
    for k, row in PUBLISHED.items():
        counts: dict[int, int] = {}
        for j, where in row.items():
            for i in scaled_robots(j, scale):
                counts.setdefault(i, len(where))
        table[k] = {i: _draw_regions(rng, regions, n, i if k in DISJUNCTIVE else None)
                    for i, n in sorted(counts.items())}
    return table


def _draw_regions(rng: np.random.Generator, regions: int, n: int,
                  avoid: int | None) -> tuple[int, ...]:
    """``n`` distinct regions of ``1..regions``, never ``avoid``."""
    pool = np.array([q for q in range(1, regions + 1) if q != avoid])
    return tuple(int(q) for q in rng.choice(pool, size=min(n, len(pool)),
                                            replace=False))


def proposition(k: int, row: dict[int, tuple[int, ...]]) -> str:
    """``p_k`` as ltlsym text: robot ``j`` at its one region (``r<j>@<q>``) or at
    its label ``p<k>_r<j>``, joined by ``&`` (``|`` for ``p6``)."""
    lits = [f"r{j}@{qs[0]}" if len(qs) == 1 else f"r{j}@{label(k, j)}"
            for j, qs in sorted(row.items())]
    join = " | " if k in DISJUNCTIVE else " & "
    return "(" + join.join(lits) + ")"


def label(k: int, j: int) -> str:
    """The label of robot ``j``'s regions in ``p_k``."""
    return f"p{k}_r{j}"


def task_text(table: Table) -> str:
    """``FORMULA`` with each ``p_k`` written out over the robots of ``table``."""
    return re.sub(r"p(\d)", lambda m: proposition(int(m.group(1)),
                                                  table[int(m.group(1))]), FORMULA)


def instance(seed: int, robots: int, regions: int):
    """(positions, edges, proposition table) drawn from one seeded Generator."""
    if not 1 <= robots <= regions:
        raise ValueError(f"need 1 <= robots <= regions, got {robots} robots on "
                         f"{regions} regions (robot i starts in region i)")
    rng = np.random.default_rng(seed)
    pos, edges = random_graph(rng, regions)
    return pos, edges, scaled_table(rng, robots, regions)


def spec_data(seed: int, robots: int = 100, regions: int = 1000) -> dict:
    """The case study as spec data (docs/spec-format.md)."""
    pos, edges, table = instance(seed, robots, regions)
    labels: dict[int, list[str]] = {}
    for k, row in table.items():
        for j, qs in row.items():
            if len(qs) > 1:
                for q in qs:
                    labels.setdefault(q, []).append(label(k, j))
    workspace = {"regions": list(range(1, regions + 1)), "edges": edges,
                 "directed": False, "stay": True, "stay_cost": 0,
                 "labels": dict(sorted(labels.items())),
                 "coords": {q + 1: [float(x), float(y)]
                            for q, (x, y) in enumerate(pos.tolist())}}
    return {"name": f"stylus-{robots}x{regions}-s{seed}", "workspace": workspace,
            "robots": {f"r{i}": {"start": i} for i in range(1, robots + 1)},
            "task": task_text(table), "alpha": ALPHA}


def case_study(seed: int, robots: int = 100, regions: int = 1000):
    """The case study (or a member of the scaled family) as an ``ltlsym.Problem``."""
    from ltlsym.model.spec import problem_from_dict

    return problem_from_dict(spec_data(seed, robots, regions),
                             f"stylus-{robots}x{regions}-s{seed}")


def write_spec(directory: Path, seed: int, robots: int, regions: int) -> Path:
    """The instance as a spec file ``DIR/stylus-<N>x<S>-s<seed>.yaml``."""
    import yaml

    data = spec_data(seed, robots, regions)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{data['name']}.yaml"
    head = (f"# STyLuS* case study (DefineInputs.m), {robots} robots on {regions} "
            f"regions, seed {seed}: benchmarks/stylus.py\n")
    path.write_text(head + yaml.safe_dump(data, sort_keys=False,
                                          default_flow_style=None, width=100))
    return path


def stylus_cost(prefix: float, suffix: float) -> float:
    """STyLuS*'s objective ``(1 - w) prefix + w suffix``."""
    return (1 - W) * prefix + W * suffix


# -- one run (in a child process) -------------------------------------------------

METHODS: dict[str, dict] = {  # label -> ltlsym.solve options, or NuSMV's -dcx
    "ltlsym pruned": {"engine": "symbolic", "prune": True},
    "ltlsym full": {"engine": "symbolic", "prune": False},
    "explicit pruned": {"engine": "explicit", "prune": True},
    "explicit full": {"engine": "explicit", "prune": False},
    "ltlsym events": {"engine": "events", "prune": False},
    "NuSMV": {"dcx": False},
    "NuSMV -dcx": {"dcx": True},
}


def run_ltlsym(problem, options: dict, timeout: float) -> dict:
    """``ltlsym.solve`` under ``timeout``; the row's measurements."""
    import ltlsym
    from ltlsym.errors import VerificationError
    from ltlsym.plan import verify

    try:
        res = ltlsym.solve(problem, timeout=timeout, max_memory=MAX_MEMORY, **options)
    except VerificationError as exc:
        return {"status": "unverified", "message": str(exc)}
    row = _result_row(res)
    if res.plan is not None:
        try:
            verify(problem, res.plan)
            row["verified"] = True
        except VerificationError as exc:
            row.update(status="unverified", verified=False, message=str(exc))
    return row


def _result_row(res) -> dict:
    """Status, costs, bound and phases of an ``ltlsym.Result``."""
    stats, extra = res.stats or {}, res.to_dict()
    status = "ok" if res.satisfiable else "no plan" if res.status == "ok" else "limit"
    row: dict = {"status": status, "cost": res.cost, "prefix_cost": res.prefix_cost,
                 "suffix_cost": res.suffix_cost,
                 "lower_bound": stats.get("lower_bound", extra.get("lower_bound")),
                 "gap": stats.get("gap", extra.get("gap")),
                 "phases": {k: v for k, v in stats.items() if k.startswith("seconds_")
                            and isinstance(v, (int, float))},
                 "stats": {k: v for k, v in stats.items()
                           if isinstance(v, (int, float, str)) and
                           not k.startswith("seconds_")}}
    if res.plan is not None:
        row["stylus_cost"] = stylus_cost(res.prefix_cost, res.suffix_cost)
    if res.message:
        row["message"] = res.message
    return row


def run_nusmv_child(problem, binary: str, dcx: bool, timeout: float) -> dict:
    """The SMV export checked by NuSMV (existence only: no cost)."""
    import nusmv

    t0 = time.perf_counter()
    smv = nusmv.to_smv(problem)
    export = time.perf_counter() - t0
    got = nusmv.run_nusmv(binary, smv, max(1.0, timeout - export), dcx)
    status = got["status"]
    if status == "ok" and got["satisfiable"] is False:
        status = "no plan"
    return {"status": status, "satisfiable": got["satisfiable"],
            "phases": {"seconds_export": export, "seconds_nusmv": got["wall_s"]}}


def run_one(method: str, robots: int, regions: int, seed: int, timeout: float,
            nusmv_binary: str | None) -> dict:
    """Build the instance and run ``method`` on it here; the row as a dict."""
    t0 = time.perf_counter()
    problem = case_study(seed, robots, regions)
    build = time.perf_counter() - t0
    left = max(1.0, timeout - build)
    options = METHODS[method]
    if method.startswith("NuSMV"):
        row = run_nusmv_child(problem, str(nusmv_binary), options["dcx"], left)
    else:
        # a solve that overruns its limit says where it is before it is killed
        faulthandler.dump_traceback_later(timeout + STACK_AFTER_S)
        row = run_ltlsym(problem, dict(options), left)
        faulthandler.cancel_dump_traceback_later()
    row["build_s"] = build
    return row


# -- the runner ---------------------------------------------------------------------

def run_child(method: str, robots: int, regions: int, seed: int, timeout: float,
              nusmv_binary: str | None) -> dict:
    """``run_one`` in a fresh interpreter (own session), killed ``GRACE_S`` after
    ``timeout``; wall from here, CPU and peak memory of the child and its
    children from ``wait4``."""
    cmd = [sys.executable, __file__, "--one", method, str(robots), str(regions),
           str(seed), "--timeout", str(timeout)] + (
               ["--nusmv", nusmv_binary] if nusmv_binary else [])
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=str(ROOT))
    base = {"method": method, "robots": robots, "regions": regions, "seed": seed}
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=ROOT, env=env,
                                start_new_session=True, preexec_fn=_cap_memory)
        code, usage, killed = _wait(proc.pid, t0 + timeout + GRACE_S)
        proc.returncode = code
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        text, errors = out.read(), err.read()
        tail = errors.strip().splitlines()[-3:]
    measured = {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
                "peak_rss_mb": usage.ru_maxrss / 1024}
    if killed:
        return {**base, "status": "timeout", **measured, "timeout_s": timeout,
                "stuck_in": stuck_in(errors)}
    if code != 0 or not text.strip():
        return {**base, "status": "killed" if code in (-9, 137) else "error",
                **measured, "message": " | ".join(tail) or f"exit code {code}"}
    return {**base, **json.loads(text.strip().splitlines()[-1]), **measured}


_FRAME = re.compile(r'File "([^"]+)", line (\d+) in (\S+)')


def stuck_in(stderr: str, frames: int = 3) -> str | None:
    """The innermost ``frames`` frames of the first stack ``faulthandler``
    dumped (``path:line function``, innermost first), or ``None``."""
    first = stderr.split("Timeout (", 2)
    if len(first) < 2:
        return None
    found = _FRAME.findall(first[1])[:frames]
    return " < ".join(f"{_short_path(f)}:{n} {fn}" for f, n, fn in found) or None


def _short_path(path: str) -> str:
    """``path`` relative to the repository when inside it."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return path


def _cap_memory() -> None:
    """The child's data segment capped at ``DATA_CAP`` (a shared machine)."""
    resource.setrlimit(resource.RLIMIT_DATA, (DATA_CAP, DATA_CAP))


def _wait(pid: int, deadline: float):
    """Reap ``pid``, killing its process group at ``deadline``; (exit code,
    rusage, killed)."""
    killed = False
    while True:
        got, status, usage = os.wait4(pid, 0 if killed else os.WNOHANG)
        if got == pid:
            code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else \
                os.WEXITSTATUS(status)
            return code, usage, killed
        if time.perf_counter() >= deadline:
            os.killpg(pid, signal.SIGKILL)
            killed = True
        else:
            time.sleep(0.1)


def fits_explicit_full(robots: int, regions: int) -> bool:
    """Whether the full product (without the automaton) is small enough."""
    return robots * math.log10(regions) <= math.log10(FIT_STATES)


def plan_rows(sizes, seeds, methods, timeout: float, nusmv_binary: str | None,
              no_skip: bool = False, report=print) -> list[dict]:
    """Every (size, seed, method) row, in order; a method that did not finish
    is skipped at larger sizes (but never on the published case study) unless
    ``no_skip``."""
    rows: list[dict] = []
    failed_at: dict[str, tuple[int, int]] = {}
    for size in sizes:
        robots, regions = size
        for seed in seeds:
            for method in methods:
                base = {"method": method, "robots": robots, "regions": regions,
                        "seed": seed}
                if method.startswith("NuSMV") and not nusmv_binary:
                    continue
                if method == "explicit full" and not fits_explicit_full(robots,
                                                                        regions):
                    row = {**base, "status": "too big"}
                elif skipped(method, size, failed_at, no_skip):
                    row = {**base, "status": "skipped"}
                else:
                    row = run_child(method, robots, regions, seed, timeout,
                                    nusmv_binary)
                if row["status"] not in FINISHED:
                    failed_at.setdefault(method, size)
                rows.append(row)
                report(table([row]).splitlines()[-1])
    return rows


FINISHED = ("ok", "no plan", "too big", "skipped")


def skipped(method: str, size: tuple[int, int], failed_at: dict,
            no_skip: bool) -> bool:
    """Whether ``method`` is not run at ``size``: it did not finish at a smaller
    size, and ``size`` is not the published case study."""
    first = failed_at.get(method)
    return not no_skip and first is not None and size > first and \
        size != PUBLISHED_SIZE


def _phases(row: dict, most: int = 3) -> str:
    """The longest phases of a row, ``name=seconds``; where a killed run was."""
    if row.get("stuck_in"):
        return "killed in " + row["stuck_in"].split(" < ")[0]
    ph = sorted((row.get("phases") or {}).items(), key=lambda kv: -kv[1])[:most]
    return " ".join(f"{k.removeprefix('seconds_')}={v:.3g}" for k, v in ph) or "-"


def table(rows: list[dict]) -> str:
    """The printed table, one line per run."""
    from engines import _fmt

    head = (f"{'case':<10} {'seed':>4} {'method':>16} {'status':>10} {'cost':>9} "
            f"{'J_w':>8} {'bound':>9} {'gap':>6} {'wall_s':>7} {'cpu_s':>7} "
            f"{'rss_MB':>7}  phases (s) or where killed")
    lines = [head, "-" * len(head)]
    for r in rows:
        gap = r.get("gap")
        lines.append(
            f"{str(r['robots']) + 'x' + str(r['regions']):<10} {r['seed']:>4} "
            f"{r['method']:>16} "
            f"{r['status']:>10} {_fmt(r.get('cost'), '{:.1f}'):>9} "
            f"{_fmt(r.get('stylus_cost'), '{:.1f}'):>8} "
            f"{_fmt(r.get('lower_bound'), '{:.1f}'):>9} "
            f"{'-' if gap is None else f'{gap:.3g}':>6} "
            f"{_fmt(r.get('wall_s'), '{:.1f}'):>7} {_fmt(r.get('cpu_s'), '{:.1f}'):>7} "
            f"{_fmt(r.get('peak_rss_mb'), '{:.0f}'):>7}  {_phases(r)}")
    return "\n".join(lines)


def parse_size(text: str) -> tuple[int, int]:
    """``ROBOTSxREGIONS`` (e.g. ``100x1000``) as a pair of positive integers."""
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m or not 1 <= int(m.group(1)) <= int(m.group(2)):
        raise argparse.ArgumentTypeError(
            f"a size is ROBOTSxREGIONS with 1 <= ROBOTS <= REGIONS, got {text!r}")
    return int(m.group(1)), int(m.group(2))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="*", type=parse_size,
                    default=list(SIZES), help="ROBOTSxREGIONS (e.g. 100x1000)")
    ap.add_argument("--seeds", nargs="*", type=int, default=[0])
    ap.add_argument("--methods", nargs="*", choices=list(METHODS),
                    default=list(METHODS))
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="seconds per run (the child is killed 30 s after)")
    ap.add_argument("--nusmv", metavar="PATH", help="also check with this NuSMV")
    ap.add_argument("--no-skip", action="store_true",
                    help="run a method on larger sizes after it did not finish")
    ap.add_argument("--json", default=str(RESULTS), help="results file")
    ap.add_argument("--write-spec", metavar="DIR",
                    help="only write the instances as spec files into DIR")
    ap.add_argument("--one", nargs=4, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        method, robots, regions, seed = args.one
        print(json.dumps(run_one(method, int(robots), int(regions), int(seed),
                                 args.timeout, args.nusmv)))
        return 0
    if args.write_spec:
        for robots, regions in args.sizes:
            for seed in args.seeds:
                print(write_spec(Path(args.write_spec), seed, robots, regions))
        return 0
    if args.nusmv and not os.access(args.nusmv, os.X_OK):
        print(f"--nusmv: {args.nusmv} is not an executable file", file=sys.stderr)
        return 2
    sizes = sorted(args.sizes)
    print(table([]))
    rows = plan_rows(sizes, args.seeds, args.methods, args.timeout, args.nusmv,
                     args.no_skip, report=lambda line: print(line, flush=True))
    print()
    print(table(rows))
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({
        "case": "STyLuS* default case study (DefineInputs.m) and its scaled "
                "family; formula " + FORMULA,
        "w": W, "alpha": ALPHA, "neighbours": NEIGHBOURS,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores (shared), "
                   f"Python {platform.python_version()}",
        "timeout_s": args.timeout, "max_memory_bytes": MAX_MEMORY,
        "nusmv": args.nusmv, "seeds": args.seeds,
        "sizes": [f"{r}x{q}" for r, q in sizes], "runs": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
