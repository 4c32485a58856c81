"""Fixpoints over the product: forward reachability and Emerson–Lei fair states."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class FixpointStats:
    iterations: int = 0


def reachable(trans, init, limits, stats: FixpointStats | None = None):
    """``mu Z. init | post(Z)``: the states reachable from ``init`` (BFS)."""
    false = trans.enc.bdd.false
    reach = frontier = init
    while frontier != false:
        limits.check()
        if stats is not None:
            stats.iterations += 1
        new = trans.post(frontier)
        frontier = new & ~reach
        reach = reach | frontier
    return reach


def backward(trans, target, within, limits, stats: FixpointStats | None = None):
    """``mu Y. target | (within & pre(Y))``: the states of ``within`` reaching
    ``target``."""
    false = trans.enc.bdd.false
    y = frontier = target
    while frontier != false:
        limits.check()
        if stats is not None:
            stats.iterations += 1
        new = trans.pre(frontier) & within
        frontier = new & ~y
        y = y | frontier
    return y


def fair_states(trans, accepting, reach, limits, stats: FixpointStats | None = None):
    """Emerson–Lei: ``nu Z. reach & pre(E[reach U (accepting & Z)])``.

    The reachable states from which an accepting state can be visited infinitely
    often (Baier & Katoen, the fair states of ``E G true`` under Büchi fairness).
    """
    z = reach
    while True:
        limits.check()
        if stats is not None:
            stats.iterations += 1
        y = backward(trans, accepting & z, reach, limits, stats)
        z_new = reach & trans.pre(y)
        if z_new == z:
            return z
        z = z_new
