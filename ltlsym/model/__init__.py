"""Robot models: wTSs, workspace builders, problems, spec loading."""

from .builders import graph_wts, grid_wts  # noqa: F401
from .spec import load_spec, problem_from_dict  # noqa: F401
from .wts import WTS, Expect, Group, Problem, Region, phi_com, split_ap  # noqa: F401
