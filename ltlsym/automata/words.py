"""Reference acceptance check of an NBA on a lasso word ``prefix cycle^omega``.

The product of the automaton with the word's positions (Baier & Katoen, 4.4):
node ``(q, i)`` means "in state ``q`` before reading position ``i``"; it steps
to ``(q', succ(i))`` for every ``q'`` in ``post(q, letter_i)``, where position
``i`` is followed by ``i + 1`` and the last one by ``len(prefix)``. The word is
accepted iff an accepting node is reachable and lies on a cycle. Kept simple on
purpose: it is an oracle for the translator's tests.
"""

from __future__ import annotations

from collections.abc import Sequence
from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # below nba.py, which draws and checks through this module
    from .nba import NBA

Node = tuple[int, int]


def _successors(nba: NBA, letters, succ, node: Node) -> list[Node]:
    q, i = node
    return [(d, succ[i]) for d in nba.post(q, letters[i])]


def _reach(nba: NBA, letters, succ, start: list[Node]) -> set[Node]:
    """Nodes reachable from ``start`` in zero or more steps."""
    seen = set(start)
    stack = list(start)
    while stack:
        for m in _successors(nba, letters, succ, stack.pop()):
            if m not in seen:
                seen.add(m)
                stack.append(m)
    return seen


def accepts_lasso(nba: NBA, prefix: Sequence[AbstractSet[str]],
                  cycle: Sequence[AbstractSet[str]]) -> bool:
    """Does ``nba`` accept the infinite word ``prefix cycle^omega``?"""
    if not cycle:
        raise ValueError("the cycle of a lasso word must be non-empty")
    letters = list(prefix) + list(cycle)
    n = len(letters)
    succ = [i + 1 for i in range(n - 1)] + [len(prefix)]
    reachable = _reach(nba, letters, succ, [(q, 0) for q in sorted(nba.initial)])
    for node in reachable:
        if node[0] not in nba.accepting:
            continue
        after = _reach(nba, letters, succ, _successors(nba, letters, succ, node))
        if node in after:
            return True
    return False
