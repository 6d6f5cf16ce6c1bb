"""TOML tables read and checked: one walker for every file the package reads (aircraft definitions, the
mapping files of foreign models).

A :class:`TableReader` wraps one table of a parsed TOML file. It refuses unknown keys when it is made (with
the closest allowed key as a "did you mean"), and reads each value by type (:meth:`~TableReader.number`,
:meth:`~TableReader.integer`, :meth:`~TableReader.string`, :meth:`~TableReader.boolean`,
:meth:`~TableReader.vector3`, :meth:`~TableReader.number_list`) and each sub-table
(:meth:`~TableReader.table`, :meth:`~TableReader.tables`). Every problem goes through
:meth:`~TableReader.fail`, which names the file, the dotted key, the value as written and what is allowed
(:func:`table_message`); a subclass decides which exception carries it (:meth:`~TableReader.error`) and where
a key's physical range is (:meth:`~TableReader.limit`: a row of :mod:`rotortrim.limits`).

This module imports nothing of the package but the floor (:mod:`rotortrim.limits`, :mod:`rotortrim._checks`).
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import re
from collections.abc import Iterable
from typing import Any, Literal, NoReturn, Self, overload

from rotortrim import limits
from rotortrim._checks import as_float, is_real

__all__ = ["REQUIRED", "TableReader", "format_value", "key_unit", "table_message", "type_name"]

#: The default of a required key (its absence is an error).
REQUIRED: Any = object()

_NAME_RE = re.compile(r"^[A-Za-z0-9_\-]+$")
# C0 and C1 control characters (ESC starts terminal escape sequences), DEL, and the bidirectional overrides
_CONTROL_CHAR = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069]")

# the unit a key's suffix names (the definition's keys carry their units: radius_m, lock_number ...)
_UNITS = (
    ("_Nm_per_rad", "N m/rad"),
    ("_per_rad", "1/rad"),
    ("_kgm2", "kg m^2"),
    ("_kgm", "kg m"),
    ("_m2", "m^2"),
    ("_m3", "m^3"),
    ("_Nm", "N m"),
    ("_deg", "deg"),
    ("_kg", "kg"),
    ("_m", "m"),
)


def key_unit(key: str) -> str:
    """The unit a key's name carries (``radius_m`` -> ``m``, ``rpm`` -> ``rpm``), ``""`` if none."""
    if key == "rpm":
        return "rpm"
    for suffix, unit in _UNITS:
        if key.endswith(suffix):
            return unit
    return ""


def _with_unit(text: str, key: str) -> str:
    unit = key_unit(key)
    return f"{text} {unit}" if unit else text


def _g(x: float) -> str:
    return f"{x:g}"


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


def type_name(v: Any) -> str:
    """What a TOML value is, in words (``boolean true``, ``a float``, ``an array`` ...)."""
    if isinstance(v, bool):
        return f"boolean {format_value(v)}"
    if isinstance(v, str):
        return f"string {format_value(v)}"
    if isinstance(v, int):
        return "an integer"
    if isinstance(v, float):
        return "a float"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "an array"
    return type(v).__name__


def table_message(file: str, display_key: str | None, value: Any, problem: str, line: int | None = None) -> str:
    """``FILE[: line N]: KEY = VALUE: PROBLEM`` (no ``= VALUE`` for a missing key, no key for the whole file)."""
    where = file if line is None else f"{file}: line {line}"
    if display_key is None:
        return f"{where}: {problem}"
    if value is None:
        return f"{where}: {display_key}: {problem}"
    shown = format_value(value)
    if len(shown) > 120:  # a huge or deeply nested value: its start is enough to find it
        shown = shown[:100] + f"... ({len(shown)} characters)"
    return f"{where}: {display_key} = {shown}: {problem}"


