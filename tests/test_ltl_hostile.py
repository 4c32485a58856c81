"""Hostile formulas and limits in the LTL layer and the translator: deep
nesting, wide conjunctions, automata that blow up; each with the command or
call, the exit code (2 bad input, 3 a limit) and the message. The ones that
could eat the machine run in a child process under ``setrlimit`` with a
generous wall-clock and memory bound."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from ltlsym.automata.translate import translate
from ltlsym.errors import InputError, LtlSyntaxError, ResourceLimit
from ltlsym.limits import Limits
from ltlsym.ltl import syntax as S
from ltlsym.ltl.nnf import nnf
from ltlsym.ltl.parser import parse
from ltlsym.ltl.semantics import holds
from ltlsym.ltl.simplify import simplify

ROOT = Path(__file__).resolve().parents[1]
MB = 1 << 20


LAUNCH = """
import os, resource, sys
report, memory, cpu = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
pid = os.fork()
if pid == 0:
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu))
    os.execv(sys.executable, [sys.executable, *sys.argv[4:]])
_, status, usage = os.wait4(pid, 0)
with open(report, "w") as f:
    f.write(f"{os.waitstatus_to_exitcode(status)} {usage.ru_maxrss}")
"""


def run_limited(args: list[str], wall: float = 30.0, memory: int = 2048 * MB):
    """``python args...`` in a child under RLIMIT_AS = ``memory`` and a CPU
    limit: ``(exit code, stdout, stderr, wall seconds, peak RSS bytes)``.

    The child is forked by a small launcher, not by this process: Linux
    counts the memory of the process that forks into the child's peak RSS,
    and the test process grows with the tests before."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err, \
            tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report"
        started = time.monotonic()
        subprocess.run([sys.executable, "-c", LAUNCH, str(report), str(memory),
                        str(int(wall) + 1), *args], stdout=out, stderr=err,
                       stdin=subprocess.DEVNULL, cwd=ROOT, text=True, check=True)
        seconds = time.monotonic() - started
        out.seek(0)
        err.seek(0)
        code, maxrss = (int(v) for v in report.read_text().split())
        return code, out.read(), err.read(), seconds, maxrss * 1024


def _cli(*argv: str, **kw):
    return run_limited(["-m", "ltlsym.running.cli", *argv], **kw)


def _one_error(stderr: str) -> str:
    """The first line of a clean error (no traceback)."""
    assert "Traceback" not in stderr, stderr
    return stderr.splitlines()[0]


# --- deep formulas ---------------------------------------------------------------

DEEP_TEXTS = {
    "X nested 400 deep": "X " * 400 + "a",
    "a 500-long U chain": " U ".join(f"a{i}" for i in range(500)),
    "! x 5000": "!" * 5000 + "a",
}


@pytest.mark.parametrize("name", sorted(DEEP_TEXTS))
def test_deep_formula_on_the_command_line(name):
    """``ltlsym translate`` refuses formulas nested deeper than MAX_DEPTH:
    exit 2, the line and column of the operator that goes past it."""
    code, _, err, seconds, rss = _cli("translate", DEEP_TEXTS[name], wall=20,
                                      memory=1024 * MB)
    assert code == 2, err
    first = _one_error(err)
    assert first.startswith("ltlsym: syntax error at line 1, column ")
    assert f"expected at most {S.MAX_DEPTH} levels of nested operators" in first
    assert seconds < 20 and rss < 300 * MB


def test_deep_formula_in_a_spec(tmp_path):
    """A spec whose task is too deep is bad input like any syntax error."""
    spec = tmp_path / "deep.yaml"
    spec.write_text(textwrap.dedent(f"""\
        name: deep
        workspace:
          grid: {{rows: 2, cols: 2, moves: 4}}
        robots:
          r: {{start: 1}}
        task: "{'X ' * 400}r@2"
        """))
    code, _, err, _, _ = _cli("plan", str(spec), wall=20, memory=1024 * MB)
    assert code == 2, err
    first = _one_error(err)
    assert "task" in first and "column" in first


def test_parse_error_names_the_column():
    with pytest.raises(LtlSyntaxError) as info:
        parse("X " * 250 + "a")
    assert info.value.column == 2 * (250 - S.MAX_DEPTH) + 1
    parse("X " * (S.MAX_DEPTH - 1) + "a")  # at the bound: accepted


def test_formulas_built_in_code_are_checked():
    """translate and simplify refuse a formula built in code deeper than
    MAX_DEPTH with a clear InputError (exit code 2), not a RecursionError."""
    f = S.ap("a")
    for _ in range(S.MAX_DEPTH + 1):
        f = S.X(f)
    for call in (translate, simplify):
        with pytest.raises(S.FormulaTooDeep) as info:
            call(f)
        assert isinstance(info.value, InputError) and info.value.exit_code == 2
        assert f"at most {S.MAX_DEPTH}" in str(info.value)


