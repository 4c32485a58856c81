"""Pictures of map workspaces (docs/maps.md): the plan over the map image.

:func:`draw_map` is the map case of :func:`ltlsym.outputs.viz.draw_workspace`: the
image as map_server reads it (free white, occupied dark, unknown grey), the
obstacles after inflation shaded, the cells that are not regions hatched
faintly, the region grid faint, meeting regions, region ids (on small grids)
and each place's name once. :func:`world_axes`, called at the end of a map
panel, gives its axes in metres in the map frame; :func:`panel_size` its size.
Robots' paths are drawn by ltlsym.outputs.viz at the region centres (the wTS layout's
``coords``).
"""

from __future__ import annotations

import numpy as np

from ..model.maps import OCCUPIED, UNKNOWN, MapGrid, map_of
from ..model.wts import WTS, Region

FREE_RGB = (1.0, 1.0, 1.0)
OCCUPIED_RGB = (0.25, 0.25, 0.25)
UNKNOWN_RGB = (0.72, 0.72, 0.72)
INFLATED_RGBA = (0.93, 0.45, 0.2, 0.45)
BLOCKED_CELL_RGBA = (0.4, 0.4, 0.4, 0.18)
GRID_COLOUR = "#9aa7b8"
MEET_RGBA = (1.0, 0.85, 0.2, 0.55)
MAX_IDS = 400  # region ids are written on grids of at most this many regions
MAX_LINES = 150  # the cell grid is drawn when it has at most this many per side


MAX_IMAGE_SIDE = 1500
"""Pixels of the map image drawn on its long side at most (every n-th pixel
of a larger map: the picture has fewer anyway)."""


def map_rgb(grid: MapGrid, step: int = 1) -> np.ndarray:
    """The map image as uint8 RGB: classes, with the inflated pixels shaded;
    every ``step``-th pixel in each direction."""
    classes = grid.occupancy.classes[::step, ::step]
    blocked = grid.blocked[::step, ::step]
    out = np.empty(classes.shape + (3,), np.float32)
    out[...] = FREE_RGB
    out[classes == OCCUPIED] = OCCUPIED_RGB
    out[classes == UNKNOWN] = UNKNOWN_RGB
    shade = blocked & (classes != OCCUPIED)
    if grid.unknown == "obstacle":
        shade &= classes != UNKNOWN
    a = INFLATED_RGBA[3]
    out[shade] = (1 - a) * out[shade] + a * np.array(INFLATED_RGBA[:3])
    return np.round(out * 255).astype(np.uint8)


def grid_of(wts: WTS) -> MapGrid:
    """The map of a map workspace (ltlsym.outputs.viz calls these for layout kind
    ``"map"`` only)."""
    grid = map_of(wts)
    if grid is None:
        raise ValueError("not a map workspace (workspace: {map: ...})")
    return grid


def _cell_extent(grid: MapGrid) -> tuple[float, float, float, float]:
    x0, y0 = grid.occupancy.meta.origin
    return (x0, x0 + grid.cols * grid.cell, y0, y0 + grid.rows * grid.cell)


def _draw_cells(ax, grid: MapGrid, meet: set[Region]) -> None:
    """Cells that are not regions shaded, meeting regions filled, the grid faint."""
    from matplotlib.collections import LineCollection

    extent = _cell_extent(grid)
    blocked = np.zeros((grid.rows, grid.cols, 4), np.float32)
    blocked[~grid.free] = BLOCKED_CELL_RGBA
    for q in meet:
        if 1 <= int(q) <= grid.rows * grid.cols:
            r, c = grid.cell_of(int(q))
            blocked[r, c] = MEET_RGBA
    step = _step(grid.rows, grid.cols)
    ax.imshow(blocked[::step, ::step], extent=extent, origin="upper",
              interpolation="nearest", zorder=0.5, gid="map:cells")
    if max(grid.rows, grid.cols) > MAX_LINES:
        return
    x_min, x_max, y_min, y_max = extent
    xs = x_min + grid.cell * np.arange(grid.cols + 1)
    ys = y_min + grid.cell * np.arange(grid.rows + 1)
    segs = [((x, y_min), (x, y_max)) for x in xs] + \
        [((x_min, y), (x_max, y)) for y in ys]
    ax.add_collection(LineCollection(segs, colors=GRID_COLOUR, linewidths=0.5,
                                     alpha=0.6, zorder=0.6, gid="map:grid"))


