"""Load and validate aircraft definitions (TOML); writing them is :mod:`rotortrim.aircraft.toml_writer`'s.

A definition file becomes a frozen :class:`~rotortrim.aircraft.definition.Aircraft` only after every key has
been checked: unknown keys, missing keys, wrong types (booleans are never numbers), non-finite numbers,
ranges, enumerations, cross-references between tables. Anything wrong raises
:class:`~rotortrim.aircraft.errors.DefinitionError` naming the file, the dotted key, the value and what is
allowed, so that a bad file never reaches numeric code.

Schema (see ``builtin/bell206.toml``)::

    name, description
    [mass]            mass_kg, cg_m, ixx_kgm2, iyy_kgm2, izz_kgm2, ixz_kgm2, ixy_kgm2, iyz_kgm2
    [drivetrain]      rpm, mode, polar_inertia_kgm2, engine_torque_Nm, accessory_power_W
    [[rotor]]         the Rotor fields except ``blades``, plus blade_count
      [rotor.blade]              Blade fields shared by all blades
      [[rotor.blade_override]]   index (0-based) + any Blade field, for dissimilar blades
    [fuselage]        Fuselage fields (optional)
    [[surface]]       Surface fields (optional)
    controls          the pilot controls (optional; the columns of every mixing matrix)
    [trim]            variables, residuals, balances (optional; default the paper's six)
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._checks import as_float, is_real
from rotortrim._tables import REQUIRED, TableReader, key_unit, type_name
from rotortrim.airfoils import AirfoilError, builtin_airfoils, load_airfoil
from rotortrim.limits import SCHEDULE_POINTS

from .definition import (
    COLLECTIVE_CONTROLS,
    DEFAULT_TRIM,
    DRIVETRAIN_MODES,
    FINITE_SPAN_MODELS,
    FUSELAGE_COMPONENT,
    FUSELAGE_MODELS,
    HUB_TYPES,
    INFLOW_MODELS,
    ROTATIONS,
    ROTOR_DRIVES,
    ROTOR_MODELS,
    TIP_LOSS_MODELS,
    WASH_MODELS,
    Aircraft,
    Blade,
    Drivetrain,
    Fuselage,
    MassProperties,
    Rotor,
    Surface,
    TrimSet,
)
from .errors import DefinitionError, format_value
from .toml_format import (
    BLADE_KEYS,
    BUILTIN_PREFIX,
    CONTROL_NAMES,
    DRIVETRAIN_KEYS,
    FUSELAGE_KEYS,
    LAG_BLADE_KEYS,
    MASS_KEYS,
    OVERRIDE_KEYS,
    ROTOR_KEYS,
    SURFACE_KEYS,
    TOP_KEYS,
    TRIM_KEYS,
    TRIM_RESIDUAL_NAMES,
    TRIM_VARIABLE_NAMES,
    builtin_aircraft,
    builtin_dir,
)

__all__ = [
    "builtin_aircraft",
    "inertia_tensor",
    "load_aircraft",
    "load_aircraft_toml",
    "with_overrides",
]

_REQUIRED = REQUIRED

MAX_BLADES = int(limits.DEFINITION["rotor.blade_count"].hi)
_type_name = type_name
_unit = key_unit


def _g(x: float) -> str:
    return f"{x:g}"


# --------------------------------------------------------------------------------------------- reading


class _Ctx:
    """What every check needs: the file name to report and the folder relative airfoil paths start from."""

    def __init__(self, file: str, base_dir: Path) -> None:
        self.file = file
        self.base_dir = base_dir
        self.airfoil_names = tuple(builtin_airfoils())
        self._checked_airfoils: dict[Path, str | None] = {}

    def check_airfoil_file(self, path: Path) -> str | None:
        """Error text if ``path`` is not a readable airfoil table, else None (cached per load)."""
        if path not in self._checked_airfoils:
            try:
                load_airfoil(path)
            except AirfoilError as exc:
                self._checked_airfoils[path] = str(exc)
            except (OSError, ValueError) as exc:  # any reader failure is a bad definition, never a traceback
                self._checked_airfoils[path] = f"{type(exc).__name__}: {exc}"
            else:
                self._checked_airfoils[path] = None
        return self._checked_airfoils[path]


class _Reader(TableReader):
    """One table of a definition (:class:`~rotortrim._tables.TableReader`): errors are
    :class:`DefinitionError`, ranges the rows of :data:`rotortrim.limits.DEFINITION`, airfoils checked."""

    magnitude = limits.DEFINITION_MAGNITUDE

    def __init__(
        self, ctx: _Ctx, data: dict, key_path: str, display_path: str, allowed: tuple[str, ...] | None
    ) -> None:
        self.ctx = ctx
        super().__init__(ctx.file, data, key_path, display_path, allowed)

    def child(self, data: dict, key_path: str, display_path: str, allowed: tuple[str, ...] | None) -> _Reader:
        return _Reader(self.ctx, data, key_path, display_path, allowed)

    def error(self, key: str, display_key: str, value: Any, allowed: Any, problem: str) -> DefinitionError:
        return DefinitionError(self.file, key, value, allowed, problem, display_key=display_key)

    def limit(self, key: str) -> limits.Limit | None:
        """The row of ``key`` in this table in :data:`rotortrim.limits.DEFINITION` (``rotor.tilt_fwd_deg``; a
        blade override's keys are ``rotor.blade.KEY``), ``None`` where it has none."""
        table = re.sub(r"\[\d+\]", "", self.key_path).replace("blade_override", "blade")
        return limits.DEFINITION.get(f"{table}.{key}" if table else key)

    def airfoil(self, key: str, default: Any = _REQUIRED) -> str:
        names = self.ctx.airfoil_names
        allowed = (
            f"a built-in airfoil ({', '.join(names)}) or a path to a .c81 or .csv file "
            "relative to the definition's folder"
        )
        if key not in self.data:
            if default is _REQUIRED:
                self._missing(key, allowed)
            return default
        v = self.string(key)
        if v in names:
            return v
        path = Path(v).expanduser()
        if v.strip() == "" or path.suffix.lower() not in (".c81", ".csv"):
            self.fail(key, v, allowed, f"unknown airfoil; allowed: {allowed}")
        if not path.is_absolute():
            path = self.ctx.base_dir / path
        path = path.resolve()
        if not path.exists():
            self.fail(key, v, allowed, f"airfoil file not found: {path}")
        if not path.is_file():
            kind = "a folder" if path.is_dir() else "not a regular file (a FIFO, device or socket)"
            self.fail(key, v, allowed, f"airfoil path {path} is {kind}; expected a .c81 or .csv file")
        problem = self.ctx.check_airfoil_file(path)
        if problem is not None:
            self.fail(key, v, allowed, f"bad airfoil file: {problem}")
        return str(path)

    def number_or_table(self, key: str, default: Any, n: int, **bounds: Any) -> float | tuple[float, ...]:
        """A number, or (``n`` > 0: a span table is given) a list of ``n`` numbers, each within ``bounds``."""
        if key not in self.data and isinstance(default, tuple):
            if len(default) != n:
                self.fail(key, None, f"a number or a list of {n} numbers (one per span_r point)",
                          f"the base blade's table has {len(default)} values; span_r has {n} points")
            return default
        if n > 0 and isinstance(self.data.get(key), (list, tuple)):
            values = self.number_list(key, min_len=1)
            if len(values) != n:
                self.fail(key, list(values), f"a number or a list of {n} numbers (one per span_r point)",
                          f"has {len(values)} values; span_r has {n} points")
            for j, x in enumerate(values):
                try:
                    _Reader(self.ctx, {key: x}, self.key_path, self.display_path, (key,)).number(key, **bounds)
                except DefinitionError as exc:
                    self.fail(f"{key}[{j}]", x, exc.allowed, f"{exc.problem} (point {j} of the span table)")
            return values
        if isinstance(self.data.get(key), (list, tuple)):
            self.fail(key, self.data[key], "a number (a list needs span_r)",
                      "is a list, but this blade has no span_r: give span_r = [r/R, ...] with one point per value")
        return self.number(key, default, **bounds)

    def airfoil_or_table(self, key: str, default: Any, n: int) -> str | tuple[str, ...]:
        """An airfoil, or (``n`` > 0) a list of ``n`` airfoils, one per span point."""
        v = self.data.get(key)
        if key not in self.data and isinstance(default, tuple):
            if len(default) != n:
                self.fail(key, None, f"an airfoil or a list of {n} airfoils (one per span_r point)",
                          f"the base blade has {len(default)} sections; span_r has {n} points")
            return default
        if isinstance(v, (list, tuple)):
            if n == 0:
                self.fail(key, v, "an airfoil (a list needs span_r)",
                          "is a list, but this blade has no span_r: give span_r = [r/R, ...] with one point per section")
            if len(v) != n:
                self.fail(key, v, f"an airfoil or a list of {n} airfoils (one per span_r point)",
                          f"has {len(v)} sections; span_r has {n} points "
                          + ("(an airfoil section is missing)" if len(v) < n else "(one section per span_r point)"))
            out = []
            for j, a in enumerate(v):
                try:
                    out.append(_Reader(self.ctx, {key: a}, self.key_path, self.display_path, (key,)).airfoil(key))
                except DefinitionError as exc:
                    self.fail(f"{key}[{j}]", a, exc.allowed, f"{exc.problem} (section {j} of the span table)")
            return tuple(out)
        return self.airfoil(key, default)


# --------------------------------------------------------------------------------------------- tables


def _read_mass(r: _Reader) -> MassProperties:
    m = MassProperties(
        mass_kg=r.number("mass_kg", gt=0),
        cg_m=r.vector3("cg_m", (0.0, 0.0, 0.0)),
        ixx_kgm2=r.number("ixx_kgm2", gt=0),
        iyy_kgm2=r.number("iyy_kgm2", gt=0),
        izz_kgm2=r.number("izz_kgm2", gt=0),
        ixz_kgm2=r.number("ixz_kgm2", 0.0),
        ixy_kgm2=r.number("ixy_kgm2", 0.0),
        iyz_kgm2=r.number("iyz_kgm2", 0.0),
    )
    tensor = inertia_tensor(m)
    lam = float(np.linalg.eigvalsh(tensor).min())
    if not lam > 1e-12 * float(np.abs(tensor).max()):
        products = {"ixz_kgm2": m.ixz_kgm2, "ixy_kgm2": m.ixy_kgm2, "iyz_kgm2": m.iyz_kgm2}
        key = max(products, key=lambda k: abs(products[k]))
        rows = ", ".join("[" + ", ".join(_g(x) for x in row) + "]" for row in tensor)
        r.fail(
            key,
            products[key],
            "a positive-definite inertia tensor",
            f"the inertia tensor [[Ixx,-Ixy,-Ixz],[-Ixy,Iyy,-Iyz],[-Ixz,-Iyz,Izz]] = [{rows}] kg m^2 "
            f"is not positive definite (smallest eigenvalue {lam:.6g} kg m^2); "
            "the products of inertia are too large for the moments of inertia",
        )
    _check_principal_moments(r, m, tensor)
    return m


def _check_principal_moments(r: _Reader, m: MassProperties, tensor: np.ndarray) -> None:
    """The principal moments of a body obey the triangle inequality I1 + I2 >= I3: with the principal axes
    x, y, z, I1 + I2 - I3 = int (y^2 + z^2) + (x^2 + z^2) - (x^2 + y^2) dm = 2 int z^2 dm >= 0."""
    lam = np.sort(np.linalg.eigvalsh(tensor))
    if lam[0] + lam[1] >= lam[2] * (1.0 - 1e-9):
        return
    moments = {"ixx_kgm2": m.ixx_kgm2, "iyy_kgm2": m.iyy_kgm2, "izz_kgm2": m.izz_kgm2}
    key = max(moments, key=lambda k: moments[k])
    shown = ", ".join(f"{x:.6g}" for x in lam)
    r.fail(key, moments[key], "principal moments with I1 + I2 >= I3",
           f"the inertia tensor's principal moments ({shown} kg m^2) break the rule I1 + I2 >= I3 "
           f"({lam[0]:.6g} + {lam[1]:.6g} = {lam[0] + lam[1]:.6g} < {lam[2]:.6g}; I1 + I2 - I3 = 2 int z^2 dm "
           "along the third principal axis cannot be negative): no mass distribution has this tensor")


def inertia_tensor(m: MassProperties) -> np.ndarray:
    """The body-axis inertia tensor ``[[Ixx,-Ixy,-Ixz],[-Ixy,Iyy,-Iyz],[-Ixz,-Iyz,Izz]]`` [kg m^2] about the CG.

    Parameters
    ----------
    m : MassProperties
        The moments and products of inertia (``*_kgm2``).

    Returns
    -------
    ndarray, shape (3, 3)
        The symmetric tensor [kg m^2], products of inertia with the minus sign.
    """
    return np.array(
        [
            [m.ixx_kgm2, -m.ixy_kgm2, -m.ixz_kgm2],
            [-m.ixy_kgm2, m.iyy_kgm2, -m.iyz_kgm2],
            [-m.ixz_kgm2, -m.iyz_kgm2, m.izz_kgm2],
        ]
    )


def _read_drivetrain(r: _Reader) -> Drivetrain:
    d = Drivetrain(
        rpm=r.number("rpm", gt=0),
        mode=r.string("mode", "governed", choices=DRIVETRAIN_MODES),
        polar_inertia_kgm2=r.number("polar_inertia_kgm2", 0.0, ge=0),
        engine_torque_Nm=r.number("engine_torque_Nm", 0.0),
        accessory_power_W=r.number("accessory_power_W", 0.0, ge=0),
    )
    if d.mode == "free" and not d.polar_inertia_kgm2 > 0:
        r.fail(
            "polar_inertia_kgm2",
            d.polar_inertia_kgm2,
            "> 0 kg m^2",
            'must be > 0 kg m^2 when mode = "free" (the rotor speed is a state)',
        )
    return d


def _read_blade(r: _Reader, model: str, base: Blade | None) -> Blade:
    def dflt(name: str, quasi_steady_default: Any = _REQUIRED) -> Any:
        if base is not None:
            return getattr(base, name)
        return quasi_steady_default if model == "quasi_steady" else _REQUIRED

    dynamic = model == "dynamic"
    span = r.number_list("span_r", base.span_r if base is not None else (), min_len=0)
    if len(span) == 1:
        r.fail("span_r", list(span), "[] (no span tables) or at least 2 r/R points",
               "needs at least 2 points (or [] for a uniform blade)")
    if span:
        lim = r.limit("span_r")
        assert lim is not None
        for j, x in enumerate(span):
            if not lim.contains(x):
                r.fail("span_r", list(span), f"r/R values from {_g(lim.lo)} to {_g(lim.hi)}, strictly increasing",
                       f"point {j} = {_g(x)} is outside {lim.allowed()} (span_r is r/R)")
            if j > 0 and not x > span[j - 1]:
                r.fail("span_r", list(span), "r/R values from 0 to 1, strictly increasing",
                       f"not increasing in radius: point {j} = {_g(x)} after {_g(span[j - 1])}")
    n = len(span)

    def tab(key: str) -> float:  # a tab key, from the base blade in an override
        return r.number(key, getattr(base, key) if base is not None else 0.0)

    tab_deg = tab("tab_deg")
    tab_start, tab_end = tab("tab_start_r"), tab("tab_end_r")
    tab_e = tab("tab_chord_ratio")
    if tab_deg != 0.0:
        if not tab_end > tab_start:
            r.fail("tab_end_r", tab_end, f"> tab_start_r = {_g(tab_start)}",
                   f"must be > tab_start_r = {_g(tab_start)}: a tab (tab_deg = {_g(tab_deg)}) needs a span, "
                   "tab_start_r < tab_end_r in r/R")
        if not 0.0 < tab_e < 1.0:
            r.fail("tab_chord_ratio", tab_e, "0 < c_tab / c < 1",
                   f"must be > 0 and < 1 for a tab (tab_deg = {_g(tab_deg)}): the tab's share of the chord")
    return Blade(
        chord_m=r.number_or_table("chord_m", dflt("chord_m"), n, gt=0),
        twist_deg=r.number_or_table("twist_deg", dflt("twist_deg"), n),
        airfoil=r.airfoil_or_table("airfoil", dflt("airfoil"), n),
        mass_kg=r.number("mass_kg", dflt("mass_kg", 0.0), ge=0),
        flap_inertia_kgm2=(
            r.number("flap_inertia_kgm2", dflt("flap_inertia_kgm2"), gt=0)
            if dynamic
            else r.number("flap_inertia_kgm2", dflt("flap_inertia_kgm2", 0.0), ge=0)
        ),
        flap_moment_kgm=r.number("flap_moment_kgm", dflt("flap_moment_kgm", 0.0), ge=0),
        pitch_offset_deg=r.number("pitch_offset_deg", base.pitch_offset_deg if base is not None else 0.0),
        span_r=span,
        tab_deg=tab_deg,
        tab_start_r=tab_start,
        tab_end_r=tab_end,
        tab_chord_ratio=tab_e,
        lag_spring_Nm_per_rad=r.number("lag_spring_Nm_per_rad", base.lag_spring_Nm_per_rad if base is not None
                                       else 0.0, ge=0),
        lag_damper_Nms_per_rad=r.number("lag_damper_Nms_per_rad", base.lag_damper_Nms_per_rad if base is not None
                                        else 0.0, ge=0),
        lag_spring_neutral_deg=r.number("lag_spring_neutral_deg", base.lag_spring_neutral_deg if base is not None
                                        else 0.0),
    )


def _read_mixing(r: _Reader, controls: tuple[str, ...]) -> tuple[tuple[tuple[float, ...], ...], tuple[float, ...]]:
    """A rotor's mixing (3 rows of 4, :data:`CONTROL_NAMES` order) and offsets [deg]: the ``mixing`` matrix
    (3 rows of one entry per declared control) or the shorthand ``collective_control`` / ``cyclic``."""
    n = len(controls)
    shape = f"3 rows (collective, lateral_cyclic, longitudinal_cyclic) of {n} numbers (one per control: " \
            f"{', '.join(controls)}), deg per deg"
    offset = r.number_list("mixing_offset_deg", (0.0, 0.0, 0.0), min_len=3)
    if len(offset) != 3:
        r.fail("mixing_offset_deg", list(offset), "3 numbers (collective, lateral_cyclic, longitudinal_cyclic) deg",
               f"has {len(offset)} values; the blade-pitch inputs are 3")
    lim = r.limit("mixing_offset_deg")
    assert lim is not None
    for j, x in enumerate(offset):
        if not lim.contains(x):
            r.fail("mixing_offset_deg", list(offset), f"3 numbers within {lim.allowed()}",
                   f"entry {j} = {_g(x)} deg is outside {lim.allowed()} ({lim.why})")
    if "mixing" in r.data:
        for k in ("collective_control", "cyclic"):
            if k in r.data:
                r.fail(k, r.data[k], "no collective_control or cyclic with mixing",
                       "is the shorthand of the default mixing: give mixing or collective_control/cyclic, not both")
        m = r.data["mixing"]
        if not isinstance(m, (list, tuple)) or len(m) != 3 or not all(isinstance(row, (list, tuple)) for row in m):
            got = f"{len(m)} entries" if isinstance(m, (list, tuple)) else _type_name(m)
            r.fail("mixing", m, shape, f"wrong shape: expected {shape}, got {got}")
        rows = []
        gain = r.limit("mixing")
        assert gain is not None
        for i, row in enumerate(m):
            if len(row) != n:
                r.fail("mixing", m, shape, f"wrong shape: row {i} has {len(row)} entries; the aircraft has {n} "
                       f"controls ({', '.join(controls)})")
            for x in row:
                if not is_real(x) or not gain.contains(as_float(x)):
                    r.fail("mixing", m, f"{shape}, each finite and within {gain.allowed()}",
                           f"row {i} has the entry {format_value(x)} ({gain.why})")
            rows.append({c: float(x) for c, x in zip(controls, row, strict=True)})
    else:
        collective = r.string("collective_control", "collective", choices=COLLECTIVE_CONTROLS)
        cyclic = r.boolean("cyclic", True)
        rows = [{collective: 1.0} if collective != "none" else {},
                {"lateral_cyclic": 1.0} if cyclic else {}, {"longitudinal_cyclic": 1.0} if cyclic else {}]
        for row in rows:
            for c in row:
                if c not in controls:
                    key = "collective_control" if c in ("collective", "pedal") else "cyclic"
                    r.fail(key, r.data.get(key, c), f"a control of the aircraft: {', '.join(controls)}",
                           f"needs the control {c!r}, which the aircraft does not declare in controls")
    full = tuple(tuple(row.get(c, 0.0) for c in CONTROL_NAMES) for row in rows)
    return full, offset


def _read_controls(top: _Reader) -> tuple[str, ...]:
    allowed = CONTROL_NAMES
    v = top.data.get("controls", list(allowed))
    if not isinstance(v, list) or not v or not all(isinstance(c, str) for c in v):
        top.fail("controls", v, f"a list of control names from {', '.join(allowed)}",
                 "wrong type: expected a non-empty list of control names")
    for c in v:
        if c not in allowed:
            close = difflib.get_close_matches(c, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            top.fail("controls", v, allowed, f"unknown control {c!r}{hint}; allowed: {', '.join(allowed)}")
    if len(set(v)) != len(v):
        top.fail("controls", v, "each control once", "a control is listed twice")
    return tuple(v)


def _read_travel(top: _Reader, controls: tuple[str, ...]) -> tuple[tuple[str, float, float], ...]:
    """The ``[control_travel_deg]`` table: ``CONTROL = [lower, upper]`` [deg] for controls of the aircraft, each
    range non-empty and within the trim's bounds on the controls (``control_deg`` of the limits table)."""
    r = top.table("control_travel_deg", controls, required=False)
    if r is None:
        return ()
    bound = limits.INPUTS["control_deg"]
    out = []
    for c in controls:
        if c not in r.data:
            continue
        lo_hi = r.number_list(c, min_len=2)
        allowed = f"[lower, upper] deg with {bound.allowed()} and lower < upper"
        if len(lo_hi) != 2:
            r.fail(c, list(lo_hi), allowed, f"has {len(lo_hi)} values: expected [lower, upper]")
        lo, hi = lo_hi
        if not lo < hi:
            r.fail(c, list(lo_hi), allowed, "is empty: lower must be below upper")
        if not (bound.contains(lo) and bound.contains(hi)):
            r.fail(c, list(lo_hi), allowed, f"reaches beyond the trim's bounds on the controls ({bound.why})")
        out.append((c, lo, hi))
    return tuple(out)


def _names(r: _Reader, key: str, allowed: tuple[str, ...], default: tuple[str, ...]) -> tuple[str, ...]:
    v = r.data.get(key, list(default))
    if not isinstance(v, list) or not v or not all(isinstance(c, str) for c in v):
        r.fail(key, v, f"a list of names from {', '.join(allowed)}", "wrong type: expected a non-empty list of names")
    for c in v:
        if c not in allowed:
            close = difflib.get_close_matches(c, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            r.fail(key, v, allowed, f"unknown name {c!r}{hint}; allowed: {', '.join(allowed)}")
    if len(set(v)) != len(v):
        r.fail(key, v, "each name once", "a name is listed twice")
    return tuple(v)


def _read_trim(top: _Reader, controls: tuple[str, ...], drivetrain: Drivetrain | None = None) -> TrimSet:
    """The ``[trim]`` table: as many trim variables as residuals, each control variable a declared control, the
    rotor speed solved only on a ``free`` ``drivetrain``."""
    r = top.table("trim", TRIM_KEYS, required=False)
    if r is None:
        missing = [c for c in DEFAULT_TRIM.variables if c in CONTROL_NAMES and c not in controls]
        if missing:
            top.fail("trim", None, "a [trim] table",
                     f"missing: the aircraft has no {', '.join(missing)} control, so the paper's six trim variables "
                     "do not apply; declare [trim] variables and residuals")
        return DEFAULT_TRIM
    variables = _names(r, "variables", TRIM_VARIABLE_NAMES, DEFAULT_TRIM.variables)
    residuals = _names(r, "residuals", TRIM_RESIDUAL_NAMES, DEFAULT_TRIM.residuals)
    for v in variables:
        if v in CONTROL_NAMES and v not in controls:
            r.fail("variables", list(variables), f"controls of the aircraft ({', '.join(controls)}), attitudes, "
                   "flight-condition quantities", f"{v!r} is not one of the aircraft's controls")
    if S.ROTOR_SPEED.name in variables and drivetrain is not None and drivetrain.mode != "free":
        r.fail("variables", list(variables), 'no rotor_speed, or drivetrain.mode = "free"',
               f"solves rotor_speed, but drivetrain.mode = {drivetrain.mode!r} holds it at drivetrain.rpm = "
               f"{_g(drivetrain.rpm)}: a rotor cannot be both governed and solved")
    if "omega_dot" in residuals and drivetrain is not None and drivetrain.mode != "free":
        r.fail("residuals", list(residuals), 'no omega_dot, or drivetrain.mode = "free"',
               f"balances omega_dot, but drivetrain.mode = {drivetrain.mode!r} holds the rotor speed: a governed "
               "rotor has no speed balance to drive to zero (the trim would 'converge' on a residual no variable "
               "moves)")
    if len(variables) != len(residuals):
        r.fail("residuals", list(residuals), f"{len(variables)} residuals (one per trim variable)",
               f"{len(residuals)} residuals for {len(variables)} trim variables ({', '.join(variables)}): a trim "
               "needs as many residuals as variables")
    default_balance = dict(zip(DEFAULT_TRIM.variables, DEFAULT_TRIM.balances, strict=True))
    balances = tuple(default_balance.get(v, residuals[j]) for j, v in enumerate(variables))
    if "balances" in r.data:
        balances = _names(r, "balances", residuals, balances)
        if len(balances) != len(variables):
            r.fail("balances", list(balances), f"{len(variables)} residuals (one per trim variable)",
                   f"has {len(balances)} entries for {len(variables)} trim variables")
    return TrimSet(variables, residuals, balances)


def _read_rotor(r: _Reader, controls: tuple[str, ...] = CONTROL_NAMES) -> Rotor:
    """One ``[[rotor]]`` table as a :class:`~rotortrim.aircraft.definition.Rotor`.

    In the order a file's errors are reported: the shaft and hub (:func:`_read_hub`), the disc (:func:`_read_disc`:
    stations, inflow, mixing, blade count, stops), the checks between them (:func:`_check_disc`), the
    undersling, then the blades (:func:`_read_blades`). ``controls`` are the aircraft's pilot controls, the
    columns of the rotor's ``mixing``. The wash keys are read after every rotor's name is known (``_build``).
    """
    hub = _read_hub(r)
    disc, blade_count = _read_disc(r, controls, hub["precone_deg"])
    _check_disc(r, hub, disc, blade_count)
    undersling = _read_undersling(r, hub["hub"], disc["radius_m"])
    lag = _read_lag(r, hub, disc)
    blades = _read_blades(r, hub["model"], blade_count, disc, hub["hinge_offset_m"])
    _check_lag(r, lag, blades, hub["hinge_offset_m"])
    return Rotor(**hub, **disc, blades=blades, undersling_m=undersling, **lag)




def _read_lag(r: _Reader, hub: dict[str, Any], disc: dict[str, Any]) -> dict[str, Any]:
    """``lead_lag`` and ``lag_hinge_offset_m`` [m] as :class:`Rotor` fields: lag needs a dynamic rotor that is not
    teetering, its hinge at or outboard of the flap hinge and inboard of the lifting tip; without ``lead_lag`` no
    lag key may be given (it would do nothing)."""
    lead_lag = r.boolean("lead_lag", False)
    hinge = hub["hinge_offset_m"]
    if not lead_lag:
        if "lag_hinge_offset_m" in r.data:
            r.fail("lag_hinge_offset_m", r.data["lag_hinge_offset_m"], "no lag_hinge_offset_m without lead_lag = true",
                   "has no effect: the blades lag only with lead_lag = true")
        return dict(lead_lag=False, lag_hinge_offset_m=0.0)
    if hub["model"] != "dynamic":
        r.fail("lead_lag", True, f'false with model = "{hub["model"]}"',
               'needs model = "dynamic": the lag angles are states integrated in time, a disc average has none')
    if hub["hub"] == "teetering":
        r.fail("lead_lag", True, 'false with hub = "teetering"',
               'needs hub = "articulated" or "hingeless": a teetering pair has no lag hinges')
    ez = r.number("lag_hinge_offset_m", hinge, ge=0)
    if ez < hinge:
        r.fail("lag_hinge_offset_m", ez, f">= hinge_offset_m = {_g(hinge)} m",
               f"must be at or outboard of the flap hinge (hinge_offset_m = {_g(hinge)} m): the model's blade "
               "flaps, then lags")
    tip = disc["tip_loss_factor"] * disc["radius_m"]
    if not ez < tip:
        r.fail("lag_hinge_offset_m", ez, f"< tip_loss_factor * radius_m = {_g(tip)} m",
               f"must be < tip_loss_factor * radius_m = {_g(tip)} m (a blade outboard of the lag hinge must lift)")
    return dict(lead_lag=True, lag_hinge_offset_m=ez)


def _check_lag(r: _Reader, lag: dict[str, Any], blades: tuple[Blade, ...], hinge: float) -> None:
    """Lag keys of the blades only with ``lead_lag``; with it, every blade's centre of mass outboard of the lag
    hinge (the lag inertia I_z and first moment S_z about it are those of the blade outboard of it)."""
    for k, b in enumerate(blades):
        where = "blade" if k == 0 or b is blades[0] else f"blade {k} (blade_override)"
        if not lag["lead_lag"]:
            for key in LAG_BLADE_KEYS:
                if getattr(b, key) != 0.0:
                    r.fail(f"blade.{key}", getattr(b, key), "0 (or no key) without lead_lag = true",
                           f"of the {where} has no effect: the blades lag only with lead_lag = true")
            continue
        d = lag["lag_hinge_offset_m"] - hinge
        if not b.flap_moment_kgm > d * b.mass_kg or b.mass_kg <= 0.0:
            cg = f"{_g(hinge + b.flap_moment_kgm / b.mass_kg)} m" if b.mass_kg > 0 else "none (mass_kg = 0)"
            r.fail("lag_hinge_offset_m", lag["lag_hinge_offset_m"],
                   f"inboard of the {where}'s centre of mass, hinge_offset_m + flap_moment_kgm / mass_kg = {cg}",
                   f"must lie inboard of the {where}'s centre of mass ({cg} from the shaft): a lagging blade needs "
                   "mass outboard of its lag hinge (mass_kg > 0, flap_moment_kgm > mass_kg * (lag_hinge_offset_m - "
                   "hinge_offset_m))")
        if lag["lag_hinge_offset_m"] == 0.0 and b.lag_spring_Nm_per_rad == 0.0:
            r.fail("blade.lag_spring_Nm_per_rad", 0.0, "> 0 with lag_hinge_offset_m = 0",
                   f"of the {where} must be > 0 with the lag hinge on the shaft (lag_hinge_offset_m = 0): nothing else "
                   "holds the blade against its drag (the lag frequency is e_z S_z / I_z + K / (I_z Omega^2))")


def _read_hub(r: _Reader) -> dict[str, Any]:
    """The rotor's name, shaft (position [m], tilt and cant [deg]), rotation, gearing, hub (hinge offset [m],
    flap spring [N m/rad], precone [deg]), flapping model and drive, as :class:`Rotor` fields."""
    hub: dict[str, Any] = dict(
        name=r.name("name"),
        position_m=r.vector3("position_m"),
        tilt_fwd_deg=r.number("tilt_fwd_deg", 0.0),
        cant_right_deg=r.number("cant_right_deg", 0.0),
        rotation=r.string("rotation", "ccw", choices=ROTATIONS),
        gear_ratio=r.number("gear_ratio", 1.0, gt=0),
        phase_deg=r.number("phase_deg", 0.0),
        hub=r.string("hub", "articulated", choices=HUB_TYPES),
        hinge_offset_m=r.number("hinge_offset_m", 0.0, ge=0),
        flap_spring_Nm_per_rad=r.number("flap_spring_Nm_per_rad", 0.0, ge=0),
        precone_deg=r.number("precone_deg", 0.0),
        model=r.string("model", "dynamic", choices=ROTOR_MODELS),
        drive=r.string("drive", "drivetrain", choices=ROTOR_DRIVES),
        drive_loss_fraction=r.number("drive_loss_fraction", 0.0, ge=0),
        fin_blockage_factor=r.number("fin_blockage_factor", 1.0, gt=0),
        fin_blockage_speed_mps=r.number("fin_blockage_speed_mps", 0.0, ge=0),
    )
    if hub["fin_blockage_factor"] < 1.0 and not hub["fin_blockage_speed_mps"] > 0.0:
        # GenHel's law fades the blockage out by V_B: without V_B it would block at every speed
        r.fail("fin_blockage_speed_mps", hub["fin_blockage_speed_mps"], "> 0 where fin_blockage_factor < 1",
               f"fin_blockage_factor = {_g(hub['fin_blockage_factor'])} needs the airspeed from which the blockage "
               "has gone (GenHel: 30 kt = 15.4 m/s)")
    if hub["drive"] == "engine" and hub["model"] != "quasi_steady":
        # the drivetrain azimuth state is the shaft's, not the engine's: only a disc average needs no azimuth
        r.fail("drive", hub["drive"], '"drivetrain", or model = "quasi_steady"',
               'an engine-driven rotor must be model = "quasi_steady" (its blades\' azimuth is not the drivetrain '
               'state\'s; a disc average needs none)')
    return hub


def _read_disc(r: _Reader, controls: tuple[str, ...], precone: float) -> tuple[dict[str, Any], int]:
    """The disc's sampling (azimuth points, stations), size (radius, root cutout [m]), tip loss, inflow, mixing,
    pitch-flap coupling and swashplate phase [deg] and flap stops [deg] (above and below ``precone`` [deg]), as
    :class:`Rotor` fields; and the blade count."""
    disc: dict[str, Any] = dict(
        azimuth_points=r.integer("azimuth_points", 8),
        radius_m=r.number("radius_m", gt=0),
        root_cutout_m=r.number("root_cutout_m", 0.0, ge=0),
        stations=r.integer("stations", 15),
        tip_loss_factor=r.number("tip_loss_factor", 0.97),
        inflow=r.string("inflow", "uniform", choices=INFLOW_MODELS),
    )
    mixing, offset = _read_mixing(r, controls)
    disc.update(mixing=mixing, mixing_offset_deg=(offset[0], offset[1], offset[2]))
    blade_count = r.integer("blade_count")
    disc["induced_power_factor"] = r.number("induced_power_factor", 1.0)
    if disc["inflow"] == "peters_he":
        disc["inflow_harmonics"] = r.integer("inflow_harmonics", 4)
    elif "inflow_harmonics" in r.data:
        r.fail("inflow_harmonics", r.data["inflow_harmonics"], 'no inflow_harmonics without inflow = "peters_he"',
               f'has no effect with inflow = "{disc["inflow"]}": only the Peters-He inflow has harmonics to choose')
    disc.update(
        tip_loss=r.string("tip_loss", "constant", choices=TIP_LOSS_MODELS),
        delta3_deg=r.number("delta3_deg", 0.0),
        swashplate_phase_deg=r.number("swashplate_phase_deg", 0.0),
        flap_stop_up_deg=r.number("flap_stop_up_deg", 90.0),
        flap_stop_down_deg=r.number("flap_stop_down_deg", -90.0),
        flap_stop_stiffness_ratio=r.number("flap_stop_stiffness_ratio", 10.0, gt=0),
    )
    for key, above in (("flap_stop_up_deg", True), ("flap_stop_down_deg", False)):
        stop = disc[key]
        if not (stop > precone if above else stop < precone):
            where = "above" if above else "below"
            r.fail(key, stop, f"{'>' if above else '<'} precone_deg = {_g(precone)} deg",
                   f"must be {where} the precone (precone_deg = {_g(precone)} deg): the blade would rest on the stop")
    return disc, blade_count


def _check_disc(r: _Reader, hub: dict[str, Any], disc: dict[str, Any], blade_count: int) -> None:
    """The checks between keys of the rotor table: a lifting span outboard of the root cutout and of the
    hinge, and a teetering hub's two blades on a hinge on the shaft."""
    radius, cutout, tip_loss = disc["radius_m"], disc["root_cutout_m"], disc["tip_loss_factor"]
    hinge = hub["hinge_offset_m"]
    if not cutout < radius:
        r.fail("root_cutout_m", cutout, f"< radius_m = {_g(radius)} m", f"must be >= 0 and < radius_m = {_g(radius)} m")
    if not cutout < tip_loss * radius:
        r.fail(
            "root_cutout_m",
            cutout,
            f"< tip_loss_factor * radius_m = {_g(tip_loss * radius)} m",
            f"must be < tip_loss_factor * radius_m = {_g(tip_loss)} * {_g(radius)} = {_g(tip_loss * radius)} m "
            "(no lifting span is left otherwise)",
        )
    if not hinge < tip_loss * radius:
        r.fail(
            "hinge_offset_m",
            hinge,
            f"< tip_loss_factor * radius_m = {_g(tip_loss * radius)} m",
            f"must be >= 0 and < tip_loss_factor * radius_m = {_g(tip_loss * radius)} m (a blade outboard of "
            "the hinge must lift)",
        )
    if hub["hub"] == "teetering":
        if blade_count != 2:
            r.fail("blade_count", blade_count, (2,), 'must be 2 for hub = "teetering"')
        if hinge != 0.0:
            r.fail("hinge_offset_m", hinge, "0 m", 'must be 0 m for hub = "teetering" (teeter hinge on the shaft)')


def _read_blades(
    r: _Reader, model: str, blade_count: int, disc: dict[str, Any], hinge: float = 0.0
) -> tuple[Blade, ...]:
    """The ``blade_count`` blades: ``[rotor.blade]`` for all, each ``[[rotor.blade_override]]`` for its
    ``index``; the span tables of each checked against the disc's root cutout and radius [m], the mass
    properties against the span R - e outboard of the hinge (offset ``hinge`` [m], :func:`_check_blade_mass`)."""
    cutout, radius, azimuth_points = disc["root_cutout_m"], disc["radius_m"], disc["azimuth_points"]
    base = _read_blade(r.table("blade", BLADE_KEYS, required=True), model, None)
    _check_span(r.table("blade", BLADE_KEYS, required=True), base, cutout, radius)
    _check_blade_mass(r.table("blade", BLADE_KEYS, required=True), base, radius - hinge)
    blades = [base] * blade_count
    seen: dict[int, int] = {}
    for j, o in enumerate(r.tables("blade_override", OVERRIDE_KEYS)):
        index = o.integer("index", lo=0, hi=blade_count - 1)
        if index in seen:
            o.fail("index", index, f"0 to {blade_count - 1}, each once",
                   f"duplicate: blade_override[{seen[index]}] already overrides blade {index}")
        seen[index] = j
        blades[index] = _read_blade(o, model, base)
        _check_span(o, blades[index], cutout, radius)
        _check_blade_mass(o, blades[index], radius - hinge)
    if seen and model == "quasi_steady" and azimuth_points % blade_count:
        # the disc average samples blade k % blade_count at azimuth point k: each blade equally often only so
        r.fail("azimuth_points", azimuth_points, f"a multiple of blade_count = {blade_count}",
               f"must be a multiple of blade_count = {blade_count} for a quasi_steady rotor with a "
               "blade_override (its disc average weighs every blade equally only so)")
    return tuple(blades)


UNDERSLING_MAX_R = 0.05  # largest undersling / radius: Johnson's and Bramwell's hubs are ~0.01-0.02 R


def _read_undersling(r: _Reader, hub: str, radius: float) -> float:
    """``undersling_m`` [m]: teetering hubs only, 0 to :data:`UNDERSLING_MAX_R` times ``radius`` [m]."""
    d = r.number("undersling_m", 0.0, ge=0)
    if d != 0.0 and hub != "teetering":
        r.fail("undersling_m", d, '0 unless hub = "teetering"',
               f'must be 0 unless hub = "teetering" (this rotor has hub = "{hub}"): only a teetering rotor\'s '
               "blades hang below a pin")
    if d > UNDERSLING_MAX_R * radius:
        r.fail("undersling_m", d, f"0 to {_g(UNDERSLING_MAX_R)} * radius_m = {_g(UNDERSLING_MAX_R * radius)} m",
               f"must be at most {_g(UNDERSLING_MAX_R)} * radius_m = {_g(UNDERSLING_MAX_R * radius)} m "
               "(the blades' plane a few centimetres below the teeter pin on real hubs)")
    return d


#: Relative slack of the blade mass inequalities: a point mass meets I M = S^2 and a tip mass I = S (R - e)
#: exactly, up to the rounding of the file's decimal numbers.
_MASS_RULE_RTOL = 1e-9


def _check_blade_mass(r: _Reader, b: Blade, length: float) -> None:
    """A blade's mass ``M``, first moment ``S`` and second moment ``I`` about its hinge must be those of some
    mass distribution m(s) >= 0 on the span 0 <= s <= L = R - e outboard of the hinge (``length`` [m]),
    M = int m ds, S = int m s ds, I = int m s^2 ds. Necessary: I M - S^2 = M^2 var(s) >= 0 (Cauchy-Schwarz)
    and L S - I = int m s (L - s) ds >= 0; together S <= M L, the centre of mass S / M on the blade.
    Sufficient: with mu = S / M and var = I / M - mu^2, masses M var / ((L - mu)^2 + var) at L and the rest at
    mu - var / (L - mu) >= 0 have these moments (the truncated Hausdorff moment problem)."""
    big_m, s1, s2 = b.mass_kg, b.flap_moment_kgm, b.flap_inertia_kgm2
    tol = _MASS_RULE_RTOL
    if big_m == 0.0 and (s1 > 0.0 or s2 > 0.0):
        key, value = ("flap_moment_kgm", s1) if s1 > 0.0 else ("flap_inertia_kgm2", s2)
        r.fail(key, value, "0 when mass_kg = 0",
               f"must be 0 for a blade of mass_kg = 0 (S = {_g(s1)} kg m, I = {_g(s2)} kg m^2): moments of a mass "
               "distribution vanish with its mass; give the blade's mass_kg")
    if s1 > big_m * length * (1.0 + tol) + 1e-300:
        cg = f"S / M = {_g(s1 / big_m)} m" if big_m > 0 else "a first moment without mass"
        r.fail("flap_moment_kgm", s1, f"<= mass_kg * (radius_m - hinge_offset_m) = {_g(big_m * length)} kg m",
               f"puts the blade's centre of mass beyond its span: {cg} > R - e = {_g(length)} m (M = "
               f"{_g(big_m)} kg, S = {_g(s1)} kg m); the rule is S <= M (R - e)")
    if s2 * big_m < s1 * s1 * (1.0 - tol):
        smallest = f"{_g(s1 * s1 / big_m)} kg m^2" if big_m > 0 else "none (a blade with S > 0 needs mass)"
        r.fail("flap_inertia_kgm2", s2, f">= flap_moment_kgm^2 / mass_kg = {smallest}",
               f"is below what any mass distribution allows: I M = {_g(s2)} * {_g(big_m)} = {_g(s2 * big_m)} < "
               f"S^2 = {_g(s1)}^2 = {_g(s1 * s1)} (I = {_g(s2)} kg m^2, M = {_g(big_m)} kg, S = {_g(s1)} kg m); "
               f"the rule is I M >= S^2 (Cauchy-Schwarz on int m s ds), the smallest allowed I = S^2 / M = "
               f"{smallest} (all the mass at s = S / M)")
    if s2 > s1 * length * (1.0 + tol) + 1e-300:
        r.fail("flap_inertia_kgm2", s2, f"<= flap_moment_kgm * (radius_m - hinge_offset_m) = {_g(s1 * length)} kg m^2",
               f"puts mass beyond the tip: I = {_g(s2)} kg m^2 > S (R - e) = {_g(s1)} * {_g(length)} = "
               f"{_g(s1 * length)} kg m^2 (S = {_g(s1)} kg m, R - e = {_g(length)} m); the rule is I <= S (R - e) "
               "(int m s (R - e - s) ds >= 0), the largest allowed I = S (R - e) (all the mass at the tip)")


def _check_span(r: _Reader, b: Blade, cutout: float, radius: float) -> None:
    """A blade's span tables must cover its lifting span, from the root cutout to the tip."""
    if not b.span_r:
        return
    if b.span_r[0] > cutout / radius + 1e-12 or b.span_r[-1] < 1.0:
        r.fail("span_r", list(b.span_r),
               f"r/R points covering the blade from root_cutout_m / radius_m = {_g(cutout / radius)} to 1",
               f"must cover the lifting blade: first point <= {_g(cutout / radius)}, last point 1")


def _read_wash(r: _Reader, rotor_names: tuple[str, ...]) -> tuple[str, float, str]:
    wash_rotor = r.string("wash_rotor", "")
    allowed = ("",) + rotor_names
    if wash_rotor not in allowed:
        r.fail(
            "wash_rotor",
            wash_rotor,
            allowed,
            "no such rotor; allowed: " + ", ".join(format_value(a) for a in allowed),
        )
    wash_factor = r.number("wash_factor", 0.0)
    if wash_rotor == "" and wash_factor != 0.0:
        r.fail("wash_factor", wash_factor, "0 when wash_rotor is empty",
               'has no effect with wash_rotor = "": name the rotor whose wash acts here, or set 0')
    wash_model = r.string("wash_model", "cylinder", choices=WASH_MODELS)
    if wash_rotor == "" and wash_model != "cylinder":
        r.fail("wash_model", wash_model, '"cylinder" when wash_rotor is empty',
               'has no effect with wash_rotor = "": name the rotor whose wake acts here, or leave it out')
    return wash_rotor, wash_factor, wash_model


def _read_fuselage(r: _Reader, rotor_names: tuple[str, ...]) -> Fuselage:
    position = r.vector3("position_m")
    model = r.string("model", "drag_area", choices=FUSELAGE_MODELS)
    req = _REQUIRED if model == "drag_area" else 0.0
    fx = r.number("drag_area_x_m2", req, ge=0)
    fy = r.number("drag_area_y_m2", req, ge=0)
    fz = r.number("drag_area_z_m2", req, ge=0)
    vm = r.number("pitch_moment_volume_m3", req)
    vn = r.number("yaw_moment_volume_m3", req)
    wash_rotor, wash_factor, wash_model = _read_wash(r, rotor_names)
    treq = _REQUIRED if model == "coefficients" else ()
    s_ref = r.number("reference_area_m2", 1.0, gt=0)
    l_ref = r.number("reference_length_m", 1.0, gt=0)
    tables: dict[str, tuple[float, ...]] = {}
    for angle, cols, lim in (("alpha_deg", ("cx", "cz", "cm"), 180.0), ("beta_deg", ("cy", "cl", "cn"), 90.0)):
        bps = r.number_list(angle, treq, min_len=2 if model == "coefficients" else 0)
        tables[angle] = bps
        if bps:
            if abs(bps[0] + lim) > 1e-9 or abs(bps[-1] - lim) > 1e-9:
                r.fail(angle, list(bps), f"breakpoints from {_g(-lim)} to {_g(lim)} deg",
                       f"must run from {_g(-lim)} to {_g(lim)} deg (the whole range the angle can take)")
            for j in range(1, len(bps)):
                if not bps[j] > bps[j - 1]:
                    r.fail(angle, list(bps), "strictly increasing breakpoints",
                           f"not increasing: point {j} = {_g(bps[j])} after {_g(bps[j - 1])}")
        for c in cols:
            vals = r.number_list(c, treq, min_len=2 if model == "coefficients" else 0)
            if len(vals) != len(bps):
                r.fail(c, list(vals), f"a list of {len(bps)} numbers (one per {angle} point)",
                       f"has {len(vals)} values; {angle} has {len(bps)} points")
            tables[c] = vals
    hub_f = r.number("hub_drag_area_m2", 0.0, ge=0)
    hub_at = r.vector3("hub_drag_position_m", (0.0, 0.0, 0.0))
    gear_f = r.number("gear_drag_area_m2", 0.0, ge=0)
    gear_at = r.vector3("gear_drag_position_m", (0.0, 0.0, 0.0))
    return Fuselage(position, fx, fy, fz, vm, vn, wash_rotor, wash_factor, model, s_ref, l_ref, **tables,
                    hub_drag_area_m2=hub_f, hub_drag_position_m=hub_at, gear_drag_area_m2=gear_f,
                    gear_drag_position_m=gear_at, wash_model=wash_model)


def _read_surface(r: _Reader, rotor_names: tuple[str, ...], controls: tuple[str, ...] = CONTROL_NAMES) -> Surface:
    name = r.name("name")
    position = r.vector3("position_m")
    area = r.number("area_m2", gt=0)
    span = r.number("span_m", gt=0)
    incidence = r.number("incidence_deg", 0.0)
    dihedral = r.number("dihedral_deg", 0.0)
    airfoil = r.airfoil("airfoil")
    oswald = r.number("oswald_efficiency", 0.8)
    wash_rotor, wash_factor, wash_model = _read_wash(r, rotor_names)
    slope = r.number("lift_slope_per_rad", 0.0)
    finite_span = r.string("finite_span", "lifting_line", choices=FINITE_SPAN_MODELS)
    if finite_span == "none" and slope > 0.0:
        r.fail("finite_span", finite_span, '"lifting_line" or "helmbold" where lift_slope_per_rad is given',
               f"lift_slope_per_rad = {_g(slope)} /rad would scale a table that finite_span = \"none\" takes as the "
               "surface's own coefficients")
    n = len(controls)
    shape = f"a list of {n} numbers (deflection per control: {', '.join(controls)}), deg per deg"
    gains = r.number_list("mixing", (0.0,) * n, min_len=1)
    if len(gains) != n:
        r.fail("mixing", list(gains), shape, f"wrong shape: {len(gains)} entries; the aircraft has {n} controls")
    gain = r.limit("mixing")
    assert gain is not None
    for x in gains:
        if not gain.contains(x):
            r.fail("mixing", list(gains), f"{shape}, each within {gain.allowed()}", f"has the entry {_g(x)} ({gain.why})")
    by_name = dict(zip(controls, gains, strict=True))
    mixing = tuple(by_name.get(c, 0.0) for c in CONTROL_NAMES)
    speeds, cols, table, rate, clamp = _read_schedule(r, controls)
    return Surface(name, position, area, span, incidence, dihedral, airfoil, oswald, wash_rotor, wash_factor, slope,
                   mixing, schedule_speed_mps=speeds, schedule_collective_deg=cols, schedule_incidence_deg=table,
                   schedule_pitch_rate_s=rate, schedule_limits_deg=clamp, wash_model=wash_model,
                   finite_span=finite_span)


def _breakpoints(r: _Reader, key: str, min_len: int) -> tuple[float, ...]:
    """A strictly increasing list of at most ``SCHEDULE_POINTS`` breakpoints within the key's limits."""
    xs = r.number_list(key, (), min_len=0)
    if not xs:
        return xs
    lim = r.limit(key)
    assert lim is not None
    allowed = f"{min_len} to {SCHEDULE_POINTS} values within {lim.allowed()}, strictly increasing"
    if not min_len <= len(xs) <= SCHEDULE_POINTS:
        r.fail(key, list(xs), allowed, f"has {len(xs)} values")
    for j, x in enumerate(xs):
        if not lim.contains(x):
            r.fail(key, list(xs), allowed, f"point {j} = {_g(x)} is outside {lim.allowed()} ({lim.why})")
        if j > 0 and not x > xs[j - 1]:
            r.fail(key, list(xs), allowed, f"not increasing: point {j} = {_g(x)} after {_g(xs[j - 1])}")
    return xs


def _read_schedule(r: _Reader, controls: tuple[str, ...]) -> tuple[Any, ...]:
    """The scheduled incidence of a surface (``schedule_*`` keys, docs/aircraft.md): the speed and collective
    breakpoints, the table (one row per speed point), the pitch-rate gain and the clamp."""
    speeds = _breakpoints(r, "schedule_speed_mps", 2)
    cols = _breakpoints(r, "schedule_collective_deg", 2)
    table = r.number_list("schedule_incidence_deg", (), min_len=0)
    rate = r.number("schedule_pitch_rate_s", 0.0)
    clamp = r.number_list("schedule_limits_deg", (), min_len=0)
    if not speeds:
        for key, value in (("schedule_collective_deg", cols), ("schedule_incidence_deg", table),
                           ("schedule_limits_deg", clamp)):
            if value:
                r.fail(key, list(value), "[] without schedule_speed_mps",
                       "needs schedule_speed_mps (the schedule's airspeed points)")
        if rate != 0.0:
            r.fail("schedule_pitch_rate_s", rate, "0 without schedule_speed_mps",
                   "needs schedule_speed_mps (the schedule's airspeed points)")
        return (), (), (), 0.0, ()
    if cols and "collective" not in controls:
        r.fail("schedule_collective_deg", list(cols), "[] (the aircraft has no collective control)",
               f"the aircraft's controls ({', '.join(controls)}) have no collective")
    n = len(speeds) * max(len(cols), 1)
    shape = (f"{n} numbers: for each of the {len(speeds)} schedule_speed_mps points the values at the "
             f"{len(cols)} schedule_collective_deg points" if cols else
             f"{n} numbers, one per schedule_speed_mps point")
    if len(table) != n:
        r.fail("schedule_incidence_deg", list(table), shape, f"has {len(table)} values")
    lim = r.limit("schedule_incidence_deg")
    assert lim is not None
    for j, x in enumerate(table):
        if not lim.contains(x):
            r.fail("schedule_incidence_deg", list(table), f"{shape}, each within {lim.allowed()}",
                   f"value {j} = {_g(x)} is outside {lim.allowed()} ({lim.why})")
    if clamp:
        clim = r.limit("schedule_limits_deg")
        assert clim is not None
        if len(clamp) != 2 or not clamp[0] < clamp[1] or not all(clim.contains(x) for x in clamp):
            r.fail("schedule_limits_deg", list(clamp), f"[] or [lo, hi] with lo < hi, each within {clim.allowed()}",
                   "is not an increasing pair within the range")
    return speeds, cols, table, rate, clamp


def _build(data: dict, ctx: _Ctx, source: str) -> Aircraft:
    top = _Reader(ctx, data, "", "", TOP_KEYS)
    name = top.string("name")
    if not name.strip():
        top.fail("name", name, "a non-empty string", "must be a non-empty string")
    description = top.string("description", "")
    mass = _read_mass(top.table("mass", MASS_KEYS, required=True))
    drivetrain = _read_drivetrain(top.table("drivetrain", DRIVETRAIN_KEYS, required=True))

    controls = _read_controls(top)
    rotors: list[Rotor] = []
    readers = top.tables("rotor", ROTOR_KEYS, label="name")
    for rr in readers:
        rotor = _read_rotor(rr, controls)
        for i, other in enumerate(rotors):
            if other.name == rotor.name:
                rr.fail("name", rotor.name, "a name not used by another rotor",
                        f"duplicate rotor name: rotor[{i}] is already named {rotor.name!r}")
        if rotor.name == FUSELAGE_COMPONENT:
            rr.fail("name", rotor.name, f"a name other than {FUSELAGE_COMPONENT!r}",
                    f"{FUSELAGE_COMPONENT!r} names the fuselage's outputs ({FUSELAGE_COMPONENT}.fx_N ...): a rotor "
                    "of that name would overwrite them")
        rotors.append(rotor)
    rotor_names = tuple(r.name for r in rotors)
    for i, rr in enumerate(readers):  # a rotor in another's wake (coaxial lower rotor, tandem rear rotor)
        wash_rotor, wash_factor, wash_model = _read_wash(rr, tuple(n for n in rotor_names if n != rotors[i].name))
        if wash_rotor:
            rotors[i] = dataclasses.replace(rotors[i], wash_rotor=wash_rotor, wash_factor=wash_factor,
                                            wash_model=wash_model)

    fr = top.table("fuselage", FUSELAGE_KEYS, required=False)
    fuselage = _read_fuselage(fr, rotor_names) if fr is not None else None

    surfaces: list[Surface] = []
    for sr in top.tables("surface", SURFACE_KEYS, label="name"):
        surface = _read_surface(sr, rotor_names, controls)
        for i, other_surface in enumerate(surfaces):
            if other_surface.name == surface.name:
                sr.fail("name", surface.name, "a name not used by another surface",
                        f"duplicate surface name: surface[{i}] is already named {surface.name!r}")
        # every output is keyed by its component's name (main.fx_N, fin.fx_N, fuselage.fx_N): one name, one
        # component, or one's outputs overwrite another's
        if surface.name in rotor_names or surface.name == FUSELAGE_COMPONENT:
            what = (f"{FUSELAGE_COMPONENT!r} is the fuselage's name" if surface.name == FUSELAGE_COMPONENT
                    else f"the rotor {surface.name!r} already has that name")
            sr.fail("name", surface.name, f"a name not used by a rotor and other than {FUSELAGE_COMPONENT!r}",
                    f"{what}: its outputs ({surface.name}.fx_N ...) and the surface's would overwrite each other")
        surfaces.append(surface)

    _check_blades_in_aircraft(top.table("mass", MASS_KEYS, required=True), mass, tuple(rotors))
    return Aircraft(
        name=name,
        description=description,
        source=source,
        mass=mass,
        drivetrain=drivetrain,
        rotors=tuple(rotors),
        fuselage=fuselage,
        surfaces=tuple(surfaces),
        controls=controls,
        trim=_read_trim(top, controls, drivetrain),
        control_travel_deg=_read_travel(top, controls),
    )


# --------------------------------------------------------------------------------------------- public API


def _rotor_polar_moment(rotor: Rotor) -> float:
    """The least polar moment [kg m^2] the rotor's blades (at the precone, blade 0 at azimuth 0) can have
    about any point: int |rho|^2 dm - |int rho dm|^2 / M over the blades, rho = e e_r + s u from the hub
    centre, so int |rho|^2 dm = e^2 M + 2 e S cos(beta_p) + I per blade (an undersling only adds to it)."""
    beta_p = math.radians(rotor.precone_deg)
    e = rotor.hinge_offset_m
    n = len(rotor.blades)
    total = 0.0
    first = np.zeros(3)
    mass = 0.0
    for k, b in enumerate(rotor.blades):
        psi = 2.0 * math.pi * k / n
        e_r = np.array([-math.cos(psi), math.sin(psi), 0.0])
        total += e * e * b.mass_kg + 2.0 * e * b.flap_moment_kgm * math.cos(beta_p) + b.flap_inertia_kgm2
        first += (e * b.mass_kg + b.flap_moment_kgm * math.cos(beta_p)) * e_r
        first[2] += b.flap_moment_kgm * math.sin(beta_p)
        mass += b.mass_kg
    return total - (float(first @ first) / mass if mass > 0.0 else 0.0)


def _check_blades_in_aircraft(r: _Reader, m: MassProperties, rotors: tuple[Rotor, ...]) -> None:
    """``[mass]`` is the whole aircraft's, blades included: its mass exceeds the blades', and its polar moment
    about the CG, (Ixx + Iyy + Izz) / 2 = int |r - r_cg|^2 dm, is at least the blades' (each rotor's about
    its own centre of mass, :func:`_rotor_polar_moment`)."""
    blades = sum(b.mass_kg for rotor in rotors for b in rotor.blades)
    if not m.mass_kg > blades:
        r.fail("mass_kg", m.mass_kg, f"> the blades' total mass, {_g(blades)} kg",
               f"must exceed the mass of the blades it includes ({_g(blades)} kg over "
               f"{sum(len(x.blades) for x in rotors)} blades): mass_kg is the whole aircraft's, blades included")
    polar = 0.5 * (m.ixx_kgm2 + m.iyy_kgm2 + m.izz_kgm2)
    blade_polar = sum(_rotor_polar_moment(rotor) for rotor in rotors)
    if polar < blade_polar * (1.0 - _MASS_RULE_RTOL):
        r.fail("izz_kgm2", m.izz_kgm2, f"(Ixx + Iyy + Izz) / 2 >= the blades' {_g(blade_polar)} kg m^2",
               f"gives a polar moment about the CG (Ixx + Iyy + Izz) / 2 = {_g(polar)} kg m^2 below the blades' "
               f"own, {_g(blade_polar)} kg m^2 (rotor[k].blade flap_inertia_kgm2 ...): the inertia is the whole "
               "aircraft's, blades included")


def _file_label(source: str) -> str:
    if source.startswith(BUILTIN_PREFIX):
        return source[len(BUILTIN_PREFIX):] + ".toml"
    return source


def load_aircraft_toml(
    text: str, source: str = "<string>", *, base_dir: str | os.PathLike | None = None, file: str | None = None
) -> Aircraft:
    """Parse and validate a definition given as TOML text.

    ``source`` becomes ``Aircraft.source`` (a path or ``builtin:NAME``); ``file`` is the name errors show
    (default: ``NAME.toml`` for a built-in, else ``source``); ``base_dir`` is the folder relative airfoil paths
    start from (default: the folder of ``source``, or the current folder).
    """
    label = file if file is not None else _file_label(source)
    if base_dir is None:
        if source.startswith(BUILTIN_PREFIX):
            base_dir = Path(str(builtin_dir()))
        elif source.startswith("<"):
            base_dir = Path.cwd()
        else:
            base_dir = Path(source).parent
    text = text.removeprefix("\ufeff")  # a UTF-8 byte-order mark (Windows editors) is not content
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        line = int(m.group(1)) if m else None
        raise DefinitionError(label, None, None, "valid TOML", f"TOML syntax error: {exc}", line=line) from None
    except RecursionError:
        raise DefinitionError(label, None, None, "valid TOML",
                              "TOML nested too deeply (arrays or tables within each other beyond Python's "
                              "recursion limit); a definition needs at most two levels") from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits (Python's conversion limit)
        m = re.search(r"^\s*([\w.\"-]+)\s*=\s*[+-]?\d{1000}", text, flags=re.M)
        line = text.count("\n", 0, m.start()) + 1 if m else None
        raise DefinitionError(label, m.group(1) if m else None, None, "a number",
                              f"TOML value cannot be read: {str(exc).split(';')[0]}; numbers of a definition are "
                              f"at most {limits.DEFINITION_MAGNITUDE:g} in size", line=line) from None
    return _build(data, _Ctx(label, Path(base_dir).resolve()), source)


def load_aircraft(name_or_path: str | os.PathLike) -> Aircraft:
    """Load a built-in aircraft by name (see :func:`builtin_aircraft`) or a definition file by path.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A built-in name (``"bell206"``), or a path to a TOML definition (``~`` expanded); relative airfoil
        paths in the file start from the file's folder.

    Returns
    -------
    Aircraft
        The validated definition (SI units, angles in deg where the key says ``_deg``).

    Raises
    ------
    DefinitionError
        When the name is neither built in nor a readable UTF-8 file, or the definition is invalid (the
        message names the file, key, value and what is allowed).
    """
    names = builtin_aircraft()
    if isinstance(name_or_path, str) and name_or_path in names:
        text = builtin_dir().joinpath(f"{name_or_path}.toml").read_text(encoding="utf-8")
        return load_aircraft_toml(text, BUILTIN_PREFIX + name_or_path)
    shown = os.fspath(name_or_path)
    path = Path(shown).expanduser()
    if not path.is_file():
        problem = "not a file" if path.exists() else "no such file"
        raise DefinitionError(
            shown, None, None, tuple(names),
            f"{problem}, and not a built-in aircraft (built-in: {', '.join(names)})",
        )
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise DefinitionError(shown, None, None, "a readable file", f"cannot read: {exc}") from None
    except UnicodeDecodeError as exc:
        raise DefinitionError(shown, None, None, "UTF-8 text", f"not UTF-8 text: {exc}") from None
    return load_aircraft_toml(text, str(path.resolve()), base_dir=path.resolve().parent, file=shown)


def with_overrides(
    ac: Aircraft, mass_kg: float | None = None, cg_m: Any = None
) -> Aircraft:
    """A copy of ``ac`` with a different gross mass and/or centre of gravity (validated like the file).

    Parameters
    ----------
    ac : Aircraft
        The definition to copy.
    mass_kg : float, optional
        Gross mass [kg], > 0. ``None`` keeps ``ac.mass.mass_kg``.
    cg_m : sequence of 3 float, optional
        Centre of gravity [m], body axes from the reference point. ``None`` keeps ``ac.mass.cg_m``.

    Returns
    -------
    Aircraft
        ``ac`` itself when neither is given, else a copy with the new mass properties (inertia unchanged).

    Raises
    ------
    DefinitionError
        For a value the definition file would not accept (it names ``mass_kg`` or ``cg_m`` and the value).
    """
    data: dict[str, Any] = {}
    if mass_kg is not None:
        data["mass_kg"] = mass_kg
    if cg_m is not None:
        data["cg_m"] = cg_m
    if not data:
        return ac
    r = _Reader(_Ctx(_file_label(ac.source), Path.cwd()), data, "mass", "mass (override)", MASS_KEYS)
    changes: dict[str, Any] = {}
    if mass_kg is not None:
        changes["mass_kg"] = r.number("mass_kg", gt=0)
    if cg_m is not None:
        changes["cg_m"] = r.vector3("cg_m")
    mass = dataclasses.replace(ac.mass, **changes)
    _check_blades_in_aircraft(r, mass, ac.rotors)
    return dataclasses.replace(ac, mass=mass)


def without_flap_stops(ac: Aircraft) -> Aircraft:
    """A copy of ``ac`` whose rotors have no flap (teeter) stops (``flap_stop_up_deg`` 90, ``flap_stop_down_deg``
    -90 [deg]: the keys' defaults). A model of the paper's kind, which names no stops (Friedman & Rand 2008), or
    a study of what a rotor would do past its stops; a trim of it is checked against no stop.

    Parameters
    ----------
    ac : Aircraft
        The definition to copy.

    Returns
    -------
    Aircraft
        The copy (``source`` kept, ``name`` with ``_no_stops`` appended so that results say which).
    """
    rotors = tuple(dataclasses.replace(r, flap_stop_up_deg=90.0, flap_stop_down_deg=-90.0) for r in ac.rotors)
    return dataclasses.replace(ac, name=f"{ac.name}_no_stops", rotors=rotors)
