"""The ``ltlsym`` command: argument parsing and exit codes over the public API.

``ltlsym translate FORMULA``, ``ltlsym plan SPEC``, ``ltlsym check SPEC_OR_DIR...``.
Exit codes (docs/cli.md): 0 ok, 1 no plan or an ``expect`` missed, 2 bad input,
3 resource limit, 130 interrupted (143 terminated, 141 stdout closed); a batch
exits with the highest code among its specs. Every error is one line on stderr,
never a traceback (``-vv`` adds the traceback of an internal error).
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib.util
import logging
import os
import signal
import stat
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import NoReturn

from .. import __version__, api
from ..errors import (
    InputError,
    LtlsymError,
    OptionError,
    ResourceLimit,
    clip,
    clip_repr,
)
from ..files import file_kind
from ..limits import Limits, enforced, out_of_memory, parse_size  # noqa: F401
from ..options import (
    check_alpha,
    check_cost_resolution,
    check_jobs,
    check_max_memory,
    check_timeout,
)
from ..outputs import report

log = logging.getLogger(__name__)

ENGINE_CHOICES = tuple(api.ENGINES)
CHECK_TIMEOUT = 600.0
"""Default seconds per spec of ``ltlsym check`` (``--timeout inf`` lifts it)."""
EXIT_BROKEN_PIPE, EXIT_INTERRUPTED, EXIT_TERMINATED = 141, 130, 143
FULL_DISK = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


class CommandError(InputError):
    """A refused command line or output path; ``exit_code`` 2, or 3 for a full
    disk."""

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that batches stop their workers."""


# --- argument types ----------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line (exit 2), no usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: {clip(message, MAX_ERROR_LINE)} (see {self.prog} "
                  "--help)\n")


def seconds(text: str) -> float | None:
    """``--timeout``: seconds > 0; ``inf`` means no limit (``None``)."""
    return _checked(text, check_timeout, _number(text, "a number of seconds"))


def alpha(text: str) -> float:
    """``--alpha``: a finite number >= 0 (integers stay integers)."""
    value = _checked(text, check_alpha, _number(text, "a number"))
    return int(value) if float(value).is_integer() else value


def resolution(text: str) -> float | str:
    """``--cost-resolution``: ``auto``, ``exact`` or a grid step > 0."""
    if text in ("auto", "exact"):
        return text
    return _checked(text, check_cost_resolution,
                    _number(text, "auto, exact or a number"))


def memory(text: str) -> int:
    """``--max-memory``: a size as :func:`ltlsym.limits.parse_size` reads it."""
    return _checked(text, check_max_memory, text)


def jobs(text: str) -> int:
    """``--jobs``: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{_echo(text)}: not a whole number") \
            from None
    return _checked(text, check_jobs, value)


def file_name(text: str) -> str:
    """A file or directory argument: not empty (``--plot ''`` is no picture)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: needs a file name")
    return text


def _checked(text: str, check, value):
    """``check(value)`` (:mod:`ltlsym.options`), its refusal as argparse's, in
    the library's words."""
    try:
        return check(value)
    except OptionError as err:
        raise argparse.ArgumentTypeError(f"{_echo(text)}: {err.reason}") from None


def _echo(text: str) -> str:
    return clip_repr(text)


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{_echo(text)}: not {what}") from None


# --- the parser --------------------------------------------------------------


def version() -> str:
    """The installed distribution's version, else the package's own."""
    from importlib import metadata

    try:
        return metadata.version("ltlsym")
    except metadata.PackageNotFoundError:
        return __version__


class _Version(argparse.Action):
    """``--version``, looked up only when asked for (the package metadata
    takes a fifth of a second to read)."""

    def __call__(self, parser, namespace, values, option_string=None) -> NoReturn:
        print(f"ltlsym {version()}")
        raise SystemExit(0)


