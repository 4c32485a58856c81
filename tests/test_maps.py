"""Map workspaces (docs/maps.md): map_server classification, inflation, cells,
places and starts in metres, bad maps, the bundled floor plan, waypoints."""

from __future__ import annotations

import errno
import itertools
import json
import math
import os
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import tmpfs
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

import ltlsym
from ltlsym.engines import exact_engines
from ltlsym.errors import SpecErrors
from ltlsym.model import grid_wts, maps, validate_problem
from ltlsym.model.maps import FREE, OCCUPIED, UNKNOWN
from ltlsym.outputs.waypoints import read_waypoints, world_steps, write_waypoints
from ltlsym.running.cli import main

ROOT = Path(__file__).resolve().parent.parent
MAPS = ROOT / "specs" / "maps"
PATROL = MAPS / "patrol.yaml"
F, X, U = FREE, OCCUPIED, UNKNOWN  # X: occupied


def write_map(folder: Path, pixels, kind: str = "L", name: str = "m",
              suffix: str = ".png", **meta) -> Path:
    """A map YAML and its image (uint8 pixels, ``kind`` the Pillow image mode)."""
    img = Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode=kind)
    img.save(folder / f"{name}{suffix}")
    data = {"image": f"{name}{suffix}", "resolution": 1.0, "origin": [0.0, 0.0, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    data.update(meta)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def meta(mode="trinary", negate=False, occ=0.65, free=0.196) -> maps.MapMeta:
    return maps.MapMeta(Path("x.png"), 1.0, (0.0, 0.0), negate, occ, free, mode)


# ---------------------------------------------------------------- map_server rules


def reference(colour, alpha, mode, negate, occ, free) -> int:
    """One pixel by the rules of map_server's documentation, written plainly."""
    if mode == "raw":
        x = math.floor(sum(colour) / len(colour) + 0.5)
        return F if x == 0 else X if x <= 100 else U
    channels = list(colour) + ([alpha] if alpha is not None and mode == "trinary"
                               else [])
    x = sum(channels) / len(channels)
    p = x / 255.0 if negate else (255 - x) / 255.0
    if mode == "scale" and alpha is not None and alpha < 255:
        return U
    if p > occ:
        return X
    if p < free:
        return F
    return U if mode == "trinary" else X


THRESHOLDS = [(0.65, 0.196), (0.8, 0.2), (0.5, 0.5), (1.0, 0.0), (0.9, 0.1)]


@pytest.mark.parametrize("mode", maps.MODES)
@pytest.mark.parametrize("negate", [False, True])
@pytest.mark.parametrize("occ,free", THRESHOLDS)
def test_every_grey_value_is_classified_as_map_server_does(tmp_path, mode, negate,
                                                           occ, free):
    grey = np.arange(256, dtype=np.uint8).reshape(16, 16)
    path = write_map(tmp_path, grey, "L", suffix=".pgm", mode=mode,
                     negate=int(negate), occupied_thresh=occ, free_thresh=free)
    got = maps.read_map(path).classes
    want = np.array([[reference([x], None, mode, negate, occ, free) for x in row]
                     for row in grey.tolist()])
    assert (got == want).all()


def test_the_map_saver_values_and_the_thresholds_themselves():
    # map_saver writes free 254, occupied 0, unknown 205 (p = 0.196..., just above
    # free_thresh 0.196); a pixel exactly at a threshold is neither free nor
    # occupied: both comparisons are strict.
    grey = np.array([[254, 0, 205, 204, 51]], dtype=np.float64)[:, :, None]
    standard = maps.classify(grey, None, meta())
    assert standard.tolist() == [[F, X, U, U, X]]
    exact = maps.classify(grey, None, meta(occ=0.8, free=0.2))  # 204 -> p 0.2 exactly
    assert exact.tolist() == [[F, X, F, U, U]]
    negated = maps.classify(grey, None, meta(negate=True))
    assert negated.tolist() == [[X, F, X, X, U]]  # 51: p = 0.2, not < 0.196


def test_colour_is_averaged_and_alpha_counts_as_map_server_counts_it():
    rgb = np.array([[[255, 255, 255], [255, 0, 0], [30, 60, 90]]], dtype=np.float64)
    # (255 + 0 + 0) / 3 = 85: p = 0.667 > 0.65, occupied; (30+60+90)/3 = 60
    assert maps.classify(rgb, None, meta()).tolist() == [[F, X, X]]
    white = np.full((1, 3, 1), 255.0)
    alpha = np.array([[255, 0, 128]], dtype=np.uint8)
    # trinary averages the opacity in: (255 + 0) / 2 = 127.5 -> p 0.5, unknown
    assert maps.classify(white, alpha, meta()).tolist() == [[F, U, U]]
    # scale: any transparency is unknown, whatever the colour
    assert maps.classify(white, alpha, meta("scale")).tolist() == [[F, U, U]]
    # raw: the colour is the occupancy value; alpha and negate play no part
    raw = np.array([[[0], [1], [100], [101], [255]]], dtype=np.float64)
    want = [[F, X, X, U, U]]
    assert maps.classify(raw, None, meta("raw")).tolist() == want
    assert maps.classify(raw, np.zeros((1, 5), np.uint8),
                         meta("raw", negate=True)).tolist() == want


def test_scale_mode_counts_the_band_between_thresholds_as_occupied():
    grey = np.array([[[254], [150], [0]]], dtype=np.float64)
    assert maps.classify(grey, None, meta("scale")).tolist() == [[F, X, X]]
    assert maps.classify(grey, None, meta("trinary")).tolist() == [[F, U, X]]


@given(st.lists(st.tuples(st.integers(0, 255), st.integers(0, 255),
                          st.integers(0, 255), st.integers(0, 255)),
                min_size=1, max_size=30),
       st.sampled_from(maps.MODES), st.booleans(),
       st.floats(0, 1), st.floats(0, 1), st.booleans())
def test_classify_agrees_with_the_rules_on_random_pixels(pixels, mode, negate, a, b,
                                                         with_alpha):
    occ, free = max(a, b), min(a, b)
    colour = np.array([p[:3] for p in pixels], dtype=np.float64)[None]
    alpha = np.array([[p[3] for p in pixels]], dtype=np.uint8) if with_alpha else None
    got = maps.classify(colour, alpha, meta(mode, negate, occ, free))[0].tolist()
    want = [reference(p[:3], p[3] if with_alpha else None, mode, negate, occ, free)
            for p in pixels]
    assert got == want


@pytest.mark.parametrize("mode,suffix", [("L", ".pgm"), ("LA", ".png"),
                                         ("RGB", ".png"), ("RGBA", ".png")])
def test_image_files_of_every_kind_read_as_their_pixels(tmp_path, mode, suffix):
    rng = np.random.default_rng(7)
    bands = len(mode)
    data = rng.integers(0, 256, size=(5, 7, bands), dtype=np.uint8)
    pixels = data[:, :, 0] if bands == 1 else data
    omap = maps.read_map(write_map(tmp_path, pixels, mode, suffix=suffix))
    alpha = data[:, :, -1] if mode.endswith("A") else None
    colour = data[:, :, :bands - (alpha is not None)].astype(np.float64)
    want = maps.classify(colour, alpha, omap.meta)
    assert omap.classes.shape == (5, 7) and (omap.classes == want).all()


def test_palette_and_sixteen_bit_images(tmp_path):
    pal = Image.new("P", (3, 1))
    pal.putpalette([255, 255, 255, 0, 0, 0, 205, 205, 205] + [0] * 759)
    pal.putdata([0, 1, 2])
    pal.save(tmp_path / "p.png")
    deep = Image.fromarray(np.array([[65535, 0, 52685]], dtype=np.uint16))
    deep.save(tmp_path / "d.png")
    for name in ("p", "d"):
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump({
            "image": f"{name}.png", "resolution": 1, "origin": [0, 0, 0],
            "occupied_thresh": 0.65, "free_thresh": 0.196}))
        assert maps.read_map(path).classes.tolist() == [[F, X, U]], name


# ---------------------------------------------------------------- inflation, cells


def one_obstacle(size: int = 9, res: float = 1.0) -> maps.OccupancyMap:
    classes = np.zeros((size, size), np.uint8)
    classes[size // 2, size // 2] = OCCUPIED
    return maps.OccupancyMap(maps.MapMeta(Path("x"), res, (0.0, 0.0)), classes)


def blocked_set(grid) -> set[tuple[int, int]]:
    return {(int(i), int(j)) for i, j in zip(*np.nonzero(grid), strict=True)}


@pytest.mark.parametrize("inflate,offsets", [
    (0, {(0, 0)}),
    (0.99, {(0, 0)}),
    (1.0, {(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)}),
    (1.5, {(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)}),
    (2.0, {(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)}
     | {(2, 0), (-2, 0), (0, 2), (0, -2)}),
])
def test_inflation_blocks_pixel_centres_within_the_radius(inflate, offsets):
    got = blocked_set(maps.blocked_pixels(one_obstacle(), inflate))
    assert got == {(4 + i, 4 + j) for i, j in offsets}


def test_inflation_is_in_metres_and_unknown_inflates_only_as_an_obstacle():
    # resolution 0.1 m: 0.2 m is two pixels
    got = blocked_set(maps.blocked_pixels(one_obstacle(res=0.1), 0.2))
    assert (4, 6) in got and (4, 7) not in got and (5, 5) in got and (6, 5) not in got
    classes = np.zeros((5, 5), np.uint8)
    classes[2, 2] = UNKNOWN
    omap = maps.OccupancyMap(maps.MapMeta(Path("x"), 1.0, (0.0, 0.0)), classes)
    assert len(blocked_set(maps.blocked_pixels(omap, 1.0, "obstacle"))) == 5
    assert blocked_set(maps.blocked_pixels(omap, 1.0, "free")) == set()


def test_cells_are_anchored_at_the_lower_left_and_numbered_from_the_top_left():
    # 4 rows x 6 columns of 0.5 m pixels, cells of 1 m (2 x 2 pixels): 2 x 3 cells.
    classes = np.zeros((4, 6), np.uint8)
    classes[0, 5] = OCCUPIED    # top-right pixel: top-right cell, region 3
    classes[3, 0] = UNKNOWN     # bottom-left pixel: bottom-left cell, region 4
    omap = maps.OccupancyMap(maps.MapMeta(Path("x"), 0.5, (10.0, 20.0)), classes)
    grid = maps.abstract(omap, 1.0)
    assert (grid.rows, grid.cols) == (2, 3)
    assert grid.free_regions() == (1, 2, 5, 6)
    assert grid.centre(1) == (10.5, 21.5) and grid.centre(6) == (12.5, 20.5)
    assert maps.abstract(omap, 1.0, unknown="free").free_regions() == (1, 2, 4, 5, 6)
    assert grid.locate(12.9, 21.9) == (None, grid.locate(12.9, 21.9)[1])
    assert "cell 3" in grid.locate(12.9, 21.9)[1]
    assert grid.locate(11.0, 21.0) == (2, "")  # a corner: the cell above-right
    assert grid.locate(10.0, 20.0)[0] is None  # region 4: unknown
    assert "outside the map" in grid.locate(13.0, 20.5)[1]
    assert "outside the map" in grid.locate(10.5, 19.99)[1]


def test_cells_of_a_fractional_number_of_pixels_cover_every_pixel_they_touch():
    # 1 m pixels, 1.5 m cells: cell 0 overlaps pixels 0-1, cell 1 pixels 1-2.
    classes = np.zeros((3, 3), np.uint8)
    classes[:, 1] = OCCUPIED
    grid = maps.abstract(maps.OccupancyMap(maps.MapMeta(Path("x"), 1.0, (0.0, 0.0)),
                                           classes), 1.5)
    assert (grid.rows, grid.cols) == (2, 2) and grid.free_regions() == ()
    classes[:, 1] = FREE
    classes[0, 2] = OCCUPIED    # top row of pixels: only the top row of cells
    grid = maps.abstract(maps.OccupancyMap(maps.MapMeta(Path("x"), 1.0, (0.0, 0.0)),
                                           classes), 1.5)
    assert grid.free_regions() == (1, 3, 4)


def test_the_strip_narrower_than_a_cell_is_left_out():
    classes = np.zeros((5, 5), np.uint8)
    classes[0, :] = OCCUPIED    # the top row: in the uncovered strip
    classes[:, 4] = OCCUPIED    # the right column: likewise
    omap = maps.OccupancyMap(maps.MapMeta(Path("x"), 1.0, (0.0, 0.0)), classes)
    grid = maps.abstract(omap, 2.0)
    assert (grid.rows, grid.cols) == (2, 2) and grid.free_regions() == (1, 2, 3, 4)
    assert "no whole cell" in grid.locate(4.5, 0.5)[1]


def naive_free(blocked: np.ndarray, k: float) -> np.ndarray:
    """Cells by their geometry, one at a time: the pixels a cell overlaps."""
    h, w = blocked.shape
    rows, cols = int(h / k + 1e-9), int(w / k + 1e-9)
    out = np.zeros((rows, cols), bool)

    def overlapped(n: int, cell: int) -> list[int]:
        return [p for p in range(n) if p + 1 > cell * k + 1e-9
                and p < (cell + 1) * k - 1e-9]

    for rb in range(rows):
        for c in range(cols):
            hit = [blocked[h - 1 - b, j] for b in overlapped(h, rb)
                   for j in overlapped(w, c)]
            out[rows - 1 - rb, c] = not any(hit)
    return out


@given(st.integers(1, 12), st.integers(1, 12), st.integers(0, 2**32 - 1),
       st.sampled_from([1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 1.25]))
def test_free_cells_agree_with_a_cell_by_cell_count(h, w, seed, k):
    blocked = np.random.default_rng(seed).random((h, w)) < 0.15
    assert (maps.free_cells(blocked, k) == naive_free(blocked, k)).all()


def test_map_moves_are_the_grid_moves_in_metres():
    classes = np.zeros((6, 8), np.uint8)
    classes[2:4, 2] = OCCUPIED
    classes[0:2, 5] = OCCUPIED
    omap = maps.OccupancyMap(maps.MapMeta(Path("x"), 0.25, (0.0, 0.0)), classes)
    grid = maps.abstract(omap, 0.5)  # 3 x 4 cells
    blocked = [q for q in range(1, 13) if q not in grid.free_regions()]
    assert blocked == [3, 6]
    for moves in (4, 8):
        w = maps.map_wts(grid, 1, moves=moves)
        ref = grid_wts(3, 4, 1, moves=moves, obstacles=blocked, move_cost="euclidean")
        assert w.regions == ref.regions
        assert [(s, d) for s, d, _ in w.moves] == [(s, d) for s, d, _ in ref.moves]
        for (_, _, c), (_, _, rc) in zip(w.moves, ref.moves, strict=True):
            assert math.isclose(c, 0.5 * rc)
    diag = maps.map_wts(grid, 1, moves=8)
    assert math.isclose(diag.cost(7, 12), 0.5 * math.sqrt(2))
    assert diag.cost(2, 7) is None  # would cut the corner of obstacle 3
    assert maps.map_wts(grid, 1, move_cost=2, stay_cost=0).cost(1, 2) == 2
    assert maps.map_wts(grid, 1, move_cost=2, stay_cost=0).cost(1, 1) == 0


# ---------------------------------------------------------------- specs on maps


ROOMS = np.full((8, 10), 254, np.uint8)   # 1 m pixels, origin (-5, 2)
ROOMS[:, 4] = 0                           # a wall at x in [-1, 0) ...
ROOMS[5, 4] = 254                         # ... with a door at y in [4, 5)
ROOMS[0, 9] = 205                         # unknown top-right pixel


def rooms_spec(tmp_path, **workspace) -> dict:
    write_map(tmp_path, ROOMS, name="rooms", origin=[-5.0, 2.0, 0.0])
    ws = {"map": "rooms.yaml", "cell": 1.0}
    ws.update(workspace)
    return {"name": "rooms", "workspace": ws,
            "robots": {"r": {"start": [-4.5, 2.5]}, "s": {"start": 40}},
            "task": "G F r@goal"}


def load(tmp_path, data):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(data, sort_keys=False))
    return ltlsym.load_spec(spec)


def spec_errors(tmp_path, data) -> list[str]:
    with pytest.raises(SpecErrors) as info:
        load(tmp_path, data)
    return [str(e) for e in info.value.errors]


def test_places_and_starts_in_metres_land_in_their_regions(tmp_path):
    data = rooms_spec(tmp_path, places={
        "goal": [4.9, 8.9], "door": [-0.5, 4.5],
        "east": [[0.0, 2.0], [2.0, 4.0]], "edge": [[-5.0, 2.0], [-4.5, 2.5]]})
    data["groups"] = [{"robots": ["r", "s"], "meet_at": [[-0.5, 4.5]]}]
    problem = load(tmp_path, data)
    w = problem.wts["r"]
    # rows of cells from the top (y 9..10 is row 0), 10 columns from x = -5
    assert w.initial == 71 and problem.wts["s"].initial == 40
    assert w.regions_of("goal") == {20} and w.regions_of("door") == {55}
    assert w.regions_of("east") == {66, 67, 76, 77}
    assert w.regions_of("edge") == {71}
    assert problem.groups[0].meet_at == (55,)
    assert 10 not in w.regions and 5 not in w.regions and 55 in w.regions
    assert w.cost(54, 55) == 1.0 and w.cost(55, 45) is None
    validate_problem(problem)


def test_a_place_on_an_obstacle_or_outside_is_named(tmp_path):
    errors = spec_errors(tmp_path, rooms_spec(tmp_path, places={
        "goal": [-0.5, 6.5], "far": [9.0, 2.0], "box": [[-1.0, 3.0], [-0.5, 4.0]],
        "big": [[-5, 2], [6, 3]], "flat": [[0, 3], [2, 3]], "bad": "x"}))
    text = "\n".join(errors)
    assert "workspace.places.goal: place 'goal' at [-0.5, 6.5] lies in cell 35, " \
        "which is an obstacle (pixels: 1 occupied)" in text
    assert "workspace.places.far: place 'far' at [9.0, 2.0] lies outside the map " \
        "(x in [-5, 5), y in [2, 10))" in text
    assert "workspace.places.box: " in text and "covers no free cell" in text
    assert "workspace.places.big: " in text and "reaches outside the map" in text
    assert "workspace.places.flat: " in text and "without area" in text
    assert "workspace.places.bad: a place is a point [x, y] or a box" in text
    assert all(e.startswith(str(tmp_path / "spec.yaml")) for e in errors)
    assert not any("task" in e for e in errors)  # no cascade onto r@goal
    assert len(errors) == 6


def test_bad_starts_say_where_they_are(tmp_path):
    data = rooms_spec(tmp_path, places={"goal": [0.5, 2.5]})
    data["robots"] = {"r": {"start": [-0.5, 8.5]}, "s": {"start": 99},
                      "t": {"start": [1.0]}, "u": {"start": 10}}
    text = "\n".join(spec_errors(tmp_path, data))
    assert "robots.r.start: start [-0.5, 8.5] lies in cell 15, which is an obstacle"\
        in text
    assert "robots.s.start: start 99 is outside the grid of the map (regions 1..80)"\
        in text
    assert "robots.t.start: start [1.0] is not a region id or a point [x, y]" in text
    assert "robots.u.start: start 10 is an obstacle (pixels: 1 unknown)" in text


def test_labels_moves_and_options_of_a_map_workspace(tmp_path):
    problem = load(tmp_path, rooms_spec(tmp_path, moves=8, labels={71: "home"},
                                        places={"goal": [0.5, 2.5], "home": [1.5, 2.5]},
                                        unknown="free", stay_cost=0))
    w = problem.wts["r"]
    assert w.regions_of("home") == {71, 77}
    assert 10 in w.regions  # unknown: free
    assert math.isclose(w.cost(71, 62), math.sqrt(2)) and w.cost(71, 71) == 0
    inflated = load(tmp_path, rooms_spec(tmp_path, inflate=1.0,
                                         places={"goal": [2.5, 2.5]})).wts["r"]
    assert 24 not in inflated.regions and 26 not in inflated.regions  # by the wall
    assert 55 not in inflated.regions  # the door is one cell: closed by inflation
    assert 23 in inflated.regions and 27 in inflated.regions
    assert 20 not in inflated.regions  # next to the unknown pixel


def test_the_map_path_is_relative_to_the_spec_file(tmp_path, monkeypatch):
    data = rooms_spec(tmp_path, places={"goal": [0.5, 2.5]})
    monkeypatch.chdir(ROOT)
    assert load(tmp_path, data).wts["r"].regions_of("goal") == {76}


# ---------------------------------------------------------------- bad maps: exit 2


def run(tmp_path, capsys, data, *extra) -> tuple[int, str]:
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(data, sort_keys=False))
    code = main(["plan", str(spec), "--engine", "explicit", *extra])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


