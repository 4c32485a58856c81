"""How spec errors speak: key paths (``robots.b.start``, ``groups[1].meet_at``)
and values shown short, with hints for what YAML read otherwise than meant."""

from __future__ import annotations

import math
import re


def join(path: str, key) -> str:
    """The key path of ``key`` (a mapping key) under ``path``."""
    return f"{path}.{key}" if path else str(key)


def index(path: str, k: int) -> str:
    """The key path of list item ``k`` under ``path``."""
    return f"{path}[{k}]"


def count(n: int) -> str:
    """``1,234,567``; ``about 10^42`` for numbers too long to read."""
    return f"{n:,}" if n < 10**15 else f"about 10^{int(math.log10(n))}"


def short(value, width: int = 60) -> str:
    """``repr(value)``, cut to about ``width`` characters (values may be huge)."""
    if isinstance(value, int) and not isinstance(value, bool) \
            and value.bit_length() > 64:
        return magnitude(value)
    if isinstance(value, (list, dict)):
        return "a list" if isinstance(value, list) else "a mapping"
    text = repr(value)
    return text if len(text) <= width else text[:width - 4] + "...'"


def magnitude(value) -> str:
    """A number as text; an integer too long to print as its number of digits."""
    if isinstance(value, int) and abs(value) >= 10**20:
        try:
            digits = len(str(abs(value)))
        except ValueError:  # beyond Python's digit limit for str(int)
            digits = int(math.log10(abs(value))) + 1
        return f"an integer of {digits:,} digits"
    if isinstance(value, float) and abs(value) >= 1e6:
        return f"{value:g}"
    return repr(value)


def show(value) -> str:
    """What ``value`` is (``a string 'x'``, ``a list``), for "must be ...,
    got ..." messages."""
    kinds = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a mapping", type(None): "nothing (null)"}
    kind = kinds.get(type(value), type(value).__name__)
    if value is None or isinstance(value, (list, dict)):
        return kind
    hint = " (quote it: YAML reads yes/no/on/off as booleans)" \
        if isinstance(value, bool) else ""
    return f"{kind} {short(value)}{hint}"


_EXPONENT = re.compile(r"([-+]?)([0-9]+)(?:\.([0-9]*))?[eE]([-+]?)([0-9]+)\Z")
_DECIMAL = re.compile(r"[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)\Z")


def number_hint(value) -> str:
    """Why YAML gave text where a number was meant, and how to write it."""
    if not isinstance(value, str):
        return ""
    text = value.strip()
    m = _EXPONENT.match(text)
    if m:
        sign, whole, frac, esign, exp = m.groups()
        fixed = f"{sign}{whole}.{frac or '0'}e{esign or '+'}{exp}"
        return (f" (YAML 1.1 reads {text} as text: a number with an exponent needs "
                f"a dot and a signed exponent, {fixed})")
    if _DECIMAL.match(text):
        return f" (a quoted number is text: write {text} without quotes)"
    return ""


def id_hint(value) -> str:
    """The hint for a quoted number where a region id was meant."""
    if isinstance(value, str) and re.fullmatch(r"[-+]?[0-9]+", value.strip()):
        return (f" (a quoted number is not a region id: write {value.strip()} "
                "without quotes)")
    return ""


def name_list(robots, most: int = 20) -> str:
    """The first ``most`` robot names, and how many robots there are beyond."""
    names = list(map(str, robots))
    more = f", ... ({len(names):,} robots)" if len(names) > most else ""
    return ", ".join(names[:most]) + more


def region_list(regions) -> str:
    """Region ids in the order of their text."""
    return ", ".join(sorted(map(str, regions)))
