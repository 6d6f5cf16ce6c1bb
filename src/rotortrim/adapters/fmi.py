"""Any FMI 2.0 co-simulation FMU in hold mode: a :class:`~rotortrim.solver.TrimProblem` (extra ``rotortrim[fmi]``).

The mapping (:mod:`rotortrim.adapters.mapping`, ``kind = "fmu"``) says

* which inputs or parameters are the trim variables (``[[variables]]``, ``variable = "..."``, with range);
* how the body states are held: the FMU's own hold switch (``[hold] switch = "hold"``, ``value = true``),
  and/or the inputs that take the held body states (``[hold.states]``: ``u_m_s``, ``v_m_s``, ``w_m_s`` -
  body velocities from the flight condition at the trial attitude -, ``p_rad_s``, ``q_rad_s``, ``r_rad_s``
  - the body rates of the condition's steady turn at the trial attitude, zero in straight flight -, or any
  flight-condition field);
* which flight-condition fields go to which variables (``[condition]``, e.g. ``speed_m_s = "V"``). A field
  of the condition that is not at its default and that the mapping does not apply is refused before any run
  (``ValueError`` naming the field and the entry that would apply it), never echoed and ignored;
* which outputs are the residuals (``[[residuals]]``, with ``factor`` to SI);
* the revolution period for averaging (``[timing] period_s`` or ``rotor_speed``) and the communication
  step ``dt_s`` (required; choose it so that a revolution is a whole number of steps).

The FMU runs in a process of its own (:mod:`rotortrim.adapters.fmu_host`, started at the first run): its
binary is never loaded into rotortrim's process, so an FMU that corrupts memory or crashes cannot take
the trim (or the interpreter's exit) with it.

One run (per row of ``X``): ``reset`` (or a first ``instantiate``), ``setupExperiment``, initialisation mode
with the ``[set]`` values, hold switch, condition and trim variables, then ``doStep`` for ``settle_s`` and
the averaging window(s) of whole revolutions. An FMU call that fails (an exception in a Python FMU, a
status ``error``/``fatal``), or an FMU process that dies (a crash), raises ``RuntimeError`` naming it, so
the trim ends with status ``error`` and its best iterate; the failed instance's process is ended and the
next run starts a fresh one. Outputs that are NaN give NaN residuals (the trim ends with reason ``nan``); a
run longer than ``timeout_s`` of wall time raises ``TimeoutError`` (between two steps, or, for a single
``doStep`` that never returns, by ending its process ``HOST_GRACE_S`` later).

Units: trim variables in the FMU variables' units (the mapping states them), residuals SI.
"""

from __future__ import annotations

import math
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import warnings
import weakref
import xml.etree.ElementTree as ET
import zipfile
from multiprocessing.connection import Connection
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
from rotortrim.condition import FlightCondition
from rotortrim.solver import Evaluation, TrimProblem, TrimResult, solve

__all__ = ["FMUTrimProblem", "HOLD_STATE_QUANTITIES", "HOST_GRACE_S", "read_fmu", "trim_fmu"]

#: Seconds past a run's ``timeout_s`` after which its FMU process is ended (a ``doStep`` that never
#: returns), and that a closing FMU process is given to exit.
HOST_GRACE_S = 5.0

#: Quantities ``[hold.states]`` may name: body velocities [m/s] and rates [rad/s] of the held body, and the
#: flight-condition fields.
HOLD_STATE_QUANTITIES = ("u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s", "speed_m_s",
                         "lateral_speed_m_s", "climb_m_s", "sideslip_deg", "altitude_m")


def _fmpy():
    """fmpy (this process reads model descriptions and unpacks FMUs; the FMU's process runs them)."""
    try:
        import fmpy
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise AdapterUnavailable(
            f"the FMI adapter needs the 'fmpy' package ({exc}); install it with pip install 'rotortrim[fmi]'"
        ) from None
    return fmpy


