"""Workspaces from occupancy grid maps (docs/maps.md).

A map is what ROS ``map_server`` / Nav2 save: a YAML file (``image``,
``resolution``, ``origin``, ``negate``, ``occupied_thresh``, ``free_thresh``,
``mode``) next to a PGM or PNG image. The data flows one way::

    read_map -> classify (free / occupied / unknown, the map_server rules)
             -> blocked pixels (unknown as obstacle or free) -> inflate (radius)
             -> cells of ``cell`` metres (free when every pixel is free)
             -> map_wts (grid ids, 4- or 8-neighbour moves, costs in metres)

The map frame: ``origin`` is the pose of the lower-left corner of the
lower-left pixel; image row 0 is the top of the map. Cells are anchored at the
origin; region ids are grid ids, row-major from the top-left cell (as in grid
workspaces, docs/spec-format.md). Every step is vectorized with numpy; Pillow
(the ``maps`` extra) reads the image.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np
import yaml

from ..errors import SpecError, SpecErrors
from ..files import UnreadableFile, open_regular, read_regular
from ..limits import (
    NO_LIMITS,
    Limits,
    format_size,
    memory_cap,
    memory_exceeded,
    memory_room,
)
from .builders import _check_cost
from .wts import WTS, Region
from .wts import map_of as map_of  # where it was first defined

FREE, OCCUPIED, UNKNOWN = 0, 1, 2
CLASS_NAMES = ("free", "occupied", "unknown")
MODES = ("trinary", "scale", "raw")
MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh",
            "free_thresh", "mode")
MAP_REQUIRED = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")
UNKNOWN_AS = ("obstacle", "free")
MAX_PIXELS = 64_000_000
"""Pixels of a map image at most, checked from its header before decoding."""
MAX_CELLS = 2_000_000
"""Cells of a map's region grid at most (free or not), checked from the image
header before decoding: each costs work and memory whether free or not."""
MAP_FILE_BYTES = 2**20
BAND_PIXELS = 1 << 20
MAX_DISK = 16
"""Inflation radii (pixels) up to this are dilations by a disk, larger ones
distance transforms."""
"""Pixels per band of rows when classifying, inflating and cutting into
cells: temporaries stay a few bands' worth, not whole-image float arrays."""
EPS = 1e-9  # slack on cell boundaries computed in floating point


# ---------------------------------------------------------------- the map file


@dataclass(frozen=True)
class MapMeta:
    """The map YAML, checked: what map_server reads besides the image."""

    image: Path
    resolution: float
    origin: tuple[float, float]
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    mode: str = "trinary"
    source: str | None = None


class MapError(SpecError):
    """A map file refused: file, key, reason and, where known, the key's line
    (``line``, also at the end of the reason, as in spec errors)."""

    def __init__(self, file: str | None, path: str, reason: str,
                 line: int | None = None):
        super().__init__(file, path, f"{reason} (line {line})" if line else reason)
        self.line = line


class _Errors:
    """Errors found in one map file: ``MapError(file, key, reason (line N))``."""

    def __init__(self, file: str | None, lines: Mapping[str, int] | None = None):
        self.file, self.lines = file, lines or {}
        self.errors: list[SpecError] = []

    def add(self, key: str, reason: str) -> None:
        self.errors.append(MapError(self.file, key, reason, self.lines.get(key)))

    def raise_any(self) -> None:
        if self.errors:
            raise SpecErrors(self.errors)


def _number(value: object) -> TypeGuard[float]:
    return (not isinstance(value, bool) and isinstance(value, (int, float))
            and math.isfinite(value))


