"""Plan pictures: a valid PNG of the paper case, one line per prefix/suffix,
suffix lanes that stay visible when a robot retraces its path, names clear of
label boxes, stars inside their regions, a loop per stay, and an animation
whose named markers, captions and meeting rings follow the plan."""

from __future__ import annotations

import itertools
import math
import struct
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

import ltlsym  # noqa: E402
from ltlsym.outputs import viz  # noqa: E402

SPECS = Path(__file__).resolve().parent.parent / "specs"
ENGINE = "explicit"
PLANNED = ("paper", "warehouse", "relay", "heterogeneous", "euclidean",
           "already-there")
UNPLANNED = ("walled", "oneway")


def solved(name: str):
    problem = ltlsym.load_spec(SPECS / f"{name}.yaml")
    return problem, ltlsym.solve(problem, engine=ENGINE, prune=False, explain=True)


@pytest.fixture(scope="module")
def cases():
    """Every bundled spec, solved once, with its picture drawn once."""
    out = {}
    for name in PLANNED + UNPLANNED:
        problem, result = solved(name)
        fig = viz.plan_figure(problem, result)
        fig.canvas.draw()  # text boxes are placed at draw time
        out[name] = (problem, result, fig)
    return out


@pytest.fixture(scope="module")
def paper(cases):
    return cases["paper"][:2]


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


def by_gid(ax, prefix: str) -> dict[str, object]:
    """The artists of ``ax`` whose gid starts with ``prefix``, by gid."""
    arts = [*ax.patches, *ax.texts, *ax.collections, *ax.lines]
    return {a.get_gid(): a for a in arts if (a.get_gid() or "").startswith(prefix)}


def panel_of(problem, fig, robot: str):
    """The axes, wTS and positions of the panel that draws ``robot``."""
    for ax, (wts, robots) in zip(fig.axes, viz.panels(problem), strict=True):
        if robot in robots:
            return ax, wts, viz.positions(wts)
    raise AssertionError(robot)


def look_of(problem, wts, pos, robot: str) -> viz.Pen:
    robots = next(rs for w, rs in viz.panels(problem) if w is wts)
    return viz.pens(problem, wts, robots, viz._unit(pos, wts))[robot]


def moves(path) -> list[tuple]:
    return [(a, b) for a, b in itertools.pairwise(path) if a != b]


# --- the picture as a whole ----------------------------------------------------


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


def test_prefix_follows_the_plan_with_a_per_robot_offset(paper):
    problem, result = paper
    fig = viz.plan_figure(problem, result)
    lines = path_lines(fig)
    pos = viz.positions(problem.wts["r"])
    shifts = []
    for r in problem.robots:
        pre, suf = result.plan.path_of(r)
        (line,) = lines[f"prefix:{r}"]
        xs, ys = line.get_data()
        path = pre + [suf[0]]  # the prefix ends where the suffix starts
        assert len(xs) == len(path)
        dx = [x - pos[q][0] for x, q in zip(xs, path, strict=True)]
        dy = [y - pos[q][1] for y, q in zip(ys, path, strict=True)]
        assert max(dx + dy) - min(dx + dy) < 1e-9 and abs(dx[0]) < 0.5
        shifts.append(dx[0])
    assert len(set(shifts)) == len(problem.robots)  # overlapping paths stay apart


@pytest.mark.parametrize("name", PLANNED)
def test_every_suffix_move_runs_in_its_right_hand_lane(cases, name):
    """Each move a -> b of the suffix is a dashed segment parallel to a -> b,
    ``lane`` to the right of the robot's centre line, covering the move."""
    problem, result, fig = cases[name]
    for r in problem.robots:
        ax, wts, pos = panel_of(problem, fig, r)
        look = look_of(problem, wts, pos, r)
        (line,) = path_lines(fig)[f"suffix:{r}"]
        assert line.get_linestyle() == "--"
        pts = list(zip(*line.get_data(), strict=True))
        _, suf = result.plan.path_of(r)
        for a, b in moves(suf + [suf[0]]):
            assert any(_in_lane(seg, pos[a], pos[b], look) for seg in
                       itertools.pairwise(pts)), (name, r, a, b)


