"""The built-in model's trim problem: six controls/attitudes against six averaged body accelerations.

Variables (rad): collective, lateral_cyclic, longitudinal_cyclic, pedal, pitch, roll. Residuals: the body
accelerations du, dv, dw [m/s^2] and dp, dq, dr [rad/s^2] averaged over whole main-rotor revolutions at the
end of a hold-mode run (Friedman & Rand 2008). Each :meth:`RotorcraftTrim.evaluate` runs every row of the
batch in parallel (:meth:`Simulator.run_batch`).

Run lengths: a run that starts cold (rotor at rest in flap, inflow at its momentum value for the weight)
settles for ``cold_revolutions``; a run started from a settled state (``warm_start``) for
``warm_revolutions``; both average the last ``average_revolutions``. A warm run starts from the
first-order prediction of its own settled state (:class:`SettledState`), so the transient it has not yet
shed is second order in the change of the variables and vanishes as the Newton iteration converges: the
converged residual is that of the periodic solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotortrim.aircraft.definition import Aircraft
from rotortrim.aircraft.loader import with_overrides
from rotortrim.model import layout as L
from rotortrim.model.inflow import glauert_inflow
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator
from rotortrim.trim import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.trim.result import TrimResult

DEG = math.pi / 180.0

VARIABLE_NAMES = ("collective", "lateral_cyclic", "longitudinal_cyclic", "pedal", "pitch", "roll")
RESIDUAL_NAMES = ("du", "dv", "dw", "dp", "dq", "dr")


# Solver options of the built-in model's trim where they differ from the paper's (rotortrim.trim.solve's
# defaults), each measured on bell206 over 20 zero-guess cases (0..50 m/s, climb/descent 5 m/s, sideslip):
# * limiter "box": 80 iterations in all where the paper's componentwise clipping took 164, failed at
#   40-50 m/s and twice converged to spurious high-flapping equilibria;
# * warm starts: each run from the last settled state, 3 instead of 4+ revolutions;
# * probe_convergence: the converged base run alone, about 1,900 fewer evaluations per trim.
SOLVER_DEFAULTS = {"warm_start": True, "limiter": "box", "probe_convergence": True}


def default_variables(max_step_deg: float = 5.0) -> tuple[Variable, ...]:
    """Six trim variables in rad, limited to ``max_step_deg`` per iteration (the paper's 5 deg)."""
    lim = max_step_deg * DEG
    return tuple(
        Variable(name, unit="rad", scale=5.0 * DEG, perturbation=0.02 * DEG, max_step=lim, lower=-60 * DEG, upper=60 * DEG)
        for name in VARIABLE_NAMES
    )


def default_residuals() -> tuple[Residual, ...]:
    return tuple(Residual(n, unit="m/s^2" if i < 3 else "rad/s^2") for i, n in enumerate(RESIDUAL_NAMES))


@dataclass(frozen=True)
class SettledState:
    """The end of a hold-mode run, as the solver hands it back for warm starts (opaque to the solver).

    ``state`` is the model state at the end of the run at variables ``x`` [rad]; ``sensitivity``
    (n_variables, n_states), when the run was the base of a finite-difference batch, is how the end state
    moved with the variables across that batch. A run at variables x' then starts from
    ``state + (x' - x) @ sensitivity``: rotor flap and inflow already near where they will settle, so the
    transient left after a short run is second order in the step.
    """

    x: np.ndarray | None
    state: np.ndarray
    sensitivity: np.ndarray | None = None


@dataclass(frozen=True)
class TrimSettings:
    """Hold-mode run lengths (whole main-rotor revolutions) and integration settings."""

    cold_revolutions: int = 4  # measured: 4, 5, 6 gave 73, 76, 80 iterations over 20 zero-guess cases
    warm_revolutions: int = 3
    average_revolutions: int = 1
    method: str = "rk3"
    steps_per_rev: int = 36
    predict_state: bool = True  # start warm runs from the first-order prediction of their settled state

    def __post_init__(self):
        for k in ("cold_revolutions", "warm_revolutions", "average_revolutions"):
            v = getattr(self, k)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"{k} = {v!r}: must be a whole number of revolutions >= 1")
        if self.average_revolutions > min(self.cold_revolutions, self.warm_revolutions):
            raise ValueError(
                f"average_revolutions = {self.average_revolutions}: must not exceed cold_revolutions "
                f"({self.cold_revolutions}) and warm_revolutions ({self.warm_revolutions})"
            )