def edit_map(tmp_path, **changes):
    path = tmp_path / "rooms.yaml"
    data = yaml.safe_load(path.read_text())
    for key, value in changes.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    path.write_text(yaml.safe_dump(data))


def test_bad_maps_exit_2_naming_the_file_and_the_key(tmp_path, capsys):
    data = rooms_spec(tmp_path, places={"goal": [0.5, 2.5]})
    rooms = tmp_path / "rooms.yaml"
    edit_map(tmp_path, image="missing.pgm")
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{rooms}: image: no such image file: " in err
    assert "missing.pgm" in err
    (tmp_path / "broken.pgm").write_bytes(b"P5\n10 8\n255\nshort")
    edit_map(tmp_path, image="broken.pgm")
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{rooms}: image: cannot read the image " in err
    (tmp_path / "noise.png").write_bytes(b"not an image at all")
    edit_map(tmp_path, image="noise.png")
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{rooms}: image: cannot read the image " in err
    edit_map(tmp_path, image="rooms.png", resolution=None, resolutoin=1.0,
              mode="binary", origin=[0, 0, 0.5], free_thresh=0.9)
    code, err = run(tmp_path, capsys, data)
    assert code == 2
    assert f"{rooms}: resolutoin: unknown key 'resolutoin'" in err
    assert f"{rooms}: missing key 'resolution'" in err
    assert f"{rooms}: mode: mode must be one of trinary, scale, raw" in err
    assert f"{rooms}: origin: origin yaw is 0.5: rotated maps are not supported" in err
    assert f"{rooms}: free_thresh: free_thresh 0.9 is above occupied_thresh" in err
    assert "(line " in err