def _in_lane(seg, a, b, look) -> bool:
    (p, q), d = seg, (b[0] - a[0], b[1] - a[1])
    length = math.hypot(*d)
    e = (q[0] - p[0], q[1] - p[1])
    if abs(d[0] * e[1] - d[1] * e[0]) > 1e-6 * length * math.hypot(*e) \
            or d[0] * e[0] + d[1] * e[1] <= 0:
        return False  # not parallel, or the other way
    base = (a[0] + look.shift, a[1] + look.shift)
    side = (d[0] * (p[1] - base[1]) - d[1] * (p[0] - base[0])) / length
    along = [((x - base[0]) * d[0] + (y - base[1]) * d[1]) / length**2
             for x, y in (p, q)]
    return abs(side + look.lane) < 1e-6 and min(along) < 0.5 < max(along)


@pytest.mark.parametrize("name", PLANNED)
def test_retraced_and_shared_edges_keep_every_path_visible(cases, name):
    """A suffix move and its way back, and a prefix and a suffix over one
    edge, never lie on top of each other: in display pixels they are further
    apart than half their line widths added."""
    problem, result, fig = cases[name]
    checked = 0
    for r in problem.robots:
        ax, _, _ = panel_of(problem, fig, r)
        pieces = []
        for line in (path_lines(fig).get(f"prefix:{r}", [])
                     + path_lines(fig)[f"suffix:{r}"]):
            width = line.get_linewidth() * fig.dpi / 72
            pts = ax.transData.transform(list(zip(*line.get_data(), strict=True)))
            pieces += [(line.get_gid()[0], width, p, q)
                       for p, q in itertools.pairwise(pts)
                       if math.dist(p, q) > 10]  # moves, not corner connectors
        for (k1, w1, p1, q1), (k2, w2, p2, q2) in itertools.combinations(pieces, 2):
            suffix_back = k1 == k2 == "s" and _reversed(p1, q1, p2, q2)
            if _overlap(p1, q1, p2, q2) and (k1 != k2 or suffix_back):
                assert _gap(p1, q1, p2) >= (w1 + w2) / 2, (name, r, p1, q1, p2, q2)
                checked += 1
    if name == "warehouse":  # f1 to shelf_a and back, f2 to shelf_b and back and
        assert checked >= 3  # charger <-> aisle: each retraced edge stays visible


def _reversed(p1, q1, p2, q2) -> bool:
    return (q1[0] - p1[0]) * (q2[0] - p2[0]) + (q1[1] - p1[1]) * (q2[1] - p2[1]) < 0


def _overlap(p1, q1, p2, q2) -> bool:
    """Parallel segments whose projections on each other overlap."""
    d1, d2 = q1 - p1, q2 - p2
    if abs(d1[0] * d2[1] - d1[1] * d2[0]) > 1e-3 * math.hypot(*d1) * math.hypot(*d2):
        return False
    t = sorted(((p - p1) @ d1) / (d1 @ d1) for p in (p2, q2))
    return t[0] < 0.9 and t[1] > 0.1 and _gap(p1, q1, p2) < 30


def _gap(p1, q1, p2) -> float:
    d = q1 - p1
    return abs(d[0] * (p2[1] - p1[1]) - d[1] * (p2[0] - p1[0])) / math.hypot(*d)