class RotorcraftTrim(TrimProblem):
    """Trim problem of the built-in time-domain model at one flight condition.

    Parameters
    ----------
    aircraft : Aircraft
    condition : FlightCondition
    settings : TrimSettings, optional
    max_step_deg : limiter per iteration [deg]
    """

    def __init__(
        self,
        aircraft: Aircraft,
        condition: FlightCondition,
        settings: TrimSettings | None = None,
        max_step_deg: float = 5.0,
    ):
        self.aircraft = aircraft
        self.condition = condition
        self.settings = settings or TrimSettings()
        self.simulator = Simulator(aircraft, method=self.settings.method, steps_per_rev=self.settings.steps_per_rev)
        self.variables = default_variables(max_step_deg)
        self.residuals = default_residuals()
        self.environment = condition.environment()

    # -- state construction --------------------------------------------------------------------------
    def cold_state(self, pitch_rad: float, roll_rad: float) -> np.ndarray:
        """Rotor at rest in flap; each lifting rotor's inflow at Glauert's value for its share of the weight."""
        sim = self.simulator
        x = sim.initial_state(self.condition, pitch_rad, roll_rad)
        p = sim.packed
        rho = self.environment[L.E_RHO]
        weight = p.mp[L.M_MASS] * self.environment[L.E_G]
        vb = x[0:3]
        lifting = [i for i in range(p.rp.shape[0]) if -p.rp[i, L.R_C + 8] > math.cos(math.radians(30.0))]
        for i in lifting:
            c_bs = p.rp[i, L.R_C : L.R_C + 9].reshape(3, 3)
            vs = c_bs.T @ vb
            x[int(p.rp[i, L.R_SOFF])] = glauert_inflow(weight / len(lifting), rho, p.rp[i, L.R_AREA], vs)
        return x

    def states_for(self, X: np.ndarray, warm_start: SettledState | np.ndarray | None) -> np.ndarray:
        """Start states of a batch: cold, or from a settled state (with its first-order prediction)."""
        sim = self.simulator
        x0 = np.empty((X.shape[0], sim.n_states))
        if isinstance(warm_start, np.ndarray):
            warm_start = SettledState(x=None, state=warm_start, sensitivity=None)
        for k, row in enumerate(X):
            if warm_start is None:
                x0[k] = self.cold_state(row[4], row[5])
                continue
            internal = warm_start.state
            if self.settings.predict_state and warm_start.sensitivity is not None:
                internal = internal + (row - warm_start.x) @ warm_start.sensitivity
            x0[k] = sim.initial_state(self.condition, row[4], row[5], internal=internal)
        return x0

    # -- TrimProblem ---------------------------------------------------------------------------------
    def evaluate(self, X: np.ndarray, warm_start: Any = None) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        s = self.settings
        revs = s.cold_revolutions if warm_start is None else s.warm_revolutions
        x0 = self.states_for(X, warm_start)
        controls = X[:, 0:4]
        out = self.simulator.run_batch(
            x0, controls, self.environment, revolutions=revs, average_revolutions=s.average_revolutions, hold=True
        )
        sensitivity = None
        if X.shape[0] > X.shape[1]:
            # d(settled internal state)/d(variables) from the batch (the finite-difference stencil):
            # least squares of the end states' differences on the variables' differences
            dX = X[1:] - X[0]
            dS = out.states[1:] - out.states[0]
            dS[:, : L.N_BODY_STATES] = 0.0
            sensitivity = np.linalg.lstsq(dX, dS, rcond=None)[0]
        states = [SettledState(x=X[k].copy(), state=out.states[k], sensitivity=sensitivity if k == 0 else None)
                  for k in range(X.shape[0])]
        return Evaluation(
            residuals=out.averages[:, 0:6].copy(),
            states=states,
            outputs=[self.outputs(y) for y in out.averages],
            rhs_evaluations=int(out.rhs_evaluations.sum()),
            simulations=X.shape[0],
        )

    def outputs(self, y: np.ndarray) -> dict[str, float]:
        """Named averaged outputs of one run: per rotor thrust [N], torque [N m], power [W], induced velocity
        [m/s], flapping [deg]; total rotor power [W]."""
        p = self.simulator.packed
        d: dict[str, float] = {}
        total = 0.0
        for i, name in enumerate(p.rotor_names):
            o = int(p.rp[i, L.R_OOFF])
            d[f"{name}.thrust_N"] = float(y[o + L.RO_THRUST])
            d[f"{name}.torque_Nm"] = float(y[o + L.RO_TORQUE])
            d[f"{name}.power_W"] = float(y[o + L.RO_POWER])
            d[f"{name}.inflow_m_s"] = float(y[o + L.RO_VI])
            d[f"{name}.beta0_deg"] = math.degrees(y[o + L.RO_BETA0])
            d[f"{name}.beta1c_deg"] = math.degrees(y[o + L.RO_BETA1C])
            d[f"{name}.beta1s_deg"] = math.degrees(y[o + L.RO_BETA1S])
            total += float(y[o + L.RO_POWER])
        d["total_power_W"] = total
        return d


