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
    ``target`` (``E[within U target]``)."""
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


def fair_core(trans, within, buchi, limits, stats: FixpointStats | None = None):
    """Emerson–Lei for generalized Büchi sets ``buchi`` inside ``within``:
    ``nu Z. within & AND_k pre(E[within U (B_k & Z)])``, the states from which
    a path inside ``within`` visits every ``B_k`` infinitely often."""
    z = within
    while True:
        limits.check()
        if stats is not None:
            stats.iterations += 1
        z_new = z
        for b in buchi:
            y = backward(trans, b & z_new, within, limits, stats)
            z_new = z_new & trans.pre(y)
        if z_new == z:
            return z
        z = z_new


def fair_states(trans, terms, reach, limits, stats: FixpointStats | None = None):
    """``(fair, cores)`` for an acceptance condition given as ``terms``, each a
    pair ``(within, buchi sets)`` (one DNF term: the states it allows, the sets
    it needs visited infinitely often): ``cores`` is the union of the terms'
    :func:`fair_core`, ``fair`` the reachable states that reach a core."""
    cores = trans.enc.bdd.false
    for within, buchi in terms:
        cores = cores | fair_core(trans, within & reach, [b & reach for b in buchi],
                                  limits, stats)
    return backward(trans, cores, reach, limits, stats), cores