def test_lanes_put_a_move_and_its_way_back_side_by_side():
    there, back = viz.lanes([(0.0, 0.0), (2.0, 0.0), (0.0, 0.0)], 0.1)
    assert there == ((0.0, -0.1), (2.0, -0.1)) and back == ((2.0, 0.1), (0.0, 0.1))
    assert viz.lanes([(1.0, 1.0), (1.0, 1.0)], 0.1) == []  # a stay is no move
    square = viz.lanes([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], 0.1)
    corners = viz.polyline(square, closed=True)
    assert corners[0] == corners[-1]
    assert all(max(abs(x - 0.5), abs(y - 0.5)) == pytest.approx(0.6)
               for x, y in corners)  # mitred: a square 0.1 outside the path


# --- names, stars, stays -----------------------------------------------------


@pytest.mark.parametrize("name", PLANNED + UNPLANNED)
def test_robot_names_are_clear_of_label_boxes_and_texts(cases, name):
    problem, _, fig = cases[name]
    renderer = fig.canvas.get_renderer()
    seen = set()
    for ax, (wts, _) in zip(fig.axes, viz.panels(problem), strict=True):
        names = by_gid(ax, "name:")
        boxes = [t.get_bbox_patch().get_window_extent(renderer) for t in ax.texts
                 if t.get_bbox_patch() is not None]
        assert bool(boxes) == (wts.layout["kind"] != "grid")  # graph ids are boxed
        others = [t.get_window_extent(renderer) for t in ax.texts
                  if t.get_text() and t.get_gid() not in names]
        for gid, text in names.items():
            box = text.get_window_extent(renderer)
            assert text.get_text() == gid.split(":", 1)[1]
            assert ax.bbox.contains(*box.p0) and ax.bbox.contains(*box.p1)
            assert not any(box.overlaps(b) for b in boxes + others), (name, gid)
            assert not any(box.overlaps(n.get_window_extent(renderer))
                           for g, n in names.items() if g != gid)
            seen.add(gid)
    assert seen == {f"name:{r}" for r in problem.robots}


def test_names_go_round_a_node_id_box():
    """A name beside a start dot that sits on a node's id box moves clear."""
    problem, result = solved("warehouse")
    fig = viz.plan_figure(problem, result)
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    (ax,) = fig.axes
    ids = by_gid(ax, "id:")
    for r in problem.robots:
        name = by_gid(ax, f"name:{r}")[f"name:{r}"]
        pre, suf = result.plan.path_of(r)
        start = (pre or suf)[0]
        box = ids[f"id:{start}"].get_bbox_patch().get_window_extent(renderer)
        dot = ax.transData.transform(by_gid(ax, f"start:{r}")[f"start:{r}"]
                                     .get_offsets()[0])
        assert not name.get_window_extent(renderer).overlaps(box)
        assert math.dist(dot, name.get_window_extent(renderer).get_points().mean(0)) \
            < 40  # still beside its own dot


@pytest.mark.parametrize("name", PLANNED)
def test_meeting_stars_sit_inside_their_regions(cases, name):
    problem, result, fig = cases[name]
    met = viz.meetings(problem, result.plan)
    assert met
    for ax in fig.axes:
        regions, stars = by_gid(ax, "region:"), by_gid(ax, "meeting:")
        assert set(stars) == {f"meeting:{q}" for q in met if f"region:{q}" in regions}
        for gid, star in stars.items():
            cell = regions["region:" + gid.split(":", 1)[1]]
            corners = star.get_path().vertices
            assert len(corners) >= 10  # a five-pointed star
            for xy in ax.transData.transform(corners):
                assert cell.contains_point(xy), (name, gid, xy)
    assert sum(len(by_gid(ax, "meeting:")) for ax in fig.axes) >= len(met)


def expected_stays(path) -> dict:
    out: dict = {}
    for a, b in zip(path, path[1:], strict=False):
        if a == b:
            out[a] = out.get(a, 0) + 1
    return out


