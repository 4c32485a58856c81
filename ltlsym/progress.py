"""Phases and progress of a solve, as log lines (``ltlsym -v``).

Every phase logs a line when it starts and one when it ends, with its seconds
(:func:`phase`); a phase that runs longer than ``REPORT_EVERY`` seconds also
logs how far it has got (:class:`Progress`), at most once per
``REPORT_EVERY`` seconds. All lines go to the ``ltlsym.*`` loggers at INFO,
so they cost nothing unless ``-v`` (or the caller's logging) asks for them.
A :class:`Progress` also checks the limits at each step, so that one object
serves both ends of a long loop.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager

from .limits import NO_LIMITS, Limits

REPORT_EVERY = 2.0
"""Seconds between two progress lines of one phase (none before the first)."""


@contextmanager
def phase(logger: logging.Logger, name: str, detail: str = "") -> Iterator[None]:
    """Log ``name: start, detail`` now and ``name: done in S s`` when the block
    ends (``name: stopped after S s`` when it raises)."""
    logger.info("%s: start%s", name, f", {detail}" if detail else "")
    started = time.perf_counter()
    try:
        yield
    except BaseException:
        logger.info("%s: stopped after %.3f s", name, time.perf_counter() - started)
        raise
    logger.info("%s: done in %.3f s", name, time.perf_counter() - started)


class Progress:
    """``progress(done, detail)`` at each step of a long phase: checks
    ``limits``, and logs ``name: done/total (P %), detail, S s`` once
    ``every`` seconds have passed since the phase began or since the last
    line. ``total`` may be unknown (``None``); ``unit`` names what is counted."""

    __slots__ = ("logger", "name", "total", "limits", "every", "started", "last",
                 "lines", "unit")

    def __init__(self, logger: logging.Logger, name: str, total: int | None = None,
                 limits: Limits | None = None, every: float = REPORT_EVERY,
                 unit: str = ""):
        self.logger = logger
        self.name = name
        self.total = total
        self.unit = unit
        self.limits = NO_LIMITS if limits is None else limits
        self.every = every
        self.started = self.last = time.monotonic()
        self.lines = 0

    def __call__(self, done: int, detail: str = "") -> None:
        self.limits.check()
        now = time.monotonic()
        if now - self.last < self.every:
            return
        self.last = now
        self.lines += 1
        if self.logger.isEnabledFor(logging.INFO):
            self.logger.info("%s: %s%s, %.1f s", self.name,
                             progress_text(done, self.total, self.unit),
                             f", {detail}" if detail else "", now - self.started)


def progress_text(done: int, total: int | None, unit: str = "") -> str:
    """``"37/100 (37 %)"``, or ``"37"`` when the total is unknown; ``unit``
    follows the count (``"37 layers"``)."""
    count = f"{done} {unit}" if unit else f"{done}"
    if not total:
        return count
    return f"{done}/{total}{' ' + unit if unit else ''} ({100 * done // total} %)"


def count_text(n: int) -> str:
    """``"1234"``, or ``"7.0e301"`` past six digits (exact ints of any size)."""
    digits = str(n)
    if len(digits) <= 6:
        return digits
    return f"{digits[0]}.{digits[1]}e{len(digits) - 1}"