def test_bad_map_options_exit_2_naming_the_spec_key(tmp_path, capsys):
    data = rooms_spec(tmp_path, cell=0.5, places={"goal": [0.5, 2.5]})
    spec = tmp_path / "spec.yaml"
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{spec}: workspace.cell: cell 0.5 m is smaller than a " \
        "pixel of the map (resolution 1 m)" in err
    data = rooms_spec(tmp_path, cell=20, places={"goal": [0.5, 2.5]})
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and "workspace.cell: cell 20 m is larger than the map" in err
    data = rooms_spec(tmp_path, places={"goal": [-0.5, 6.5]})
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{spec}: workspace.places.goal: place 'goal' at " \
        "[-0.5, 6.5] lies in cell 35, which is an obstacle" in err
    data = rooms_spec(tmp_path, map="nowhere.yaml", inflate=-1, moves=6,
                      unknown="maybe", grid={"rows": 2})
    code, err = run(tmp_path, capsys, data)
    assert code == 2
    for key in ("workspace.inflate", "workspace.moves", "workspace.unknown",
                "workspace.grid: unknown key 'grid'"):
        assert f"{spec}: {key}" in err
    data = rooms_spec(tmp_path, map="nowhere.yaml")
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{spec}: workspace.map: no such map file: " in err
    (tmp_path / "rooms.yaml").write_text("image: [unclosed\n")
    data["workspace"]["map"] = "rooms.yaml"
    code, err = run(tmp_path, capsys, data)
    assert code == 2 and f"{tmp_path / 'rooms.yaml'}: YAML error in the map file" in err


