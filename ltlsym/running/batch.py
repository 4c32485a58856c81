"""Many specs through any ``concurrent.futures.Executor``.

One job per spec: load, solve, compare with ``expect`` and (for "no plan")
explain. A job never raises: it returns one plain-dict *row* (JSON-ready), so
rows travel through process pools and dask clusters alike. The runner writes
each finished row as one complete JSON line (``--output``), skips rows already
there (``--resume``, only when they were made with the same settings) and
keeps a progress display. Exit codes follow docs/cli.md: 0 solved as
expected, 1 no plan / expect missed, 2 bad input, 3 resource limit; a batch
exits with the highest code among its specs. Worker processes die with the
batch (docs/batch.md).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import logging
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Literal

from ..api import DEFAULT_ENGINE, engine_module, solve
from ..errors import InputError, LtlsymError, ResourceLimit, clip
from ..explain import explain_unsat
from ..files import UnreadableFile, not_regular, read_regular, refusal
from ..limits import Limits, alarm, enforced
from ..model.costs import close
from ..model.spec import load_spec
from ..options import check_flag, check_solve_options, check_timeout
from ..outputs.report import sizes

log = logging.getLogger(__name__)

SPEC_SUFFIXES = (".yaml", ".yml")
ROW_KEYS = ("name", "path", "status", "satisfiable", "cost", "prefix_cost",
            "suffix_cost", "lower_bound", "gap", "alpha", "engine", "pruned",
            "optimal_over",
            "nba_states", "product_states", "reachable_states", "seconds",
            "expect", "expect_met", "exit_code", "error", "explanation",
            "settings")
STATUSES = {"ok": (0, 1), "resource limit": (3,), "error": (1, 2)}
"""Each row status with the exit codes it goes with."""
POLL_SECONDS = 0.25
BACKSTOP_GRACE = 10.0
HARD_LIMIT = "resource limit reached: hard time limit (worker alarm)"
CONNECT_SECONDS = 5.0
"""How long to try to reach a dask scheduler before giving up."""


# --- spec discovery ----------------------------------------------------------


def expand_paths(paths: Iterable[str | os.PathLike]) -> list[str]:
    """Spec files named by ``paths``: files as given, directories expanded to
    their ``*.yaml`` / ``*.yml`` regular files (sorted, not recursive); an
    entry of a directory that is not one (a FIFO, a directory, a symbolic link
    loop, a dangling link) is skipped with a warning naming it. Duplicates
    (same resolved path) are kept once, first occurrence first. A path named
    itself is kept whatever it is, so its job reports it as bad input."""
    out: list[str] = []
    seen: set[str] = set()
    for p in paths:
        p = Path(p)
        found = _specs_in(p) if _is_dir(p) else [p]
        for f in found:
            key = resolved(f)
            if key not in seen:
                seen.add(key)
                out.append(str(f))
    return out


def _is_dir(p: Path) -> bool:
    try:
        return p.is_dir()
    except OSError:  # a symbolic link loop, on some Pythons
        return False


def _specs_in(folder: Path) -> list[Path]:
    """The spec files of ``folder``; the entries with a spec's suffix that are
    not regular files are logged as skipped, one warning each."""
    out = []
    for c in sorted(folder.iterdir()):
        if c.suffix not in SPEC_SUFFIXES:
            continue
        try:
            why = not_regular(os.stat(c).st_mode, "spec")
        except OSError as err:
            why = refusal(c, err, "spec")
        if why is None:
            out.append(c)
        else:
            log.warning("skipped %s: %s", c, why)
    return out


def resolved(path: str | os.PathLike) -> str:
    """The key a spec is known by in an output file: its resolved path (the
    absolute path where it cannot be resolved: a symbolic link loop)."""
    try:
        return str(Path(path).resolve())
    except (OSError, RuntimeError):
        return os.path.abspath(path)


# --- one job -----------------------------------------------------------------


def check_spec(path: str, engine: str | None = None, prune: bool = True,
               timeout: float | None = None, explain: bool = True,
               solve_options: dict | None = None) -> dict:
    """Load, solve and judge one spec; always returns a row, never raises."""
    started = time.monotonic()
    row = _empty_row(path)
    try:
        engine, prune, timeout, explain, solve_options = checked_settings(
            engine, prune, timeout, explain, solve_options)
    except Exception as exc:  # a refused option: a row with exit code 2
        _fail_row(row, exc)
        return row
    row["settings"] = job_settings(engine, prune, timeout, explain, solve_options)
    options = dict(solve_options or {})
    try:
        with _hard_deadline(timeout), \
                _job_limits(timeout, options.get("max_memory"), started) as limits:
            _fill_row(row, path, engine, prune, timeout, explain, options,
                      started, limits)
    except Exception as exc:  # a job returns a row, whatever went wrong
        _fail_row(row, exc)
    row["seconds"] = round(time.monotonic() - started, 6)
    return row


def checked_settings(engine: str | None, prune, timeout, explain,
                     solve_options: dict | None) -> tuple:
    """The job's options checked as ``ltlsym.solve`` checks them
    (:mod:`ltlsym.options`, ``OptionError``) and in normal form (``max_memory``
    in bytes, ``timeout=inf`` as ``None``), so that rows record one form."""
    if engine is not None:
        engine_module(engine)
    options = check_solve_options(dict(solve_options or {}))
    return (engine, check_flag(prune, "prune"), check_timeout(timeout),
            check_flag(explain, "explain"), options)


def job_settings(engine: str | None, prune: bool, timeout: float | None,
                 explain: bool, solve_options: dict | None) -> dict:
    """What a row's answer depends on besides the spec: the engine, pruning,
    the limits, the explanation and every solve option (``alpha`` only when it
    overrides the spec's), as plain JSON. ``--resume`` reuses a row only when
    its settings are these."""
    out = {"engine": engine or DEFAULT_ENGINE, "prune": bool(prune),
           "timeout": _num(timeout), "explain": bool(explain)}
    out.update((k, _num(v)) for k, v in sorted((solve_options or {}).items()))
    return json.loads(json.dumps(out))


@contextlib.contextmanager
def _job_limits(timeout: float | None, max_memory: int | None, started: float):
    """The job's limits, counted from its start, for every phase (loading
    too, as ``ltlsym plan`` has them); enforced (:func:`ltlsym.limits.enforced`:
    a data limit, an alarm) where the job runs in a main thread, as in this
    process or a pool worker."""
    limits = Limits(timeout, max_memory, started=started)
    if threading.current_thread() is not threading.main_thread():
        yield limits
        return
    with enforced(limits):
        yield limits


def _fill_row(row, path, engine, prune, timeout, explain, options, started,
              limits=None):
    engine = engine or DEFAULT_ENGINE
    row.update(engine=engine, pruned=bool(prune))
    problem = load_spec(path, limits=limits)
    row["name"] = problem.name
    if problem.expect is not None:
        row["expect"] = {"satisfiable": problem.expect.satisfiable,
                         "cost": _num(problem.expect.cost)}
    result = solve(problem, engine=engine, prune=prune, timeout=timeout, **options)
    row.update(result_fields(result))
    if result.status != "ok":
        row.update(exit_code=3, error=result.message or result.status)
        return
    note = None
    if result.satisfiable is False and explain:
        left = None if timeout is None else timeout - (time.monotonic() - started)
        row["explanation"], note = _explanation(problem, engine, prune, left)
    row["expect_met"] = expect_met(problem.expect, result)
    row["exit_code"] = exit_code(problem.expect, result)
    if row["exit_code"] == 1:
        row["error"] = _miss_message(problem.expect, result)
        if row["error"] == "no plan exists":
            row["error"] = f"no plan exists ({sizes(row)} searched)"
    if note:
        row["error"] = f"{row['error']}; {note}" if row["error"] else note


def _explanation(problem, engine, pruned, seconds_left):
    """``(conjunct texts or None, note or None)`` for a "no plan" result."""
    if seconds_left is not None and seconds_left <= 0:
        return None, "no explanation: time limit reached"
    try:
        found = explain_unsat(problem, engine=engine, timeout=seconds_left,
                              check_whole=pruned)
    except ResourceLimit:
        return None, "no explanation: time limit reached"
    except Exception as exc:  # the answer stands even if explaining it fails
        return None, f"no explanation: {type(exc).__name__}: {exc}"
    if found is None:
        return None, "no plan on the pruned model, but the full model has one"
    return list(found), None


def result_fields(result) -> dict:
    """The row fields that come from a :class:`~ltlsym.plan.Result`."""
    stats = result.stats or {}
    return {"status": result.status, "satisfiable": result.satisfiable,
            "cost": _num(result.cost), "prefix_cost": _num(result.prefix_cost),
            "suffix_cost": _num(result.suffix_cost),
            "lower_bound": _num(result.lower_bound), "gap": _num(result.gap),
            "alpha": _num(result.alpha), "engine": result.engine,
            "pruned": result.pruned,
            "optimal_over": result.optimal_over,
            "nba_states": stats.get("nba_states"),
            "product_states": stats.get("product_states"),
            "reachable_states": stats.get("reachable_states"),
            "explanation": (None if result.explanation is None
                            else list(result.explanation))}


def expect_met(expect, result) -> bool | None:
    """Whether ``result`` meets ``expect`` (``None`` when nothing is expected)."""
    if expect is None or (expect.satisfiable is None and expect.cost is None):
        return None
    if expect.satisfiable is not None and result.satisfiable != expect.satisfiable:
        return False
    if expect.cost is not None:
        return result.cost is not None and close(result.cost, expect.cost)
    return True


def exit_code(expect, result) -> int:
    """0 solved as expected, 1 no plan exists or an ``expect`` was missed."""
    met = expect_met(expect, result)
    if met is None:
        return 0 if result.satisfiable else 1
    return 0 if met else 1


def _miss_message(expect, result) -> str:
    if expect_met(expect, result) is None:
        return "no plan exists"
    want = []
    if expect.satisfiable is not None:
        want.append("satisfiable" if expect.satisfiable else "unsatisfiable")
    if expect.cost is not None:
        want.append(f"cost {_num(expect.cost)}")
    got = (f"cost {_num(result.cost)}" if result.satisfiable
           else "unsatisfiable")
    return f"expected {', '.join(want)}; got {got}"


def _empty_row(path: str) -> dict:
    row = dict.fromkeys(ROW_KEYS)
    row.update(name=Path(path).stem, path=resolved(path), status="error",
               exit_code=2)
    return row


def _fail_row(row: dict, exc: Exception) -> None:
    """A row for a job that raised: the error's exit code and one message."""
    message = str(exc)
    if isinstance(exc, ResourceLimit):
        row.update(status="resource limit", exit_code=3)
    elif isinstance(exc, MemoryError):
        row.update(status="resource limit", exit_code=3)
        message = "resource limit reached: out of memory"
    elif isinstance(exc, LtlsymError):
        row.update(status="error", exit_code=exc.exit_code)
    elif isinstance(exc, RecursionError):
        row.update(status="error", exit_code=2)
        message = "input too deeply nested (Python's recursion limit)"
    elif isinstance(exc, OSError):
        row.update(status="error", exit_code=2)
    else:
        row.update(status="error", exit_code=1)
        message = f"internal error: {type(exc).__name__}: {clip(str(exc), 400)}"
    row["error"] = message


