"""The mapping file: which of a foreign model's inputs are trim variables, which outputs are residuals.

A mapping is a small TOML file (see docs/adapters.md and ``adapters/data/ah1s.toml``)::

    [model]
    kind = "jsbsim"                 # or "fmu"
    aircraft = "ah1s"               # jsbsim: aircraft name; fmu: path = "model.fmu" (relative to this file)

    [timing]
    settle_s = 60.0                 # hold-mode run before averaging [s]
    average_revolutions = 10        # average over this many whole rotor revolutions
    rotor_speed = "propulsion/engine/rotor-rpm"   # property / variable of the rotor speed ...
    rotor_speed_unit = "rpm"                      # ... in "rpm" or "rad/s"; or a fixed period_s = 0.185

    [set]                           # fixed values applied before every run
    "fcs/rpm-governor-active-norm" = 1.0

    [[variables]]                   # one per trim variable, in the order of the solver's x
    name = "collective"
    property = "fcs/manual/collective-trim-cmd-norm"   # fmu: variable = "..."
    unit = ""                       # unit of the property's value (the solver works in it)
    lower = -1.0                    # range: required
    upper = 1.0
    perturbation = 1e-3             # finite-difference step [unit]
    max_step = 0.1                  # limiter [unit per iteration]

    [[residuals]]                   # jsbsim: default the six body accelerations in SI
    name = "udot"
    property = "accelerations/udot-ft_sec2"
    unit = "m/s^2"                  # SI unit of the residual
    factor = 0.3048                 # SI value = factor * model value

Every problem in the file is reported as a :class:`MappingError` (a ``ValueError``) naming the file, the
entry and what is allowed; unknown keys are errors (a typo must not be ignored silently). Whether the named
properties or variables exist is checked by the adapter against the loaded model (:class:`ModelError`).
This module needs nothing but the standard library.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from rotortrim import limits
from rotortrim._tables import REQUIRED, TableReader, table_message
from rotortrim.signals import UNIT_SUFFIX
from rotortrim.solver import Residual, Variable
from rotortrim.solver.verdict import Verdict, range_verdict

__all__ = [
    "AdapterUnavailable",
    "Mapping",
    "MappingError",
    "ModelError",
    "ResidualMap",
    "Timing",
    "VariableMap",
    "builtin_mapping_path",
    "load_mapping",
    "parse_mapping",
]

KINDS = ("jsbsim", "fmu")
EXTRAPOLATIONS = ("none", "aitken")
ROTOR_SPEED_UNITS = {"rpm": 2.0 * math.pi / 60.0, "rad/s": 1.0, "Hz": 2.0 * math.pi}
ATTITUDES = ("theta", "phi")


class MappingError(ValueError):
    """A mapping file (or dict) that is malformed: the message names the file, the entry and the problem."""


class ModelError(ValueError):
    """A model that cannot be used as mapped: it does not load, or it lacks a mapped property/variable, or
    it is of a kind the adapter does not support (an FMU that is model-exchange only, FMI 1.0 or 3.0)."""


class AdapterUnavailable(ImportError):
    """The optional package an adapter needs is not installed; the message names the extra to install."""


@dataclass(frozen=True)
class VariableMap:
    """One trim variable of a foreign model.

    Attributes
    ----------
    name : str
        Name in results (``"collective"``).
    target : str
        The model's property or variable the value is written to; empty for an ``attitude`` variable.
    attitude : str
        ``"theta"`` or ``"phi"`` (pitch or roll attitude of the held body, in rad) where the variable is an
        attitude: JSBSim sets it as an initial condition; for an FMU it is also written to ``target`` and
        used for the body velocities of ``[hold.states]``. Else ``""``.
    unit : str
        Unit of the value (the model's own for a property; rad for an attitude).
    lower, upper : float
        Range [unit]; required and finite.
    scale, perturbation, max_step : float
        As :class:`rotortrim.solver.Variable` [unit].
    initial : float
        Starting value [unit] (default: 0 moved into the range).
    """

    name: str
    target: str
    attitude: str
    unit: str
    lower: float
    upper: float
    scale: float
    perturbation: float
    max_step: float
    initial: float

    def to_variable(self) -> Variable:
        """The solver's :class:`~rotortrim.solver.Variable` for this entry."""
        return Variable(self.name, self.unit, scale=self.scale, perturbation=self.perturbation,
                        max_step=self.max_step, lower=self.lower, upper=self.upper)


@dataclass(frozen=True)
class ResidualMap:
    """One residual of a foreign model: ``SI value = factor * model value``.

    Attributes
    ----------
    name : str
        Name in results (``"udot"``).
    source : str
        The model's property or output variable that is averaged.
    unit : str
        SI unit of the residual (``"m/s^2"``, ``"rad/s^2"``).
    factor : float
        Conversion from the model's unit to ``unit`` (0.3048 for ft/s^2 to m/s^2).
    scale : float
        Typical magnitude [unit] (:class:`rotortrim.solver.Residual`).
    """

    name: str
    source: str
    unit: str
    factor: float
    scale: float

    def to_residual(self) -> Residual:
        """The solver's :class:`~rotortrim.solver.Residual` for this entry."""
        return Residual(self.name, self.unit, scale=self.scale)


@dataclass(frozen=True)
class Timing:
    """How one hold-mode run is made: step, settling, averaging over whole rotor revolutions.

    Attributes
    ----------
    dt_s : float or None
        Integration / communication step [s]; ``None``: the model's own (JSBSim) or required (FMU).
    settle_s : float
        Hold-mode run before the averaging window [s].
    average_revolutions : int
        Length of the averaging window, in whole rotor revolutions.
    period_s : float or None
        Fixed revolution period [s] (a model without rotor speed output, or a non-rotor model: the window
        is ``average_revolutions * period_s``).
    rotor_speed : str
        Property or output variable of the rotor speed; the period is measured from it at the end of the
        settling (used when ``period_s`` is not given).
    rotor_speed_unit : str
        ``"rpm"``, ``"rad/s"`` or ``"Hz"``.
    extrapolate : str
        ``"none"``: the residual is the average over the last window. ``"aitken"``: windows ending at
        ``settle_s - 2 spacing``, ``settle_s - spacing`` and ``settle_s`` give the limit of a slowly decaying
        single mode (a governor's integrator, say) by vector Aitken extrapolation, where the three windows
        show a geometric decay with ratio in (0, 0.95); otherwise the last window.
    extrapolate_spacing_s : float
        Spacing of the three windows [s] (``"aitken"`` only).
    timeout_s : float
        Wall-clock limit of one run [s]; a run past it raises (the trim ends with status ``error``).
    """

    dt_s: float | None = None
    settle_s: float = 10.0
    average_revolutions: int = 5
    period_s: float | None = None
    rotor_speed: str = ""
    rotor_speed_unit: str = "rpm"
    extrapolate: str = "none"
    extrapolate_spacing_s: float = 0.0
    timeout_s: float = 120.0


@dataclass(frozen=True)
class Mapping:
    """A parsed mapping file (see the module docstring).

    Attributes
    ----------
    kind : str
        ``"jsbsim"`` or ``"fmu"``.
    name : str
        Model name for reports.
    model : dict
        Kind-specific settings: ``aircraft``, ``root`` (jsbsim); ``path`` (fmu, absolute).
    variables : tuple of VariableMap
    residuals : tuple of ResidualMap
    timing : Timing
    set_values : dict
        ``{property or variable: value}`` applied before every run.
    hold : dict
        FMU: ``switch`` (the FMU's own hold switch) and ``value``; ``states`` (``{quantity: variable}``) the
        inputs that hold the body states, set from the flight condition.
    condition : dict
        FMU: ``{flight-condition field: variable}`` (``speed_m_s``, ``climb_m_s``, ``altitude_m`` ...).
    outputs : tuple of str
        Further properties / output variables reported (averaged over the last window) with each run.
    source : str
        Where the mapping came from (file path or ``"<dict>"``).
    """

    kind: str
    name: str
    model: dict
    variables: tuple[VariableMap, ...]
    residuals: tuple[ResidualMap, ...]
    timing: Timing
    set_values: dict = field(default_factory=dict)
    hold: dict = field(default_factory=dict)
    condition: dict = field(default_factory=dict)
    outputs: tuple[str, ...] = ()
    source: str = "<dict>"

    @property
    def variable_names(self) -> tuple[str, ...]:
        """Names of the trim variables, in order."""
        return tuple(v.name for v in self.variables)

    def initial_guess(self) -> list[float]:
        """Starting point [each variable's unit]."""
        return [v.initial for v in self.variables]

    def verdict(self, x) -> Verdict:
        """The physical verdict on a trim ``x`` of the model (the variables, their units): each variable against
        the range this mapping gives it, an end of which is the end of its travel
        (:func:`rotortrim.solver.verdict.range_verdict`)."""
        v = self.variables
        return range_verdict([e.name for e in v], [e.unit for e in v], [float(a) for a in x], [e.lower for e in v],
                             [e.upper for e in v])


# ----------------------------------------------------------------------------------------- parsing helpers

_TOP_KEYS = ("model", "timing", "set", "variables", "residuals", "hold", "condition", "name", "outputs")
_MODEL_KEYS = {"jsbsim": ("kind", "aircraft", "root"), "fmu": ("kind", "path")}
_VAR_KEYS = ("name", "property", "variable", "attitude", "unit", "lower", "upper", "scale", "perturbation",
             "max_step", "initial")
_RES_KEYS = ("name", "property", "variable", "unit", "factor", "scale")
_TIMING_KEYS = ("dt_s", "settle_s", "average_revolutions", "period_s", "rotor_speed", "rotor_speed_unit",
                "extrapolate", "extrapolate_spacing_s", "timeout_s")
_HOLD_KEYS = ("switch", "value", "states")
_CONDITION_FIELDS = ("speed_m_s", "lateral_speed_m_s", "climb_m_s", "sideslip_deg", "altitude_m")


class _Reader(TableReader):
    """One table of a mapping (:class:`~rotortrim._tables.TableReader`, the walker the definition loader uses
    too): errors are :class:`MappingError`, ranges the ``timing.*`` rows of :data:`rotortrim.limits.INPUTS`."""

    def error(self, key: str, display_key: str, value: Any, allowed: Any, problem: str) -> MappingError:
        return MappingError(table_message(self.file, display_key, value, problem))

    def limit(self, key: str) -> limits.Limit | None:
        return limits.INPUTS.get(f"{self.key_path}.{key}") if self.key_path == "timing" else None

    def text(self, key: str, default: Any = REQUIRED) -> str:
        """A non-blank string, stripped (a default as given)."""
        if key not in self.data and default is not REQUIRED:
            return default
        return self.string(key, nonempty=True).strip()

    def sub(self, key: str, allowed: tuple[str, ...] | None) -> _Reader:
        """The sub-table ``[key]``, empty where absent."""
        found = self.table(key, allowed, required=False)
        return found if found is not None else self.child({}, *self.keys(key), allowed)


def _target(entry: _Reader, kind: str, *, optional: bool = False) -> str:
    """The model's property (jsbsim) or variable (fmu) an entry names."""
    key = "property" if kind == "jsbsim" else "variable"
    other = "variable" if kind == "jsbsim" else "property"
    if other in entry.data:
        entry.fail(other, entry.data[other], f"'{key}'", f"a {kind} mapping names a '{key}', not a '{other}'")
    if key not in entry.data and optional:
        return ""
    if key not in entry.data:
        entry.fail(key, None, "a string", f"missing required key (the model's {key} to use)")
    return entry.text(key)


def _variable(v: _Reader, kind: str) -> VariableMap:
    """One ``[[variables]]`` entry."""
    name = v.text("name")
    attitude = v.string("attitude", "", choices=ATTITUDES)
    if attitude and kind == "jsbsim":  # an initial condition the adapter sets
        if "property" in v.data:
            v.fail("property", v.data["property"], "'attitude' or 'property'", "give 'attitude' or 'property', not both")
        target = ""
    else:  # an FMU's attitude variable is also used to resolve the body velocities held
        target = _target(v, kind)
    unit = v.string("unit", "rad" if attitude else "")
    if attitude and unit != "rad":
        v.fail("unit", unit, "'rad'", "an attitude is in 'rad'")
    for key in ("lower", "upper"):
        if key not in v.data:
            v.fail(key, None, "a number", "missing required key: every trim variable needs a range (lower and upper, "
                   "in its unit)")
    lower, upper = v.number("lower"), v.number("upper")
    if not lower < upper:
        v.fail("upper", upper, f"> lower = {lower:g}", f"range [{lower:g}, {upper:g}] is empty; need lower < upper")
    width = upper - lower
    scale = v.number("scale", width / 4.0, gt=0)
    perturbation = v.number("perturbation", 1e-4 * width, gt=0)
    if perturbation >= width / 2.0:
        v.fail("perturbation", perturbation, f"< {width / 2.0:g}", f"must be below half the range ({width / 2.0:g})")
    max_step = v.number("max_step", math.inf, gt=0, allow_inf=True)
    initial = v.number("initial", min(max(0.0, lower), upper))
    if not lower <= initial <= upper:
        v.fail("initial", initial, f"{lower:g}..{upper:g}", f"outside the range [{lower:g}, {upper:g}]")
    return VariableMap(name, target, attitude, unit, lower, upper, scale, perturbation, max_step, initial)


def _residual(r: _Reader, kind: str) -> ResidualMap:
    """One ``[[residuals]]`` entry."""
    name = r.text("name")
    source = _target(r, kind)
    unit = r.string("unit", "", choices=UNIT_SUFFIX)  # an SI unit of rotortrim.signals
    factor = r.number("factor", 1.0)
    if factor == 0.0:
        r.fail("factor", factor, "a number other than 0", "must not be 0")
    return ResidualMap(name, source, unit, factor, r.number("scale", 1.0, gt=0))


def _check_steps(timing: Timing, src: str) -> None:
    """A run of more model steps than ``limits.INPUTS['mapping_run_steps']`` is refused (where the step is
    given: the settling, and the averaging window where the period is fixed)."""
    if timing.dt_s is None:
        return
    window = timing.average_revolutions * timing.period_s if timing.period_s is not None else 0.0
    steps = (timing.settle_s + window) / timing.dt_s
    lim = limits.INPUTS["mapping_run_steps"]
    if not lim.contains(steps):
        raise MappingError(f"{src}: timing: (settle_s {timing.settle_s:g} s + averaging window {window:g} s) / "
                           f"dt_s {timing.dt_s:g} s = {steps:.4g} steps a run: {lim.problem(steps)}")


def _timing(t: _Reader) -> Timing:
    """The ``[timing]`` table (each range a ``timing.*`` row of :data:`rotortrim.limits.INPUTS`)."""
    src = t.file
    kw: dict[str, Any] = {}
    for key in ("dt_s", "settle_s", "period_s", "extrapolate_spacing_s", "timeout_s"):
        if key in t.data:  # > 0, but a settling of none (>= 0)
            kw[key] = t.number(key, ge=0.0) if key == "settle_s" else t.number(key, gt=0.0)
    if "average_revolutions" in t.data:
        n = kw["average_revolutions"] = t.integer("average_revolutions", lo=1)
        t.physical("average_revolutions", n, n)
    for key, choices in (("rotor_speed_unit", tuple(ROTOR_SPEED_UNITS)), ("extrapolate", EXTRAPOLATIONS)):
        if key in t.data:
            kw[key] = t.string(key, choices=choices)
    if "rotor_speed" in t.data:
        kw["rotor_speed"] = t.text("rotor_speed")
    timing = Timing(**kw)
    _check_steps(timing, src)
    if timing.period_s is None and not timing.rotor_speed:
        raise MappingError(f"{src}: timing: give the revolution period (period_s) or the rotor speed to "
                           "measure it from (rotor_speed)")
    if timing.extrapolate == "aitken":
        spacing = timing.extrapolate_spacing_s or timing.settle_s / 3.0
        if not spacing > 0 or 2.0 * spacing >= timing.settle_s:
            raise MappingError(f"{src}: timing: extrapolate = 'aitken' needs settle_s > 2 * "
                               f"extrapolate_spacing_s (got settle_s {timing.settle_s:g}, spacing {spacing:g})")
        timing = Timing(**{**timing.__dict__, "extrapolate_spacing_s": spacing})
    return timing


def _scalar_table(t: _Reader) -> dict[str, float | bool]:
    """A table of the model's own names = a number or a boolean (``[set]``)."""
    return {k: t.boolean(k) if isinstance(v, bool) else t.number(k) for k, v in t.data.items()}


#: Deepest nesting of tables and arrays within each other a mapping may have (its own need 3: the top level,
#: ``[[variables]]`` and one entry); a deeper one is refused before Python's recursion limit is met.
MAX_DEPTH = 8


def _depth(data: Any, limit: int) -> int:
    """How deeply tables and arrays nest in ``data`` (a scalar 0), counted without recursion and only up to
    ``limit + 1``."""
    deepest = 0
    stack: list[tuple[Any, int]] = [(data, 1)]
    while stack:
        item, level = stack.pop()
        if not isinstance(item, (dict, list, tuple)):
            continue
        deepest = max(deepest, level)
        if level > limit:
            break
        stack.extend((v, level + 1) for v in (item.values() if isinstance(item, dict) else item))
    return deepest


def _check_depth(data: Any, src: str) -> None:
    depth = _depth(data, MAX_DEPTH)
    if depth > MAX_DEPTH:
        raise MappingError(f"{src}: tables and arrays nested more than {MAX_DEPTH} levels deep; a mapping nests "
                           f"at most {MAX_DEPTH} (its own tables need 3)")


def parse_mapping(data: dict, source: str = "<dict>", base_dir: Path | None = None) -> Mapping:
    """Validate a mapping given as a dict (the parsed TOML).

    Parameters
    ----------
    data : dict
        The mapping's tables (see the module docstring).
    source : str, optional
        Name used in error messages.
    base_dir : Path, optional
        Folder that relative paths (``model.path``, ``model.root``) are relative to; default the current one.

    Returns
    -------
    Mapping

    Raises
    ------
    MappingError
        Anything malformed, named.
    """
    src = source
    _check_depth(data, src)
    if not isinstance(data, dict):
        raise MappingError(f"{src}: a mapping is a table of tables, got {type(data).__name__}")
    top = _Reader(src, data, "", "", _TOP_KEYS)
    kind, model_out = _model(top, Path(base_dir) if base_dir is not None else Path.cwd())
    name = top.text("name", model_out.get("aircraft") or Path(model_out.get("path", "model")).stem)
    variables, residuals = _variables_and_residuals(top, kind)
    timing = _timing(top.sub("timing", _TIMING_KEYS))
    set_values = _scalar_table(top.sub("set", None))
    hold_out = _hold(top, kind)
    cond = top.sub("condition", _CONDITION_FIELDS)
    cond_out = {k: cond.text(k) for k in cond.data}
    outputs = top.string_list("outputs", ())
    return Mapping(kind, name, model_out, variables, residuals, timing, set_values, hold_out, cond_out,
                   outputs, src)


def _model(top: _Reader, base: Path) -> tuple[str, dict[str, Any]]:
    """The ``[model]`` table: its kind and its keys, paths made absolute from ``base``."""
    if "model" not in top.data:
        raise MappingError(f"{top.file}: missing [model] table (kind = 'jsbsim' or 'fmu')")
    kind = top.table("model", None, required=True).string("kind", choices=KINDS)
    model = top.table("model", _MODEL_KEYS[kind], required=True)
    model_out: dict[str, Any] = {}
    if kind == "jsbsim":
        model_out["aircraft"] = model.text("aircraft")
        if "root" in model.data:
            model_out["root"] = str((base / model.text("root")).resolve())
    elif "path" in model.data:
        model_out["path"] = str((base / model.text("path")).resolve())
    return kind, model_out


def _variables_and_residuals(top: _Reader, kind: str) -> tuple[tuple[VariableMap, ...], tuple[ResidualMap, ...]]:
    """The ``[[variables]]`` and ``[[residuals]]`` (a JSBSim model's default: its body accelerations), each
    name used once, no two variables writing the same target or attitude."""
    src = top.file
    raw_vars = top.tables("variables", _VAR_KEYS, label="name")
    if not raw_vars:
        raise MappingError(f"{src}: needs at least one [[variables]] entry")
    variables = tuple(_variable(v, kind) for v in raw_vars)
    residuals: tuple[ResidualMap, ...]
    if "residuals" not in top.data and kind == "jsbsim":
        residuals = JSBSIM_BODY_ACCELERATIONS
    else:
        raw_res = top.tables("residuals", _RES_KEYS, label="name")
        if not raw_res:
            raise MappingError(f"{src}: needs at least one [[residuals]] entry")
        residuals = tuple(_residual(r, kind) for r in raw_res)
    for what, items in (("variable", variables), ("residual", residuals)):
        names = [x.name for x in items]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise MappingError(f"{src}: {what} name(s) used twice: {', '.join(dup)}")
    targets = [v.target for v in variables if v.target]
    dup = sorted({t for t in targets if targets.count(t) > 1})
    if dup:
        raise MappingError(f"{src}: two trim variables write the same {('property' if kind == 'jsbsim' else 'variable')}:"
                           f" {', '.join(dup)}")
    atts = [v.attitude for v in variables if v.attitude]
    if len(set(atts)) != len(atts):
        raise MappingError(f"{src}: an attitude is mapped twice")
    if len(variables) != len(residuals):  # fewer residuals: any of infinitely many points "converges"
        raise MappingError(f"{src}: {len(residuals)} [[residuals]] for {len(variables)} [[variables]] "
                           f"({', '.join(v.name for v in variables)}): a trim needs as many residuals as variables")
    return variables, residuals


def _hold(top: _Reader, kind: str) -> dict[str, Any]:
    """The ``[hold]`` table: the model's own hold switch and its value, or the inputs that hold its body
    states (an FMU needs one of them)."""
    hold = top.sub("hold", _HOLD_KEYS)
    hold_out: dict[str, Any] = {}
    if "switch" in hold.data:
        hold_out["switch"] = hold.text("switch")
        value = hold.data.get("value", True)
        hold_out["value"] = value if isinstance(value, bool) else hold.number("value")
    if "states" in hold.data:
        states = hold.table("states", None, required=True)
        if not states.data:
            hold.fail("states", {}, "a table of quantity = variable", "must name at least one quantity = variable")
        hold_out["states"] = {k: states.text(k) for k in states.data}
    if kind == "fmu" and not hold_out:
        raise MappingError(f"{top.file}: an FMU mapping needs [hold]: the FMU's own hold switch (switch = 'name') "
                           "or the inputs that hold its body states (states = {{...}})")
    return hold_out


def load_mapping(path: str | Path) -> Mapping:
    """Read and validate a mapping TOML file.

    Parameters
    ----------
    path : str or Path
        The file; relative paths inside it are relative to its folder.

    Returns
    -------
    Mapping

    Raises
    ------
    MappingError
        The file is missing, not TOML, or malformed (named).
    """
    p = Path(path).expanduser()
    if not p.is_file():
        raise MappingError(f"{path}: no such mapping file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise MappingError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:  # the TOML parser recurses into inline tables and arrays
        raise MappingError(f"{path}: tables or arrays nested too deeply to read (beyond Python's recursion "
                           f"limit); a mapping nests at most {MAX_DEPTH} levels (its own tables need 3)") from None
    except ValueError as exc:  # an integer of more than 4300 digits (Python's conversion limit)
        raise MappingError(f"{path}: a value cannot be read: {str(exc).split(';')[0]}") from None
    return parse_mapping(data, str(path), p.resolve().parent)


def builtin_mapping_path(name: str) -> Path:
    """Path of the mapping called ``name`` shipped with rotortrim (``"ah1s"`` -> ``adapters/data/ah1s.toml``).

    Raises
    ------
    MappingError
        No such built-in mapping (the message lists the ones there are).
    """
    folder = resources.files("rotortrim.adapters") / "data"
    names = sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))
    if name not in names:
        raise MappingError(f"no built-in mapping {name!r}; built-in: {', '.join(names) or 'none'}")
    return Path(str(folder / f"{name}.toml"))


FT_TO_M = 0.3048
#: The six body accelerations of JSBSim (``accelerations/*``), converted to SI: the default residuals of a
#: JSBSim mapping. Scales: 1 m/s^2 and 1 rad/s^2.
JSBSIM_BODY_ACCELERATIONS = (
    ResidualMap("udot", "accelerations/udot-ft_sec2", "m/s^2", FT_TO_M, 1.0),
    ResidualMap("vdot", "accelerations/vdot-ft_sec2", "m/s^2", FT_TO_M, 1.0),
    ResidualMap("wdot", "accelerations/wdot-ft_sec2", "m/s^2", FT_TO_M, 1.0),
    ResidualMap("pdot", "accelerations/pdot-rad_sec2", "rad/s^2", 1.0, 1.0),
    ResidualMap("qdot", "accelerations/qdot-rad_sec2", "rad/s^2", 1.0, 1.0),
    ResidualMap("rdot", "accelerations/rdot-rad_sec2", "rad/s^2", 1.0, 1.0),
)
