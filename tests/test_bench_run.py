"""benchmarks/run.py: every failure comes with its reason, and --quick shares
a total time among the scripts."""

from __future__ import annotations

import importlib.util
import signal
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}",
                                                  ROOT / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


run = _load("run")


@pytest.mark.parametrize("code, err, out, reason", [
    (1, "Traceback (most recent call last):\n  ...\nValueError: bad size\n\n", "",
     "ValueError: bad size"),
    (1, "", "table\nmaps.py: cell 0.25 m: 2.31 s, over the 2 s target\n",
     "maps.py: cell 0.25 m: 2.31 s, over the 2 s target"),
    (3, "", "", "exit 3 without a word on stdout or stderr"),
    (-signal.SIGXCPU, "", "", "CPU limit of 55 s reached (SIGXCPU)"),
    (-signal.SIGKILL, "partial", "", "killed by signal 9 SIGKILL"),
])
def test_a_failure_has_a_reason(code, err, out, reason):
    assert run.failure_reason(code, err, out, 55.0) == reason


def _script(tree: Path, name: str, body: str) -> None:
    (tree / "benchmarks").mkdir(exist_ok=True)
    (tree / "benchmarks" / f"{name}.py").write_text(body)


def test_a_silent_failure_and_an_overrun_are_named(tmp_path):
    _script(tmp_path, "quiet", "import sys\nprint('rows')\nsys.exit(1)\n")
    _script(tmp_path, "slow", "import time\ntime.sleep(60)\n")
    _script(tmp_path, "fine", "print('ok')\n")
    quiet, slow, fine = run.run_all(["quiet", "slow", "fine"], None, 30.0, {},
                                    False, 1 << 30, tmp_path, total=6.0)
    assert quiet["status"] == "failed (exit 1)" and quiet["note"] == "rows"
    assert slow["status"] == "overran"
    assert slow["seconds"] <= 6.0  # its share of the total, not the 30 s wall
    assert "wall limit" in slow["note"]
    assert fine["status"] == "ok" and fine["note"] == ""


def test_quick_limits_fit_in_five_minutes():
    assert run.QUICK_TOTAL < 300 and run.QUICK_WALL <= run.QUICK_TOTAL