def _key_lines(text: str) -> dict[str, int]:
    """1-based line of each top-level key of a YAML mapping (best effort)."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return {}
    if not isinstance(node, yaml.MappingNode):
        return {}
    return {k.value: k.start_mark.line + 1 for k, _ in node.value
            if isinstance(k, yaml.ScalarNode)}


def read_meta(path) -> MapMeta:
    """Read and check a map YAML; raises :class:`SpecErrors` (file, key, reason)."""
    file = str(path)
    try:
        text = read_regular(path, "map", MAP_FILE_BYTES).decode("utf-8")
        data = yaml.safe_load(text)
    except UnreadableFile as err:
        reason = "no such map file" if err.reason == "no such file" else err.reason
        raise SpecErrors([MapError(file, "", reason)]) from None
    except (OSError, UnicodeDecodeError) as err:
        raise SpecErrors([MapError(file, "", f"cannot read the map file: {err}")]) \
            from None
    except yaml.YAMLError as err:
        raise SpecErrors([MapError(file, "", f"YAML error in the map file: "
                                    f"{' '.join(str(err).split())}")]) from None
    errs = _Errors(file, _key_lines(text))
    if not isinstance(data, dict):
        errs.add("", "a map file is a mapping with keys " + ", ".join(MAP_KEYS))
        errs.raise_any()
    return meta_from_dict(data, file, errs)


def meta_from_dict(data: Mapping, source: str | None = None,
                   errs: _Errors | None = None) -> MapMeta:
    """A :class:`MapMeta` from map YAML data; ``image`` is taken relative to the
    folder of ``source`` (the map file), as map_server does."""
    errs = errs or _Errors(source)
    for key in data:
        if key not in MAP_KEYS:
            errs.add(str(key), f"unknown key {key!r}; a map file has the keys "
                     + ", ".join(MAP_KEYS))
    for key in MAP_REQUIRED:
        if key not in data:
            errs.add("", f"missing key {key!r}")
    image = data.get("image")
    if "image" in data and (not isinstance(image, str) or not image):
        errs.add("image", f"image must be the path of the image file, got {image!r}")
    res = data.get("resolution")
    if "resolution" in data and not (_number(res) and res > 0):
        errs.add("resolution", f"resolution must be a number > 0 (metres per "
                 f"pixel), got {res!r}")
    origin = _check_origin(data, errs)
    negate = data.get("negate", 0)
    if isinstance(negate, bool) or negate in (0, 1):
        negate = bool(negate)
    else:
        errs.add("negate", f"negate must be 0 or 1, got {negate!r}")
    occ, free = data.get("occupied_thresh"), data.get("free_thresh")
    for key, value in (("occupied_thresh", occ), ("free_thresh", free)):
        if key in data and not (_number(value) and 0 <= value <= 1):
            errs.add(key, f"{key} must be a number in [0, 1], got {value!r}")
    if _number(occ) and _number(free) and free > occ:
        errs.add("free_thresh", f"free_thresh {free} is above occupied_thresh {occ}")
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        errs.add("mode", f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    errs.raise_any()  # from here on, the required keys are there and valid
    folder = Path(source).parent if source else Path(".")
    return MapMeta(folder / data["image"], float(data["resolution"]), origin, negate,
                   float(data["occupied_thresh"]), float(data["free_thresh"]), mode,
                   source)


def _check_origin(data: Mapping, errs: _Errors) -> tuple[float, float]:
    origin = data.get("origin")
    if "origin" not in data:
        return (0.0, 0.0)
    if (not isinstance(origin, list) or len(origin) not in (2, 3)
            or not all(_number(v) for v in origin)):
        errs.add("origin", f"origin must be [x, y, yaw] (numbers), got {origin!r}")
        return (0.0, 0.0)
    if len(origin) == 3 and origin[2] != 0:
        errs.add("origin", f"origin yaw is {origin[2]}: rotated maps are not "
                 "supported (give yaw 0)")
    return (float(origin[0]), float(origin[1]))


# ---------------------------------------------------------------- the image


def _pillow():
    try:
        from PIL import Image
    except ImportError:
        raise SpecErrors([MapError(None, "", "map workspaces need Pillow: "
                                    "pip install 'ltlsym[maps]'")]) from None
    return Image


def read_image(path, source: str | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """The image as ``(colour, alpha)``: colour channels as float64 ``(H, W, c)``
    in 0..255 (16-bit images scaled down), alpha ``(H, W)`` uint8 or ``None``.
    Errors name ``source`` (the map file) and its key ``image``."""
    with _opened(path, source) as img:
        return _channels(img)


@contextmanager
def _opened(path, source: str | None, limits: Limits = NO_LIMITS
            ) -> Iterator[Any]:
    """The decoded Pillow image of map image ``path``, refused before decoding
    when it is not a regular file, has more than ``MAX_PIXELS`` pixels
    (:class:`SpecErrors`, naming ``source`` and its key ``image``) or needs
    more memory than is left under the limits (:class:`ResourceLimit`)."""
    Image = _pillow()
    where = Path(path)
    try:
        with open_regular(where, "map image") as fh, Image.open(fh) as img:
            check_image_size(img.width, img.height, where, source)
            check_image_memory(img, where, limits)
            img.load()
            yield img
            return
    except (UnreadableFile, OSError, ValueError, SyntaxError,
            Image.DecompressionBombError) as err:
        reason = _image_error(where, err)
    raise SpecErrors([MapError(source, "image", reason)])


def _image_error(where: Path, err: Exception) -> str:
    """Why map image ``where`` cannot be read, from the error opening it."""
    if isinstance(err, UnreadableFile):
        if err.reason == "no such file":
            return f"no such image file: {where}"
        if err.reason.startswith("is a directory"):
            return f"the image {where} is a directory"
        return f"the image {where} {err.reason}"
    if isinstance(err, FileNotFoundError):
        return f"no such image file: {where}"
    return f"cannot read the image {where}: {err}"


def check_image_size(width: int, height: int, where, source: str | None) -> None:
    """Refuse an image of more than ``MAX_PIXELS`` pixels (from its header)."""
    if width * height > MAX_PIXELS:
        raise SpecErrors([MapError(source, "image", f"{where} has {width}x{height} "
                                   f"pixels; at most {MAX_PIXELS:,} are read")])


def decode_bytes(img) -> int:
    """About the memory that decoding and classifying ``img`` takes (from its
    header): the decoded image twice (Pillow's and numpy's copy, and a
    conversion for palette and other modes), a class and a blocked byte per
    pixel."""
    depth = {"1": 1, "L": 1, "LA": 2, "RGB": 3, "RGBA": 4, "I;16": 2, "I;16B": 2,
             "I;16L": 2, "I;16N": 2}.get(img.mode, 8)
    return img.width * img.height * (2 * depth + 3)


def check_image_memory(img, where, limits: Limits = NO_LIMITS) -> None:
    """Raise :class:`ResourceLimit` before decoding when ``img`` needs more
    memory than is left under the memory cap of ``limits`` (or an enforced one)."""
    room = memory_room(limits)
    need = decode_bytes(img)
    if room is not None and need > room:
        raise memory_exceeded(memory_cap(limits),
                              f": the map image {where} ({img.width}x{img.height} "
                              f"pixels) needs about {format_size(need)} to read, "
                              f"{format_size(room)} are left")


def image_size(path, source: str | None = None) -> tuple[int, int]:
    """``(width, height)`` of a map image from its header (nothing decoded);
    errors as :func:`read_image` gives them."""
    Image = _pillow()
    where = Path(path)
    try:
        with open_regular(where, "map image") as fh, Image.open(fh) as img:
            return img.width, img.height
    except (UnreadableFile, OSError, ValueError, SyntaxError,
            Image.DecompressionBombError) as err:
        reason = _image_error(where, err)
    raise SpecErrors([MapError(source, "image", reason)])


def grid_shape(width: int, height: int, resolution: float, cell: float
               ) -> tuple[int, int]:
    """``(rows, cols)`` of the cells of ``cell`` metres on an image of
    ``width x height`` pixels of ``resolution`` metres (whole cells only)."""
    k = cell / resolution
    return (int(math.floor(height / k + EPS)), int(math.floor(width / k + EPS)))


def _channels(img) -> tuple[np.ndarray, np.ndarray | None]:
    """Colour and alpha arrays of a Pillow image of any mode map_server reads."""
    colour, alpha, scale = _raw_channels(img)
    return _as_float(colour, scale), alpha


def _as_float(colour: np.ndarray, scale: float | None) -> np.ndarray:
    """Raw colour values as float64 in 0..255 (``scale``: 16-bit values)."""
    if scale is not None:
        return colour.astype(np.float64) * scale
    return colour.astype(np.float64)


def _raw_channels(img) -> tuple[np.ndarray, np.ndarray | None, float | None]:
    """``(colour (H, W, c), alpha or None, scale)`` in the image's own integer
    type; ``scale`` (16-bit images) takes the values to 0..255."""
    mode = img.mode
    if mode in ("I", "I;16", "I;16B", "I;16L", "I;16N"):
        values = np.asarray(img)
        return values[:, :, None], None, 255.0 / 65535.0
    if mode == "1":
        img = img.convert("L")
    elif mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
    elif mode in ("La", "PA"):
        img = img.convert("LA")
    elif mode in ("RGBa", "RGBX"):
        img = img.convert("RGBA" if mode == "RGBa" else "RGB")
    elif mode not in ("L", "LA", "RGB", "RGBA"):
        img = img.convert("RGB")
    data = np.asarray(img)
    if data.ndim == 2:
        return data[:, :, None], None, None
    if img.mode in ("LA", "RGBA"):
        return data[:, :, :-1], data[:, :, -1], None
    return data, None, None


def classify(colour: np.ndarray, alpha: np.ndarray | None, meta: MapMeta
             ) -> np.ndarray:
    """Pixel classes (``FREE``, ``OCCUPIED``, ``UNKNOWN``, uint8 ``(H, W)``) by the
    map_server rules (docs/maps.md): ``p = (255 - x) / 255`` (``x / 255`` with
    ``negate``), ``x`` the mean of the colour channels (trinary: alpha too);
    trinary: ``p > occupied_thresh`` occupied, ``p < free_thresh`` free, else
    unknown; scale: any transparency unknown, else as trinary with the band in
    between occupied (a positive occupancy); raw: ``x`` is the occupancy value,
    0 free, 1..100 occupied, 101..255 unknown."""
    if meta.mode == "raw":
        value = np.floor(colour.mean(axis=2) + 0.5)
        out = np.full(value.shape, UNKNOWN, np.uint8)
        out[value == 0] = FREE
        out[(value >= 1) & (value <= 100)] = OCCUPIED
        return out
    if meta.mode == "trinary" and alpha is not None:
        x = (colour.sum(axis=2) + alpha) / (colour.shape[2] + 1)
    else:
        x = colour.mean(axis=2)
    p = x / 255.0 if meta.negate else (255.0 - x) / 255.0
    middle = UNKNOWN if meta.mode == "trinary" else OCCUPIED
    out = np.full(p.shape, middle, np.uint8)
    out[p < meta.free_thresh] = FREE
    out[p > meta.occupied_thresh] = OCCUPIED
    if meta.mode == "scale" and alpha is not None:
        out[alpha < 255] = UNKNOWN
    return out


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """A classified map: ``classes[i, j]`` for image row ``i`` (0 at the top)."""

    meta: MapMeta
    classes: np.ndarray

    @property
    def height(self) -> int:
        return int(self.classes.shape[0])

    @property
    def width(self) -> int:
        return int(self.classes.shape[1])

    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the map in metres."""
        (x0, y0), res = self.meta.origin, self.meta.resolution
        return (x0, x0 + self.width * res, y0, y0 + self.height * res)

    def __repr__(self) -> str:
        return (f"OccupancyMap({self.meta.source or self.meta.image}, "
                f"{self.width}x{self.height} px, {self.meta.resolution} m/px)")


