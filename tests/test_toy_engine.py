"""A new engine is tested by registering it: the toy engine of
tests/toy_engine.py (brute force) passes the shared checks of
tests/engine_contract.py and runs behind ``ltlsym.solve``; an engine that
breaks the contract fails them."""

from __future__ import annotations

import sys
import types

import pytest
from engine_contract import CHECKS, check_hand_cases, hand_cases, registered

import ltlsym
from ltlsym.engines import ENGINES, engine_module, engine_names, register
from ltlsym.plan import Outcome


@pytest.fixture
def saved_registry():
    """The registry as it was, back after the test (it is global)."""
    saved = dict(ENGINES)
    yield
    ENGINES.clear()
    ENGINES.update(saved)


@pytest.fixture
def toy(saved_registry):
    """The toy engine registered for one test."""
    register("toy", "toy_engine")
    return "toy"


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
def test_a_registered_engine_is_under_the_contract(toy, check):
    assert toy in registered()
    check(toy)


def test_a_registered_engine_solves_behind_the_api(toy):
    problem, alpha, optimum = next(hand_cases())
    result = ltlsym.solve(problem, engine=toy, alpha=alpha, max_cycle=2)
    assert result.engine == toy and result.cost == optimum
    with pytest.raises(ValueError, match="'nope': unknown engine"):
        engine_module("nope")


def test_the_registry_selects_engines_by_property(toy):
    """A test that must leave out an engine which hands its problems to others
    selects by the registration's ``delegates``, so a new engine of either
    kind joins the right lists by registering it."""
    register("toy-chooser", "toy_engine", delegates=True)
    assert set(engine_names()) == set(ENGINES)
    assert toy in engine_names(delegates=False)
    assert "toy-chooser" in engine_names(delegates=True)
    assert "toy-chooser" not in engine_names(delegates=False)
    assert {"auto", "toy-chooser"} <= set(engine_names(delegates=True))
    assert engine_module("toy-chooser").NAME == "toy"


def test_registration_is_undone_after_the_test():
    assert "toy" not in ENGINES and "toy" not in registered()


def test_an_engine_that_breaks_the_contract_fails_it(monkeypatch, saved_registry):
    """An engine that never finds a plan: the hand cases catch it."""
    lazy = types.ModuleType("never_engine")
    lazy.NAME, lazy.OPTIONS = "never", {}
    lazy.solve = lambda problem, objective, *, alpha, limits: Outcome(None, {})
    lazy.nonempty = lambda problem, objective, *, limits: (False, None)
    monkeypatch.setitem(sys.modules, "never_engine", lazy)
    register("never", "never_engine")
    with pytest.raises(AssertionError):
        check_hand_cases("never")
