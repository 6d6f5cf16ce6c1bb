"""Shared pieces of the command line: the parser class, value types, flight-condition and aircraft
arguments, atomic output files and plain-text tables.

Every bad value becomes one line on stderr that names the flag, the value and what is allowed, and exit
code 2 (:data:`EXIT_USAGE`). Nothing here does physics: values are parsed and handed to the library, whose
own messages are re-worded to name the flag (:func:`flagify`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from rotortrim import signals as S
from rotortrim._io import atomic_write
from rotortrim.aircraft import Aircraft, DefinitionError, load_aircraft, with_overrides
from rotortrim.sim.condition import FlightCondition
from rotortrim.solver.result import to_jsonable

EXIT_OK = 0
EXIT_FAILED = 1  # trim not converged, simulation went non-finite
EXIT_USAGE = 2  # bad flag or value, bad definition, output that cannot be written
EXIT_ON_STOP = 3  # trim converged with a rotor beyond a flap or teeter stop
EXIT_INTERRUPTED = 130

DEFAULT_AIRCRAFT = "bell206"

# argparse (3.11) takes "-1e-3" or "-0.1,0,0" for an option; these are values here.
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d)[\d.,eE+\-_]*$")


class CliError(ValueError):
    """A bad value found after parsing (the message already names the flag): exit 2."""


class CliParser(argparse.ArgumentParser):
    """ArgumentParser that reports an error as one line (no usage block), accepts negative numbers in
    any notation as option values (``--climb -2.5e0``, ``--cg -0.1,0,0``) and no abbreviated flags."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)  # "--lat" must not silently mean "--lateral"
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


# ------------------------------------------------------------------------------------------- value types


def number(
    unit: str = "",
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
    integer: bool = False,
) -> Callable[[str], float]:
    """An argparse ``type`` for a finite number (``integer``: a whole number) within optional bounds."""
    parts = ["an integer" if integer else "a finite number"]
    if gt is not None:
        parts.append(f"> {gt:g}")
    if ge is not None and le is not None:
        parts.append(f"in {ge:g}..{le:g}")
    elif ge is not None:
        parts.append(f">= {ge:g}")
    elif le is not None:
        parts.append(f"<= {le:g}")
    allowed = " ".join(parts) + (f" ({unit})" if unit else "")

    def parse(text: str):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}")
        if (gt is not None and not v > gt) or (ge is not None and not v >= ge) or (le is not None and not v <= le):
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}")
        return v

    parse.__name__ = "integer" if integer else "number"
    return parse


def vector3(unit: str = "m") -> Callable[[str], tuple[float, float, float]]:
    """An argparse ``type`` for ``X,Y,Z`` (three finite numbers)."""

    def parse(text: str):
        parts = [p.strip() for p in text.split(",")]
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            values = ()
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(
                f"invalid value {text!r}: expected three finite numbers X,Y,Z ({unit}), e.g. 0.1,0,-0.05"
            )
        return values

    parse.__name__ = "vector3"
    return parse


def assignment(names: Sequence[str], unit: str = "deg") -> Callable[[str], tuple[str, float]]:
    """An argparse ``type`` for ``NAME=VALUE`` with ``NAME`` one of ``names`` (a ``_deg`` suffix is allowed)
    and ``VALUE`` a finite number."""
    allowed = ", ".join(names)

    def parse(text: str):
        name, sep, value = text.partition("=")
        name = name.strip()
        if not sep:
            raise argparse.ArgumentTypeError(
                f"invalid value {text!r}: expected NAME=VALUE ({unit}) with NAME one of {allowed}"
            )
        key = name.removesuffix("_deg")
        if key not in names:
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: unknown name {name!r}; allowed: {allowed}")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(
                f"invalid value {text!r}: {value.strip()!r} is not a finite number ({unit})"
            )
        return key, v

    parse.__name__ = "assignment"
    return parse


def output_path(*, allow_stdout: bool = False) -> Callable[[str], str]:
    """An argparse ``type`` for a file to write: its folder must exist (checked before any work is done)."""

    def parse(text: str):
        if text == "-":
            if allow_stdout:
                return text
            raise argparse.ArgumentTypeError("invalid value '-': standard output is not allowed here; give a file")
        p = Path(text).expanduser()
        if not text or p.is_dir():
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected a file path, not a folder")
        folder = p.parent
        if not folder.is_dir():
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: folder {str(folder)!r} does not exist")
        if not os.access(folder, os.W_OK):
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: folder {str(folder)!r} is not writable")
        return str(p)

    parse.__name__ = "path"
    return parse


