"""Plan pictures: a valid PNG of the paper case, one line per prefix/suffix."""

from __future__ import annotations

import itertools
import math
import struct
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

import ltlsym  # noqa: E402
from ltlsym import viz  # noqa: E402

SPECS = Path(__file__).resolve().parent.parent / "specs"
ENGINE = "explicit"


@pytest.fixture(scope="module")
def paper():
    problem = ltlsym.load_spec(SPECS / "paper.yaml")
    return problem, ltlsym.solve(problem, engine=ENGINE, prune=False)


def png_size(data: bytes) -> tuple[int, int]:
    """Width and height from the IHDR chunk, after checking the signature."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    length, kind = struct.unpack(">I4s", data[8:16])
    assert kind == b"IHDR" and length == 13
    return struct.unpack(">II", data[16:24])


def path_lines(fig) -> dict[str, list]:
    out: dict[str, list] = {}
    for ax in fig.axes:
        for line in ax.lines:
            gid = line.get_gid() or ""
            if gid.startswith(("prefix:", "suffix:")):
                out.setdefault(gid, []).append(line)
    return out


def test_paper_picture_is_a_png_with_one_line_per_prefix_and_suffix(paper, tmp_path):
    problem, result = paper
    out = tmp_path / "plan.png"
    fig = viz.plot_plan(problem, result, out)
    width, height = png_size(out.read_bytes())
    assert width >= 400 and height >= 400
    lines = path_lines(fig)
    plan = result.plan
    expected = {f"suffix:{r}" for r in problem.robots}
    expected |= {f"prefix:{r}" for r in problem.robots if plan.path_of(r)[0]}
    assert set(lines) == expected
    assert all(len(v) == 1 for v in lines.values())
    for r in problem.robots:
        (suffix,) = lines[f"suffix:{r}"]
        assert suffix.get_linestyle() == "--"
        if f"prefix:{r}" in lines:
            assert lines[f"prefix:{r}"][0].get_linestyle() == "-"


def test_lines_follow_the_plan_with_a_per_robot_offset(paper):
    problem, result = paper
    fig = viz.plan_figure(problem, result)
    lines = path_lines(fig)
    pos = viz.positions(problem.wts["r"])
    shifts = []
    for r in problem.robots:
        pre, suf = result.plan.path_of(r)
        (line,) = lines[f"suffix:{r}"]
        xs, ys = line.get_data()
        loop = suf + [suf[0]]
        dx = [x - pos[q][0] for x, q in zip(xs, loop, strict=True)]
        dy = [y - pos[q][1] for y, q in zip(ys, loop, strict=True)]
        assert max(dx) - min(dx) < 1e-9 and max(dy) - min(dy) < 1e-9
        assert abs(dx[0]) < 0.5
        shifts.append(dx[0])
        if pre:
            (pline,) = lines[f"prefix:{r}"]
            px, _ = pline.get_data()
            assert len(px) == len(pre) + 1  # the prefix ends where the suffix starts
    assert len(set(shifts)) == len(problem.robots)  # overlapping paths stay apart


def test_meetings_and_meeting_regions_are_marked(paper):
    problem, result = paper
    fig = viz.plan_figure(problem, result)
    met = viz.meetings(problem, result.plan)
    assert met and set(met) <= {17, 19}
    (ax,) = fig.axes
    stars = [c for c in ax.collections if c.get_gid() == "meetings"]
    assert len(stars) == 1 and len(stars[0].get_offsets()) == len(met)
    starts = sorted(c.get_gid() for c in ax.collections
                    if (c.get_gid() or "").startswith("start:"))
    assert starts == sorted(f"start:{r}" for r in problem.robots)
    texts = {t.get_text() for t in ax.texts}
    assert {"1", "13", "25"} <= texts and "7" not in texts  # 7 is an obstacle


def test_graph_workspace_and_heterogeneous_team(tmp_path):
    for name in ("warehouse", "heterogeneous"):
        problem = ltlsym.load_spec(SPECS / f"{name}.yaml")
        result = ltlsym.solve(problem, engine=ENGINE, prune=False)
        fig = viz.plot_plan(problem, result, tmp_path / f"{name}.png")
        assert png_size((tmp_path / f"{name}.png").read_bytes())[0] >= 400
        names = {g.split(":")[1] for g in path_lines(fig)}
        assert names == set(problem.robots)
        assert len(fig.axes) == len(viz.panels(problem))


def test_no_plan_draws_the_workspace_only(tmp_path):
    problem = ltlsym.load_spec(SPECS / "walled.yaml")
    result = ltlsym.solve(problem, engine=ENGINE, prune=False, explain=True)
    fig = viz.plot_plan(problem, result, tmp_path / "walled.png")
    assert path_lines(fig) == {}
    starts = {c.get_gid() for ax in fig.axes for c in ax.collections}
    assert {"start:r", "start:s"} <= starts
    assert "no plan exists" in fig._suptitle.get_text()
    assert "F r@16" in fig._suptitle.get_text()


def test_animation_steps_through_prefix_and_two_turns(paper, tmp_path):
    from PIL import Image

    problem, result = paper
    out = tmp_path / "plan.gif"
    viz.animate_plan(problem, result, out, dpi=40)
    assert out.read_bytes()[:6] == b"GIF89a"
    plan = result.plan
    with Image.open(out) as im:
        n = im.n_frames
    # Pillow merges identical consecutive frames; never more than the steps.
    steps = len(viz.frames(plan))
    assert steps == len(plan.prefix) + 2 * len(plan.suffix) + 1
    assert 2 <= n <= steps


def test_cli_plot_and_animate(tmp_path, capsys):
    from ltlsym.cli import main

    png, gif = tmp_path / "p.png", tmp_path / "p.gif"
    code = main(["plan", str(SPECS / "relay.yaml"), "--engine", ENGINE,
                 "--plot", str(png), "--animate", str(gif)])
    assert code == 0
    assert png_size(png.read_bytes())[0] >= 400
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert f"picture: {png}" in capsys.readouterr().err


def test_spring_layout_separates_nodes():
    nodes = list(range(8))
    edges = [(k, (k + 1) % 8) for k in nodes] + [(0, 4)]
    pos = viz.spring_layout(nodes, edges)
    gaps = [math.dist(a, b) for a, b in itertools.combinations(pos.values(), 2)]
    assert len(pos) == 8 and min(gaps) > 0.1 * max(gaps)


def test_missing_matplotlib_gives_a_clear_error(monkeypatch, paper):
    problem, result = paper
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(viz.PlotUnavailable, match=r"ltlsym\[plot\]"):
        viz.plan_figure(problem, result)