def read_fmu(path: str | Path):
    """Read the model description of the FMU at ``path`` and check that this adapter can run it.

    Returns
    -------
    fmpy.model_description.ModelDescription

    Raises
    ------
    ModelError
        No such file, not an FMU, FMI version other than 2.0, no co-simulation interface, or no binary for
        this platform.
    """
    fmpy = _fmpy()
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
    binary = f"binaries/{fmpy.platform}/{md.coSimulation.modelIdentifier}{fmpy.sharedLibraryExtension}"
    with zipfile.ZipFile(p) as z:
        names = z.namelist()
    if binary not in names:  # found before any run, not as a failed trim
        have = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
        raise ModelError(f"FMU {str(path)!r}: no binary for this platform ({binary}); it has binaries for: "
                         f"{', '.join(have) or 'none (a source-only FMU: compile it for this platform)'}")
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
        self._check_condition()
        self._unzipped = tempfile.mkdtemp(prefix="rotortrim-fmu-")
        # the FMU's process and its connection: [process, connection] while one runs
        self._host: list = []
        # at collection or interpreter exit: the FMU's process is closed (or ended) and the files removed
        self._finalizer = weakref.finalize(self, _shutdown, self._host, self._unzipped)
        self.dt = float(m.timing.dt_s)
        self.steps_last_run = 0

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
            # an output (or local) variable: an input or parameter read back is what was written into it,
            # and would "converge" by reading back the trim's own values
            need(f"residuals ({r.name!r}).variable", r.source, ("output", "local", "calculatedParameter"))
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

    def _check_condition(self) -> None:
        """Every field of the flight condition that is not at its default is applied by the mapping: by
        ``[condition]`` (the field to an FMU variable), or through ``[hold.states]`` (``u_m_s``, ``v_m_s``,
        ``w_m_s`` carry the speeds, climb or flight path and sideslip; ``p_rad_s``, ``q_rad_s``, ``r_rad_s``
        the turn's body rates; a field by its own name). Otherwise ``ValueError`` names the field and the
        mapping entry that would apply it: a value the FMU never sees is refused, not echoed."""
        m, c = self.mapping, self.condition
        states = set(m.hold.get("states", {}))
        applied = set(m.condition) | (states & set(FlightCondition.fields()))
        # the held body states that carry each field (all of them needed): the speed and climb are in u
        # and w at the trial attitude, the lateral speed and sideslip in v, a turn in p, q and r
        carriers = {"speed_m_s": ("u_m_s", "w_m_s"), "climb_m_s": ("u_m_s", "w_m_s"),
                    "flight_path_deg": ("u_m_s", "w_m_s"), "lateral_speed_m_s": ("v_m_s",),
                    "sideslip_deg": ("v_m_s",), "turn_rate_deg_s": ("p_rad_s", "q_rad_s", "r_rad_s"),
                    "bank_deg": ("p_rad_s", "q_rad_s", "r_rad_s")}
        applied |= {f for f, need in carriers.items() if states >= set(need)}
        default = FlightCondition()
        for name in FlightCondition.fields():
            value = getattr(c, name)
            if name in applied or value == getattr(default, name) or (value == 0.0 and getattr(default, name) is None):
                continue
            how = f"[condition] {name} = \"VARIABLE\""
            if name in carriers:
                how += f" or [hold.states] {' and '.join(carriers[name])}"
            raise ValueError(f"FlightCondition.{name} = {value:g}: the mapping {m.source} does not apply it to "
                             f"the FMU (it would be echoed and ignored); map it with {how}")

    # --------------------------------------------------------------------------------------- one run
    def _connection(self) -> Connection:
        """The connection to the FMU's process, started (and the FMU instantiated in it) if none runs."""
        if self._host:
            return self._host[1]
        fmpy = _fmpy()
        if not any(Path(self._unzipped).iterdir()):
            fmpy.extract(self.path, self._unzipped)
        ours, theirs = socket.socketpair()
        try:
            # the FMU's standard output goes to our standard error: never into a result on stdout
            proc = subprocess.Popen([sys.executable, "-m", "rotortrim.adapters.fmu_host", str(theirs.fileno())],
                                    pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL, stdout=_stderr_fd())
        finally:
            theirs.close()
        self._host[:] = [proc, Connection(ours.detach())]
        self._call("open", {"unzipped": self._unzipped, "guid": self.md.guid,
                            "model_identifier": self.md.coSimulation.modelIdentifier}, timeout_s=120.0)
        return self._host[1]

    def _call(self, kind: str, payload: Any, timeout_s: float) -> Any:
        """Send one message to the FMU's process and return its answer; a failure, a dead process or no
        answer within ``timeout_s`` + ``HOST_GRACE_S`` ends the process and raises."""
        proc, conn = self._host
        try:
            conn.send((kind, payload))
            deadline = time.monotonic() + timeout_s + HOST_GRACE_S
            while not conn.poll(0.25):
                if proc.poll() is not None or time.monotonic() > deadline:
                    break
            answer = conn.recv() if conn.poll(0) or proc.poll() is not None else None
        except (EOFError, OSError):  # the process died (its end of the connection closed)
            rc = _end(self._host)
            raise RuntimeError(f"FMU {Path(self.path).name!r}: its process ended during {kind!r} "
                               f"({_describe_exit(rc)})") from None
        except BaseException:  # an interrupt (or anything else) while the FMU works: it is not reused
            _end(self._host)
            raise
        if answer is None:
            _end(self._host)
            raise TimeoutError(f"FMU {Path(self.path).name!r}: no answer from its process within timeout_s + "
                               f"{HOST_GRACE_S:g} s = {timeout_s + HOST_GRACE_S:g} s (a step that never "
                               "returns); its process was ended")
        if answer[0] == "ok":
            return answer[1]
        _end(self._host)
        _, name, message = answer
        if name == "TimeoutError":
            raise TimeoutError(message)
        raise RuntimeError(f"FMU {Path(self.path).name!r}: {name}: {message}")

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
            pqr = c.body_rates(theta, phi)  # a steady turn's (zeros in straight flight)
            held = {"u_m_s": uvw[0], "v_m_s": uvw[1], "w_m_s": uvw[2], "p_rad_s": pqr[0], "q_rad_s": pqr[1],
                    "r_rad_s": pqr[2], **{k: cond[k] for k in cond if cond[k] is not None}}
            for q, name in states.items():
                values[name] = held[q]
        return values

    def _plan(self, x: np.ndarray) -> dict:
        """The run at ``x`` as the FMU's process takes it (:meth:`rotortrim.adapters.fmu_host.Host.run`)."""
        m, t, dt = self.mapping, self.mapping.timing, self.dt
        refs = self._vars
        values = [(refs[n].valueReference, refs[n].type, v, refs[n].causality == "input")
                  for n, v in self._values(x).items()]
        if t.extrapolate == "aitken":
            spacing = max(1, round(t.extrapolate_spacing_s / dt))
            first = max(0, round(t.settle_s / dt) - 2 * spacing)
        else:
            spacing, first = 0, round(t.settle_s / dt)
        return {
            "values": values, "dt_s": dt, "settle_steps": first, "spacing_steps": spacing,
            "windows": 3 if t.extrapolate == "aitken" else 1, "period_s": t.period_s,
            "rotor_speed_ref": refs[t.rotor_speed].valueReference if t.rotor_speed else None,
            "rotor_speed_name": t.rotor_speed,
            "rotor_speed_factor": ROTOR_SPEED_UNITS[t.rotor_speed_unit] if t.rotor_speed else None,
            "average_revolutions": t.average_revolutions,
            "residual_refs": [refs[r.source].valueReference for r in m.residuals],
            "output_refs": [refs[o].valueReference for o in m.outputs],
            "timeout_s": t.timeout_s,
        }

    def run(self, x) -> tuple[np.ndarray, dict]:
        """One hold-mode run at ``x`` [variables' units], in the FMU's process.

        Returns
        -------
        residuals : ndarray, shape (n_residuals,)
            SI (``factor`` times the FMU's outputs), averaged over whole revolutions.
        outputs : dict
            ``period_s``, ``window_revolutions``, ``decay_ratio``, ``settle_drift`` (as the JSBSim adapter) and
            each mapped output variable (last window's mean).
        """
        x = np.asarray(x, dtype=float)
        m = self.mapping
        plan = self._plan(x)
        self._connection()
        got = self._call("run", plan, timeout_s=m.timing.timeout_s)
        factor = np.array([r.factor for r in m.residuals])
        windows = [np.asarray(w) * factor for w in got["windows"]]
        period = got["period_s"]
        info: dict[str, Any] = {"period_s": period, "window_revolutions": got["window_steps"] * self.dt / period,
                                "decay_ratio": math.nan, "settle_drift": math.nan}
        res = windows[-1]
        if len(windows) == 3:
            res, info["decay_ratio"] = aitken(*windows)
            info["settle_drift"] = float(np.linalg.norm(windows[2] - windows[1]))
        for name, v in zip(m.outputs, got["outputs"], strict=True):
            info[name] = float(v)
        self.steps_last_run = int(got["steps"])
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
        """Terminate and free the FMU instance, end its process and remove its unpacked files (also done
        when the problem is collected, and at interpreter exit)."""
        self._finalizer()


