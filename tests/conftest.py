"""Test-suite setup: hypothesis profiles.

``ci`` (the default) runs every property test with the example count written
at the test (``examples(n)``); ``dev`` runs a fifth of them, for quick local
runs: ``HYPOTHESIS_PROFILE=dev python -m pytest``. Both print statistics on
failure and never time single examples (solving is uneven by nature).
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_SLOW_OK = [HealthCheck.too_slow, HealthCheck.data_too_large,
            HealthCheck.filter_too_much]

settings.register_profile("ci", max_examples=100, deadline=None,
                          suppress_health_check=_SLOW_OK)
settings.register_profile("dev", max_examples=20, deadline=None,
                          suppress_health_check=_SLOW_OK)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
