"""Graphviz (dot) drawing of an NBA: accepting states are double circles."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # below nba.py, which draws and checks through this module
    from .nba import NBA


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def to_dot(nba: NBA) -> str:
    """The automaton as a dot digraph, with an arrow into each initial state."""
    lines = ["digraph nba {", "  rankdir=LR;", "  node [shape=circle];"]
    for q in sorted(nba.initial):
        lines.append(f'  init{q} [shape=point, label="", width=0.05];')
        lines.append(f"  init{q} -> {q};")
    for q in nba.states:
        shape = "doublecircle" if q in nba.accepting else "circle"
        lines.append(f'  {q} [label="{_escape(nba.names[q])}", shape={shape}];')
    for e in nba.edges:
        lines.append(f'  {e.src} -> {e.dst} [label="{_escape(str(e.guard))}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