def flagify(message: str, flags: dict[str, str]) -> str:
    """Re-word a library message (``name = value: problem``) with the command-line flags of ``flags``
    (``{"steps_per_rev": "--steps-per-rev"}``), longest names first."""
    for name in sorted(flags, key=len, reverse=True):
        message = re.sub(rf"(?<![\w.-])(?:\w+\.)?{re.escape(name)} = ", f"{flags[name]} ", message)
        message = re.sub(rf"(?<![\w.-]){re.escape(name)}(?![\w])", flags[name], message)
    return message


# ------------------------------------------------------------------------------------- shared arguments

CONDITION_FLAGS = {
    "speed_m_s": "--speed",
    "lateral_speed_m_s": "--lateral-speed",
    "climb_m_s": "--climb",
    "sideslip_deg": "--sideslip",
    "altitude_m": "--altitude",
    "density_kg_m3": "--density",
    "temperature_K": "--temperature",
}


def add_aircraft_args(p: argparse.ArgumentParser) -> None:
    """``--aircraft NAME|PATH``, ``--mass KG``, ``--cg X,Y,Z``."""
    g = p.add_argument_group("aircraft")
    g.add_argument(
        "--aircraft", default=DEFAULT_AIRCRAFT, metavar="NAME|PATH",
        help=f"built-in aircraft name or path to a .toml definition (default: {DEFAULT_AIRCRAFT}; "
        "see 'rotortrim aircraft list')",
    )
    g.add_argument("--mass", type=number("kg", gt=0), metavar="KG", help="gross mass override [kg]")
    g.add_argument(
        "--cg", type=vector3("m"), metavar="X,Y,Z",
        help="centre-of-gravity override, body axes x fwd, y right, z down [m], e.g. --cg -0.1,0,0.05",
    )


def add_condition_args(p: argparse.ArgumentParser) -> None:
    """The flight condition: speeds, sideslip, altitude, density, temperature."""
    g = p.add_argument_group("flight condition")
    g.add_argument("--speed", type=number("m/s"), default=0.0, metavar="V",
                   help="horizontal airspeed along the flight path [m/s] (default 0: hover)")
    g.add_argument("--lateral-speed", "--lateral", dest="lateral_speed", type=number("m/s"), default=0.0,
                   metavar="VY", help="horizontal airspeed to the right of the flight path [m/s] (default 0; "
                   "--lateral is the old spelling)")
    g.add_argument("--climb", type=number("m/s"), default=0.0, metavar="VZ",
                   help="rate of climb [m/s], negative for descent (default 0)")
    g.add_argument("--sideslip", type=number("deg"), default=0.0, metavar="DEG",
                   help="sideslip, air from the right of the nose positive [deg], within -90..90 (default 0)")
    g.add_argument("--altitude", type=number("m"), default=0.0, metavar="M",
                   help="ISA altitude [m] (default 0)")
    g.add_argument("--density", type=number("kg/m^3"), default=None, metavar="RHO",
                   help="air density override [kg/m^3], in (0, 5) (default: ISA at --altitude)")
    g.add_argument("--temperature", type=number("K"), default=None, metavar="K",
                   help="air temperature override [K], in (100, 400) (default: ISA at --altitude)")


def condition_from_args(args: argparse.Namespace) -> FlightCondition:
    """The :class:`FlightCondition` of the parsed flags; the library's range checks name the flag."""
    try:
        return FlightCondition(
            speed_m_s=args.speed,
            lateral_speed_m_s=args.lateral_speed,
            climb_m_s=args.climb,
            sideslip_deg=args.sideslip,
            altitude_m=args.altitude,
            density_kg_m3=args.density,
            temperature_K=args.temperature,
        )
    except ValueError as exc:
        raise CliError(flagify(str(exc), CONDITION_FLAGS)) from None


