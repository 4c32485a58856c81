"""Hostile and oversized input: refused quickly, or stopped by the limits.

Each case runs ``python -m ltlsym ...`` in a child process under resource
limits (an address-space and CPU cap, so that a regression fails the test
instead of exhausting the machine) and checks the exit code, the one-line
message, the wall-clock time and the child's peak resident set. The time
bounds are generous (the machine may be loaded); the acceptance targets are
``--timeout T`` ending within T + 1 s and ``--max-memory M`` keeping the peak
resident set within M + 50 MB. Also here: the limits machinery itself
(``ltlsym.limits``), in process.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples

import ltlsym
from ltlsym import options
from ltlsym.errors import ECHO_WIDTH, InputError, OptionError, ResourceLimit, window
from ltlsym.limits import (
    NO_LIMITS,
    Limits,
    enforced,
    format_size,
    memory_room,
    parse_size,
)

ROOT = Path(__file__).resolve().parent.parent
MB = 2**20
CHILD_ADDRESS_SPACE = 3 * 2**30
CHILD_CPU_SECONDS = 120


@dataclass
class Run:
    code: int
    out: str
    err: str
    seconds: float
    peak_mb: float

    @property
    def text(self) -> str:
        return self.out + self.err


# The command, run as ``python -m ltlsym`` runs it, reporting its peak resident
# set (VmHWM) at exit: ``wait4``'s ``ru_maxrss`` would count the pages of the
# forked test process before ``exec``.
CHILD = """
import atexit, os, runpy, sys
def peak():
    with open("/proc/self/status") as fh:
        kb = next(int(l.split()[1]) for l in fh if l.startswith("VmHWM:"))
    with open(os.environ["LTLSYM_TEST_PEAK"], "w") as fh:
        fh.write(str(kb))
atexit.register(peak)
runpy.run_module("ltlsym", run_name="__main__", alter_sys=True)
"""


def run_cli(args, tmp_path, wall: float = 60.0) -> Run:
    """``ltlsym ARGS`` in a child under limits: its exit code, output, wall
    time and peak resident set."""
    def limit():
        os.setsid()
        resource.setrlimit(resource.RLIMIT_AS, (CHILD_ADDRESS_SPACE,) * 2)
        resource.setrlimit(resource.RLIMIT_CPU, (CHILD_CPU_SECONDS,) * 2)

    out, err, peak = (tmp_path / f"child.{x}" for x in ("out", "err", "peak"))
    env = dict(os.environ, LTLSYM_TEST_PEAK=str(peak))
    with open(out, "wb") as fo, open(err, "wb") as fe:
        started = time.monotonic()
        child = subprocess.Popen([sys.executable, "-c", CHILD, *map(str, args)],
                                 stdout=fo, stderr=fe, stdin=subprocess.DEVNULL,
                                 cwd=ROOT, env=env, preexec_fn=limit)
        try:
            code = child.wait(timeout=wall)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
            pytest.fail(f"{args} still running after {wall} s")
        seconds = time.monotonic() - started
    return Run(code, out.read_text(), err.read_text(), seconds,
               int(peak.read_text()) / 1024)


def spec(tmp_path, text: str, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def grid_spec(tmp_path, rows: int, cols: int, robots: int = 1) -> Path:
    starts = "\n".join(f"  r{i}: {{start: {i + 1}}}" for i in range(robots))
    return spec(tmp_path, f"workspace:\n  grid: {{rows: {rows}, cols: {cols}}}\n"
                f"robots:\n{starts}\ntask: G F r0@{rows * cols} & G F r0@1\n")


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    lines = [f"a0: &a0 [{', '.join(['x'] * width)}]"]
    for k in range(1, levels):
        lines.append(f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * width)}]")
    return "\n".join(lines) + f"\nrobots: *a{levels - 1}\n"


def merge_bomb(levels: int = 9, width: int = 9) -> str:
    lines = ["m0: &m0 {k: 1}"]
    for k in range(1, levels):
        merged = ", ".join([f"*m{k - 1}"] * width)
        lines.append(f"m{k}: &m{k} {{<<: [{merged}], k{k}: 1}}")
    return "\n".join(lines) + f"\nrobots: *m{levels - 1}\n"


GRAPH = """\
workspace:
  regions: [a, b]
  edges: [[a, b]]
  move_cost: {cost}
robots:
  r: {{start: a}}
