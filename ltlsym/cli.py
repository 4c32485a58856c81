"""The ``ltlsym`` command: argument parsing and exit codes over the public API.

``ltlsym translate FORMULA``, ``ltlsym plan SPEC``, ``ltlsym check SPEC_OR_DIR...``.
Exit codes (docs/semantics.md): 0 ok, 1 no plan or an ``expect`` missed, 2 bad
input, 3 resource limit; a batch exits with the highest code among its specs.
"""

from __future__ import annotations

import argparse
import sys
import time

from . import api, report
from .errors import InputError, LtlsymError

ENGINE_CHOICES = tuple(api.ENGINES)


def _parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="ltlsym", description="LTL model checking and optimal planning for "
        "teams of mobile robots")
    sub = top.add_subparsers(dest="command", required=True)

    tr = sub.add_parser("translate", help="LTL formula -> Büchi automaton")
    tr.add_argument("formula")
    fmt = tr.add_mutually_exclusive_group()
    fmt.add_argument("--hoa", dest="format", action="store_const", const="hoa",
                     help="HOA v1 (the default)")
    fmt.add_argument("--dot", dest="format", action="store_const", const="dot")
    fmt.add_argument("--stats", dest="format", action="store_const", const="stats",
                     help="states, edges, accepting states and time")

    pl = sub.add_parser("plan", help="the optimal plan of one spec")
    pl.add_argument("spec")
    _solve_options(pl)
    pl.add_argument("--json", action="store_true", help="the plan JSON")
    pl.add_argument("--plot", metavar="FILE",
                    help="draw the plan (png, svg or pdf; needs the plot extra)")
    pl.add_argument("--animate", metavar="FILE.gif",
                    help="a GIF of the prefix and two turns of the suffix")
    pl.add_argument("--compare-full", action="store_true",
                    help="also solve the full model and report pruning's "
                    "optimality gap")

    ck = sub.add_parser("check", help="solve specs and compare with their expect")
    ck.add_argument("specs", nargs="+", metavar="SPEC_OR_DIR")
    _solve_options(ck)
    ck.add_argument("--jobs", "-j", type=int, default=1, metavar="N",
                    help="solve in N worker processes (default 1: in this process)")
    ck.add_argument("--scheduler", metavar="ADDRESS",
                    help="run on a dask.distributed cluster: tcp://HOST:PORT, or "
                    "'local' for a local cluster of --jobs workers (dask extra)")
    ck.add_argument("--format", choices=("table", "json", "jsonl"), default="table",
                    help="what to print on stdout (default: table)")
    ck.add_argument("--output", "-o", metavar="FILE.jsonl",
                    help="append one JSON line per finished spec")
    ck.add_argument("--resume", action="store_true",
                    help="skip the specs already in --output")
    ck.add_argument("--quiet", "-q", action="store_true",
                    help="no progress display on stderr")
    return top


def _solve_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--engine", choices=ENGINE_CHOICES, default=api.DEFAULT_ENGINE)
    p.add_argument("--alpha", type=float, default=None,
                   help="suffix weight (default: the spec's alpha)")
    p.add_argument("--no-prune", dest="prune", action="store_false",
                   help="search the full wTSs (exact optimum of the full model)")
    p.add_argument("--timeout", type=float, default=None, help="seconds per spec")
    p.add_argument("--max-memory", type=_bytes, default=None, metavar="BYTES",
                   help="memory cap per spec (resident set; suffixes K, M, G)")
    p.add_argument("--backend", choices=("cudd", "autoref"), default=None,
                   help="BDD backend of the symbolic engine (default: cudd if present)")
    p.add_argument("--reorder", action="store_true",
                   help="dynamic BDD reordering (symbolic engine; default off)")
    p.add_argument("--no-explain", dest="explain", action="store_false",
                   help="do not look for the conjuncts that make a spec unsatisfiable")


