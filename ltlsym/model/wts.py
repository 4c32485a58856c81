"""Weighted transition systems of robots and the multi-robot planning problem.

wTS (paper, Def. 3.1): regions, an initial region, moves ``q -> q'`` with a
non-negative cost, and labels. Region ``q`` of robot ``i`` satisfies ``i@q`` and
``i@L`` for every label ``L`` of ``q`` (docs/semantics.md).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from types import MappingProxyType
from typing import TYPE_CHECKING

from ..ltl.syntax import And, F, Formula, G, Or, ap, atoms
from .collisions import Collisions

if TYPE_CHECKING:
    from .maps import MapGrid

Region = int | str
Joint = tuple  # one region per robot, in ``Problem.robots`` order


def split_ap(name: str) -> tuple[str, str]:
    """``"r@13"`` -> ``("r", "13")``; raises ``ValueError`` without ``@``."""
    robot, sep, place = name.partition("@")
    if not sep or not robot or not place:
        raise ValueError(f"not a robot proposition (robot@place): {name!r}")
    return robot, place


@dataclass(frozen=True, eq=False)
class WTS:
    """A robot's weighted transition system; regions keep their YAML type.

    ``moves`` holds ``(src, dst, cost)`` with at most one move per ordered pair.
    ``layout`` is presentation data (grid size, obstacles, coordinates) for
    pictures; no algorithm reads it.
    """

    regions: tuple[Region, ...]
    initial: Region
    moves: tuple[tuple[Region, Region, float], ...]
    labels: Mapping[Region, frozenset[str]] = field(default_factory=dict)
    layout: Mapping | None = None

    def __post_init__(self):
        object.__setattr__(self, "labels", MappingProxyType(
            {q: frozenset(ls) for q, ls in self.labels.items() if ls}))

    @cached_property
    def index(self) -> Mapping[Region, int]:
        return MappingProxyType({q: k for k, q in enumerate(self.regions)})

    @cached_property
    def _post(self) -> Mapping[Region, tuple[tuple[Region, float], ...]]:
        out: dict[Region, list] = {q: [] for q in self.regions}
        for s, d, c in self.moves:
            out[s].append((d, c))
        return MappingProxyType({q: tuple(v) for q, v in out.items()})

    @cached_property
    def _pre(self) -> Mapping[Region, tuple[tuple[Region, float], ...]]:
        out: dict[Region, list] = {q: [] for q in self.regions}
        for s, d, c in self.moves:
            out[d].append((s, c))
        return MappingProxyType({q: tuple(v) for q, v in out.items()})

    @cached_property
    def _cost(self) -> Mapping[tuple[Region, Region], float]:
        return MappingProxyType({(s, d): c for s, d, c in self.moves})

    def post(self, q: Region) -> tuple[tuple[Region, float], ...]:
        """Moves out of ``q`` as ``(q', cost)``."""
        return self._post[q]

    def pre(self, q: Region) -> tuple[tuple[Region, float], ...]:
        """Moves into ``q`` as ``(q_prev, cost)``."""
        return self._pre[q]

    def cost(self, q: Region, q2: Region) -> float | None:
        """Cost of the move ``q -> q2``, or ``None`` when there is no such move."""
        return self._cost.get((q, q2))

    @cached_property
    def _places(self) -> Mapping[Region, frozenset[str]]:
        none: frozenset[str] = frozenset()
        return MappingProxyType({q: frozenset({str(q)}) | self.labels.get(q, none)
                                 for q in self.regions})

    @cached_property
    def _regions_of(self) -> Mapping[str, frozenset[Region]]:
        out: dict[str, set] = {}
        for q in self.regions:
            for place in self._places[q]:
                out.setdefault(place, set()).add(q)
        return MappingProxyType({p: frozenset(qs) for p, qs in out.items()})

    def places(self, q: Region) -> frozenset[str]:
        """The place names ``q`` satisfies: its id (as text) and its labels."""
        return self._places[q]

    def regions_of(self, place: str) -> frozenset[Region]:
        """Regions satisfying ``robot@place``: the region with that id, or the label."""
        return self._regions_of.get(place, frozenset())

    def has_place(self, place: str) -> bool:
        return bool(self.regions_of(place))

    def restrict(self, keep: Iterable[Region]) -> WTS:
        """The sub-wTS on ``keep`` (which must hold the initial region)."""
        keep = set(keep)
        if self.initial not in keep:
            raise ValueError("a restriction must keep the initial region")
        return WTS(
            regions=tuple(q for q in self.regions if q in keep),
            initial=self.initial,
            moves=tuple(m for m in self.moves if m[0] in keep and m[1] in keep),
            labels={q: ls for q, ls in self.labels.items() if q in keep},
            layout=self.layout,
        )

    def __len__(self) -> int:
        return len(self.regions)


@dataclass(frozen=True)
class Group:
    """A communication group ``T_m`` and its meeting regions ``C_m``."""

    robots: tuple[str, ...]
    meet_at: tuple[Region, ...]


@dataclass(frozen=True)
class Expect:
    """What a spec says its answer must be (``expect:`` in YAML)."""

    satisfiable: bool | None = None
    cost: float | None = None


def map_of(wts: WTS) -> MapGrid | None:
    """The map a wTS was built on (``None`` for grid and graph workspaces)."""
    return (wts.layout or {}).get("map")


def phi_com(groups: Iterable[Group]) -> Formula:
    """``AND_m OR_{l in C_m} G F (AND_{i in T_m} i@l)`` (paper, Section III)."""
    return And(*(
        Or(*(G(F(And(*(ap(f"{i}@{q}") for i in g.robots)))) for q in g.meet_at))
        for g in groups))


@dataclass(frozen=True, eq=False)
class Problem:
    """A team of robots, their wTSs, the task and the communication groups.

    ``robots`` fixes the order of joint states; ``formula`` is
    ``phi = phi_task & phi_com``; ``collisions`` constrain every joint state
    and step besides ``phi`` (:mod:`ltlsym.model.collisions`).
    """

    robots: tuple[str, ...]
    wts: Mapping[str, WTS]
    task: Formula
    groups: tuple[Group, ...] = ()
    alpha: float = 1
    name: str = "problem"
    expect: Expect | None = None
    source: str | None = None
    collisions: tuple[Collisions, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "robots", tuple(self.robots))
        object.__setattr__(self, "groups", tuple(self.groups))
        object.__setattr__(self, "collisions", tuple(self.collisions))
        object.__setattr__(self, "wts", MappingProxyType(dict(self.wts)))

    @cached_property
    def formula(self) -> Formula:
        """``phi = phi_task & phi_com``; just the task when there are no groups."""
        return And(self.task, phi_com(self.groups)) if self.groups else self.task

    @cached_property
    def aps(self) -> tuple[str, ...]:
        return atoms(self.formula)

    @property
    def initial(self) -> Joint:
        return tuple(self.wts[r].initial for r in self.robots)

    def ap_regions(self, name: str) -> tuple[str, frozenset[Region]]:
        """The robot a proposition speaks of and the regions where it holds."""
        robot, place = split_ap(name)
        return robot, self.wts[robot].regions_of(place)

    @cached_property
    def _ap_table(self) -> tuple[tuple[str, int, frozenset[Region]], ...]:
        """``(name, robot index, regions where it holds)`` for each of ``aps``."""
        slot = {r: k for k, r in enumerate(self.robots)}
        out = []
        for name in self.aps:
            robot, place = split_ap(name)
            if robot in slot:
                out.append((name, slot[robot], self.wts[robot].regions_of(place)))
        return tuple(out)

    def letter(self, joint: Joint, aps: Iterable[str] | None = None) -> frozenset[str]:
        """Propositions (among ``aps``, default the formula's) true in ``joint``."""
        if aps is None:
            return frozenset(n for n, k, qs in self._ap_table if joint[k] in qs)
        pos = dict(zip(self.robots, joint, strict=True))
        out = []
        for name in aps:
            robot, place = split_ap(name)
            if robot in pos and place in self.wts[robot].places(pos[robot]):
                out.append(name)
        return frozenset(out)

    def joint_cost(self, a: Joint, b: Joint) -> float | None:
        """Cost of the joint step ``a -> b`` (sum of the robots' move costs), or
        ``None`` if it is not a step (an int when every cost is an int)."""
        total: float = 0
        for r, qa, qb in zip(self.robots, a, b, strict=True):
            c = self.wts[r].cost(qa, qb)
            if c is None:
                return None
            total += c
        return total

    @property
    def nominal_regions(self) -> int:
        n = 1
        for r in self.robots:
            n *= len(self.wts[r])
        return n

    def restrict(self, domains: Mapping[str, Iterable[Region]]) -> Problem:
        """The same problem over reduced wTSs (robots not named keep theirs)."""
        wts = {r: (self.wts[r].restrict(domains[r]) if r in domains else self.wts[r])
               for r in self.robots}
        return replace(self, wts=wts)