task: G F r@b
"""


def deep_task(formula: str) -> str:
    return GRAPH.format(cost=1).replace("task: G F r@b", f"task: '{formula}'")


# --- refused at once: exit 2, one line, < 2 s and < 200 MB ---------------------


REFUSED = {
    "alias bomb": (alias_bomb(), "YAML aliases expand the 29 nodes written to"),
    "merge-key bomb": (merge_bomb(), "YAML aliases expand"),
    "recursive alias": ("a: &a [*a]\nrobots: *a\n",
                        "a YAML alias used inside its own anchor"),
    "deep nesting": ("robots: " + "[" * 500 + "]" * 500 + "\n",
                     "YAML nested deeper than the cap of 32 levels"),
    "1e9 x 1e9 grid": ("workspace:\n  grid: {rows: 1000000000, cols: 1000000000}\n"
                       "robots:\n  r: {start: 1}\n",
                       "workspace.grid: a 1,000,000,000x1,000,000,000 grid has "
                       "about 10^18 regions, more than the cap of 250,000 regions "
                       "per workspace"),
    "2000 x 2000 grid": ("workspace:\n  grid: {rows: 2000, cols: 2000}\n"
                         "robots:\n  r: {start: 1}\n",
                         "a 2,000x2,000 grid has 4,000,000 regions, more than "
                         "the cap of 250,000"),
    "10,000 robots": ("workspace:\n  grid: {rows: 100, cols: 100}\nrobots:\n"
                      + "".join(f"  r{i}: {{start: {i + 1}}}\n" for i in range(10000)),
                      "robots: 10,000 robots, more than the cap of 1,024 robots"),
    "400-digit move_cost": (GRAPH.format(cost="9" * 400),
                            "workspace.move_cost: move_cost must be at most 1e+15 "
                            "(the cap: larger numbers lose all precision in sums), "
                            "got an integer of 400 digits"),
    "5000-digit integer": (GRAPH.format(cost="9" * 5000),
                           "a YAML value cannot be read: Exceeds the limit"),
    "1e308 read as text": (GRAPH.format(cost="1e308"),
                           "move_cost must be a number, got a string '1e308' "
                           "(YAML 1.1 reads 1e308 as text: a number with an "
                           "exponent needs a dot and a signed exponent, 1.0e+308)"),
    "X nested 400 deep": (deep_task("X " * 400 + "r@b"),
                          "task: syntax error at line 1, column 401 of the formula "
                          "(line 7 of the file): expected at most 200 levels of "
                          "nested operators"),
    "500-long U chain": (deep_task(" U ".join(["r@a"] * 500)),
                         "levels of nested operators"),
    "5000 negations": (deep_task("!" * 5000 + "r@b"), "levels of nested operators"),
    "240,000-character task": (deep_task(" & ".join(["F r@b"] * 30000)),
                               "the task has 239,997 characters, more than the cap "
                               "of 100,000"),
    "quoted region id": (GRAPH.format(cost=1).replace("[a, b]\n", "[a, \"13\"]\n"),
                         "workspace.regions[1]: a region id is an integer or a "
                         "name [a-z_][A-Za-z0-9_]*, got a string '13' (a quoted "
                         "number is not a region id: write 13 without quotes)"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_hostile_spec_is_refused_fast_with_one_clear_line(case, tmp_path):
    text, message = REFUSED[case]
    path = spec(tmp_path, text)
    run = run_cli(["plan", path, "--timeout", "30"], tmp_path)
    assert run.code == 2, run.text
    assert message in run.err, run.err
    assert run.err.startswith(f"ltlsym: {path}: ")
    assert "Traceback" not in run.err and run.out == ""
    assert run.seconds < 2 + 1, run.seconds  # < 2 s asked; 1 s for a loaded host
    assert run.peak_mb < 200, run.peak_mb


def test_dev_zero_is_refused_without_reading_it(tmp_path):
    run = run_cli(["plan", "/dev/zero"], tmp_path)
    assert (run.code, run.err.strip()) == (
        2, "ltlsym: /dev/zero: is a character device, not a regular file: a spec "
        "is read from a file")
    assert run.seconds < 3 and run.peak_mb < 200


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    run = run_cli(["plan", fifo], tmp_path, wall=20)
    assert run.code == 2
    assert run.err.strip() == (f"ltlsym: {fifo}: is a named pipe (FIFO), not a "
                               "regular file: a spec is read from a file")
    assert run.seconds < 3


def test_a_file_over_the_size_cap_is_refused_unread(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as fh:
        fh.truncate(9 * MB)  # sparse: nothing to write, 9 MiB to read
    run = run_cli(["plan", path], tmp_path)
    assert run.code == 2
    assert run.err.strip() == (f"ltlsym: {path}: is larger than the cap of 8 MiB "
                               "for a spec file")
    assert run.seconds < 3 and run.peak_mb < 200


def test_sixty_four_robots_on_ten_by_ten_are_accepted(tmp_path):
    path = grid_spec(tmp_path, 10, 10, robots=64)
    from ltlsym.model.spec import load_spec

    assert len(load_spec(path).robots) == 64


# --- stopped by the limits: exit 3 within T + 1 s, M + 50 MB ---------------------


def big_graph_spec(tmp_path, regions: int = 240_000) -> Path:
    """A graph workspace of ``regions`` regions in a line (about 7 MB of YAML)."""
    names = ", ".join(f"q{i}" for i in range(regions))
    edges = "".join(f"    - [q{i}, q{i + 1}]\n" for i in range(regions - 1))
    return spec(tmp_path, f"workspace:\n  regions: [{names}]\n  edges:\n{edges}"
                "robots:\n  r: {start: q0}\ntask: G F r@q1\n", "big.yaml")


@pytest.mark.parametrize("what, make, timeout, flags", [
    ("a 450x450 grid", lambda tmp: grid_spec(tmp, 450, 450), 2, []),
    # pruned, this one solves in about a second; the full model does not
    ("a 200x200 grid, full model", lambda tmp: grid_spec(tmp, 200, 200), 3,
     ["--no-prune"]),
    # the symbolic engine (auto hands such a team to the events engine, which
    # plans it within the 2 s)
    ("1,000 robots, full model", lambda tmp: grid_spec(tmp, 40, 40, robots=1000), 2,
     ["--no-prune", "--engine", "symbolic"]),
    ("a 7 MB spec", big_graph_spec, 1, []),
])
def test_timeout_holds_in_every_phase(what, make, timeout, flags, tmp_path):
    run = run_cli(["plan", make(tmp_path), "--timeout", timeout, *flags], tmp_path)
    assert run.code == 3, run.text
    assert f"resource limit reached: time limit of {timeout} s" in run.text
    assert "Traceback" not in run.err
    assert run.seconds < timeout + 1 + 1, run.seconds  # T + 1, and 1 s of slack


@pytest.mark.parametrize("what, make, cap", [
    ("a 400x400 grid", lambda tmp: grid_spec(tmp, 400, 400), 300),
    ("a 450x450 grid", lambda tmp: grid_spec(tmp, 450, 450), 150),
    ("a 7 MB spec", big_graph_spec, 200),
    ("a 7 MB spec", big_graph_spec, 100),
])
def test_max_memory_holds_in_every_phase(what, make, cap, tmp_path):
    run = run_cli(["plan", make(tmp_path), "--max-memory", f"{cap}M"], tmp_path)
    assert run.code == 3, run.text
    assert f"resource limit reached: memory limit of {cap} MiB" in run.text
    assert "Traceback" not in run.err
    assert run.peak_mb <= cap + 50, run.peak_mb


def test_a_spec_within_the_limits_still_solves(tmp_path):
    run = run_cli(["plan", ROOT / "specs" / "paper.yaml", "--timeout", "60",
                   "--max-memory", "400M"], tmp_path)
    assert run.code == 0, run.text
    assert "cost 27" in run.out


# --- ltlsym.limits, in process ---------------------------------------------------


@pytest.mark.parametrize("text, size", [
    ("200MB", 200 * MB), ("200M", 200 * MB), ("200MiB", 200 * MB),
    ("200mb", 200 * MB), ("2G", 2 * 2**30), ("1.5GiB", 3 * 2**29),
    ("512k", 512 * 2**10), ("4096", 4096), ("4096B", 4096), (" 1T ", 2**40),
])
def test_parse_size_takes_k_m_g_t_with_or_without_b_and_ib(text, size):
    assert parse_size(text) == size


@pytest.mark.parametrize("text", ["", "MB", "-5M", "0", "2X", "1e3M", "12 MBs",
                                  "1..5G"])
def test_parse_size_refuses_what_is_not_a_size(text):
    with pytest.raises(ValueError, match="not a memory size"):
        parse_size(text)


def test_format_size():
    assert format_size(300 * MB) == "300 MiB"
    assert format_size(3 * 2**29) == "1.5 GiB"
    assert format_size(100) == "100 bytes"


def test_limits_refuse_nonsense():
    with pytest.raises(ValueError):
        Limits(timeout=-1)
    with pytest.raises(ValueError):
        Limits(timeout=float("nan"))
    with pytest.raises(ValueError):
        Limits(max_memory=0)


def test_every_limits_object_checks_the_enforced_ones_too():
    outer = Limits(timeout=0.05)
    with enforced(outer):
        inner = Limits(timeout=100)
        time.sleep(0.06)
        with pytest.raises(ResourceLimit, match="time limit of 0.05 s"):
            inner.check()
        with pytest.raises(ResourceLimit):
            NO_LIMITS.check()
        assert inner.remaining() == 0
    NO_LIMITS.check()  # the block is over
    assert Limits(timeout=100).remaining() > 99


def test_the_alarm_stops_code_that_never_checks():
    started = time.monotonic()
    with pytest.raises(ResourceLimit, match="time limit of 0.2 s"):
        with enforced(Limits(timeout=0.2)):
            while True:  # pure Python: the alarm lands here
                pass
    assert time.monotonic() - started < 0.2 + 0.3 + 0.5
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_an_enclosing_alarm_is_rearmed():
    with enforced(Limits(timeout=30)):
        with enforced(Limits(timeout=10)):
            pass
        left, _ = signal.getitimer(signal.ITIMER_REAL)
        assert 29 < left <= 30.3


# The memory cap is a process-wide setting: these run in a child of their own.
MEMORY_CHILD = r"""
import numpy, dd.cudd, sys
from ltlsym.errors import ResourceLimit
from ltlsym.limits import Limits, enforced, memory_room, rss_bytes
cap = 60 * 2**20 + rss_bytes()
with enforced(Limits(max_memory=cap)):
    small = numpy.ones(10**6).sum()            # numpy works under the cap
    bdd = dd.cudd.BDD()                         # and CUDD does
    bdd.declare("x", "y")
    assert (bdd.var("x") & bdd.var("y")) != bdd.false
    try:
        numpy.ones(10**9)                       # 8 GB at once
    except MemoryError:
        print("numpy: MemoryError")
    bdd.configure(reordering=False, max_memory=memory_room())
    xs = [f"a{i}" for i in range(60)] + [f"b{i}" for i in range(60)]
    bdd.declare(*xs)
    f = bdd.true
    try:                                        # exponential: a_i <-> b_i, a's first
        for i in range(60):
            f &= bdd.apply("<=>", bdd.var(f"a{i}"), bdd.var(f"b{i}"))
    except (ValueError, RuntimeError) as err:
        print("cudd: refused at its max_memory")
    del f
