"""The ``groups`` of a spec: members, meeting regions, their collision rules,
and the group graph (paper, Section III)."""

from __future__ import annotations

from collections.abc import Mapping

from ..collisions import Collisions
from ..wts import Group, Region
from .check import Checker
from .rules import check_collisions
from .text import id_hint, index, join, name_list, region_list, short

GROUP_KEYS = ("robots", "meet_at", "collisions")
GROUP_REQUIRED = ("robots", "meet_at")


def check_groups(chk: Checker, data: Mapping, robots: dict
                 ) -> tuple[list[Group], list[tuple[str, Collisions]]]:
    """Groups with known robots and meeting regions in every member's workspace,
    and the collision rules of groups (with their key paths)."""
    if "groups" not in data:
        return [], []
    raw = data["groups"]
    if not chk.seq(raw, "groups", "groups"):
        return [], []
    if not raw:
        chk.error("groups", "groups is empty; leave the key out for no communication "
                  "requirement (paper, Section III: groups whose overlap graph "
                  "is connected)")
        return [], []
    groups: list[Group] = []
    rules: list[tuple[str, Collisions]] = []
    for k, g in enumerate(raw):
        chk.tick()
        path = index("groups", k)
        if not chk.mapping(g, path, "a group"):
            continue
        chk.keys(g, path, GROUP_KEYS, required=GROUP_REQUIRED)
        before = len(chk.errors) + chk.more
        members = _check_members(chk, g, path, robots)
        places = _check_meet_at(chk, g, path, members, robots)
        groups.append(Group(tuple(members), tuple(places)))
        if "collisions" in g and len(chk.errors) + chk.more == before:
            cpath = join(path, "collisions")
            rule = check_collisions(chk, g["collisions"], cpath, members, robots,
                                     places)
            if rule is not None:
                rules.append((cpath, rule))
    _check_group_graph(chk, raw, groups, robots)
    return groups, rules


def _check_members(chk: Checker, g: Mapping, path: str, robots: dict) -> list[str]:
    members: list[str] = []
    rpath = join(path, "robots")
    if "robots" in g and chk.seq(g["robots"], rpath, "the robots of a group"):
        if not g["robots"]:
            chk.error(rpath, "a group needs at least one robot")
        for j, r in enumerate(g["robots"]):
            if r in members:
                chk.error(index(rpath, j), f"robot {r!r} is twice in this group")
            elif not isinstance(r, str) or r not in robots:
                chk.error(index(rpath, j), f"unknown robot {short(r)}; robots: "
                          + name_list(robots))
            else:
                members.append(r)
    return members


def _check_meet_at(chk: Checker, g: Mapping, path: str, members: list[str],
                   robots: dict) -> list[Region]:
    """The group's meeting regions: region ids, points of a map, and labels
    or map places, each of which stands for every region that carries it in
    the workspace of every member (the group meets in one of them)."""
    places: list[Region] = []
    mpath = join(path, "meet_at")
    if "meet_at" in g and chk.seq(g["meet_at"], mpath, "meet_at"):
        if not g["meet_at"]:
            chk.error(mpath, "a group needs at least one meeting region")
        written: set[str] = set()
        for j, q in enumerate(g["meet_at"]):
            qpath = index(mpath, j)
            if str(q) in written or (_is_region_of(q, members, robots) and any(
                    str(q) == str(p) for p in places)):
                chk.error(qpath, f"duplicate meeting region {short(q)}")
                continue
            written.add(str(q))
            found = _meeting_regions(chk, qpath, q, members, robots)
            places += [p for p in found if all(str(p) != str(o) for o in places)]
    return places


def _is_region_of(q, members: list[str], robots: dict) -> bool:
    return bool(members) and all(robots[r][0].region(q) is not None
                                 for r in members)


def _meeting_regions(chk: Checker, qpath: str, q, members: list[str],
                     robots: dict) -> list[Region]:
    """The regions ``meet_at`` item ``q`` stands for (errors reported)."""
    spaces = [robots[r][0] for r in members]
    if not members or not all(ws.size for ws in spaces):
        return []  # the members' own errors say why
    if _is_region_of(q, members, robots):
        return [spaces[0].region(q)]
    if isinstance(q, str) and any(q in ws.labelled for ws in spaces):
        lacking = [r for r, ws in zip(members, spaces, strict=True)
                   if q not in ws.labelled]
        if lacking:
            chk.error(qpath, f"meeting place {short(q)} is no region or label of "
                      f"the workspace of {', '.join(lacking)}")
            return []
        common = [p for p in spaces[0].regions_labelled(q)
                  if all(any(str(p) == str(o) for o in ws.labelled[q])
                         for ws in spaces[1:])]
        if not common:
            each = "; ".join(f"{r}: {region_list(ws.labelled[q])}"
                             for r, ws in zip(members, spaces, strict=True))
            chk.error(qpath, f"label {short(q)} names no region that every member "
                      f"has ({each}): the group meets in one region")
        return common
    missing = [r for r, ws in zip(members, spaces, strict=True) if ws.region(q) is None]
    chk.error(qpath, f"meeting region {short(q)} is not a region of the "
              f"workspace of {', '.join(missing)}{id_hint(q)}")
    return []


def _check_group_graph(chk: Checker, raw: list, groups: list[Group], robots: dict):
    """Groups linked when they share a robot must form one connected graph that
    covers every robot (paper, Section III: the team is divided into groups)."""
    if len(groups) != len(raw) or any(not g.robots for g in groups):
        return
    members = [set(g.robots) for g in groups]
    by_robot: dict[str, list[int]] = {}
    for n, rs in enumerate(members):
        for r in rs:
            by_robot.setdefault(r, []).append(n)
    reach, frontier = {0}, [0]
    while frontier:
        m = frontier.pop()
        for r in members[m]:
            for n in by_robot.pop(r, ()):
                if n not in reach:
                    reach.add(n)
                    frontier.append(n)
    if len(reach) < len(groups):
        apart = ", ".join(f"groups[{n}]" for n in range(len(groups)) if n not in reach)
        chk.error("groups", f"the group graph is disconnected: no chain of groups "
                  f"sharing robots links groups[0] to {apart}")
    covered = {r for g in groups for r in g.robots}
    lonely = [r for r in robots if r not in covered]
    if lonely:
        chk.error("groups", f"robot(s) {name_list(lonely)} in no group: with groups "
                  "given, every robot communicates")
