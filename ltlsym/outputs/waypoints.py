"""Plans in the map frame: world coordinates per step and waypoint files.

For every robot whose workspace is a map (ltlsym.model.maps), each region of
a plan becomes the pose ``(x, y)`` of its centre in metres. A waypoint file
(docs/maps.md) lists, per robot, the prefix and one turn of the suffix as
poses with their step index, so the team's synchrony is visible to the
navigation stack that follows them.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from ..errors import SpecError, SpecErrors
from ..files import UnreadableFile, read_regular
from ..model.wts import map_of

if TYPE_CHECKING:  # the maps themselves (and numpy) only where a plan is on one
    from ..model.maps import MapGrid

FORMAT = "ltlsym-waypoints/1"
FRAME = "map"
WAYPOINT_KEYS = ("step", "x", "y", "yaw", "region")


def _xy(grid: MapGrid, q) -> list[float]:
    x, y = grid.centre(int(q))
    return [round(x, 6), round(y, 6)]


def _grids(problem) -> dict[str, MapGrid]:
    grids = {r: map_of(problem.wts[r]) for r in problem.robots}
    return {r: g for r, g in grids.items() if g is not None}


def world_steps(problem, plan) -> dict | None:
    """World coordinates of a plan, parallel to its ``prefix`` and ``suffix``:
    ``{"frame": "map", "prefix": [{robot: [x, y]}, ...], "suffix": [...]}``,
    the centre of each region for every robot whose workspace is a map;
    ``None`` without a plan or when no robot's workspace is a map."""
    grids = _grids(problem) if plan is not None else {}
    if not grids:
        return None
    slot = {r: k for k, r in enumerate(plan.robots)}

    def steps(joints):
        return [{r: _xy(g, j[slot[r]]) for r, g in grids.items()} for j in joints]

    return {"frame": FRAME, "prefix": steps(plan.prefix),
            "suffix": steps(plan.suffix)}


def _headings(points: list[tuple[float, float]], loop_from: int) -> list[float]:
    """Yaw at each pose: the direction of the last move that reached it (the
    first pose faces its first move); a robot that never moves faces 0."""
    n = len(points)
    nxt = list(range(1, n)) + [loop_from]
    yaw: list[float | None] = [None] * n
    last = None
    for k in range(n):
        if k > 0 and points[k] != points[k - 1]:
            (xa, ya), (xb, yb) = points[k - 1], points[k]
            last = math.atan2(yb - ya, xb - xa)
        yaw[k] = last
    first = next((math.atan2(points[nxt[k]][1] - points[k][1],
                             points[nxt[k]][0] - points[k][0])
                  for k in range(n) if points[nxt[k]] != points[k]), 0.0)
    return [round(first if y is None else y, 6) for y in yaw]


def waypoints(problem, plan, spec: str | None = None) -> dict:
    """The waypoint file's data (docs/maps.md) for the map robots of ``plan``:
    steps ``0 .. len(prefix) + len(suffix) - 1`` (the prefix, then one turn of
    the suffix); after the last step the team goes on at step ``loop_from``.
    Raises ``ValueError`` when no robot's workspace is a map."""
    grids = _grids(problem)
    if not grids:
        raise ValueError("waypoints need a map workspace (workspace: {map: ...})")
    run = list(plan.prefix) + list(plan.suffix)
    loop_from = len(plan.prefix)
    robots = {}
    for r, grid in grids.items():
        k = plan.robots.index(r)
        regions = [j[k] for j in run]
        points = [(xy[0], xy[1]) for xy in (_xy(grid, q) for q in regions)]
        yaws = _headings(points, loop_from)
        robots[r] = [{"step": s, "x": x, "y": y, "yaw": yaw, "region": q}
                     for s, ((x, y), yaw, q) in enumerate(zip(points, yaws, regions,
                                                              strict=True))]
    return {"format": FORMAT, "spec": spec or problem.name, "frame_id": FRAME,
            "steps": len(run), "loop_from": loop_from, "robots": robots}


def write_waypoints(problem, plan, path, spec: str | None = None) -> dict:
    """Write :func:`waypoints` as YAML to ``path`` atomically (a temporary file
    in the same folder, then renamed; the file's mode follows the umask, as a
    new file's would); returns the data written."""
    data = waypoints(problem, plan, spec)
    text = "# ltlsym waypoints: poses in metres in the map frame (docs/maps.md)\n"
    text += yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return data


def read_waypoints(path) -> dict:
    """Read a waypoint file back, checking its shape; raises :class:`SpecErrors`
    (file, key path, reason) for a file that is not one."""
    file = str(path)
    try:
        data = yaml.safe_load(read_regular(path, "waypoint").decode("utf-8"))
    except UnreadableFile as err:
        raise SpecErrors([SpecError(file, "", err.reason)]) from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise SpecErrors([SpecError(file, "", f"cannot read: {err}")]) from None
    errors = []
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        errors.append(SpecError(file, "format", f"not an {FORMAT} file"))
        raise SpecErrors(errors)
    steps = data.get("steps")
    loop_from = data.get("loop_from")
    if not isinstance(steps, int) or not isinstance(loop_from, int) \
            or not 0 <= loop_from < steps:
        errors.append(SpecError(file, "loop_from", "steps and loop_from must be "
                                "integers with 0 <= loop_from < steps"))
    robots = data.get("robots")
    if not isinstance(robots, dict) or not robots:
        errors.append(SpecError(file, "robots", "robots must map names to poses"))
        raise SpecErrors(errors)
    for r, poses in robots.items():
        errors += _check_poses(file, f"robots.{r}", poses, steps)
    if errors:
        raise SpecErrors(errors)
    return data


def _check_poses(file: str, path: str, poses, steps) -> list[SpecError]:
    if not isinstance(poses, list) or len(poses) != steps:
        return [SpecError(file, path, f"a robot has one pose per step ({steps})")]
    out = []
    for k, pose in enumerate(poses):
        where = f"{path}[{k}]"
        if not isinstance(pose, dict) or sorted(pose) != sorted(WAYPOINT_KEYS):
            out.append(SpecError(file, where, "a pose has the keys "
                                 + ", ".join(WAYPOINT_KEYS)))
        elif pose["step"] != k or not all(
                isinstance(pose[c], (int, float)) and not isinstance(pose[c], bool)
                for c in ("x", "y", "yaw")):
            out.append(SpecError(file, where, f"pose {k} must have step {k} and "
                                 "numbers x, y, yaw"))
    return out
