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
import re
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._io import atomic_write
from rotortrim.aircraft import Aircraft, DefinitionError, load_aircraft, with_overrides
from rotortrim.cli import guard
from rotortrim.sim.condition import FlightCondition
from rotortrim.solver.result import to_jsonable

EXIT_OK = 0
EXIT_FAILED = 1  # trim not converged, simulation went non-finite
EXIT_USAGE = 2  # bad flag or value, bad definition, output that cannot be written
EXIT_BEYOND_LIMITS = 3  # trim converged beyond a limit of the aircraft (flap stop, control travel)
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process killed by it

DEFAULT_AIRCRAFT = "bell206"

# argparse (3.11) takes "-1e-3" or "-0.1,0,0" for an option; these are values here (and "-inf", "-nan", so
# that the value's own check names them instead of argparse's "expected one argument").
_NEGATIVE_VALUE = re.compile(r"^-((\d|\.\d)[\d.,eE+\-_]*|(?i:inf|infinity|nan))$")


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
    limit: limits.Limit | None = None,
) -> Callable[[str], float]:
    """An argparse ``type`` for a finite number (``integer``: a whole number) within optional bounds, in
    ``unit``; where ``unit`` has input units (:data:`rotortrim.signals.INPUT_UNITS`: m/s, m, deg, kg) the
    number may carry one (``60kt``, ``1000ft``, ``500fpm``, ``3deg``) and is converted to ``unit``.
    ``limit`` (a row of :mod:`rotortrim.limits`) gives the bounds instead: a flag's range lives there."""
    if limit is not None:
        gt, ge, le = (limit.lo, None, limit.hi) if limit.open_lo else (None, limit.lo, limit.hi)
    units = S.INPUT_UNITS.get(unit) if not integer else None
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
    if units:
        allowed += f"; a unit may follow: {', '.join(units)}"

    def parse(text: str):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            if not units:
                raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}") from None
            try:
                v = S.parse_quantity(text, unit)
            except ValueError as exc:
                raise argparse.ArgumentTypeError(f"invalid value: {exc}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}")
        if (gt is not None and not v > gt) or (ge is not None and not v >= ge) or (le is not None and not v <= le):
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed}")
        return v

    parse.__name__ = "integer" if integer else "number"
    return parse


class Airspeed(float):
    """A speed from the command line [m/s] and the airspeed it is: ``kind`` ``"tas"`` (true, the default),
    ``"cas"`` (calibrated) or ``"eas"`` (equivalent); :func:`condition_from_args` turns it into the true
    airspeed with the condition's atmosphere."""

    kind: str = "tas"

    def __new__(cls, value: float, kind: str = "tas"):
        obj = super().__new__(cls, value)
        obj.kind = kind
        return obj


#: What a speed flag accepts, for its help and its errors.
SPEED_UNITS_HELP = ("m/s; or a unit, any case: " + ", ".join(u for u in S.INPUT_UNITS["m/s"] if u != "m/s")
                    + "; true airspeed unless KCAS or KEAS (60kt CAS, 30 m/s EAS) is written")


def airspeed(**bounds) -> Callable[[str], Airspeed]:
    """An argparse ``type`` for an airspeed: :func:`number` in m/s (``60``, ``60kt``, ``60 KTS``, ``60knots``)
    that may also name the airspeed it is (:data:`rotortrim.signals.AIRSPEED_KINDS`): ``90KCAS``, ``60kt CAS``,
    ``30 m/s EAS``, ``90KTAS``; an :class:`Airspeed`."""
    read = number("m/s", **bounds)

    def parse(text: str):
        rest, kind = S.split_airspeed_kind(text)
        try:
            return Airspeed(read(rest), kind)
        except argparse.ArgumentTypeError as exc:
            message = str(exc)
            if kind != "tas":
                message = message.replace(repr(rest), repr(text))
            raise argparse.ArgumentTypeError(message + "; the airspeed may be named: KCAS, KEAS, KTAS or '60kt CAS'"
                                             ) from None

    parse.__name__ = "airspeed"
    return parse


def true_airspeed(speed: float, condition: FlightCondition, flag: str = "--speed") -> float:
    """The true airspeed [m/s] of ``speed`` (an :class:`Airspeed` names CAS or EAS; a plain number is true
    airspeed) in the air of ``condition`` (:meth:`FlightCondition.air`: ISA at its altitude unless its density
    or temperature is given); a failure (supersonic) names ``flag``."""
    kind = getattr(speed, "kind", "tas")
    if kind == "tas":
        return float(speed)
    from rotortrim.atmosphere import true_airspeed as convert

    rho, temperature, _ = condition.air()
    try:
        return convert(float(speed), kind, rho, temperature)
    except ValueError as exc:
        raise CliError(f"{flag} {float(speed):g} m/s {kind.upper()}: {exc}") from None