def _parser() -> argparse.ArgumentParser:
    common = _Parser(add_help=False)  # -v before or after the command
    common.add_argument("--verbose", "-v", action="count", default=argparse.SUPPRESS,
                        help="log each phase with its seconds on stderr (-vv: more)")
    top = _Parser(prog="ltlsym", parents=[common], description="LTL model "
                  "checking and optimal planning for teams of mobile robots")
    top.add_argument("--version", action=_Version, nargs=0,
                     help="print ltlsym's version and exit")
    sub = top.add_subparsers(dest="command", required=True)

    tr = sub.add_parser("translate", parents=[common],
                        help="LTL formula -> Büchi automaton")
    tr.add_argument("formula")
    fmt = tr.add_mutually_exclusive_group()
    fmt.add_argument("--hoa", dest="format", action="store_const", const="hoa",
                     help="HOA v1 (the default)")
    fmt.add_argument("--dot", dest="format", action="store_const", const="dot")
    fmt.add_argument("--stats", dest="format", action="store_const", const="stats",
                     help="states, edges, accepting states and time")

    pl = sub.add_parser("plan", parents=[common], help="the optimal plan of one spec")
    pl.add_argument("spec", type=file_name)
    _solve_options(pl, default_timeout=None)
    pl.add_argument("--json", action="store_true", help="the plan JSON")
    pl.add_argument("--plot", metavar="FILE", type=file_name,
                    help="draw the plan (png, svg or pdf; needs the plot extra)")
    pl.add_argument("--animate", metavar="FILE.gif", type=file_name,
                    help="a GIF of the prefix and two turns of the suffix")
    pl.add_argument("--waypoints", metavar="FILE.yaml", type=file_name,
                    help="write each robot's poses in the map frame (map "
                    "workspaces; docs/maps.md)")
    pl.add_argument("--compare-full", action="store_true",
                    help="also solve the full model and report pruning's "
                    "optimality gap")

    ck = sub.add_parser("check", parents=[common],
                        help="solve specs and compare with their expect")
    ck.add_argument("specs", nargs="+", metavar="SPEC_OR_DIR", type=file_name)
    _solve_options(ck, default_timeout=CHECK_TIMEOUT)
    ck.add_argument("--jobs", "-j", type=jobs, default=1, metavar="N",
                    help="solve in N worker processes (default 1: in this "
                    "process; never more than there are specs or CPUs)")
    ck.add_argument("--scheduler", metavar="ADDRESS",
                    help="run on a dask.distributed cluster: tcp://HOST:PORT, or "
                    "'local' for a local cluster of --jobs workers (dask extra)")
    ck.add_argument("--format", choices=("table", "json", "jsonl"), default="table",
                    help="what to print on stdout (default: table)")
    ck.add_argument("--output", "-o", metavar="FILE.jsonl", type=file_name,
                    help="append one JSON line per finished spec")
    ck.add_argument("--resume", action="store_true",
                    help="skip the specs already in --output (same settings only)")
    ck.add_argument("--quiet", "-q", action="store_true",
                    help="no progress display on stderr")
    return top


def _solve_options(p: argparse.ArgumentParser, default_timeout) -> None:
    p.add_argument("--engine", choices=ENGINE_CHOICES, default=api.DEFAULT_ENGINE)
    p.add_argument("--alpha", type=alpha, default=None,
                   help="suffix weight, finite and >= 0 (default: the spec's alpha)")
    p.add_argument("--no-prune", dest="prune", action="store_false",
                   help="search the full wTSs (exact optimum of the full model)")
    default = "none" if default_timeout is None else f"{default_timeout:g}"
    p.add_argument("--timeout", type=seconds, default=default_timeout, metavar="S",
                   help=f"seconds per spec, > 0; inf: no limit (default {default})")
    p.add_argument("--max-memory", type=memory, default=None, metavar="SIZE",
                   help="memory cap per spec (resident set; e.g. 512M, 2G, 200MB)")
    p.add_argument("--backend", choices=("cudd", "autoref"), default=None,
                   help="BDD backend of the symbolic engine (default: cudd if present)")
    p.add_argument("--reorder", action="store_true",
                   help="dynamic BDD reordering (symbolic engine; default off)")
    p.add_argument("--cost-resolution", type=resolution, default="auto",
                   metavar="auto|exact|STEP",
                   help="real-valued costs in the symbolic engine: on refined cost "
                        "grids with a proven bound (auto, the default), as they are "
                        "(exact), or on one grid of this step")
    p.add_argument("--no-explain", dest="explain", action="store_false",
                   help="do not look for the conjuncts that make a spec unsatisfiable")


def _engine_options(args) -> dict:
    """``--max-memory``, ``--backend``, ``--reorder`` as solve options."""
    out: dict = {}
    if args.max_memory is not None:
        out["max_memory"] = args.max_memory
    if args.backend is not None:
        out["backend"] = args.backend
    if args.reorder:
        out["reorder"] = True
    if args.cost_resolution != "auto":
        out["cost_resolution"] = args.cost_resolution
    return out


# --- output paths --------------------------------------------------------------


def output_error(flag: str, path: str, err: OSError) -> CommandError:
    """One line for an output file that cannot be written; 3 for a full disk."""
    code = 3 if err.errno in FULL_DISK else 2
    reason = err.strerror or str(err)
    return CommandError(f"{flag} {path}: cannot write: {reason}", code)