def test_too_many_regions_are_refused(tmp_path, monkeypatch):
    from ltlsym.model.spec import map as map_kind

    monkeypatch.setattr(map_kind, "MAX_REGIONS", 50)
    text = "\n".join(spec_errors(tmp_path, rooms_spec(tmp_path)))
    assert "workspace.cell: cell 1.0 m gives 72 free regions; at most 50" in text


def test_a_missing_pillow_is_a_clear_error(tmp_path, monkeypatch):
    data = rooms_spec(tmp_path, places={"goal": [0.5, 2.5]})
    monkeypatch.setitem(sys.modules, "PIL", None)
    text = "\n".join(spec_errors(tmp_path, data))
    assert "workspace.map: map workspaces need Pillow: pip install 'ltlsym[maps]'" \
        in text


# ---------------------------------------------------------------- the floor plan


@pytest.fixture(scope="module")
def patrol():
    return ltlsym.load_spec(PATROL)


def test_the_floorplan_files_are_what_the_script_writes():
    script = runpy.run_path(str(MAPS / "make_floorplan.py"))
    pgm = (MAPS / "floorplan" / "floorplan.pgm").read_bytes()
    img = script["floorplan"]()
    assert pgm == f"P5\n{img.shape[1]} {img.shape[0]}\n255\n".encode() + img.tobytes()
    assert (MAPS / "floorplan" / "floorplan.yaml").read_text() == script["MAP_YAML"]


