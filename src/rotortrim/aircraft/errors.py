"""The one exception a bad aircraft definition raises."""

from __future__ import annotations

from typing import Any

from rotortrim._tables import format_value, table_message

__all__ = ["DefinitionError", "format_value"]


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
        return table_message(self.file, self.display_key, self.value, self.problem, self.line)

    def __str__(self) -> str:
        return self._message()

    def __reduce__(self):  # picklable across processes despite the keyword-rich constructor
        return (
            self.__class__,
            (self.file, self.key, self.value, self.allowed, self.problem),
            {"display_key": self.display_key, "line": self.line},
        )