def _hard_deadline(timeout: float | None):
    """Backstop for ``timeout``: :func:`ltlsym.limits.alarm` at ``2 * timeout
    + 1`` s raises :class:`ResourceLimit` in Python code that does not call
    ``limits.check()`` (a long translation, say)."""
    return alarm(Limits(timeout), grace=0.0 if timeout is None else timeout + 1,
                 message=HARD_LIMIT)


# --- the output file ---------------------------------------------------------


def read_rows(path: str | os.PathLike) -> list[dict]:
    """The complete rows of a JSON-lines output file; a trailing partial line
    (no newline, or not valid JSON) is ignored."""
    data = _output_bytes(path)
    rows = []
    for line in data.split(b"\n")[:-1]:  # the last piece has no newline
        try:
            row = json.loads(line)
        except ValueError:
            continue
        if isinstance(row, dict):
            rows.append(row)
    return rows


def resume_rows(path: str | os.PathLike, settings: dict,
                specs: Iterable[str] = ()) -> dict[str, dict]:
    """The rows of ``path`` that ``--resume`` may reuse, by resolved spec path.

    Refuses (:class:`~ltlsym.errors.InputError`, naming the file and line) a
    complete line that is not a row of ``ltlsym check`` (``exit_code: 99``, a
    missing key, not JSON), and a row for one of ``specs`` made with other
    settings than ``settings`` (see :func:`job_settings`). A torn last line
    (no newline) is left to :class:`RowWriter` to cut off."""
    data = _output_bytes(path)
    wanted = {resolved(p) for p in specs}
    rows: dict[str, dict] = {}
    for n, line in enumerate(data.split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        row, problem = _parse_row(line)
        if problem is None and row["path"] in wanted:
            problem = _settings_differ(row["settings"], settings)
        if problem is not None:
            raise InputError(f"--resume: {path}: line {n}: {problem}; not resuming "
                             "(run with the same settings, delete the line, or "
                             "use another --output)")
        rows[row["path"]] = row
    return rows


def _output_bytes(path: str | os.PathLike) -> bytes:
    """The bytes of an output file (none when it does not exist yet); refused
    (:class:`~ltlsym.files.UnreadableFile`, exit 2) when it is not a regular
    file."""
    try:
        return read_regular(path, "rows")
    except UnreadableFile as err:
        if err.reason == "no such file":
            return b""
        raise


def _parse_row(line: bytes) -> tuple[Any, str | None]:
    """``(row, None)`` for a well-formed row, else ``(None, what is wrong)``."""
    try:
        row = json.loads(line, parse_constant=_no_constant)
    except ValueError as exc:
        return None, ("not JSON" if not isinstance(exc, _NotJson)
                      else f"not JSON ({exc})")
    if not isinstance(row, dict):
        return None, "not a JSON object"
    problem = row_problem(row)
    return (None, problem) if problem else (row, None)


class _NotJson(ValueError):
    pass


def _no_constant(name: str):
    raise _NotJson(f"{name} is not a JSON number")


COST_KEYS = ("cost", "prefix_cost", "suffix_cost", "alpha")
COUNT_KEYS = ("nba_states", "product_states", "reachable_states")


def row_problem(row: dict) -> str | None:
    """What makes ``row`` no row of ``ltlsym check`` (``None`` when it is one):
    a key missing, a value of the wrong kind, a number that is not finite, or
    fields that contradict each other (no plan with a cost, a negative cost,
    ``cost != prefix_cost + alpha * suffix_cost``, an ``expect_met`` or an
    exit code that its own ``expect`` and answer do not give). ``--resume``
    refuses such a row and the runner never writes one."""
    missing = [k for k in ROW_KEYS if k not in row]
    if missing:
        return f"not a row of ltlsym check (no {', '.join(missing)})"
    code = row["exit_code"]
    if type(code) is not int or code not in (0, 1, 2, 3):
        return f"exit_code {_shown(code)} is not 0, 1, 2 or 3"
    if code not in STATUSES.get(row["status"], ()):
        return f"status {_shown(row['status'])} does not go with exit_code {code}"
    if not isinstance(row["path"], str):
        return f"path {_shown(row['path'])} is not text"
    if not isinstance(row["settings"], dict):
        return f"settings {_shown(row['settings'])} is not an object"
    if row["satisfiable"] not in (True, False, None) or \
            type(row["satisfiable"]) not in (bool, type(None)):
        return f"satisfiable {_shown(row['satisfiable'])} is not true, false or null"
    return _numbers_problem(row) or _answer_problem(row) or _expect_problem(row)


def _numbers_problem(row: dict) -> str | None:
    """Costs, counts and seconds: null or finite numbers, none negative."""
    for key in (*COST_KEYS, *COUNT_KEYS, "seconds"):
        v = row[key]
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return f"{key} {_shown(v)} is not a number"
        if isinstance(v, float) and not math.isfinite(v):
            return f"{key} {_shown(v)} is not a finite number"
        if v < 0:
            return f"{key} {_shown(v)} is negative"
        if key in COUNT_KEYS and not isinstance(v, int):
            return f"{key} {_shown(v)} is not a whole number"
    return None


def _answer_problem(row: dict) -> str | None:
    """The answer and its costs agree: a cost exactly for a plan, and
    ``cost == prefix_cost + alpha * suffix_cost``."""
    costs = [row[k] for k in ("cost", "prefix_cost", "suffix_cost")]
    if row["satisfiable"] is not True:
        if any(c is not None for c in costs):
            what = "unsatisfiable" if row["satisfiable"] is False else "undecided"
            return f"an {what} spec with a cost"
        if row["status"] == "ok" and row["satisfiable"] is None:
            return "status 'ok' without an answer (satisfiable null)"
        return None
    if any(c is None for c in costs) or row["alpha"] is None:
        return "a plan without its costs (cost, prefix_cost, suffix_cost, alpha)"
    cost, prefix, suffix = costs
    total = prefix + row["alpha"] * suffix
    if not close(cost, total):
        return (f"cost {_shown(cost)} is not prefix_cost + alpha * suffix_cost "
                f"= {_shown(total)}")
    return None


def _expect_problem(row: dict) -> str | None:
    """``expect``, ``expect_met`` and the exit code of a solved row agree."""
    expect = row["expect"]
    if expect is not None:
        if not isinstance(expect, dict) or set(expect) - {"satisfiable", "cost"}:
            return f"expect {_shown(expect)} is not an expectation"
        sat, cost = expect.get("satisfiable"), expect.get("cost")
        if type(sat) not in (bool, type(None)):
            return f"expect.satisfiable {_shown(sat)} is not true, false or null"
        if cost is not None and (isinstance(cost, bool) or not isinstance(
                cost, (int, float)) or not math.isfinite(cost) or cost < 0):
            return f"expect.cost {_shown(cost)} is not a finite number >= 0"
    met = row["expect_met"]
    if type(met) not in (bool, type(None)):
        return f"expect_met {_shown(met)} is not true, false or null"
    if row["status"] != "ok":
        return None if met is None else (f"expect_met {_shown(met)} on a spec "
                                         "that was not solved")
    answer = SimpleNamespace(satisfiable=row["satisfiable"], cost=row["cost"])
    want = None if expect is None else SimpleNamespace(
        satisfiable=expect.get("satisfiable"), cost=expect.get("cost"))
    if met != expect_met(want, answer):
        return (f"expect_met {_shown(met)} but the row's answer gives "
                f"{_shown(expect_met(want, answer))}")
    if row["exit_code"] != exit_code(want, answer):
        return (f"exit_code {row['exit_code']} but the row's answer gives "
                f"{exit_code(want, answer)}")
    return None


def _shown(value) -> str:
    """A row's value in a message, short."""
    return clip(repr(value), 60)


def sound_row(row: dict, settings: dict | None = None) -> dict:
    """``row`` when :func:`row_problem` finds nothing wrong with it, else an
    internal-error row for its spec (exit code 1) that says what was wrong:
    a result file never holds a row that contradicts itself."""
    problem = row_problem(row) if isinstance(row, dict) else "not a mapping"
    if problem is None:
        return row
    path = row.get("path") if isinstance(row, dict) else None
    out = _empty_row(path if isinstance(path, str) else "?")
    kept = row.get("settings") if isinstance(row, dict) else None
    out["settings"] = kept if isinstance(kept, dict) else dict(settings or {})
    out.update(exit_code=1, error=f"internal error: a row not written: {problem}")
    return out


def _settings_differ(old: dict, new: dict) -> str | None:
    """``spec made with alpha 3; this run: alpha 1`` or ``None`` when equal."""
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    if not keys:
        return None

    def show(d: dict) -> str:
        return ", ".join(f"{k} {json.dumps(d.get(k))}" for k in keys)

    return f"made with {show(old)}; this run has {show(new)}"


class RowWriter:
    """Appends rows to a JSON-lines file (strict JSON: ``NaN`` and ``inf`` are
    refused with ``ValueError``), one ``os.write`` per complete line on
    an ``O_APPEND`` descriptor, then ``fsync``: a crash leaves whole lines. A
    write that fails (a full disk) is undone: the file is cut back to its last
    complete line and the ``OSError`` (naming the file) goes on up."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.fd: int | None = os.open(self.path,
                                      os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        _drop_partial_tail(self.fd)

    def write(self, row: dict) -> None:
        assert self.fd is not None, "write after close"
        data = (json.dumps(row, allow_nan=False) + "\n").encode()  # JSON only
        size = os.fstat(self.fd).st_size
        try:
            view = memoryview(data)
            while view:  # a short write is followed by one that says why
                written = os.write(self.fd, view)
                if written <= 0:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                view = view[written:]
            os.fsync(self.fd)
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(self.fd, size)
            raise OSError(exc.errno, exc.strerror or str(exc), str(self.path)) \
                from exc

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _drop_partial_tail(fd: int) -> None:
    """Cut a torn last line (bytes after the last newline) off the file, so the
    next line starts on a line of its own."""
    size = os.fstat(fd).st_size
    if size == 0:
        return
    block = 1 << 16
    pos = size
    while pos > 0:
        start = max(0, pos - block)
        chunk = os.pread(fd, pos - start, start)
        nl = chunk.rfind(b"\n")
        if nl >= 0:
            end = start + nl + 1
            if end != size:
                os.ftruncate(fd, end)
            return
        pos = start
    os.ftruncate(fd, 0)


# --- progress ----------------------------------------------------------------


class Progress:
    """Done / running / failed counts and elapsed time on ``stream``.

    ``live`` (default: ``stream.isatty()``) redraws one line with carriage
    returns; otherwise one plain line per finished spec.
    """

    def __init__(self, stream=None, live: bool | None = None):
        self.stream = sys.stderr if stream is None else stream
        self.live = _isatty(self.stream) if live is None else live
        self.total = self.done = self.failed = self.running = self.skipped = 0
        self.started = time.monotonic()
        self._width = 0

    def start(self, total: int, skipped: int = 0) -> None:
        self.total, self.skipped = total, skipped
        self.started = time.monotonic()
        if skipped and not self.live:
            self._line(f"resume: {skipped} of {total} specs already done")
        self.refresh()

    def update(self, running: int) -> None:
        if running != self.running:
            self.running = running
            self.refresh()
        elif self.live:
            self.refresh()

    def finished(self, row: dict, running: int) -> None:
        self.done += 1
        self.failed += row.get("exit_code", 0) != 0
        self.running = running
        if not self.live:
            n = self.done + self.skipped
            self._line(f"[{n}/{self.total}] {row.get('name')}: "
                       f"{_verdict(row)} ({_fmt_num(row.get('seconds'))} s)")
        self.refresh()

    def refresh(self) -> None:
        if not self.live:
            return
        text = (f"{self.done + self.skipped}/{self.total} done, "
                f"{self.running} running, {self.failed} failed, "
                f"{_clock(time.monotonic() - self.started)}")
        pad = max(0, self._width - len(text))
        self._width = len(text)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()

    def close(self) -> None:
        if self.live:
            self.refresh()
            self.stream.write("\n")
            self.stream.flush()

    def _line(self, text: str) -> None:
        self.stream.write(text + "\n")
        self.stream.flush()


def _isatty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _clock(seconds: float) -> str:
    m, s = divmod(int(seconds), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


# --- the runner --------------------------------------------------------------


def run_batch(paths: Iterable[str | os.PathLike], executor: Executor | None = None,
              *, timeout: float | None = None, engine: str | None = None,
              prune: bool = True, explain: bool = True,
              output: str | os.PathLike | None = None, resume: bool = False,
              progress: Progress | None = None,
              on_row: Callable[[dict], None] | None = None,
              **solve_options) -> list[dict]:
    """Check every spec of ``paths`` (directories expand to their specs).

    ``executor``: any ``concurrent.futures.Executor`` (a process pool, a dask
    ``Client.get_executor()``); ``None`` runs the jobs here, one after the
    other. Each finished row is appended to ``output`` at once; with
    ``resume`` the specs already there are not run again and their rows are
    returned as read (refused, :class:`~ltlsym.errors.InputError`, when a row
    is malformed or was made with other settings: :func:`resume_rows`). Rows
    come back in the order of ``paths``. The options are checked first, as
    ``ltlsym.solve`` checks them (``OptionError``). A row that would say
    something impossible (:func:`row_problem`: a bug) is never written; an
    internal-error row saying why takes its place.
    """
    args = checked_settings(engine, prune, timeout, explain, solve_options)
    timeout = args[2]
    specs = expand_paths(paths)
    settings = job_settings(*args)
    previous = (resume_rows(output, settings, specs)
                if resume and output is not None else {})
    todo = [p for p in specs if resolved(p) not in previous]
    if previous:
        log.info("resume: %d of %d specs already in %s", len(specs) - len(todo),
                 len(specs), output)
    progress = progress or _NullProgress()
    progress.start(len(specs), len(specs) - len(todo))
    writer = RowWriter(output) if output is not None else None
    rows: dict[str, dict] = {}

    def finish(row: dict, running: int) -> None:
        if isinstance(row, dict) and row.get("settings") is None:
            row["settings"] = settings  # a lost or abandoned job's row
        row = sound_row(row, settings)
        rows[row["path"]] = row
        log.info("check: %s: exit %s, %.3f s", row.get("name"), row.get("exit_code"),
                 row.get("seconds") or 0.0)
        if writer is not None:
            writer.write(row)
        if on_row is not None:
            on_row(row)
        progress.finished(row, running)

    try:
        if executor is None:
            for p in todo:
                progress.update(1)
                finish(check_spec(p, *args), 0)
        else:
            _run_on(executor, todo, args, timeout, finish, progress)
    finally:
        progress.close()
        if writer is not None:
            writer.close()
    return [rows.get(resolved(p)) or previous[resolved(p)] for p in specs]


def _run_on(executor: Executor, todo: Sequence[str], args: tuple,
            timeout: float | None, finish, progress) -> None:
    """Submit every job to ``executor`` and collect rows as they finish.

    Backstop: a future seen running for longer than ``2 * timeout + 10`` s is
    abandoned with an exit-3 row (its worker may still be busy)."""
    futures: dict[Future, str] = {}
    try:
        for p in todo:
            futures[executor.submit(check_spec, p, *args)] = p
        pending = set(futures)
        seen_running: dict[Future, float] = {}
        limit = None if timeout is None else 2 * timeout + BACKSTOP_GRACE
        capacity = _capacity(executor)
        while pending:
            done, pending = wait(pending, timeout=POLL_SECONDS,
                                 return_when=FIRST_COMPLETED)
            now = time.monotonic()
            for f in pending:
                if f not in seen_running and f.running():
                    seen_running[f] = now
            overdue = {f for f in pending if limit is not None
                       and f in seen_running and now - seen_running[f] > limit}
            pending -= overdue
            running = (min(len(pending), capacity) if capacity
                       else sum(f.running() for f in pending))
            for f in done:
                finish(_row_of(f, futures[f]), running)
            for f in overdue:
                f.cancel()
                finish(_abandoned_row(futures[f], limit or 0.0), running)
            progress.update(running)
    except BaseException:
        for f in futures:
            f.cancel()
        raise


def _capacity(executor: Executor) -> int | None:
    """How many jobs ``executor`` runs at once, when it says (process and
    thread pools, dask clients); ``None`` otherwise."""
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    client: Any = getattr(executor, "_client", None)
    try:
        return sum(client.nthreads().values()) or None
    except Exception:  # not a dask client, or it cannot answer now
        return None


def _row_of(future: Future, path: str) -> dict:
    """The row a finished future holds, or an error row when it carries none
    (a worker that died, a cancelled task)."""
    try:
        row = future.result()
    except BaseException as exc:  # noqa: B036 - the batch goes on
        row = _empty_row(path)
        row.update(status="resource limit", exit_code=3,
                   error=f"worker lost: {type(exc).__name__}: {exc}".rstrip(": "))
        return row
    if not isinstance(row, dict):
        row = _empty_row(path)
        row.update(exit_code=1, error=f"internal error: job returned {row!r}")
    return row


def _abandoned_row(path: str, limit: float) -> dict:
    row = _empty_row(path)
    row.update(status="resource limit", exit_code=3,
               error=f"resource limit reached: no answer within {limit:g} s "
                     "(worker abandoned)")
    return row


class _NullProgress(Progress):
    def __init__(self):
        super().__init__(stream=None, live=False)

    def _line(self, text: str) -> None:
        pass


def worker_count(jobs: int, specs: int, cpus: int | None = None) -> int:
    """``--jobs`` capped at the number of specs and at ``cpus`` (at least 1):
    a batch of 8 specs never starts 1000 workers."""
    if jobs < 1:
        raise ValueError(f"--jobs must be at least 1, not {jobs}")
    return max(1, min(jobs, specs, jobs if cpus is None else cpus))


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity mask, as ``taskset`` and
    containers set it), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not Linux
        return os.cpu_count() or 1


PR_SET_PDEATHSIG = 1


def _worker_init(parent: int, log_level: int) -> None:
    """Set up one pool worker: it dies with the batch's process (Linux
    ``PR_SET_PDEATHSIG``: the kernel sends SIGKILL when the parent dies, even by
    SIGKILL), leaves Ctrl-C to the parent (which stops the pool), dies on
    SIGTERM whatever handler the parent had when it forked, and logs like the
    parent (``-v``)."""
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # the parent died before prctl took hold
        os._exit(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if log_level and log_level < logging.WARNING:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter(
            f"%(relativeCreated)8.0f ms [worker {os.getpid()}] %(name)s: %(message)s"))
        logger = logging.getLogger("ltlsym")
        logger.handlers[:] = [handler]
        logger.setLevel(log_level)
        logger.propagate = False


class executor_for:
    """The executor ``--jobs`` / ``--scheduler`` ask for, as a context manager.

    ``scheduler``: ``"local"`` starts a ``dask.distributed.LocalCluster`` on
    loopback (``jobs`` workers when above 1, else one per CPU), any other
    value is a scheduler address (``tcp://HOST:PORT``, tried for
    ``CONNECT_SECONDS``); both need the ``dask`` extra. Otherwise ``jobs > 1``
    gives a process pool and ``jobs <= 1`` ``None`` (in-process, serial). Pool
    workers die with this process (:func:`_worker_init`); on leaving, those
    still busy (abandoned specs, an interrupt) are terminated. ``log_level``:
    the workers log at this level to stderr (``-v``).
    """

    def __init__(self, jobs: int | None = None, scheduler: str | None = None,
                 log_level: int = logging.NOTSET):
        self.jobs, self.scheduler, self.log_level = jobs, scheduler, log_level
        self.pool: Any = None
        self.client: Any = None
        self.cluster: Any = None

    def __enter__(self) -> Executor | None:
        if self.scheduler:
            return self._dask()
        if self.jobs and self.jobs > 1:
            # fork: the worker's parent is this process, as PR_SET_PDEATHSIG needs
            method = "fork" if sys.platform == "linux" else None
            self.pool = ProcessPoolExecutor(
                self.jobs, mp_context=multiprocessing.get_context(method),
                initializer=_worker_init, initargs=(os.getpid(), self.log_level))
            return self.pool
        return None

    def _dask(self) -> Executor:
        try:
            import distributed
        except ImportError as exc:
            raise InputError("--scheduler needs dask.distributed: "
                             "pip install 'ltlsym[dask]'") from exc
        if self.scheduler == "local":
            self.cluster = distributed.LocalCluster(
                n_workers=self.jobs if self.jobs and self.jobs > 1
                else os.cpu_count() or 1, threads_per_worker=1,
                processes=True, host="127.0.0.1", dashboard_address=None,
                silence_logs=40)
            self.client = distributed.Client(self.cluster)
        else:
            try:
                with _quiet_logger("distributed"):
                    self.client = distributed.Client(self.scheduler,
                                                     timeout=CONNECT_SECONDS)
            except (OSError, ValueError, TimeoutError) as exc:
                raise InputError(f"--scheduler {self.scheduler}: cannot reach a "
                                 f"dask scheduler: {exc}") from None
        return self.client.get_executor(pure=False)

    def __exit__(self, *exc) -> Literal[False]:
        if self.pool is not None:
            _stop_pool(self.pool)
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


@contextlib.contextmanager
def _quiet_logger(name: str):
    """``name``'s log records below CRITICAL dropped for the block (dask logs
    every failed connection attempt)."""
    logger = logging.getLogger(name)
    old = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        logger.setLevel(old)


def _stop_pool(pool, grace: float = 1.0) -> None:
    """Shut a process pool down without waiting on a worker that is stuck:
    idle workers leave within ``grace`` seconds, busy ones are terminated
    (SIGTERM, then SIGKILL)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(grace)
        if p.is_alive():
            p.kill()
            p.join(grace)


