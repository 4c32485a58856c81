"""Collision rules in a spec: ``collisions: {vertex, swap, except}``, at the top
level (the whole team) and per group (docs/spec-format.md)."""

from __future__ import annotations

from collections.abc import Mapping

from ..collisions import Collisions
from ..wts import Group, Region
from .check import NAME, Checker, region_id
from .text import id_hint, index, join, name_list, region_list, show

COLLISION_KEYS = ("vertex", "swap", "except")


def check_collisions(chk: Checker, raw, path: str, members: list[str],
                     robots: dict, meeting: list[Region]) -> Collisions | None:
    """``collisions: {vertex, swap, except}`` among ``members``; ``except``
    defaults to the meeting regions ``meeting``."""
    if not chk.mapping(raw, path, "collisions"):
        return None
    before = len(chk.errors) + chk.more
    chk.keys(raw, path, COLLISION_KEYS)
    vertex, swap = raw.get("vertex", True), raw.get("swap", True)
    chk.boolean(vertex, join(path, "vertex"), "vertex")
    chk.boolean(swap, join(path, "swap"), "swap")
    exempt = list(meeting)
    if "except" in raw:
        exempt = _check_exempt(chk, raw["except"], join(path, "except"), members,
                               robots)
    if len(chk.errors) + chk.more > before:
        return None
    return Collisions(tuple(members), vertex, swap, frozenset(exempt))


def _check_exempt(chk: Checker, raw, path: str, members: list[str],
                  robots: dict) -> list[Region]:
    out: list[Region] = []
    if not chk.seq(raw, path, "except"):
        return out
    spaces = [robots[r][0] for r in members if robots[r][0].size]
    for j, q in enumerate(raw):
        chk.tick()
        qpath = index(path, j)
        found = next((ws.region(q) for ws in spaces if ws.region(q) is not None),
                     None)
        if not region_id(q):
            chk.error(qpath, "except lists region ids (integers or names "
                      f"[a-z_][A-Za-z0-9_]*), got {show(q)}{id_hint(q)}")
        elif any(str(q) == str(p) for p in out):
            chk.error(qpath, f"region {q!r} is twice in except")
        elif found is None:
            label = any(str(q) in ws.labels for ws in spaces)
            why = (" (a label: except takes region ids)" if label else
                   " (an obstacle)" if any(str(q) in ws.obstacles for ws in spaces)
                   else "")
            chk.error(qpath, f"region {q!r} is not a region of the workspace of "
                      f"any of {name_list(members)}{why}")
        else:
            out.append(found)
    return out


def check_shared_starts(chk: Checker, robots: dict,
                        rules: list[tuple[str, Collisions]]) -> None:
    """Robots under a vertex rule may not start in one region (unless exempt)."""
    for path, rule in rules:
        if not rule.vertex:
            continue
        first: dict[Region, str] = {}
        for r in rule.robots:
            q = robots[r][1]
            if q is None or q in rule.exempt:
                continue
            if q in first:
                chk.error(join(join("robots", r), "start"),
                          f"{r} starts in region {q!r} with {first[q]}, which "
                          f"{path} forbids (two robots in one region; exempt: "
                          f"{region_list(rule.exempt) or 'none'})")
            else:
                first[q] = r


def check_top_collisions(chk: Checker, data: Mapping, robots: dict | None,
                         groups: list[Group]) -> Collisions | None:
    """Top-level ``collisions``: among every robot; ``except`` defaults to
    every group's meeting regions."""
    if "collisions" not in data or robots is None:
        return None
    if any(not isinstance(r, str) or not NAME.match(r) for r in robots):
        return None  # a bad robot name; its own error says so
    meeting = list(dict.fromkeys(q for g in groups for q in g.meet_at))
    return check_collisions(chk, data["collisions"], "collisions", list(robots),
                             robots, meeting)
