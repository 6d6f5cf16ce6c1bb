"""JSBSim in hold mode: a :class:`~rotortrim.solver.TrimProblem` over a ``jsbsim.FGFDMExec``.

Hold mode switches JSBSim's four integrators off (``simulation/integrator/rate/rotational``,
``.../rate/translational``, ``.../position/rotational``, ``.../position/translational`` set to 0, JSBSim's
``eNone``): the body's velocities, rates, attitude and position stay at their initial conditions while every
other model keeps running - the flight control system with its lags, the engine, the rotor's own speed and
inflow, the governor. The accelerations JSBSim computes from the forces (``accelerations/udot-ft_sec2`` ...)
are averaged over whole rotor revolutions after the model's transients have settled; the trim drives their
average to zero. Nothing in JSBSim or the aircraft's files is changed: the adapter only sets properties.

One run of :meth:`JSBSimTrimProblem.evaluate` (per row of ``X``):

1. ``reset_to_initial_conditions(0)`` - every model state (FCS filters and integrators, rotor speed) back
   to the aircraft's initial values, so that rows never influence one another;
2. the mapping's ``[set]`` properties, the flight condition as initial conditions (altitude, body velocities
   from speed, climb and sideslip at the trial attitude, zero body rates), the trim variables;
3. ``run_ic()``, integrators off, ``settle_s`` of hold mode, then the averaging window(s);
4. the residuals: the window averages in SI (or, with ``extrapolate = "aitken"``, the limit of a slow
   single-mode decay seen in three windows - see :class:`~rotortrim.adapters.mapping.Timing`).

Units: the trim variables are in their properties' units (the mapping says which); the residuals are SI
(m/s^2, rad/s^2); the flight condition is a :class:`rotortrim.condition.FlightCondition` (SI).
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim.adapters.mapping import (
    FT_TO_M,
    ROTOR_SPEED_UNITS,
    AdapterUnavailable,
    Mapping,
    MappingError,
    ModelError,
    builtin_mapping_path,
    load_mapping,
)
from rotortrim.condition import FlightCondition
from rotortrim.solver import Evaluation, TrimProblem, TrimResult, solve

__all__ = [
    "INTEGRATORS",
    "JSBSimTrimProblem",
    "Table2D",
    "free_flight",
    "jsbsim_mapping",
    "load_fdm",
    "messages_to_stderr",
    "read_table_functions",
    "trim_jsbsim",
]

#: The four integrator selectors of JSBSim's FGPropagate; 0 (``eNone``) suspends the integration.
INTEGRATORS = (
    "simulation/integrator/rate/rotational",
    "simulation/integrator/rate/translational",
    "simulation/integrator/position/rotational",
    "simulation/integrator/position/translational",
)
KT_TO_M_S = 1852.0 / 3600.0
#: Frames of the canonical run that precedes every reset (see JSBSimTrimProblem._start).
_CANONICAL_FRAMES = 24


def _jsbsim():
    try:
        import jsbsim
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise AdapterUnavailable(
            f"the JSBSim adapter needs the 'jsbsim' package ({exc}); install it with pip install 'rotortrim[jsbsim]'"
        ) from None
    _log_to_stderr(jsbsim)
    return jsbsim


_STDERR_LOGGER: dict[int, Any] = {}


def _log_to_stderr(jsbsim) -> None:
    """Give this thread's JSBSim a logger that writes its records to file descriptor 2 (JSBSim 1.3's default
    logger prints them on Python's standard output, where they break a result written there; the logger is
    per thread). Older JSBSim without loggers writes through C's stdout: :func:`messages_to_stderr`."""
    base = getattr(jsbsim, "FGLogger", None)
    if base is None or not hasattr(jsbsim, "set_logger"):
        return
    import threading

    key = threading.get_ident()
    if key in _STDERR_LOGGER and jsbsim.get_logger() is _STDERR_LOGGER[key]:
        return

    class StderrLogger(base):  # type: ignore[misc, valid-type]
        """JSBSim's log records, each written whole to standard error when JSBSim ends it."""

        def __init__(self):
            super().__init__()
            self.parts: list[str] = []

        def set_level(self, level) -> None:
            self.parts.clear()

        def file_location(self, filename: str, line: int) -> None:
            self.parts.append(f"{filename}:{line}: ")

        def message(self, message: str) -> None:
            self.parts.append(message)

        def format(self, format) -> None:  # colours and emphasis: not on a plain stream
            pass

        def flush(self) -> None:
            text, self.parts = "".join(self.parts), []
            if text:
                with contextlib.suppress(OSError):
                    os.write(2, text.encode("utf-8", "replace"))

    logger = StderrLogger()
    jsbsim.set_logger(logger)
    _STDERR_LOGGER[key] = logger