def add_units_arg(group, what: str = "the tables") -> None:
    """``--units SYSTEM`` (:data:`rotortrim.signals.UNIT_SYSTEMS`): the unit system of what people read."""
    group.add_argument("--units", choices=tuple(S.UNIT_SYSTEMS), default="si",
                       help=f"unit system of {what}: si (default; angles in deg) or aviation (kt, ft, fpm, lb, "
                       "lbf, hp; with the calibrated and equivalent airspeeds); files and JSON values stay SI")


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


def output_path(*, allow_stdout: bool = False, plot: bool = False) -> Callable[[str], str]:
    """An argparse ``type`` for a file to write, checked before any work is done
    (:func:`rotortrim.cli.guard.output_file_problem`: a file can be created in its folder, an existing one is
    writable, a special file is written into or refused; ``plot``: a figure format matplotlib writes)."""

    def parse(text: str):
        if text == "-":
            if allow_stdout:
                return text
            raise argparse.ArgumentTypeError("invalid value '-': standard output is not allowed here; give a file")
        problem = guard.output_file_problem(text, plot=plot)
        if problem is not None:
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: {problem}")
        return str(Path(text).expanduser())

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
    "turn_rate_deg_s": "--turn-rate",
    "bank_deg": "--bank",
    "flight_path_deg": "--flight-path",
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
    g.add_argument("--speed", type=airspeed(), default=0.0, metavar="V",
                   help=f"horizontal airspeed along the flight path [{SPEED_UNITS_HELP}] (default 0: hover)")
    g.add_argument("--lateral-speed", "--lateral", dest="lateral_speed", type=number("m/s"), default=0.0,
                   metavar="VY", help="horizontal airspeed to the right of the flight path [m/s; kt, km/h, ft/s "
                   "...] (default 0; --lateral is the old spelling)")
    g.add_argument("--climb", type=number("m/s"), default=0.0, metavar="VZ",
                   help="rate of climb [m/s; fpm, ft/min, ft/s ...], negative for descent (default 0)")
    g.add_argument("--sideslip", type=number("deg"), default=0.0, metavar="DEG",
                   help="sideslip, air from the right of the nose positive [deg], within -90..90 (default 0)")
    g.add_argument("--altitude", type=number("m"), default=0.0, metavar="M",
                   help="ISA altitude [m; ft, km] (default 0)")
    g.add_argument("--density", type=number("kg/m^3"), default=None, metavar="RHO",
                   help=f"air density override [kg/m^3], {limits.CONDITION['density_kg_m3'].allowed()} "
                   "(default: ISA at --altitude)")
    g.add_argument("--temperature", type=number("K"), default=None, metavar="K",
                   help=f"air temperature override [K], {limits.CONDITION['temperature_K'].allowed()} "
                   "(default: ISA at --altitude)")
    add_manoeuvre_args(p)


def add_manoeuvre_args(p: argparse.ArgumentParser) -> None:
    """Steady manoeuvres: ``--turn-rate DEG_S`` or ``--bank DEG``, and ``--flight-path DEG``."""
    g = p.add_argument_group("steady manoeuvre")
    turn = g.add_mutually_exclusive_group()
    turn.add_argument("--turn-rate", dest="turn_rate", type=number("deg/s"), default=None, metavar="DEG_S",
                      help="steady turn rate about the vertical [deg/s], right turn positive, within -180..180; "
                      "the turn's body rates are held, the roll attitude is trimmed (coordinated at zero "
                      "--sideslip)")
    turn.add_argument("--bank", type=number("deg"), default=None, metavar="DEG",
                      help="coordinated turn at this bank angle [deg], within -89..89: turn rate g tan(bank) / V "
                      "(needs --speed > 0); the roll attitude is still trimmed")
    g.add_argument("--flight-path", dest="flight_path", type=number("deg"), default=None, metavar="DEG",
                   help="flight-path angle above the horizontal [deg], within -89..89, instead of --climb: "
                   "climb rate V tan(angle) (needs --speed > 0)")


