"""Plan pictures: the workspace, each robot's prefix and suffix, stays, meetings.

The paper's Fig. 2, better: grid cells (or a graph drawn from its coordinates,
else a spring layout), obstacles, region ids, labelled places, the
communication regions highlighted; each robot's ``prefix`` as a solid line and
its ``suffix`` as a dashed loop, offset a little per robot so shared cells stay
visible. Every move of the suffix runs in the lane to the right of its
direction, so a suffix that goes back and forth shows two dashed lanes and a
prefix over the same edge runs between them. A stay is a small loop at the
region (solid in the prefix, dashed in the suffix) with the number of stays
beside it when there is more than one; meetings of the suffix are stars inside
their regions; each robot's name stands at its start, clear of region ids and
labels. Headless: figures are built on matplotlib's Agg canvas, never through
``pyplot``. Optional extra ``plot`` (matplotlib).

Artists carry gids, so scripts (and tests) can find them: ``region:<q>`` (a
region's background patch), ``id:<q>``, ``label:<q>``, ``prefix:<robot>`` and
``suffix:<robot>`` (one ``Line2D`` per path), ``stay:<robot>:<phase>:<q>`` (a
loop; ``phase`` is ``prefix`` or ``suffix``) and ``stays:<robot>:<phase>:<q>``
(its count, when above one), ``start:<robot>``, ``name:<robot>``,
``meeting:<q>`` (a star); in the animation also ``robot:<robot>``,
``robot-name:<robot>``, ``meeting-now:<q>`` (a ring shown on the steps where a
group meets at ``q``) and ``caption``.

Large workspaces are drawn coarser, never larger: a picture has at most
``MAX_SIDE`` pixels a side and ``MAX_PIXELS`` in all (panels shrink to fit);
a grid of more than ``MAX_CELL_PATCHES`` cells is one image (gid
``grid:cells``) instead of one patch per cell, a graph of more than that many
nodes one scatter (``graph:nodes``); region ids and labels are written only
where they fit (``MAX_TEXTS``); each robot draws at most ``MAX_MARKS`` arrows
and stay loops (shared out over the team); a graph without coordinates of
more than ``MAX_SPRING`` nodes is laid out on a circle. A figure that still has
more than ``MAX_ARTISTS`` artists, or an animation of more than
``MAX_FRAMES`` frames, is refused (an animation's frames share
``MAX_FILM_PIXELS`` pixels) (:class:`PictureTooLarge`, exit 2). Every
loop checks the active limits (``limits.check()``), so ``--timeout`` and
``--max-memory`` hold while drawing.
"""

from __future__ import annotations

import importlib
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from ..errors import InputError
from ..limits import NO_LIMITS, Limits, Ticker
from ..model.wts import WTS, Problem, Region
from . import mapviz

COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b",
          "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
MEET_FILL = "#ffe680"
STAR_FILL = "#ffb000"
OBSTACLE_FILL = "#4d4d4d"


MAX_SIDE = 6000
"""Pixels of a picture's long side at most (at the dpi it is saved with)."""
MAX_PIXELS = 16_000_000
MAX_PANEL_INCHES = 24.0
"""A grid panel's long side at most: cells shrink below an inch to fit."""
MAX_CELL_PATCHES = 2_500
"""Grid cells (graph nodes) drawn one patch each at most; above, one image."""
MAX_TEXTS = 400
"""Region ids (and labelled regions) written at most; above, none (labels:
each name once)."""
MIN_TEXT_INCHES = 0.3
"""Region ids need cells at least this wide."""
MAX_MARKS = 2_000
"""Arrowheads and stay loops of the whole team at most (shared out evenly)."""
MAX_SPRING = 500
"""Graph nodes laid out by forces at most (the layout is quadratic)."""
MAX_ARTISTS = 20_000
MAX_FRAMES = 400
MAX_FILM_PIXELS = 50_000_000
"""Pixels of all the frames of an animation together at most (the GIF writer
holds every frame until the end): frames shrink to fit."""


class PlotUnavailable(ImportError):
    """matplotlib is not installed: plan pictures need the ``plot`` extra."""


class PictureTooLarge(InputError):
    """A picture over the caps even drawn coarse: exit 2, saying what to do."""


