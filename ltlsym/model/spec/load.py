"""Reading spec files: the file size cap, and YAML composed with its nesting,
node count and alias expansion capped (docs/spec-format.md, "Caps").

Only regular files within the size cap are read; the caps on the YAML are
checked while composing (linear time, before anything is constructed), with
the time and memory limits. What the reader knows beyond the data, the line
of each key path and the duplicate keys, comes back as a :class:`Source`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from ...errors import SpecError, SpecErrors
from ...files import UnreadableFile, read_regular
from ...limits import NO_LIMITS, Limits, Ticker
from .text import count, index, join


@dataclass(frozen=True)
class Caps:
    """What one spec may ask for (docs/spec-format.md, "Caps").

    Each is refused with its key path and the cap. The defaults never refuse
    a problem the engines can solve (64 robots on 10x10, a 400x400 grid) and
    keep a hostile file from taking more than seconds and a few hundred MB to
    refuse; pass other ``Caps`` to :func:`load_spec` for larger problems.
    """

    file_bytes: int = 8 * 2**20       # size of a spec file
    yaml_depth: int = 32              # nesting of YAML lists and mappings
    yaml_nodes: int = 2_000_000       # YAML nodes written in the file
    alias_nodes: int = 1_000_000      # nodes that YAML aliases (*name) add
    regions: int = 250_000            # per workspace (grid: rows * cols)
    total_regions: int = 1_000_000    # over all workspaces of the spec
    robots: int = 1024
    task_chars: int = 100_000         # length of the task formula
    formula_depth: int = 200          # nesting of the task's operators
    cost: float = 1e15                # costs and alpha (precision of sums)


CAPS = Caps()


def read_spec_text(path, caps: Caps = CAPS) -> str:
    """The text of spec file ``path``: a regular file of at most
    ``caps.file_bytes`` bytes of UTF-8 (never blocks on a FIFO or a device)."""
    file = str(path)
    try:
        data = read_regular(path, "spec", caps.file_bytes)
    except UnreadableFile as err:
        raise SpecErrors([SpecError(file, "", err.reason)]) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpecErrors([SpecError(file, "", f"cannot read: not UTF-8 text "
                                    f"({err.reason} at byte {err.start})")]) from None


class _Refused(Exception):
    """A YAML document refused before it is built."""

    def __init__(self, reason: str, line: int | None = None):
        super().__init__(reason if line is None else f"{reason} (line {line})")


class _Capped(Composer):
    """Composition with the nesting depth and the node count capped and the
    limits checked as it goes (PyYAML's composer recurses once per level)."""

    peek_event: Callable[[], Any]  # the parser's, mixed in beside this class

    def _cap(self, caps: Caps, limits: Limits) -> None:
        self._caps, self._depth, self._nodes = caps, 0, 0
        self._tick = Ticker(limits, 2048)

    def compose_node(self, parent, index):
        self._depth += 1
        self._nodes += 1
        self._tick()
        if self._depth > self._caps.yaml_depth:
            raise _Refused(f"YAML nested deeper than the cap of "
                           f"{self._caps.yaml_depth} levels", self._line())
        if self._nodes > self._caps.yaml_nodes:
            raise _Refused(f"more YAML nodes than the cap of "
                           f"{self._caps.yaml_nodes:,}", self._line())
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def _line(self) -> int:
        return self.peek_event().start_mark.line + 1


class PyLoader(_Capped, yaml.SafeLoader):
    pass


try:  # libyaml scans and parses; the composer above stays in Python
    from yaml._yaml import CParser

    class _CLoader(_Capped, CParser, SafeConstructor, Resolver):
        def __init__(self, text):
            CParser.__init__(self, text)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)

    LOADER: type = _CLoader
except ImportError:  # pragma: no cover - PyYAML without libyaml
    LOADER = PyLoader


def _children(node):
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return ()


