"""The ``ltlsym`` command through ``main([...])``: output and exit codes."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import cpu_seconds, ltlsym_argv, run_child, tmpfs

from ltlsym.running import cli
from ltlsym.running.cli import main

SPECS = Path(__file__).resolve().parent.parent / "specs"
EXPLICIT = ["--engine", "explicit", "--no-prune"]

TINY = """\
name: tiny
workspace:
  regions: [a, b, c]
  edges: [[a, b], [b, c, 2]]
robots:
  r: {start: a}
task: G F r@c
expect: {satisfiable: true, cost: %s}
"""

UNSAT = """\
name: stuck
workspace:
  regions: [a, b]
  edges: [[a, b]]
  directed: true
  stay: false
robots:
  r: {start: a}
task: G F r@a
"""


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_translate_prints_hoa_by_default(capsys):
    assert main(["translate", "G F a & G F b"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("HOA: v1") and "Acceptance: 1 Inf(0)" in out
    assert out.rstrip().endswith("--END--")


def test_translate_stats_and_dot(capsys):
    assert main(["translate", "F a", "--stats"]) == 0
    out = capsys.readouterr().out
    for key in ("states:", "edges:", "accepting:", "seconds:"):
        assert key in out
    assert main(["translate", "F a", "--dot"]) == 0
    assert "digraph" in capsys.readouterr().out


def test_a_bad_formula_shows_the_caret_and_no_traceback(capsys):
    assert main(["translate", "G F (a &"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "column 9" in captured.err
    assert "\n  G F (a &\n" in captured.err and captured.err.rstrip().endswith("^")
    assert "Traceback" not in captured.err


def test_plan_prints_every_robot(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT]) == 0
    out = capsys.readouterr().out
    assert "cost 27 = prefix 15 + 1 x suffix 12" in out
    assert "optimum over the full model" in out
    for robot in ("r", "g", "b"):
        assert f"  {robot}  prefix: " in out
    assert out.count("suffix: (") == 3


def test_plan_alpha_option(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT, "--alpha", "10"]) == 0
    assert "cost 135 = prefix 15 + 10 x suffix 12" in capsys.readouterr().out


def test_plan_json(capsys, tmp_path):
    spec = write(tmp_path, "tiny.yaml", TINY % 6)
    assert main(["plan", spec, *EXPLICIT, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["spec"] == "tiny" and data["engine"] == "explicit"
    assert data["satisfiable"] is True and data["pruned"] is False
    # a -> b (1) -> c (2), then stay at c (1); entering b <-> c costs 1 + 4
    assert data["cost"] == 4 and data["robots"] == ["r"]
    assert data["prefix"][0] == {"r": "a"}
    for key in ("nba_states", "product_states", "seconds", "reachable_states"):
        assert key in data["stats"]


def test_plan_without_a_plan_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "stuck.yaml", UNSAT)
    assert main(["plan", spec, *EXPLICIT]) == 1
    out = capsys.readouterr().out
    assert "no plan exists" in out and "reachable product states" in out


def test_plan_bad_spec_exits_2(capsys, tmp_path):
    spec = write(tmp_path, "bad.yaml", TINY.replace("task:", "tusk:") % 1)
    assert main(["plan", spec, *EXPLICIT]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "tusk" in err and "Traceback" not in err


def test_plan_missing_file_exits_2(capsys, tmp_path):
    assert main(["plan", str(tmp_path / "nope.yaml"), *EXPLICIT]) == 2
    assert "no such file" in capsys.readouterr().err


def test_check_the_bundled_specs(capsys):
    assert main(["check", str(SPECS), *EXPLICIT]) == 0
    out = capsys.readouterr().out
    assert "paper-case-study" in out and "MISSED" not in out
    assert out.count("met") >= len(list(SPECS.glob("*.yaml")))


def test_check_goes_on_past_a_bad_file(capsys, tmp_path):
    write(tmp_path, "a_good.yaml", TINY % 4)
    write(tmp_path, "b_bad.yaml", "robots: [")
    write(tmp_path, "c_good.yaml", TINY.replace("name: tiny", "name: tiny2") % 4)
    assert main(["check", str(tmp_path), *EXPLICIT]) == 2
    out = capsys.readouterr().out
    assert "tiny " in out and "tiny2" in out
    bad = [line for line in out.splitlines() if "b_bad.yaml" in line]
    assert len(bad) == 1


def test_check_a_missed_expect_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "tiny.yaml", TINY % 5)
    assert main(["check", spec, *EXPLICIT]) == 1
    out = capsys.readouterr().out
    assert "MISSED" in out and "expected" in out


def test_check_unsatisfiable_without_expect_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "stuck.yaml", UNSAT)
    assert main(["check", spec, *EXPLICIT]) == 1
    assert "no plan exists" in capsys.readouterr().out


@pytest.mark.parametrize("args", [["plan"], ["frobnicate"], ["plan", "x", "--engine",
                                                              "nope"]])
def test_usage_errors_exit_2(args):
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2


def test_plan_resource_limit_exits_3(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT,
                 "--timeout", "0.000001"]) == 3
    assert "resource limit" in "".join(capsys.readouterr())  # loading is limited too


# --- hardening: every error path is one line and an exit code -------------------

PAPER = str(SPECS / "paper.yaml")
SLOW_FORMULA = " & ".join(f"(a{i} U b{i})" for i in range(8))  # ~15 s to translate
SLOW_TASK = " & ".join(f"(r@{2 * i + 1} U r@{2 * i + 2})" for i in range(8))


def slow_spec(tmp_path, name: str = "slow", start: int = 1) -> str:
    """A one-robot spec that spends many seconds in translation, in little
    memory: something to interrupt."""
    return write(tmp_path, f"{name}.yaml", f"name: {name}\nworkspace:\n  grid: "
                 "{rows: 4, cols: 4, moves: 4}\nrobots:\n"
                 f"  r: {{start: {start}}}\ntask: {SLOW_TASK}\n")


def one_line(err: str) -> str:
    """The single stderr line of a refused command (fails on more, or a
    traceback)."""
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_python_dash_m_ltlsym(ltlsym_child):
    run = ltlsym_child("translate", "G F a", timeout=60)
    assert run.code == 0 and run.out.startswith("HOA: v1"), run.err
    run = ltlsym_child("--help", timeout=60)
    assert run.code == 0 and "translate" in run.out and "check" in run.out


@pytest.mark.parametrize("value, code, message", [
    ("inf", 0, None), ("1e20", 0, None), ("-1", 2, "must be > 0 seconds"),
    ("0", 2, "must be > 0 seconds"), ("-5", 2, "must be > 0 seconds"),
    ("nan", 2, "must be > 0 seconds"), ("soon", 2, "not a number of seconds")])
def test_timeout_values(capsys, value, code, message):
    args = ["plan", PAPER, *EXPLICIT, "--timeout", value]
    if code == 0:
        assert main(args) == 0
        assert "cost 27" in capsys.readouterr().out
        return
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == code
    line = one_line(capsys.readouterr().err)
    assert "--timeout" in line and message in line


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "-inf", "x"])
def test_bad_alpha_is_refused(capsys, value):
    with pytest.raises(SystemExit) as exc:
        main(["plan", PAPER, *EXPLICIT, "--alpha", value])
    assert exc.value.code == 2
    assert "--alpha" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("text, size", [
    ("200MB", 200 << 20), ("200M", 200 << 20), ("200MiB", 200 << 20),
    ("2g", 2 << 30), ("1.5G", 3 << 29), ("512k", 512 << 10), ("4096", 4096),
    ("4096B", 4096), ("1TiB", 1 << 40), (" 3 GB ", 3 << 30)])
def test_memory_sizes(text, size):
    assert cli.parse_size(text) == size


@pytest.mark.parametrize("text", ["0", "0M", "-1G", "lots", "2X", "5iB", "1e3M", ""])
def test_bad_memory_sizes(capsys, text):
    with pytest.raises(ValueError):
        cli.parse_size(text)
    with pytest.raises(SystemExit) as exc:
        main(["plan", PAPER, "--max-memory", text])
    assert exc.value.code == 2
    assert "--max-memory" in one_line(capsys.readouterr().err)


# Starts ARGV from a fresh interpreter and prints its peak resident set (KiB):
# a child forked from the test process itself reports at least that
# process's resident set (Linux keeps the pre-exec high-water mark).
LAUNCH = ("import os, subprocess, sys; p = subprocess.Popen(sys.argv[1:]); "
          "_, st, ru = os.wait4(p.pid, 0); print('peak', ru.ru_maxrss); "
          "sys.exit(os.waitstatus_to_exitcode(st))")


def test_max_memory_200mb_is_accepted():
    """In a child: the memory cap is this process's resident set, and a test
    process that has run many others may be above 200 MB already; the plan
    is found under the cap, and the child's own peak stays below it."""
    run = run_child([sys.executable, "-c", LAUNCH,
                     *ltlsym_argv("plan", PAPER, "--max-memory", "200MB")], timeout=60)
    assert run.code == 0, run.err
    peak_kib = int(run.out.split("peak ")[-1])
    assert "cost 27" in run.out and peak_kib / 1024 < 200, peak_kib