def _mpl():
    """The matplotlib pieces viz needs, or a clear error naming the extra."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise PlotUnavailable(
            "plan pictures need matplotlib: pip install 'ltlsym[plot]'") from exc
    return Figure, FigureCanvasAgg


MODULES = ("matplotlib.figure", "matplotlib.backends.backend_agg",
           "matplotlib.patches", "matplotlib.collections", "matplotlib.lines",
           "matplotlib.colors", "matplotlib.patheffects", "matplotlib.path",
           "matplotlib.transforms", "matplotlib.ticker", "matplotlib.animation")


def preload() -> None:
    """Import what drawing needs, before the limits run out: an alarm landing
    inside an import breaks the module it was loading."""
    _mpl()
    for name in MODULES:
        importlib.import_module(name)


# --- positions ---------------------------------------------------------------


def positions(wts: WTS, limits: Limits = NO_LIMITS
              ) -> dict[Region, tuple[float, float]]:
    """Where each region of ``wts`` is drawn: grid cells row-major from the top
    left, graph coordinates when every region has one, else a spring layout
    (a circle above ``MAX_SPRING`` nodes)."""
    layout = wts.layout or {}
    if layout.get("kind") == "grid":
        cols, rows = layout["cols"], layout["rows"]
        return {q: grid_xy(int(q), rows, cols) for q in wts.regions}
    coords = layout.get("coords") or {}
    if coords and all(q in coords for q in wts.regions):
        return {q: (float(coords[q][0]), float(coords[q][1])) for q in wts.regions}
    rounds = 200 if len(wts.regions) <= MAX_SPRING else 0
    return spring_layout(wts.regions, _edges(wts), rounds, limits)


def grid_xy(q: int, rows: int, cols: int) -> tuple[float, float]:
    """Centre of grid region ``q`` (1-based, row-major from the top left)."""
    row, col = divmod(int(q) - 1, cols)
    return float(col), float(rows - 1 - row)


def _edges(wts: WTS) -> list[tuple[Region, Region]]:
    """Undirected edges between distinct regions, each once."""
    seen: dict[frozenset, tuple[Region, Region]] = {}
    for s, d, _ in wts.moves:
        if s != d:
            seen.setdefault(frozenset((s, d)), (s, d))
    return list(seen.values())


def spring_layout(nodes: Sequence[Region], edges: Sequence[tuple[Region, Region]],
                  iterations: int = 200, limits: Limits = NO_LIMITS
                  ) -> dict[Region, tuple[float, float]]:
    """Fruchterman-Reingold force layout (deterministic: starts on a circle;
    ``iterations=0``: the circle)."""
    n = len(nodes)
    if n <= 2:
        return {q: (float(k), 0.0) for k, q in enumerate(nodes)}
    idx = {q: k for k, q in enumerate(nodes)}
    angle = 2 * np.pi * np.arange(n) / n
    pos = np.column_stack([np.cos(angle), np.sin(angle)])
    e = np.array([(idx[a], idx[b]) for a, b in edges], dtype=int).reshape(-1, 2)
    k = math.sqrt(4.0 / n)
    temp = 0.2
    for _ in range(iterations):
        limits.check()
        delta = pos[:, None, :] - pos[None, :, :]
        dist = np.maximum(np.linalg.norm(delta, axis=2), 1e-3)
        force = (delta / dist[..., None]) * (k * k / dist)[..., None]
        disp = force.sum(axis=1)
        if len(e):
            d = pos[e[:, 0]] - pos[e[:, 1]]
            dl = np.maximum(np.linalg.norm(d, axis=1), 1e-3)
            pull = d / dl[:, None] * (dl * dl / k)[:, None]
            np.add.at(disp, e[:, 0], -pull)
            np.add.at(disp, e[:, 1], pull)
        length = np.maximum(np.linalg.norm(disp, axis=1), 1e-9)
        pos += disp / length[:, None] * np.minimum(length, temp)[:, None]
        temp *= 0.98
    pos -= pos.mean(axis=0)
    scale = np.abs(pos).max() or 1.0
    pos = pos / scale * max(1.0, math.sqrt(n))
    return {q: (float(pos[i, 0]), float(pos[i, 1])) for q, i in idx.items()}


def _unit(pos: Mapping[Region, tuple[float, float]], wts: WTS) -> float:
    """A typical edge length, the drawing unit for offsets and marker sizes."""
    if (wts.layout or {}).get("kind") == "grid":
        return 1.0
    lengths = [math.dist(pos[a], pos[b]) for a, b in _edges(wts)]
    lengths = [x for x in lengths if x > 0]
    return sorted(lengths)[len(lengths) // 2] if lengths else 1.0


# --- panels ------------------------------------------------------------------


def panels(problem: Problem) -> list[tuple[WTS, list[str]]]:
    """Robots grouped by workspace: one panel per distinct wTS layout."""
    out: list[tuple[WTS, list[str]]] = []
    keys: list[tuple] = []
    for r in problem.robots:
        w = problem.wts[r]
        key = (repr(sorted((w.layout or {}).items(), key=str)), w.regions)
        if key in keys:
            out[keys.index(key)][1].append(r)
        else:
            keys.append(key)
            out.append((w, [r]))
    return out


def meeting_regions(problem: Problem) -> set[Region]:
    """Every region some communication group may meet at."""
    return {q for g in problem.groups for q in g.meet_at}


def meetings_at(problem: Problem, robots: Sequence[str],
                joint: Sequence[Region]) -> list[tuple[tuple[str, ...], Region]]:
    """The groups that meet in ``joint`` (regions in ``robots`` order): each as
    ``(its robots, the meeting region they all stand in)``."""
    at = dict(zip(robots, joint, strict=True))
    out = []
    for g in problem.groups:
        where = {at[r] for r in g.robots}
        if len(where) == 1 and next(iter(where)) in g.meet_at:
            out.append((tuple(g.robots), next(iter(where))))
    return out


def meetings(problem: Problem, plan) -> list[Region]:
    """Regions where a group actually meets during one turn of the suffix."""
    if plan is None:
        return []
    out: list[Region] = []
    for joint in plan.suffix:
        for _, q in meetings_at(problem, plan.robots, joint):
            if q not in out:
                out.append(q)
    return out


def stays(path: Sequence[Region]) -> dict[Region, int]:
    """How often ``path`` stays put, per region (equal consecutive regions)."""
    out: dict[Region, int] = {}
    for a, b in itertools.pairwise(path):
        if a == b:
            out[a] = out.get(a, 0) + 1
    return out


# --- workspace background ----------------------------------------------------
#
# Everything a plan is drawn over, independent of the plan: one entry point,
# draw_workspace, and region_patch for the shape of one region.

NODE_RADIUS = 0.25  # a graph node's disc, in drawing units


def _is_grid(wts: WTS) -> bool:
    return (wts.layout or {}).get("kind") == "grid"


def _is_map(wts: WTS) -> bool:
    return (wts.layout or {}).get("kind") == "map"


def region_patch(wts: WTS, xy, unit: float, **style):
    """The shape of a region centred at ``xy``: its grid cell (or map cell),
    else the disc of its graph node."""
    from matplotlib.patches import Circle, Rectangle

    if _is_map(wts):
        return mapviz.cell_patch(wts, xy, **style)
    if _is_grid(wts):
        return Rectangle((xy[0] - 0.5, xy[1] - 0.5), 1, 1, **style)
    return Circle(xy, NODE_RADIUS * unit, **style)


def draw_workspace(ax, wts: WTS, meet: set[Region],
                   pos: Mapping[Region, tuple[float, float]], unit: float,
                   limits: Limits = NO_LIMITS) -> None:
    """One panel's background: regions (meeting regions filled), obstacles,
    region ids, labels, and the axes' limits; coarse for large workspaces."""
    if _is_grid(wts):
        _draw_grid(ax, wts, meet, limits)
    elif _is_map(wts):  # an occupancy grid map: ltlsym.outputs.mapviz
        mapviz.draw_map(ax, wts, meet)
    else:
        _draw_graph(ax, wts, meet, pos, unit, limits)