def _chain(make, n):
    f = S.ap("a")
    for i in range(n):
        f = make(f, i)
    while f.depth > S.MAX_DEPTH:  # the deepest proper part within the bound
        f = max(f.args, key=lambda g: g.depth)
    return f


SHAPES = {
    "X": lambda f, i: S.X(f),
    "!": lambda f, i: S.Not(f),
    "U right": lambda f, i: S.U(S.ap(f"p{i % 5}"), f),
    "U left": lambda f, i: S.U(f, S.ap(f"p{i % 5}")),
    "F and": lambda f, i: S.F(S.And(S.ap(f"p{i % 7}"), f)) if i % 2
    else S.And(S.ap(f"q{i % 3}"), f),
    "<->": lambda f, i: S.Equiv(S.ap(f"p{i % 4}"), f),
    "G or X": lambda f, i: S.Or(S.Not(S.ap("a")), S.X(f)) if i % 2
    else S.G(f) if i % 50 == 0 else S.X(f),
    "and or": lambda f, i: S.And(S.ap(f"p{i % 6}"), f) if i % 2
    else S.Or(S.ap(f"q{i % 6}"), f),
    "R ->": lambda f, i: S.R(S.Implies(S.ap(f"p{i % 3}"), f), S.ap("b")),
    "M W": lambda f, i: S.M(f, S.ap("c")) if i % 2 else S.W(S.ap("d"), f),
}


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_every_layer_takes_the_deepest_accepted_formula(shape):
    """At depth MAX_DEPTH printing, parsing, NNF, simplification, the
    semantics and the translation (within a time limit) all work: no
    RecursionError anywhere."""
    f = _chain(SHAPES[shape], 2 * S.MAX_DEPTH)
    assert f.depth == S.MAX_DEPTH
    assert parse(str(f)) is f
    nnf(f)
    simplify(f)
    holds(f, [{"a"}], [{"b"}, set()])
    try:
        nba = translate(f, limits=Limits(timeout=1))
    except ResourceLimit:
        return
    nba.to_hoa()


# --- limits ------------------------------------------------------------------------


def _untils(n: int) -> S.Formula:
    """``(!r@1 U r@2) & (!r@3 U r@4) & ...``: 2^n subsets of pending goals."""
    return S.And(*(S.U(S.Not(S.ap(f"r@{2 * i + 1}")), S.ap(f"r@{2 * i + 2}"))
                   for i in range(n)))


def test_limits_reached_raise_resource_limit():
    """A memory cap already exceeded stops translation, simplification and
    HOA reading at once; a time limit stops a translation that blows up."""
    from ltlsym.automata.hoa import read_hoa

    f = _untils(3)
    for call in (lambda: translate(f, limits=Limits(max_memory=1)),
                 lambda: simplify(f, limits=Limits(max_memory=1)),
                 lambda: read_hoa(translate(f).to_hoa(), limits=Limits(max_memory=1))):
        with pytest.raises(ResourceLimit) as info:
            call()
        assert "memory limit" in str(info.value) and info.value.exit_code == 3
    with pytest.raises(ResourceLimit) as info:
        translate(_untils(12), limits=Limits(timeout=0.5))
    assert "time limit of 0.5 s" in str(info.value)


def test_forty_untils_stop_at_the_timeout(tmp_path):
    """``ltlsym plan --timeout 5`` on a 40-until task ends with exit 3 in about
    5 s: the translation checks the limit as it goes."""
    task = " & ".join(f"(!r@{2 * i + 1} U r@{2 * i + 2})" for i in range(40))
    spec = tmp_path / "untils.yaml"
    spec.write_text(textwrap.dedent(f"""\
        name: forty-untils
        workspace:
          grid: {{rows: 9, cols: 9, moves: 4}}
        robots:
          r: {{start: 81}}
        task: "{task}"
        """))
    code, out, err, seconds, rss = _cli("plan", str(spec), "--timeout", "5",
                                        wall=60, memory=2048 * MB)
    assert code == 3, err
    assert "Traceback" not in err
    assert "resource limit reached: time limit of 5 s" in out
    assert seconds < 12 and rss < 500 * MB


GROUP = """
import ltlsym.ltl.syntax as S
from ltlsym.automata.translate import translate
from ltlsym.ltl.simplify import simplify
n = 10000
meet = [S.And(*(S.ap(f"r{i}@{p}") for i in range(n))) for p in ("l1", "l2")]
phi = S.And(S.G(S.F(S.ap("r0@t"))), S.Or(S.G(S.F(meet[0])), S.G(S.F(meet[1]))))
simplify(phi)
nba = translate(phi)
print(nba.num_states, len(nba.edges))
"""


def test_ten_thousand_robots_in_one_group():
    """The group requirement of 10,000 robots (two meeting places; 20,000
    propositions) simplifies and translates in seconds, not forever: the
    simplifier compares only arguments that share propositions."""
    code, out, err, seconds, rss = run_limited(["-c", GROUP], wall=60,
                                               memory=2048 * MB)
    assert code == 0, err
    assert out.split() == ["3", "8"]
    assert seconds < 30 and rss < 800 * MB
