"""ltlsym: symbolic LTL model checking and optimal planning for robot teams."""

__version__ = "0.1.0"

from .api import load_spec, parse, read_hoa, solve, translate  # noqa: E402,F401
from .model.wts import WTS, Expect, Group, Problem  # noqa: E402,F401
from .plan import Plan, Result  # noqa: E402,F401