def _draw_grid(ax, wts: WTS, meet: set[Region], limits: Limits = NO_LIMITS) -> None:
    layout = wts.layout or {}
    rows, cols = layout["rows"], layout["cols"]
    if rows * cols > MAX_CELL_PATCHES:
        _draw_grid_image(ax, wts, meet)
    else:
        _draw_grid_cells(ax, wts, meet, limits)
    ax.set_xlim(-0.6, cols - 0.4)
    ax.set_ylim(-0.6, rows - 0.4)


def _draw_grid_cells(ax, wts: WTS, meet: set[Region], limits: Limits) -> None:
    """A small grid: one patch per cell, ids, labels."""
    layout = wts.layout or {}
    rows, cols = layout["rows"], layout["cols"]
    obstacles = set(layout.get("obstacles") or ())
    free = set(wts.regions)
    ids = len(wts.regions) <= MAX_TEXTS and _cell_inches(wts) >= MIN_TEXT_INCHES
    tick = Ticker(limits, 256)
    for q in range(1, rows * cols + 1):
        tick()
        xy = grid_xy(q, rows, cols)
        if q in obstacles or q not in free:
            ax.add_patch(region_patch(wts, xy, 1.0, facecolor=OBSTACLE_FILL,
                                      edgecolor=OBSTACLE_FILL, zorder=0))
            continue
        ax.add_patch(region_patch(
            wts, xy, 1.0, facecolor=MEET_FILL if q in meet else "white",
            edgecolor="#999999", linewidth=1.0, zorder=0, gid=f"region:{q}"))
        if ids:
            ax.text(xy[0] - 0.44, xy[1] + 0.44, str(q), fontsize=7,
                    color="#555555", ha="left", va="top", zorder=1, gid=f"id:{q}")
    _draw_labels(ax, wts, positions(wts), 0.40)


GRID_SHADES = (OBSTACLE_FILL, "white", MEET_FILL)
"""The fills of :func:`grid_shades`' values 0, 1, 2."""


def grid_shades(wts: WTS, meet: set[Region]):
    """A grid workspace as one integer per cell, ``(rows, cols)`` with row 0 at
    the top: 0 an obstacle (or not a region), 1 free, 2 a meeting region."""

    layout = wts.layout or {}
    rows, cols = layout["rows"], layout["cols"]
    shade = np.zeros(rows * cols, np.int8)
    shade[np.array(wts.regions, dtype=np.int64) - 1] = 1
    obstacles = list(layout.get("obstacles") or ())
    if obstacles:
        shade[np.array(obstacles, dtype=np.int64) - 1] = 0
    regions = set(wts.regions)
    shown = [int(q) for q in meet if q in regions]
    if shown:
        shade[np.array(shown, dtype=np.int64) - 1] = 2
    return shade.reshape(rows, cols)


def _draw_grid_image(ax, wts: WTS, meet: set[Region]) -> None:
    """A large grid: the cells as one mesh (drawn in one go, whatever the
    picture's size), cell edges while there are few enough to see, labels."""
    from matplotlib.colors import ListedColormap

    layout = wts.layout or {}
    rows, cols = layout["rows"], layout["cols"]
    lines = max(rows, cols) <= mapviz.MAX_LINES
    mesh = ax.pcolormesh(np.arange(cols + 1) - 0.5, np.arange(rows + 1) - 0.5,
                         grid_shades(wts, meet)[::-1], cmap=ListedColormap(
                             GRID_SHADES), vmin=0, vmax=2, zorder=0,
                         edgecolors="#999999" if lines else "none",
                         linewidth=0.3 if lines else 0)
    mesh.set_gid("grid:cells")
    _draw_labels(ax, wts, positions(wts), 0.40)


def _cell_inches(wts: WTS) -> float:
    """How wide a grid cell is drawn, in inches."""
    layout = wts.layout or {}
    return _panel_size(wts)[0] / max(layout.get("cols", 1), 1)


def _draw_graph(ax, wts: WTS, meet: set[Region],
                pos: Mapping[Region, tuple[float, float]], unit: float,
                limits: Limits = NO_LIMITS) -> None:
    from matplotlib.collections import LineCollection

    segs = [(pos[a], pos[b]) for a, b in _edges(wts)]
    ax.add_collection(LineCollection(segs, colors="#bbbbbb", linewidths=1.5,
                                     zorder=0))
    if len(wts.regions) > MAX_CELL_PATCHES:
        _draw_nodes(ax, wts, meet, pos)
    else:
        tick = Ticker(limits, 256)
        ids = len(wts.regions) <= MAX_TEXTS
        for q in wts.regions:
            tick()
            ax.add_patch(region_patch(
                wts, pos[q], unit, facecolor=MEET_FILL if q in meet else "white",
                edgecolor="#777777", linewidth=1.2, zorder=1, gid=f"region:{q}"))
            if ids:
                ax.text(pos[q][0], pos[q][1], str(q), fontsize=7, color="#333333",
                        ha="center", va="center", zorder=8, gid=f"id:{q}",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white",
                              "ec": "none", "alpha": 0.75})
    _draw_labels(ax, wts, pos, -0.36 * unit)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    pad = 0.6 * unit
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)


def _draw_nodes(ax, wts: WTS, meet: set[Region], pos) -> None:
    """A large graph's nodes as one scatter, meeting regions filled."""
    xy = [pos[q] for q in wts.regions]
    fill = [MEET_FILL if q in meet else "white" for q in wts.regions]
    nodes = ax.scatter([p[0] for p in xy], [p[1] for p in xy], s=12, c=fill,
                       edgecolors="#777777", linewidths=0.5, zorder=1)
    nodes.set_gid("graph:nodes")


