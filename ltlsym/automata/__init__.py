"""Büchi automata: the NBA type, LTL -> NBA translation, HOA and dot."""

from .dot import to_dot  # noqa: F401
from .hoa import read_hoa, to_hoa  # noqa: F401
from .nba import NBA, Cube, Edge, Guard  # noqa: F401
from .translate import translate  # noqa: F401
from .words import accepts_lasso  # noqa: F401
