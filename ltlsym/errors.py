"""Exceptions shared by every layer; the CLI maps them to exit codes."""

from __future__ import annotations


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
        return f"{head}\n  {shown}\n  {' ' * (self.column - 1)}^"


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