@pytest.mark.parametrize("name", PLANNED)
def test_a_loop_marks_every_stay_with_its_count(cases, name):
    """Each (robot, phase, region) with stays has one loop touching the robot's
    path point (solid in the prefix, dashed in the suffix), and a count
    ``×n`` when there are n > 1 stays; no loop where the robot never stays."""
    problem, result, fig = cases[name]
    for r in problem.robots:
        ax, wts, pos = panel_of(problem, fig, r)
        look = look_of(problem, wts, pos, r)
        pre, suf = result.plan.path_of(r)
        want = {("prefix", q): n for q, n in expected_stays(pre + [suf[0]]).items()}
        want |= {("suffix", q): n for q, n in expected_stays(suf + [suf[0]]).items()}
        loops, counts = by_gid(ax, f"stay:{r}:"), by_gid(ax, f"stays:{r}:")
        assert set(loops) == {f"stay:{r}:{p}:{q}" for p, q in want}
        assert set(counts) == {f"stays:{r}:{p}:{q}" for (p, q), n in want.items()
                               if n > 1}
        for (phase, q), n in want.items():
            loop = loops[f"stay:{r}:{phase}:{q}"]
            point = (pos[q][0] + look.shift, pos[q][1] + look.shift)
            assert math.dist(loop.center, point) == pytest.approx(loop.radius)
            assert (loop.get_linestyle() == "-") == (phase == "prefix")
            if n > 1:
                assert counts[f"stays:{r}:{phase}:{q}"].get_text() == f"×{n}"


def test_the_bundled_plans_have_stays_to_draw(cases):
    """The stay test above is not vacuous: prefix and suffix stays, and
    counts above one, all occur in the bundled plans."""
    gids = [g for _, _, fig in cases.values() for ax in fig.axes
            for g in by_gid(ax, "stay")]
    assert any(":prefix:" in g for g in gids) and any(":suffix:" in g for g in gids)
    assert any(g.startswith("stays:") for g in gids)


def test_meetings_and_meeting_regions_are_marked(paper):
    problem, result = paper
    fig = viz.plan_figure(problem, result)
    met = viz.meetings(problem, result.plan)
    assert met and set(met) <= {17, 19}
    (ax,) = fig.axes
    assert set(by_gid(ax, "meeting:")) == {f"meeting:{q}" for q in met}
    assert set(by_gid(ax, "start:")) == {f"start:{r}" for r in problem.robots}
    texts = {t.get_text() for t in ax.texts}
    assert {"1", "13", "25"} <= texts and "7" not in texts  # 7 is an obstacle
    fills = {g: p.get_facecolor()[:3] for g, p in by_gid(ax, "region:").items()}
    assert fills["region:17"] == fills["region:19"] != fills["region:1"]


def test_workspace_background_stands_alone():
    """draw_workspace draws regions, ids and labels and nothing of a plan."""
    from matplotlib.figure import Figure

    problem = ltlsym.load_spec(SPECS / "warehouse.yaml")
    wts = problem.wts["f1"]
    pos = viz.positions(wts)
    ax = Figure().subplots()
    viz.draw_workspace(ax, wts, {"charger"}, pos, 1.0)
    assert set(by_gid(ax, "region:")) == {f"region:{q}" for q in wts.regions}
    assert set(by_gid(ax, "id:")) == {f"id:{q}" for q in wts.regions}
    assert set(by_gid(ax, "label:")) == {f"label:{q}" for q in wts.labels}
    assert not ax.lines and not by_gid(ax, "name:")


def test_graph_workspace_and_heterogeneous_team(cases, tmp_path):
    for name in ("warehouse", "heterogeneous"):
        problem, result, _ = cases[name]
        fig = viz.plot_plan(problem, result, tmp_path / f"{name}.png")
        assert png_size((tmp_path / f"{name}.png").read_bytes())[0] >= 400
        names = {g.split(":")[1] for g in path_lines(fig)}
        assert names == set(problem.robots)
        assert len(fig.axes) == len(viz.panels(problem))