def _draw_labels(ax, wts: WTS, pos, dy: float) -> None:
    """Each labelled region's labels, or (more than ``MAX_TEXTS`` of them)
    each label name once, at the labelled region nearest the name's centre."""
    if len(wts.labels) > MAX_TEXTS:
        _draw_label_names(ax, wts, pos)
        return
    for q, names in wts.labels.items():
        x, y = pos[q]
        ax.text(x, y - abs(dy) if dy > 0 else y + dy, ", ".join(sorted(names)),
                fontsize=7, style="italic", color="#222222", ha="center",
                va="bottom" if dy > 0 else "top", zorder=2, gid=f"label:{q}")


def _draw_label_names(ax, wts: WTS, pos) -> None:
    where: dict[str, list[tuple[float, float]]] = {}
    for q, names in wts.labels.items():
        for name in names:
            where.setdefault(name, []).append(pos[q])
    for name, points in sorted(where.items())[:MAX_TEXTS]:
        mx = sum(p[0] for p in points) / len(points)
        my = sum(p[1] for p in points) / len(points)
        x, y = min(points, key=lambda p: (p[0] - mx) ** 2 + (p[1] - my) ** 2)
        ax.text(x, y, name, fontsize=7, style="italic", color="#222222",
                ha="center", va="center", zorder=2, gid=f"place:{name}",
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                      "alpha": 0.6})


# --- robots: paths, stays, names ---------------------------------------------


class Pen(NamedTuple):
    """How one robot is drawn: its colour, the diagonal offset of its path, the
    offset of its suffix lanes, the radius of its stay loops, and where they
    sit when the robot never moves (away from the other robots' paths)."""

    color: str
    shift: float
    lane: float
    loop: float
    angle: float


def pens(problem: Problem, wts: WTS, robots: Sequence[str],
         unit: float) -> dict[str, Pen]:
    """How each robot of one panel is drawn: its colour by its place in the
    team, its offsets by its place among the panel's robots, so overlapping
    paths and stay loops stay apart and inside a graph node's disc."""
    n = len(robots)
    grid = _is_grid(wts)
    most, reach = (0.16, 0.24) if grid else (0.12, 0.12)
    centred = grid or n % 2 == 0  # else off by half a gap: a node's id is there
    gap = min(most, 2 * reach / max(n - 1 if centred else n, 1)) * unit
    base = 0.0 if centred else gap / 2
    out = {}
    for k, robot in enumerate(robots):
        side = k - (n - 1) / 2
        angle = math.radians(45 if side > 0 else 225 if side < 0 else 135)
        out[robot] = Pen(COLORS[problem.robots.index(robot) % len(COLORS)],
                         base + side * gap, min(0.06 * unit, 0.35 * gap),
                         0.075 * unit, angle)
    return out


def _points(path: Sequence[Region], pos, shift: float) -> list[tuple[float, float]]:
    return [(pos[q][0] + shift, pos[q][1] + shift) for q in path]


def lanes(points: Sequence[tuple[float, float]], side: float) -> list[tuple]:
    """The moves of ``points`` as segments, each moved ``side`` to the right of
    its direction, stays dropped: a move and its way back lie side by side."""
    out = []
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        length = math.hypot(x1 - x0, y1 - y0)
        if length > 0:
            nx, ny = side * (y1 - y0) / length, -side * (x1 - x0) / length
            out.append(((x0 + nx, y0 + ny), (x1 + nx, y1 + ny)))
    return out


def polyline(segments: Sequence[tuple], closed: bool) -> list[tuple[float, float]]:
    """The points of consecutive ``segments`` as one line: a turn is mitred, a
    U-turn joined by a short connector; ``closed`` mitres the last segment
    into the first, as the suffix returns to its start."""
    pts = [segments[0][0]]
    for s1, s2 in itertools.pairwise(segments):
        pts += _corner(s1, s2)
    pts.append(segments[-1][1])
    if closed and len(segments) > 1:
        wrap = _corner(segments[-1], segments[0])
        if len(wrap) == 1:
            pts[0] = pts[-1] = wrap[0]
    return pts


def _corner(s1, s2) -> list[tuple[float, float]]:
    """Where segment ``s1`` hands over to ``s2``: the meeting point of their
    lines, or both ends when they are (nearly) parallel or reversed."""
    (a, b), (c, d) = s1, s2
    d1, d2 = (b[0] - a[0], b[1] - a[1]), (d[0] - c[0], d[1] - c[1])
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    dot = d1[0] * d2[0] + d1[1] * d2[1]
    if abs(cross) < 1e-9 * math.hypot(*d1) * math.hypot(*d2) or \
            dot < -0.8 * math.hypot(*d1) * math.hypot(*d2):
        return [b] if math.dist(b, c) < 1e-12 else [b, c]
    t = ((c[0] - a[0]) * d2[1] - (c[1] - a[1]) * d2[0]) / cross
    return [(a[0] + t * d1[0], a[1] + t * d1[1])]


