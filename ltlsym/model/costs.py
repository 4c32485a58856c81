"""Costs compared with one tolerance.

Costs are Python numbers (int or float) added up along plans; two sums of the
same steps in another order may differ in the last bits, so every comparison
of costs (engines, pruning, bounds, ``verify``, a spec's ``expect``) allows
:data:`TOL`, relative to the cost and absolute near zero.
"""

from __future__ import annotations

import math

TOL = 1e-9


def close(a: float, b: float) -> bool:
    """Whether costs ``a`` and ``b`` are equal up to :data:`TOL`."""
    return math.isclose(a, b, rel_tol=TOL, abs_tol=TOL)


def slack(x: float) -> float:
    """The room :data:`TOL` allows around cost ``x`` (none around infinity)."""
    return TOL * max(1.0, abs(x)) if math.isfinite(x) else 0.0