def test_no_plan_draws_the_workspace_only(cases, tmp_path):
    problem, result, _ = cases["walled"]
    fig = viz.plot_plan(problem, result, tmp_path / "walled.png")
    assert path_lines(fig) == {}
    starts = {c.get_gid() for ax in fig.axes for c in ax.collections}
    assert {"start:r", "start:s"} <= starts
    assert "no plan exists" in fig._suptitle.get_text()
    assert "F r@16" in fig._suptitle.get_text()


# --- the animation -------------------------------------------------------------


def expected_phase(plan, k: int) -> str:
    """Where frame ``k`` of two turns is: prefix, turn 1, turn 2, or the return."""
    n_pre, n_suf = len(plan.prefix), len(plan.suffix)
    if k < n_pre:
        return "prefix"
    if k < n_pre + n_suf:
        return "suffix turn 1,"
    if k < n_pre + 2 * n_suf:
        return "suffix turn 2,"
    return "suffix turn 2 done"


def groups_meeting(problem, plan, joint) -> set:
    at = dict(zip(plan.robots, joint, strict=True))
    return {q for g in problem.groups for q in g.meet_at
            if all(at[r] == q for r in g.robots)}


@pytest.mark.parametrize("name", PLANNED)
def test_frame_captions_follow_the_plan(cases, name):
    problem, result, _ = cases[name]
    plan = result.plan
    steps = viz.frames(plan)
    captions = viz.frame_captions(problem, plan)
    assert steps == list(plan.prefix) + list(plan.suffix) * 2 + [plan.suffix[0]]
    assert len(captions) == len(steps)
    last = len(steps) - 1
    for k, (joint, caption) in enumerate(zip(steps, captions, strict=True)):
        assert caption.startswith(f"step {k} of {last}: {expected_phase(plan, k)}")
        assert ("turn 3" not in caption) and ("meet at" in caption) == bool(
            groups_meeting(problem, plan, joint))
    assert "done, back at its first state" in captions[-1]


@pytest.mark.parametrize("name", ["paper", "warehouse", "relay", "heterogeneous"])
def test_animation_markers_names_rings_and_captions(cases, name):
    problem, result, _ = cases[name]
    plan = result.plan
    shown = viz.film(problem, result)
    steps = viz.frames(plan)
    assert shown.captions == viz.frame_captions(problem, plan)
    fig = shown.figure
    caption = next(t for t in fig.texts if t.get_gid() == "caption")
    rings_seen = 0
    for k, joint in enumerate(steps):
        shown.update(k)
        assert caption.get_text() == shown.captions[k]
        meet = groups_meeting(problem, plan, joint)
        for ax, (wts, robots) in zip(fig.axes, viz.panels(problem), strict=True):
            pos = viz.positions(wts)
            for r in robots:
                dot, label = by_gid(ax, f"robot:{r}")[f"robot:{r}"], \
                    by_gid(ax, f"robot-name:{r}")[f"robot-name:{r}"]
                q = joint[plan.robots.index(r)]
                look = look_of(problem, wts, pos, r)
                xy = (pos[q][0] + look.shift, pos[q][1] + look.shift)
                assert tuple(dot.get_offsets()[0]) == pytest.approx(xy)
                assert label.get_text() == r
                assert label.get_position() == pytest.approx(xy)
            for gid, ring in by_gid(ax, "meeting-now:").items():
                q = next(q for q in pos if f"meeting-now:{q}" == gid)
                assert ring.get_visible() == (q in meet), (k, gid)
                rings_seen += ring.get_visible()
        assert (caption.get_color() == viz.HIGHLIGHT) == bool(meet)
    assert rings_seen >= 2  # a meeting on each of the two turns


