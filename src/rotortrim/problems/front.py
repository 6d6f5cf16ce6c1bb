"""The front door of the built-in model's trim: :func:`trim` (an aircraft by name, path or definition, a
flight condition by fields, a zero guess by default), and the resolution of what it is given
(:func:`resolve_aircraft`, :func:`resolve_condition`, :func:`initial_vector`) that the sweeps share.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim._checks import is_real
from rotortrim.aircraft.definition import Aircraft
from rotortrim.aircraft.loader import load_aircraft, with_overrides
from rotortrim.problems.axes import (
    DEFAULT_AXES,
    DEFAULT_RESIDUALS,
    TrimAxis,
    axis_variables,
    resolve_trim_set,
)
from rotortrim.problems.configuration import first_jacobian_check
from rotortrim.problems.predictor import Prediction, start_options
from rotortrim.problems.result import RotorcraftTrimResult, TrimFailure
from rotortrim.problems.rotorcraft import (
    SOLVER_DEFAULTS,
    RotorcraftTrim,
    TrimSettings,
)
from rotortrim.sim.condition import FlightCondition, real_number
from rotortrim.solver import TrimResult, solve


def resolve_aircraft(aircraft: Aircraft | str | os.PathLike) -> Aircraft:
    """An :class:`Aircraft` from ``aircraft``: itself, a built-in name or a definition file path."""
    if isinstance(aircraft, Aircraft):
        return aircraft
    if isinstance(aircraft, str | os.PathLike):
        return load_aircraft(aircraft)
    raise TypeError(
        f"aircraft = {aircraft!r}: expected an Aircraft, a built-in name or a path to a .toml definition, "
        f"not {type(aircraft).__name__}"
    )


def resolve_condition(condition: FlightCondition | Mapping | None, fields: Mapping[str, Any]) -> FlightCondition:
    """A :class:`FlightCondition` from ``condition`` (a condition, a dict of its fields or None) and the
    field keywords ``fields`` (``speed_m_s`` [m/s] ...)."""
    if condition is None:
        base = FlightCondition()
    elif isinstance(condition, FlightCondition):
        base = condition
    elif isinstance(condition, Mapping):
        base = FlightCondition().replace(**condition)
    else:
        raise TypeError(
            f"condition = {condition!r}: expected a FlightCondition, a dict of its fields or None, "
            f"not {type(condition).__name__}"
        )
    return base.replace(**fields) if fields else base


def initial_vector(axes: Sequence[TrimAxis], initial: Mapping[str, Any] | None,
                   rotor_speed_rad_s: float | None = None) -> np.ndarray:
    """The starting point (variables' units) of ``axes`` from ``initial`` = ``{name: value}`` in display units (``collective`` or
    ``collective_deg``: degrees for angles); zeros for the variables not given, except a rotor-speed axis,
    which starts at the reference drivetrain speed ``rotor_speed_rad_s`` [rad/s] (required for one)."""
    sigs = [a.signal for a in axes]
    x0 = np.array([float(rotor_speed_rad_s) if a.drives == "drivetrain" and rotor_speed_rad_s is not None else 0.0
                   for a in axes])
    if initial is None:
        return x0
    if not isinstance(initial, Mapping):
        raise TypeError(f"initial = {initial!r}: expected a dict {{variable: value}}, not {type(initial).__name__}")
    bounds = axis_variables(axes, rotor_speed_rad_s=rotor_speed_rad_s)
    given: dict[int, str] = {}
    for k, v in initial.items():
        match = [j for j, s in enumerate(sigs) if k in (s.name, s.display_key)]
        if not match:
            allowed = ", ".join(s.display_key for s in sigs)
            raise ValueError(f"initial value {k!r}: unknown variable; allowed: {allowed}")
        j = match[0]
        if j in given:
            raise ValueError(f"initial value {k}: {sigs[j].name} is already given as {given[j]}; give it once")
        given[j] = k
        value = real_number(v, f"initial value {k}")
        x0[j] = value / sigs[j].display_factor
        lo, hi = bounds[j].lower * sigs[j].display_factor, bounds[j].upper * sigs[j].display_factor
        if not lo <= value <= hi:  # the solver would clip it: an error, not a silent change
            unit = sigs[j].display_unit
            raise ValueError(f"initial value {sigs[j].name} = {value:g} {unit}: outside the trim's bounds "
                             f"{lo:g}..{hi:g} {unit} for {sigs[j].name}")
    return x0


def trim(
    aircraft: Aircraft | str | os.PathLike = "bell206",
    condition: FlightCondition | Mapping | None = None,
    *,
    initial: Mapping[str, float] | None = None,
    initial_deg: Mapping[str, float] | None = None,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    settings: TrimSettings | None = None,
    mass_kg: float | None = None,
    cg_m: Sequence[float] | None = None,
    max_step_deg: float = 5.0,
    axes: Sequence[TrimAxis] = DEFAULT_AXES,
    residuals: Sequence[str] = DEFAULT_RESIDUALS,
    controls_deg: Mapping[str, float] | None = None,
    autorotation: bool | str = False,
    raise_on_failure: bool = False,
    **options,
) -> RotorcraftTrimResult:
    """Trim the built-in model of ``aircraft`` at a flight condition, from a zero guess by default.

    Parameters
    ----------
    aircraft : Aircraft, str or path
        An :class:`Aircraft`, a built-in name (``"bell206"``) or a path to a ``.toml`` definition.
    condition : FlightCondition or dict, optional
        The flight condition; its fields may also be given as keywords (``speed_m_s=30``,
        ``climb_m_s=-2``, ``sideslip_deg``, ``lateral_speed_m_s``, ``altitude_m``, ``density_kg_m3``,
        ``temperature_K``), any real number (numpy scalars included). Default hover at sea level.
    initial : dict, optional
        Initial guess ``{variable: value}`` in display units (degrees for angles): ``collective=8`` or
        ``collective_deg=8``. ``initial_deg`` is the same (kept for older code).
    epsilon : float, optional
        Convergence: Euclidean norm of the residuals below it (mixed m/s^2 and rad/s^2). Default 1e-3.
    max_iterations : int, optional
        Most Newton iterations. Default 20.
    settings : TrimSettings, optional
        Run lengths and integrator.
    mass_kg, cg_m : optional
        Gross mass [kg] and centre of gravity [m] (body axes) overrides.
    max_step_deg : float, optional
        Limiter for angle variables per iteration [deg] (the paper's 5).
    axes : sequence of TrimAxis, optional
        The trim variables and what they drive (default the paper's six, :data:`DEFAULT_AXES`).
    residuals : sequence of str, optional
        The averaged outputs driven to zero, as many as there are axes (default the six body accelerations,
        :data:`DEFAULT_RESIDUALS`; add ``omega_dot`` for a free rotor, e.g. autorotation with the descent
        rate as a seventh, ``condition`` axis).
    controls_deg : dict, optional
        Fixed values [deg] of the controls that no axis drives (default 0).
    autorotation : bool or str, optional
        Trim in autorotation (Friedman & Rand, section IV.E): the engine off (:func:`autorotating`) and the
        rotor-speed acceleration ``omega_dot`` the seventh residual. ``True`` or ``"descent"``: the descent
        rate is the seventh variable (``climb``, m/s) at the nominal rotor speed; ``axes`` and ``residuals``
        get :data:`AUTOROTATION_AXES` and :data:`AUTOROTATION_RESIDUALS`, and the initial guess starts from
        :data:`AUTOROTATION_GUESS` (entries of ``initial`` replace its). ``"rotor_speed"``: the other classic
        form, the descent rate given (``climb_m_s`` of the condition) and the rotor speed solved
        (``rotor_speed``, rad/s, :data:`ROTOR_SPEED_AXIS`; axes :data:`AUTOROTATION_ROTOR_SPEED_AXES`), from
        the reference speed and :data:`AUTOROTATION_GUESS`'s collective. Any free rotor's speed can be
        solved the same way with ``axes=(..., ROTOR_SPEED_AXIS)`` and ``residuals=(..., "omega_dot")``.
    raise_on_failure : bool, optional
        Raise :class:`TrimFailure` (carrying the result and its best iterate) when not converged.
    **options
        Solver options of :func:`rotortrim.solver.solve` (``jacobian``, ``jacobian_update``, ``limiter``,
        ``globalization``, ``warm_start`` ...); the built-in model's defaults are :data:`SOLVER_DEFAULTS`.

    Returns
    -------
    RotorcraftTrimResult
    """
    fields = {k: options.pop(k) for k in list(options) if k in FlightCondition.fields()}
    ac = resolve_aircraft(aircraft)
    cond = resolve_condition(condition, fields)
    if settings is not None and not isinstance(settings, TrimSettings):
        raise TypeError(f"settings = {settings!r}: expected a TrimSettings, not {type(settings).__name__}")
    max_step_deg = limits.INPUTS["max_step_deg"].check(real_number(max_step_deg, "max_step_deg"))
    for name, value in (("epsilon", epsilon), ("max_iterations", max_iterations)):
        if is_real(value) and math.isfinite(value):
            limits.INPUTS[name].check(float(value), name)  # types and the rest: solve()'s own checks
    if mass_kg is not None or cg_m is not None:
        ac = with_overrides(ac, mass_kg=mass_kg, cg_m=cg_m)
    if initial is not None and initial_deg is not None:
        raise TypeError("give initial or initial_deg, not both")
    given_axes = axes is not DEFAULT_AXES or residuals is not DEFAULT_RESIDUALS
    ts = resolve_trim_set(ac, axes if given_axes else None, residuals if given_axes else None, autorotation)
    ac, axes, residuals = ts.aircraft, ts.axes, ts.residuals
    if ts.autorotation:
        guess = dict(ts.guess)
        given = dict((initial if initial is not None else initial_deg) or {})
        named = {str(k).removesuffix("_deg").removesuffix("_m_s").removesuffix("_rad_s") for k in given}
        initial = {**{k: v for k, v in guess.items() if k not in named}, **given}
        initial_deg = None
    if controls_deg is not None and not isinstance(controls_deg, Mapping):
        raise TypeError(f"controls_deg = {controls_deg!r}: expected a dict {{control: deg}}")
    fixed = {k: math.radians(real_number(v, f"controls_deg {k}")) for k, v in (controls_deg or {}).items()}
    problem = RotorcraftTrim(ac, cond, settings=settings, max_step_deg=max_step_deg, axes=axes, residuals=residuals,
                             controls_rad=fixed)
    x0 = initial_vector(problem.axes, initial if initial is not None else initial_deg,
                        problem.simulator.packed.omega_ref_rad_s)
    for key, default in SOLVER_DEFAULTS.items():
        options.setdefault(key, default)
    options["callback"] = _with_jacobian_check(problem, options.get("callback"))
    res, prediction, problem = solve_predicted(problem, x0, options, epsilon=epsilon, max_iterations=max_iterations)
    out = RotorcraftTrimResult(result=res, problem=problem, prediction=prediction)
    if raise_on_failure and not out.success:
        raise TrimFailure(out)
    return out



def solve_predicted(problem: RotorcraftTrim, x0: np.ndarray, options: dict, carried: dict | None = None,
                    **kw) -> tuple[TrimResult, Prediction | None, RotorcraftTrim]:
    """:func:`solve_from_prediction`, and a trim whose runs did not settle solved once more: where it fails with the
    diagnosis ``not_settling`` (the averaged accelerations depend on where a run starts: a slow mode, a blade on
    its stop; usually stopped early by the solver's settling check, ``settle_window`` in :data:`SOLVER_DEFAULTS`),
    from its best iterate with the longer runs of :meth:`TrimSettings.settling`, the step an engineer
    takes by hand (``--cold-revolutions`` ...). Its result is returned when it converged (within the limits or
    beyond), else the first, with both solves' counters either way; the message says so. Returns the result, the
    prediction and the problem whose runs gave the result (``problem`` itself, or the retry's)."""
    res, prediction = solve_from_prediction(problem, x0, options, carried, **kw)
    d = res.diagnosis
    if res.success or d is None or d.kind != "not_settling" or not np.all(np.isfinite(res.x)):
        return res, prediction, problem
    s = problem.settings.settling()
    if s == problem.settings:  # runs as long as they may be already
        return res, prediction, problem
    longer = problem.with_settings(s)
    runs = (f"runs of {s.cold_revolutions} cold, {s.warm_revolutions} warm and {s.average_revolutions} averaged "
            "revolutions")
    # the last resort, with no settling check of its own: its stalls are left to run their iterations (bell206 at
    # 70 m/s: with the check the retry stopped again after 4 iterations, without it converged in 8)
    opts = {**{k: v for k, v in options.items() if k not in ("prediction", "initial_state", "initial_jacobian")},
            "settle_window": 0}
    again = solve(longer, np.asarray(res.x, dtype=float), **opts, **kw)
    if again.success:
        return _both(again, res, f"{again.message} (solved again from the best iterate with {runs}: with "
                                 f"{problem.settings.cold_revolutions}, {problem.settings.warm_revolutions} and "
                                 f"{problem.settings.average_revolutions} the runs did not settle, {res.reason} "
                                 f"after {res.nit} iterations)"), prediction, longer
    return _both(res, again, f"{res.message} (solved again from the best iterate with {runs}: ended "
                             f"{again.reason} in {again.nit} iterations)"), prediction, problem


def solve_from_prediction(problem: RotorcraftTrim, x0: np.ndarray, options: dict, carried: dict | None = None,
                          **kw) -> tuple[TrimResult, Prediction | None]:
    """:func:`rotortrim.solver.solve` of ``problem`` from ``x0`` with ``options`` and ``kw``, started from the
    quasi-steady twin's prediction (:func:`rotortrim.problems.predictor.start_options`; the ``prediction``
    option). A trim that fails from a converged prediction, or converges beyond the aircraft's limits, is
    solved once more from ``x0`` as without it, so the predictor never loses a trim: the second solve's result is
    returned, unless it failed where the first found an equilibrium beyond a limit (that equilibrium is
    returned, the verdict naming the limit). The counters are both solves'. ``carried`` (``initial_state``,
    ``initial_jacobian``: a sweep's continuation from its neighbour) is what a trim without a converged
    prediction starts from; a converged prediction replaces it (the twin's Jacobian and state are those of this
    very point, the twin started from ``x0``, the continued guess). Returns the result and the prediction
    (None where none was made)."""
    eps = kw.get("epsilon", options.get("epsilon", 1e-3))
    its = kw.get("max_iterations", options.get("max_iterations", 20))
    plain_opts = {**{k: v for k, v in options.items() if k != "prediction"}, **(carried or {})}
    if not (is_real(eps) and math.isfinite(eps) and eps > 0 and isinstance(its, int) and its >= 1):
        # solve() says what is wrong with them; a trim of no iterations evaluates its guess as given
        return solve(problem, x0, **plain_opts, **kw), None
    start, opts, prediction = start_options(problem, x0, options, float(eps))
    if prediction is None or not prediction.converged:
        opts = {**opts, **(carried or {})}
    problem.small_steps = prediction is not None and prediction.converged
    try:
        res = solve(problem, start, **opts, **kw)
    finally:
        problem.small_steps = False
    if prediction is None or not prediction.converged or (
            res.success and RotorcraftTrimResult(result=res, problem=problem).within_limits):
        return res, prediction
    plain = solve(problem, x0, **plain_opts, **kw)
    if res.success and not plain.success:
        # the predicted start's equilibrium beyond a limit says more than the failure from the guess
        return _both(res, plain, f"{res.message} (from the quasi-steady prediction; the trim from the guess "
                                 f"ended {plain.reason} in {plain.nit} iterations)"), prediction
    return _both(plain, res, f"{plain.message} (from the guess: the start from the quasi-steady prediction ended "
                             f"{res.reason} in {res.nit} iterations)"), prediction


def _both(kept: TrimResult, other: TrimResult, message: str) -> TrimResult:
    """``kept`` with the counters of both solves and ``message``."""
    return dataclasses.replace(
        kept, nsim=kept.nsim + other.nsim, nrhs=kept.nrhs + other.nrhs, nrev=kept.nrev + other.nrev,
        ncalls=kept.ncalls + other.ncalls, elapsed_s=kept.elapsed_s + other.elapsed_s, message=message)


def _file_of(ac: Aircraft) -> str:
    return ac.source.removeprefix("builtin:") + (".toml" if ac.source.startswith("builtin:") else "")


def _with_jacobian_check(problem: RotorcraftTrim, callback):
    """The solver callback with the first-Jacobian check in front (a variable that moves nothing stops the
    trim with a :class:`~rotortrim.problems.configuration.ConfigurationError` naming it)."""
    check = first_jacobian_check([a.variable for a in problem.axes], np.array([v.scale for v in problem.variables]),
                                 np.array([r.scale for r in problem.residuals]),
                                 [r.name for r in problem.residuals], _file_of(problem.aircraft))

    def both(rec):
        check(rec)
        return callback(rec) if callback is not None else False

    return both


__all__ = [
    "initial_vector",
    "resolve_aircraft",
    "resolve_condition",
    "trim",
]