def aircraft_from_args(args: argparse.Namespace) -> Aircraft:
    """Load ``--aircraft`` (raises :class:`DefinitionError`) and apply ``--mass`` / ``--cg``."""
    name = str(args.aircraft)
    try:
        ac = load_aircraft(name)
    except DefinitionError as exc:
        text = str(exc)
        raise CliError(f"--aircraft {text}" if text.startswith(name + ":") else f"--aircraft {name}: {text}") from None
    mass = getattr(args, "mass", None)
    cg = getattr(args, "cg", None)
    if mass is not None or cg is not None:
        try:
            ac = with_overrides(ac, mass_kg=mass, cg_m=list(cg) if cg is not None else None)
        except DefinitionError as exc:
            raise CliError(f"--mass/--cg: {exc}") from None
    return ac


def describe_condition(c: FlightCondition) -> str:
    """One line: the flight condition with units."""
    text = (
        f"speed {c.speed_m_s:g} m/s, lateral speed {c.lateral_speed_m_s:g} m/s, climb {c.climb_m_s:g} m/s, "
        f"sideslip {c.sideslip_deg:g} deg, altitude {c.altitude_m:g} m"
    )
    if c.density_kg_m3 is not None:
        text += f", density {c.density_kg_m3:g} kg/m^3"
    if c.temperature_K is not None:
        text += f", temperature {c.temperature_K:g} K"
    return text


# ---------------------------------------------------------------------------------------------- output


def json_text(data: Any) -> str:
    """Strict JSON (non-finite numbers become ``null``), indented."""
    return json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n"


def write_json(data: Any, dest: str) -> None:
    """Write ``data`` as strict JSON to ``dest`` (``-``: standard output)."""
    text = json_text(data)
    if dest == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write(dest, lambda fh: fh.write(text))


def fmt(x: Any, spec: str = ".4g") -> str:
    """A number for a table; ``-`` for None, ``nan``/``inf`` as such."""
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        if isinstance(x, float) and not math.isfinite(x):
            return str(x)
        return format(x, spec)
    return str(x)


def table(headers: Sequence[str], rows: Iterable[Sequence[str]], indent: str = "  ") -> str:
    """A plain-text table: first column left-aligned, the others right-aligned."""
    rows = [list(map(str, r)) for r in rows]
    cols = list(zip(headers, *rows, strict=False)) if rows else [(h,) for h in headers]
    widths = [max(len(c) for c in col) for col in cols]

    def line(cells):
        out = [
            c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return (indent + "  ".join(out)).rstrip()

    return "\n".join([line(headers), *(line(r) for r in rows)])


#: The per-rotor columns of the rotor tables: (output name, header, display scale, format).
ROTOR_COLUMNS = (("thrust", 1.0, ".1f"), ("power", 1e-3, ".2f"), ("torque", 1.0, ".1f"), ("inflow", 1.0, ".3f"),
                 ("beta0", 1.0, ".3f"), ("beta1c", 1.0, ".3f"), ("beta1s", 1.0, ".3f"))
_ROTOR_SIGNALS = {s.name.removeprefix("ROTOR."): s for s in S.ROTOR_OUTPUTS}


def _rotor_header(name: str, scale: float) -> str:
    sig = _ROTOR_SIGNALS[name]
    unit = "kW" if (sig.unit == "W" and scale == 1e-3) else sig.display_unit
    return f"{name} {unit}"


ROTOR_HEADERS = ("rotor", *(_rotor_header(n, k) for n, k, _ in ROTOR_COLUMNS))


def rotor_rows(outputs: dict[str, float]) -> list[list[str]]:
    """One row per rotor of named outputs in display keys (``"main.thrust_N"`` ...), columns
    :data:`ROTOR_HEADERS`."""
    thrust_suffix = "." + _ROTOR_SIGNALS["thrust"].display_key.removeprefix("ROTOR.")
    rotors = [k.removesuffix(thrust_suffix) for k in outputs if k.endswith(thrust_suffix)]
    rows = []
    for r in rotors:
        row = [r]
        for name, scale, spec in ROTOR_COLUMNS:
            v = outputs.get(_ROTOR_SIGNALS[name].display_key.replace("ROTOR", r, 1))
            row.append(fmt(None if v is None else v * scale, spec))
        rows.append(row)
    return rows