def test_animation_gif_shows_every_step_and_rings_the_meetings(paper, tmp_path):
    import numpy as np
    from PIL import Image

    problem, result = paper
    out = tmp_path / "plan.gif"
    viz.animate_plan(problem, result, out, dpi=40)
    assert out.read_bytes()[:6] == b"GIF89a"
    plan = result.plan
    steps = viz.frames(plan)
    assert len(steps) == len(plan.prefix) + 2 * len(plan.suffix) + 1
    ring = tuple(int(viz.HIGHLIGHT[i:i + 2], 16) for i in (1, 3, 5))
    with Image.open(out) as im:
        assert im.n_frames == len(steps)  # every caption differs: no frame merged
        for k, joint in enumerate(steps):
            im.seek(k)
            rgb = np.asarray(im.convert("RGB"), dtype=int)
            near = int((np.abs(rgb - ring).sum(axis=2) < 60).sum())
            assert (near > 20) == bool(groups_meeting(problem, plan, joint)), k


def test_cli_plot_and_animate(tmp_path, capsys):
    from ltlsym.running.cli import main

    png, gif = tmp_path / "p.png", tmp_path / "p.gif"
    code = main(["plan", str(SPECS / "relay.yaml"), "--engine", ENGINE,
                 "--plot", str(png), "--animate", str(gif)])
    assert code == 0
    assert png_size(png.read_bytes())[0] >= 400
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert f"picture: {png}" in capsys.readouterr().err


def test_no_plan_cannot_be_animated(cases, tmp_path):
    problem, result, _ = cases["oneway"]
    with pytest.raises(ValueError, match="no plan to animate"):
        viz.animate_plan(problem, result, tmp_path / "x.gif")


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


# --- large workspaces: coarser, never larger ----------------------------------------


def grid_problem(rows: int, cols: int, labels: int = 0, meet: int = 0):
    """One robot round the border of a ``rows x cols`` grid; ``labels``
    regions labelled (two names), ``meet`` meeting regions for a pair."""
    import yaml

    names = {q: (["a"] if q % 2 else ["b"]) for q in range(2, 2 + labels)}
    data = {"workspace": {"grid": {"rows": rows, "cols": cols}, "labels": names},
            "robots": {"r0": {"start": 1}, "r1": {"start": 1}},
            "task": f"G F r0@{rows * cols} & G F r0@1"}
    if meet:
        data["groups"] = [{"robots": ["r0", "r1"],
                           "meet_at": list(range(1, 1 + meet))}]
    return ltlsym.model.problem_from_dict(yaml.safe_load(yaml.safe_dump(data)),
                                          "grid")


def test_the_picture_size_fits_the_caps_whatever_the_workspace():
    for sizes in ([(4.0, 4.0)], [(300.0, 4.0)], [(24.0, 24.0)] * 6,
                  [(1e4, 1e4)]):
        for dpi in (40, 80, 150, 600):
            w, h, scale = viz.figure_inches(sizes, dpi)
            assert 0 < scale <= 1
            assert max(w, h) * dpi <= viz.MAX_SIDE + 1e-6
            assert w * h * dpi * dpi <= viz.MAX_PIXELS * (1 + 1e-9)
    assert viz.figure_inches([(4.0, 4.0)], 150)[2] == 1  # small: as it was


@pytest.mark.parametrize("rows, cols", [(120, 120), (1, 3000), (60, 700)])
def test_a_large_grid_is_one_mesh_without_ids(rows, cols, tmp_path):
    problem = grid_problem(rows, cols, labels=viz.MAX_TEXTS + 10, meet=30)
    result = ltlsym.solve(problem, engine=ENGINE)
    png = tmp_path / "big.png"
    fig = viz.plot_plan(problem, result, png)
    (ax,) = fig.axes
    mesh = by_gid(ax, "grid:cells")
    assert len(mesh) == 1 and not by_gid(ax, "region:") and not by_gid(ax, "id:")
    shades = viz.grid_shades(problem.wts["r0"], viz.meeting_regions(problem))
    assert shades.shape == (rows, cols) and (shades == 2).sum() == 30
    assert set(by_gid(ax, "place:")) == {"place:a", "place:b"}  # each name once
    assert not by_gid(ax, "label:")
    assert viz.artist_count(fig) <= viz.MAX_ARTISTS
    width, height = png_size(png.read_bytes())
    assert max(width, height) <= viz.MAX_SIDE
    assert width * height <= viz.MAX_PIXELS


