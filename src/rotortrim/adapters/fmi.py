"""Any FMI 2.0 co-simulation FMU in hold mode: a :class:`~rotortrim.solver.TrimProblem` (extra ``rotortrim[fmi]``).

The mapping (:mod:`rotortrim.adapters.mapping`, ``kind = "fmu"``) says

* which inputs or parameters are the trim variables (``[[variables]]``, ``variable = "..."``, with range);
* how the body states are held: the FMU's own hold switch (``[hold] switch = "hold"``, ``value = true``),
  and/or the inputs that take the held body states (``[hold.states]``: ``u_m_s``, ``v_m_s``, ``w_m_s`` -
  body velocities from the flight condition at the trial attitude -, ``p_rad_s``, ``q_rad_s``, ``r_rad_s``
  (zero), or any flight-condition field);
* which flight-condition fields go to which variables (``[condition]``, e.g. ``speed_m_s = "V"``);
* which outputs are the residuals (``[[residuals]]``, with ``factor`` to SI);
* the revolution period for averaging (``[timing] period_s`` or ``rotor_speed``) and the communication
  step ``dt_s`` (required; choose it so that a revolution is a whole number of steps).

One run (per row of ``X``): ``reset`` (or a first ``instantiate``), ``setupExperiment``, initialisation mode
with the ``[set]`` values, hold switch, condition and trim variables, then ``doStep`` for ``settle_s`` and
the averaging window(s) of whole revolutions. An FMU call that fails (an exception in a Python FMU, a
status ``error``/``fatal``) raises, so the trim ends with status ``error`` and its best iterate; outputs that
are NaN give NaN residuals (the trim ends with reason ``nan``); a run longer than ``timeout_s`` of wall
time raises ``TimeoutError`` between two steps (a single ``doStep`` that never returns cannot be
interrupted in-process).

Units: trim variables in the FMU variables' units (the mapping states them), residuals SI.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time
import weakref
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim.adapters.jsbsim import aitken
from rotortrim.adapters.mapping import (
    ROTOR_SPEED_UNITS,
    AdapterUnavailable,
    Mapping,
    MappingError,
    ModelError,
    load_mapping,
)
from rotortrim.sim.condition import FlightCondition
from rotortrim.solver import Evaluation, TrimProblem, TrimResult, solve

__all__ = ["FMUTrimProblem", "HOLD_STATE_QUANTITIES", "read_fmu", "trim_fmu"]

#: Quantities ``[hold.states]`` may name: body velocities [m/s] and rates [rad/s] of the held body, and the
#: flight-condition fields.
HOLD_STATE_QUANTITIES = ("u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s", "speed_m_s",
                         "lateral_speed_m_s", "climb_m_s", "sideslip_deg", "altitude_m")


def _fmpy():
    try:
        import fmpy
        from fmpy.fmi2 import FMU2Slave
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise AdapterUnavailable(
            f"the FMI adapter needs the 'fmpy' package ({exc}); install it with pip install 'rotortrim[fmi]'"
        ) from None
    return fmpy, FMU2Slave


def read_fmu(path: str | Path):
    """Read the model description of the FMU at ``path`` and check that this adapter can run it.

    Returns
    -------
    fmpy.model_description.ModelDescription

    Raises
    ------
    ModelError
        No such file, not an FMU, FMI version other than 2.0, or no co-simulation interface.
    """
    fmpy, _ = _fmpy()
    p = Path(path)
    if not p.is_file():
        raise ModelError(f"FMU {str(path)!r}: no such file")
    try:
        with zipfile.ZipFile(p) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
    except (zipfile.BadZipFile, KeyError, ET.ParseError, OSError) as exc:
        raise ModelError(f"FMU {str(path)!r}: not a readable FMU ({exc})") from None
    version = root.get("fmiVersion")
    if version != "2.0":
        raise ModelError(f"FMU {str(path)!r}: FMI version {version!r} is not supported; the adapter "
                         "runs FMI 2.0 co-simulation FMUs")
    if root.find("CoSimulation") is None:
        raise ModelError(f"FMU {str(path)!r}: model-exchange only; the adapter needs a co-simulation FMU "
                         "(export it for co-simulation, with its own solver)")
    try:
        md = fmpy.read_model_description(str(p), validate=False)
    except Exception as exc:  # zipfile.BadZipFile, XML errors, missing modelDescription.xml
        raise ModelError(f"FMU {str(path)!r}: not a readable FMU ({exc})") from None
    if md.fmiVersion != "2.0":
        raise ModelError(f"FMU {str(path)!r}: FMI version {md.fmiVersion!r} is not supported; the adapter "
                         "runs FMI 2.0 co-simulation FMUs")
    if md.coSimulation is None:
        raise ModelError(f"FMU {str(path)!r}: model-exchange only; the adapter needs a co-simulation FMU "
                         "(export it for co-simulation, with its own solver)")
    return md


class FMUTrimProblem(TrimProblem):
    """Hold-mode trim problem over a co-simulation FMU (see the module docstring).

    Parameters
    ----------
    mapping : Mapping or str
        A mapping (or its TOML file) with ``kind = "fmu"``.
    condition : FlightCondition, optional
        The steady flight (SI); what of it the FMU sees is what ``[condition]`` and ``[hold.states]`` map.
    fmu : str or Path, optional
        The FMU file; default the mapping's ``model.path``.

    Raises
    ------
    ModelError
        The FMU cannot be used (see :func:`read_fmu`), or a mapped variable does not exist in it or has
        the wrong causality.
    MappingError
        No FMU given, no ``dt_s``, or a ``[hold.states]`` quantity that does not exist.
    """

    def __init__(self, mapping: Mapping | str, condition: FlightCondition | None = None,
                 fmu: str | Path | None = None):
        m = mapping if isinstance(mapping, Mapping) else load_mapping(mapping)
        if m.kind != "fmu":
            raise MappingError(f"{m.source}: model.kind is {m.kind!r}; the FMI adapter needs 'fmu'")
        self.mapping = m
        self.condition = condition if condition is not None else FlightCondition()
        path = fmu if fmu is not None else m.model.get("path")
        if not path:
            raise MappingError(f"{m.source}: no FMU: give model.path in the mapping or the FMU's path")
        if m.timing.dt_s is None:
            raise MappingError(f"{m.source}: timing.dt_s (the FMU's communication step [s]) is required")
        for q in m.hold.get("states", {}):
            if q not in HOLD_STATE_QUANTITIES:
                raise MappingError(f"{m.source}: hold.states.{q}: unknown quantity; allowed: "
                                   f"{', '.join(HOLD_STATE_QUANTITIES)}")
        self.path = str(Path(path).resolve())
        self.md = read_fmu(self.path)
        self.variables = tuple(v.to_variable() for v in m.variables)
        self.residuals = tuple(r.to_residual() for r in m.residuals)
        self._vars = {v.name: v for v in self.md.modelVariables}
        self._check_variables()
        self._fmu = None
        self._unzipped = tempfile.mkdtemp(prefix="rotortrim-fmu-")
        # at collection only the unpacked files go: freeing an FMU instance from inside the garbage
        # collector (or at interpreter exit) corrupted the heap of pythonfmu FMUs in our measurements, so an
        # instance is freed only by an explicit close()
        self._finalizer = weakref.finalize(self, shutil.rmtree, self._unzipped, True)
        self.dt = float(m.timing.dt_s)

    # ------------------------------------------------------------------------------------------ checks
    def _check_variables(self) -> None:
        m, missing, wrong = self.mapping, [], []
        writable = ("input", "parameter")

        def need(where: str, name: str, causalities: tuple[str, ...] | None):
            v = self._vars.get(name)
            if v is None:
                missing.append(f"{where} = {name!r}")
            elif causalities is not None and v.causality not in causalities:
                wrong.append(f"{where} = {name!r} has causality {v.causality!r}, needs {' or '.join(causalities)}")

        for v in m.variables:
            need(f"variables ({v.name!r}).variable", v.target, writable)
        for r in m.residuals:
            need(f"residuals ({r.name!r}).variable", r.source, None)
        for k in m.set_values:
            need(f"set.{k!r}", k, writable)
        for k, name in m.condition.items():
            need(f"condition.{k}", name, writable)
        if "switch" in m.hold:
            need("hold.switch", m.hold["switch"], writable)
        for k, name in m.hold.get("states", {}).items():
            need(f"hold.states.{k}", name, writable)
        for i, o in enumerate(m.outputs):
            need(f"outputs[{i}]", o, None)
        if m.timing.rotor_speed:
            need("timing.rotor_speed", m.timing.rotor_speed, None)
        if missing or wrong:
            raise ModelError(f"{m.source}: FMU {Path(self.path).name!r}: "
                             + "; ".join([f"no variable {s}" for s in missing] + wrong))

    # --------------------------------------------------------------------------------------- one run
    def _instance(self):
        fmpy, FMU2Slave = _fmpy()
        if self._fmu is None:
            if not any(Path(self._unzipped).iterdir()):
                fmpy.extract(self.path, self._unzipped)
            fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzipped,
                            modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="rotortrim")
            fmu.instantiate()
            self._fmu = fmu
            self._fresh = True
        return self._fmu

    def _discard(self) -> None:
        """Drop an instance that failed (it may be in an error state); the next run instantiates anew."""
        fmu, self._fmu = self._fmu, None
        # Not freed: after a failed call the FMU's own objects (a Python FMU's traceback, say) may still be
        # alive and point into the instance; freeing it then crashes the process at a later collection.
        # It is kept until the process ends (measured: a pythonfmu instance freed after an exception in
        # do_step segfaults the interpreter at the next garbage collection).
        if fmu is not None:
            _ABANDONED.append(fmu)

    def _set(self, fmu, name: str, value) -> None:
        v = self._vars[name]
        if v.type == "Boolean":
            fmu.setBoolean([v.valueReference], [bool(value)])
        elif v.type in ("Integer", "Enumeration"):
            fmu.setInteger([v.valueReference], [int(round(float(value)))])
        else:
            fmu.setReal([v.valueReference], [float(value)])

    def _values(self, x: np.ndarray) -> dict[str, Any]:
        """Everything written into the FMU for a run at ``x``."""
        m, c = self.mapping, self.condition
        values: dict[str, Any] = dict(m.set_values)
        if "switch" in m.hold:
            values[m.hold["switch"]] = m.hold["value"]
        cond = c.to_dict()
        for k, name in m.condition.items():
            values[name] = cond[k]
        theta = phi = 0.0
        for var, val in zip(m.variables, x, strict=True):
            values[var.target] = float(val)
            if var.attitude == "theta":
                theta = float(val)
            elif var.attitude == "phi":
                phi = float(val)
        states = m.hold.get("states", {})
        if states:
            uvw = c.velocity_body(theta, phi)
            held = {"u_m_s": uvw[0], "v_m_s": uvw[1], "w_m_s": uvw[2], "p_rad_s": 0.0, "q_rad_s": 0.0,
                    "r_rad_s": 0.0, **{k: cond[k] for k in cond if cond[k] is not None}}
            for q, name in states.items():
                values[name] = held[q]
        return values

    def run(self, x) -> tuple[np.ndarray, dict]:
        """One hold-mode run at ``x`` [variables' units].

        Returns
        -------
        residuals : ndarray, shape (n_residuals,)
            SI (``factor`` times the FMU's outputs), averaged over whole revolutions.
        outputs : dict
            ``period_s``, ``window_revolutions``, ``decay_ratio``, ``settle_drift`` (as the JSBSim adapter) and
            each mapped output variable (last window's mean).
        """
        x = np.asarray(x, dtype=float)
        try:
            return self._run(x)
        except Exception:
            self._discard()
            raise

    def _run(self, x: np.ndarray):
        m, t = self.mapping, self.mapping.timing
        fmu = self._instance()
        if not self._fresh:
            fmu.reset()
        self._fresh = False
        deadline = time.monotonic() + t.timeout_s
        fmu.setupExperiment(startTime=0.0)
        values = self._values(x)
        fmu.enterInitializationMode()
        for name, value in values.items():
            self._set(fmu, name, value)
        fmu.exitInitializationMode()
        inputs = {n: v for n, v in values.items() if self._vars[n].causality == "input"}
        for name, value in inputs.items():
            self._set(fmu, name, value)
        res_vr = [self._vars[r.source].valueReference for r in m.residuals]
        factor = np.array([r.factor for r in m.residuals])
        out_vr = [self._vars[o].valueReference for o in m.outputs]
        speed_vr = [self._vars[t.rotor_speed].valueReference] if t.rotor_speed else []
        dt, clock = self.dt, [0.0]

        def step(n: int, record: bool):
            acc = np.zeros(len(res_vr))
            outs = np.zeros(len(out_vr))
            for k in range(n):
                fmu.doStep(currentCommunicationPoint=clock[0], communicationStepSize=dt)
                clock[0] += dt
                if record:
                    acc += fmu.getReal(res_vr)
                    if out_vr:
                        outs += fmu.getReal(out_vr)
                if k % 256 == 0 and time.monotonic() > deadline:
                    raise TimeoutError(f"an FMU run took longer than timeout_s = {t.timeout_s:g} s of wall time")
            return acc / max(n, 1), outs / max(n, 1)

        if t.extrapolate == "aitken":
            spacing = max(1, round(t.extrapolate_spacing_s / dt))
            first = max(0, round(t.settle_s / dt) - 2 * spacing)
        else:
            spacing, first = 0, round(t.settle_s / dt)
        step(first, False)
        if t.period_s is not None:
            period = t.period_s
        else:
            speed = fmu.getReal(speed_vr)[0] * ROTOR_SPEED_UNITS[t.rotor_speed_unit]
            if not (math.isfinite(speed) and speed > 1e-9):
                raise RuntimeError(f"rotor speed {t.rotor_speed!r} = {speed!r} rad/s: no revolution period")
            period = 2.0 * math.pi / speed
        n_avg = max(1, round(t.average_revolutions * period / dt))
        windows, outs = [], None
        for k in range(3 if t.extrapolate == "aitken" else 1):
            if k and spacing > n_avg:
                step(spacing - n_avg, False)
            a, outs = step(n_avg, True)
            windows.append(a * factor)
        info: dict[str, Any] = {"period_s": period, "window_revolutions": n_avg * dt / period,
                                "decay_ratio": math.nan, "settle_drift": math.nan}
        res = windows[-1]
        if len(windows) == 3:
            res, info["decay_ratio"] = aitken(*windows)
            info["settle_drift"] = float(np.linalg.norm(windows[2] - windows[1]))
        for name, v in zip(m.outputs, outs, strict=True):
            info[name] = float(v)
        self.steps_last_run = int(round(clock[0] / dt))
        return res, info

    def evaluate(self, X: np.ndarray, warm_start: Any = None, stencil: Any = None) -> Evaluation:
        """Run every row of ``X`` (the variables' units) from the FMU's reset state; residuals in SI. ``warm_start``
        is not used; ``stencil`` (the finite-difference stencil, TrimProblem rule 3) is not needed either."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        R = np.empty((X.shape[0], len(self.residuals)))
        outputs, steps = [], 0
        for i, x in enumerate(X):
            R[i], out = self.run(x)
            outputs.append(out)
            steps += self.steps_last_run
        return Evaluation(residuals=R, outputs=outputs, rhs_evaluations=steps, simulations=X.shape[0])

    def initial_guess(self) -> np.ndarray:
        """The mapping's initial values [variables' units]."""
        return np.array(self.mapping.initial_guess(), dtype=float)

    def close(self) -> None:
        """Terminate and free the FMU instance and remove its unpacked files. Without it the unpacked files
        are removed when the problem is collected, and the instance is left to the end of the process."""
        fmu, self._fmu = self._fmu, None
        if fmu is not None:
            try:
                fmu.terminate()
            except Exception:
                pass
            _free(fmu)
        self._finalizer()


#: Instances dropped after a failure, kept alive on purpose (see FMUTrimProblem._discard).
_ABANDONED: list = []


def _free(fmu) -> None:
    """Free an instance but keep its shared library loaded: unloading it (fmpy's ``freeInstance``) can leave
    objects of an FMU that embeds an interpreter (pythonfmu) pointing into unmapped code."""
    if fmu is None:
        return
    try:
        fmu.fmi2FreeInstance(fmu.component)
    except Exception:
        pass


def trim_fmu(mapping: Mapping | str, condition: FlightCondition | None = None, *, fmu: str | Path | None = None,
             x0=None, epsilon: float = 1e-3, max_iterations: int = 20, **solve_options) -> TrimResult:
    """Trim an FMU in hold mode (see :class:`FMUTrimProblem`); ``result.problem`` is attached.

    Parameters
    ----------
    mapping : Mapping or str
        The mapping or its TOML file.
    condition : FlightCondition, optional
        The steady flight (SI).
    fmu : str or Path, optional
        Overrides the mapping's ``model.path``.
    x0 : array_like, optional
        Starting point [variables' units]; default the mapping's initial values.
    epsilon : float, optional
        Convergence threshold on the Euclidean norm of the SI residuals. Default 1e-3.
    max_iterations : int, optional
        Default 20.
    **solve_options
        Passed to :func:`rotortrim.solver.solve`.
    """
    problem = FMUTrimProblem(mapping, condition, fmu)
    result = solve(problem, x0, epsilon=epsilon, max_iterations=max_iterations, **solve_options)
    result.problem = problem
    return result