def _stderr_fd() -> int:
    """The file descriptor of this process's standard error, where the FMU's output goes (a notebook's or a
    test's ``sys.stderr`` may have none: then the process's own, 2)."""
    try:
        return sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # io.UnsupportedOperation is both
        return 2


def _end(host: list) -> int | None:
    """End the FMU's process now (SIGKILL: a failed FMU gets no exit-time code run); returns its exit
    status."""
    if not host:
        return None
    proc, conn = host
    host.clear()
    try:
        conn.close()
    except OSError:
        pass
    if proc.poll() is None:
        proc.kill()
    try:
        return proc.wait(timeout=HOST_GRACE_S)
    except subprocess.TimeoutExpired:  # pragma: no cover - a process that SIGKILL does not end
        return None


def _shutdown(host: list, unzipped: str) -> None:
    """Close the FMU's instance in its process and let the process exit; end it if it does not answer."""
    if host:
        proc, conn = host
        rc = None
        try:
            conn.send(("close", None))
            if conn.poll(HOST_GRACE_S):
                conn.recv()
            rc = proc.wait(timeout=HOST_GRACE_S)
        except (EOFError, OSError, subprocess.TimeoutExpired):
            pass
        _end(host)
        if rc != 0:  # the FMU's own exit-time code failed (or it did not exit): say so, it is not ours
            warnings.warn(f"an FMU's process did not exit cleanly after closing ({_describe_exit(rc)})",
                          RuntimeWarning, stacklevel=2)
    shutil.rmtree(unzipped, ignore_errors=True)


def _describe_exit(rc: int | None) -> str:
    if rc is None:
        return "exit status unknown"
    if rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exit status {rc}"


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
    result.problem = problem  # type: ignore[attr-defined]  # attached to this result only (documented above)
    return result
