"""The time and memory limits of the translation and simplification in progress.

``translate`` and ``simplify`` take a :class:`~ltlsym.limits.Limits` (or
``None``) and make it the active one for their duration (:func:`active`); their
loops call :func:`checkpoint`, which raises
:class:`~ltlsym.errors.ResourceLimit` once a limit is reached. The limits live
in a context variable, so nested calls share the outer limits, threads do not
see each other's, and the inner functions need no extra parameter.
``checkpoint`` is cheap: it looks at the clock every call and asks
``Limits.check`` (which also reads the memory in use) at most every
:data:`INTERVAL` seconds.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

INTERVAL = 0.005  # seconds between two real checks

_active: ContextVar[list | None] = ContextVar("ltlsym_budget", default=None)


@contextmanager
def active(limits) -> Iterator[None]:
    """Make ``limits`` the active limits inside the ``with`` block (``None``
    keeps whatever is active already)."""
    if limits is None:
        yield
        return
    token = _active.set([limits, 0.0])
    try:
        limits.check()
        yield
    finally:
        _active.reset(token)


def checkpoint() -> None:
    """Raise :class:`~ltlsym.errors.ResourceLimit` when the active limits are
    reached (a no-op without active limits)."""
    state = _active.get()
    if state is None:
        return
    now = time.monotonic()
    if now - state[1] >= INTERVAL:
        state[1] = now
        state[0].check()
