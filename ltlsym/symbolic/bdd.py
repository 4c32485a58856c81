"""BDD backend selection: ``dd.cudd`` when importable, ``dd.autoref`` otherwise.

Both expose dd's common interface; the only differences ltlsym cares about
(``and_exists``, node statistics) are wrapped here. Dynamic reordering is off by
default: with the engine's static interleaved order it only costs time.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import dd.autoref

try:  # the CUDD backend ships compiled in dd's wheels; loaded once, here
    import dd.cudd
except ImportError:  # pragma: no cover - depends on the dd build
    cudd = None
else:
    cudd = dd.cudd

BACKENDS = ("cudd", "autoref")

Node = Any
"""A BDD node of either backend (dd's ``Function``; dd ships no type
information)."""

AndExists = Callable[[Node, Node, Any], Node]
"""``and_exists(u, v, bits)``: ``exists bits. u & v`` in one pass."""


def available_backends() -> tuple[str, ...]:
    """The backends importable here, best first."""
    return ("cudd", "autoref") if cudd is not None else ("autoref",)


@dataclass
class Backend:
    """A BDD manager with the few backend-specific calls the engine needs."""

    name: str
    bdd: Any
    and_exists: AndExists
    reorder: bool = False

    def nodes(self) -> int:
        """Live nodes in the manager now."""
        return len(self.bdd)

    def cudd_statistics(self) -> dict:
        """CUDD's counters (empty for autoref)."""
        if self.name != "cudd":
            return {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return self.bdd.statistics()

    def peak_nodes(self) -> int | None:
        """Peak node count (CUDD only; ``None`` for autoref)."""
        stats = self.cudd_statistics()
        return int(stats["peak_nodes"]) if "peak_nodes" in stats else None

    def statistics(self) -> dict:
        out = {"backend": self.name, "reordering": self.reorder,
               "bdd_vars": len(self.bdd.vars), "bdd_nodes": self.nodes()}
        stats = self.cudd_statistics()
        if stats:
            out["bdd_peak_nodes"] = int(stats.get("peak_nodes", 0))
            out["bdd_reorderings"] = int(stats.get("n_reorderings", 0))
        return out


def make_backend(backend: str | None = None, reorder: bool = False,
                 max_memory: int | None = None) -> Backend:
    """A fresh manager of ``backend`` (default: the best available).

    ``reorder`` turns dynamic variable reordering on (off by default);
    ``max_memory``: CUDD's own budget in bytes (its operations then fail
    inside a memory cap instead of the process at the data limit).
    """
    name = backend or available_backends()[0]
    if name == "cudd":
        if cudd is None:
            raise ValueError("BDD backend 'cudd' is not available in this dd build")
        bdd = cudd.BDD()
        bdd.configure(reordering=bool(reorder))
        if max_memory is not None:
            bdd.configure(max_memory=max(int(max_memory), 32 << 20))
        return Backend("cudd", bdd, cudd.and_exists, bool(reorder))
    if name == "autoref":
        bdd = dd.autoref.BDD()
        bdd.configure(reordering=bool(reorder))

        def and_exists(u, v, qvars, _bdd=bdd):
            return _bdd.exist(qvars, u & v) if qvars else u & v

        return Backend("autoref", bdd, and_exists, bool(reorder))
    choices = ", ".join(BACKENDS)
    raise ValueError(f"unknown BDD backend {name!r} (choose from {choices})")