@dataclass
class RotorcraftTrimResult:
    """A trim of the built-in model: the generic :class:`TrimResult` plus what an engineer reads off it."""

    result: TrimResult
    problem: RotorcraftTrim = field(repr=False)

    @property
    def success(self) -> bool:
        return bool(self.result.success)

    @property
    def variables_deg(self) -> dict[str, float]:
        return {f"{k}_deg": math.degrees(v) for k, v in zip(VARIABLE_NAMES, self.result.x, strict=True)}

    @property
    def controls_rad(self) -> np.ndarray:
        return np.asarray(self.result.x[0:4], dtype=float)

    @property
    def state(self) -> np.ndarray:
        """Settled model state of the final base run (to start a simulation from)."""
        st = self.result.state
        return np.asarray(st.state if isinstance(st, SettledState) else st)

    def to_dict(self, include_history: bool = True) -> dict:
        r = self.result
        d = {
            "converged": bool(r.success),
            "status": r.reason,
            "message": r.message,
            "iterations": int(r.nit),
            "residual_norm": float(r.residual_norm),
            "epsilon": r.options.get("epsilon"),
            "variables": self.variables_deg,
            "residuals": {k: float(v) for k, v in zip(RESIDUAL_NAMES, r.residuals, strict=True)},
            "simulations": int(r.nsim),
            "rhs_evaluations": int(r.nrhs),
            "elapsed_s": float(r.elapsed_s),
            "outputs": dict(r.outputs or {}),
            "condition": self.problem.condition.to_dict(),
            "aircraft": self.problem.aircraft.name,
        }
        if include_history:
            d["history"] = [
                {
                    "iteration": int(h.iteration),
                    "variables": {
                        f"{k}_deg": math.degrees(v) for k, v in zip(VARIABLE_NAMES, h.x, strict=True)
                    },
                    "residuals": {k: float(v) for k, v in zip(RESIDUAL_NAMES, h.residuals, strict=True)},
                    "residual_norm": float(h.norm),
                    "step_deg": None if h.step is None else [math.degrees(s) for s in h.step],
                    "jacobian_condition": None if not math.isfinite(h.condition) else float(h.condition),
                    "limited": None if h.limited is None else [bool(b) for b in h.limited],
                }
                for h in r.history
            ]
        return d


def trim(
    aircraft: Aircraft,
    condition: FlightCondition | None = None,
    *,
    initial_deg: dict[str, float] | None = None,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    settings: TrimSettings | None = None,
    mass_kg: float | None = None,
    cg_m: tuple[float, float, float] | None = None,
    max_step_deg: float = 5.0,
    **solver_options,
) -> RotorcraftTrimResult:
    """Trim the built-in model of ``aircraft`` at ``condition`` from a zero guess (or ``initial_deg``).

    ``initial_deg`` maps variable names (without unit: ``collective``, ``pitch`` ...) to degrees.
    ``solver_options`` go to :func:`rotortrim.trim.solve` (``jacobian``, ``jacobian_update``,
    ``globalization`` ...). Warm starts are on by default.
    """
    condition = condition or FlightCondition()
    if mass_kg is not None or cg_m is not None:
        aircraft = with_overrides(aircraft, mass_kg=mass_kg, cg_m=cg_m)
    problem = RotorcraftTrim(aircraft, condition, settings=settings, max_step_deg=max_step_deg)
    x0 = np.zeros(len(VARIABLE_NAMES))
    for k, v in (initial_deg or {}).items():
        name = k.removesuffix("_deg")
        if name not in VARIABLE_NAMES:
            raise ValueError(f"initial value {k!r}: unknown variable; allowed: {', '.join(VARIABLE_NAMES)}")
        if not math.isfinite(float(v)):
            raise ValueError(f"initial value {k} = {v!r}: must be a finite number of degrees")
        x0[VARIABLE_NAMES.index(name)] = math.radians(float(v))
    for key, value in SOLVER_DEFAULTS.items():
        solver_options.setdefault(key, value)
    res = solve(problem, x0, epsilon=epsilon, max_iterations=max_iterations, **solver_options)
    return RotorcraftTrimResult(result=res, problem=problem)


__all__ = [
    "RESIDUAL_NAMES",
    "SOLVER_DEFAULTS",
    "VARIABLE_NAMES",
    "RotorcraftTrim",
    "RotorcraftTrimResult",
    "TrimSettings",
    "glauert_inflow",
    "trim",
]