def test_the_floorplan_abstracts_to_its_rooms(patrol):
    grid = maps.map_of(patrol.wts["a"])
    assert (grid.rows, grid.cols) == (8, 11) and grid.cell == 1.0
    assert len(grid.free_regions()) == 41
    w = patrol.wts["a"]
    assert w.regions_of("west_room") == {13, 14, 15, 16, 24, 25, 27, 35, 36, 37, 38}
    assert w.regions_of("window_a") == {13} and w.regions_of("desk_b") == {40}
    assert 26 not in w.regions          # the table
    assert 61 in w.regions and 72 not in w.regions  # the unseen patch
    assert patrol.groups[0].meet_at == (61,)
    assert grid.centre(61) == (3.5, 1.5)


@pytest.mark.parametrize("engine", exact_engines())
@pytest.mark.parametrize("prune", [True, False])
def test_the_floorplan_spec_solves_as_expected(patrol, engine, prune):
    result = ltlsym.solve(patrol, engine=engine, prune=prune)
    assert result.satisfiable is True
    assert math.isclose(result.cost, patrol.expect.cost)
    ltlsym.verify(patrol, result.plan)


def test_waypoints_round_trip_onto_free_cells(patrol, tmp_path):
    result = ltlsym.solve(patrol, engine="explicit", prune=False)
    plan = result.plan
    out = tmp_path / "out.yaml"
    written = write_waypoints(patrol, plan, out)
    data = read_waypoints(out)
    assert data == written
    assert data["frame_id"] == "map" and data["loop_from"] == len(plan.prefix)
    assert data["steps"] == len(plan.prefix) + len(plan.suffix)
    assert set(data["robots"]) == {"a", "b"}
    run = list(plan.prefix) + list(plan.suffix)
    for k, robot in enumerate(plan.robots):
        grid = maps.map_of(patrol.wts[robot])
        for step, pose in enumerate(data["robots"][robot]):
            assert pose["step"] == step and pose["region"] == run[step][k]
            q, why = grid.locate(pose["x"], pose["y"])
            assert q == pose["region"], why
            i = grid.occupancy.height - 1 - math.floor((pose["y"] + 1.0) / 0.05)
            j = math.floor((pose["x"] + 2.0) / 0.05)
            assert not grid.blocked[i, j]
        poses = data["robots"][robot]
        for a, b in zip(poses, poses[1:], strict=False):
            if (a["x"], a["y"]) != (b["x"], b["y"]):
                assert math.isclose(b["yaw"], math.atan2(b["y"] - a["y"],
                                                         b["x"] - a["x"]),
                                    abs_tol=1e-6)


