"""Spec files (docs/spec-format.md): YAML -> validated :class:`Problem`.

Validation runs before anything is built and collects every problem it finds;
each becomes one :class:`SpecError` (file, key path, reason), raised together as
:class:`SpecErrors`. Key paths read like ``robots.b.start``,
``workspace.grid.obstacles[2]`` or ``groups[1].meet_at`` (list indexes 0-based);
where the YAML node is known the reason ends with ``(line N)``. Either a whole,
valid problem comes back or an exception: nothing is half-loaded.

Hostile input is refused before it costs anything (docs/spec-format.md,
"Caps"): only regular files within the size cap are read, YAML nesting, node
count and alias expansion are capped while composing (linear time, before
anything is constructed), and so are what the spec asks for (regions, robots,
formula length and depth, costs). The time and memory limits are checked
throughout, workspace building included.

The modules, bottom first: ``text`` (key paths, values shown short),
``load`` (file and YAML reading, :class:`Caps`), ``check`` (the
:class:`~ltlsym.model.spec.check.Checker` and the checked
:class:`~ltlsym.model.spec.check.Workspace`), one module per workspace kind
(``grid``, ``graph``, ``map``) behind ``kinds``, ``robots``, ``rules``
(collision rules), ``groups``, ``task``, ``write`` (problems back to spec
data) and ``problem`` (the whole spec).
"""

from .kinds import register_kind
from .load import CAPS, Caps
from .problem import load_spec, problem_from_dict, validate_problem
from .write import problem_to_dict

__all__ = ["CAPS", "Caps", "load_spec", "problem_from_dict", "problem_to_dict",
           "register_kind", "validate_problem"]
