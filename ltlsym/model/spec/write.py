"""Problems back to spec data: ``problem_to_dict`` and ``wts_to_dict``."""

from __future__ import annotations

from ..collisions import Collisions
from ..wts import WTS, Problem, Region


def wts_to_dict(w: WTS) -> dict:
    """A graph workspace (docs/spec-format.md) with exactly ``w``'s moves and labels.

    Every move, stays included, is a directed edge with its cost, so
    ``problem_from_dict`` gives back the same wTS (grids come back as graphs).
    """
    out = {"regions": list(w.regions),
           "edges": [[s, d, c] for s, d, c in w.moves],
           "directed": True, "stay": False}
    if w.labels:
        out["labels"] = {q: sorted(ls) for q, ls in w.labels.items()}
    coords = (w.layout or {}).get("coords")
    if coords:
        out["coords"] = {q: list(xy) for q, xy in coords.items()}
    return out


def _same_map(a: WTS, b: WTS) -> bool:
    return (a.regions == b.regions and a.moves == b.moves
            and dict(a.labels) == dict(b.labels))


def problem_to_dict(problem: Problem) -> dict:
    """Spec data for ``problem``; ``problem_from_dict`` of it validates and
    rebuilds the same problem. Write it with ``yaml.safe_dump(d, sort_keys=False)``:
    the order of ``robots`` is the order of joint states.

    Raises ``ValueError`` for collision rules a spec cannot state (among
    robots that are neither the whole team nor a group).
    """
    maps = [problem.wts[r] for r in problem.robots]
    shared = all(_same_map(maps[0], w) for w in maps[1:])
    out: dict = {"name": problem.name}
    if shared:
        out["workspace"] = wts_to_dict(maps[0])
    out["robots"] = {
        r: ({"start": w.initial} if shared
            else {"start": w.initial, "workspace": wts_to_dict(w)})
        for r, w in zip(problem.robots, maps, strict=True)}
    top, by_group = _place_collisions(problem)
    if problem.groups:
        out["groups"] = [{"robots": list(g.robots), "meet_at": list(g.meet_at)}
                         for g in problem.groups]
        for k, rule in by_group.items():
            out["groups"][k]["collisions"] = _collisions_dict(problem, rule)
    out["task"] = str(problem.task)
    out["alpha"] = problem.alpha
    if problem.expect is not None:
        exp = {k: v for k, v in (("satisfiable", problem.expect.satisfiable),
                                 ("cost", problem.expect.cost)) if v is not None}
        if exp:
            out["expect"] = exp
    if top is not None:
        out["collisions"] = _collisions_dict(problem, top)
    return out


def _place_collisions(problem: Problem) -> tuple[Collisions | None, dict]:
    """Where each collision rule goes in a spec: ``(top-level rule, {group
    index: rule})``; the same robots in the same order first, then as sets."""
    top: Collisions | None = None
    by_group: dict[int, Collisions] = {}
    for rule in problem.collisions:
        for same in (tuple, frozenset):
            if top is None and same(rule.robots) == same(problem.robots):
                top = rule
                break
            k = next((k for k, g in enumerate(problem.groups) if k not in by_group
                      and same(g.robots) == same(rule.robots)), None)
            if k is not None:
                by_group[k] = rule
                break
        else:
            raise ValueError(f"collisions among {', '.join(rule.robots)}: a spec "
                             "states collisions for the whole team or for a group, "
                             "and these robots are neither (or have one already)")
    return top, by_group


def _collisions_dict(problem: Problem, rule: Collisions) -> dict:
    order: dict[Region, int] = {}
    for r in rule.robots:
        w = problem.wts.get(r)
        for q in (w.regions if w is not None else ()):
            order.setdefault(q, len(order))
    exempt = sorted(rule.exempt, key=lambda q: (order.get(q, len(order)), str(q)))
    return {"vertex": rule.vertex, "swap": rule.swap, "except": exempt}
