"""Time and memory limits that long fixpoints and searches check as they go."""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass

from .errors import ResourceLimit


def rss_bytes() -> int:
    """Resident set size of this process now (Linux /proc; peak RSS elsewhere)."""
    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[1])
        return pages * resource.getpagesize()
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


@dataclass
class Limits:
    """A wall-clock deadline (``time.monotonic()`` seconds) and a memory cap (bytes)."""

    timeout: float | None = None
    max_memory: int | None = None
    started: float = 0.0

    def __post_init__(self):
        self.started = time.monotonic()

    @property
    def deadline(self) -> float | None:
        return None if self.timeout is None else self.started + self.timeout

    def check(self) -> None:
        """Raise :class:`ResourceLimit` when a limit is reached."""
        if self.timeout is not None and time.monotonic() > self.started + self.timeout:
            raise ResourceLimit(
                f"resource limit reached: time limit of {self.timeout:g} s")
        if self.max_memory is not None and rss_bytes() > self.max_memory:
            raise ResourceLimit(
                f"resource limit reached: memory limit of {self.max_memory} bytes")


NO_LIMITS = Limits()