def _bytes(text: str) -> int:
    """``--max-memory 2G`` -> bytes (suffixes K, M, G; plain numbers are bytes)."""
    scale = {"K": 2**10, "M": 2**20, "G": 2**30}.get(text[-1:].upper(), 1)
    number = text[:-1] if scale > 1 else text
    try:
        return int(float(number) * scale)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a memory size: {text!r}") from None


def _engine_options(args) -> dict:
    """``--max-memory``, ``--backend``, ``--reorder`` as solve options."""
    out = {}
    if args.max_memory is not None:
        out["max_memory"] = args.max_memory
    if args.backend is not None:
        out["backend"] = args.backend
    if args.reorder:
        out["reorder"] = True
    return out


def _alpha(value):
    """``--alpha 10`` prints as 10, not 10.0."""
    return int(value) if value is not None and float(value).is_integer() else value


def cmd_translate(args) -> int:
    t0 = time.perf_counter()
    nba = api.translate(args.formula)
    seconds = time.perf_counter() - t0
    if args.format == "dot":
        print(nba.to_dot())
    elif args.format == "stats":
        print(report.render_nba_stats(nba, seconds))
    else:
        print(nba.to_hoa(), end="" if nba.to_hoa().endswith("\n") else "\n")
    return 0


def cmd_plan(args) -> int:
    problem = api.load_spec(args.spec)
    result = api.solve(problem, engine=args.engine, prune=args.prune,
                       alpha=_alpha(args.alpha), timeout=args.timeout,
                       explain=args.explain, compare_full=args.compare_full,
                       **_engine_options(args))
    print(result.to_json(indent=2) if args.json else report.render_plan(result))
    if args.plot or args.animate:
        _pictures(problem, result, args.plot, args.animate)
    if result.status != "ok":
        return 3
    return 0 if result.satisfiable else 1


def _pictures(problem, result, plot, animate) -> None:
    """``--plot`` / ``--animate``: the plan drawn by :mod:`ltlsym.viz`."""
    from . import viz

    try:
        if plot:
            viz.plot_plan(problem, result, plot)
            print(f"picture: {plot}", file=sys.stderr)
        if animate and result.plan is not None:
            viz.animate_plan(problem, result, animate)
            print(f"animation: {animate}", file=sys.stderr)
        elif animate:
            print("ltlsym: no plan to animate", file=sys.stderr)
    except viz.PlotUnavailable as err:
        raise InputError(str(err)) from err


def cmd_check(args) -> int:
    """Every spec through :func:`ltlsym.batch.run_batch` (see docs/batch.md)."""
    from .batch import (
        Progress,
        batch_exit_code,
        executor_for,
        expand_paths,
        format_rows,
        run_batch,
    )

    if not expand_paths(args.specs):
        print("ltlsym: no spec files found", file=sys.stderr)
        return 2
    if args.resume and not args.output:
        raise InputError("--resume needs --output FILE.jsonl")
    options = {} if args.alpha is None else {"alpha": _alpha(args.alpha)}
    options.update(_engine_options(args))
    progress = None if args.quiet else Progress(sys.stderr)
    try:
        with executor_for(args.jobs, args.scheduler) as executor:
            rows = run_batch(args.specs, executor, timeout=args.timeout,
                             engine=args.engine, prune=args.prune,
                             explain=args.explain, output=args.output,
                             resume=args.resume, progress=progress, **options)
    except KeyboardInterrupt:
        kept = f"; finished specs are in {args.output}" if args.output else ""
        print(f"ltlsym: interrupted{kept}", file=sys.stderr)
        return 130
    print(format_rows(rows, args.format))
    return batch_exit_code(rows)


COMMANDS = {"translate": cmd_translate, "plan": cmd_plan, "check": cmd_check}


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns its exit code (``ltlsym`` exits with it)."""
    args = _parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except InputError as err:
        print(f"ltlsym: {err}", file=sys.stderr)
        return 2
    except LtlsymError as err:
        print(f"ltlsym: {err}", file=sys.stderr)
        return err.exit_code
    except ValueError as err:  # e.g. a negative --alpha
        print(f"ltlsym: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
