"""LTL: syntax trees, parser, normal forms, simplifier, lasso semantics."""

from .parser import parse  # noqa: F401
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
