"""Batch checking: executors, the JSON-lines output, resume, progress, dask."""

from __future__ import annotations

import errno
import io
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from profiles import examples

from ltlsym.errors import InputError
from ltlsym.limits import Limits, enforced
from ltlsym.running import batch
from ltlsym.running.batch import (
    Progress,
    RowWriter,
    batch_exit_code,
    expand_paths,
    format_rows,
    read_rows,
    resolved,
    run_batch,
)

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
TOTAL = 32 + len(list(SPECS.glob("*.yaml")))  # the variants and the bundled specs
ENGINE = "explicit"
OPTIONS = {"engine": ENGINE, "prune": False}

TASKS = (
    "G F a@9 & G F b@1",
    "F (a@5 & b@5) & G F a@{sa}",
    "G !a@5 & G F a@3 & G F b@7",
    "G a@{sa} & F a@{far} & G F b@5",  # unsatisfiable: a never leaves its start
)
STARTS = ((1, 9), (3, 7), (2, 8), (4, 6))
ALPHAS = (1, 3)


def variant(task: str, sa: int, sb: int, alpha: float, group: bool) -> str:
    """A tiny spec: robots a, b on a 3x3 grid, optionally meeting at 2 or 8."""
    far = 10 - sa
    lines = ["workspace:", "  grid: {rows: 3, cols: 3, moves: 4}",
             "robots:", f"  a: {{start: {sa}}}", f"  b: {{start: {sb}}}",
             f"task: {task.format(sa=sa, far=far)}", f"alpha: {alpha}"]
    if group:
        lines += ["groups:", "  - robots: [a, b]", "    meet_at: [2, 8]"]
    if task == TASKS[-1]:
        lines.append("expect: {satisfiable: false}")
    return "\n".join(lines) + "\n"


def write_variants(folder: Path) -> list[Path]:
    """31 generated variants and one spec with bad input (unknown robot)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    k = 0
    for ti, task in enumerate(TASKS):
        for sa, sb in STARTS:
            for alpha in ALPHAS:
                k += 1
                path = folder / f"v{k:02d}.yaml"
                path.write_text(variant(task, sa, sb, alpha, group=(ti + sa) % 2 == 0))
                out.append(path)
    out[-1].write_text(variant("G F c@1", 1, 9, 1, group=False))
    return out


@pytest.fixture(scope="module")
def spec_dirs(tmp_path_factory) -> list[Path]:
    gen = tmp_path_factory.mktemp("variants")
    write_variants(gen)
    return [gen, SPECS]


@pytest.fixture(scope="module")
def reference(spec_dirs) -> list[dict]:
    """The batch run here, serially: what every other way must reproduce."""
    return run_batch(spec_dirs, **OPTIONS)


def same(rows: list[dict]) -> list[dict]:
    """Rows without their wall times, keyed in a fixed order."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def differences(rows: list[dict], want: list[dict]) -> list[tuple]:
    """``(spec, key, got, wanted)`` for every field (but seconds) that differs."""
    if len(rows) != len(want):
        return [("*", "rows", len(rows), len(want))]
    return [(w["name"], k, r.get(k), w.get(k))
            for r, w in zip(same(rows), same(want), strict=True)
            for k in sorted(set(r) | set(w)) if r.get(k) != w.get(k)]


def test_the_batch_holds_every_spec_with_every_outcome(spec_dirs, reference):
    assert len(expand_paths(spec_dirs)) == len(reference) == TOTAL
    variants = [r for r in reference
                if Path(r["path"]).parent == spec_dirs[0].resolve()]
    codes = [r["exit_code"] for r in variants]
    assert len(variants) == 32
    assert codes.count(2) == 1 and codes.count(0) == 31, [
        (r["name"], r["error"]) for r in variants if r["exit_code"]]
    bundled = [r for r in reference if r not in variants]
    assert all(r["status"] == "ok" and r["satisfiable"] is not None
               for r in bundled)
    bad = next(r for r in reference if r["exit_code"] == 2)
    assert bad["name"] == "v32" and "c@1" in bad["error"]
    unsat = [r for r in reference if r["satisfiable"] is False]
    assert len(unsat) >= 8 and all(r["explanation"] for r in unsat)
    assert batch_exit_code(reference) == 2
    paper = next(r for r in reference if r["name"] == "paper-case-study")
    assert paper["satisfiable"] and paper["cost"] > 0 and paper["product_states"]


