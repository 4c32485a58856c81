"""Robot models: wTSs, workspace builders, problems, spec loading."""

from .builders import graph_wts, grid_wts  # noqa: F401
from .spec import (  # noqa: F401
    load_spec,
    problem_from_dict,
    problem_to_dict,
    validate_problem,
)
from .wts import WTS, Expect, Group, Problem, Region, phi_com, split_ap  # noqa: F401