def read_map(path, limits: Limits | None = None) -> OccupancyMap:
    """Read a map YAML and its image, and classify the pixels as map_server
    does, band by band of rows (within ``limits``)."""
    limits = NO_LIMITS if limits is None else limits
    meta = read_meta(path)
    with _opened(meta.image, meta.source, limits) as img:
        colour, alpha, scale = _raw_channels(img)
    limits.check()
    classes = np.empty(colour.shape[:2], np.uint8)
    for a, b in bands(colour.shape[0], colour.shape[1]):
        classes[a:b] = classify(_as_float(colour[a:b], scale),
                                None if alpha is None else alpha[a:b], meta)
        limits.check()
    return OccupancyMap(meta, classes)


def bands(height: int, width: int) -> Iterator[tuple[int, int]]:
    """``[a, b)`` row ranges of about ``BAND_PIXELS`` pixels covering ``height``."""
    step = max(1, BAND_PIXELS // max(width, 1))
    for a in range(0, height, step):
        yield a, min(a + step, height)


# ---------------------------------------------------------------- cells


def blocked_pixels(omap: OccupancyMap, inflate: float = 0.0,
                   unknown: str = "obstacle",
                   limits: Limits | None = None) -> np.ndarray:
    """Pixels a robot of radius ``inflate`` metres may not be centred on: occupied
    pixels (and unknown ones with ``unknown="obstacle"``), and every pixel whose
    centre lies within ``inflate`` metres of such a pixel's centre. The
    distances are taken band by band of rows, each with a margin of the
    radius (exact: a blocked pixel within the radius lies in the margin)."""
    if unknown not in UNKNOWN_AS:
        raise ValueError(f"unknown must be one of {', '.join(UNKNOWN_AS)}, "
                         f"got {unknown!r}")
    blocked = omap.classes == OCCUPIED
    if unknown == "obstacle":
        blocked |= omap.classes == UNKNOWN
    radius = inflate / omap.meta.resolution
    if radius <= 0 or not blocked.any() or blocked.all():
        return blocked
    # deferred: scipy.ndimage costs 0.1-0.4 s to import, inflation is rare
    from scipy.ndimage import distance_transform_edt

    reach = math.floor(radius + EPS)
    if reach < 1:
        return blocked
    limits = NO_LIMITS if limits is None else limits
    height = blocked.shape[0]
    out = np.empty_like(blocked)
    for a, b in bands(height, blocked.shape[1]):
        lo, hi = max(0, a - reach - 1), min(height, b + reach + 1)
        near = blocked[lo:hi]
        if not near.any():
            out[a:b] = False
        elif reach <= MAX_DISK:
            out[a:b] = dilate_disk(near, radius)[a - lo:b - lo]
        else:
            out[a:b] = (distance_transform_edt(~near) <= radius + EPS)[a - lo:b - lo]
        limits.check()
    return out


def dilate_disk(blocked: np.ndarray, radius: float) -> np.ndarray:
    """Pixels whose centre lies within ``radius`` pixels of a blocked pixel's
    centre: the disk as rows of half-width ``w(dy) = isqrt(r^2 - dy^2)``, each
    a running maximum along the rows, shifted by ``dy`` (the same pixels as
    the distance transform, in integers; some ten times faster for small
    radii)."""
    from scipy.ndimage import maximum_filter1d

    reach = math.floor(radius + EPS)
    r2 = (radius + EPS) ** 2
    height = blocked.shape[0]
    pixels = blocked.view(np.uint8)
    out = np.zeros_like(blocked)
    rows: dict[int, np.ndarray] = {}
    for dy in range(-reach, reach + 1):
        w = math.isqrt(math.floor(r2 - dy * dy))
        if w not in rows:
            rows[w] = maximum_filter1d(pixels, 2 * w + 1, axis=1, mode="constant",
                                       cval=0).view(bool)
        row = rows[w]
        if dy >= 0:
            out[dy:] |= row[:height - dy]
        else:
            out[:dy] |= row[-dy:]
    return out


def _spans(n_cells: int, k: float, limit: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel index ranges ``[start, stop)`` overlapped by cells of ``k`` pixels."""
    c = np.arange(n_cells, dtype=np.float64)
    start = np.floor(c * k + EPS).astype(np.int64)
    stop = np.minimum(np.ceil((c + 1) * k - EPS).astype(np.int64), limit)
    return start, stop


def free_cells(blocked: np.ndarray, k: float,
               limits: Limits | None = None) -> np.ndarray:
    """``free[r, c]`` of the cells of ``k`` pixels (row 0 at the top): a cell is
    free when no pixel it overlaps is blocked. Cells are anchored at the
    lower-left corner; only whole cells count (a strip narrower than a cell at
    the top and right edges is left out). One row of cells at a time: the
    rows of pixels it overlaps folded into one, then counted per column span."""
    limits = NO_LIMITS if limits is None else limits
    height, width = blocked.shape
    rows, cols = grid_shape(width, height, 1.0, k)
    up = blocked[::-1]  # row 0 at the bottom, as the cells are anchored
    r0, r1 = _spans(rows, k, height)
    c0, c1 = _spans(cols, k, width)
    free = np.empty((rows, cols), bool)
    counts = np.zeros(width + 1, np.int64)
    every = max(1, BAND_PIXELS // max(width, 1))
    for i in range(rows):
        np.cumsum(up[r0[i]:r1[i]].any(axis=0), out=counts[1:])
        free[i] = counts[c1] == counts[c0]
        if i % every == 0:
            limits.check()
    return free[::-1]


@dataclass(frozen=True, eq=False)
class MapGrid:
    """The cell abstraction of a map: ``rows x cols`` cells of ``cell`` metres
    anchored at the map origin; ``free[r, c]`` with row 0 at the top. Region ids
    are grid ids ``r * cols + c + 1``."""

    occupancy: OccupancyMap
    cell: float
    inflate: float
    unknown: str
    blocked: np.ndarray
    free: np.ndarray

    @property
    def rows(self) -> int:
        return int(self.free.shape[0])

    @property
    def cols(self) -> int:
        return int(self.free.shape[1])

    @property
    def pixels_per_cell(self) -> float:
        return self.cell / self.occupancy.meta.resolution

    def __repr__(self) -> str:
        return (f"MapGrid({self.occupancy!r}, cell {self.cell} m, inflate "
                f"{self.inflate} m, unknown {self.unknown}, {self.rows}x{self.cols})")

    def free_regions(self) -> tuple[int, ...]:
        """Ids of the free cells, in id order."""
        return tuple(int(q) + 1 for q in np.flatnonzero(self.free.ravel()))

    def cell_of(self, q: int) -> tuple[int, int]:
        """``(row, col)`` (0-based, row 0 at the top) of region ``q``."""
        return divmod(int(q) - 1, self.cols)

    def centre(self, q: int) -> tuple[float, float]:
        """The centre of region ``q`` in the map frame (metres)."""
        r, c = self.cell_of(q)
        x0, y0 = self.occupancy.meta.origin
        return (x0 + (c + 0.5) * self.cell, y0 + (self.rows - r - 0.5) * self.cell)

    def locate(self, x: float, y: float) -> tuple[int | None, str]:
        """``(q, "")`` for the free region holding point ``(x, y)``, else
        ``(None, why)``. A point on a cell boundary belongs to the cell above
        and to the right of it."""
        x_min, x_max, y_min, y_max = self.occupancy.extent()
        if not (x_min <= x < x_max and y_min <= y < y_max):
            return None, (f"lies outside the map (x in [{_m(x_min)}, {_m(x_max)}), "
                          f"y in [{_m(y_min)}, {_m(y_max)}))")
        c = math.floor((x - x_min) / self.cell + EPS)
        rb = math.floor((y - y_min) / self.cell + EPS)
        if c >= self.cols or rb >= self.rows:
            return None, ("lies in the strip along the map's top or right edge "
                          "that no whole cell covers")
        q = (self.rows - 1 - rb) * self.cols + c + 1
        if not self.free[self.rows - 1 - rb, c]:
            return None, f"lies in cell {q}, which is {self.why_blocked(q)}"
        return q, ""

    def why_blocked(self, q: int) -> str:
        """Why cell ``q`` is not free, from the classes of its pixels."""
        classes, blocked = self._pixels(q)
        parts = []
        occupied = int((classes == OCCUPIED).sum())
        unknown = int((classes == UNKNOWN).sum()) if self.unknown == "obstacle" else 0
        if occupied:
            parts.append(f"{occupied} occupied")
        if unknown:
            parts.append(f"{unknown} unknown")
        near = int(blocked.sum()) - occupied - unknown
        if near:
            parts.append(f"{near} within inflate {_m(self.inflate)} m of an obstacle")
        return "an obstacle (pixels: " + ", ".join(parts) + ")" if parts else "free"

    def _pixels(self, q: int) -> tuple[np.ndarray, np.ndarray]:
        """The classes and blocked flags of the pixels cell ``q`` overlaps."""
        r, c = self.cell_of(q)
        k, height = self.pixels_per_cell, self.occupancy.height
        rb = self.rows - 1 - r
        b0, b1 = math.floor(rb * k + EPS), math.ceil((rb + 1) * k - EPS)
        j0, j1 = math.floor(c * k + EPS), math.ceil((c + 1) * k - EPS)
        rows = slice(height - b1, height - b0)
        return (self.occupancy.classes[rows, j0:j1], self.blocked[rows, j0:j1])

    def box_regions(self, corner_a, corner_b) -> tuple[list[int], str]:
        """Free regions whose cells overlap the box (positive area), or
        ``([], why)``."""
        (xa, ya), (xb, yb) = corner_a, corner_b
        x0, x1, y0, y1 = min(xa, xb), max(xa, xb), min(ya, yb), max(ya, yb)
        x_min, x_max, y_min, y_max = self.occupancy.extent()
        if x0 == x1 or y0 == y1:
            return [], "is a box without area (give a point as [x, y])"
        if x0 < x_min - EPS or x1 > x_max + EPS or y0 < y_min - EPS \
                or y1 > y_max + EPS:
            return [], (f"reaches outside the map (x in [{_m(x_min)}, {_m(x_max)}], "
                        f"y in [{_m(y_min)}, {_m(y_max)}])")
        c0 = math.floor((x0 - x_min) / self.cell + EPS)
        c1 = min(math.ceil((x1 - x_min) / self.cell - EPS), self.cols)
        b0 = math.floor((y0 - y_min) / self.cell + EPS)
        b1 = min(math.ceil((y1 - y_min) / self.cell - EPS), self.rows)
        out = [(self.rows - 1 - rb) * self.cols + c + 1
               for rb in range(b0, b1) for c in range(c0, c1)
               if self.free[self.rows - 1 - rb, c]]
        if not out:
            return [], "covers no free cell (only obstacles or the uncovered edge)"
        return sorted(out), ""


def _m(x: float) -> str:
    """Metres as short text."""
    return f"{x:.6g}"


def abstract(omap: OccupancyMap, cell: float, inflate: float = 0.0,
             unknown: str = "obstacle", limits: Limits | None = None) -> MapGrid:
    """The cell abstraction of ``omap``; raises ``ValueError`` for a cell smaller
    than a pixel or larger than the map."""
    res = omap.meta.resolution
    if not (_number(cell) and cell > 0):
        raise ValueError(f"cell must be a number > 0 (metres), got {cell!r}")
    if not (_number(inflate) and inflate >= 0):
        raise ValueError(f"inflate must be a number >= 0 (metres), got {inflate!r}")
    k = cell / res
    if k < 1 - EPS:
        raise ValueError(f"cell {_m(cell)} m is smaller than a pixel of the map "
                         f"(resolution {_m(res)} m)")
    blocked = blocked_pixels(omap, inflate, unknown, limits)
    free = free_cells(blocked, k, limits)
    if free.size == 0:
        raise ValueError(f"cell {_m(cell)} m is larger than the map "
                         f"({_m(omap.width * res)} x {_m(omap.height * res)} m)")
    return MapGrid(omap, cell, inflate, unknown, blocked, free)


# ---------------------------------------------------------------- the wTS


def map_moves(free: np.ndarray, moves: int = 4) -> tuple[np.ndarray, np.ndarray,
                                                          np.ndarray]:
    """``(src, dst, diagonal)`` arrays of the moves between free cells (ids
    row-major from 1); a diagonal move needs both cells it passes free."""
    if moves not in (4, 8):
        raise ValueError(f"moves must be 4 or 8, got {moves!r}")
    rows, cols = free.shape
    ids = np.arange(1, rows * cols + 1).reshape(rows, cols)
    pad = np.zeros((rows + 2, cols + 2), bool)
    pad[1:-1, 1:-1] = free

    def at(dr: int, dc: int) -> np.ndarray:
        return pad[1 + dr:1 + dr + rows, 1 + dc:1 + dc + cols]

    steps = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    if moves == 8:
        steps += [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    src, dst, diag = [], [], []
    for dr, dc in steps:
        ok = free & at(dr, dc)
        if dr and dc:
            ok &= at(dr, 0) & at(0, dc)
        s = ids[ok]
        src.append(s)
        dst.append(s + dr * cols + dc)
        diag.append(np.full(s.shape, bool(dr and dc)))
    return np.concatenate(src), np.concatenate(dst), np.concatenate(diag)


def map_wts(grid: MapGrid, start: Region, moves: int = 4,
            move_cost: float | str = "euclidean", stay: bool = True,
            stay_cost: float | str | None = None,
            labels: Mapping[int, Iterable[str] | str] | None = None) -> WTS:
    """The wTS of a robot on ``grid``'s free cells.

    ``move_cost="euclidean"`` costs the distance between cell centres in metres
    (``cell``, or ``cell * sqrt(2)`` diagonally); a number costs that for every
    move. ``stay`` adds a stay move at every free cell costing ``stay_cost``
    (default: ``cell`` with euclidean costs, else ``move_cost``).
    """
    regions = grid.free_regions()
    if start not in set(regions):
        raise ValueError(f"start {start!r} is not a free cell of the map")
    src, dst, diag = map_moves(grid.free, moves)
    if move_cost == "euclidean":
        cost = np.where(diag, grid.cell * math.sqrt(2), grid.cell).tolist()
        stay_cost = grid.cell if stay_cost is None else stay_cost
    else:
        _check_cost(move_cost, "move_cost")
        cost = [move_cost] * len(src)
        stay_cost = move_cost if stay_cost is None else stay_cost
    _check_cost(stay_cost, "stay_cost")
    if stay:
        here = np.array(regions, dtype=np.int64)
        src, dst = np.concatenate([src, here]), np.concatenate([dst, here])
        cost = cost + [stay_cost] * len(here)
    order = np.lexsort((dst, dst != src, src)).tolist()
    src_l, dst_l = src.tolist(), dst.tolist()
    triples = tuple((src_l[k], dst_l[k], cost[k]) for k in order)
    sets: dict[Region, frozenset[str]] = {
        q: frozenset([ls] if isinstance(ls, str) else ls)
        for q, ls in (labels or {}).items()}
    free = set(regions)
    for q in sets:
        if q not in free:
            raise ValueError(f"label on {q!r}, which is not a free cell")
    layout = {"kind": "map", "coords": _centres(grid, regions), "rows": grid.rows,
              "cols": grid.cols, "moves": moves, "map": grid}
    return WTS(regions, start, triples, sets, layout)


def _centres(grid: MapGrid, regions: tuple[int, ...]) -> dict[int, tuple]:
    """``{q: (x, y)}``: the centre of each region in metres, for pictures."""
    row, col = np.divmod(np.array(regions, dtype=np.int64) - 1, grid.cols)
    x0, y0 = grid.occupancy.meta.origin
    xs = (x0 + (col + 0.5) * grid.cell).tolist()
    ys = (y0 + (grid.rows - row - 0.5) * grid.cell).tolist()
    return dict(zip(regions, zip(xs, ys, strict=True), strict=True))