class TableReader:
    """Typed, checked access to one TOML table; rejects unknown keys on construction.

    Parameters
    ----------
    file : str
        The file as errors name it.
    data : dict
        The table.
    key_path, display_path : str
        Dotted path of the table (``rotor[0].blade``) and the same as shown (``rotor[0] (main).blade``);
        ``""`` for the top level.
    allowed : tuple of str or None
        The table's keys; ``None``: any key (a table of the user's own names).

    A subclass overrides :meth:`error` (the exception of its file kind), :meth:`limit` (the physical range of a
    key) and :attr:`magnitude` (the bound of a number without a range), and makes its sub-readers with
    :meth:`child`.
    """

    #: The largest magnitude of a number that has no row in :meth:`limit`; ``None``: no bound.
    magnitude: float | None = None

    def __init__(self, file: str, data: dict, key_path: str, display_path: str,
                 allowed: tuple[str, ...] | None) -> None:
        self.file = file
        self.data = data
        self.key_path = key_path
        self.display_path = display_path
        self.allowed = allowed
        for k in data:
            if allowed is not None and k not in allowed:
                close = difflib.get_close_matches(k, allowed, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                table = f"[{display_path}]" if display_path else "the top level"
                self.fail(k, data[k], allowed, f"unknown key{hint}; allowed keys in {table}: {', '.join(allowed)}")

    # -- what a subclass decides
    def error(self, key: str, display_key: str, value: Any, allowed: Any, problem: str) -> Exception:
        """The exception that reports a problem (default ``ValueError`` with :func:`table_message`)."""
        return ValueError(table_message(self.file, display_key, value, problem))

    def limit(self, key: str) -> limits.Limit | None:
        """The physical range of ``key`` of this table, ``None`` where it has none (default: none)."""
        return None

    def child(self, data: dict, key_path: str, display_path: str, allowed: tuple[str, ...] | None) -> Self:
        """A reader of a sub-table, of this reader's kind."""
        return type(self)(self.file, data, key_path, display_path, allowed)

    # -- errors
    def keys(self, key: str) -> tuple[str, str]:
        """The dotted path of ``key`` and the same as shown."""
        if not self.key_path:
            return key, key
        return f"{self.key_path}.{key}", f"{self.display_path}.{key}"

    def fail(self, key: str, value: Any, allowed: Any, problem: str) -> NoReturn:
        """Raise the error of ``key`` (``value`` ``None`` for a missing key)."""
        k, d = self.keys(key)
        raise self.error(k, d, value, allowed, problem)

    def _missing(self, key: str, expected: str) -> None:
        self.fail(key, None, expected, f"missing required key ({expected})")

    # -- typed values
    def number(self, key: str, default: Any = REQUIRED, *, gt: float | None = None, ge: float | None = None,
               allow_inf: bool = False) -> float:
        """A finite number (``inf`` too with ``allow_inf``), ``> gt`` or ``>= ge`` where given (a sign), within
        the key's physical range (:meth:`physical`). A default is returned as given."""
        parts = []
        if gt is not None:
            parts.append(f"> {_g(gt)}")
        if ge is not None:
            parts.append(f">= {_g(ge)}")
        allowed = _with_unit(" and ".join(parts) if parts else "a finite number", key)
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, f"a number, {allowed}" if parts else allowed)
            return float(default)
        v = self.data[key]
        if not is_real(v):
            self.fail(key, v, allowed, f"wrong type: expected a number ({allowed}), got {type_name(v)}")
        x = as_float(v)
        if math.isnan(x) or (math.isinf(x) and not allow_inf):
            self.fail(key, v, allowed, f"must be a finite number ({allowed})")
        if (gt is not None and not x > gt) or (ge is not None and not x >= ge):
            self.fail(key, v, allowed, f"must be {allowed}")
        if math.isfinite(x):
            self.physical(key, v, x)
        return x

    def physical(self, key: str, value: Any, x: float) -> None:
        """Fail unless ``x`` (the number or one element of ``value`` at ``key``) lies in its physical range
        (:meth:`limit`, else within +-:attr:`magnitude`)."""
        lim = self.limit(key)
        if lim is not None:
            problem = lim.problem(x)
            if problem is not None:
                self.fail(key, value, lim.allowed(), f"must be {problem}".replace("must be outside", "is outside"))
        elif self.magnitude is not None and abs(x) > self.magnitude:
            self.fail(key, value, f"within +-{self.magnitude:g}",
                      f"is outside +-{self.magnitude:g} (no number of a rotorcraft definition in SI units is larger)")

    def integer(self, key: str, default: Any = REQUIRED, *, lo: int | None = None, hi: int | None = None) -> int:
        """A whole number from ``lo`` to ``hi``; without them, within the key's :meth:`limit` (a bound that
        depends on other keys is given as ``lo``, ``hi``)."""
        if lo is None:
            lim = self.limit(key)
            assert lim is not None, f"{key}: an integer key needs lo or a row in rotortrim.limits"
            lo, hi = math.ceil(lim.lo), math.floor(lim.hi)
        allowed = f"an integer >= {lo}" if hi is None else f"an integer from {lo} to {hi}"
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, allowed)
            return int(default)
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            self.fail(key, v, allowed, f"wrong type: expected {allowed}, got {type_name(v)}")
        n = int(v)
        if n < lo or (hi is not None and n > hi):
            self.fail(key, v, allowed, f"must be {allowed}")
        return n

    def string(self, key: str, default: Any = REQUIRED, *, choices: Iterable[str] | None = None,
               nonempty: bool = False) -> str:
        """A string of printable text, one of ``choices`` where given; ``nonempty``: not blank."""
        choices = tuple(choices) if choices is not None else None
        allowed: Any = choices if choices is not None else "a string"
        expected = "one of " + ", ".join(f'"{c}"' for c in choices) if choices is not None else "a string"
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, expected)
            return default
        v = self.data[key]
        if not isinstance(v, str):
            self.fail(key, v, allowed, f"wrong type: expected {expected}, got {type_name(v)}")
        if choices is not None and v not in choices:
            self.fail(key, v, choices, f"unknown value; allowed: {', '.join(choices)}")
        bad = _CONTROL_CHAR.search(v)
        if bad is not None:
            self.fail(key, v, "text without control characters",
                      f"contains the control character U+{ord(bad.group()):04X} (escape sequences could drive the "
                      "terminal); allowed: printable text")
        if nonempty and not v.strip():
            self.fail(key, v, "a non-empty string", "must be a non-empty string")
        return v

    def name(self, key: str) -> str:
        """A non-empty name of letters, digits, ``_`` and ``-``."""
        allowed = "a non-empty name of letters, digits, '_' and '-'"
        v = self.string(key)
        if not _NAME_RE.match(v):
            self.fail(key, v, allowed, f"must be {allowed}")
        return v

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        """``true`` or ``false`` (never a number)."""
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, "true or false")
            return bool(default)
        v = self.data[key]
        if not isinstance(v, bool):
            self.fail(key, v, "true or false", f"wrong type: expected true or false, got {type_name(v)}")
        return v

    def _numbers(self, key: str, v: Any, allowed: str, ok_length) -> list:
        """The elements of the list ``v`` at ``key``, each a finite number, its length accepted by ``ok_length``."""
        if hasattr(v, "tolist"):  # a numpy array given in Python
            v = v.tolist()
        if not isinstance(v, (list, tuple)) or not ok_length(len(v)):
            got = f"{len(v)} values" if isinstance(v, (list, tuple)) else type_name(v)
            self.fail(key, v, allowed, f"wrong type: expected {allowed}, got {got}")
        for x in v:
            if not is_real(x):
                self.fail(key, v, allowed, f"wrong type: expected {allowed}, got an element {format_value(x)}")
            if not math.isfinite(as_float(x)):
                self.fail(key, v, allowed, f"must be {allowed}")
        return list(v)

    def vector3(self, key: str, default: Any = REQUIRED) -> tuple[float, float, float]:
        """A list of exactly three finite numbers, each within the key's physical range."""
        allowed = "a list of exactly 3 finite numbers" + (f" [{key_unit(key)}]" if key_unit(key) else "")
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, allowed)
            return tuple(float(x) for x in default)  # type: ignore[return-value]
        v = self._numbers(key, self.data[key], allowed, lambda n: n == 3)
        for x in v:
            self.physical(key, v, float(x))
        return (float(v[0]), float(v[1]), float(v[2]))

    def number_list(self, key: str, default: Any = REQUIRED, *, min_len: int = 1) -> tuple[float, ...]:
        """A list of finite numbers (at least ``min_len``) as a tuple."""
        allowed = _with_unit(f"a list of at least {min_len} finite numbers", key)
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, allowed)
            return tuple(default)
        return tuple(float(x) for x in self._numbers(key, self.data[key], allowed, lambda n: n >= min_len))

    def string_list(self, key: str, default: Any = REQUIRED) -> tuple[str, ...]:
        """A list of non-empty strings as a tuple (each element checked as :meth:`string`)."""
        if key not in self.data:
            if default is REQUIRED:
                self._missing(key, "a list of strings")
            return tuple(default)
        v = self.data[key]
        if not isinstance(v, list):
            self.fail(key, v, "a list of strings", f"wrong type: expected a list of strings, got {type_name(v)}")
        return tuple(self.child({f"{key}[{i}]": s}, self.key_path, self.display_path, None)
                     .string(f"{key}[{i}]", nonempty=True) for i, s in enumerate(v))

    # -- sub-tables
    @overload
    def table(self, key: str, allowed: tuple[str, ...] | None, *, required: Literal[True]) -> Self: ...

    @overload
    def table(self, key: str, allowed: tuple[str, ...] | None, *, required: bool) -> Self | None: ...

    def table(self, key: str, allowed: tuple[str, ...] | None, *, required: bool) -> Self | None:
        """The sub-table ``[key]`` (``None`` where it is absent and not ``required``)."""
        k, d = self.keys(key)
        if key not in self.data:
            if required:
                self.fail(key, None, "a table", f"missing required section [{d}]")
            return None
        v = self.data[key]
        if not isinstance(v, dict):
            how = " (written [[...]], expected [...])" if isinstance(v, list) else ""
            self.fail(key, v, "a table", f"wrong type: expected a table [{d}], got {type_name(v)}{how}")
        return self.child(v, k, d, allowed)

    def tables(self, key: str, allowed: tuple[str, ...] | None, *, label: str | None = None) -> list[Self]:
        """The array of tables ``[[key]]`` (empty where absent); each shown with its ``label`` key's value."""
        k, d = self.keys(key)
        if key not in self.data:
            return []
        v = self.data[key]
        if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
            how = " (written [...], expected [[...]])" if isinstance(v, dict) else ""
            self.fail(key, v, "an array of tables", f"wrong type: expected an array of tables [[{d}]]{how}")
        readers = []
        for i, t in enumerate(v):
            disp = f"{d}[{i}]"
            if label is not None and isinstance(t.get(label), str):
                disp += f" ({t[label]})"
            readers.append(self.child(t, f"{k}[{i}]", disp, allowed))
        return readers
