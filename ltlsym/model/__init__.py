"""Robot models: wTSs, workspace builders, problems, spec loading."""

from .wts import WTS, Expect, Group, Problem, Region, phi_com, split_ap  # noqa: F401