def check_writable(path: str, flag: str, *, replace: bool) -> None:
    """Refuse ``path`` before anything runs when it cannot be written: a missing
    directory, a directory, a read-only file or file system. ``replace``: the
    file will be written beside and renamed over (pictures), so the directory
    must take a new file; otherwise it is opened to append (``--output``).
    A FIFO, a device or a socket is refused too: opening one may block, and
    renaming over it would replace it."""
    p = Path(path)
    try:
        if p.is_dir():
            raise IsADirectoryError(errno.EISDIR, "is a directory", path)
        if os.path.lexists(p):
            mode = os.stat(p).st_mode
            if not stat.S_ISREG(mode):
                raise CommandError(f"{flag} {path}: cannot write: it is "
                                   f"{file_kind(mode)}, not a regular file")
        if not p.parent.is_dir():
            raise FileNotFoundError(errno.ENOENT, f"no directory {p.parent}", path)
        if replace:
            fd, probe = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.")
            os.close(fd)
            os.unlink(probe)
            if p.exists() and not os.access(p, os.W_OK):
                raise PermissionError(errno.EACCES, "permission denied", path)
        else:
            existed = p.exists()
            os.close(os.open(p, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644))
            if not existed:
                p.unlink()
    except OSError as err:
        raise output_error(flag, path, err) from None


@contextlib.contextmanager
def atomic_path(path: str) -> Iterator[str]:
    """A temporary name beside ``path`` (same suffix) to write to; renamed over
    ``path`` when the block succeeds, removed when it fails."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.stem}.", suffix=p.suffix)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _check_pictures(args) -> None:
    """``--plot`` / ``--animate`` refused before solving when they cannot be
    drawn or written."""
    if not (args.plot or args.animate):
        return
    if importlib.util.find_spec("matplotlib") is None:
        raise InputError("plan pictures need matplotlib: pip install 'ltlsym[plot]'")
    from ..outputs import viz

    viz.preload()
    if args.plot:
        from matplotlib.backend_bases import FigureCanvasBase

        check_writable(args.plot, "--plot", replace=True)
        kinds = FigureCanvasBase.get_supported_filetypes()
        kind = Path(args.plot).suffix.lstrip(".").lower()
        if kind not in kinds:
            raise InputError(f"--plot {args.plot}: unknown picture format "
                             f"{kind or '(no suffix)'!r} (e.g. png, svg, pdf)")
    if args.animate:
        check_writable(args.animate, "--animate", replace=True)
        if Path(args.animate).suffix.lower() != ".gif":
            raise InputError(f"--animate {args.animate}: needs a .gif file name")


# --- the commands ----------------------------------------------------------------


def cmd_translate(args) -> int:
    t0 = time.perf_counter()
    nba = api.translate(args.formula)
    seconds = time.perf_counter() - t0
    log.info("translate: %d states, %.3f s", nba.num_states, seconds)
    if args.format == "dot":
        print(nba.to_dot())
    elif args.format == "stats":
        print(report.render_nba_stats(nba, seconds))
    else:
        hoa = nba.to_hoa()
        print(hoa, end="" if hoa.endswith("\n") else "\n")
    return 0


def cmd_plan(args) -> int:
    _check_pictures(args)
    if args.waypoints:
        check_writable(args.waypoints, "--waypoints", replace=True)
    with enforced(Limits.for_process(args.timeout, args.max_memory)) as limits:
        log.info("load: start, %s", args.spec)
        problem = api.load_spec(args.spec)
        _check_waypoints(problem, args.waypoints)
        t0 = time.perf_counter()
        result = api.solve(problem, engine=args.engine, prune=args.prune,
                           alpha=args.alpha, timeout=args.timeout,
                           explain=args.explain, compare_full=args.compare_full,
                           **_engine_options(args))
        log.info("solve: %.3f s (%s)", time.perf_counter() - t0,
                 _phase_seconds(result.stats))
        print(result.to_json(indent=2) if args.json else report.render_plan(result))
        sys.stdout.flush()
        if args.waypoints:
            _waypoints(problem, result, args.waypoints)
        if (args.plot or args.animate) and result.status != "ok":
            print("ltlsym: no picture drawn: the limit was reached while solving",
                  file=sys.stderr)
        elif args.plot or args.animate:  # drawing is inside the limits too
            _pictures(problem, result, args.plot, args.animate, limits)
    if result.status != "ok":
        return 3
    return 0 if result.satisfiable else 1


def _phase_seconds(stats: dict) -> str:
    """``translate 0.004 s, search 0.120 s``: the ``seconds_*`` of solve's stats."""
    parts = [f"{k[len('seconds_'):]} {v:.3f} s" for k, v in (stats or {}).items()
             if k.startswith("seconds_") and isinstance(v, (int, float))]
    return ", ".join(parts) or "no phase times"


