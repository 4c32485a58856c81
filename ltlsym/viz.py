"""Plan pictures: the workspace, each robot's prefix and suffix, meetings.

The paper's Fig. 2, better: grid cells (or a graph drawn from its coordinates,
else a spring layout), obstacles, region ids, labelled places, the
communication regions highlighted; each robot's ``prefix`` as a solid line and
its ``suffix`` as a dashed loop, offset a little per robot so shared cells stay
visible; the meeting points of the suffix marked with stars. Headless: figures
are built on matplotlib's Agg canvas, never through ``pyplot``. Optional extra
``plot`` (matplotlib).

Every drawn path is a ``Line2D`` whose gid is ``"prefix:<robot>"`` or
``"suffix:<robot>"``, so scripts (and tests) can find them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .model.wts import WTS, Problem, Region

COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b",
          "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
MEET_FILL = "#ffe680"
OBSTACLE_FILL = "#4d4d4d"


class PlotUnavailable(ImportError):
    """matplotlib is not installed: plan pictures need the ``plot`` extra."""


def _mpl():
    """The matplotlib pieces viz needs, or a clear error naming the extra."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise PlotUnavailable(
            "plan pictures need matplotlib: pip install 'ltlsym[plot]'") from exc
    return Figure, FigureCanvasAgg


# --- positions ---------------------------------------------------------------


def positions(wts: WTS) -> dict[Region, tuple[float, float]]:
    """Where each region of ``wts`` is drawn: grid cells row-major from the top
    left, graph coordinates when every region has one, else a spring layout."""
    layout = wts.layout or {}
    if layout.get("kind") == "grid":
        cols, rows = layout["cols"], layout["rows"]
        return {q: grid_xy(q, rows, cols) for q in wts.regions}
    coords = layout.get("coords") or {}
    if coords and all(q in coords for q in wts.regions):
        return {q: (float(coords[q][0]), float(coords[q][1])) for q in wts.regions}
    return spring_layout(wts.regions, _edges(wts))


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
                  iterations: int = 200) -> dict[Region, tuple[float, float]]:
    """Fruchterman-Reingold force layout (deterministic: starts on a circle)."""
    import numpy as np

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


def meetings(problem: Problem, plan) -> list[Region]:
    """Regions where a group actually meets during one turn of the suffix."""
    if plan is None:
        return []
    out: list[Region] = []
    for joint in plan.suffix:
        at = dict(zip(plan.robots, joint, strict=True))
        for g in problem.groups:
            where = {at[r] for r in g.robots}
            if len(where) == 1 and next(iter(where)) in g.meet_at:
                q = next(iter(where))
                if q not in out:
                    out.append(q)
    return out


# --- drawing -----------------------------------------------------------------


def _draw_grid(ax, wts: WTS, meet: set[Region]) -> None:
    from matplotlib.patches import Rectangle

    layout = wts.layout
    rows, cols = layout["rows"], layout["cols"]
    obstacles = set(layout.get("obstacles") or ())
    free = set(wts.regions)
    for q in range(1, rows * cols + 1):
        x, y = grid_xy(q, rows, cols)
        if q in obstacles or q not in free:
            fill, ec = OBSTACLE_FILL, OBSTACLE_FILL
        else:
            fill, ec = (MEET_FILL if q in meet else "white"), "#999999"
        ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor=fill,
                               edgecolor=ec, linewidth=1.0, zorder=0))
        if q in free:
            ax.text(x - 0.44, y + 0.44, str(q), fontsize=7, color="#555555",
                    ha="left", va="top", zorder=1)
    _draw_labels(ax, wts, positions(wts), 0.40)
    ax.set_xlim(-0.6, cols - 0.4)
    ax.set_ylim(-0.6, rows - 0.4)


def _draw_graph(ax, wts: WTS, meet: set[Region],
                pos: Mapping[Region, tuple[float, float]], unit: float) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle

    segs = [(pos[a], pos[b]) for a, b in _edges(wts)]
    ax.add_collection(LineCollection(segs, colors="#bbbbbb", linewidths=1.5,
                                     zorder=0))
    radius = 0.2 * unit
    for q in wts.regions:
        fill = MEET_FILL if q in meet else "white"
        ax.add_patch(Circle(pos[q], radius, facecolor=fill, edgecolor="#777777",
                            linewidth=1.2, zorder=1))
        ax.text(pos[q][0], pos[q][1], str(q), fontsize=7, color="#333333",
                ha="center", va="center", zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                      "alpha": 0.75})
    _draw_labels(ax, wts, pos, -0.36 * unit)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    pad = 0.6 * unit
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)


