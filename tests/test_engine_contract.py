"""Every registered engine (ltlsym.engines.ENGINES) against the shared checks of
tests/engine_contract.py."""

from __future__ import annotations

import pytest
from engine_contract import CHECKS, registered


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
@pytest.mark.parametrize("name", registered())
def test_engine_contract(name, check):
    check(name)