try:
    with enforced(Limits(max_memory=cap)):
        [0] * (10**9)                           # 8 GB of list at once
except ResourceLimit as err:
    print(err)
print("peak", rss_bytes() <= cap + 50 * 2**20)
"""


def test_cudd_and_numpy_work_under_the_memory_cap_and_fail_cleanly(tmp_path):
    child = subprocess.run([sys.executable, "-c", MEMORY_CHILD], cwd=ROOT,
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, child.stderr
    assert child.stdout.splitlines() == [
        "numpy: MemoryError", "cudd: refused at its max_memory",
        child.stdout.splitlines()[2], "peak True"]
    assert child.stdout.splitlines()[2].startswith(
        "resource limit reached: memory limit of ")


def test_memory_room_is_what_is_left_under_the_tightest_cap():
    assert memory_room() is None
    assert memory_room(Limits(max_memory=10**15)) > 10**14
    assert memory_room(Limits(max_memory=1)) == 0


# --- the options of the library: one check, the command's words ---------------

PAPER = ROOT / "specs" / "paper.yaml"


@pytest.fixture(scope="module")
def paper():
    return ltlsym.load_spec(PAPER)


@pytest.mark.parametrize("kwargs, message", [
    ({"max_memory": "8388608T"},
     "max_memory='8388608T': not a memory size (must be at most 1 EiB)"),
    ({"max_memory": 2**70}, "not a memory size (must be at most 1 EiB)"),
    ({"max_memory": 0}, "max_memory=0: not a memory size (must be > 0)"),
    ({"max_memory": "lots"}, "max_memory='lots': not a memory size (e.g. 512M"),
    ({"max_memory": True}, "max_memory=True: not a memory size (a number of bytes"),
    ({"max_memory": float("inf")}, "not a memory size (must be a finite number"),
    ({"alpha": 10**400}, "alpha=<an integer of about 401 digits>: alpha must be "
     "at most 1e+15"),
    ({"alpha": float("nan")}, "alpha=nan: alpha must be a finite number >= 0"),
    ({"alpha": -1}, "alpha=-1: alpha must be a finite number >= 0"),
    ({"alpha": "2"}, "alpha='2': alpha must be a finite number >= 0, not str"),
    ({"alpha": True}, "alpha=True: alpha must be a finite number >= 0, not bool"),
    ({"timeout": 0}, "timeout=0: a time limit must be > 0 seconds (inf: no limit)"),
    ({"timeout": -0.5}, "timeout=-0.5: a time limit must be > 0 seconds"),
    ({"timeout": float("nan")}, "timeout=nan: a time limit must be > 0 seconds"),
    ({"timeout": "5"}, "timeout='5': a time limit must be > 0 seconds (inf: no "
     "limit), not str"),
    ({"prune": "no"}, "prune='no': prune must be True or False"),
    ({"prune": 0}, "prune=0: prune must be True or False"),
    ({"compare_full": "yes"}, "compare_full='yes': compare_full must be True or"),
    ({"explain": None}, "explain=None: explain must be True or False"),
    ({"lazy_collisions": 1}, "lazy_collisions=1: lazy_collisions must be True"),
    ({"engine": "fast"}, "engine='fast': unknown engine (choose from auto, "
     "events, explicit, symbolic)"),
    ({"engine": 3}, "engine=3: unknown engine")])
def test_solve_refuses_a_bad_option_with_one_message(paper, kwargs, message):
    with pytest.raises(OptionError) as exc:
        ltlsym.solve(paper, **kwargs)
    assert isinstance(exc.value, ValueError) and isinstance(exc.value, InputError)
    assert exc.value.exit_code == 2 and "\n" not in str(exc.value)
    assert message in str(exc.value) and str(exc.value).startswith(
        f"{next(iter(kwargs))}=")


@pytest.mark.parametrize("kwargs", [
    {"max_memory": "2G"}, {"max_memory": "1.5GiB"}, {"max_memory": 2**31},
    {"timeout": float("inf")}, {"timeout": 10**400}, {"timeout": 60},
    {"alpha": 1.0}, {"alpha": 10**15}])
def test_solve_takes_what_the_command_takes(paper, kwargs):
    result = ltlsym.solve(paper, engine="explicit", **kwargs)
    assert result.status == "ok" and result.satisfiable
    assert result.alpha == kwargs.get("alpha", 1)


@pytest.mark.parametrize("kwargs, message", [
    ({"reorder": "no"}, "reorder='no': reorder must be True or False"),
    ({"split": 0}, "split=0: split must be True or False"),
    ({"full_check": "yes"}, "full_check='yes': full_check must be True or False"),
    ({"seed": "x"}, "seed='x': seed must be a whole number"),
    ({"cluster_nodes": 2.5}, "cluster_nodes=2.5: cluster_nodes must be a whole")])
def test_engine_and_pruning_options_keep_their_kind(paper, kwargs, message):
    with pytest.raises(OptionError) as exc:
        ltlsym.solve(paper, **kwargs)
    assert message in str(exc.value)


def test_explain_unsat_checks_its_options(paper):
    with pytest.raises(OptionError, match="timeout=0: a time limit must be > 0"):
        ltlsym.explain_unsat(paper, timeout=0)
    with pytest.raises(OptionError, match="engine='x': unknown engine"):
        ltlsym.explain_unsat(paper, engine="x")


@pytest.mark.parametrize("flag, text, option, value", [
    ("--timeout", "0", "timeout", 0), ("--timeout", "nan", "timeout", float("nan")),
    ("--alpha", "-2", "alpha", -2), ("--alpha", "1e20", "alpha", 1e20),
    ("--alpha", "inf", "alpha", float("inf")),
    ("--max-memory", "8388608T", "max_memory", "8388608T"),
    ("--max-memory", "0", "max_memory", 0), ("--max-memory", "2X", "max_memory", "2X")])
def test_the_command_and_the_library_refuse_in_the_same_words(paper, capsys, flag,
                                                              text, option, value):
    from ltlsym.running.cli import main

    with pytest.raises(OptionError) as exc:
        ltlsym.solve(paper, **{option: value})
    with pytest.raises(SystemExit):
        main(["plan", str(PAPER), flag, text])
    line = capsys.readouterr().err.strip()
    assert f"argument {flag}: {text!r}: {exc.value.reason} (see" in line


def test_engines_check_alpha_with_the_same_check():
    from ltlsym import engines

    assert engines.check_alpha is options.check_alpha


VALUES = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                   st.text(max_size=30), st.lists(st.integers(), max_size=2),
                   st.integers(min_value=-(10**500), max_value=10**500),
                   st.sampled_from(["2G", "512M", "inf", "1e400", "nan"]))


@settings(max_examples=examples(300))
@given(value=VALUES)
def test_every_check_returns_a_normal_value_or_an_option_error(value):
    """Whatever a script passes, a check answers with a usable value or an
    ``OptionError``, never a TypeError or an OverflowError."""
    for check, ok in ((options.check_alpha, _alpha_ok),
                      (options.check_timeout, _timeout_ok),
                      (options.check_max_memory, _memory_ok),
                      (lambda v: options.check_flag(v, "prune"),
                       lambda v: isinstance(v, bool)),
                      (options.check_jobs, lambda v: isinstance(v, int) and v >= 1)):
        try:
            got = check(value)
        except OptionError as err:
            assert "\n" not in str(err) and len(str(err)) < 300
            continue
        assert ok(got), (check, value, got)


def _alpha_ok(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, int | float) and 0 <= v <= 1e15


def _timeout_ok(v) -> bool:
    return v is None or (isinstance(v, float) and 0 < v < float("inf"))


def _memory_ok(v) -> bool:
    return v is None or (type(v) is int and 0 < v <= 2**60)


@settings(max_examples=examples(300))
@given(line=st.text(alphabet="ab &|()", max_size=3000), data=st.data())
def test_a_window_shows_the_column_and_stays_short(line, data):
    column = data.draw(st.integers(1, len(line) + 1))
    shown, col = window(line, column)
    assert len(shown) <= ECHO_WIDTH + 6
    if column <= len(line):
        assert shown[col - 1] == line[column - 1]
    if len(line) <= ECHO_WIDTH:
        assert (shown, col) == (line, column)


@settings(max_examples=examples(100))
@given(size=st.integers(200, 100_000), where=st.floats(0, 1))
def test_a_syntax_error_anywhere_in_a_long_formula_is_echoed_short(size, where):
    from ltlsym.errors import LtlSyntaxError
    from ltlsym.ltl.parser import parse

    parts = ["G F a"] * (size // 8)
    parts.insert(int(where * len(parts)), "& )")
    text = " & ".join(parts)
    with pytest.raises(LtlSyntaxError) as exc:
        parse(text)
    msg = str(exc.value)
    assert len(msg) < 500
    head, shown, mark = msg.split("\n")
    assert shown[mark.index("^")] == text[exc.value.column - 1]

# --- maps: checked from the image header, read within the limits -----------------


def map_spec(tmp_path, width: int, height: int, *, cell: float, mode: str = "L",
             inflate: float = 0.0, name: str = "m") -> Path:
    """A map spec on a ``width x height`` image of ``mode`` (free, a wall every
    500 pixels: it compresses to a few KB), 0.05 m a pixel."""
    import numpy as np
    from PIL import Image

    pixels = np.full((height, width), 255, np.uint8)
    pixels[::500, :] = 0
    pixels[:, ::500] = 0
    img = Image.fromarray(pixels, "L").convert(mode)
    img.save(tmp_path / f"{name}.png", optimize=True)
    (tmp_path / f"{name}.yaml").write_text(
        f"image: {name}.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return spec(tmp_path, f"workspace:\n  map: {name}.yaml\n  cell: {cell}\n"
                f"  inflate: {inflate}\nrobots:\n  r: {{start: [1.0, 1.0]}}\n"
                "task: G F r@1\n", f"{name}-spec.yaml")


@pytest.mark.parametrize("width, height, cell, cells", [
    (3000, 3000, 0.05, "3,000x3,000 = 9,000,000 cells"),   # 13 KB of PNG
    (4000, 2500, 0.05, "2,500x4,000 = 10,000,000 cells"),
    (6000, 6000, 0.15, "2,000x2,000 = 4,000,000 cells"),
])
@pytest.mark.parametrize("command", ["plan", "check"])
def test_a_map_of_too_many_cells_is_refused_before_decoding(tmp_path, width, height,
                                                            cell, cells, command):
    path = map_spec(tmp_path, width, height, cell=cell)
    run = run_cli([command, path, "--max-memory", "500M"], tmp_path)
    assert run.code == 2, run.text
    assert "cells; at most 2,000,000 (take larger cells)" in run.text
    assert cells in run.text
    assert run.seconds < 3 + 1 and run.peak_mb < 150, (run.seconds, run.peak_mb)


@pytest.mark.parametrize("width, mode, cap", [(8000, "L", 200), (6000, "RGB", 150)])
@pytest.mark.parametrize("command", ["plan", "check"])
def test_a_map_image_over_the_memory_left_is_refused_from_its_header(
        tmp_path, width, mode, cap, command):
    path = map_spec(tmp_path, width, width, cell=2.0, mode=mode)
    run = run_cli([command, path, "--max-memory", f"{cap}M"], tmp_path)
    assert run.code == 3, run.text
    assert f"resource limit reached: memory limit of {cap} MiB: the map image " \
        in run.text and "to read" in run.text
    assert run.seconds < 3 + 1 and run.peak_mb <= cap + 50, (run.seconds,
                                                            run.peak_mb)


@pytest.mark.parametrize("command", ["plan", "check"])
def test_timeout_holds_while_a_map_is_read(tmp_path, command):
    # 64 million pixels decoded, classified and inflated: seconds of pixel work
    path = map_spec(tmp_path, 8000, 8000, cell=2.0, inflate=0.3)
    run = run_cli([command, path, "--timeout", "1"], tmp_path)
    assert run.code == 3, run.text
    assert "resource limit reached: time limit of 1 s" in run.text
    # check counts from the job's start, plan from the process's: 1 s of start-up
    assert run.seconds < 1 + 1 + 1.5, run.seconds


def test_a_map_within_the_memory_cap_reads_in_bands(tmp_path):
    """An 8000x8000 map reads in less than a tenth of what it once took
    (2.26 GB): the pixels go in bands, never whole-image float arrays."""
    path = map_spec(tmp_path, 8000, 8000, cell=2.0)
    run = run_cli(["check", path, "--max-memory", "600M"], tmp_path, wall=120)
    assert "no region or label '1'" in run.text, run.text  # loaded, then refused
    assert run.code == 2 and run.peak_mb < 600, run.peak_mb


# --- special files: refused at once, exit 2, everywhere a path is read ------------


def _special(tmp_path, kind: str) -> Path:
    """A path that is not a regular file: a FIFO, a loop, a directory, a device."""
    where = tmp_path / f"special-{kind}"
    if kind == "fifo":
        os.mkfifo(where)
    elif kind == "loop":
        where.symlink_to(where.name)
    elif kind == "directory":
        where.mkdir()
    elif kind == "device":
        where.symlink_to("/dev/zero")
    elif kind == "dangling":
        where.symlink_to("nowhere")
    return where


SPECIAL = {"fifo": "is a named pipe (FIFO), not a regular file",
           "loop": "is a symbolic link loop",
           "directory": "is a directory",
           "device": "is a character device, not a regular file",
           "dangling": "is a dangling symbolic link (to nowhere)"}


@pytest.mark.parametrize("kind", list(SPECIAL))
@pytest.mark.parametrize("command", ["plan", "check"])
def test_a_special_spec_file_is_refused_at_once(tmp_path, kind, command):
    where = _special(tmp_path, kind)
    run = run_cli([command, where, "-q"] if command == "check" else [command, where],
                  tmp_path, wall=20)
    assert run.code == 2, run.text
    if command == "check" and kind == "directory":  # check DIR: its specs
        assert run.err == "ltlsym: no spec files found\n"
    else:
        assert SPECIAL[kind] in run.text and "internal error" not in run.text
    assert "Traceback" not in run.err and run.seconds < 3


@pytest.mark.parametrize("kind", list(SPECIAL))
@pytest.mark.parametrize("what", ["map", "image"])
def test_a_special_map_or_map_image_is_refused_at_once(tmp_path, kind, what):
    path = map_spec(tmp_path, 40, 40, cell=0.5)
    where = _special(tmp_path, kind)
    if what == "map":
        path.write_text(path.read_text().replace("map: m.yaml", f"map: {where.name}"))
    else:
        meta = tmp_path / "m.yaml"
        meta.write_text(meta.read_text().replace("image: m.png",
                                                 f"image: {where.name}"))
    run = run_cli(["plan", path], tmp_path, wall=20)
    assert run.code == 2, run.text
    assert SPECIAL[kind] in run.text or (kind == "directory" and what == "image"
                                         and "is a directory" in run.text)
    key = "workspace.map" if what == "map" else "image"
    assert f": {key}: " in run.err, run.err
    assert "Traceback" not in run.err and run.seconds < 3


def test_check_dir_names_what_it_skips(tmp_path):
    folder = tmp_path / "specs"
    folder.mkdir()
    (folder / "ok.yaml").write_text((ROOT / "specs" / "paper.yaml").read_text())
    os.mkfifo(folder / "pipe.yaml")
    (folder / "loop.yaml").symlink_to("loop.yaml")
    (folder / "gone.yml").symlink_to("nowhere.yaml")
    (folder / "sub.yaml").mkdir()
    (folder / "notes.txt").write_text("not a spec")
    run = run_cli(["check", folder, "-q", "--engine", "explicit"], tmp_path)
    assert run.code == 0, run.text
    skipped = sorted(line for line in run.err.splitlines() if "skipped" in line)
    assert skipped == [
        f"ltlsym: warning: skipped {folder / 'gone.yml'}: is a dangling symbolic "
        "link (to nowhere.yaml)",
        f"ltlsym: warning: skipped {folder / 'loop.yaml'}: is a symbolic link loop "
        "(too many levels of symbolic links)",
        f"ltlsym: warning: skipped {folder / 'pipe.yaml'}: is a named pipe (FIFO), "
        "not a regular file: a spec is read from a file",
        f"ltlsym: warning: skipped {folder / 'sub.yaml'}: is a directory, not a "
        "spec file"]
    assert "1 specs: 1 ok" in run.out and "notes" not in run.err


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_an_output_file_that_is_special_is_refused_at_once(tmp_path, kind):
    where = _special(tmp_path, kind)
    run = run_cli(["check", ROOT / "specs" / "paper.yaml", "-q", "-o", where,
                   "--resume"], tmp_path, wall=20)
    assert run.code == 2, run.text
    assert run.err.strip().startswith(f"ltlsym: --output {where}: cannot write: it "
                                      "is a ")
    assert run.seconds < 3


# --- pictures: capped, drawn within the limits, stopped at once --------------------


def png_size(path: Path) -> tuple[int, int]:
    import struct

    return struct.unpack(">II", path.read_bytes()[16:24])


def test_a_large_grid_is_drawn_coarse_within_the_caps(tmp_path):
    from ltlsym.outputs import viz

    png = tmp_path / "x.png"
    run = run_cli(["plan", grid_spec(tmp_path, 100, 100), "--plot", png,
                   "--timeout", "60"], tmp_path, wall=90)
    assert run.code == 0, run.text
    width, height = png_size(png)
    assert max(width, height) <= viz.MAX_SIDE and width * height <= viz.MAX_PIXELS
    from PIL import Image

    with Image.open(png) as img:  # Pillow opens it (it refused 15,270x15,180)
        img.load()
    assert run.peak_mb < 500, run.peak_mb  # 1.6 GB once


def test_max_memory_holds_while_drawing(tmp_path):
    png = tmp_path / "x.png"
    run = run_cli(["plan", grid_spec(tmp_path, 100, 100), "--plot", png,
                   "--engine", "symbolic", "--max-memory", "190M"], tmp_path,
                  wall=90)  # solved in about 130 MB; drawn, about 240 MB
    assert run.code == 3, run.text
    assert "resource limit reached: memory limit of 190 MiB" in run.err
    assert run.peak_mb <= 190 + 50, run.peak_mb
    assert not png.exists() and "Traceback" not in run.err


def animated_spec(tmp_path) -> Path:
    """A robot between the corners of a 50x50 grid: solved in about a second,
    a GIF of 393 frames that takes some 5 s more to draw."""
    return spec(tmp_path, "workspace:\n  grid: {rows: 50, cols: 50}\nrobots:\n"
                "  r0: {start: 1}\ntask: G F r0@2500 & G F r0@1\n")


def test_timeout_holds_while_animating(tmp_path):
    gif = tmp_path / "x.gif"
    run = run_cli(["plan", animated_spec(tmp_path), "--animate", gif,
                   "--timeout", "3"], tmp_path)
    assert run.code == 3, run.text
    assert run.err.strip().splitlines()[-1] == (
        f"ltlsym: resource limit reached: time limit of 3 s while drawing "
        f"--animate {gif} (the plan is above; no picture written)")
    assert "cost" in run.out  # the plan was printed before drawing
    assert run.seconds < 3 + 1 + 1, run.seconds
    assert not gif.exists()


def test_sigterm_ends_drawing_at_once(tmp_path):
    out, err = tmp_path / "out", tmp_path / "err"
    gif = tmp_path / "x.gif"
    with open(out, "wb") as fo, open(err, "wb") as fe:
        child = subprocess.Popen([sys.executable, "-m", "ltlsym", "plan",
                                  str(animated_spec(tmp_path)), "--animate",
                                  str(gif)], stdout=fo, stderr=fe, cwd=ROOT,
                                 stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            deadline = time.monotonic() + 60
            while "cost" not in out.read_text() and time.monotonic() < deadline:
                time.sleep(0.05)  # the plan is printed: drawing has begun
            time.sleep(0.5)
            sent = time.monotonic()
            child.send_signal(signal.SIGTERM)
            code = child.wait(timeout=30)
            took = time.monotonic() - sent
        finally:
            if child.poll() is None:
                os.killpg(child.pid, signal.SIGKILL)
                child.wait()
    assert code == 143, err.read_text()
    assert err.read_text().strip().splitlines()[-1] == "ltlsym: terminated"
    assert took < 1.5, took  # once: "terminated", then 40 s more
    assert not gif.exists() and not list(tmp_path.glob(".x*.gif"))