def _expanded_size(root, tick: Ticker) -> tuple[int, int]:
    """``(nodes written, nodes once every alias is expanded)`` of a composed
    document, in time linear in the nodes written; refuses a recursive alias."""
    size: dict[int, int] = {}
    open_: set[int] = set()  # the nodes on the current path from the root
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        tick()
        if done:
            open_.discard(id(node))
            size[id(node)] = 1 + sum(size[id(c)] for c in _children(node))
            continue
        if id(node) in size:
            continue
        open_.add(id(node))
        stack.append((node, True))
        for child in _children(node):
            if id(child) in open_:
                raise _Refused("a YAML alias used inside its own anchor",
                               child.start_mark.line + 1)
            if id(child) not in size:
                stack.append((child, False))
    return len(size), size[id(root)]


def _marks(root, out: dict[str, int], dups: list[tuple[str, str, int]]) -> None:
    """Record the 1-based line of every key path and every duplicate mapping key.

    Each node is entered once: below an alias only its first path gets lines.
    """
    seen: set[int] = set()
    stack = [(root, "")]
    while stack:
        node, path = stack.pop()
        out.setdefault(path, node.start_mark.line + 1)
        if id(node) in seen:
            continue
        seen.add(id(node))
        todo = []
        if isinstance(node, yaml.MappingNode):
            keys = set()
            for knode, vnode in node.value:
                key = knode.value if isinstance(knode, yaml.ScalarNode) else "?"
                sub = join(path, key)
                if key in keys:
                    dups.append((path, key, knode.start_mark.line + 1))
                keys.add(key)
                out[sub] = knode.start_mark.line + 1
                todo.append((vnode, sub))
        elif isinstance(node, yaml.SequenceNode):
            todo = [(item, index(path, k)) for k, item in enumerate(node.value)]
        stack.extend(reversed(todo))


@dataclass
class Source:
    """What the YAML reader knows beyond the data: lines and duplicate keys."""

    lines: dict[str, int] = field(default_factory=dict)
    duplicates: list[tuple[str, str, int]] = field(default_factory=list)
    task_line: int | None = None
    task_written: str | None = None  # the task's plain YAML scalar as written


def read_yaml(text: str, file: str | None, caps: Caps = CAPS,
              limits: Limits = NO_LIMITS):
    """``(data, source info)``; a YAML syntax error, a document over the caps
    or an alias bomb becomes a ``SpecErrors``."""
    def refused(reason: str) -> SpecErrors:
        return SpecErrors([SpecError(file, "", reason)])

    loader = LOADER(text)
    loader._cap(caps, limits)
    info = Source()
    try:
        try:
            node = loader.get_single_node()
            if node is not None:
                _check_aliases(node, caps, Ticker(limits, 4096))
                _marks(node, info.lines, info.duplicates)
                info.task_line = _task_line(node)
                info.task_written = _task_written(node)
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except _Refused as err:
        raise refused(str(err)) from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = err.problem or err.context or "malformed YAML"
        raise refused(f"YAML syntax error{where}: {what}") from None
    except yaml.YAMLError as err:
        raise refused(f"YAML error: {err}") from None
    except (ValueError, OverflowError) as err:  # e.g. an integer of 5000 digits
        raise refused(f"a YAML value cannot be read: {str(err).split(';')[0]}") \
            from None
    return data, info


def _check_aliases(node, caps: Caps, tick: Ticker) -> None:
    written, expanded = _expanded_size(node, tick)
    if expanded - written > caps.alias_nodes:
        raise _Refused(f"YAML aliases expand the {written:,} nodes written to "
                       f"{count(expanded)}, more than the cap of "
                       f"{caps.alias_nodes:,} nodes added by aliases")


def _task_line(node) -> int | None:
    if isinstance(node, yaml.MappingNode):
        for knode, vnode in node.value:
            if knode.value == "task" and isinstance(vnode, yaml.ScalarNode):
                block = vnode.style in ("|", ">")
                return vnode.start_mark.line + (2 if block else 1)
    return None


def _task_written(node) -> str | None:
    """The ``task`` scalar as written when it is plain (unquoted): what tells
    the formula ``true`` from YAML 1.1's other booleans (``on``, ``no``)."""
    if isinstance(node, yaml.MappingNode):
        for knode, vnode in node.value:
            if knode.value == "task" and isinstance(vnode, yaml.ScalarNode) \
                    and not vnode.style:  # None, or "" from libyaml
                return vnode.value
    return None
