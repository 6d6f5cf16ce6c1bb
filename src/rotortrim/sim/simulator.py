"""Hold-mode and free-flight runs of the built-in model: single runs with time histories, and batches.

A :class:`Simulator` wraps a packed aircraft with an integration method and a time step of
``2 pi / (Omega * steps_per_rev)`` (a whole number of steps per main-rotor revolution, default 36, i.e.
10 deg of azimuth), so averaging windows are whole revolutions.
"""

from __future__ import annotations

import math
import numbers
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotortrim import signals as S
from rotortrim._io import atomic_write
from rotortrim.aircraft.definition import Aircraft
from rotortrim.model import layout as L
from rotortrim.model.pack import PackedModel, pack
from rotortrim.sim.condition import FlightCondition, real_number
from rotortrim.sim.kernels import METHODS, N_STAGES_MAX, batch_kernel, run_kernel

_announced: set = set()


def announce_compile(kernel) -> None:
    """Say once per kernel, on stderr, that it is being compiled when numba's cache does not hold it yet."""
    if kernel in _announced:
        return
    _announced.add(kernel)
    try:  # numba internals; absence of the index file = not cached yet
        cached = os.path.exists(kernel._cache._cache_file._index_path)
    except AttributeError:
        cached = True
    if not cached and not kernel.signatures:
        print("rotortrim: compiling the model kernels (first run only, cached afterwards; ~1 min)...", file=sys.stderr)


def controls_array(controls: Mapping[str, float] | np.ndarray | None) -> np.ndarray:
    """Pilot controls [rad] from a dict ``{name: deg}`` of :data:`rotortrim.signals.CONTROLS` names (a
    ``_deg`` suffix allowed) or an array in rad in that order; ``None`` gives zeros."""
    u = np.zeros(L.N_U)
    names = [c.name for c in S.CONTROLS]
    if controls is None:
        return u
    if isinstance(controls, Mapping):
        for k, v in controls.items():
            name = str(k).removesuffix("_deg")
            if name not in names:
                raise ValueError(f"control {k!r}: unknown; allowed: {', '.join(names)} (degrees)")
            u[names.index(name)] = math.radians(real_number(v, f"control {k}"))
        return u
    arr = np.asarray(controls, dtype=float).reshape(-1)
    if arr.size != L.N_U or not np.all(np.isfinite(arr)):
        raise ValueError(f"controls = {arr.tolist()}: must be {L.N_U} finite values in rad ({', '.join(names)})")
    u[:] = arr
    return u


@dataclass
class SimulationResult:
    """One run: settled final state, outputs averaged over the last whole revolutions, optional history."""

    state: np.ndarray
    averages: np.ndarray
    rhs_evaluations: int
    dt_s: float
    state_signals: tuple[S.Signal, ...]
    output_signals: tuple[S.Signal, ...]
    history: np.ndarray | None = None  # (n_steps + 1, n_x + n_y), at the start of every step
    hold: bool = True
    meta: dict = field(default_factory=dict)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state vector's entries (:mod:`rotortrim.signals`)."""
        return tuple(s.name for s in self.state_signals)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the output vector's entries (:mod:`rotortrim.signals`)."""
        return tuple(s.name for s in self.output_signals)

    @property
    def accelerations(self) -> np.ndarray:
        """Averaged udot, vdot, wdot [m/s^2], pdot, qdot, rdot [rad/s^2]."""
        return self.averages[:6]

    def state_named(self) -> dict[str, float]:
        """The final state ``{SI key: value}`` (``u_m_s``, ``theta_rad``, ``main.inflow_m_s`` ...)."""
        return {s.key: float(v) for s, v in zip(self.state_signals, self.state, strict=True)}

    def averages_named(self) -> dict[str, float]:
        """The averaged outputs ``{SI key: value}`` (``udot_m_s2``, ``main.thrust_N`` ...)."""
        return {s.key: float(v) for s, v in zip(self.output_signals, self.averages, strict=True)}

    @property
    def time_s(self) -> np.ndarray:
        if self.history is None:
            raise ValueError("this run was made with record=False: no time history")
        return np.arange(self.history.shape[0]) * self.dt_s

    def average(self, name: str) -> float:
        """The averaged output called ``name`` (its name or SI key, e.g. ``"main.thrust"``) in SI."""
        return float(self.averages[S.find(self.output_signals, name).index])

    def csv_columns(self) -> tuple[list[str], np.ndarray]:
        """Unique column keys (each with its SI unit) and the columns of the time history: time, every
        state, then every output that is not also a state (the rotors' induced velocity is both)."""
        if self.history is None:
            raise ValueError("this run was made with record=False: no time history")
        n_x = len(self.state_signals)
        state_names = set(self.state_names)
        keep = [j for j, s in enumerate(self.output_signals) if s.name not in state_names]
        keys = ["t_s", *(s.key for s in self.state_signals), *(self.output_signals[j].key for j in keep)]
        data = np.column_stack([self.time_s, self.history[:, :n_x], self.history[:, n_x + np.array(keep, dtype=int)]])
        return keys, data

    def to_csv(self, path: str | Path) -> None:
        """Write the time history (SI, rad) as CSV; written to a temporary file and renamed (never half-written)."""
        if self.history is None:
            raise ValueError("this run was made with record=False: no time history")
        path = Path(path)
        keys, data = self.csv_columns()
        header = ",".join(keys)
        atomic_write(path, lambda fh: np.savetxt(fh, data, delimiter=",", header=header, comments="", fmt="%.10g"))


