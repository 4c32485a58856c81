"""Büchi automata: the NBA type, LTL -> NBA translation, HOA and dot."""

from .nba import NBA, Cube, Edge, Guard  # noqa: F401