def test_two_worker_processes_give_the_same_rows(spec_dirs, reference):
    with ProcessPoolExecutor(2) as pool:
        rows = run_batch(spec_dirs, pool, **OPTIONS)
    assert not differences(rows, reference)


def test_rows_are_plain_json(reference):
    for fmt in ("json", "jsonl"):
        text = format_rows(reference, fmt)
        back = json.loads(text) if fmt == "json" else [
            json.loads(line) for line in text.splitlines()]
        assert not differences(back, reference)
    table = format_rows(reference, "table")
    assert len(table.splitlines()) >= 41
    assert table.splitlines()[-1].startswith(f"{TOTAL} specs: ")
    assert "v32.yaml: task: line 1, column 5" in table


def test_output_file_and_resume_in_process(tmp_path, spec_dirs, reference):
    out = tmp_path / "rows.jsonl"
    first = [SPECS / "walled.yaml", SPECS / "oneway.yaml"]
    run_batch(first, output=out, **OPTIONS)
    assert [r["name"] for r in read_rows(out)] == ["walled", "oneway"]
    more = sorted(spec_dirs[0].glob("*.yaml"))[:6]
    seen = []
    rows = run_batch(more + first, output=out, resume=True, on_row=seen.append,
                     **OPTIONS)
    assert len(seen) == 6  # the two already there were not run again
    by_path = {r["path"]: r for r in reference}
    assert not differences(rows, [by_path[resolved(p)] for p in more + first])
    paths = [r["path"] for r in read_rows(out)]
    assert sorted(paths) == sorted(resolved(p) for p in more + first)


def test_partial_last_line_is_ignored_and_cut(tmp_path):
    out = tmp_path / "rows.jsonl"
    out.write_bytes(b'{"path": "/x/a.yaml", "exit_code": 0}\n{"path": "/x/b.ya')
    assert [r["path"] for r in read_rows(out)] == ["/x/a.yaml"]
    with RowWriter(out) as w:
        w.write({"path": "/x/c.yaml", "exit_code": 1})
    assert out.read_bytes().count(b"\n") == 2
    assert [r["path"] for r in read_rows(out)] == ["/x/a.yaml", "/x/c.yaml"]


VALUES = st.one_of(st.none(), st.integers(), st.text(max_size=8))
ROWS = st.lists(st.dictionaries(st.sampled_from(["path", "name", "cost", "error"]),
                                VALUES, min_size=1), min_size=1, max_size=6)


@settings(max_examples=examples(40))
@given(rows=ROWS, cut=st.integers(min_value=0), extra=ROWS)
def test_a_torn_file_keeps_exactly_its_complete_rows(tmp_path_factory, rows, cut,
                                                     extra):
    out = tmp_path_factory.mktemp("torn") / "rows.jsonl"
    with RowWriter(out) as w:
        for r in rows:
            w.write(r)
    data = out.read_bytes()
    cut %= len(data) + 1
    out.write_bytes(data[:cut])  # a crash anywhere, even inside a line
    whole = data[:cut].count(b"\n")
    assert read_rows(out) == rows[:whole]
    with RowWriter(out) as w:  # appending after the crash
        for r in extra:
            w.write(r)
    assert read_rows(out) == rows[:whole] + extra
    assert out.read_bytes().count(b"\n") == whole + len(extra)