def batch_exit_code(rows: Iterable[dict]) -> int:
    """The highest exit code among the rows (0 for an empty batch)."""
    return max((int(r.get("exit_code") or 0) for r in rows), default=0)


# --- printing ----------------------------------------------------------------


def format_rows(rows: Sequence[dict], fmt: str = "table") -> str:
    """Rows as a text table, a JSON array or JSON lines."""
    if fmt == "json":
        return json.dumps(list(rows), indent=2)
    if fmt == "jsonl":
        return "".join(json.dumps(r) + "\n" for r in rows).rstrip("\n")
    if fmt != "table":
        raise ValueError(f"unknown format {fmt!r} (table, json, jsonl)")
    return format_table(rows)


TABLE_COLUMNS = (("spec", "name"), ("sat", "satisfiable"), ("cost", "cost"),
                 ("engine", "engine"), ("product", "product_states"),
                 ("seconds", "seconds"), ("expect", "expect_met"),
                 ("exit", "exit_code"))


def format_table(rows: Sequence[dict]) -> str:
    """One row per spec; the error or explanation of a row on the lines below."""
    head = [h for h, _ in TABLE_COLUMNS]
    body = [[_cell(key, r) for _, key in TABLE_COLUMNS] for r in rows]
    widths = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    lines = [_join(head, widths), _join(["-" * w for w in widths], widths)]
    for r, cells in zip(rows, body, strict=True):
        lines.append(_join(cells, widths))
        lines.extend("    " + x for x in _notes(r))
    lines.append(_summary(rows))
    return "\n".join(lines)


