"""The options of the public calls and of the command, checked in one place.

``ltlsym.solve``, ``ltlsym.explain_unsat``, ``ltlsym.running.batch.run_batch`` and the
``ltlsym`` command take the same options; each is checked here, once, so that
a script and the command refuse a value with the same words. A refusal is an
:class:`~ltlsym.errors.OptionError` (an ``InputError`` and a ``ValueError``:
exit code 2) whose ``reason`` the command prints after the flag. Every check
returns the value in its normal form (``max_memory="2G"`` -> bytes,
``timeout=inf`` -> ``None``), which is what runs and what a batch row records.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

from .errors import OptionError
from .limits import MAX_MEMORY, SizeError, parse_size

ALPHA_CAP = 1e15
"""The largest ``alpha``: beyond it a plan's cost loses all precision in sums
(the spec format's cap on costs and alpha, docs/spec-format.md)."""

ALPHA_REASON = "alpha must be a finite number >= 0"
TIMEOUT_REASON = "a time limit must be > 0 seconds (inf: no limit)"
RESOLUTION_REASON = "a cost resolution is auto, exact or a finite number > 0"
FLAGS = ("prune", "compare_full", "explain", "lazy_collisions")
"""The options of ``ltlsym.solve`` that are true or false."""


def _real(value) -> bool:
    """A real number that is not a bool (``True`` is no alpha)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def check_alpha(value, option: str = "alpha") -> int | float:
    """The suffix weight: a finite number ``>= 0``, at most :data:`ALPHA_CAP`;
    an integral one stays an integer (``alpha 3``, not ``3.0``)."""
    if not _real(value):
        raise OptionError(option, value, f"{ALPHA_REASON}, not "
                          f"{type(value).__name__}")
    if isinstance(value, numbers.Integral):
        number: int | float = int(value)
        if number < 0:
            raise OptionError(option, value, ALPHA_REASON)
        if number > ALPHA_CAP:
            raise OptionError(option, value, _alpha_cap())
        return number
    try:
        number = float(value)
    except (OverflowError, ValueError):
        raise OptionError(option, value, ALPHA_REASON) from None
    if not math.isfinite(number) or number < 0:
        raise OptionError(option, value, ALPHA_REASON)
    if number > ALPHA_CAP:
        raise OptionError(option, value, _alpha_cap())
    return value if isinstance(value, float) else number


def _alpha_cap() -> str:
    return (f"alpha must be at most {ALPHA_CAP:g} (larger numbers lose all "
            "precision in sums)")


def check_timeout(value, option: str = "timeout") -> float | None:
    """Seconds ``> 0``; ``None`` or ``inf`` (and numbers beyond a float's
    range) mean no limit, as ``--timeout inf`` does."""
    if value is None:
        return None
    if not _real(value):
        raise OptionError(option, value, f"{TIMEOUT_REASON}, not "
                          f"{type(value).__name__}")
    try:
        seconds = float(value)
    except OverflowError:  # an integer beyond a float: no limit, as 1e400
        return None if value > 0 else _refuse_timeout(option, value)
    except ValueError:
        return _refuse_timeout(option, value)
    if math.isnan(seconds) or seconds <= 0:
        return _refuse_timeout(option, value)
    return None if math.isinf(seconds) else seconds


def _refuse_timeout(option: str, value):
    raise OptionError(option, value, TIMEOUT_REASON)


def check_max_memory(value, option: str = "max_memory") -> int | None:
    """A memory cap in bytes: ``None`` (no cap), a whole number ``> 0``, or a
    size as the command reads it (``"512M"``, ``"2G"``, ``"1.5GiB"``:
    :func:`ltlsym.limits.parse_size`); at most :data:`~ltlsym.limits.MAX_MEMORY`."""
    if value is None:
        return None
    if isinstance(value, str):
        try:
            return parse_size(value)
        except SizeError as exc:
            raise OptionError(option, value, f"not a memory size ({exc.why})") \
                from None
    if not _real(value):
        raise OptionError(option, value, "not a memory size (a number of bytes or "
                          "a text such as 512M, 2G, 200MB, 1.5GiB)")
    try:
        size = int(value)
    except (OverflowError, ValueError):
        raise OptionError(option, value, "not a memory size (must be a finite "
                          "number of bytes)") from None
    if size <= 0:
        raise OptionError(option, value, "not a memory size (must be > 0)")
    if size > MAX_MEMORY:
        raise OptionError(option, value, _memory_cap())
    return size


def _memory_cap() -> str:
    return f"not a memory size (must be at most {MAX_MEMORY >> 60} EiB)"


def check_flag(value, option: str) -> bool:
    """An option that is on or off: ``True`` or ``False`` only (``"no"`` and
    ``0`` are refused, not read as a truth value)."""
    if isinstance(value, bool):
        return value
    raise OptionError(option, value, f"{option} must be True or False")


def check_jobs(value, option: str = "jobs") -> int:
    """A number of worker processes: a whole number ``>= 1``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise OptionError(option, value, "not a whole number")
    if value < 1:
        raise OptionError(option, value, "needs at least 1 job")
    return int(value)


def check_engine(value, engines: Mapping[str, object], option: str = "engine") -> str:
    """One of ``engines`` (the registry's names)."""
    if not isinstance(value, str) or value not in engines:
        raise OptionError(option, value, f"unknown engine (choose from "
                          f"{', '.join(engines)})")
    return value


def check_cost_resolution(value, option: str = "cost_resolution") -> float | str:
    """``"auto"``, ``"exact"`` or a grid step: a finite number ``> 0``
    (:mod:`ltlsym.quantize`)."""
    if value in ("auto", "exact") and isinstance(value, str):
        return value
    if not _real(value) or not math.isfinite(value) or value <= 0:
        raise OptionError(option, value, RESOLUTION_REASON)
    return float(value)


def check_solve_options(options: Mapping) -> dict:
    """``options`` of ``ltlsym.solve`` with ``alpha``, ``timeout``,
    ``max_memory`` and the flags among them checked and in normal form; the
    rest (an engine's options) as given, for the engine to check."""
    out = dict(options)
    if out.get("alpha") is not None:
        out["alpha"] = check_alpha(out["alpha"])
    if "timeout" in out:
        out["timeout"] = check_timeout(out["timeout"])
    if "max_memory" in out:
        out["max_memory"] = check_max_memory(out["max_memory"])
    if "cost_resolution" in out:
        out["cost_resolution"] = check_cost_resolution(out["cost_resolution"])
    for name in FLAGS:
        if name in out:
            out[name] = check_flag(out[name], name)
    return out


def check_declared(options: Mapping, declared: Mapping[str, object]) -> None:
    """An engine's or pruning's options (``OPTIONS``: name -> default) of the
    default's kind: ``True`` / ``False`` where the default is one, a whole
    number where it is one (``reorder="no"`` is refused, not read as true)."""
    for name, value in options.items():
        default = declared.get(name)
        if isinstance(default, bool):
            check_flag(value, name)
        elif isinstance(default, int) and (isinstance(value, bool) or not
                                           isinstance(value, numbers.Integral)):
            raise OptionError(name, value, f"{name} must be a whole number")