def _draw_labels(ax, wts: WTS, pos, dy: float) -> None:
    for q, names in wts.labels.items():
        x, y = pos[q]
        ax.text(x, y - abs(dy) if dy > 0 else y + dy, ", ".join(sorted(names)),
                fontsize=7, style="italic", color="#222222", ha="center",
                va="bottom" if dy > 0 else "top", zorder=2)


def _offset_path(path: Sequence[Region], pos, shift: float):
    xs = [pos[q][0] + shift for q in path]
    ys = [pos[q][1] + shift for q in path]
    return xs, ys


def _arrow(ax, xs, ys, color) -> None:
    """An arrowhead on the first segment that moves (direction of travel)."""
    for k in range(len(xs) - 1):
        if (xs[k], ys[k]) != (xs[k + 1], ys[k + 1]):
            mx, my = (xs[k] + xs[k + 1]) / 2, (ys[k] + ys[k + 1]) / 2
            ax.annotate("", xy=(mx, my), xytext=(xs[k], ys[k]), zorder=4,
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 0,
                                    "mutation_scale": 16})
            return


def _shift(k: int, n: int, unit: float) -> float:
    """The diagonal offset of robot ``k`` of ``n``: overlapping paths stay apart."""
    return (k - (n - 1) / 2) * min(0.12, 0.36 / max(n, 1)) * unit


def _draw_robot(ax, robot: str, prefix, suffix, pos, shift: float,
                color: str) -> None:
    """Prefix solid (ending where the suffix starts), suffix a dashed loop."""
    if prefix:
        xs, ys = _offset_path(list(prefix) + [suffix[0]], pos, shift)
        (line,) = ax.plot(xs, ys, "-", color=color, linewidth=2.2, zorder=3,
                          solid_capstyle="round")
        line.set_gid(f"prefix:{robot}")
        _arrow(ax, xs, ys, color)
    xs, ys = _offset_path(list(suffix) + [suffix[0]], pos, shift)
    still = len(set(suffix)) == 1
    (line,) = ax.plot(xs, ys, "--", color=color, linewidth=2.0, zorder=3,
                      marker="o" if still else None, markersize=12 if still else 0,
                      markerfacecolor="none", markeredgewidth=2)
    line.set_gid(f"suffix:{robot}")
    _arrow(ax, xs, ys, color)
    _draw_start(ax, robot, pos[prefix[0] if prefix else suffix[0]], shift, color)


def _draw_start(ax, robot: str, xy, shift: float, color: str) -> None:
    """A dot and the robot's name at its initial region."""
    sx, sy = xy[0] + shift, xy[1] + shift
    start = ax.scatter([sx], [sy], s=60, c=color, edgecolors="black",
                       linewidths=0.8, zorder=5)
    start.set_gid(f"start:{robot}")
    ax.annotate(robot, (sx, sy), xytext=(4, 4), textcoords="offset points",
                fontsize=9, fontweight="bold", color=color, zorder=6)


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


def plan_figure(problem: Problem, result=None, *, faint: bool = False):
    """A matplotlib ``Figure`` of ``result``'s plan on ``problem``'s workspace
    (just the workspace when there is no plan)."""
    Figure, FigureCanvasAgg = _mpl()
    from matplotlib.lines import Line2D

    plan = None if result is None else result.plan
    groups = panels(problem)
    sizes = [_panel_size(w) for w, _ in groups]
    width = sum(s[0] for s in sizes) + 1.8
    height = max(s[1] for s in sizes) + 1.2
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    meet = meeting_regions(problem)
    met = meetings(problem, plan)
    order = {r: k for k, r in enumerate(problem.robots)}
    n = len(problem.robots)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    for ax, (wts, robots) in zip(axes, groups, strict=True):
        pos = positions(wts)
        unit = _unit(pos, wts)
        if (wts.layout or {}).get("kind") == "grid":
            _draw_grid(ax, wts, meet)
        else:
            _draw_graph(ax, wts, meet, pos, unit)
        if plan is None:
            for r in robots:
                k = order[r]
                _draw_start(ax, r, pos[problem.wts[r].initial], _shift(k, n, unit),
                            COLORS[k % len(COLORS)])
        else:
            for r in robots:
                k = order[r]
                pre, suf = plan.path_of(r)
                _draw_robot(ax, r, pre, suf, pos, _shift(k, n, unit),
                            COLORS[k % len(COLORS)])
            if faint:
                for line in ax.lines:
                    line.set_alpha(0.3)
            here = [q for q in met if q in pos]
            if here:
                corner = 0.3 * unit  # off the centre: ids and paths stay visible
                stars = ax.scatter([pos[q][0] + corner for q in here],
                                   [pos[q][1] - corner for q in here],
                                   marker="*", s=300, c=MEET_FILL, edgecolors="black",
                                   linewidths=1.0, zorder=6)
                stars.set_gid("meetings")
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_visible(False)
        if len(groups) > 1:
            ax.set_title("robots " + ", ".join(robots), fontsize=9)
    handles = [Line2D([], [], color=COLORS[order[r] % len(COLORS)], lw=2.2, label=r)
               for r in problem.robots]
    handles += [Line2D([], [], color="black", lw=2, ls="-", label="prefix"),
                Line2D([], [], color="black", lw=2, ls="--", label="suffix (repeated)")]
    if meet:
        handles.append(Line2D([], [], color="none", marker="s", markersize=11,
                              markerfacecolor=MEET_FILL, markeredgecolor="#999999",
                              label="meeting region"))
    if met:
        handles.append(Line2D([], [], color="none", marker="*", markersize=15,
                              markerfacecolor=MEET_FILL, markeredgecolor="black",
                              label="meeting in the plan"))
    fig.legend(handles=handles, loc="center right", fontsize=8, frameon=False)
    fig.suptitle(_title(problem, result), fontsize=10)
    fig.subplots_adjust(left=0.02, right=1 - 1.7 / width, top=1 - 0.9 / height,
                        bottom=0.03, wspace=0.08)
    return fig


