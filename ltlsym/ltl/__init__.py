"""LTL: syntax trees, parser, normal forms, simplifier, lasso semantics."""

from .nnf import nnf  # noqa: F401
from .parser import parse  # noqa: F401
from .semantics import holds, holds_at  # noqa: F401
from .simplify import simplify  # noqa: F401
from .syntax import (  # noqa: F401
    AP,
    FALSE,
    TRUE,
    And,
    Equiv,
    F,
    Formula,
    G,
    Implies,
    M,
    Not,
    Or,
    R,
    U,
    W,
    X,
    ap,
    atoms,
    false,
    size,
    subformulas,
    true,
)