def test_bad_input_missing_file_and_time_limit(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("workspace: [unclosed\n")
    rows = run_batch([broken, tmp_path / "missing.yaml", SPECS / "paper.yaml"],
                     timeout=1e-9, **OPTIONS)
    assert [r["exit_code"] for r in rows] == [2, 2, 3]
    assert all(r["error"] for r in rows)
    assert rows[2]["status"] == "resource limit" and rows[2]["satisfiable"] is None
    assert batch_exit_code(rows) == 3


def test_code_that_ignores_the_deadline_is_stopped_by_the_alarm(monkeypatch):
    def spin(row, *args):  # pure Python that never calls limits.check()
        end = time.monotonic() + 20
        while time.monotonic() < end:
            pass

    monkeypatch.setattr(batch, "_fill_row", spin)
    row = batch.check_spec(str(SPECS / "paper.yaml"), timeout=0.1)
    assert row["exit_code"] == 3, row
    assert row["error"] == "resource limit reached: time limit of 0.1 s"
    assert row["seconds"] < 0.1 + 0.3 + 1.0  # the job's own alarm, not 2 T + 1
    assert signal.getsignal(signal.SIGALRM) == signal.SIG_DFL  # restored


def test_the_jobs_alarm_nests_in_an_enclosing_one(monkeypatch):
    """One alarm mechanism (ltlsym.limits.alarm): a job's backstop inside an
    enforced block fires, and the block's own alarm is armed again after."""
    def spin(row, *args):
        end = time.monotonic() + 20
        while time.monotonic() < end:
            pass

    monkeypatch.setattr(batch, "_fill_row", spin)
    with enforced(Limits(timeout=30)):
        outer = signal.getsignal(signal.SIGALRM)
        row = batch.check_spec(str(SPECS / "paper.yaml"), timeout=0.1)
        assert row["exit_code"] == 3 and "time limit" in row["error"]
        assert signal.getsignal(signal.SIGALRM) is outer
        left, _ = signal.getitimer(signal.ITIMER_REAL)
        assert 25 < left <= 30.3
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_worker_that_never_answers_is_abandoned(monkeypatch):
    release = threading.Event()

    def stuck(path, *args):
        release.wait(30)
        return batch._empty_row(path)

    monkeypatch.setattr(batch, "check_spec", stuck)
    monkeypatch.setattr(batch, "BACKSTOP_GRACE", 0.0)
    monkeypatch.setattr(batch, "POLL_SECONDS", 0.02)
    with ThreadPoolExecutor(1) as pool:
        try:
            (row,) = run_batch([SPECS / "paper.yaml"], pool, timeout=0.1)
        finally:
            release.set()
    assert row["exit_code"] == 3 and "abandoned" in row["error"]


def test_progress_live_and_plain(spec_dirs):
    paths = [SPECS / "walled.yaml", SPECS / "oneway.yaml"]
    live, plain = io.StringIO(), io.StringIO()
    run_batch(paths, progress=Progress(live, live=True), **OPTIONS)
    run_batch(paths, progress=Progress(plain, live=False), **OPTIONS)
    text = live.getvalue()
    assert text.count("\r") >= 3 and "2/2 done, 0 running, 0 failed" in text
    assert text.endswith("\n") and "\n" not in text[:-1]
    lines = plain.getvalue().splitlines()
    assert len(lines) == 2 and all(x.startswith("[") for x in lines)
    assert lines[0].startswith("[1/2] walled: ok (no plan)")


# --- the command line: kill midway, resume -------------------------------------


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "ltlsym.running.cli", "check", *args]