def condition_from_args(args: argparse.Namespace) -> FlightCondition:
    """The :class:`FlightCondition` of the parsed flags; the library's range checks name the flag. A
    ``--speed`` in CAS or EAS becomes the true airspeed of the condition's air (:func:`true_airspeed`)."""
    speed = args.speed
    if getattr(speed, "kind", "tas") != "tas":
        try:
            air = FlightCondition(altitude_m=args.altitude, density_kg_m3=args.density, temperature_K=args.temperature)
        except ValueError as exc:
            raise CliError(flagify(str(exc), CONDITION_FLAGS)) from None
        speed = true_airspeed(speed, air)
    try:
        return FlightCondition(
            speed_m_s=speed,
            lateral_speed_m_s=args.lateral_speed,
            climb_m_s=args.climb,
            sideslip_deg=args.sideslip,
            altitude_m=args.altitude,
            density_kg_m3=args.density,
            temperature_K=args.temperature,
            turn_rate_deg_s=getattr(args, "turn_rate", None),
            bank_deg=getattr(args, "bank", None),
            flight_path_deg=getattr(args, "flight_path", None),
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
            flag, value = ("--mass", f"{mass:g}") if str(exc.key).endswith("mass_kg") else ("--cg", ",".join(
                f"{v:g}" for v in cg or ()))
            raise CliError(f"{flag} {value}: {exc.problem}") from None
    return ac


def describe_condition(c: FlightCondition, units: str = "si") -> str:
    """One line: the flight condition with units (``units``: a unit system of
    :data:`rotortrim.signals.UNIT_SYSTEMS`; ``aviation`` also gives the calibrated and equivalent airspeeds)."""
    if units != "si":
        return _describe_condition_in(c, units)
    text = (
        f"speed {c.speed_m_s:g} m/s, lateral speed {c.lateral_speed_m_s:g} m/s, climb {c.climb_m_s:g} m/s, "
        f"sideslip {c.sideslip_deg:g} deg, altitude {c.altitude_m:g} m"
    )
    if c.density_kg_m3 is not None:
        text += f", density {c.density_kg_m3:g} kg/m^3"
    if c.temperature_K is not None:
        text += f", temperature {c.temperature_K:g} K"
    if c.is_manoeuvre:
        text += (f"; turn rate {math.degrees(c.turn_rate_rad_s):.4g} deg/s"
                 + (f" (bank {c.bank_deg:g} deg)" if c.bank_deg is not None else "")
                 + f", load factor {c.load_factor:.4g}, climb {c.climb_rate_m_s:.4g} m/s"
                 + (f" (flight path {c.flight_path_deg:g} deg)" if c.flight_path_deg is not None else ""))
    return text


def _describe_condition_in(c: FlightCondition, units: str) -> str:
    values = condition_in_units(c, units)
    unit = values.pop("units")

    def q(key: str, spec: str = ".4g") -> str:
        return f"{format(values[key], spec)} {unit[key]}"

    text = (f"speed {q('speed')} TAS ({q('cas')} CAS, {q('eas')} EAS), lateral speed {q('lateral_speed')}, "
            f"climb {q('climb', '.0f')}, sideslip {c.sideslip_deg:g} deg, altitude {q('altitude', '.0f')}")
    if c.density_kg_m3 is not None:
        text += f", density {c.density_kg_m3:g} kg/m^3"
    if c.temperature_K is not None:
        text += f", temperature {c.temperature_K:g} K"
    if c.is_manoeuvre:
        text += (f"; turn rate {math.degrees(c.turn_rate_rad_s):.4g} deg/s, load factor {c.load_factor:.4g}, "
                 f"climb {q('climb_rate', '.0f')}")
    return text


def condition_in_units(c: FlightCondition, units: str) -> dict[str, Any]:
    """The condition's speeds and altitude in the unit system ``units``, with its calibrated and equivalent
    airspeeds (``cas``, ``eas``: :func:`rotortrim.atmosphere.airspeeds` of the airspeed along the flight path)
    and ``units`` (name -> unit): ``{"speed": 60.0, "cas": ..., "climb": 500.0, ..., "units": {"speed": "kt",
    ...}}``."""
    from rotortrim.atmosphere import airspeeds

    rho, temperature, _ = c.air()
    si = {"speed": c.speed_m_s, "lateral_speed": c.lateral_speed_m_s, "climb": c.climb_m_s,
          "climb_rate": c.climb_rate_m_s, "altitude": c.altitude_m}
    try:
        si |= airspeeds(c.speed_m_s, rho, temperature)
    except ValueError:  # supersonic: no pitot reading of ours
        si |= {"cas": math.nan, "eas": math.nan}
    out: dict[str, Any] = {}
    unit: dict[str, str] = {}
    for name, v in si.items():
        shown, factor = S.unit_in(units, "m" if name == "altitude" else "m/s", name)
        out[name], unit[name] = v * factor, shown
    out["units"] = unit
    return out


def companions(data: dict, units: str) -> dict:
    """The companion block of a result's JSON in the unit system ``units`` (``"aviation"``): the condition's
    speeds and altitude (:func:`condition_in_units`, keys with their unit: ``speed_kt``, ``cas_kt``,
    ``climb_fpm``, ``altitude_ft``) and every output whose unit the system changes (``main.thrust_lbf``,
    ``main.power_hp``), with a ``units`` table. The SI values stay where they are; ``{}`` for ``si``."""
    if units == "si":
        return {}
    cond = FlightCondition(**{k: data["condition"][k] for k in FlightCondition.fields()})
    values = condition_in_units(cond, units)
    unit = values.pop("units")
    block: dict[str, Any] = {"system": units, "condition": {}, "outputs": {}, "units": {}}
    for name, v in values.items():
        key = f"{name}_{S.companion_suffix(unit[name])}"
        block["condition"][key], block["units"][key] = v, unit[name]
    si_units = data.get("units", {})
    for key, v in (data.get("outputs") or {}).items():
        u = si_units.get(key, "")
        name = key.removesuffix("_" + S.unit_suffix(u)) if S.unit_suffix(u) else key
        shown, factor = S.unit_in(units, u, name)
        if shown != S.DISPLAY_UNITS.get(u, (u, 1.0))[0] and isinstance(v, (int, float)):
            k2 = f"{name}_{S.companion_suffix(shown)}"
            block["outputs"][k2], block["units"][k2] = v * factor, shown
    return block


# ---------------------------------------------------------------------------------------------- output


def json_text(data: Any) -> str:
    """Strict JSON (non-finite numbers become ``null``), indented."""
    return json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n"


def write_json(data: Any, dest: str, flag: str = "--json") -> None:
    """Write ``data`` as strict JSON to ``dest`` (``-``: standard output); a failure names ``flag``."""
    text = json_text(data)
    if dest == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        with guard.writing(flag, dest):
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


#: The per-rotor columns of the rotor tables: (output name, SI display scale, format).
ROTOR_COLUMNS = (("thrust", 1.0, ".1f"), ("power", 1e-3, ".2f"), ("torque", 1.0, ".1f"), ("inflow", 1.0, ".3f"),
                 ("beta0", 1.0, ".3f"), ("beta1c", 1.0, ".3f"), ("beta1s", 1.0, ".3f"))
_ROTOR_SIGNALS = {s.name.removeprefix("ROTOR."): s for s in S.ROTOR_OUTPUTS}


def _rotor_column(name: str, scale: float, units: str) -> tuple[str, float]:
    """The header unit of a rotor column and the factor from the JSON's display value (deg for angles)."""
    sig = _ROTOR_SIGNALS[name]
    shown, factor = S.unit_in(units, sig.unit, name)
    if units == "si" or shown == sig.display_unit:
        return ("kW" if (sig.unit == "W" and scale == 1e-3) else sig.display_unit), scale
    return shown, factor


def rotor_headers(units: str = "si") -> tuple[str, ...]:
    """The headers of :func:`rotor_rows` in the unit system ``units``."""
    return ("rotor", *(f"{n} {_rotor_column(n, k, units)[0]}" for n, k, _ in ROTOR_COLUMNS))


ROTOR_HEADERS = rotor_headers()


def rotor_rows(outputs: dict[str, float], units: str = "si") -> list[list[str]]:
    """One row per rotor of named outputs in display keys (``"main.thrust_N"`` ...), columns
    :func:`rotor_headers` (``units``: a unit system of :data:`rotortrim.signals.UNIT_SYSTEMS`)."""
    thrust_suffix = "." + _ROTOR_SIGNALS["thrust"].display_key.removeprefix("ROTOR.")
    rotors = [k.removesuffix(thrust_suffix) for k in outputs if k.endswith(thrust_suffix)]
    rows = []
    for r in rotors:
        row = [r]
        for name, scale, spec in ROTOR_COLUMNS:
            v = outputs.get(_ROTOR_SIGNALS[name].display_key.replace("ROTOR", r, 1))
            factor = _rotor_column(name, scale, units)[1]
            row.append(fmt(None if v is None else v * factor, spec))
        rows.append(row)
    return rows