def spread(items: Sequence, most: int) -> list:
    """At most ``most`` of ``items``, evenly spaced, first and order kept."""
    n = len(items)
    if n <= most:
        return list(items)
    return [items[k * n // most] for k in range(max(most, 1))]


def _arrows(ax, segments, color: str, every: bool, most: int = MAX_MARKS) -> None:
    """Arrowheads half-way along the moves (the first one, or every one; at
    most ``most``, evenly spaced)."""
    for (x0, y0), (x1, y1) in spread(segments[: None if every else 1], most):
        ax.annotate("", xy=((x0 + x1) / 2, (y0 + y1) / 2), xytext=(x0, y0),
                    zorder=4, arrowprops={"arrowstyle": "-|>", "color": color,
                                          "lw": 0, "mutation_scale": 13})


def _draw_robot(ax, robot: str, prefix, suffix, pos, look: Pen,
                marks: Mapping[Region, list], most: int = MAX_MARKS) -> None:
    """Prefix solid (ending where the suffix starts), suffix a dashed loop in
    right-hand lanes, stays as loops clear of each region's ``marks``; at
    most ``most`` arrowheads and as many stay loops."""
    path = list(prefix) + [suffix[0]]
    if prefix:
        pts = _points(path, pos, look.shift)
        (line,) = ax.plot(*zip(*pts, strict=True), "-", color=look.color,
                          linewidth=2.2, zorder=3, solid_capstyle="round")
        line.set_gid(f"prefix:{robot}")
        _arrows(ax, lanes(pts, 0.0), look.color, every=False)
    loop = list(suffix) + [suffix[0]]
    pts = _points(loop, pos, look.shift)
    segs = lanes(pts, look.lane)
    (line,) = ax.plot(*zip(*(polyline(segs, closed=True) if segs else pts[:1]),
                           strict=True),
                      "--", color=look.color, linewidth=1.8, zorder=3)
    line.set_gid(f"suffix:{robot}")
    _arrows(ax, segs, look.color, every=True, most=most)
    _draw_stays(ax, robot, path, loop, pos, look, marks, most)


def _draw_stays(ax, robot: str, path, loop, pos, look: Pen, marks,
                most: int = MAX_MARKS) -> None:
    """A loop per region the robot stays in (solid in the prefix, dashed in the
    suffix), where its own moves leave room and away from the region's
    ``marks`` (points: a star, a graph node's id), the count when above one;
    at most ``most`` loops in each phase, evenly spread over the regions."""
    counts = {"prefix": stays(path), "suffix": stays(loop)}
    around = _around([path, loop])
    for phase, sign in (("prefix", -1), ("suffix", 1)):
        for q, count in spread(list(counts[phase].items()), most):
            xy = (pos[q][0] + look.shift, pos[q][1] + look.shift)
            away = [_direction(pos[q], pos[o]) for o in around.get(q, ())]
            away += [_direction(xy, m) for m in marks.get(q, ())
                     if math.dist(xy, m) > 1e-9]
            mid, width = widest_gap(away, look.angle)
            both = q in counts["prefix"] and q in counts["suffix"]
            angle = mid + sign * min(width / 4, math.pi / 4) * both
            _draw_loop(ax, f"{robot}:{phase}:{q}", phase, xy, angle, count, look)


def _draw_loop(ax, key: str, phase: str, xy, angle: float, count: int,
               look: Pen) -> None:
    from matplotlib.patches import Circle

    cos, sin = math.cos(angle), math.sin(angle)
    ax.add_patch(Circle((xy[0] + look.loop * cos, xy[1] + look.loop * sin),
                        look.loop, fill=False, edgecolor=look.color, linewidth=1.6,
                        linestyle="-" if phase == "prefix" else (0, (2, 1.5)),
                        zorder=4, gid=f"stay:{key}"))
    if count > 1:
        ax.text(xy[0] + 2.7 * look.loop * cos, xy[1] + 2.7 * look.loop * sin,
                f"×{count}", fontsize=7, fontweight="bold", color=look.color,
                ha="center", va="center", zorder=9, path_effects=_halo(),
                gid=f"stays:{key}")


def _around(paths) -> dict[Region, set[Region]]:
    """The regions each region is joined to by a move of ``paths``."""
    out: dict[Region, set[Region]] = {}
    for path in paths:
        for a, b in itertools.pairwise(path):
            if a != b:
                out.setdefault(a, set()).add(b)
                out.setdefault(b, set()).add(a)
    return out


def _direction(a, b) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def widest_gap(angles: Sequence[float], default: float) -> tuple[float, float]:
    """The middle and the width of the widest gap between directions
    ``angles`` (radians): a loop or a mark there crosses none of them."""
    angles = sorted(a % (2 * math.pi) for a in angles)
    if not angles:
        return default, 2 * math.pi
    ends = angles[1:] + [angles[0] + 2 * math.pi]
    width, start = max((b - a, a) for a, b in zip(angles, ends, strict=True))
    return start + width / 2, width


def _halo():
    from matplotlib.patheffects import withStroke

    return [withStroke(linewidth=2.5, foreground="white")]


def _draw_start(ax, robot: str, xy, look: Pen) -> None:
    """A dot at the robot's initial region."""
    start = ax.scatter([xy[0] + look.shift], [xy[1] + look.shift], s=60,
                       c=look.color, edgecolors="black", linewidths=0.8, zorder=5)
    start.set_gid(f"start:{robot}")


# Where a robot's name may stand beside its start dot, in order of preference:
# an offset in points and the text's alignment; a farther ring when all the
# near spots are taken.
NAME_SPOTS = tuple((f * dx, f * dy, ha, va) for f in (1, 2.4) for dx, dy, ha, va in (
    (5, 4, "left", "bottom"), (-5, 4, "right", "bottom"),
    (5, -4, "left", "top"), (-5, -4, "right", "top"),
    (0, 9, "center", "bottom"), (0, -9, "center", "top"),
    (11, 0, "left", "center"), (-11, 0, "right", "center")))


def _draw_name(ax, robot: str, xy, look: Pen) -> None:
    """The robot's name beside its start dot (moved clear by _clear_names)."""
    dx, dy, ha, va = NAME_SPOTS[0]
    ax.annotate(robot, (xy[0] + look.shift, xy[1] + look.shift), xytext=(dx, dy),
                textcoords="offset points", ha=ha, va=va, fontsize=9,
                fontweight="bold", color=look.color, zorder=9,
                path_effects=_halo(), gid=f"name:{robot}")


def _clear_names(fig, limits: Limits = NO_LIMITS) -> None:
    """Put each robot's name at the first spot beside its dot where it overlaps
    no region id, label, id box, other name, stay loop or star. Measured in
    display coordinates, so it runs once the layout is final."""
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        limits.check()
        ax.apply_aspect()
        names = [t for t in ax.texts if (t.get_gid() or "").startswith("name:")]
        taken = [_extent(t, renderer) for t in ax.texts
                 if t.get_text() and t not in names]
        taken += [p.get_window_extent(renderer) for p in ax.patches
                  if (p.get_gid() or "").startswith(("stay:", "meeting:"))]
        for name in names:
            limits.check()
            for dx, dy, ha, va in (*NAME_SPOTS, NAME_SPOTS[0]):
                name.set_position((dx, dy))
                name.set_horizontalalignment(ha)
                name.set_verticalalignment(va)
                box = _extent(name, renderer)
                if not any(box.overlaps(other) for other in taken):
                    break
            taken.append(box)


def _extent(text, renderer):
    """A text's extent in pixels, with a margin that covers its box (if any)."""
    return text.get_window_extent(renderer).padded(3)


def star_place(wts: WTS, q: Region, pos, unit: float):
    """Where the star of a meeting at ``q`` goes, as ``(centre, radius)``:
    the bottom right corner of its cell, or inside its graph node's disc
    between the node's edges."""
    if _is_grid(wts):
        return (pos[q][0] + 0.3, pos[q][1] - 0.3), 0.14
    ends = [b if a == q else a for a, b in _edges(wts) if q in (a, b)]
    angle, _ = widest_gap([_direction(pos[q], pos[o]) for o in ends], -math.pi / 2)
    reach = 0.58 * NODE_RADIUS * unit
    return ((pos[q][0] + reach * math.cos(angle), pos[q][1] + reach * math.sin(angle)),
            0.36 * NODE_RADIUS * unit)


def _draw_stars(ax, wts: WTS, regions: Sequence[Region], pos, unit: float) -> None:
    """A star inside each region where a group meets in the suffix."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    star = Path.unit_regular_star(5, 0.45)
    for q in regions:
        centre, radius = star_place(wts, q, pos, unit)
        ax.add_patch(PathPatch(Path(star.vertices * radius + centre, star.codes),
                               facecolor=STAR_FILL, edgecolor="black", linewidth=1.0,
                               zorder=2.5, gid=f"meeting:{q}"))


# --- the figure -----------------------------------------------------------------


def _title(problem: Problem, result) -> str:
    name = getattr(result, "spec", None) or problem.name
    if result is None or result.plan is None:
        why = ""
        if result is not None and result.explanation:
            why = "\nconflict: " + " & ".join(f"({t})" for t in result.explanation)
        status = "no plan exists" if result is None or result.satisfiable is False \
            else (result.message or result.status)
        return f"{name}: {status}{why}"
    fmt = _fmt
    return (f"{name}: J = {fmt(result.prefix_cost)} + {fmt(result.alpha)} x "
            f"{fmt(result.suffix_cost)} = {fmt(result.cost)}\n"
            f"{result.engine} engine, optimum over the {result.optimal_over}")


def _fmt(x) -> str:
    if isinstance(x, float):
        return str(int(x)) if x.is_integer() else f"{x:.4g}"
    return str(x)


def figure_inches(sizes: Sequence[tuple[float, float]], dpi: float,
                  pixels: float = MAX_PIXELS) -> tuple[float, float, float]:
    """``(width, height, scale)``: the figure's inches for panels of ``sizes``
    (and room for the legend and title), shrunk by ``scale <= 1`` so that at
    ``dpi`` it has at most ``MAX_SIDE`` pixels a side and ``pixels`` in all."""
    width = sum(s[0] for s in sizes) + 1.8
    height = max(s[1] for s in sizes) + 1.2
    scale = min(1.0, MAX_SIDE / (dpi * max(width, height)),
                math.sqrt(pixels / (dpi * dpi * width * height)))
    return width * scale, height * scale, scale


def plan_figure(problem: Problem, result=None, *, faint: bool = False,
                dpi: float = 150, limits: Limits = NO_LIMITS,
                pixels: float = MAX_PIXELS):
    """A matplotlib ``Figure`` of ``result``'s plan on ``problem``'s workspace
    (just the workspace when there is no plan); ``faint`` fades the plan, as
    the animation's backdrop. Sized for saving at ``dpi`` within the caps
    (``pixels`` at most; see the module's doc); ``limits`` are checked as it
    is built."""
    Figure, FigureCanvasAgg = _mpl()
    plan = None if result is None else result.plan
    groups = panels(problem)
    width, height, _ = figure_inches([_panel_size(w) for w, _ in groups], dpi,
                                     pixels)
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    most = max(4, MAX_MARKS // max(len(problem.robots), 1))
    for ax, (wts, robots) in zip(axes, groups, strict=True):
        limits.check()
        _draw_panel(ax, problem, plan, wts, robots, most, limits)
        if faint:
            _fade(ax)
        if len(groups) > 1:
            ax.set_title(_robots_title(robots), fontsize=9)
    check_artists(fig)
    _legend(fig, problem, plan)
    fig.suptitle(_title(problem, result), fontsize=10)
    fig.subplots_adjust(left=0.02, right=1 - min(1.7 / width, 0.5),
                        top=1 - min(0.9 / height, 0.5), bottom=0.03, wspace=0.08)
    _clear_names(fig, limits)
    return fig


def _robots_title(robots: Sequence[str]) -> str:
    shown = ", ".join(robots[:8])
    return f"robots {shown}" + (f" and {len(robots) - 8} more" if len(robots) > 8
                                else "")


def artist_count(fig) -> int:
    """The artists a figure draws (patches, lines, texts, collections, images)."""
    return sum(len(ax.patches) + len(ax.lines) + len(ax.texts) + len(ax.collections)
               + len(ax.images) for ax in fig.axes)


def check_artists(fig) -> None:
    """Refuse a figure of more than ``MAX_ARTISTS`` artists (drawing one takes
    memory and time in proportion)."""
    n = artist_count(fig)
    if n > MAX_ARTISTS:
        raise PictureTooLarge(
            f"the picture would have {n:,} artists, more than the cap of "
            f"{MAX_ARTISTS:,}: draw a smaller team or workspace, or leave out "
            "--plot / --animate")


def _draw_panel(ax, problem: Problem, plan, wts: WTS, robots: Sequence[str],
                most: int = MAX_MARKS, limits: Limits = NO_LIMITS) -> None:
    """The workspace of one panel, then its robots' paths, starts and names,
    then the stars of the suffix's meetings."""
    pos = positions(wts, limits)
    unit = _unit(pos, wts)
    draw_workspace(ax, wts, meeting_regions(problem), pos, unit, limits)
    looks = pens(problem, wts, robots, unit)
    starred = spread([q for q in meetings(problem, plan) if q in pos], MAX_TEXTS)
    marks = _marks(wts, starred, pos, unit)
    starts: dict[str, Region] = {}
    for r in robots:
        limits.check()
        if plan is None:
            starts[r] = problem.wts[r].initial
        else:
            pre, suf = plan.path_of(r)
            _draw_robot(ax, r, pre, suf, pos, looks[r], marks, most)
            starts[r] = (pre or suf)[0]
        _draw_start(ax, r, pos[starts[r]], looks[r])
        _draw_name(ax, r, pos[starts[r]], looks[r])
    _draw_stars(ax, wts, starred, pos, unit)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if _is_map(wts):  # axes in metres
        mapviz.world_axes(ax, wts)


def _marks(wts: WTS, starred, pos, unit: float) -> dict[Region, list]:
    """Points of each region that stay loops keep away from: the star of a
    meeting, and a graph node's centre, where its id is."""
    out: dict[Region, list] = {q: [] if _is_grid(wts) else [pos[q]] for q in pos}
    for q in starred:
        out[q].append(star_place(wts, q, pos, unit)[0])
    return out


def _fade(ax) -> None:
    """Fade the plan (paths, arrows, stays, starts, names), not the workspace."""
    plan = ("prefix:", "suffix:", "stay", "start:", "name:")
    for artist in [*ax.lines, *ax.patches, *ax.collections, *ax.texts]:
        gid = artist.get_gid() or ""
        if gid.startswith(plan) or (not gid and artist in ax.texts):
            artist.set_alpha(0.3)
            if getattr(artist, "arrow_patch", None) is not None:
                artist.arrow_patch.set_alpha(0.3)


def _legend(fig, problem: Problem, plan) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=COLORS[k % len(COLORS)], lw=2.2, label=r)
               for k, r in enumerate(problem.robots)]
    if plan is not None:
        handles += [Line2D([], [], color="black", lw=2, ls="-", label="prefix"),
                    Line2D([], [], color="black", lw=1.8, ls="--",
                           label="suffix (repeated)"),
                    Line2D([], [], color="none", marker="o", markersize=8,
                           markerfacecolor="none", markeredgecolor="black",
                           label="stay (×n: n steps)")]
    if meeting_regions(problem):
        handles.append(Line2D([], [], color="none", marker="s", markersize=11,
                              markerfacecolor=MEET_FILL, markeredgecolor="#999999",
                              label="meeting region"))
    if meetings(problem, plan):
        handles.append(Line2D([], [], color="none", marker="*", markersize=15,
                              markerfacecolor=STAR_FILL, markeredgecolor="black",
                              label="meeting in the plan"))
    fig.legend(handles=handles, loc="center right", fontsize=8, frameon=False)


def _panel_size(wts: WTS) -> tuple[float, float]:
    layout = wts.layout or {}
    if layout.get("kind") == "map":
        return mapviz.panel_size(wts)
    if layout.get("kind") == "grid":  # an inch a cell, MAX_PANEL_INCHES at most
        cols, rows = layout["cols"], layout["rows"]
        inch = min(1.0, MAX_PANEL_INCHES / max(cols, rows))
        return (max(4.0, inch * cols), max(4.0, inch * rows))
    side = max(4.0, min(10.0, 1.2 * math.sqrt(len(wts.regions)) + 2))
    return side, side


def plot_plan(problem: Problem, result, path, *, dpi: int = 150,
              limits: Limits = NO_LIMITS):
    """Draw ``result``'s plan to ``path`` (format from its suffix: png, svg,
    pdf) and return the figure; ``limits`` are checked while it is drawn."""
    fig = plan_figure(problem, result, dpi=dpi, limits=limits)
    limits.check()
    fig.savefig(path, dpi=dpi)
    return fig


# --- animation -----------------------------------------------------------------

HIGHLIGHT = "#e6007e"  # the ring around a region where a group meets now


def frames(plan, turns: int = 2) -> list[tuple]:
    """The joint states shown: the prefix, ``turns`` turns of the suffix, and
    the return to the suffix's first state that closes the last turn."""
    return list(plan.prefix) + list(plan.suffix) * turns + [plan.suffix[0]]


def frame_captions(problem: Problem, plan, turns: int = 2) -> list[str]:
    """One caption per frame of :func:`frames`: the step, where in the plan it
    is (a prefix state, a state of suffix turn 1 .. ``turns``, or the return
    that closes the last turn), and the groups that meet there."""
    steps = frames(plan, turns)
    last = len(steps) - 1
    out = []
    for k, joint in enumerate(steps):
        met = [f"{', '.join(g)} meet at {q}"
               for g, q in meetings_at(problem, plan.robots, joint)]
        out.append(f"step {k} of {last}: {_phase(plan, k, turns)}"
                   + ("; " + "; ".join(met) if met else ""))
    return out


def _phase(plan, k: int, turns: int) -> str:
    n_pre, n_suf = len(plan.prefix), len(plan.suffix)
    if k < n_pre:
        return f"prefix, state {k + 1} of {n_pre}"
    turn, i = divmod(k - n_pre, n_suf)
    if turn < turns:
        return f"suffix turn {turn + 1}, state {i + 1} of {n_suf}"
    return f"suffix turn {turns} done, back at its first state"


class Film(NamedTuple):
    """An animation before it is written: the figure, ``update(k)`` that shows
    frame ``k`` (returning the artists it changed), one caption per frame."""

    figure: Any
    update: Callable[[int], list]
    captions: list[str]


def check_frames(plan, turns: int = 2) -> int:
    """The number of frames of the animation; refused above ``MAX_FRAMES``."""
    n = len(plan.prefix) + turns * len(plan.suffix) + 1
    if n > MAX_FRAMES:
        raise PictureTooLarge(
            f"the animation would have {n:,} frames, more than the cap of "
            f"{MAX_FRAMES:,}: draw the plan with --plot instead")
    return n


def film(problem: Problem, result, turns: int = 2, dpi: float = 80,
         limits: Limits = NO_LIMITS) -> Film:
    """The faint plan with a named marker per robot stepping through
    :func:`frames`; a ring around each region where a group meets now."""
    if result is None or result.plan is None:
        raise ValueError("no plan to animate: the spec has no plan")
    plan = result.plan
    n = check_frames(plan, turns)
    fig = plan_figure(problem, result, faint=True, dpi=dpi, limits=limits,
                      pixels=min(MAX_PIXELS, MAX_FILM_PIXELS / n))
    steps = frames(plan, turns)
    captions = frame_captions(problem, plan, turns)
    movers = _movers(fig, problem)
    rings = _rings(fig, problem, plan, steps)
    caption = fig.text(0.02, 0.02, "", fontsize=9, gid="caption")

    def update(k: int) -> list:
        limits.check()
        at = dict(zip(plan.robots, steps[k], strict=True))
        for robot, (dot, name, pos, shift) in movers.items():
            xy = (pos[at[robot]][0] + shift, pos[at[robot]][1] + shift)
            dot.set_offsets([xy])
            name.set_position(xy)
        now = {q for _, q in meetings_at(problem, plan.robots, steps[k])}
        for q, ring in rings:
            ring.set_visible(q in now)
        caption.set_text(captions[k])
        caption.set_color(HIGHLIGHT if now else "black")
        caption.set_fontweight("bold" if now else "normal")
        return [a for m in movers.values() for a in m[:2]] + \
            [r for _, r in rings] + [caption]

    update(0)
    return Film(fig, update, captions)


def animate_plan(problem: Problem, result, path, *, turns: int = 2, fps: float = 2,
                 dpi: int = 80, limits: Limits = NO_LIMITS):
    """A GIF stepping through one prefix and ``turns`` turns of the suffix.

    What never changes (workspace, faint plan, legend, title) is rendered
    once; each frame restores it and draws only what :func:`film`'s
    ``update`` changed (blitting), so a frame costs a few artists, not the
    whole workspace again. Returns the :class:`Film`."""

    _mpl()
    from PIL import Image

    shown = film(problem, result, turns, dpi, limits)
    fig = shown.figure
    fig.set_dpi(dpi)
    for artist in shown.update(0):
        artist.set_animated(True)  # left out of the backdrop
    canvas = fig.canvas
    canvas.draw()
    backdrop = canvas.copy_from_bbox(fig.bbox)
    renderer = canvas.get_renderer()
    images: list[Any] = []
    for k in range(len(shown.captions)):
        limits.check()
        canvas.restore_region(backdrop)
        for artist in shown.update(k):
            if artist.get_visible():
                artist.draw(renderer)
        rgb = np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[..., :3])
        if not images:
            palette = gif_palette(rgb)
        images.append(Image.fromarray(rgb).quantize(palette=palette,
                                                    dither=Image.Dither.NONE))
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000 / fps), loop=0)
    return shown