@pytest.mark.parametrize("args", [["-j", "0"], ["--jobs", "-3"], ["-j", "two"]])
def test_bad_jobs_are_refused(capsys, args):
    with pytest.raises(SystemExit) as exc:
        main(["check", PAPER, *args])
    assert exc.value.code == 2
    assert "--jobs" in one_line(capsys.readouterr().err)


def test_jobs_are_capped_at_the_number_of_specs(ltlsym_child):
    specs = [PAPER, str(SPECS / "walled.yaml")]
    run = ltlsym_child("check", *specs, *EXPLICIT, "-j", "1000", "-q", "-v",
                       timeout=120)
    assert run.code == 0, run.err
    assert "check: 2 specs, 2 worker processes" in run.err


def test_unreachable_scheduler_fails_in_seconds(ltlsym_child):
    run = ltlsym_child("check", PAPER, "--scheduler", "tcp://127.0.0.1:1",
                       timeout=30)
    assert run.code == 2
    line = one_line(run.err)
    assert "--scheduler tcp://127.0.0.1:1: cannot reach" in line
    assert run.seconds < 20


# --- output paths: refused before anything runs ----------------------------------


def test_output_to_a_missing_directory(capsys, tmp_path):
    out = tmp_path / "nope" / "rows.jsonl"
    assert main(["check", PAPER, *EXPLICIT, "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert one_line(captured.err) == (f"ltlsym: --output {out}: cannot write: "
                                      f"no directory {out.parent}")


def test_output_to_a_directory(capsys, tmp_path):
    assert main(["check", PAPER, *EXPLICIT, "-o", str(tmp_path)]) == 2
    assert "is a directory" in one_line(capsys.readouterr().err)


@pytest.fixture
def small_tmpfs(tmp_path):
    """A 64 KiB tmpfs (needs root and mount); unmounted afterwards."""
    where = tmp_path / "tmpfs"
    where.mkdir()
    with tmpfs(where):
        yield where


def read_only_file(tmp_path, small_tmpfs=None) -> Path:
    """A file this process cannot write: mode 0444, or (as root, who may write
    any file) on a tmpfs remounted read-only."""
    if os.geteuid() != 0:
        path = tmp_path / "ro.jsonl"
        path.write_text("")
        path.chmod(0o444)
        return path
    assert small_tmpfs is not None
    path = small_tmpfs / "ro.jsonl"
    path.write_text("")
    subprocess.run(["mount", "-o", "remount,ro", str(small_tmpfs)], check=True)
    return path


def test_output_to_a_read_only_file(capsys, tmp_path, request):
    fs = request.getfixturevalue("small_tmpfs") if os.geteuid() == 0 else None
    path = read_only_file(tmp_path, fs)
    assert main(["check", PAPER, *EXPLICIT, "-o", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    line = one_line(captured.err)
    assert line.startswith(f"ltlsym: --output {path}: cannot write: ")
    assert "Read-only file system" in line or "Permission denied" in line
    assert main(["plan", PAPER, *EXPLICIT, "--plot", str(path.with_suffix(".png"))]) \
        == 2
    assert "--plot" in one_line(capsys.readouterr().err)


def test_output_to_a_full_disk(small_tmpfs):
    (small_tmpfs / "filler").write_bytes(b"x" * (60 << 10))
    out = small_tmpfs / "rows.jsonl"
    run = run_child(ltlsym_argv("check", str(SPECS), *EXPLICIT, "-q", "-o", str(out)),
                    timeout=120)
    assert run.code == 3
    assert one_line(run.err) == (f"ltlsym: --output {out}: cannot write: "
                                 "No space left on device")
    text = out.read_bytes()
    assert text == b"" or text.endswith(b"\n")  # whole lines only
    for line in text.splitlines():
        json.loads(line)
    pic = small_tmpfs / "paper.png"
    run = run_child(ltlsym_argv("plan", PAPER, "--plot", str(pic)), timeout=120)
    assert run.code == 3, run.err
    assert one_line(run.err).startswith(f"ltlsym: --plot {pic}: cannot write: No "
                                        "space left on device")
    assert sorted(p.name for p in small_tmpfs.iterdir()) == ["filler", "rows.jsonl"]


def test_a_full_disk_in_process(capsys, tmp_path, monkeypatch):
    """ENOSPC halfway through a row (as a full disk gives): the batch stops with
    exit 3 and one line, the file keeps only whole rows."""
    out = tmp_path / "rows.jsonl"
    real_write = os.write

    def full(fd, data):
        if fd > 2 and len(data) > 100:
            real_write(fd, bytes(data[:50]))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, data)

    monkeypatch.setattr(os, "write", full)
    assert main(["check", PAPER, *EXPLICIT, "-q", "-o", str(out)]) == 3
    line = one_line(capsys.readouterr().err)
    assert line == f"ltlsym: --output {out}: cannot write: No space left on device"
    assert out.read_bytes() == b""


@pytest.mark.parametrize("flag, name", [("--plot", "p.png"), ("--animate", "a.gif")])
def test_pictures_to_a_missing_directory_are_refused_before_solving(
        capsys, tmp_path, monkeypatch, flag, name):
    pytest.importorskip("matplotlib")
    monkeypatch.setattr(cli.api, "solve", lambda *a, **k: pytest.fail("solved"))
    target = tmp_path / "nope" / name
    assert main(["plan", PAPER, flag, str(target)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert one_line(captured.err) == (f"ltlsym: {flag} {target}: cannot write: "
                                      f"no directory {target.parent}")


@pytest.mark.parametrize("flag, name, message", [
    ("--plot", "p.bmp", "unknown picture format 'bmp'"),
    ("--animate", "a.png", "needs a .gif file name"),
    ("--plot", "", "is a directory")])
def test_pictures_with_bad_names(capsys, tmp_path, flag, name, message):
    pytest.importorskip("matplotlib")
    assert main(["plan", PAPER, flag, str(tmp_path / name)]) == 2
    assert message in one_line(capsys.readouterr().err)


def test_pictures_are_written_whole(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "p.png"
    assert main(["plan", PAPER, *EXPLICIT, "--plot", str(png)]) == 0
    assert png.read_bytes().startswith(b"\x89PNG")
    assert [p.name for p in tmp_path.iterdir()] == ["p.png"]  # no temporary left


# --- pipes, signals ----------------------------------------------------------------


@pytest.mark.parametrize("args", [["plan", PAPER], ["translate", "G F a", "--dot"],
                                  ["check", PAPER, "-q"]])
def test_a_closed_stdout_exits_quietly(args):
    """``ltlsym plan ... | head -1``: the reader is gone before ltlsym writes."""
    proc = subprocess.Popen(ltlsym_argv(*args), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == cli.EXIT_BROKEN_PIPE
    assert err == ""


@pytest.mark.parametrize("what", ["translate", "plan"])
def test_ctrl_c_exits_130_with_one_line(ltlsym_child, tmp_path, what):
    args = ["translate", SLOW_FORMULA] if what == "translate" else \
        ["plan", slow_spec(tmp_path)]
    run = ltlsym_child(*args, signal_when=lambda pid: cpu_seconds(pid) >= 1.5,
                       timeout=60, memory=2 << 30)
    assert run.code == 130
    assert one_line(run.err) == "ltlsym: interrupted"
    assert run.seconds < 15  # the translation alone takes longer


def children(pid: int) -> list[int]:
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as fh:
            return [int(x) for x in fh.read().split()]
    except OSError:
        return []


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_gone(pids, seconds: float) -> list[int]:
    deadline = time.monotonic() + seconds
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return [p for p in pids if alive(p)]


@pytest.mark.parametrize("sig, code, line", [
    (signal.SIGINT, 130, "ltlsym: interrupted; finished specs are in {out}"),
    (signal.SIGTERM, 143, "ltlsym: terminated; finished specs are in {out}"),
    (signal.SIGKILL, -9, None)])
def test_stopping_check_j2_stops_its_workers(ltlsym_child, tmp_path, sig, code,
                                             line):
    specs = [slow_spec(tmp_path, f"s{k}", k) for k in (1, 2, 3)]
    out = tmp_path / "rows.jsonl"
    workers: list[int] = []

    def busy(pid: int) -> bool:  # both workers a second into their specs
        kids = children(pid)
        if len(kids) == 2 and all(cpu_seconds(k) > 1.0 for k in kids):
            workers.extend(kids)
        return bool(workers)

    run = ltlsym_child("check", *specs, "-j", "2", "-q", "-o", str(out),
                       signal_when=busy, sig=sig, group=sig == signal.SIGINT,
                       timeout=60)
    assert len(workers) == 2
    assert run.code == code
    if line is not None:
        assert one_line(run.err) == line.format(out=out)
        assert run.seconds < 10
    assert wait_gone(workers, 5) == []  # no orphan goes on computing


def test_the_readme_tour_prints_what_ltlsym_plan_prints(capsys):
    """The README's tour shows the first lines of ``ltlsym plan specs/paper.yaml``
    as they are (up to its ``...``)."""
    readme = (SPECS.parent / "README.md").read_text()
    start = readme.index("```\nspec paper-case-study") + len("```\n")
    shown = readme[start:readme.index("  ...\n", start)].splitlines()
    assert main(["plan", PAPER]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[:len(shown)] == shown


# --- options: one check with the library, windowed echoes, --version, -j --------


def refusal(capsys, argv) -> str:
    """The one stderr line of a command line that argparse refuses (exit 2)."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    return one_line(capsys.readouterr().err)


@pytest.mark.parametrize("flag, text, reason", [
    ("--max-memory", "8388608T", "must be at most 1 EiB"),
    ("--max-memory", "9" * 400 + "G", "must be at most 1 EiB"),
    ("--max-memory", "1048577T", "must be at most 1 EiB"),
    ("--alpha", "1e20", "alpha must be at most 1e+15"),
    ("--alpha", "1e400", "alpha must be a finite number >= 0"),
    ("--timeout", "-0", "a time limit must be > 0 seconds")])
def test_out_of_range_options_exit_2_with_one_line(capsys, flag, text, reason):
    line = refusal(capsys, ["plan", PAPER, flag, text])
    assert line.startswith(f"ltlsym plan: argument {flag}: ") and reason in line
    assert len(line) < 300


def test_the_largest_memory_cap_is_accepted(capsys):
    assert main(["plan", PAPER, *EXPLICIT, "--max-memory", "1048576T"]) == 0
    assert "cost 27" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["plan", PAPER, "--plot", ""], ["plan", PAPER, "--animate", " "],
    ["plan", PAPER, "--waypoints", ""], ["plan", ""], ["check", ""],
    ["check", PAPER, "-o", ""]])
def test_an_empty_file_name_is_refused(capsys, argv):
    assert "needs a file name" in refusal(capsys, argv)


def test_version_is_the_package_version(capsys):
    import ltlsym

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"ltlsym {ltlsym.__version__}"


def test_version_from_a_child():
    run = run_child(ltlsym_argv("--version"), timeout=60)
    assert run.code == 0 and run.out.startswith("ltlsym ") and run.err == ""


@pytest.mark.parametrize("cpus, jobs, specs, workers", [
    (2, 64, 3, 2), (2, 2, 3, 2), (4, 64, 3, 3), (1, 8, 3, 1)])
def test_jobs_are_capped_at_the_cpus_with_a_warning(capsys, monkeypatch, cpus, jobs,
                                                    specs, workers):
    from ltlsym.running import batch

    monkeypatch.setattr(batch, "available_cpus", lambda: cpus)
    paths = [PAPER, str(SPECS / "walled.yaml"), str(SPECS / "oneway.yaml")][:specs]
    seen = []
    monkeypatch.setattr(batch, "executor_for", _fake_executor(seen))
    assert main(["check", *paths, "-j", str(jobs), "-q", *EXPLICIT]) == 0
    err = capsys.readouterr().err
    assert seen == [workers]
    warned = [line for line in err.splitlines() if "warning" in line]
    if workers < min(jobs, specs):
        assert warned == [f"ltlsym: warning: --jobs {jobs}: this machine has {cpus} "
                          f"CPUs for ltlsym; running {workers} workers"]
    else:
        assert warned == []


def _fake_executor(seen):
    """An ``executor_for`` that records the worker count and runs in process."""
    @contextlib.contextmanager
    def executor_for(jobs, scheduler=None, log_level=0):
        seen.append(jobs)
        yield None
    return executor_for


def test_available_cpus_is_the_affinity_mask():
    from ltlsym.running import batch

    assert batch.available_cpus() == len(os.sched_getaffinity(0))


def test_a_90k_formula_with_a_syntax_error_echoes_a_window(capsys):
    formula = " & ".join(f"G F a{k}" for k in range(9000)) + " & & b"
    assert main(["translate", formula]) == 2
    err = capsys.readouterr().err
    head, shown, mark = err.rstrip("\n").split("\n")
    assert f"column {len(formula) - 2}" in head and "found '&'" in head
    assert len(err) < 600
    col = mark.index("^")
    assert shown[col - 2:col + 3] == "& & b" and shown.lstrip().startswith("...")


def test_a_huge_token_is_echoed_short(capsys):
    assert main(["translate", "a & " + '"' + "x" * 100_000 + '" b']) == 2
    assert len(capsys.readouterr().err) < 600


def test_a_huge_bad_choice_is_echoed_short(capsys):
    line = refusal(capsys, ["plan", PAPER, "--engine", "x" * 100_000])
    assert "--engine" in line and len(line) < 500


@pytest.mark.parametrize("cost, text", [
    (1e30, "1e+30"), (1.7976931348623157e308, "1.79769e+308"), (27.0, "27"),
    (2.0**53 - 1, str(2**53 - 1)), (2.5, "2.5"), (10**20, str(10**20))])
def test_costs_print_without_fake_digits(cost, text):
    from ltlsym.outputs.report import num

    assert num(cost) == text