@dataclass
class BatchResult:
    states: np.ndarray  # (n_runs, n_x) final states
    averages: np.ndarray  # (n_runs, n_y)
    rhs_evaluations: np.ndarray  # (n_runs,)
    finite: np.ndarray  # (n_runs,) bool


class Simulator:
    """Time-domain runs of one aircraft.

    Parameters
    ----------
    aircraft : Aircraft or PackedModel
    method : "rk3" (default, Bogacki-Shampine as Simulink ode3), "rk4" or "euler"
    steps_per_rev : integration steps per main-rotor revolution (default 36, 10 deg of azimuth)
    """

    def __init__(self, aircraft: Aircraft | PackedModel, method: str = "rk3", steps_per_rev: int = 36):
        if method not in METHODS:
            raise ValueError(f"method {method!r}: unknown; allowed: {', '.join(METHODS)}")
        if isinstance(steps_per_rev, bool) or not isinstance(steps_per_rev, numbers.Integral) or not (
            4 <= steps_per_rev <= 3600
        ):
            raise ValueError(f"steps_per_rev = {steps_per_rev!r}: must be an integer in 4..3600")
        self.packed = aircraft if isinstance(aircraft, PackedModel) else pack(aircraft)
        self.method = method
        self.steps_per_rev = int(steps_per_rev)
        p = self.packed
        gear0 = p.rp[0, L.R_GEAR] if p.rp.shape[0] else 1.0
        self.omega_main_rad_s = p.omega_ref_rad_s * gear0
        self.dt_s = 2.0 * math.pi / (self.omega_main_rad_s * steps_per_rev)
        self.state_signals, self.output_signals = p.state_signals, p.output_signals
        self.model = (p.rp, p.bp, p.st, p.sp, p.fp, p.mp, p.dp, p.af_data, p.af_grid)
        max_nb = int(p.rp[:, L.R_NB].max()) if p.rp.shape[0] else 1
        max_st = int(p.st.shape[2]) if p.rp.shape[0] else 1
        self.n_work = L.W_BLADE * max_nb + 2 * max_nb + max_st + 8  # rotor_loads' scratch (tip loss per station)

    @property
    def aircraft(self) -> Aircraft:
        return self.packed.aircraft

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state vector's entries, in order (:mod:`rotortrim.signals`)."""
        return tuple(s.name for s in self.state_signals)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the output vector's entries, in order (:mod:`rotortrim.signals`)."""
        return tuple(s.name for s in self.output_signals)

    @property
    def n_states(self) -> int:
        return self.packed.n_states

    @property
    def n_outputs(self) -> int:
        return self.packed.n_outputs

    def initial_state(
        self,
        condition: FlightCondition,
        pitch_rad: float = 0.0,
        roll_rad: float = 0.0,
        rates_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0),
        internal: np.ndarray | None = None,
    ) -> np.ndarray:
        """State vector for a flight condition and attitude.

        Rotor states start at rest (zero flap, zero inflow) unless ``internal`` (a previous state vector,
        for instance a settled one) supplies everything after the body states.
        """
        x = np.zeros(self.n_states)
        if internal is not None:
            x[L.N_BODY_STATES :] = internal[L.N_BODY_STATES :]
        else:
            x[L.X_OMEGA] = self.packed.omega_ref_rad_s
        x[0:3] = condition.velocity_body(pitch_rad, roll_rad)
        x[3:6] = rates_rad_s
        x[L.X_PHI], x[L.X_THETA] = roll_rad, pitch_rad
        x[L.X_D] = -condition.altitude_m
        return x

    def _windows(self, revolutions: float, average_revolutions: float) -> tuple[int, int]:
        n_steps = self.steps(revolutions)
        n_avg = self.steps(average_revolutions, "average_revolutions")
        if n_avg > n_steps:
            raise ValueError(f"average_revolutions = {average_revolutions}: exceeds revolutions = {revolutions}")
        return n_steps, n_avg

    def _check_states(self, x: np.ndarray) -> None:
        if x.shape[-1] != self.n_states:
            raise ValueError(
                f"state vector of length {x.shape[-1]}: this aircraft has {self.n_states} states "
                f"({', '.join(s.name for s in self.state_signals[:3])}, ...); use Simulator.initial_state"
            )
        if not np.all(np.isfinite(x)):
            raise ValueError("state vector holds non-finite values")

    def steps(self, revolutions: float, name: str = "revolutions") -> int:
        """Whole integration steps in ``revolutions`` main-rotor revolutions (``name`` is for the message)."""
        n = revolutions * self.steps_per_rev
        if not math.isfinite(n) or abs(n - round(n)) > 1e-9 or n < 1:
            raise ValueError(f"{name} = {revolutions}: must be a positive multiple of 1/{self.steps_per_rev}")
        return int(round(n))

    def run(
        self,
        x0: np.ndarray,
        controls: dict[str, float] | np.ndarray | None,
        condition: FlightCondition,
        revolutions: float = 12,
        average_revolutions: float = 2,
        hold: bool = True,
        record: bool = False,
    ) -> SimulationResult:
        """One run from ``x0`` (copied) for ``revolutions`` main-rotor revolutions."""
        n_steps, n_avg = self._windows(revolutions, average_revolutions)
        x = np.array(x0, dtype=float)
        self._check_states(x)
        announce_compile(run_kernel)
        u = controls_array(controls)
        en = condition.environment()
        nx, ny = self.n_states, self.n_outputs
        rec = np.zeros((n_steps + 1, nx + ny)) if record else np.zeros((0, 0))
        s = np.zeros((N_STAGES_MAX + 1, nx))
        y_avg = np.zeros(ny)
        n = run_kernel(
            x, u, en, hold, METHODS[self.method], self.dt_s, n_steps, n_avg, self.model,
            y_avg, rec, s[:N_STAGES_MAX], s[N_STAGES_MAX], np.zeros(ny), np.zeros(self.n_work),
        )
        return SimulationResult(
            state=x, averages=y_avg, rhs_evaluations=abs(n), dt_s=self.dt_s,
            state_signals=self.state_signals, output_signals=self.output_signals,
            history=rec if record else None, hold=hold,
            meta={"finite": n >= 0, "controls_rad": u, "condition": condition.to_dict()},
        )

    def run_batch(
        self,
        x0: np.ndarray,
        controls: np.ndarray,
        environment: np.ndarray,
        revolutions: float = 12,
        average_revolutions: float = 2,
        hold: bool = True,
    ) -> BatchResult:
        """Independent runs, one per row of ``x0`` (n, n_x), ``controls`` (n, 4) [rad] and
        ``environment`` (n, 3), spread over the cores (numba ``prange``)."""
        n_steps, n_avg = self._windows(revolutions, average_revolutions)
        x = np.array(x0, dtype=float, order="C", ndmin=2)
        self._check_states(x)
        announce_compile(batch_kernel if x.shape[0] > 1 else run_kernel)
        n = x.shape[0]
        try:
            u = np.ascontiguousarray(np.broadcast_to(np.asarray(controls, dtype=float), (n, L.N_U)))
            en = np.ascontiguousarray(np.broadcast_to(np.asarray(environment, dtype=float), (n, L.N_EN)))
        except ValueError as exc:
            raise ValueError(
                f"controls must be (n, {L.N_U}) rad and environment (n, {L.N_EN}) for {n} runs: {exc}"
            ) from None
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(en))):
            raise ValueError("controls and environment must be finite")
        ny = self.n_outputs
        y = np.zeros((n, 2 * ny))
        n_rhs = np.zeros(n, dtype=np.int64)
        scratch = np.zeros((n, N_STAGES_MAX + 1, self.n_states))
        work = np.zeros((n, self.n_work))
        if n == 1:
            # one run: no thread pool (its start-up costs more than the run on a loaded machine)
            s = scratch[0]
            n_rhs[0] = run_kernel(
                x[0], u[0], en[0], hold, METHODS[self.method], self.dt_s, n_steps, n_avg, self.model,
                y[0, :ny], np.zeros((0, 0)), s[:N_STAGES_MAX], s[N_STAGES_MAX], y[0, ny:], work[0],
            )
        else:
            batch_kernel(
                x, u, en, hold, METHODS[self.method], self.dt_s, n_steps, n_avg, self.model, y, n_rhs, scratch, work
            )
        return BatchResult(states=x, averages=y[:, :ny].copy(), rhs_evaluations=np.abs(n_rhs), finite=n_rhs >= 0)