def _draw_names(ax, wts: WTS, grid: MapGrid) -> None:
    """Region ids in the cell corners (small grids) and each label once."""
    coords = (wts.layout or {})["coords"]
    half = 0.46 * grid.cell
    if len(wts.regions) <= MAX_IDS:
        for q in wts.regions:
            x, y = coords[q]
            ax.text(x - half, y + half, str(q), fontsize=6, color="#667085",
                    ha="left", va="top", zorder=1, gid=f"id:{q}")
    where: dict[str, list[tuple[float, float]]] = {}
    for q, names in wts.labels.items():
        for name in names:
            where.setdefault(name, []).append(coords[q])
    for name, points in sorted(where.items()):
        mx = sum(p[0] for p in points) / len(points)
        my = sum(p[1] for p in points) / len(points)
        x, y = min(points, key=lambda p: (p[0] - mx) ** 2 + (p[1] - my) ** 2)
        spread = len(points) > 1
        ax.text(x, y - (0 if spread else 0.3 * grid.cell), name, fontsize=7,
                style="italic", color="#1d2939", ha="center",
                va="center" if spread else "top", zorder=2, gid=f"place:{name}",
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                      "alpha": 0.6})


def draw_map(ax, wts: WTS, meet: set[Region]) -> None:
    """A map workspace: image, inflation, cells, grid, meeting regions, names."""
    grid = grid_of(wts)
    x_min, x_max, y_min, y_max = grid.occupancy.extent()
    step = _step(grid.occupancy.height, grid.occupancy.width)
    ax.imshow(map_rgb(grid, step), extent=(x_min, x_max, y_min, y_max),
              origin="upper", interpolation="nearest", zorder=0, gid="map:image")
    _draw_cells(ax, grid, meet)
    _draw_names(ax, wts, grid)


def _step(height: int, width: int) -> int:
    """Every how many pixels an image of ``height x width`` is drawn."""
    return max(1, -(-max(height, width) // MAX_IMAGE_SIDE))


def cell_patch(wts: WTS, xy, **style):
    """The square of the map cell centred at ``xy`` (metres), e.g. the ring the
    animation shows around a meeting region."""
    from matplotlib.patches import Rectangle

    half = grid_of(wts).cell / 2
    return Rectangle((xy[0] - half, xy[1] - half), 2 * half, 2 * half, **style)


def panel_size(wts: WTS) -> tuple[float, float]:
    """Inches of a map panel: the map's aspect, 6 to 10 inches on its long side."""
    x_min, x_max, y_min, y_max = grid_of(wts).occupancy.extent()
    width, height = x_max - x_min, y_max - y_min
    long = max(6.0, min(10.0, 0.8 * max(width, height)))
    scale = long / max(width, height)
    return max(3.0, width * scale), max(3.0, height * scale) + 0.6


def world_axes(ax, wts: WTS) -> None:
    """Axes in metres over the whole map, and a key to its shading."""
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    grid = grid_of(wts)
    x_min, x_max, y_min, y_max = grid.occupancy.extent()
    ax.set_xlim(x_min, x_max)
    ax.set_ylim(y_min, y_max)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(nbins=10, steps=[1, 2, 5, 10]))
    ax.tick_params(labelsize=7)
    ax.set_xlabel(f"x, y in metres (map frame); cells of {grid.cell:g} m",
                  fontsize=8)
    for spine in ax.spines.values():
        spine.set_visible(True)
    key = [Patch(facecolor=OCCUPIED_RGB, label="occupied"),
           Patch(facecolor=UNKNOWN_RGB, label="unknown"),
           Patch(facecolor=INFLATED_RGBA, label=f"inflation ({grid.inflate:g} m)"),
           Patch(facecolor=BLOCKED_CELL_RGBA, edgecolor=GRID_COLOUR,
                 label="not a region")]
    ax.legend(handles=key, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              fontsize=7, frameon=False)
