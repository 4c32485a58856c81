"""The README's and docs' benchmark tables equal what benchmarks/tables.py
renders from benchmarks/results/*.json, and the script's own checks."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tables():
    spec = importlib.util.spec_from_file_location(
        "bench_tables", ROOT / "benchmarks" / "tables.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


tables = _tables()


def test_every_table_in_the_docs_is_current():
    assert tables.stale(tables.documents()) == []


def test_every_registered_table_appears_in_the_docs():
    used = {b.name for p in tables.documents() for b in tables.blocks(p.read_text())}
    assert used == set(tables.TABLES)


@pytest.mark.parametrize("x, text", [(0.0951, "0.095"), (0.5002, "0.50"),
                                     (1.0411, "1.04"), (99.553, "99.6"),
                                     (118.88, "119"), (0.0043, "0.0043")])
def test_seconds_as_the_docs_print_them(x, text):
    assert tables.secs(x) == text


def _doc(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "doc.md"
    path.write_text(f"# title\n\n<!-- table: maps -->\n{body}\n<!-- /table: maps -->\n"
                    "\nprose after\n")
    return path


def test_a_stale_table_is_found_and_rewritten(tmp_path):
    doc = _doc(tmp_path, "| an old | table |")
    assert len(tables.stale([doc])) == 1
    assert "doc.md:3: table 'maps' is stale" in tables.stale([doc])[0]
    doc.write_text(tables.regenerate(doc.read_text()))
    assert tables.stale([doc]) == []
    text = doc.read_text()
    assert text.startswith("# title\n\n<!-- table: maps -->\n| pixels |")
    assert text.endswith("<!-- /table: maps -->\n\nprose after\n")


def test_a_table_follows_its_json(tmp_path):
    """A changed figure in the JSON changes the table, and only that cell."""
    data = json.loads((tables.RESULTS / "maps.json").read_text())
    data["rows"][0]["regions"] = 123456
    (tmp_path / "maps.json").write_text(json.dumps(data))
    old = tables.render("maps").split("\n")
    new = tables.render("maps", tmp_path).split("\n")
    changed = [(a, b) for a, b in zip(old, new, strict=True) if a != b]
    assert len(changed) == 1 and changed[0][1].endswith("| 123,456 |")


@pytest.mark.parametrize("text, message", [
    ("<!-- table: nosuch -->\n<!-- /table: nosuch -->", "unknown table 'nosuch'"),
    ("<!-- table: maps -->\nx", "has no end marker"),
    ("x\n<!-- /table: maps -->", "without its begin marker"),
    ("<!-- table: maps -->\n<!-- table: paper -->", "begins inside table 'maps'"),
])
def test_bad_markers_are_refused_with_the_line(text, message):
    with pytest.raises(tables.TableError, match=message):
        tables.blocks(text, "doc.md")


def test_a_missing_field_names_the_file(tmp_path):
    (tmp_path / "maps.json").write_text('{"rows": [{"pixels": "1x1"}]}')
    with pytest.raises(tables.TableError, match=r"maps\.json: table 'maps': missing"):
        tables.render("maps", tmp_path)


def test_the_command_exit_codes(tmp_path):
    """--check: 0 current, 1 stale (file and line on stderr), 2 bad input."""
    script = [sys.executable, str(ROOT / "benchmarks" / "tables.py")]

    def run(*args):
        return subprocess.run([*script, *args], capture_output=True, text=True)

    doc = _doc(tmp_path, tables.render("maps"))
    assert run("--check", str(doc)).returncode == 0
    stale = _doc(tmp_path, "| old |")
    out = run("--check", str(stale))
    assert out.returncode == 1 and "doc.md:3: table 'maps' is stale" in out.stderr
    assert stale.read_text().count("| old |") == 1  # --check changes nothing
    out = run("--check", "--results", str(tmp_path), str(stale))
    assert out.returncode == 2 and "maps.json: cannot read" in out.stderr
    assert run(str(stale)).returncode == 0 and tables.stale([stale]) == []
