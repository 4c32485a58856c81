"""ltlsym: symbolic LTL model checking and optimal planning for robot teams."""

import logging as _logging

__version__ = "0.1.0"

# the library logs phases under "ltlsym.*"; the command line shows them (-v)
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

from .api import (  # noqa: E402,F401
    explain_unsat,
    load_spec,
    parse,
    read_hoa,
    solve,
    translate,
)
from .model.collisions import Collisions  # noqa: E402,F401
from .model.wts import WTS, Expect, Group, Problem  # noqa: E402,F401
from .plan import Plan, Result, verify  # noqa: E402,F401