def test_the_plan_json_gains_world_coordinates(capsys, tmp_path):
    out = tmp_path / "wp.yaml"
    code = main(["plan", str(PATROL), "--engine", "explicit", "--json",
                 "--waypoints", str(out)])
    captured = capsys.readouterr()
    assert code == 0 and f"waypoints: {out}" in captured.err
    plan = json.loads(captured.out)
    world = plan["world"]
    assert world["frame"] == "map"
    assert len(world["prefix"]) == len(plan["prefix"])
    assert len(world["suffix"]) == len(plan["suffix"])
    problem = ltlsym.load_spec(PATROL)
    grid = maps.map_of(problem.wts["a"])
    for joint, xy in zip(plan["prefix"] + plan["suffix"],
                         world["prefix"] + world["suffix"], strict=True):
        for robot in ("a", "b"):
            assert grid.locate(*xy[robot])[0] == joint[robot]
    assert read_waypoints(out)["spec"] == "floorplan-patrol"


def test_world_steps_and_waypoints_need_a_map(capsys, tmp_path):
    problem = ltlsym.load_spec(ROOT / "specs" / "paper.yaml")
    result = ltlsym.solve(problem, engine="explicit", prune=False)
    assert world_steps(problem, result.plan) is None
    assert "world" not in result.to_dict()
    out = tmp_path / "x.yaml"
    code = main(["plan", str(ROOT / "specs" / "paper.yaml"), "--waypoints", str(out)])
    assert code == 2
    assert "--waypoints needs a map workspace" in capsys.readouterr().err
    assert not out.exists()


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder this process cannot write into: mode 0555, or (as root, who may
    write anywhere) a small tmpfs mounted read-only; unmounted afterwards."""
    where = tmp_path / "ro"
    where.mkdir()
    if os.geteuid() != 0:
        where.chmod(0o555)
        yield where
        where.chmod(0o755)
        return
    with tmpfs(where, "size=64k,ro"):
        yield where


@pytest.mark.parametrize("where", ["missing", "directory", "read-only"])
def test_waypoints_that_cannot_be_written_are_refused_before_solving(
        capsys, tmp_path, monkeypatch, request, where):
    from ltlsym.running import cli

    monkeypatch.setattr(cli.api, "solve", lambda *a, **k: pytest.fail("solved"))
    if where == "missing":
        out, why = tmp_path / "nope" / "wp.yaml", f"no directory {tmp_path / 'nope'}"
    elif where == "directory":
        out, why = tmp_path, "is a directory"
    else:
        out = request.getfixturevalue("read_only_folder") / "wp.yaml"
        why = "Read-only file system" if os.geteuid() == 0 else "Permission denied"
    assert main(["plan", str(PATROL), "--waypoints", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert lines == [f"ltlsym: --waypoints {out}: cannot write: {why}"]
    assert where == "directory" or not out.exists()


def test_waypoints_are_written_whole(capsys, tmp_path, monkeypatch):
    out = tmp_path / "wp.yaml"
    assert main(["plan", str(PATROL), "--engine", "explicit", "--waypoints",
                 str(out)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["wp.yaml"]  # no temporary
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
    before = out.read_bytes()

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    monkeypatch.setattr(os, "replace", full)  # the disk fills before the rename
    capsys.readouterr()
    assert main(["plan", str(PATROL), "--engine", "explicit", "--alpha", "2",
                 "--waypoints", str(out)]) == 3
    err = capsys.readouterr().err.splitlines()
    assert err == [f"ltlsym: --waypoints {out}: cannot write: No space left on "
                   "device"]
    assert out.read_bytes() == before                  # the old file stays whole
    assert [p.name for p in tmp_path.iterdir()] == ["wp.yaml"]


def test_check_runs_the_map_spec_with_both_engines(capsys):
    for engine in exact_engines():
        for extra in ([], ["--no-prune"]):
            code = main(["check", str(MAPS), "--engine", engine, "-q", *extra])
            out = capsys.readouterr().out
            assert code == 0 and "floorplan-patrol" in out and "met" in out


# ---------------------------------------------------------------- pictures


def test_the_plan_is_drawn_over_the_map_in_metres(patrol, tmp_path):
    from ltlsym.outputs import viz

    result = ltlsym.solve(patrol, engine="explicit", prune=False)
    out = tmp_path / "patrol.png"
    fig = viz.plot_plan(patrol, result, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = fig.axes[0]
    extents = [tuple(im.get_extent()) for im in ax.get_images()]
    # the map image and the cells over it, both in metres (the cells are whole)
    assert extents == [(-2.0, 9.0, -1.0, 7.0)] * 2
    assert ax.get_xlim() == (-2.0, 9.0) and ax.get_ylim() == (-1.0, 7.0)
    assert len(ax.get_xticks()) > 2                 # world axes, not bare
    grid = maps.map_of(patrol.wts["a"])
    for robot in patrol.robots:
        prefix, suffix = result.plan.path_of(robot)
        (pre,) = [ln for ln in ax.lines if ln.get_gid() == f"prefix:{robot}"]
        centres = np.array([grid.centre(q) for q in prefix + suffix[:1]])
        offset = np.column_stack([pre.get_xdata(), pre.get_ydata()]) - centres
        assert np.allclose(offset, offset[0]) and np.abs(offset).max() < 0.2
        # the suffix runs in lanes beside the moves between region centres
        (suf,) = [ln for ln in ax.lines if ln.get_gid() == f"suffix:{robot}"]
        loop = [grid.centre(q) for q in suffix + suffix[:1]]
        moves = [(a, b) for a, b in itertools.pairwise(loop) if a != b]
        points = np.column_stack([suf.get_xdata(), suf.get_ydata()])
        assert len(points) >= len(moves) > 0
        for p in points:
            assert min(_to_segment(p, a, b) for a, b in moves) < 0.2


def _to_segment(p, a, b) -> float:
    """Distance from point ``p`` to the segment from ``a`` to ``b``."""
    p, a, b = (np.asarray(v, float) for v in (p, a, b))
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def test_the_animation_fades_the_plan_not_the_map(patrol):
    from ltlsym.outputs import viz

    result = ltlsym.solve(patrol, engine="explicit", prune=False)

    def alphas(fig) -> dict:
        ax = fig.axes[0]
        return {a.get_gid(): a.get_alpha() for a in
                [*ax.images, *ax.collections, *ax.lines, *ax.patches, *ax.texts]
                if a.get_gid()}

    sharp, faint = alphas(viz.plan_figure(patrol, result)), alphas(
        viz.film(patrol, result).figure)
    drawn = {g for g in sharp if g.startswith(("map:", "id:", "place:"))}
    assert {"map:image", "map:cells", "map:grid", "id:61", "place:window_a",
            "place:west_room"} <= drawn
    assert all(faint[g] == sharp[g] for g in drawn)      # the map stays as it is
    assert sharp["map:grid"] == 0.6
    for robot in patrol.robots:
        for gid in (f"prefix:{robot}", f"suffix:{robot}", f"start:{robot}"):
            assert sharp[gid] is None and faint[gid] == 0.3


def test_the_meeting_ring_is_the_map_cell(patrol):
    from ltlsym.outputs import viz

    result = ltlsym.solve(patrol, engine="explicit", prune=False)
    film = viz.film(patrol, result)
    ax = film.figure.axes[0]
    (ring,) = [p for p in ax.patches if p.get_gid() == "meeting-now:61"]
    grid = maps.map_of(patrol.wts["a"])
    x, y = grid.centre(61)
    assert (ring.get_x(), ring.get_y(), ring.get_width(), ring.get_height()) == \
        (x - 0.5, y - 0.5, 1.0, 1.0)
    steps = [k for k, c in enumerate(film.captions) if "a, b meet at 61" in c]
    assert steps
    film.update(steps[0])
    assert ring.get_visible()
    film.update(0)
    assert not ring.get_visible()


def test_the_map_image_shades_the_inflation():
    from ltlsym.outputs import mapviz

    classes = np.zeros((5, 5), np.uint8)
    classes[2, 2] = OCCUPIED
    omap = maps.OccupancyMap(maps.MapMeta(Path("x"), 1.0, (0.0, 0.0)), classes)
    rgb = mapviz.map_rgb(maps.abstract(omap, 1.0, inflate=1.0))
    white, dark = rgb[0, 0].tolist(), rgb[2, 2].tolist()
    assert white == [255, 255, 255] and dark == [64, 64, 64]
    shaded = rgb[2, 1].tolist()
    assert shaded == rgb[1, 2].tolist() and shaded not in (white, dark)
    assert rgb[1, 1].tolist() == white   # sqrt(2) m away: not inflated


# ---------------------------------------------------------------- bands and headers


def full_blocked(omap, inflate: float, unknown: str = "obstacle"):
    """The inflation on the whole image at once (the reference for the bands)."""
    from scipy.ndimage import distance_transform_edt

    blocked = omap.classes == OCCUPIED
    if unknown == "obstacle":
        blocked |= omap.classes == UNKNOWN
    radius = inflate / omap.meta.resolution
    if radius < 1 or not blocked.any() or blocked.all():
        return blocked
    return distance_transform_edt(~blocked) <= radius + maps.EPS


def brute_free(blocked, k: float):
    """A cell is free when no pixel it overlaps is blocked: cell by cell."""
    height, width = blocked.shape
    rows, cols = int(math.floor(height / k + maps.EPS)), \
        int(math.floor(width / k + maps.EPS))
    up = blocked[::-1]
    out = np.zeros((rows, cols), bool)
    for r in range(rows):
        for c in range(cols):
            r0, r1 = math.floor(r * k + maps.EPS), min(math.ceil((r + 1) * k
                                                                 - maps.EPS), height)
            c0, c1 = math.floor(c * k + maps.EPS), min(math.ceil((c + 1) * k
                                                                 - maps.EPS), width)
            out[r, c] = not up[r0:r1, c0:c1].any()
    return out[::-1]


@given(st.data())
def test_bands_give_what_the_whole_image_gives(data):
    import ltlsym.model.maps as m

    height = data.draw(st.integers(1, 24))
    width = data.draw(st.integers(1, 24))
    cells = data.draw(st.lists(st.sampled_from([F, F, F, X, U]),
                               min_size=height * width, max_size=height * width))
    classes = np.array(cells, np.uint8).reshape(height, width)
    omap = maps.OccupancyMap(meta(), classes)
    inflate = data.draw(st.sampled_from([0.0, 1.0, 1.5, 2.0, 2.9, 3.3, 5.0]))
    k = data.draw(st.sampled_from([1.0, 1.5, 2.0, 2.5, 3.0]))
    band = data.draw(st.integers(1, 3 * width))
    disk = data.draw(st.sampled_from([0, m.MAX_DISK]))  # 0: distance transforms
    saved = m.BAND_PIXELS, m.MAX_DISK
    m.BAND_PIXELS, m.MAX_DISK = band, disk  # bands of one row up to a few
    try:
        blocked = maps.blocked_pixels(omap, inflate)
        free = maps.free_cells(blocked, k)
    finally:
        m.BAND_PIXELS, m.MAX_DISK = saved
    assert (blocked == full_blocked(omap, inflate)).all()
    assert free.shape == brute_free(blocked, k).shape
    assert (free == brute_free(blocked, k)).all()


@pytest.mark.parametrize("kind", ["L", "LA", "RGB", "RGBA", "I;16", "P"])
def test_read_map_in_bands_classifies_as_the_whole_image(tmp_path, kind,
                                                         monkeypatch):
    rng = np.random.default_rng(7)
    pixels = rng.integers(0, 256, (23, 17), dtype=np.uint8)
    if kind == "I;16":
        img = Image.fromarray(pixels.astype(np.uint16) * 257)
    else:
        img = Image.fromarray(pixels, "L").convert(kind)
    img.save(tmp_path / "m.png")
    data = {"image": "m.png", "resolution": 1.0, "origin": [0.0, 0.0, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(data))
    whole = maps.classify(*maps.read_image(tmp_path / "m.png"),
                          maps.read_meta(tmp_path / "m.yaml"))
    monkeypatch.setattr(maps, "BAND_PIXELS", 40)  # two or three rows a band
    banded = maps.read_map(tmp_path / "m.yaml").classes
    assert (banded == whole).all()


def test_the_cell_count_is_checked_before_any_pixel_is_decoded(tmp_path,
                                                               monkeypatch):
    data = rooms_spec(tmp_path)
    monkeypatch.setattr(maps, "MAX_CELLS", 50)

    def no_decoding(*args, **kwargs):
        raise AssertionError("decoded")

    monkeypatch.setattr(maps, "_raw_channels", no_decoding)
    text = "\n".join(spec_errors(tmp_path, data))
    assert "workspace.cell: cell 1.0 m cuts the " in text
    assert "cells; at most 50 (take larger cells)" in text


def test_the_pixel_count_is_checked_from_the_header(tmp_path, monkeypatch):
    path = write_map(tmp_path, np.full((30, 40), 255))
    monkeypatch.setattr(maps, "MAX_PIXELS", 1000)
    monkeypatch.setattr(maps, "_raw_channels", lambda img: pytest.fail("decoded"))
    with pytest.raises(SpecErrors, match=r"has 40x30 pixels; at most 1,000 are read"):
        maps.read_map(path)


def test_a_map_image_larger_than_the_memory_left_is_a_resource_limit(tmp_path):
    from ltlsym.errors import ResourceLimit
    from ltlsym.limits import Limits, rss_bytes

    path = write_map(tmp_path, np.full((300, 400), 255))
    tight = Limits(max_memory=rss_bytes() + 100_000)  # 120,000 pixels need more
    with pytest.raises(ResourceLimit, match=r"the map image .*m\.png \(400x300 "
                       r"pixels\) needs about .* to read"):
        maps.read_map(path, tight)
    assert maps.read_map(path).classes.shape == (300, 400)  # no cap: read