@contextlib.contextmanager
def _captured_output() -> Iterator[list[str]]:
    """Redirect the C-level stdout and stderr (JSBSim prints its banner and load messages there) into a
    temporary file; the list yielded receives the captured text when the block ends."""
    out: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        try:
            import sys

            sys.stdout.flush()
            sys.stderr.flush()
            saved = (os.dup(1), os.dup(2))
        except (OSError, ValueError):  # no real file descriptors (an embedding host): do not capture
            yield out
            return
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield out
        finally:
            _flush_c_streams()  # JSBSim's std::cout goes through C stdio's buffer: empty it here
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            tmp.seek(0)
            out.append(tmp.read().decode("utf-8", "replace"))


@contextlib.contextmanager
def messages_to_stderr() -> Iterator[None]:
    """While the block runs, JSBSim's messages go to standard error: its log records through a logger of
    ours (:func:`_log_to_stderr`: file descriptor 2), and whatever is written on the C-level standard output
    (file descriptor 1, made standard error) meanwhile. So a run-time message (``ERROR: unable to open the
    file ...csv`` of an aircraft's ``<output>``, a trim's notice) goes where diagnostics go and never into a
    result written on standard output (``--json -``). Python's own buffered output is flushed before, C
    stdio's before standard output comes back. Without real file descriptors (an embedding host) the
    descriptors are left alone."""
    import sys

    _jsbsim()  # this thread's logger

    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        _flush_c_streams()
        os.dup2(saved, 1)
        os.close(saved)


def _flush_c_streams() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):  # no C library to call: nothing buffered we can reach
        pass


def jsbsim_mapping(model: str | Mapping) -> Mapping:
    """The mapping of ``model``: a :class:`Mapping`, a path to a TOML file, or a built-in name (``"ah1s"``).

    Raises
    ------
    MappingError
        Not a JSBSim mapping, or no such file / built-in mapping.
    """
    if isinstance(model, Mapping):
        m = model
    else:
        text = str(model)
        m = load_mapping(text) if (text.endswith(".toml") or os.sep in text) else load_mapping(builtin_mapping_path(text))
    if m.kind != "jsbsim":
        raise MappingError(f"{m.source}: model.kind is {m.kind!r}; the JSBSim adapter needs 'jsbsim'")
    return m


def load_fdm(aircraft: str, root: str | None = None, dt_s: float | None = None):
    """Load a JSBSim aircraft quietly.

    Parameters
    ----------
    aircraft : str
        Aircraft name (folder under ``root/aircraft``).
    root : str, optional
        JSBSim root folder; default the one of the installed package (``jsbsim.get_default_root_dir()``).
    dt_s : float, optional
        Integration step [s]; default the aircraft's / JSBSim's (1/120 s).

    Returns
    -------
    jsbsim.FGFDMExec

    Raises
    ------
    ModelError
        The aircraft does not load (the message quotes JSBSim's own last lines).
    """
    jsbsim = _jsbsim()
    root = root or jsbsim.get_default_root_dir()
    if not Path(root, "aircraft", aircraft).is_dir():
        raise ModelError(f"JSBSim aircraft {aircraft!r}: no folder {str(Path(root, 'aircraft', aircraft))!r}")
    with _captured_output() as log:
        fdm = jsbsim.FGFDMExec(str(root), None)
        fdm.set_debug_level(0)
        err: Exception | None
        try:
            ok = fdm.load_model(aircraft)
        except Exception as exc:  # JSBSim raises BaseError / RuntimeError on a broken file
            ok, err = False, exc
        else:
            err = None
    if not ok:
        tail = " | ".join(line.strip() for line in "".join(log).splitlines() if line.strip())[-400:]
        why = f"{err}" if err is not None else (tail or "load_model returned false")
        raise ModelError(f"JSBSim aircraft {aircraft!r} does not load: {why}")
    if dt_s is not None:
        fdm.set_dt(float(dt_s))
    return fdm