def _join(cells: Sequence[str], widths: Sequence[int]) -> str:
    return "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()


def _cell(key: str, row: dict) -> str:
    v: Any = row.get(key)
    if key == "satisfiable":
        return {True: "yes", False: "no"}.get(v, "-")
    if key == "expect_met":
        return {True: "met", False: "MISSED"}.get(v, "-")
    if key == "engine" and v and row.get("pruned"):
        return f"{v}+prune"
    if key == "product_states" and row.get("reachable_states") is not None:
        return f"{row['reachable_states']}/{'-' if v is None else v}"
    if v is None:
        return "-"
    if key == "seconds":
        return f"{v:.2f}"
    return _fmt_num(v)


def _notes(row: dict) -> list[str]:
    out = []
    if row.get("error"):
        out.extend(str(row["error"]).splitlines())
    if row.get("explanation") is not None:
        parts = row["explanation"]
        out.append("unsatisfiable core: " + (" & ".join(f"({p})" for p in parts)
                   if parts else "true (the team has no infinite run)"))
    return out


def _summary(rows: Sequence[dict]) -> str:
    codes = [int(r.get("exit_code") or 0) for r in rows]
    ok = codes.count(0)
    return (f"{len(rows)} specs: {ok} ok, {codes.count(1)} no plan/missed, "
            f"{codes.count(2)} bad input, {codes.count(3)} resource limit")


def _verdict(row: dict) -> str:
    code = row.get("exit_code")
    if code == 0:
        sat = row.get("satisfiable")
        return f"ok (cost {_fmt_num(row.get('cost'))})" if sat else "ok (no plan)"
    if code == 1:
        return row.get("error") or "no plan exists"
    return (row.get("error") or "").splitlines()[0] if row.get("error") else "error"


def _fmt_num(v) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return str(int(v)) if v.is_integer() and abs(v) < 2**53 else f"{v:.4g}"
    return str(v)


def _num(x):
    """A whole float as an int (``27.0`` -> ``27``) where that is exact."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 2**53:
        return int(x)
    return x