def test_a_large_graph_is_one_scatter_and_a_large_unplaced_graph_a_circle():
    from ltlsym.model import WTS

    n = viz.MAX_CELL_PATCHES + 100
    moves = tuple((q, q % n + 1, 1) for q in range(1, n + 1))
    placed = WTS(tuple(range(1, n + 1)), 1, moves, {},
                 {"coords": {q: (q % 71, q // 71) for q in range(1, n + 1)}})
    ax = viz._mpl()[0]().subplots()
    pos = viz.positions(placed)
    viz.draw_workspace(ax, placed, set(), pos, 1.0)
    assert list(by_gid(ax, "graph:nodes")) == ["graph:nodes"]
    assert not by_gid(ax, "region:") and not by_gid(ax, "id:")
    unplaced = WTS(tuple(range(1, n + 1)), 1, moves, {}, {})
    ring = viz.positions(unplaced)  # no force layout: a circle, at once
    radii = {round(math.hypot(*xy), 6) for xy in ring.values()}
    assert len(radii) == 1


def test_arrows_and_stays_are_spread_over_a_long_plan():
    assert viz.spread(list(range(10)), 20) == list(range(10))
    picked = viz.spread(list(range(1000)), 7)
    assert len(picked) == 7 and picked[0] == 0 and picked == sorted(picked)
    gaps = {b - a for a, b in itertools.pairwise(picked)}
    assert max(gaps) - min(gaps) <= 1


def test_a_figure_over_the_artist_cap_is_refused(monkeypatch, tmp_path, capsys):
    from ltlsym.running.cli import main

    monkeypatch.setattr(viz, "MAX_ARTISTS", 10)
    png = tmp_path / "p.png"
    code = main(["plan", str(SPECS / "paper.yaml"), "--engine", ENGINE,
                 "--plot", str(png)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not png.exists()
    assert err[-1].startswith("ltlsym: the picture would have ")
    assert err[-1].endswith("artists, more than the cap of 10: draw a smaller team "
                            "or workspace, or leave out --plot / --animate")


def test_an_animation_over_the_frame_cap_is_refused(monkeypatch, tmp_path, capsys):
    from ltlsym.running.cli import main

    monkeypatch.setattr(viz, "MAX_FRAMES", 5)
    gif = tmp_path / "p.gif"
    code = main(["plan", str(SPECS / "paper.yaml"), "--engine", ENGINE,
                 "--animate", str(gif)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not gif.exists()
    assert err[-1].startswith("ltlsym: the animation would have ")
    assert err[-1].endswith("frames, more than the cap of 5: draw the plan with "
                            "--plot instead")


def test_the_frames_of_an_animation_share_a_pixel_budget(paper, monkeypatch):
    problem, result = paper
    n = len(viz.frames(result.plan))
    monkeypatch.setattr(viz, "MAX_FILM_PIXELS", 200_000 * n)
    fig = viz.film(problem, result, dpi=80).figure
    w, h = fig.get_size_inches()
    assert w * h * 80 * 80 <= 200_000 * (1 + 1e-9)


def test_drawing_checks_the_limits(paper, tmp_path):
    from ltlsym.errors import ResourceLimit
    from ltlsym.limits import Limits

    problem, result = paper
    spent = Limits(timeout=0.0)
    for draw in (viz.plot_plan, viz.animate_plan):
        out = tmp_path / ("x.png" if draw is viz.plot_plan else "x.gif")
        with pytest.raises(ResourceLimit, match="time limit of 0 s"):
            draw(problem, result, out, limits=spent)
        assert not out.exists()