def _panel_size(wts: WTS) -> tuple[float, float]:
    layout = wts.layout or {}
    if layout.get("kind") == "grid":
        return (max(4.0, 1.0 * layout["cols"]), max(4.0, 1.0 * layout["rows"]))
    side = max(4.0, min(10.0, 1.2 * math.sqrt(len(wts.regions)) + 2))
    return side, side


def plot_plan(problem: Problem, result, path, *, dpi: int = 150):
    """Draw ``result``'s plan to ``path`` (format from its suffix: png, svg,
    pdf) and return the figure."""
    fig = plan_figure(problem, result)
    fig.savefig(path, dpi=dpi)
    return fig


# --- animation -----------------------------------------------------------------


def frames(plan, turns: int = 2) -> list[tuple]:
    """The joint states shown: the prefix, ``turns`` turns of the suffix, and
    the return to the suffix's first state that closes the last turn."""
    return list(plan.prefix) + list(plan.suffix) * turns + [plan.suffix[0]]


def animate_plan(problem: Problem, result, path, *, turns: int = 2, fps: float = 2,
                 dpi: int = 80):
    """A GIF stepping through one prefix and ``turns`` turns of the suffix."""
    _mpl()
    from matplotlib.animation import FuncAnimation, PillowWriter

    if result is None or result.plan is None:
        raise ValueError("no plan to animate: the spec has no plan")
    plan = result.plan
    fig = plan_figure(problem, result, faint=True)
    steps = frames(plan, turns)
    where = _robot_artists(fig, problem)
    caption = fig.text(0.02, 0.02, "", fontsize=9)
    n_pre = len(plan.prefix)

    def update(k):
        joint = steps[k]
        for r, (_ax, pos, shift, dot) in where.items():
            q = joint[problem.robots.index(r)]
            dot.set_offsets([[pos[q][0] + shift, pos[q][1] + shift]])
        phase = "prefix" if k < n_pre else \
            f"suffix, turn {min(turns, (k - n_pre) // len(plan.suffix) + 1)}"
        caption.set_text(f"step {k} of {len(steps) - 1} ({phase})")
        return [d for *_, d in where.values()] + [caption]

    anim = FuncAnimation(fig, update, frames=len(steps), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps), dpi=dpi)
    return anim


def _robot_artists(fig, problem: Problem) -> dict:
    """Per robot: its axes, positions, offset and a moving marker."""
    out = {}
    n = len(problem.robots)
    axes = fig.axes
    for ax, (wts, robots) in zip(axes, panels(problem), strict=False):
        pos = positions(wts)
        unit = _unit(pos, wts)
        for r in robots:
            k = problem.robots.index(r)
            shift = _shift(k, n, unit)
            q = wts.initial
            dot = ax.scatter([pos[q][0] + shift], [pos[q][1] + shift], s=180,
                             c=COLORS[k % len(COLORS)], edgecolors="black",
                             linewidths=1.2, zorder=7)
            dot.set_gid(f"robot:{r}")
            out[r] = (ax, pos, shift, dot)
    return out
