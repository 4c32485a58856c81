"""Test-suite setup: hypothesis profiles, CPU seconds per test, and the
command in a child process.

``dev`` (the default, what ``python -m pytest`` runs) runs a fifth of the
examples of every property test, the same ones on every run; ``ci`` (what
``.ci/run`` runs: ``HYPOTHESIS_PROFILE=ci python -m pytest``) runs the count
written at the test (``examples(n)`` from profiles.py; 100 where none is
written), new ones on every run: the long property runs. Both run the same
tests with the same checks. Neither times single examples (solving is uneven
by nature) and both print the ``@reproduce_failure`` blob of a failing
example, so a CI failure can be replayed locally. ``--cpu-durations N``
lists the N tests that took the most CPU seconds.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time

import pytest
from hypothesis import HealthCheck, settings

_SLOW_OK = [HealthCheck.too_slow, HealthCheck.data_too_large,
            HealthCheck.filter_too_much]
PROFILES = {"ci": 100, "dev": 20}

for _name, _count in PROFILES.items():
    # dev draws the same examples on every run (a quick run takes the same time
    # each time, no rare slow example); ci draws new ones (it explores)
    settings.register_profile(_name, max_examples=_count, deadline=None,
                              suppress_health_check=_SLOW_OK, print_blob=True,
                              derandomize=_name == "dev")

_chosen = os.environ.get("HYPOTHESIS_PROFILE", "dev")
if _chosen not in PROFILES:
    raise SystemExit(f"HYPOTHESIS_PROFILE={_chosen!r}: choose one of "
                     f"{', '.join(PROFILES)}")
settings.load_profile(_chosen)


# --- CPU seconds per test: ``--cpu-durations N`` ---------------------------------


def pytest_addoption(parser) -> None:
    parser.addoption("--cpu-durations", type=int, default=None, metavar="N",
                     help="list the N tests that took the most CPU seconds (this "
                     "process and the children it waited for; setup and "
                     "teardown included): wall times mislead on a shared machine")


def _cpu_now() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    item._cpu_start = _cpu_now()
    yield


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if call.when == "teardown" and hasattr(item, "_cpu_start"):
        report.user_properties.append(("cpu_s", _cpu_now() - item._cpu_start))


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    n = config.getoption("--cpu-durations")
    if n is None:
        return
    cpu = {}
    for reports in terminalreporter.stats.values():
        for r in reports:
            for key, value in getattr(r, "user_properties", ()):
                if key == "cpu_s":
                    cpu[r.nodeid] = value
    total = sum(cpu.values())
    terminalreporter.write_sep("=", f"CPU seconds per test (total {total:.1f})")
    for nodeid, value in sorted(cpu.items(), key=lambda kv: -kv[1])[: n or None]:
        terminalreporter.write_line(f"{value:8.2f}  {nodeid}")


# --- the ltlsym command in a child process, under limits ------------------------

@dataclasses.dataclass
class Child:
    """How a child process ended: exit code (``-N`` for signal N), output, wall
    seconds, peak resident set (MB), and its pid."""

    code: int
    out: str
    err: str
    seconds: float
    peak_mb: float
    pid: int


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a running process (0 when it is gone)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_child(argv: list[str], *, timeout: float = 60.0, memory: int = 2 << 30,
              signal_when=None, sig: int = signal.SIGINT,
              group: bool = True) -> Child:
    """Run ``argv`` in its own session with an address-space cap of ``memory``
    bytes and a wall clock of ``timeout`` s (then the whole group is killed and
    the test fails). ``signal_when(pid)``: polled while the child runs; once
    true, ``sig`` is sent to the child (to its whole process group, as a
    terminal's Ctrl-C does, unless ``group`` is false)."""

    def limits() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        started = time.monotonic()
        proc = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                start_new_session=True, preexec_fn=limits)
        status = usage = None
        sent = False
        while status is None:
            pid, st, ru = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                status, usage = st, ru
                break
            if time.monotonic() - started > timeout:
                os.killpg(proc.pid, signal.SIGKILL)
                os.wait4(proc.pid, 0)
                proc.returncode = -9
                pytest.fail(f"{argv} still running after {timeout} s")
            if signal_when is not None and not sent and signal_when(proc.pid):
                (os.killpg if group else os.kill)(proc.pid, sig)
                sent = True
            time.sleep(0.02)
        seconds = time.monotonic() - started
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return Child(proc.returncode, out.read().decode(errors="replace"),
                     err.read().decode(errors="replace"), seconds,
                     usage.ru_maxrss / 1024, proc.pid)


def ltlsym_argv(*args: str) -> list[str]:
    return [sys.executable, "-m", "ltlsym", *args]


@pytest.fixture
def ltlsym_child():
    """``ltlsym_child(*args, **limits)``: ``python -m ltlsym ARGS`` through
    :func:`run_child`."""
    return lambda *args, **kw: run_child(ltlsym_argv(*args), **kw)


@contextlib.contextmanager
def tmpfs(where, options: str = "size=64k"):
    """A tmpfs mounted at ``where`` (needs root and mount; the test is skipped
    otherwise), unmounted on leaving."""
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs",
                              str(where)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root)")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)
