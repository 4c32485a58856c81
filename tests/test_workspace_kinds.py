"""A new workspace kind is one checker and its registration: the toy kind
``ring`` (``workspace: {ring: n}``, regions 1..n in a cycle) is written here,
registered with ``register_kind``, loaded from spec data and solved."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

import ltlsym
from ltlsym.errors import SpecErrors
from ltlsym.model.builders import graph_wts
from ltlsym.model.spec import problem_from_dict, register_kind
from ltlsym.model.spec.check import Checker, Workspace, by_label, check_labels
from ltlsym.model.spec.kinds import KINDS, kind_of
from ltlsym.model.spec.text import join
from ltlsym.model.wts import WTS, Region
from ltlsym.plan import verify

RING_KEYS = ("ring", "labels")


def check_ring(chk: Checker, ws: Mapping, path: str) -> Workspace:
    """``{ring: n, labels: ...}``: regions ``1..n``, each a move of cost 1 from
    its two neighbours (``n >= 3``)."""
    chk.keys(ws, path, RING_KEYS)
    n = ws["ring"]
    if not chk.integer(n, join(path, "ring"), "ring", low=3):
        return Workspace(path, {}, None)
    space = Workspace(path, {str(q): q for q in range(1, n + 1)}, None)
    labels = check_labels(chk, ws, path, space)
    space.labels = frozenset().union(*labels.values())
    space.labelled = by_label(labels)
    edges = [(q, q % n + 1) for q in range(1, n + 1)]

    def build(start: Region) -> WTS:
        return graph_wts(tuple(range(1, n + 1)), edges, start, labels=labels,
                         limits=chk.limits)

    space.build = build
    return space


@pytest.fixture
def ring():
    """The ring kind registered for one test (the table is global)."""
    saved = dict(KINDS)
    register_kind("ring", check_ring)
    yield "ring"
    KINDS.clear()
    KINDS.update(saved)


def ring_spec(**workspace) -> dict:
    return {"name": "ring", "workspace": {"ring": 6, **workspace},
            "robots": {"a": {"start": 1}, "b": {"start": 4}},
            "task": "G F a@dock & G F b@3"}


def test_a_registered_kind_is_loaded_and_solved(ring):
    problem = problem_from_dict(ring_spec(labels={5: ["dock"]}), "ring.yaml")
    assert problem.wts["a"].regions == (1, 2, 3, 4, 5, 6)
    assert problem.wts["b"].initial == 4
    result = ltlsym.solve(problem, engine="explicit")
    assert result.satisfiable
    verify(problem, result.plan)
    # a: 1 -> 6 -> 5, b: 4 -> 3 (and a stay), then both stay; a stay costs 1
    assert result.plan.prefix == ((1, 4), (6, 4)) and result.plan.suffix == ((5, 3),)
    assert (result.prefix_cost, result.suffix_cost) == (4, 2)


def test_a_registered_kind_reports_errors_with_key_paths(ring):
    data = ring_spec(labels={9: ["dock"]}, spokes=2)
    data["robots"]["b"]["start"] = 7
    with pytest.raises(SpecErrors) as info:
        problem_from_dict(data, "ring.yaml")
    assert [str(e) for e in info.value.errors] == [
        "ring.yaml: workspace.spokes: unknown key 'spokes'; allowed keys: ring, "
        "labels",
        "ring.yaml: workspace.labels.9: labels name an unknown region 9",
        "ring.yaml: robots.b.start: start 7 is not a region of workspace",
        "ring.yaml: task: line 1, column 5 of the formula: no region or label "
        "'dock' in the workspace of 'a' ('a@dock')"]
    with pytest.raises(SpecErrors, match=r"workspace.ring: ring must be >= 3, got 2"):
        problem_from_dict({**ring_spec(), "workspace": {"ring": 2}}, "ring.yaml")


def test_the_table_picks_a_kind_by_its_key(ring):
    assert list(KINDS) == ["map", "grid", "graph", "ring"]
    assert kind_of({"ring": 4}) == "ring"
    assert kind_of({"grid": {}, "ring": 4}) == "grid"  # the kinds known first
    assert kind_of({"regions": [1, 2]}) == kind_of({}) == "graph"


def test_registration_is_undone_after_the_test():
    assert "ring" not in KINDS
    with pytest.raises(SpecErrors, match="workspace.ring: unknown key 'ring'"):
        problem_from_dict(ring_spec(), "ring.yaml")
