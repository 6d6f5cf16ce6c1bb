"""The built-in model's trim problem: trim variables mapped to what they drive, against averaged accelerations.

Each trim variable is a :class:`TrimAxis` (in the spirit of JSBSim's ``FGTrimAxis``): it names what it
drives (a control input of the model, an attitude, or a flight-condition quantity) and the residual it
mostly balances. The paper's six (Friedman & Rand 2008) are :data:`DEFAULT_AXES`: collective, lateral and
longitudinal cyclic, pedal (controls) and pitch, roll (attitudes). The residuals are body accelerations
(:data:`rotortrim.signals.ACCELERATIONS`) averaged over whole main-rotor revolutions at the end of a
hold-mode run. :meth:`RotorcraftTrim.evaluate` runs every row of a batch in parallel
(:meth:`Simulator.run_batch`).

Run lengths: a run that starts cold (rotor at rest in flap, inflow at its momentum value for the weight)
settles for ``cold_revolutions``; a run started from a settled state (``warm_start``) for
``warm_revolutions``; both average the last ``average_revolutions``. A warm run starts from the
first-order prediction of its own settled state (:class:`SettledState`), so the transient it has not yet
shed is second order in the change of the variables and vanishes as the Newton iteration converges: the
converged residual is that of the periodic solution.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._checks import is_real
from rotortrim._version import __version__
from rotortrim.aircraft.definition import Aircraft
from rotortrim.aircraft.loader import load_aircraft, with_overrides
from rotortrim.model import layout as L
from rotortrim.model.momentum import glauert_inflow
from rotortrim.problems.configuration import axis_specs, first_jacobian_check
from rotortrim.problems.validity import validity_warnings
from rotortrim.sim.condition import FlightCondition, real_number
from rotortrim.sim.simulator import METHODS, Simulator
from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.solver.jacobian import Stencil
from rotortrim.solver.result import TrimResult, to_jsonable

DEG = math.pi / 180.0

#: Status and reason of a trim that converged with a rotor beyond a flap or teeter stop (CLI exit status 3).
STATUS_ON_STOP = 9
REASON_ON_STOP = "converged_on_stop"


@dataclass(frozen=True)
class TrimAxis:
    """One trim variable and what it drives.

    Attributes
    ----------
    variable : str
        The trim variable's name (``"collective"``).
    drives : str
        ``"control"`` (a control input, :data:`rotortrim.signals.CONTROLS`), ``"attitude"`` (``theta`` or
        ``phi`` of :data:`rotortrim.signals.BODY_STATES`), ``"condition"`` (a field of
        :class:`FlightCondition`, e.g. ``climb_m_s``) or ``"drivetrain"`` (``omega``, the drivetrain speed
        [rad/s] a hold-mode run starts at and holds: the rotor speed solved in trim, e.g. by ``omega_dot``;
        the drivetrain must be ``free``).
    target : str
        The control, attitude state or condition field it sets.
    balances : str
        The residual it mostly balances (as ``FGTrimAxis`` pairs a state with a control): documentation
        and the order of the tables; the Newton step couples every variable with every residual.
    """

    variable: str
    drives: str
    target: str
    balances: str

    def __post_init__(self):
        allowed = {
            "control": [s.name for s in S.CONTROLS],
            "attitude": ["theta", "phi"],
            "condition": [f for f in FlightCondition.fields()
                          if f not in ("density_kg_m3", "temperature_K", *FlightCondition.manoeuvre_fields())],
            "drivetrain": ["omega"],
        }
        if self.drives not in allowed:
            raise ValueError(f"TrimAxis {self.variable!r}: drives = {self.drives!r}; allowed: {', '.join(allowed)}")
        if self.target not in allowed[self.drives]:
            raise ValueError(
                f"TrimAxis {self.variable!r}: target = {self.target!r} for a {self.drives}; "
                f"allowed: {', '.join(allowed[self.drives])}"
            )
        S.find(S.ACCELERATIONS + S.DRIVETRAIN_OUTPUTS, self.balances)

    @property
    def signal(self) -> S.Signal:
        """The variable as a :class:`~rotortrim.signals.Signal` (unit from what it drives)."""
        if self.drives == "control":
            base = S.find(S.CONTROLS, self.target)
            return S.Signal(self.variable, base.unit, base.description)
        if self.drives == "attitude":
            base = S.find(S.BODY_STATES, self.target)
            return S.Signal(self.variable, base.unit, f"fuselage {base.description}")
        if self.drives == "drivetrain":
            return S.Signal(self.variable, S.ROTOR_SPEED.unit, S.ROTOR_SPEED.description)
        name = self.target.rsplit("_", 2)[0] if self.target.endswith("_m_s") else self.target.rsplit("_", 1)[0]
        base = S.find(S.CONDITION, name)
        return S.Signal(self.variable, base.unit, base.description)


#: The paper's six trim variables (Friedman & Rand 2008, section III), each with what it drives.
DEFAULT_AXES: tuple[TrimAxis, ...] = (
    TrimAxis("collective", "control", "collective", "wdot"),
    TrimAxis("lateral_cyclic", "control", "lateral_cyclic", "pdot"),
    TrimAxis("longitudinal_cyclic", "control", "longitudinal_cyclic", "qdot"),
    TrimAxis("pedal", "control", "pedal", "rdot"),
    TrimAxis("pitch", "attitude", "theta", "udot"),
    TrimAxis("roll", "attitude", "phi", "vdot"),
)
#: The paper's six residuals: the averaged body accelerations.
DEFAULT_RESIDUALS: tuple[str, ...] = tuple(s.name for s in S.ACCELERATIONS)

#: Autorotation (Friedman & Rand 2008, section IV.E): engine off, the descent rate a seventh trim variable
#: and the rotor-speed acceleration at the nominal speed (hold mode holds it) the seventh residual.
AUTOROTATION_AXES: tuple[TrimAxis, ...] = (*DEFAULT_AXES, TrimAxis("climb", "condition", "climb_m_s", "omega_dot"))
AUTOROTATION_RESIDUALS: tuple[str, ...] = (*DEFAULT_RESIDUALS, "omega_dot")
#: Its documented initial guess (display units): a descent of 12 m/s and 2 deg of collective, the rest zero.
AUTOROTATION_GUESS = {"climb": -12.0, "collective": 2.0}


#: The rotor speed as a trim variable (the drivetrain speed, reference shaft), balancing the rotor-speed
#: acceleration: a free rotor whose speed is solved in trim (autorotation at a given descent rate, an autogyro).
ROTOR_SPEED_AXIS = TrimAxis(S.ROTOR_SPEED.name, "drivetrain", "omega", "omega_dot")
#: The other classic form of autorotation: the descent rate given, the rotor speed the seventh variable.
AUTOROTATION_ROTOR_SPEED_AXES: tuple[TrimAxis, ...] = (*DEFAULT_AXES, ROTOR_SPEED_AXIS)
#: ``trim(autorotation=...)``: what the seventh variable is (True is ``"descent"``).
AUTOROTATION_FORMS = ("descent", "rotor_speed")
#: Rotor-speed variable settings as fractions of the reference speed: scale, finite-difference perturbation,
#: step limit per iteration, bounds (a rotor beyond +-50 % of its rated speed is far outside any flight
#: envelope: autorotation keeps it within about 90-110 %).
ROTOR_SPEED_SETTINGS = {"scale": 0.05, "perturbation": 2e-4, "max_step": 0.1, "lower": 0.5, "upper": 1.5}


def autorotating(aircraft: Aircraft) -> Aircraft:
    """``aircraft`` with its engine off: a free drivetrain (rotor speed a state; its polar inertia [kg m^2]
    as defined) with zero engine torque [N m]."""
    import dataclasses

    return dataclasses.replace(aircraft, drivetrain=dataclasses.replace(aircraft.drivetrain, mode="free",
                                                                        engine_torque_Nm=0.0))

VARIABLE_NAMES = tuple(a.variable for a in DEFAULT_AXES)
RESIDUAL_NAMES = DEFAULT_RESIDUALS

# Per unit of a trim variable: (scale, finite-difference perturbation, bounds) in that unit; the limiter
# (max_step_deg) applies to angles. Angles: the paper's 5 deg scale, 0.02 deg perturbation, +-60 deg.
_VARIABLE_SETTINGS = {
    "rad": (5.0 * DEG, 0.02 * DEG, limits.INPUTS["control_deg"].hi * DEG),
    "m/s": (1.0, 1e-3, limits.CONDITION["speed_m_s"].hi),
    "deg": (5.0, 0.02, limits.CONDITION["sideslip_deg"].hi),
    "m": (100.0, 0.1, limits.CONDITION["altitude_m"].hi),
}


# Solver options of the built-in model's trim where they differ from the paper's (rotortrim.solver.solve's
# defaults), each measured on bell206 over 20 zero-guess cases (0..50 m/s, climb/descent 5 m/s, sideslip):
# * limiter "box": 80 iterations in all where the paper's componentwise clipping took 164, failed at
#   40-50 m/s and twice converged to spurious high-flapping equilibria;
# * warm starts: each run from the last settled state, 3 instead of 4+ revolutions;
# * probe_convergence: the converged base run alone, about 1,900 fewer evaluations per trim.
SOLVER_DEFAULTS = {"warm_start": True, "limiter": "box", "probe_convergence": True}


def axis_variables(axes: Sequence[TrimAxis], max_step_deg: float = 5.0,
                   rotor_speed_rad_s: float | None = None) -> tuple[Variable, ...]:
    """The solver's :class:`Variable` s of ``axes``: angles limited to ``max_step_deg`` per iteration
    (the paper's 5 deg), scaled by 5 deg, perturbed by 0.02 deg, bounded to +-60 deg; a rotor-speed
    (``drivetrain``) axis relative to the reference drivetrain speed ``rotor_speed_rad_s`` [rad/s]
    (:data:`ROTOR_SPEED_SETTINGS`; required for such an axis)."""
    out = []
    for a in axes:
        sig = a.signal
        if a.drives == "drivetrain":
            if rotor_speed_rad_s is None:
                raise ValueError(f"trim axis {a.variable!r}: a rotor-speed axis needs the reference rotor speed")
            f = {k: v * float(rotor_speed_rad_s) for k, v in ROTOR_SPEED_SETTINGS.items()}
            out.append(Variable(a.variable, unit=sig.unit, scale=f["scale"], perturbation=f["perturbation"],
                                max_step=f["max_step"], lower=f["lower"], upper=f["upper"]))
            continue
        scale, h, bound = _VARIABLE_SETTINGS[sig.unit]
        lim = max_step_deg * DEG if sig.unit == "rad" else (max_step_deg if sig.unit == "deg" else 5.0 * scale)
        out.append(Variable(a.variable, unit=sig.unit, scale=scale, perturbation=h, max_step=lim,
                            lower=-bound, upper=bound))
    return tuple(out)


def default_variables(max_step_deg: float = 5.0) -> tuple[Variable, ...]:
    """The paper's six trim variables in rad (see :func:`axis_variables`)."""
    return axis_variables(DEFAULT_AXES, max_step_deg)


def default_residuals() -> tuple[Residual, ...]:
    """The paper's six residuals: udot, vdot, wdot [m/s^2], pdot, qdot, rdot [rad/s^2]."""
    return tuple(Residual(s.name, unit=s.unit) for s in S.ACCELERATIONS)


@dataclass(frozen=True)
class SettledState:
    """The end of a hold-mode run, as the solver hands it back for warm starts (opaque to the solver).

    ``state`` is the model state at the end of the run at variables ``x`` (in the variables' units);
    ``sensitivity`` (n_variables, n_states), when the run was the base of a finite-difference stencil, is
    how the end state moved with the variables across that stencil. A run at variables x' then starts from
    ``state + (x' - x) @ sensitivity``: rotor flap and inflow already near where they will settle, so the
    transient left after a short run is second order in the step.
    """

    x: np.ndarray | None
    state: np.ndarray
    sensitivity: np.ndarray | None = None


@dataclass(frozen=True)
class TrimSettings:
    """Hold-mode run lengths (whole main-rotor revolutions) and time integration.

    Attributes
    ----------
    cold_revolutions : int
        Length of a run from a cold start [revolutions].
    warm_revolutions : int
        Length of a run from a settled state [revolutions].
    average_revolutions : int
        The residuals are averaged over the last this many revolutions of a run.
    integrator : str
        Time integrator (``rotortrim.sim.simulator.METHODS``: ``rk3``, ``rk4``, ``euler``).
    steps_per_rev : int
        Integration steps per main-rotor revolution (36: 10 deg of azimuth, the paper's step).
    predict_state : bool
        Start warm runs from the first-order prediction of their settled state.
    """

    # measured on bell206 over 69 zero-guess cases (0..60 m/s by 1 m/s and the 8 robustness cases), all
    # converged: cold/warm 4/3 revolutions 10,114 rhs evaluations and 3.81 iterations per trim, 3/3 9,330 and
    # 3.80, 3/2 7,252 and 3.96, 2/2 6,399 and 3.90 (at most 5 iterations in each); 3/2 keeps a margin over the
    # shortest, reaches 1e-10 in 9 (hover) and 6 (50 m/s) iterations, and trims bo105 0..70 m/s in at most 6
    cold_revolutions: int = 3
    warm_revolutions: int = 2
    average_revolutions: int = 1
    integrator: str = "rk3"
    steps_per_rev: int = 36
    predict_state: bool = True

    def __post_init__(self):
        for k in ("cold_revolutions", "warm_revolutions", "average_revolutions", "steps_per_rev"):
            v = getattr(self, k)
            if isinstance(v, bool | np.bool_) or not isinstance(v, int | np.integer) or v < 1:
                raise ValueError(f"{k} = {v!r}: must be a whole number >= 1")
            object.__setattr__(self, k, int(v))
            if k != "steps_per_rev":
                limits.INPUTS["trim_revolutions"].check(int(v), k)
        if self.average_revolutions > min(self.cold_revolutions, self.warm_revolutions):
            raise ValueError(
                f"average_revolutions = {self.average_revolutions}: must not exceed cold_revolutions "
                f"({self.cold_revolutions}) and warm_revolutions ({self.warm_revolutions})"
            )
        if self.integrator not in METHODS:
            raise ValueError(f"integrator = {self.integrator!r}: unknown; allowed: {', '.join(METHODS)}")

    def to_dict(self) -> dict:
        """The settings as plain data."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def check_rotor_speed_axes(aircraft: Aircraft, axes: Sequence[TrimAxis]) -> None:
    """``ValueError`` (naming the axis, ``drivetrain.mode`` and the aircraft's source) when ``axes`` solve the
    rotor speed (a ``drivetrain`` axis) of an ``aircraft`` whose drivetrain is governed (its speed fixed), or
    hold more than one rotor-speed axis. Checked before any run."""
    solved = [a.variable for a in axes if a.drives == "drivetrain"]
    if len(solved) > 1:
        raise ValueError(f"trim axes {solved}: more than one rotor-speed (drivetrain) axis; the drivetrain has one "
                         "speed")
    if solved and aircraft.drivetrain.mode != "free":
        raise ValueError(
            f"{aircraft.source}: drivetrain.mode = {aircraft.drivetrain.mode!r} holds the rotor speed at "
            f"drivetrain.rpm = {aircraft.drivetrain.rpm:g}, but the trim variable {solved[0]!r} solves it: a rotor "
            "cannot be both governed and solved; allowed: drivetrain.mode = \"free\" (with engine_torque_Nm, 0 "
            "for an unpowered rotor), or no rotor-speed variable"
        )


class RotorcraftTrim(TrimProblem):
    """Trim problem of the built-in time-domain model at one flight condition.

    Parameters
    ----------
    aircraft : Aircraft
        The validated definition.
    condition : FlightCondition
        The flight condition; a ``condition`` axis overrides its field per run.
    settings : TrimSettings, optional
        Run lengths and integrator.
    max_step_deg : float, optional
        Limiter per iteration for angle variables [deg] (the paper's 5 deg).
    axes : sequence of TrimAxis, optional
        The trim variables and what they drive (default :data:`DEFAULT_AXES`).
    residuals : sequence of str, optional
        The residuals, names of averaged outputs (default :data:`DEFAULT_RESIDUALS`).
    controls_rad : dict, optional
        Values [rad] of the controls that no axis drives (default 0), e.g. a collective held fixed.
    simulator : Simulator, optional
        A simulator of this same ``aircraft`` with the settings' integrator and steps per revolution, to
        reuse (a sweep packs each aircraft once); default: a new one.
    """

    def __init__(
        self,
        aircraft: Aircraft,
        condition: FlightCondition,
        settings: TrimSettings | None = None,
        max_step_deg: float = 5.0,
        axes: Sequence[TrimAxis] = DEFAULT_AXES,
        residuals: Sequence[str] = DEFAULT_RESIDUALS,
        controls_rad: Mapping[str, float] | None = None,
        simulator: Simulator | None = None,
    ):
        self.aircraft = aircraft
        self.condition = condition
        self.settings = settings or TrimSettings()
        if simulator is None:
            simulator = Simulator(aircraft, method=self.settings.integrator, steps_per_rev=self.settings.steps_per_rev)
        elif (simulator.aircraft is not aircraft or simulator.method != self.settings.integrator
              or simulator.steps_per_rev != self.settings.steps_per_rev):
            raise ValueError("simulator: must be a Simulator of this aircraft with the settings' integrator "
                             f"({self.settings.integrator}) and steps_per_rev ({self.settings.steps_per_rev})")
        self.simulator = simulator
        self.axes = tuple(axes)
        names = [a.variable for a in self.axes]
        if len(set(names)) != len(names):
            raise ValueError(f"trim axes: variable names must be unique, got {names}")
        check_rotor_speed_axes(aircraft, self.axes)
        self.variables = axis_variables(self.axes, max_step_deg, simulator.packed.omega_ref_rad_s)
        out = self.simulator.output_signals
        self.residual_signals = tuple(S.find(out, n) for n in residuals)
        if len(self.residual_signals) != len(self.axes):
            raise ValueError(
                f"trim residuals {[s.name for s in self.residual_signals]}: {len(self.residual_signals)} residuals "
                f"for {len(self.axes)} trim variables ({', '.join(a.variable for a in self.axes)}); give as many "
                "residuals as variables"
            )
        self.residuals = tuple(Residual(s.name, unit=s.unit) for s in self.residual_signals)
        self._residual_index = np.array([s.index for s in self.residual_signals], dtype=int)
        # the reported outputs: every output that is not a residual, in display units (computed once)
        residual_names = {s.name for s in self.residual_signals}
        shown = [s for s in out if s.name not in residual_names]
        self._output_keys = tuple(s.display_key for s in shown)
        self._output_index = np.array([s.index for s in shown], dtype=int)
        self._output_factor = np.array([s.display_factor for s in shown])
        self._power_index = np.array([S.find(out, f"{r}.power").index for r in self.simulator.packed.rotor_names],
                                     dtype=int)
        control_index = {s.name: s.index for s in S.CONTROLS}
        self._controls = [(j, control_index[a.target]) for j, a in enumerate(self.axes) if a.drives == "control"]
        self._base_controls = np.zeros(L.N_U)
        driven = {a.target for a in self.axes if a.drives == "control"}
        for name, value in (controls_rad or {}).items():
            if name not in control_index:
                raise ValueError(f"controls_deg: {name!r} is not a control; allowed: {', '.join(control_index)}")
            if name in driven:
                raise ValueError(f"controls_deg: {name} is a trim variable (an axis drives it); give it as initial")
            self._base_controls[control_index[name]] = real_number(value, f"controls_deg {name}")
        att = {a.target: j for j, a in enumerate(self.axes) if a.drives == "attitude"}
        self._pitch, self._roll = att.get("theta"), att.get("phi")
        self._conditions = [(j, a.target) for j, a in enumerate(self.axes) if a.drives == "condition"]
        rotor_speed = [j for j, a in enumerate(self.axes) if a.drives == "drivetrain"]
        self._rotor_speed = rotor_speed[0] if rotor_speed else None
        self.environment = condition.environment()
        #: model-validity warnings of the condition (rotortrim.problems.validity), in the result's JSON
        self.warnings = validity_warnings(self.simulator.packed, condition)

    # -- the variable map ----------------------------------------------------------------------------
    def controls(self, X: np.ndarray) -> np.ndarray:
        """Control inputs (n_runs, ``layout.N_U``) [rad] of a batch ``X`` (n_runs, n_variables; the
        variables' units): the control axes' values, the fixed controls (``controls_rad``, default 0)
        elsewhere."""
        U = np.tile(self._base_controls, (X.shape[0], 1))
        for j, k in self._controls:
            U[:, k] = X[:, j]
        return U

    def attitude(self, row: np.ndarray) -> tuple[float, float]:
        """(pitch, roll) [rad] of one ``row`` of variables (0 for an attitude that is not a trim variable)."""
        return (0.0 if self._pitch is None else float(row[self._pitch]),
                0.0 if self._roll is None else float(row[self._roll]))

    def rotor_speed(self, row: np.ndarray) -> float:
        """The drivetrain speed [rad/s] a run of ``row`` (variables' units) starts at and holds: the rotor-speed
        variable's value, else the reference speed."""
        if self._rotor_speed is None:
            return float(self.simulator.packed.omega_ref_rad_s)
        return float(row[self._rotor_speed])

    def condition_of(self, row: np.ndarray) -> FlightCondition:
        """The flight condition of one ``row`` of variables (in their units: m/s, deg, m): the base condition
        with its condition axes applied."""
        if not self._conditions:
            return self.condition
        return self.condition.replace(**{f: float(row[j]) for j, f in self._conditions})

    # -- state construction --------------------------------------------------------------------------
    def cold_state(self, pitch_rad: float, roll_rad: float, condition: FlightCondition | None = None) -> np.ndarray:
        """Cold start state (SI) at attitude ``pitch_rad``, ``roll_rad`` in ``condition`` (default the
        problem's): rotor at rest in flap; each lifting rotor's inflow [m/s] at Glauert's value for its
        share of the weight."""
        condition = condition or self.condition
        sim = self.simulator
        x = sim.initial_state(condition, pitch_rad, roll_rad)
        p = sim.packed
        rho = self.environment[L.E_RHO]
        weight = p.mp[L.M_MASS] * self.environment[L.E_G]
        vb = x[0:3]
        lifting = [i for i in range(p.rp.shape[0]) if p.rp[i, L.R_C + 8] > math.cos(math.radians(30.0))]
        for i in lifting:
            c_bs = p.rp[i, L.R_C : L.R_C + 9].reshape(3, 3)
            vs = c_bs.T @ vb
            x[int(p.rp[i, L.R_SOFF])] = glauert_inflow(weight / len(lifting), rho, p.rp[i, L.R_AREA], vs,
                                                       kappa=p.rp[i, L.R_KAPPA])
        return x

    def states_for(self, X: np.ndarray, warm_start: SettledState | np.ndarray | None) -> np.ndarray:
        """Start states (n_runs, n_states; SI) of a batch ``X`` (variables' units): cold when ``warm_start``
        is None, else from that settled state (with its first-order prediction)."""
        sim = self.simulator
        x0 = np.empty((X.shape[0], sim.n_states))
        if isinstance(warm_start, np.ndarray):
            warm_start = SettledState(x=None, state=warm_start, sensitivity=None)
        for k, row in enumerate(X):
            pitch, roll = self.attitude(row)
            cond = self.condition_of(row)
            if warm_start is None:
                x0[k] = self.cold_state(pitch, roll, cond)
            else:
                internal = warm_start.state
                if self.settings.predict_state and warm_start.sensitivity is not None:
                    internal = internal + (row - warm_start.x) @ warm_start.sensitivity
                x0[k] = sim.initial_state(cond, pitch, roll, internal=internal)
            # every run starts at the rotor speed its variables say (never a warm start's: hold mode holds it,
            # and each run's azimuth-locked step is set by it, Simulator.dt_for)
            x0[k, L.X_OMEGA] = self.rotor_speed(row)
        return x0

    # -- TrimProblem ---------------------------------------------------------------------------------
    def evaluate(self, X: np.ndarray, warm_start: Any = None, stencil: Stencil | None = None) -> Evaluation:
        """Hold-mode runs of every row of ``X`` (see :class:`~rotortrim.solver.TrimProblem`, rules 2-5):
        ``warm_start`` a :class:`SettledState` or None, ``stencil`` the finite-difference stencil or None.

        Variables in their units (rad for controls and attitudes); residuals in SI. With a ``stencil``,
        the base run's settled state carries the sensitivity of the end state to the variables, measured
        across the stencil, for the first-order prediction of later warm starts.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        s = self.settings
        revs = s.cold_revolutions if warm_start is None else s.warm_revolutions
        x0 = self.states_for(X, warm_start)
        environment = self.environment
        if self._conditions:
            environment = np.array([self.condition_of(row).environment() for row in X])
        out = self.simulator.run_batch(
            x0, self.controls(X), environment, revolutions=revs, average_revolutions=s.average_revolutions,
            hold=True,
        )
        sensitivity = None
        if stencil is not None:
            # d(settled internal state)/d(variables) across the stencil: least squares of the end states'
            # differences on the variables' differences (rule 3: X is stencil.X, base point in row 0)
            dX = X[1:] - X[0]
            dS = out.states[1:] - out.states[0]
            dS[:, : L.N_BODY_STATES] = 0.0
            sensitivity = np.linalg.lstsq(dX, dS, rcond=None)[0]
        states = [SettledState(x=X[k].copy(), state=out.states[k], sensitivity=sensitivity if k == 0 else None)
                  for k in range(X.shape[0])]
        return Evaluation(
            residuals=out.averages[:, self._residual_index].copy(),
            states=states,
            outputs=[self.outputs(y) for y in out.averages],
            rhs_evaluations=int(out.rhs_evaluations.sum()),
            simulations=X.shape[0],
        )

    def outputs(self, y: np.ndarray) -> dict[str, float]:
        """Named averaged outputs of one run's output vector ``y`` (SI) in display units
        (:attr:`Signal.display_key`: N, N m, W, m/s, deg): every output that is not a residual (per rotor
        thrust, torque, power, inflow, flapping, hub loads; component loads; the drivetrain acceleration)
        and the total rotor power."""
        d = dict(zip(self._output_keys, (y[self._output_index] * self._output_factor).tolist(), strict=True))
        d[S.TOTAL_POWER.key] = float(y[self._power_index].sum())
        return d


# ------------------------------------------------------------------------------------------------ results


@dataclass(frozen=True)
class OperatingPoint:
    """The trimmed states and inputs, named, in SI (angles in rad), in the model's own vector order.

    ``x`` is the whole model state (the rigid body first: u, v, w, p, q, r, phi, theta, psi, x_n, y_e,
    z_d, then the drivetrain and each rotor's inflow and flap states, settled) and ``u`` the control
    inputs: pass them as ``xeq``, ``ueq`` to python-control's ``linearize`` of a system with these
    ``state_names`` and ``input_names``, or read the rigid-body part (:attr:`rigid_body`) into a JSBSim
    initial-conditions file (``ubody``, ``vbody``, ``wbody``, ``p``, ``q``, ``r``, ``phi``, ``theta``,
    ``psi``: the same order, converted to its units).
    """

    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    x: np.ndarray
    input_names: tuple[str, ...]
    input_units: tuple[str, ...]
    u: np.ndarray

    @property
    def states(self) -> dict[str, float]:
        """``{SI key: value}`` of every state (``u_m_s``, ``theta_rad``, ``main.flap0_rad`` ...)."""
        return {_key(n, u): float(v) for n, u, v in zip(self.state_names, self.state_units, self.x, strict=True)}

    @property
    def inputs(self) -> dict[str, float]:
        """``{SI key: value}`` of the control inputs (``collective_rad`` ...)."""
        return {_key(n, u): float(v) for n, u, v in zip(self.input_names, self.input_units, self.u, strict=True)}

    @property
    def rigid_body(self) -> dict[str, float]:
        """The twelve rigid-body states ``{SI key: value}``, in the order u, v, w, p, q, r, phi, theta, psi,
        x_n, y_e, z_d."""
        return {s.key: float(self.x[s.index]) for s in S.BODY_STATES}

    def to_dict(self) -> dict:
        """``{"rigid_body": {...}, "inputs": {...}}`` with SI keys, in vector order (the whole settled state
        is the trim JSON's ``settled_state``)."""
        return {"rigid_body": self.rigid_body, "inputs": self.inputs}


def _key(name: str, unit: str) -> str:
    s = S.unit_suffix(unit)
    return f"{name}_{s}" if s else name


class TrimFailure(RuntimeError):
    """A trim that did not converge, raised by ``trim(..., raise_on_failure=True)``.

    Attributes
    ----------
    result : RotorcraftTrimResult
        The whole result: its ``x`` is the best iterate, ``message`` says why it stopped.
    """

    def __init__(self, result: RotorcraftTrimResult):
        self.result = result
        super().__init__(f"trim did not converge ({result.reason}): {result.message}")


@dataclass
class RotorcraftTrimResult:
    """A trim of the built-in model: reads like scipy's ``OptimizeResult`` plus named values.

    scipy-like attributes: ``x`` (variables, in their units: rad for controls and attitudes), ``fun``
    (residuals, SI), ``jac``, ``success``, ``status`` (int), ``message``, ``nit`` (Newton iterations),
    ``nfev`` (simulations run). Named: :attr:`variables` (display units, ``collective_deg`` ...),
    :attr:`residuals` (``udot_m_s2`` ...), :attr:`outputs`, :attr:`operating_point`, :attr:`history`;
    :meth:`to_dict` (the JSON document) and :meth:`to_dataframe` (the convergence history).
    The generic solver's result is :attr:`result`.
    """

    result: TrimResult
    problem: RotorcraftTrim = field(repr=False)

    # -- scipy-like -------------------------------------------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        """Trim variables (the best iterate when not converged), in their units (rad for angles)."""
        return np.asarray(self.result.x, dtype=float)

    @property
    def fun(self) -> np.ndarray:
        """Residuals at :attr:`x` (SI: m/s^2, rad/s^2)."""
        return np.asarray(self.result.residuals, dtype=float)

    @property
    def jac(self) -> np.ndarray | None:
        """The last Jacobian d(residuals)/d(variables), shape (n_residuals, n_variables)."""
        return self.result.jac

    @property
    def success(self) -> bool:
        """Whether the residual norm fell below epsilon."""
        return bool(self.result.success)

    @property
    def status(self) -> int:
        """Integer status (:class:`~rotortrim.solver.TrimStatus`); 0 is converged, :data:`STATUS_ON_STOP`
        (9) converged with a rotor beyond a flap or teeter stop."""
        if self.result.success and self.stops:
            return STATUS_ON_STOP
        return int(self.result.status)

    @property
    def reason(self) -> str:
        """Reason code: ``converged``, ``converged_on_stop``, ``max_iterations``, ``limiter_active``,
        ``singular_jacobian`` ..."""
        if self.result.success and self.stops:
            return REASON_ON_STOP
        return self.result.reason

    @property
    def message(self) -> str:
        """Why the trim stopped, in words (and which rotors sit beyond a flap or teeter stop)."""
        if not self.stops:
            return self.result.message
        where = ", ".join(f"{r} {deg:.3g} deg" for r, deg in self.stops.items())
        return (f"{self.result.message}; but the flapping is beyond a flap/teeter stop ({where} past the stop, "
                "averaged over the last revolution): the trim rests on the stop spring, not on the rotor")

    @property
    def stops(self) -> dict[str, float]:
        """``{rotor: deg}`` of the rotors whose blades went beyond a flap or teeter stop in the returned
        point's averaging window (the revolution average of ``ROTOR.stop``, deg); empty if none."""
        out = {}
        for name in self.problem.simulator.packed.rotor_names:
            deg = float((self.result.outputs or {}).get(f"{name}.stop_deg", 0.0))
            if deg > 0.0:
                out[name] = deg
        return out

    @property
    def nit(self) -> int:
        """Newton iterations taken."""
        return int(self.result.nit)

    @property
    def nfev(self) -> int:
        """Simulations (hold-mode runs) made."""
        return int(self.result.nsim)

    @property
    def nrhs(self) -> int:
        """Right-hand-side evaluations of the model, all runs together."""
        return int(self.result.nrhs)

    # -- named ------------------------------------------------------------------------------------------
    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        """The trim variables as signals, in the order of :attr:`x`."""
        return tuple(a.signal for a in self.problem.axes)

    @property
    def variables(self) -> dict[str, float]:
        """``{display key: value}`` of the trim variables (``collective_deg`` ...)."""
        return _display(self.variable_signals, self.x)

    @property
    def residuals(self) -> dict[str, float]:
        """``{SI key: value}`` of the residuals (``udot_m_s2`` ...)."""
        return {s.key: float(v) for s, v in zip(self.problem.residual_signals, self.fun, strict=True)}

    @property
    def outputs(self) -> dict[str, float]:
        """Averaged outputs of the returned point's base run, display keys (``main.thrust_N`` ...)."""
        return dict(self.result.outputs or {})

    @property
    def warnings(self) -> list[str]:
        """Where the condition lies outside the model's validity (advance ratio, advancing-tip Mach number,
        vortex ring, thin air; :mod:`rotortrim.problems.validity`), one sentence each; empty when none."""
        return list(getattr(self.problem, "warnings", []))

    @property
    def residual_norm(self) -> float:
        """Euclidean norm of the residuals at :attr:`x` (mixed m/s^2 and rad/s^2, as in the paper)."""
        return float(self.result.residual_norm)

    @property
    def state(self) -> np.ndarray:
        """Settled model state of the final base run (to start a simulation from), SI."""
        st = self.result.state
        return np.asarray(st.state if isinstance(st, SettledState) else st, dtype=float)

    @property
    def controls_rad(self) -> np.ndarray:
        """The control inputs [rad] of the trim (:data:`rotortrim.signals.CONTROLS` order)."""
        return self.problem.controls(self.x[None, :])[0]

    @property
    def operating_point(self) -> OperatingPoint:
        """The trimmed states (settled) and inputs, named, SI."""
        sim = self.problem.simulator
        return OperatingPoint(
            state_names=tuple(s.name for s in sim.state_signals),
            state_units=tuple(s.unit for s in sim.state_signals),
            x=self.state.copy(),
            input_names=tuple(s.name for s in S.CONTROLS),
            input_units=tuple(s.unit for s in S.CONTROLS),
            u=self.controls_rad,
        )

    @property
    def history(self) -> list[dict]:
        """One dict per iterate (starting point first): ``iteration``, ``variables`` (display keys),
        ``residuals`` (SI keys), ``residual_norm``, ``step`` (display keys, ``None`` where no step was
        taken), ``jacobian_condition``, ``limited`` (names of the variables the limiter reduced)."""
        sigs = self.variable_signals
        rsigs = self.problem.residual_signals
        out = []
        for h in self.result.history:
            out.append({
                "iteration": int(h.iteration),
                "variables": _display(sigs, h.x),
                "residuals": {s.key: float(v) for s, v in zip(rsigs, h.residuals, strict=True)},
                "residual_norm": float(h.norm),
                "step": None if h.step is None else _display(sigs, h.step),
                "jacobian_condition": None if not math.isfinite(h.condition) else float(h.condition),
                "limited": None if h.limited is None else [s.name for s, b in zip(sigs, h.limited, strict=True) if b],
            })
        return out

    def to_dataframe(self):
        """The convergence history as a pandas ``DataFrame``: one row per iterate, columns ``iteration``,
        ``residual_norm``, the variables (display keys) and the residuals (SI keys). Needs pandas."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install pandas") from None
        rows = [{"iteration": h["iteration"], "residual_norm": h["residual_norm"], **h["variables"],
                 **h["residuals"]} for h in self.history]
        return pd.DataFrame(rows).set_index("iteration")

    def to_dict(self, include_history: bool = True) -> dict:
        """The self-describing JSON document (strict JSON: non-finite numbers become ``null``); the
        per-iteration ``history`` only with ``include_history``. Every value's unit is in its key.

        Keys: ``rotortrim_version``, ``aircraft``, ``condition`` (as given, plus the density, temperature
        and speed of sound actually used), ``converged``, ``status``, ``status_code``, ``message``,
        ``iterations``, ``residual_norm``, ``epsilon``, ``variables``, ``residuals``, ``outputs``,
        ``settled_state``, ``operating_point``, ``solver``, ``integrator``, ``simulations``,
        ``rhs_evaluations``, ``elapsed_s``, ``units`` (the unit of every key that carries one) and
        ``history``. See docs/cli.md.
        """
        r = self.result
        p = self.problem
        sim = p.simulator
        op = self.operating_point
        d: dict[str, Any] = {
            "rotortrim_version": __version__,
            "aircraft": {"name": p.aircraft.name, "source": p.aircraft.source,
                         "mass_kg": p.aircraft.mass.mass_kg, "cg_m": list(p.aircraft.mass.cg_m)},
            "condition": p.condition.describe(),
            "converged": self.success,
            "status": self.reason,
            "status_code": self.status,
            "message": self.message,
            "iterations": self.nit,
            "residual_norm": self.residual_norm,
            "epsilon": r.options.get("epsilon"),
            "variables": self.variables,
            "residuals": self.residuals,
            "outputs": self.outputs,
            "settled_state": op.states,
            "operating_point": op.to_dict(),
            "trim_axes": [{"variable": a.variable, "drives": a.drives, "target": a.target, "balances": a.balances}
                          for a in p.axes],
            "solver": {k: v for k, v in r.options.items() if k not in ("callback", "initial_state")},
            "integrator": {**p.settings.to_dict(), "dt_s": sim.dt_for(p.rotor_speed(self.x)),
                           "rotor_speed_rad_s": p.rotor_speed(self.x) * sim.gear_main},
            "simulations": self.nfev,
            "rhs_evaluations": self.nrhs,
            "elapsed_s": float(r.elapsed_s),
            "warnings": self.warnings,
        }
        units = {s.display_key: s.display_unit for s in self.variable_signals}
        units |= {s.key: s.unit for s in p.residual_signals}
        units |= {s.display_key: s.display_unit for s in sim.output_signals if s.display_key in d["outputs"]}
        units[S.TOTAL_POWER.key] = S.TOTAL_POWER.unit
        units |= {s.key: s.unit for s in sim.state_signals}
        units |= {_key(s.name, s.unit): s.unit for s in S.CONTROLS}
        d["units"] = units
        if include_history:
            d["history"] = self.history
        return to_jsonable(d)

    def __repr__(self) -> str:
        head = (f"RotorcraftTrimResult(success={self.success}, reason={self.reason!r}, nit={self.nit}, "
                f"residual_norm={self.residual_norm:.3e}, nfev={self.nfev})")
        body = [f"  message: {self.message}"]
        body += [f"  {k} = {v:.6g}" for k, v in self.variables.items()]
        return "\n".join([head, *body])


def _display(signals: Sequence[S.Signal], values) -> dict[str, float]:
    return {s.display_key: float(v) * s.display_factor for s, v in zip(signals, values, strict=True)}


# ------------------------------------------------------------------------------------------- front door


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
    res = solve(problem, x0, epsilon=epsilon, max_iterations=max_iterations, **options)
    out = RotorcraftTrimResult(result=res, problem=problem)
    if raise_on_failure and not out.success:
        raise TrimFailure(out)
    return out


@dataclass(frozen=True)
class TrimSet:
    """What a trim solves (:func:`resolve_trim_set`): the aircraft as trimmed, the variables and residuals,
    a zero start's guess (display units: deg, m/s) and the autorotation form."""

    #: the aircraft as trimmed (in autorotation: engine off, :func:`autorotating`)
    aircraft: Aircraft
    #: the trim variables and what each drives
    axes: tuple[TrimAxis, ...]
    #: the residuals: names of averaged outputs, as many as ``axes``
    residuals: tuple[str, ...]
    #: a zero start's guess ``((variable, display value), ...)``: autorotation's :data:`AUTOROTATION_GUESS`
    guess: tuple[tuple[str, float], ...] = ()
    #: False, ``"descent"`` (the descent rate the seventh variable) or ``"rotor_speed"``
    autorotation: bool | str = False


def resolve_trim_set(aircraft: Aircraft, axes: Sequence[TrimAxis] | None = None,
                     residuals: Sequence[str] | None = None, autorotation: bool | str = False) -> TrimSet:
    """The one resolution of a trim's variables and residuals (:func:`trim` and the sweeps use it).

    ``axes`` and ``residuals`` as given, else the aircraft's declared ``[trim]`` set (:func:`declared_axes`:
    the paper's six for most). With ``autorotation`` (True or ``"descent"``: the descent rate, ``climb``
    [m/s], is the seventh variable; ``"rotor_speed"``: the rotor speed [rad/s] at the given descent) the
    aircraft is the engine-off one, the seventh variable and ``omega_dot`` are appended to the declared set
    (autorotation sets them: ``axes`` must not be given) and the guess is :data:`AUTOROTATION_GUESS` (its
    descent left out for the rotor-speed form). ``TypeError`` names what is wrong.
    """
    if not (isinstance(autorotation, bool | np.bool_) or autorotation in AUTOROTATION_FORMS):
        raise TypeError(f"autorotation = {autorotation!r}: must be True, False or one of "
                        f"{', '.join(repr(f) for f in AUTOROTATION_FORMS)} (what the seventh variable is)")
    if axes is None:
        axes, residuals = declared_axes(aircraft)
    elif autorotation:
        raise TypeError("autorotation sets the axes and residuals: leave axes and residuals out")
    if residuals is None:
        residuals = DEFAULT_RESIDUALS
    axes = tuple(axes)
    for a in axes:
        if not isinstance(a, TrimAxis):
            raise TypeError(f"axes: {a!r} is not a TrimAxis")
    residuals = tuple(str(r) for r in residuals)
    if not autorotation:
        return TrimSet(aircraft, axes, residuals)
    form = "rotor_speed" if autorotation == "rotor_speed" else "descent"
    seventh = (AUTOROTATION_ROTOR_SPEED_AXES if form == "rotor_speed" else AUTOROTATION_AXES)[-1]
    guess = tuple((k, float(v)) for k, v in AUTOROTATION_GUESS.items() if not (form == "rotor_speed" and k == "climb"))
    return TrimSet(autorotating(aircraft), (*axes, seventh), (*residuals, AUTOROTATION_RESIDUALS[-1]), guess, form)


def declared_axes(aircraft: Aircraft) -> tuple[tuple[TrimAxis, ...], tuple[str, ...]]:
    """The trim axes and residuals that ``aircraft`` declares in its ``[trim]`` table
    (:func:`rotortrim.problems.configuration.axis_specs`); the paper's six give :data:`DEFAULT_AXES`."""
    specs, residuals = axis_specs(aircraft)
    axes = tuple(TrimAxis(*spec) for spec in specs)
    return (DEFAULT_AXES if axes == DEFAULT_AXES else axes), residuals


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
    "AUTOROTATION_AXES",
    "AUTOROTATION_FORMS",
    "AUTOROTATION_GUESS",
    "AUTOROTATION_RESIDUALS",
    "AUTOROTATION_ROTOR_SPEED_AXES",
    "ROTOR_SPEED_AXIS",
    "ROTOR_SPEED_SETTINGS",
    "DEFAULT_AXES",
    "DEFAULT_RESIDUALS",
    "RESIDUAL_NAMES",
    "REASON_ON_STOP",
    "SOLVER_DEFAULTS",
    "STATUS_ON_STOP",
    "VARIABLE_NAMES",
    "OperatingPoint",
    "RotorcraftTrim",
    "RotorcraftTrimResult",
    "SettledState",
    "TrimAxis",
    "TrimFailure",
    "TrimSet",
    "TrimSettings",
    "autorotating",
    "check_rotor_speed_axes",
    "declared_axes",
    "glauert_inflow",
    "resolve_aircraft",
    "resolve_condition",
    "resolve_trim_set",
    "trim",
]