def _check_waypoints(problem, path) -> None:
    """``--waypoints`` needs a robot on a map workspace (refused before solving)."""
    from ..model.maps import map_of

    if path and not any(map_of(problem.wts[r]) for r in problem.robots):
        raise InputError("--waypoints needs a map workspace (docs/maps.md)")


def _waypoints(problem, result, path) -> None:
    """``--waypoints FILE``: the plan's poses in the map frame (docs/maps.md),
    written whole or not at all."""
    from ..outputs.waypoints import write_waypoints

    if result.plan is None:
        print("ltlsym: no plan, no waypoints written", file=sys.stderr)
        return
    try:
        write_waypoints(problem, result.plan, path, spec=result.spec)
    except OSError as err:
        raise output_error("--waypoints", path, err) from err
    print(f"waypoints: {path}", file=sys.stderr)


def _pictures(problem, result, plot, animate, limits=None) -> None:
    """``--plot`` / ``--animate``: the plan drawn by :mod:`ltlsym.outputs.viz` within
    ``limits``, each file written whole or not at all."""
    from ..outputs import viz

    limits = limits or Limits()
    try:
        if plot:
            _draw("--plot", plot,
                  lambda tmp: viz.plot_plan(problem, result, tmp, limits=limits))
            print(f"picture: {plot}", file=sys.stderr)
        if animate and result.plan is not None:
            _draw("--animate", animate,
                  lambda tmp: viz.animate_plan(problem, result, tmp, limits=limits))
            print(f"animation: {animate}", file=sys.stderr)
        elif animate:
            print("ltlsym: no plan to animate", file=sys.stderr)
    except viz.PlotUnavailable as err:
        raise InputError(str(err)) from err


def _draw(flag: str, path: str, draw) -> None:
    t0 = time.perf_counter()
    try:
        with atomic_path(path) as tmp:
            draw(tmp)
    except OSError as err:
        raise output_error(flag, path, err) from err
    except MemoryError:
        raise ResourceLimit(f"{out_of_memory()} while drawing {flag} {path} (the "
                            "plan is above; no picture written)") from None
    except Exception as err:
        stop = _limit_in(err)
        if stop is None:
            raise
        raise ResourceLimit(f"{stop} while drawing {flag} {path} (the plan is "
                            "above; no picture written)") from None
    log.info("%s: %s, %.3f s", flag.lstrip("-"), path, time.perf_counter() - t0)


def _limit_in(err: BaseException) -> ResourceLimit | None:
    """The :class:`ResourceLimit` behind ``err`` (itself, or its cause or
    context: a library may wrap the alarm's exception in its own)."""
    seen = 0
    while err is not None and seen < 20:
        if isinstance(err, ResourceLimit):
            return err
        err = err.__cause__ or err.__context__  # type: ignore[assignment]
        seen += 1
    return None


def cmd_check(args) -> int:
    """Every spec through :func:`ltlsym.running.batch.run_batch` (see docs/batch.md)."""
    from .batch import (
        Progress,
        batch_exit_code,
        executor_for,
        expand_paths,
        format_rows,
        run_batch,
    )

    specs = expand_paths(args.specs)
    if not specs:
        raise InputError("no spec files found")
    if args.resume and not args.output:
        raise InputError("--resume needs --output FILE.jsonl")
    if args.output:
        check_writable(args.output, "--output", replace=False)
    options = {} if args.alpha is None else {"alpha": args.alpha}
    options.update(_engine_options(args))
    progress = None if args.quiet else Progress(sys.stderr)
    n = _jobs(args.jobs, len(specs), args.scheduler)
    log.info("check: %d specs, %s", len(specs), f"scheduler {args.scheduler}"
             if args.scheduler else f"{n} worker processes" if n > 1
             else "in this process")
    try:
        with executor_for(n, args.scheduler,
                          log_level=logging.getLogger("ltlsym").level) as executor:
            rows = run_batch(specs, executor, timeout=args.timeout,
                             engine=args.engine, prune=args.prune,
                             explain=args.explain, output=args.output,
                             resume=args.resume, progress=progress, **options)
    except OSError as err:
        if args.output and str(Path(str(err.filename))) == str(Path(args.output)):
            raise output_error("--output", args.output, err) from err
        raise
    except KeyboardInterrupt as stop:
        kept = f"; finished specs are in {args.output}" if args.output else ""
        stop.args = (f"{_stopped(stop)}{kept}",)
        raise
    print(format_rows(rows, args.format))
    return batch_exit_code(rows)


