"""Time and memory limits: checked as long computations go, enforced per process.

Two layers. :meth:`Limits.check` is cooperative: every phase that can grow
(spec loading, workspace building, pruning, the engines' fixpoints and
searches) calls it as it goes, and it raises :class:`ResourceLimit` once the
deadline has passed or the resident set is above the cap. A check only sees
what happens between two calls, so a process that runs one job (``ltlsym
plan``) also puts backstops around it with :func:`enforced`:

- memory: the data segment (``RLIMIT_DATA``: heap and private anonymous
  mappings, which is what CUDD, numpy and Python allocate from) may grow by the
  cap minus what is resident now, plus ``HEADROOM``; an allocation beyond
  fails at once, as ``MemoryError``, which leaves the block as
  :class:`ResourceLimit`. C libraries that end the process when an
  allocation fails are loaded first (numpy's OpenBLAS) or given a budget of
  their own (CUDD's ``max_memory`` from :func:`memory_room`). Shared
  libraries and reserved but untouched address space are not charged, so
  imports and numpy's thread buffers do not eat the budget.
- time: ``SIGALRM`` a little after the deadline raises :class:`ResourceLimit`
  in the main thread, wherever Python code runs (it repeats until the block
  ends, in case an interrupted clean-up swallows one).

Inside :func:`enforced` every :class:`Limits` (even :data:`NO_LIMITS`) checks
the enforced limits too, so code that makes its own ``Limits`` for a phase
still stops at the process's deadline.
"""

from __future__ import annotations

import importlib
import math
import os
import re
import resource
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from .errors import ResourceLimit

POLL_SECONDS = 0.005
"""At most one read of the resident set per this many seconds and ``Limits``."""
ALARM_GRACE = 0.3
"""Seconds after the deadline before ``SIGALRM`` interrupts a phase that has
not checked its limits."""
ALARM_REPEAT = 0.25
MAX_ALARM = 1e8
"""Timeouts above this many seconds (three years) set no alarm."""
FRESH_PROCESS = 5.0
HEADROOM = 24 * 2**20
"""Data the process may allocate beyond the memory cap under :func:`enforced`:
the cap itself is checked on the resident set by :meth:`Limits.check`, the data
limit catches what no check sees (one huge allocation) with room to unwind."""

MAX_MEMORY = 2**60
"""The largest memory cap (1 EiB): beyond, the process limits overflow."""

_SIZE = re.compile(r"\s*(\d+(?:\.\d*)?|\.\d+)\s*(?:([kmgt])(i?b)?|(b)?)\s*",
                   re.IGNORECASE)
_SCALE = {"k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


def parse_size(text: str) -> int:
    """``"200MB"``, ``"2G"``, ``"1.5GiB"``, ``"4096"`` -> bytes.

    K, M, G and T are powers of 1024, with or without ``B`` or ``iB``; a plain
    number (or one ending in ``B``) is bytes. Raises ``ValueError``.
    """
    m = _SIZE.fullmatch(text)
    if m is None:
        raise SizeError(text, "e.g. 512M, 2G, 200MB, 1.5GiB")
    scale = _SCALE[m.group(2).lower()] if m.group(2) else 1
    number = float(m.group(1)) * scale  # inf for a number beyond a float
    if number > MAX_MEMORY:
        raise SizeError(text, f"must be at most {MAX_MEMORY >> 60} EiB")
    size = int(number)
    if size <= 0:
        raise SizeError(text, "must be > 0")
    return size


class SizeError(ValueError):
    """A text that is not a memory size; ``why`` says what a size is."""

    def __init__(self, text: str, why: str):
        self.text, self.why = text, why
        shown = repr(text) if len(text) <= 40 else repr(text[:36]) + "..."
        super().__init__(f"not a memory size: {shown} ({why})")


def format_size(n: float) -> str:
    """``314572800`` -> ``"300 MiB"`` (binary units, at most 4 digits shown)."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.4g} {unit}"
    return f"{int(n)} bytes"


def _status_bytes(key: str) -> int | None:
    """A ``kB`` field of ``/proc/self/status`` in bytes (``None`` off Linux)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def rss_bytes() -> int:
    """Resident set size of this process now (Linux /proc; peak RSS elsewhere)."""
    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[1])
        return pages * resource.getpagesize()
    except OSError:
        return peak_rss_bytes()


def peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def process_started() -> float:
    """``time.monotonic()`` at which this process started: now when that was
    more than ``FRESH_PROCESS`` seconds ago or cannot be known (off Linux)."""
    now = time.monotonic()
    try:
        with open("/proc/self/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        ticks = int(fields[19])  # field 22, starttime, in clock ticks after boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf(
            "SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0 <= age <= FRESH_PROCESS else now


def time_exceeded(timeout: float) -> ResourceLimit:
    return ResourceLimit(f"resource limit reached: time limit of {timeout:g} s")


def memory_exceeded(max_memory: int | None, detail: str = "") -> ResourceLimit:
    """The error for a memory cap reached (or, without a cap, memory exhausted)."""
    what = ("out of memory" if max_memory is None
            else f"memory limit of {format_size(max_memory)}")
    return ResourceLimit(f"resource limit reached: {what}{detail}")


_enforced: list[Limits] = []  # the limits of enclosing enforced() blocks


def out_of_memory(limits: Limits | None = None) -> ResourceLimit:
    """The error for a ``MemoryError``: the cap of ``limits`` or of the
    innermost enforced block that has one (else plain "out of memory")."""
    return memory_exceeded(memory_cap(limits))


def memory_cap(limits: Limits | None = None) -> int | None:
    """The memory cap of ``limits``, else of the innermost enforced block."""
    caps = [x.max_memory for x in (limits, *reversed(_enforced))
            if x is not None and x.max_memory is not None]
    return caps[0] if caps else None


@dataclass
class Limits:
    """A wall-clock timeout (seconds from creation) and a memory cap (bytes)."""

    timeout: float | None = None
    max_memory: int | None = None
    started: float = field(default_factory=time.monotonic)  # the timeout's zero
    _next_poll: float = field(default=0.0, init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.timeout is not None and (math.isnan(self.timeout)
                                         or self.timeout < 0):
            raise ValueError(f"a timeout is a number of seconds >= 0, "
                             f"got {self.timeout!r}")
        if self.max_memory is not None and not 0 < self.max_memory <= MAX_MEMORY:
            raise ValueError(f"a memory cap is a number of bytes > 0 and at most "
                             f"2**60, got {self.max_memory!r}")

    @classmethod
    def for_process(cls, timeout: float | None = None,
                    max_memory: int | None = None) -> Limits:
        """Limits whose timeout counts from the start of this process, so that
        a command's start-up is inside its time limit; from now when the
        process is older than ``FRESH_PROCESS`` seconds (a call from a
        long-running program, not a fresh command)."""
        return cls(timeout, max_memory, started=process_started())

    @property
    def deadline(self) -> float | None:
        """``time.monotonic()`` at which the time limit is reached."""
        return None if self.timeout is None else self.started + self.timeout

    def remaining(self) -> float | None:
        """Seconds left before the first deadline, this one's or an enforced one's."""
        ends = [x.deadline for x in (self, *_enforced) if x.deadline is not None]
        return None if not ends else max(0.0, min(ends) - time.monotonic())

    def check(self) -> None:
        """Raise :class:`ResourceLimit` when a limit, or an enforced one, is reached."""
        self._check_own()
        for outer in _enforced:
            if outer is not self:
                outer._check_own()

    def _check_own(self) -> None:
        now = time.monotonic()
        if self.timeout is not None and now > self.started + self.timeout:
            raise time_exceeded(self.timeout)
        if self.max_memory is not None and now >= self._next_poll:
            self._next_poll = now + POLL_SECONDS
            rss = rss_bytes()
            if rss > self.max_memory:
                raise memory_exceeded(self.max_memory,
                                      f" (resident {format_size(rss)})")


NO_LIMITS = Limits()


class Ticker:
    """Calls ``limits.check()`` every ``every`` ticks: for loops too tight to
    check at each step."""

    __slots__ = ("limits", "every", "left")

    def __init__(self, limits: Limits | None, every: int = 1024):
        self.limits = NO_LIMITS if limits is None else limits
        self.every = self.left = every

    def __call__(self) -> None:
        self.left -= 1
        if self.left <= 0:
            self.left = self.every
            self.limits.check()


def memory_room(limits: Limits | None = None) -> int | None:
    """Bytes this process may still take before the tightest memory cap (of
    ``limits`` or of an enforced block) is reached; ``None`` without a cap.
    For allocators with a budget of their own (CUDD's ``max_memory``), so
    that they fail inside the cap rather than at the data limit."""
    caps = [x.max_memory for x in (limits, *_enforced)
            if x is not None and x.max_memory is not None]
    return None if not caps else max(0, min(caps) - rss_bytes())


# --- backstops for a whole process --------------------------------------------


@contextmanager
def enforced(limits: Limits) -> Iterator[Limits]:
    """Hold ``limits`` for the block even where nothing checks them (see above).

    Meant for a process that runs one job at a time (the ``ltlsym`` command,
    a batch worker): it sets the process's ``RLIMIT_DATA`` and ``SIGALRM``
    (main thread only) and restores both on leaving. ``MemoryError`` leaving
    the block becomes :class:`ResourceLimit` (the data cap is lifted first, so
    that there is room to report).
    """
    undo_memory = _cap_data(limits.max_memory)
    undo_alarm = _arm_alarm(limits)
    _enforced.append(limits)
    try:
        yield limits
    except MemoryError as err:
        undo_memory()
        err.__traceback__ = None  # its frames hold what filled the memory
        raise out_of_memory(limits) from None
    finally:
        _enforced.remove(limits)
        undo_alarm()
        undo_memory()


def _nothing() -> None:
    return None


PRELOAD = ("numpy", "scipy.sparse.csgraph")
"""Modules loaded before the data limit is set: numpy's OpenBLAS, and scipy's
own (loaded by ``scipy.linalg``, which the shortest paths of pruning and the
explicit engine import), allocate their thread buffers when they start and
end the process if that fails."""


def _preload() -> None:
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:
            pass


def data_budget(max_memory: int) -> int | None:
    """The ``RLIMIT_DATA`` that keeps the resident set near ``max_memory``: the
    data segment now plus the room left under the cap (at least ``HEADROOM``);
    ``None`` where ``/proc`` does not say how large the data segment is."""
    data = _status_bytes("VmData")
    if data is None:
        return None
    return data + max(max_memory - rss_bytes(), 0) + HEADROOM


def _cap_data(max_memory: int | None):
    if max_memory is None:
        return _nothing
    _preload()
    budget = data_budget(max_memory)
    if budget is None:
        return _nothing
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    new = budget
    for bound in (soft, hard):
        if bound != resource.RLIM_INFINITY:
            new = min(new, bound)
    resource.setrlimit(resource.RLIMIT_DATA, (new, hard))
    done: list[bool] = []

    def undo() -> None:
        if not done:
            done.append(True)
            resource.setrlimit(resource.RLIMIT_DATA, (soft, hard))

    return undo


@contextmanager
def alarm(limits: Limits, grace: float = ALARM_GRACE,
          message: str | None = None) -> Iterator[None]:
    """``SIGALRM`` ``grace`` seconds after ``limits``' deadline (and every
    ``ALARM_REPEAT`` seconds after that) raises :class:`ResourceLimit`
    (``message``, else the time limit's) wherever Python code runs: the
    backstop for code that does not call ``limits.check()``. Main thread only
    (signals need it); an enclosing alarm is re-armed on leaving."""
    undo = _arm_alarm(limits, grace, message)
    try:
        yield
    finally:
        undo()


def _arm_alarm(limits: Limits, grace: float = ALARM_GRACE,
               message: str | None = None):
    if limits.timeout is None or limits.timeout + grace > MAX_ALARM \
            or threading.current_thread() is not threading.main_thread():
        return _nothing
    timeout = limits.timeout

    def on_alarm(signum, frame):
        raise time_exceeded(timeout) if message is None else ResourceLimit(message)

    old = signal.signal(signal.SIGALRM, on_alarm)
    armed = time.monotonic()
    delay = max(limits.started + timeout + grace - armed, 0.001)
    old_delay, old_repeat = signal.setitimer(signal.ITIMER_REAL, delay, ALARM_REPEAT)

    def undo() -> None:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        if old_delay > 0:  # an enclosing block's alarm: re-armed for what is left
            left = max(old_delay - (time.monotonic() - armed), 0.001)
            signal.setitimer(signal.ITIMER_REAL, left, old_repeat)

    return undo
