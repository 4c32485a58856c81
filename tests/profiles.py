"""Example counts of property tests, scaled by the active hypothesis profile
(see conftest.py): ``examples(300)`` is 300 under ``ci`` (``.ci/run``) and 60
under ``dev`` (the default)."""

from __future__ import annotations

from hypothesis import settings


def examples(n: int) -> int:
    """``n`` examples under the ``ci`` profile, proportionally fewer otherwise."""
    return max(1, n * settings.default.max_examples // 100)