def _jobs(jobs: int, specs: int, scheduler: str | None) -> int:
    """``--jobs`` capped at the specs and, on this machine, at the CPUs this
    process may run on (a warning says so): more workers than CPUs only
    share them, at the memory of one process each."""
    from .batch import available_cpus, worker_count

    if scheduler not in (None, "local"):  # a cluster's workers are its own
        return worker_count(jobs, specs)
    cpus = available_cpus()
    n = worker_count(jobs, specs, cpus)
    if n < worker_count(jobs, specs):
        log.warning("--jobs %d: this machine has %d CPUs for ltlsym; running %d "
                    "workers", jobs, cpus, n)
    return n


COMMANDS = {"translate": cmd_translate, "plan": cmd_plan, "check": cmd_check}


# --- main: logging, signals, exit codes ------------------------------------------


class _PhaseFormatter(logging.Formatter):
    """``   0.412 s ltlsym.prune: prune: 3 iterations, 0.040 s``: seconds since
    the command started, the logger, the message; warnings as ``ltlsym: ...``."""

    def __init__(self, started: float):
        super().__init__()
        self.started = started

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        if record.exc_info:
            text += "\n" + self.formatException(record.exc_info)
        if record.levelno >= logging.WARNING:
            return f"ltlsym: {record.levelname.lower()}: {text}"
        return f"{record.created - self.started:8.3f} s {record.name}: {text}"


@contextlib.contextmanager
def logging_to_stderr(verbosity: int) -> Iterator[None]:
    """The ``ltlsym`` logger's handler for one command: warnings always, INFO
    with ``-v``, DEBUG with ``-vv``; removed afterwards."""
    logger = logging.getLogger("ltlsym")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_PhaseFormatter(time.time()))
    level = (logging.WARNING, logging.INFO)[verbosity] if verbosity < 2 \
        else logging.DEBUG
    old = logger.level, logger.propagate
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old[0])
        logger.propagate = old[1]


def _raise_terminated(signum, frame) -> NoReturn:
    raise Terminated("terminated")


@contextlib.contextmanager
def sigterm_stops() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` in the main thread for the command's
    length, so that a batch stops its workers and the command exits 143."""
    try:
        old = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _stopped(stop: BaseException) -> str:
    return "terminated" if isinstance(stop, Terminated) else "interrupted"


def _quiet_streams() -> None:
    """After a broken pipe: send what is left of stdout / stderr nowhere, so
    that the interpreter's final flush does not complain."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(devnull, stream.fileno())
    os.close(devnull)


MAX_ERROR_LINE = 400
"""Characters of one line of an error message at most (a backstop: echoes of
input are windowed where they are made)."""


def _fail(message: str, code: int) -> int:
    text = "\n".join(clip(line, MAX_ERROR_LINE) for line in message.splitlines())
    with contextlib.suppress(OSError, ValueError):
        print(f"ltlsym: {text}", file=sys.stderr)
    return code


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns its exit code (``ltlsym`` exits with it)."""
    args = _parser().parse_args(argv)
    with logging_to_stderr(getattr(args, "verbose", 0)), sigterm_stops():
        return _run(args)


def _run(args) -> int:
    try:
        code = COMMANDS[args.command](args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        _quiet_streams()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt as stop:
        text = str(stop) if stop.args else _stopped(stop)
        code = EXIT_TERMINATED if isinstance(stop, Terminated) else EXIT_INTERRUPTED
        return _fail(text, code)
    except LtlsymError as err:
        return _fail(str(err), err.exit_code)
    except MemoryError:
        return _fail("resource limit reached: out of memory", 3)
    except RecursionError:
        return _fail("input too deeply nested (Python's recursion limit)", 2)
    except OSError as err:
        where = f"{err.filename}: " if err.filename else ""
        code = 3 if err.errno in FULL_DISK else 2
        return _fail(f"{where}{err.strerror or err}", code)
    except ValueError as err:  # a library refusal, e.g. an unknown option
        return _fail(str(err), 2)
    except Exception as err:  # a bug: one line; -vv shows the traceback
        log.debug("internal error", exc_info=True)
        return _fail(f"internal error: {type(err).__name__}: {err}", 1)


if __name__ == "__main__":
    sys.exit(main())