def gif_palette(rgb):
    """One palette for every frame (quantizing each frame on its own is most
    of a GIF's time): the first frame's colours and every colour the frames
    add (robots, the meeting ring, the caption)."""
    from matplotlib.colors import to_rgb
    from PIL import Image

    keys = [HIGHLIGHT, STAR_FILL, MEET_FILL, "black", "white", *COLORS]
    strip = np.repeat(np.array([[round(255 * c) for c in to_rgb(k)] for k in keys],
                               np.uint8), 64, axis=0)
    width = rgb.shape[1]
    rows = -(-len(strip) // width)
    pad = np.full((rows * width, 3), 255, np.uint8)
    pad[:len(strip)] = strip
    sample = np.concatenate([rgb, pad.reshape(rows, width, 3)])
    return Image.fromarray(sample).quantize(255, method=Image.Quantize.MEDIANCUT)


def _movers(fig, problem: Problem) -> dict:
    """Per robot: a marker and its name, the positions and the robot's offset.
    Markers of robots in one region lie on a diagonal, so names stand across
    it, alternately above left and below right: no name covers a marker."""
    from matplotlib.transforms import offset_copy

    out = {}
    for ax, (wts, robots) in zip(fig.axes, panels(problem), strict=False):
        pos = positions(wts)
        looks = pens(problem, wts, robots, _unit(pos, wts))
        for k, (r, look) in enumerate(looks.items()):
            dot = ax.scatter([0.0], [0.0], s=180, c=look.color, edgecolors="black",
                             linewidths=1.2, zorder=7)
            dot.set_gid(f"robot:{r}")
            side = 1 if k % 2 else -1
            name = ax.text(0.0, 0.0, r, fontsize=9, fontweight="bold",
                           color=look.color, ha="left" if side > 0 else "right",
                           va="top" if side > 0 else "bottom", zorder=9,
                           path_effects=_halo(), gid=f"robot-name:{r}",
                           transform=offset_copy(ax.transData, fig=fig, x=6 * side,
                                                 y=-6 * side, units="points"))
            out[r] = (dot, name, pos, look.shift)
    return out


def _rings(fig, problem: Problem, plan=None, steps=()) -> list[tuple[Region, Any]]:
    """A hidden ring around every meeting region where a group meets in
    ``steps`` (every meeting region without a plan), in every panel that has it."""
    out = []
    meet = meeting_regions(problem) if plan is None else {
        q for joint in steps for _, q in meetings_at(problem, plan.robots, joint)}
    for ax, (wts, _) in zip(fig.axes, panels(problem), strict=False):
        pos = positions(wts)
        unit = _unit(pos, wts)
        for q in sorted((q for q in meet if q in pos), key=str):
            ring = region_patch(wts, pos[q], unit, fill=False, edgecolor=HIGHLIGHT,
                                linewidth=4, zorder=6, visible=False,
                                gid=f"meeting-now:{q}")
            ax.add_patch(ring)
            out.append((q, ring))
    return out
