"""Exceptions shared by every layer; the CLI maps them to exit codes.

Also the two helpers every message that echoes input uses, so that a
formula or a value of any length is shown as at most a few hundred
characters: :func:`window` (a line cut around the column an error points
at, with its caret) and :func:`clip` (a value cut to a width).
"""

from __future__ import annotations

ECHO_WIDTH = 160
"""Characters of an input line an error message shows around its column."""
CLIP_WIDTH = 60
"""Characters of a value (a name, a token) an error message shows."""


def clip(text: str, width: int = CLIP_WIDTH) -> str:
    """``text`` cut to at most ``width`` characters, ``...`` marking the cut."""
    return text if len(text) <= width else text[:max(width - 3, 1)] + "..."


def clip_repr(value, width: int = CLIP_WIDTH) -> str:
    """``repr(value)`` of a string cut to about ``width`` characters, quotes kept."""
    text = repr(value)
    if len(text) <= width:
        return text
    return text[:max(width - 4, 2)] + "..." + text[-1]


def window(line: str, column: int, width: int = ECHO_WIDTH) -> tuple[str, int]:
    """The part of ``line`` shown around 1-based ``column`` (at most ``width``
    characters of it, ``...`` marking each cut) and the column within it."""
    if len(line) <= width:
        return line, column
    start = max(0, min(column - 1 - width // 2, len(line) - width))
    shown, col = line[start:start + width], column - start
    if start > 0:
        shown, col = "..." + shown, col + 3
    if start + width < len(line):
        shown += "..."
    return shown, col


def caret(line: str, column: int, indent: str = "  ") -> str:
    """Two lines: the window of ``line`` around ``column`` and a caret under it."""
    shown, col = window(line, column)
    return f"{indent}{shown}\n{indent}{' ' * max(col - 1, 0)}^"


class LtlsymError(Exception):
    """Base of every error ltlsym raises on purpose."""

    exit_code = 1


class InputError(LtlsymError):
    """Bad input (a spec, a formula, an automaton file): exit code 2."""

    exit_code = 2


class LtlSyntaxError(InputError):
    """A formula that does not parse; ``str()`` shows the text and a caret."""

    def __init__(self, text: str, line: int, column: int, expected: str = "",
                 source: str | None = None):
        self.text, self.line, self.column = text, line, column
        self.expected, self.source = expected, source
        super().__init__(self._render())

    def _render(self) -> str:
        lines = self.text.splitlines() or [""]
        shown = lines[self.line - 1] if 0 < self.line <= len(lines) else ""
        where = f"{self.source}: " if self.source else ""
        head = f"{where}syntax error at line {self.line}, column {self.column}"
        if self.expected:
            head += f": expected {self.expected}"
        return f"{head}\n{caret(shown, self.column)}"


class OptionError(InputError, ValueError):
    """An option of a public call or of the command refused (ltlsym.options):
    ``option`` (its name), ``reason`` (the same words for both)."""

    def __init__(self, option: str, value, reason: str):
        self.option, self.value, self.reason = option, value, reason
        super().__init__(f"{option}={shown_value(value)}: {reason}")


def shown_value(value) -> str:
    """A value as an error message shows it: short, even when it is huge."""
    if isinstance(value, int) and not isinstance(value, bool) \
            and value.bit_length() > 64:
        return f"<an integer of about {int(value.bit_length() * 0.30103) + 1:,} digits>"
    if isinstance(value, str):
        return clip_repr(value)
    return clip(repr(value))


class SpecError(InputError):
    """A spec refused before anything runs: file, key path, reason (and the
    1-based YAML ``line`` where known)."""

    line: int | None = None

    def __init__(self, file: str | None, path: str, reason: str):
        self.file, self.path, self.reason = file, path, reason
        loc = ": ".join(p for p in (file, path) if p)
        super().__init__(f"{loc}: {reason}" if loc else reason)


class SpecErrors(InputError):
    """Several problems found in one spec, reported together (one line each)."""

    def __init__(self, errors: list[SpecError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


class HoaError(InputError):
    """An HOA text ltlsym cannot read."""


class ResourceLimit(LtlsymError):
    """A time or memory limit was reached: exit code 3."""

    exit_code = 3


class VerificationError(LtlsymError):
    """A plan that fails independent verification (a bug in an engine)."""

    exit_code = 1