def count_lines(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def test_killed_batch_resumes_with_every_spec_once(tmp_path, spec_dirs, reference):
    out = tmp_path / "f.jsonl"
    dirs = [str(d) for d in spec_dirs]
    same_as_reference = ("--engine", ENGINE, "--no-prune", "--timeout", "inf")
    proc = subprocess.Popen(cli(*dirs, *same_as_reference, "--output", str(out)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while count_lines(out) < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the batch ended before the kill"
    done = count_lines(out)
    assert 3 <= done < TOTAL
    with open(out, "ab") as fh:  # as if the kill had landed inside a write
        fh.write(b'{"name": "v0')
    run = subprocess.run(cli(*dirs, *same_as_reference, "--jobs", "2",
                             "--output", str(out), "--resume", "--format", "jsonl"),
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 2, run.stderr  # the one bad spec
    rows = read_rows(out)
    assert out.read_bytes().endswith(b"\n")
    assert len(rows) == TOTAL == count_lines(out)
    paths = [r["path"] for r in rows]
    assert len(set(paths)) == TOTAL
    assert set(paths) == {resolved(p) for p in expand_paths(spec_dirs)}
    by_path = {r["path"]: r for r in rows}
    assert not differences([by_path[r["path"]] for r in reference], reference)
    printed = [json.loads(line) for line in run.stdout.splitlines()]
    assert not differences(printed, reference)


def test_cli_exit_code_is_the_highest_among_specs(tmp_path):
    run = subprocess.run(cli(str(SPECS / "walled.yaml"), str(SPECS / "oneway.yaml"),
                             "--engine", ENGINE, "--format", "json"),
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    rows = json.loads(run.stdout)
    assert [r["explanation"] for r in rows] == [["F r@16"],
                                                ["G F t@home", "F t@yard"]]
    assert "\r" not in run.stderr  # stderr is not a terminal: plain lines


# --- dask.distributed ------------------------------------------------------------


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=40) as c:
        yield c


def test_dask_cluster_gives_the_same_rows(cluster, spec_dirs, reference):
    import distributed

    with distributed.Client(cluster) as client:
        rows = run_batch(spec_dirs, client.get_executor(pure=False), **OPTIONS)
    assert not differences(rows, reference)


def test_cli_scheduler_address(cluster, tmp_path):
    out = tmp_path / "d.jsonl"
    specs = [str(SPECS / "walled.yaml"), str(SPECS / "already-there.yaml")]
    run = subprocess.run(cli(*specs, "--engine", ENGINE,
                             "--scheduler", cluster.scheduler_address,
                             "--output", str(out), "--format", "jsonl"),
                         capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert run.returncode == 0, run.stderr
    assert [r["name"] for r in read_rows(out)] != []
    assert sorted(r["name"] for r in read_rows(out)) == ["already-there", "walled"]


# --- settings in rows, --resume refusals -------------------------------------------

WALLED = str(SPECS / "walled.yaml")


def test_rows_record_their_settings(tmp_path):
    row = batch.check_spec(WALLED, "explicit", False, 30, True, {"alpha": 2})
    assert row["settings"] == {"engine": "explicit", "prune": False, "timeout": 30,
                               "explain": True, "alpha": 2}
    assert batch.job_settings(None, True, None, False, {}) == {
        "engine": "auto", "prune": True, "timeout": None, "explain": False}


def check_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(cli(*args), capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("first, second, named", [
    (["--alpha", "3"], [], "alpha 3; this run has alpha null"),
    (["--engine", "explicit"], [], 'engine "explicit"; this run has engine "auto"'),
    (["--no-prune"], [], "prune false; this run has prune true"),
    (["--timeout", "30"], [], "timeout 30; this run has timeout 600"),
    ([], ["--max-memory", "1G"], "max_memory null; this run has max_memory 1073741824"),
    ([], ["--no-explain"], "explain true; this run has explain false")])
def test_resume_refuses_rows_made_with_other_settings(tmp_path, first, second, named):
    out = tmp_path / "rows.jsonl"
    assert check_cli(WALLED, "-q", "-o", str(out), *first).returncode == 0
    before = out.read_bytes()
    run = check_cli(WALLED, str(SPECS / "oneway.yaml"), "-q", "-o", str(out),
                    "--resume", *second)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ltlsym: --resume: {out}: line 1:")
    assert named in lines[0]
    assert out.read_bytes() == before  # nothing ran, nothing was added


def test_resume_with_the_same_settings_reuses_the_row(tmp_path):
    out = tmp_path / "rows.jsonl"
    assert check_cli(WALLED, "-q", "-o", str(out), "--alpha", "3").returncode == 0
    run = check_cli(WALLED, str(SPECS / "oneway.yaml"), "-o", str(out), "--resume",
                    "--alpha", "3", "--format", "jsonl")
    assert run.returncode == 0, run.stderr
    assert "resume: 1 of 2 specs already done" in run.stderr
    assert len(read_rows(out)) == 2


def good_row() -> dict:
    return batch.check_spec(WALLED, "explicit", False, None, False, {})


@pytest.mark.parametrize("change, problem", [
    ({"exit_code": 99}, "exit_code 99 is not 0, 1, 2 or 3"),
    ({"exit_code": True}, "exit_code True is not 0, 1, 2 or 3"),
    ({"status": "fine"}, "status 'fine' does not go with exit_code 0"),
    ({"status": "resource limit"}, "status 'resource limit' does not go with"),
    ({"satisfiable": "yes"}, "satisfiable 'yes' is not true, false or null"),
    ({"settings": None}, "settings None is not an object"),
    ({"path": 7}, "path 7 is not text")])
def test_resume_does_not_trust_malformed_rows(tmp_path, change, problem):
    out = tmp_path / "rows.jsonl"
    row = {**good_row(), **change}
    out.write_text(json.dumps(good_row()) + "\n" + json.dumps(row) + "\n")
    with pytest.raises(InputError) as exc:
        run_batch([WALLED], output=out, resume=True, engine="explicit", prune=False,
                  explain=False)
    assert f"{out}: line 2: {problem}" in str(exc.value)


@pytest.mark.parametrize("line, problem", [
    (b"{not json", "not JSON"), (b"[1, 2]", "not a JSON object"),
    (b'{"name": "x", "path": "/x"}', "not a row of ltlsym check (no status,")])
def test_resume_refuses_lines_that_are_not_rows(tmp_path, line, problem):
    out = tmp_path / "rows.jsonl"
    out.write_bytes(line + b"\n" + json.dumps(good_row()).encode() + b"\n")
    with pytest.raises(InputError) as exc:
        batch.resume_rows(out, good_row()["settings"], [WALLED])
    assert f"line 1: {problem}" in str(exc.value)


def test_resume_through_the_cli_refuses_exit_code_99(tmp_path):
    out = tmp_path / "rows.jsonl"
    out.write_text(json.dumps({**good_row(), "exit_code": 99}) + "\n")
    run = check_cli(WALLED, "-o", str(out), "--resume")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.splitlines() == [
        f"ltlsym: --resume: {out}: line 1: exit_code 99 is not 0, 1, 2 or 3; not "
        "resuming (run with the same settings, delete the line, or use another "
        "--output)"]


def test_a_failed_write_is_undone(tmp_path, monkeypatch):
    path = tmp_path / "rows.jsonl"
    with RowWriter(path) as w:
        w.write({"a": 1})
        real = os.write

        def torn(fd, data):
            real(fd, bytes(data[:5]))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(os, "write", torn)
        with pytest.raises(OSError) as exc:
            w.write({"b": 2})
    assert exc.value.errno == errno.ENOSPC and exc.value.filename == str(path)
    assert path.read_bytes() == b'{"a": 1}\n'


def test_jobs_are_capped_and_refused_below_one():
    assert batch.worker_count(1000, 8) == 8
    assert batch.worker_count(2, 8) == 2
    assert batch.worker_count(4, 0) == 1
    with pytest.raises(ValueError):
        batch.worker_count(0, 8)
    with batch.executor_for(batch.worker_count(1000, 3)) as pool:
        assert pool._max_workers == 3


def test_a_huge_timeout_sets_no_alarm():
    row = batch.check_spec(WALLED, "explicit", False, 1e20, False, {})
    assert row["exit_code"] == 0, row["error"]
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_check_has_a_default_timeout_that_inf_lifts(tmp_path):
    rows = []
    for extra in ([], ["--timeout", "inf"]):
        run = check_cli(WALLED, "--format", "json", *extra)
        assert run.returncode == 0, run.stderr
        rows.append(json.loads(run.stdout)[0])
    assert rows[0]["settings"]["timeout"] == 600
    assert rows[1]["settings"]["timeout"] is None


def test_verbose_logs_phases_with_seconds(tmp_path):
    run = check_cli(WALLED, str(SPECS / "oneway.yaml"), "-q", "-v", "-j", "2",
                    "--engine", ENGINE)
    assert run.returncode == 0, run.stderr
    lines = [x for x in run.stderr.splitlines() if "ltlsym.running.batch: check:" in x]
    assert len(lines) == 2 and all(x.rstrip().endswith(" s") for x in lines)
    assert re.match(r"\s+\d+\.\d{3} s ltlsym\.running\.batch: check: "
                    r"(walled|oneway): exit 0, \d+\.\d{3} s$", lines[0])
    quiet = check_cli(WALLED, "-q")
    assert quiet.returncode == 0 and quiet.stderr == ""


# --- the benchmark runner never exceeds the machine -----------------------------


@pytest.fixture(scope="module")
def bench_run():
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_run",
                                                  ROOT / "benchmarks" / "run.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fake_tree(tmp_path, name: str, body: str) -> Path:
    (tmp_path / "benchmarks").mkdir(exist_ok=True)
    (tmp_path / "benchmarks" / f"{name}.py").write_text(body)
    return tmp_path


def test_a_benchmark_script_is_held_to_its_memory_cap(bench_run, tmp_path):
    tree = fake_tree(tmp_path, "hog", "blocks = []\nwhile True:\n"
                     "    blocks.append(bytearray(64 << 20))\n")
    rec = bench_run.run_script("hog", None, 60, memory=400 << 20, tree=tree)
    assert rec["status"].startswith("failed"), rec
    assert "MemoryError" in rec["note"] and rec["peak_rss_mb"] < 450


def test_an_overrunning_script_is_killed_with_its_subprocesses(bench_run, tmp_path):
    marker = tmp_path / "grandchild.pid"
    tree = fake_tree(tmp_path, "sleeper", (
        "import subprocess, sys, time\n"
        "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(300)'])\n"
        f"open({str(marker)!r}, 'w').write(str(p.pid))\n"
        "time.sleep(300)\n"))
    rec = bench_run.run_script("sleeper", None, 3, memory=1 << 30, tree=tree)
    assert rec["status"] == "overran" and rec["seconds"] == 3
    assert wait_gone([int(marker.read_text())], 5) == []


def wait_gone(pids, seconds: float) -> list[int]:
    deadline = time.monotonic() + seconds
    alive = list(pids)
    while alive and time.monotonic() < deadline:
        alive = [p for p in alive if Path(f"/proc/{p}").exists()
                 and Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]
                 != "Z"]
        time.sleep(0.05)
    return alive


def test_quick_results_go_to_a_folder_of_their_own(bench_run, tmp_path):
    """Scripts that always write benchmarks/results/X.json write, in the scratch
    tree, to the quick folder; the tracked folder is not touched."""
    before = {p.name: p.read_bytes() for p in bench_run.RESULTS.iterdir()}
    quick = tmp_path / "quick"
    quick.mkdir()
    tree = bench_run.scratch_tree(quick)
    try:
        script = tree / "benchmarks" / "engines.py"
        assert script.is_file() and not script.is_symlink()
        assert script.resolve().parents[1] == tree
        (tree / "benchmarks" / "results" / "engines.json").write_text("{}")
        assert (tree / "specs").resolve() == ROOT / "specs"
    finally:
        import shutil

        shutil.rmtree(tree)
    assert (quick / "engines.json").read_text() == "{}"
    assert {p.name: p.read_bytes() for p in bench_run.RESULTS.iterdir()} == before
    assert bench_run.QUICK_RESULTS != bench_run.RESULTS


# --- strict result files --------------------------------------------------------

RELAY = str(SPECS / "relay.yaml")


@pytest.fixture(scope="module")
def sat_row() -> dict:
    """A solved row with a plan, its expectation met (cost 21)."""
    row = batch.check_spec(RELAY, "explicit", False, None, False, {})
    assert row["satisfiable"] and row["expect_met"] and row["exit_code"] == 0
    return row


def resume_refusal(tmp_path, row_line: str, spec: str) -> str:
    """The ``InputError`` of ``run_batch(..., resume=True)`` over a file whose
    second line is ``row_line``."""
    out = tmp_path / "rows.jsonl"
    first = json.dumps(batch.check_spec(str(SPECS / "oneway.yaml"), "explicit",
                                        False, None, False, {}))
    out.write_text(first + "\n" + row_line + "\n")
    with pytest.raises(InputError) as exc:
        run_batch([spec], output=out, resume=True, engine="explicit", prune=False,
                  explain=False)
    message = str(exc.value)
    assert message.startswith(f"--resume: {out}: line 2: ") and "\n" not in message
    return message


@pytest.mark.parametrize("key, text, problem", [
    ("cost", "NaN", "not JSON (NaN is not a JSON number)"),
    ("cost", "Infinity", "not JSON (Infinity is not a JSON number)"),
    ("prefix_cost", "-Infinity", "not JSON (-Infinity is not a JSON number)"),
    ("cost", "1e400", "cost inf is not a finite number"),
    ("seconds", "NaN", "not JSON (NaN is not a JSON number)")])
def test_resume_refuses_non_finite_numbers(tmp_path, sat_row, key, text, problem):
    line = json.dumps({**sat_row, key: 0}).replace(f'"{key}": 0', f'"{key}": {text}')
    assert problem in resume_refusal(tmp_path, line, RELAY)


@pytest.mark.parametrize("change, problem", [
    ({"cost": -5, "prefix_cost": -5, "suffix_cost": 0}, "cost -5 is negative"),
    ({"cost": 22}, "cost 22 is not prefix_cost + alpha * suffix_cost = 21"),
    ({"alpha": 2}, "cost 21 is not prefix_cost + alpha * suffix_cost = 39"),
    ({"satisfiable": False}, "an unsatisfiable spec with a cost"),
    ({"satisfiable": None}, "an undecided spec with a cost"),
    ({"cost": None}, "a plan without its costs"),
    ({"expect_met": False}, "expect_met False but the row's answer gives True"),
    ({"expect": {"satisfiable": True, "cost": 30}},
     "expect_met True but the row's answer gives False"),
    ({"expect": {"satisfiable": "yes", "cost": None}}, "expect.satisfiable 'yes'"),
    ({"expect": [1]}, "expect [1] is not an expectation"),
    ({"exit_code": 1}, "exit_code 1 but the row's answer gives 0"),
    ({"seconds": -1}, "seconds -1 is negative"),
    ({"product_states": 1.5}, "product_states 1.5 is not a whole number"),
    ({"cost": "21"}, "cost '21' is not a number"),
    ({"nba_states": True}, "nba_states True is not a number"),
    ({"status": "resource limit", "exit_code": 3}, "an undecided spec")])
def test_resume_refuses_rows_that_contradict_themselves(tmp_path, sat_row, change,
                                                        problem):
    if change.get("status") == "resource limit":
        change = {**change, "satisfiable": None}
    assert problem in resume_refusal(tmp_path, json.dumps({**sat_row, **change}),
                                     RELAY)


def test_resume_refuses_an_unsatisfiable_row_with_a_negative_cost(tmp_path):
    """The case as found: unsatisfiable, cost -5, expectation met."""
    row = batch.check_spec(WALLED, "explicit", False, None, False, {})
    bad = {**row, "cost": -5, "expect_met": True}
    assert "cost -5 is negative" in resume_refusal(tmp_path, json.dumps(bad), WALLED)


def test_resume_through_the_cli_refuses_a_nan_cost(tmp_path, sat_row):
    out = tmp_path / "rows.jsonl"
    out.write_text(json.dumps({**sat_row, "cost": float("nan")}) + "\n")
    run = check_cli(RELAY, "-o", str(out), "--resume", "--engine", "explicit",
                    "--no-prune", "--no-explain", "--timeout", "inf")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.splitlines() == [
        f"ltlsym: --resume: {out}: line 1: not JSON (NaN is not a JSON number); "
        "not resuming (run with the same settings, delete the line, or use "
        "another --output)"]


def test_every_row_the_batch_makes_is_sound(reference):
    """Held out: the rows of 32 generated variants and the bundled specs, every
    outcome among them, pass the checks ``--resume`` applies."""
    assert [r["name"] for r in reference if batch.row_problem(r)] == []
    strict = format_rows(reference, "jsonl")
    back = [json.loads(line, parse_constant=_refuse) for line in strict.splitlines()]
    assert not differences(back, reference)


def _refuse(name):
    raise AssertionError(f"{name} in a row")


@pytest.mark.parametrize("change", [
    {"cost": float("nan")}, {"cost": float("inf")}, {"satisfiable": False},
    {"cost": -1.0, "prefix_cost": -1.0, "suffix_cost": 0},
    {"expect_met": False}])
def test_a_row_that_contradicts_itself_is_never_written(tmp_path, monkeypatch,
                                                         sat_row, change):
    monkeypatch.setattr(batch, "check_spec", lambda path, *a: {**sat_row, **change})
    out = tmp_path / "rows.jsonl"
    (row,) = run_batch([RELAY], output=out, engine="explicit", prune=False,
                       explain=False)
    assert row["exit_code"] == 1 and row["status"] == "error"
    assert row["error"].startswith("internal error: a row not written: ")
    (written,) = [json.loads(line, parse_constant=_refuse)
                  for line in out.read_text().splitlines()]
    assert written == row and batch.row_problem(written) is None
    assert batch.resume_rows(out, row["settings"], [RELAY])  # resumable as is


def test_the_writer_refuses_nan(tmp_path):
    path = tmp_path / "rows.jsonl"
    with RowWriter(path) as w:
        w.write({"a": 1})
        with pytest.raises(ValueError):
            w.write({"a": float("nan")})
    assert path.read_bytes() == b'{"a": 1}\n'


@pytest.mark.parametrize("kwargs, message", [
    ({"prune": "no"}, "prune='no': prune must be True or False"),
    ({"explain": 1}, "explain=1: explain must be True or False"),
    ({"timeout": 0}, "timeout=0: a time limit must be > 0 seconds"),
    ({"max_memory": "8388608T"}, "must be at most 1 EiB"),
    ({"alpha": float("inf")}, "alpha=inf: alpha must be a finite number >= 0"),
    ({"engine": "quick"}, "engine='quick': unknown engine")])
def test_run_batch_checks_its_options_first(kwargs, message):
    from ltlsym.errors import OptionError

    with pytest.raises(OptionError) as exc:
        run_batch([WALLED], **kwargs)
    assert message in str(exc.value)
    row = batch.check_spec(WALLED, kwargs.get("engine", "explicit"),
                           kwargs.get("prune", False), kwargs.get("timeout"),
                           kwargs.get("explain", False),
                           {k: v for k, v in kwargs.items()
                            if k in ("alpha", "max_memory")})
    assert row["exit_code"] == 2 and message in row["error"]


def test_a_size_text_is_recorded_in_bytes_as_the_command_records_it(tmp_path):
    row = batch.check_spec(WALLED, "explicit", False, None, False,
                           {"max_memory": "2G"})
    assert row["exit_code"] == 0 and row["settings"]["max_memory"] == 2**31
    run = check_cli(WALLED, "--engine", "explicit", "--no-prune", "--no-explain",
                    "--timeout", "inf", "--max-memory", "2G", "--format", "json")
    assert json.loads(run.stdout)[0]["settings"] == row["settings"]


COSTS = st.floats(0, 1e12, allow_nan=False) | st.integers(0, 10**12)


@settings(max_examples=examples(200), deadline=None)
@given(prefix=COSTS, suffix=COSTS, alpha=st.floats(0, 1e6) | st.integers(0, 10),
       shift=st.floats(1e-6, 1e6), want=st.booleans())
def test_a_row_is_sound_exactly_when_its_cost_adds_up(sat_row, prefix, suffix, alpha,
                                                      shift, want):
    cost = prefix + alpha * suffix
    expect = {"satisfiable": True, "cost": cost if want else None}
    row = {**sat_row, "prefix_cost": prefix, "suffix_cost": suffix, "alpha": alpha,
           "cost": cost, "expect": expect, "expect_met": True, "exit_code": 0}
    assert batch.row_problem(row) is None
    off = cost + shift * max(abs(cost), 1.0)
    assert "is not prefix_cost + alpha * suffix_cost" in batch.row_problem(
        {**row, "cost": off})
    line = json.dumps(row, allow_nan=False).encode()
    assert batch._parse_row(line) == (row, None)


def test_an_internal_error_is_echoed_short(monkeypatch):
    def broken(path, **kw):
        raise RuntimeError("x" * 100_000)

    monkeypatch.setattr(batch, "load_spec", broken)
    row = batch.check_spec(WALLED, "explicit", False, None, False, {})
    assert row["exit_code"] == 1 and row["error"].startswith("internal error: ")
    assert len(row["error"]) < 500 and batch.row_problem(row) is None

def test_expand_paths_names_the_entries_it_skips(tmp_path, caplog):
    import logging

    (tmp_path / "a.yaml").write_text((SPECS / "paper.yaml").read_text())
    os.mkfifo(tmp_path / "b.yaml")
    (tmp_path / "c.yml").symlink_to("c.yml")
    (tmp_path / "d.yaml").symlink_to("missing.yaml")
    (tmp_path / "e.yaml").mkdir()
    (tmp_path / "f.txt").write_text("")
    with caplog.at_level(logging.WARNING, logger="ltlsym"):
        found = batch.expand_paths([tmp_path])
    assert found == [str(tmp_path / "a.yaml")]
    skipped = [r.getMessage().split(":")[0] for r in caplog.records]
    assert skipped == [f"skipped {tmp_path / n}" for n in ("b.yaml", "c.yml",
                                                           "d.yaml", "e.yaml")]


def test_a_symbolic_link_loop_is_a_bad_input_row(tmp_path):
    loop = tmp_path / "loop.yaml"
    loop.symlink_to("loop.yaml")
    assert batch.resolved(loop) == str(loop)  # no RuntimeError
    (row,) = batch.run_batch([loop])
    assert row["exit_code"] == 2 and row["status"] == "error"
    assert row["error"] == f"{loop}: is a symbolic link loop (too many levels of " \
        "symbolic links)"


def test_resume_refuses_an_output_that_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "rows.jsonl"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="is a named pipe"):
        batch.resume_rows(fifo, {})


def test_loading_counts_against_a_jobs_time_limit(tmp_path, monkeypatch):
    import ltlsym.model.spec as spec_module

    seen = {}
    real = spec_module.load_spec

    def load(path, *, limits=None, **kw):
        seen["limits"] = limits
        return real(path, limits=limits, **kw)

    monkeypatch.setattr(batch, "load_spec", load)
    row = batch.check_spec(str(SPECS / "paper.yaml"), engine="explicit",
                           timeout=30, solve_options={"max_memory": 2**33})
    assert row["exit_code"] == 0, row
    limits = seen["limits"]
    assert (limits.timeout, limits.max_memory) == (30, 2**33)
