"""The one exception a bad aircraft definition raises."""

from __future__ import annotations

import json
import math
import re
from typing import Any


def format_value(value: Any) -> str:
    """A value as it would be written in TOML (strings quoted, booleans lower-case)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):  # control characters escaped (json does C0; C1 and bidi overrides here)
        return re.sub("[\x7f-\x9f\u202a-\u202e\u2066-\u2069]", lambda m: f"\\u{ord(m.group()):04x}",
                      json.dumps(value, ensure_ascii=False))
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{table}"
    return repr(value)


class DefinitionError(ValueError):
    """A definition file that cannot become a valid :class:`~rotortrim.aircraft.definition.Aircraft`.

    Attributes
    ----------
    file:
        The definition file as shown to the user (a path, or ``bell206.toml`` for a built-in).
    key:
        Dotted path of the offending key, e.g. ``rotor[0].blade.chord_m``; ``None`` for problems that
        concern the whole file (unreadable file, TOML syntax error).
    value:
        The offending value as read from the file; ``None`` when the key is missing (TOML has no null).
    allowed:
        What would have been accepted: a tuple of allowed values or keys for enumerations and unknown keys,
        otherwise a short text such as ``"> 0 m"``.
    line:
        Line number for TOML syntax errors, else ``None``.
    """

    def __init__(
        self,
        file: str,
        key: str | None,
        value: Any,
        allowed: str | tuple[Any, ...],
        problem: str,
        *,
        display_key: str | None = None,
        line: int | None = None,
    ) -> None:
        self.file = file
        self.key = key
        self.value = value
        self.allowed = allowed
        self.problem = problem
        self.display_key = display_key if display_key is not None else key
        self.line = line
        super().__init__(self._message())

    def _message(self) -> str:
        where = self.file
        if self.line is not None:
            where += f": line {self.line}"
        if self.display_key is None:
            return f"{where}: {self.problem}"
        if self.value is None:
            return f"{where}: {self.display_key}: {self.problem}"
        shown = format_value(self.value)
        if len(shown) > 120:  # a huge or deeply nested value: its start is enough to find it
            shown = shown[:100] + f"... ({len(shown)} characters)"
        return f"{where}: {self.display_key} = {shown}: {self.problem}"

    def __str__(self) -> str:
        return self._message()

    def __reduce__(self):  # picklable across processes despite the keyword-rich constructor
        return (
            self.__class__,
            (self.file, self.key, self.value, self.allowed, self.problem),
            {"display_key": self.display_key, "line": self.line},
        )