class JSBSimTrimProblem(TrimProblem):
    """Hold-mode trim problem over a JSBSim aircraft (see the module docstring for one run).

    Parameters
    ----------
    mapping : Mapping or str
        The mapping (:func:`jsbsim_mapping` accepts a file or a built-in name such as ``"ah1s"``).
    condition : FlightCondition
        Speed, lateral speed, climb [m/s], sideslip [deg] and altitude [m] of the steady flight; the air is
        JSBSim's own standard atmosphere (density and temperature overrides are refused).
    fdm : jsbsim.FGFDMExec, optional
        An exec already loaded with the mapping's aircraft; default one is loaded.

    Raises
    ------
    ModelError
        The aircraft does not load, or a mapped property does not exist in it.
    ValueError
        A density / temperature override or a turn in ``condition`` (what the runs cannot apply).
    """

    def __init__(self, mapping: Mapping | str, condition: FlightCondition | None = None, fdm: Any = None):
        self.mapping = jsbsim_mapping(mapping)
        self.condition = condition if condition is not None else FlightCondition()
        if self.condition.density_kg_m3 is not None or self.condition.temperature_K is not None:
            raise ValueError("FlightCondition.density_kg_m3 / temperature_K: a JSBSim model uses its own "
                             "atmosphere; give the altitude only")
        turn = [f for f in ("turn_rate_deg_s", "bank_deg") if getattr(self.condition, f) not in (None, 0.0)]
        if turn:  # the runs hold p = q = r = 0: a turn would be echoed and flown level
            raise ValueError(f"FlightCondition.{turn[0]} = {getattr(self.condition, turn[0]):g}: the JSBSim "
                             "adapter trims straight flight only (its runs hold the body rates at zero); "
                             "allowed: speed, lateral speed, climb or flight path, sideslip, altitude")
        m = self.mapping
        self.fdm = fdm if fdm is not None else load_fdm(m.model["aircraft"], m.model.get("root"), m.timing.dt_s)
        self.variables = tuple(v.to_variable() for v in m.variables)
        self.residuals = tuple(r.to_residual() for r in m.residuals)
        self._check_properties()
        pm = self.fdm.get_property_manager()
        self._res_nodes = [pm.get_node(r.source, False) for r in m.residuals]
        self._res_factor = np.array([r.factor for r in m.residuals])
        self._out_nodes = [(name, pm.get_node(name, False)) for name in m.outputs]
        self._rpm_node = pm.get_node(m.timing.rotor_speed, False) if m.timing.rotor_speed else None
        self._integrator_defaults = {p: self.fdm.get_property_value(p) for p in INTEGRATORS}
        self.dt = float(self.fdm.get_delta_t())
        self._check_steps()
        self._check_airborne()

    def _check_steps(self) -> None:
        """The settling in the model's own step (``dt_s`` not given: the aircraft file's) within
        ``limits.INPUTS['mapping_run_steps']``, before any run."""
        t, lim = self.mapping.timing, limits.INPUTS["mapping_run_steps"]
        steps = t.settle_s / self.dt if self.dt > 0 else math.inf
        if not lim.contains(max(steps, 1.0)):
            raise ModelError(f"{self.mapping.source}: timing.settle_s {t.settle_s:g} s in JSBSim's step of "
                             f"{self.dt:g} s is {steps:.4g} steps a run: {lim.problem(steps)}")

    def _check_airborne(self) -> None:
        """A flight trim of an aircraft standing on its gear is meaningless (the ground reaction balances it):
        refuse an altitude at which JSBSim puts the gear on its terrain (elevation 0), before any run."""
        pm = self.fdm.get_property_manager()
        if not pm.hasNode("gear/wow"):
            return
        self.fdm.set_property_value("ic/h-sl-ft", self.condition.altitude_m / FT_TO_M)
        with messages_to_stderr():
            self.fdm.run_ic()
        if self.fdm.get_property_value("gear/wow") > 0.5:
            raise ValueError(
                f"FlightCondition.altitude_m = {self.condition.altitude_m:g}: the {self.mapping.model['aircraft']} "
                "stands on its gear there (JSBSim's terrain is at 0 m); a flight trim needs it airborne: give an "
                "altitude of a few metres or more, e.g. 300 m (1000 ft)"
            )

    # ------------------------------------------------------------------------------------------ checks
    def _check_properties(self) -> None:
        pm = self.fdm.get_property_manager()
        m = self.mapping
        need = [(f"variables ({v.name!r}).property", v.target) for v in m.variables if v.target]
        need += [(f"residuals ({r.name!r}).property", r.source) for r in m.residuals]
        need += [(f"set.{k!r}", k) for k in m.set_values]
        need += [(f"outputs[{i}]", o) for i, o in enumerate(m.outputs)]
        if m.timing.rotor_speed:
            need.append(("timing.rotor_speed", m.timing.rotor_speed))
        need += [("hold mode", p) for p in INTEGRATORS]
        missing = [f"{where} = {prop!r}" for where, prop in need if not pm.hasNode(prop)]
        if missing:
            raise ModelError(f"{m.source}: JSBSim aircraft {m.model['aircraft']!r} has no property "
                             + "; no property ".join(missing))

    # ---------------------------------------------------------------------------------------- one run
    def _start(self, x: np.ndarray) -> None:
        """Reset, apply settings, flight condition and trim variables, run_ic, integrators off.

        ``reset_to_initial_conditions`` does not reset every hidden state (the rotor's induced inflow, for
        one, carries over from the previous run), so the reset is preceded by a short canonical run at the
        mapping's initial values: after it, a run depends on its own ``x`` only (measured: identical
        residuals to the last bit whatever ran before).
        """
        self._reset_and_apply(np.array(self.mapping.initial_guess(), dtype=float))
        self._advance(_CANONICAL_FRAMES, math.inf)
        self._reset_and_apply(x)

    def _reset_and_apply(self, x: np.ndarray) -> None:
        fdm, m, c = self.fdm, self.mapping, self.condition
        fdm.reset_to_initial_conditions(0)
        for p, v in self._integrator_defaults.items():
            fdm.set_property_value(p, v)
        for k, v in m.set_values.items():
            fdm.set_property_value(k, float(v))
        theta = phi = 0.0
        for var, val in zip(m.variables, x, strict=True):
            if var.attitude == "theta":
                theta = float(val)
            elif var.attitude == "phi":
                phi = float(val)
        uvw = c.velocity_body(theta, phi) / FT_TO_M
        ic = {"ic/h-sl-ft": c.altitude_m / FT_TO_M, "ic/psi-true-rad": 0.0, "ic/theta-rad": theta,
              "ic/phi-rad": phi, "ic/u-fps": uvw[0], "ic/v-fps": uvw[1], "ic/w-fps": uvw[2],
              "ic/p-rad_sec": 0.0, "ic/q-rad_sec": 0.0, "ic/r-rad_sec": 0.0}
        for k, v in ic.items():
            fdm.set_property_value(k, float(v))
        self._set_controls(x)
        if not fdm.run_ic():
            raise RuntimeError("JSBSim run_ic() failed")
        self._set_controls(x)
        for p in INTEGRATORS:
            fdm.set_property_value(p, 0.0)

    def _set_controls(self, x: np.ndarray) -> None:
        for var, val in zip(self.mapping.variables, x, strict=True):
            if var.target:
                self.fdm.set_property_value(var.target, float(val))

    def _period(self) -> float:
        t = self.mapping.timing
        if t.period_s is not None:
            return t.period_s
        assert self._rpm_node is not None  # without period_s the mapping names the rotor speed (jsbsim_mapping)
        speed = self._rpm_node.get_double_value() * ROTOR_SPEED_UNITS[t.rotor_speed_unit]  # rad/s
        if not (math.isfinite(speed) and speed > 1e-3):
            raise RuntimeError(f"rotor speed {t.rotor_speed!r} = {self._rpm_node.get_double_value()!r} "
                               f"{t.rotor_speed_unit} at the end of the settling: no revolution period")
        return 2.0 * math.pi / speed

    def _window(self, n: int, deadline: float) -> tuple[np.ndarray, float]:
        """Run ``n`` steps and return the mean of the residual sources (model units) and of the rotor speed."""
        fdm, nodes = self.fdm, self._res_nodes
        acc = np.zeros(len(nodes))
        rpm = 0.0
        for k in range(n):
            if not fdm.run():
                raise RuntimeError("JSBSim run() returned false (the simulation stopped)")
            acc += [nd.get_double_value() for nd in nodes]
            if self._rpm_node is not None:
                rpm += self._rpm_node.get_double_value()
            if k % 2048 == 0 and time.monotonic() > deadline:
                raise TimeoutError(f"a JSBSim run took longer than timeout_s = {self.mapping.timing.timeout_s:g} s")
        return acc / n, rpm / n

    def _advance(self, n: int, deadline: float) -> None:
        fdm = self.fdm
        for k in range(n):
            if not fdm.run():
                raise RuntimeError("JSBSim run() returned false (the simulation stopped)")
            if k % 2048 == 0 and time.monotonic() > deadline:
                raise TimeoutError(f"a JSBSim run took longer than timeout_s = {self.mapping.timing.timeout_s:g} s")

    def run(self, x) -> tuple[np.ndarray, dict]:
        """One hold-mode run at ``x`` (variables' units): residuals (SI) and outputs.

        Returns
        -------
        residuals : ndarray, shape (n_residuals,)
        outputs : dict
            ``rotor_speed_rad_s`` (mean over the last window), ``period_s``, ``window_revolutions``,
            ``settle_drift`` (norm of the change of the residuals between the last two windows, SI;
            ``aitken`` only), ``decay_ratio`` and ``decay_time_s`` of the extrapolated mode (``nan`` where
            none was extrapolated) and each mapped output property.

        JSBSim's own messages during the run go to standard error (:func:`messages_to_stderr`).
        """
        with messages_to_stderr():
            return self._run(np.asarray(x, dtype=float))

    def _run(self, x: np.ndarray) -> tuple[np.ndarray, dict]:
        t = self.mapping.timing
        deadline = time.monotonic() + t.timeout_s
        self._start(x)
        dt = self.dt
        if t.extrapolate == "aitken":
            m = max(1, round(t.extrapolate_spacing_s / dt))
            first = max(0, round(t.settle_s / dt) - 2 * m)
        else:
            m, first = 0, round(t.settle_s / dt)
        self._advance(first, deadline)
        period = self._period()
        n_avg = max(1, round(t.average_revolutions * period / dt))
        windows, rpms = [], []
        for k in range(3 if t.extrapolate == "aitken" else 1):
            if k:
                self._advance(m - n_avg, deadline) if m > n_avg else None
            a, r = self._window(n_avg, deadline)
            windows.append(a * self._res_factor)
            rpms.append(r)
        out: dict[str, Any] = {"period_s": period, "window_revolutions": n_avg * dt / period,
                               "decay_ratio": math.nan, "decay_time_s": math.nan, "settle_drift": math.nan}
        res = windows[-1]
        if len(windows) == 3:
            res, ratio = aitken(*windows)
            out["decay_ratio"] = ratio
            spacing = max(m, n_avg) * dt
            out["decay_time_s"] = -spacing / math.log(ratio) if 0.0 < ratio < 1.0 else math.nan
            out["settle_drift"] = float(np.linalg.norm(windows[2] - windows[1]))
        if self._rpm_node is not None:
            out["rotor_speed_rad_s"] = rpms[-1] * ROTOR_SPEED_UNITS[t.rotor_speed_unit]
        for name, node in self._out_nodes:
            out[name] = node.get_double_value()
        return res, out

    def evaluate(self, X: np.ndarray, warm_start: Any = None, stencil: Any = None) -> Evaluation:
        """Run every row of ``X`` (the variables' units) from the aircraft's reset state; residuals in SI.
        ``stencil`` (TrimProblem rule 3) is not needed. (``warm_start`` is not used: JSBSim's
        state cannot be copied, so every run starts cold and the rows stay independent)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        R = np.empty((X.shape[0], len(self.residuals)))
        outputs = []
        steps = 0
        for i, x in enumerate(X):
            R[i], out = self.run(x)
            outputs.append(out)
            steps += round(float(self.fdm.get_property_value("simulation/sim-time-sec")) / self.dt)
        return Evaluation(residuals=R, outputs=outputs, rhs_evaluations=steps, simulations=X.shape[0])

    def initial_guess(self) -> np.ndarray:
        """The mapping's initial values [variables' units] (neutral controls, level attitude by default)."""
        return np.array(self.mapping.initial_guess(), dtype=float)


def aitken(a1: np.ndarray, a2: np.ndarray, a3: np.ndarray, max_ratio: float = 0.95) -> tuple[np.ndarray, float]:
    """Vector Aitken extrapolation of three equally spaced samples of ``r(t) = r_inf + c q^k``.

    The common ratio is the least-squares ``q = (d1 . d2) / (d1 . d1)`` of the differences
    ``d1 = a2 - a1``, ``d2 = a3 - a2``; the limit is ``a3 + d2 q / (1 - q)``. Where ``q`` is outside
    ``(0, max_ratio)`` (no single geometric decay to see) ``a3`` is returned.

    Returns
    -------
    limit : ndarray
        Same unit as the samples.
    ratio : float
        ``q`` (``nan`` where the differences vanish).
    """
    d1, d2 = a2 - a1, a3 - a2
    den = float(d1 @ d1)
    if not den > 0.0:
        return a3.copy(), math.nan
    q = float(d1 @ d2) / den
    if not 0.0 < q < max_ratio:
        return a3.copy(), q
    return a3 + d2 * (q / (1.0 - q)), q


def trim_jsbsim(model: str | Mapping = "ah1s", condition: FlightCondition | None = None, *, x0=None,
                epsilon: float = 1e-3, max_iterations: int = 20, **solve_options) -> TrimResult:
    """Trim a JSBSim aircraft in hold mode.

    Parameters
    ----------
    model : str or Mapping, optional
        Built-in mapping name, mapping file or :class:`Mapping`. Default ``"ah1s"``.
    condition : FlightCondition, optional
        Default hover at 1000 ft (304.8 m): at sea level JSBSim's aircraft stand on their gear.
    x0 : array_like, optional
        Starting point [variables' units]; default the mapping's initial values.
    epsilon : float, optional
        Convergence: Euclidean norm of the SI residuals below it. Default 1e-3.
    max_iterations : int, optional
        Most Newton steps. Default 20.
    **solve_options
        Passed to :func:`rotortrim.solver.solve`.

    Returns
    -------
    TrimResult
        With ``result.problem`` (the :class:`JSBSimTrimProblem`) attached for :func:`free_flight`.
    """
    problem = JSBSimTrimProblem(model, condition if condition is not None else FlightCondition(altitude_m=304.8))
    result = solve(problem, x0, epsilon=epsilon, max_iterations=max_iterations, **solve_options)
    result.problem = problem  # type: ignore[attr-defined]  # attached to this result only (documented above)
    return result


def free_flight(problem: JSBSimTrimProblem, x, seconds: float = 5.0, settle_s: float | None = None) -> dict:
    """Release the aircraft of ``problem`` from a hold-mode run at ``x`` (the variables' units) into JSBSim's
    own free flight for ``seconds`` [s].

    The aircraft is settled in hold mode at ``x`` for ``settle_s`` (default the mapping's), the
    integrators are switched back to their defaults, and it flies ``seconds`` with the controls fixed.

    Returns
    -------
    dict
        ``time_s``, ``speed_kt`` (horizontal ground speed), ``theta_deg``, ``phi_deg``, ``psi_deg``,
        ``altitude_m`` (arrays over the flight) and the largest deviations from the release values:
        ``max_speed_change_kt``, ``max_theta_change_deg``, ``max_phi_change_deg``, ``max_psi_change_deg``,
        ``max_attitude_change_deg`` (largest of the three), ``max_altitude_change_m``.

    JSBSim's own messages during the flight go to standard error (:func:`messages_to_stderr`).
    """
    with messages_to_stderr():
        return _free_flight(problem, np.asarray(x, dtype=float), seconds, settle_s)


def _free_flight(problem: JSBSimTrimProblem, x: np.ndarray, seconds: float, settle_s: float | None) -> dict:
    fdm = problem.fdm
    problem._start(x)
    t = problem.mapping.timing
    settle = t.settle_s if settle_s is None else settle_s
    problem._advance(round(settle / problem.dt), time.monotonic() + max(t.timeout_s, 10 * settle))
    for p, v in problem._integrator_defaults.items():
        fdm.set_property_value(p, v)
    names = {"speed_kt": ("velocities/vg-fps", FT_TO_M / KT_TO_M_S), "theta_deg": ("attitude/theta-deg", 1.0),
             "phi_deg": ("attitude/phi-deg", 1.0), "psi_deg": ("attitude/psi-deg", 1.0),
             "altitude_m": ("position/h-sl-ft", FT_TO_M)}
    series: dict[str, list[float]] = {k: [] for k in ("time_s", *names)}
    t0 = fdm.get_property_value("simulation/sim-time-sec")

    def sample():
        series["time_s"].append(fdm.get_property_value("simulation/sim-time-sec") - t0)
        for k, (prop, f) in names.items():
            series[k].append(fdm.get_property_value(prop) * f)

    sample()
    for _ in range(round(seconds / problem.dt)):
        if not fdm.run():
            break
        sample()
    out: dict[str, Any] = {k: np.array(v) for k, v in series.items()}
    psi = np.unwrap(np.radians(out["psi_deg"]))
    out["max_speed_change_kt"] = float(np.max(np.abs(out["speed_kt"] - out["speed_kt"][0])))
    out["max_theta_change_deg"] = float(np.max(np.abs(out["theta_deg"] - out["theta_deg"][0])))
    out["max_phi_change_deg"] = float(np.max(np.abs(out["phi_deg"] - out["phi_deg"][0])))
    out["max_psi_change_deg"] = float(np.degrees(np.max(np.abs(psi - psi[0]))))
    out["max_attitude_change_deg"] = max(out["max_theta_change_deg"], out["max_phi_change_deg"],
                                         out["max_psi_change_deg"])
    out["max_altitude_change_m"] = float(np.max(np.abs(out["altitude_m"] - out["altitude_m"][0])))
    return out


# ----------------------------------------------------------------------------------- JSBSim table files


@dataclass(frozen=True)
class Table2D:
    """A JSBSim ``<table>`` of two independent variables (row and column lookup), as JSBSim evaluates it:
    bilinear interpolation, clamped at the edges.

    Attributes
    ----------
    row, column : str
        The independent-variable properties.
    rows, columns : ndarray
        Breakpoints (units of those properties).
    data : ndarray, shape (len(rows), len(columns))
        Values (unit of the function).
    """

    row: str
    column: str
    rows: np.ndarray
    columns: np.ndarray
    data: np.ndarray

    def __call__(self, row_value: float, column_value: float) -> float:
        """Value at ``(row_value, column_value)`` (clamped to the table's range)."""
        r = float(np.clip(row_value, self.rows[0], self.rows[-1]))
        c = float(np.clip(column_value, self.columns[0], self.columns[-1]))
        i = int(np.clip(np.searchsorted(self.rows, r) - 1, 0, len(self.rows) - 2)) if len(self.rows) > 1 else 0
        j = int(np.clip(np.searchsorted(self.columns, c) - 1, 0, len(self.columns) - 2)) if len(self.columns) > 1 else 0
        fr = 0.0 if len(self.rows) == 1 else (r - self.rows[i]) / (self.rows[i + 1] - self.rows[i])
        fc = 0.0 if len(self.columns) == 1 else (c - self.columns[j]) / (self.columns[j + 1] - self.columns[j])
        d = self.data
        i1, j1 = min(i + 1, len(self.rows) - 1), min(j + 1, len(self.columns) - 1)
        return float((1 - fr) * ((1 - fc) * d[i, j] + fc * d[i, j1]) + fr * ((1 - fc) * d[i1, j] + fc * d[i1, j1]))


def read_table_functions(path: str | Path) -> dict[str, Table2D]:
    """The two-dimensional ``<table>`` s of the ``<fcs_function>`` s in a JSBSim system file.

    Parameters
    ----------
    path : str or Path
        A JSBSim ``<system>`` file such as ``aircraft/ah1s/Systems/steady_flight_data.xml``.

    Returns
    -------
    dict
        ``{function name: Table2D}``, only functions whose function is a single 2-D table.

    Raises
    ------
    ModelError
        The file is not XML.
    """
    try:
        tree = ET.parse(str(path))
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path}: not a readable JSBSim system file: {exc}") from None
    out: dict[str, Table2D] = {}
    for fn in tree.iter("fcs_function"):
        table = fn.find("function/table")
        if table is None:
            continue
        ivars = table.findall("independentVar")
        if len(ivars) != 2:
            continue
        # the elements' text and the function's name as JSBSim's schema requires them (a file without them
        # fails here, as before)
        lookup = {iv.get("lookup", "row"): iv.text.strip() for iv in ivars}  # type: ignore[union-attr]
        lines = [ln.split() for ln in table.find("tableData").text.strip().splitlines() if ln.strip()]  # type: ignore[union-attr]
        columns = np.array([float(v) for v in lines[0]])
        rows = np.array([float(ln[0]) for ln in lines[1:]])
        data = np.array([[float(v) for v in ln[1:]] for ln in lines[1:]])
        out[fn.get("name")] = Table2D(lookup["row"], lookup["column"], rows, columns, data)  # type: ignore[index]
    return out


def default_root() -> str:
    """The installed JSBSim package's root folder (aircraft, engine, systems)."""
    return str(_jsbsim().get_default_root_dir())
