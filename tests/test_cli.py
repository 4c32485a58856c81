"""The ``ltlsym`` command through ``main([...])``: output and exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ltlsym.cli import main

SPECS = Path(__file__).resolve().parent.parent / "specs"
EXPLICIT = ["--engine", "explicit", "--no-prune"]

TINY = """\
name: tiny
workspace:
  regions: [a, b, c]
  edges: [[a, b], [b, c, 2]]
robots:
  r: {start: a}
task: G F r@c
expect: {satisfiable: true, cost: %s}
"""

UNSAT = """\
name: stuck
workspace:
  regions: [a, b]
  edges: [[a, b]]
  directed: true
  stay: false
robots:
  r: {start: a}
task: G F r@a
"""


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_translate_prints_hoa_by_default(capsys):
    assert main(["translate", "G F a & G F b"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("HOA: v1") and "Acceptance: 1 Inf(0)" in out
    assert out.rstrip().endswith("--END--")


def test_translate_stats_and_dot(capsys):
    assert main(["translate", "F a", "--stats"]) == 0
    out = capsys.readouterr().out
    for key in ("states:", "edges:", "accepting:", "seconds:"):
        assert key in out
    assert main(["translate", "F a", "--dot"]) == 0
    assert "digraph" in capsys.readouterr().out


def test_a_bad_formula_shows_the_caret_and_no_traceback(capsys):
    assert main(["translate", "G F (a &"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "column 9" in captured.err
    assert "\n  G F (a &\n" in captured.err and captured.err.rstrip().endswith("^")
    assert "Traceback" not in captured.err


def test_plan_prints_every_robot(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT]) == 0
    out = capsys.readouterr().out
    assert "cost 27 = prefix 15 + 1 x suffix 12" in out
    assert "optimum over the full model" in out
    for robot in ("r", "g", "b"):
        assert f"  {robot}  prefix: " in out
    assert out.count("suffix: (") == 3


def test_plan_alpha_option(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT, "--alpha", "10"]) == 0
    assert "cost 135 = prefix 15 + 10 x suffix 12" in capsys.readouterr().out


def test_plan_json(capsys, tmp_path):
    spec = write(tmp_path, "tiny.yaml", TINY % 6)
    assert main(["plan", spec, *EXPLICIT, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["spec"] == "tiny" and data["engine"] == "explicit"
    assert data["satisfiable"] is True and data["pruned"] is False
    # a -> b (1) -> c (2), then stay at c (1); entering b <-> c costs 1 + 4
    assert data["cost"] == 4 and data["robots"] == ["r"]
    assert data["prefix"][0] == {"r": "a"}
    for key in ("nba_states", "product_states", "seconds", "reachable_states"):
        assert key in data["stats"]


def test_plan_without_a_plan_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "stuck.yaml", UNSAT)
    assert main(["plan", spec, *EXPLICIT]) == 1
    out = capsys.readouterr().out
    assert "no plan exists" in out and "reachable product states" in out


def test_plan_bad_spec_exits_2(capsys, tmp_path):
    spec = write(tmp_path, "bad.yaml", TINY.replace("task:", "tusk:") % 1)
    assert main(["plan", spec, *EXPLICIT]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "tusk" in err and "Traceback" not in err


def test_plan_missing_file_exits_2(capsys, tmp_path):
    assert main(["plan", str(tmp_path / "nope.yaml"), *EXPLICIT]) == 2
    assert "no such file" in capsys.readouterr().err


def test_check_the_bundled_specs(capsys):
    assert main(["check", str(SPECS), *EXPLICIT]) == 0
    out = capsys.readouterr().out
    assert "paper-case-study" in out and "MISSED" not in out
    assert out.count("met") >= len(list(SPECS.glob("*.yaml")))


def test_check_goes_on_past_a_bad_file(capsys, tmp_path):
    write(tmp_path, "a_good.yaml", TINY % 4)
    write(tmp_path, "b_bad.yaml", "robots: [")
    write(tmp_path, "c_good.yaml", TINY.replace("name: tiny", "name: tiny2") % 4)
    assert main(["check", str(tmp_path), *EXPLICIT]) == 2
    out = capsys.readouterr().out
    assert "tiny " in out and "tiny2" in out
    bad = [line for line in out.splitlines() if "b_bad.yaml" in line]
    assert len(bad) == 1


def test_check_a_missed_expect_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "tiny.yaml", TINY % 5)
    assert main(["check", spec, *EXPLICIT]) == 1
    out = capsys.readouterr().out
    assert "MISSED" in out and "expected" in out


def test_check_unsatisfiable_without_expect_exits_1(capsys, tmp_path):
    spec = write(tmp_path, "stuck.yaml", UNSAT)
    assert main(["check", spec, *EXPLICIT]) == 1
    assert "no plan exists" in capsys.readouterr().out


@pytest.mark.parametrize("args", [["plan"], ["frobnicate"], ["plan", "x", "--engine",
                                                              "nope"]])
def test_usage_errors_exit_2(args):
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2


def test_plan_resource_limit_exits_3(capsys):
    assert main(["plan", str(SPECS / "paper.yaml"), *EXPLICIT,
                 "--timeout", "0.000001"]) == 3
    assert "resource limit" in capsys.readouterr().out
