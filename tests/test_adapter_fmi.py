"""The FMI adapter on FMUs built here with pythonfmu, trimmed to closed-form answers.

1. A Cessna-172-like light aeroplane FMU with its own hold switch (the longitudinal model of
   test_trim_fixedwing.py: held airspeed and flight path, engine speed integrated by RK4): trimmed to the
   wind-axis closed form.
2. A rotor on a body: held body states come in as inputs (u, w, q); a thrust with a first-order lag and a
   2/rev ripple, a 1/rev pitching-moment ripple (averaging over whole revolutions removes them exactly);
   trimmed to the closed form of the force and moment balance.
3. Bad input and failures: a model-exchange-only FMU, FMI 1.0 / 3.0, a variable that does not exist, a
   variable without range; an FMU that raises or returns NaN mid-trim, one that is too slow, one that
   crashes its process (SIGSEGV), one whose step never returns, one that prints to standard output.
4. The FMU runs in a process of its own: its binary is never loaded into this one (the pythonfmu FMUs
   corrupted the heap of the process that loaded them), and `rotortrim trim --model fmu:` exits cleanly.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("fmpy", reason="the FMI adapter needs fmpy (pip install 'rotortrim[fmi]')")
pytest.importorskip("pythonfmu", reason="building the test FMUs needs pythonfmu (pip install 'rotortrim[fmi]')")

from scipy.optimize import brentq  # noqa: E402

from rotortrim.adapters.fmi import FMUTrimProblem, trim_fmu  # noqa: E402
from rotortrim.adapters.mapping import MappingError, ModelError, parse_mapping  # noqa: E402
from rotortrim.sim.condition import FlightCondition  # noqa: E402

G0 = 9.80665

AEROPLANE = '''
import math
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, Boolean

FT, LB, SLUG_FT2 = 0.3048, 0.45359237, 1.3558179483
MASS = 2300.0 * LB
S_WING = 174.0 * FT**2
CBAR = 4.9 * FT
IYY = 1346.0 * SLUG_FT2
CL0, CL_ALPHA, CL_DE = 0.31, 5.143, 0.43
CD0, K_INDUCED = 0.031, 0.054
CM0, CM_ALPHA, CM_DE = -0.015, -0.89, -1.28
PROP_D = 75.0 * 0.0254
CT0, CT2 = 0.095, 0.10
CP0, CP2 = 0.060, 0.03
Q_MAX = 160.0 * 745.7 / (2700.0 * 2.0 * math.pi / 60.0)
I_ROT = 2.0
RHO = 1.225
G0 = 9.80665


class Aeroplane(Fmi2Slave):
    """Longitudinal light aeroplane; hold = true: airspeed V and climb rate held, engine speed integrated."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.V, self.climb, self.hold, self.omega0 = 55.0, 0.0, True, 2000.0 * 2 * math.pi / 60
        self.theta, self.elevator, self.throttle = 0.0, 0.0, 0.0
        self.udot = self.wdot = self.qdot = 0.0
        self.rpm = 0.0
        self.omega = self.omega0
        for name in ("V", "climb", "omega0"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Boolean("hold", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        for name in ("theta", "elevator", "throttle"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("udot", "wdot", "qdot", "rpm"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.omega = self.omega0
        self._outputs()

    def _gamma(self):
        return math.atan2(self.climb, self.V)

    def _prop(self, omega, V):
        n = omega / (2 * math.pi)
        thrust = RHO * PROP_D**4 * (CT0 * n**2 - CT2 * (V / PROP_D) ** 2)
        torque = RHO * PROP_D**5 * (CP0 * n**2 - CP2 * (V / PROP_D) ** 2) / (2 * math.pi)
        return thrust, torque

    def _omega_dot(self, omega, V):
        return (self.throttle * Q_MAX - self._prop(omega, V)[1]) / I_ROT

    def _outputs(self):
        V = self.V
        alpha = self.theta - self._gamma()
        qS = 0.5 * RHO * V**2 * S_WING
        CL = CL0 + CL_ALPHA * alpha + CL_DE * self.elevator
        CD = CD0 + K_INDUCED * CL**2
        Cm = CM0 + CM_ALPHA * alpha + CM_DE * self.elevator
        thrust, _ = self._prop(self.omega, V)
        X = thrust - qS * CD * math.cos(alpha) + qS * CL * math.sin(alpha)
        Z = -qS * CD * math.sin(alpha) - qS * CL * math.cos(alpha)
        self.udot = X / MASS - G0 * math.sin(self.theta)
        self.wdot = Z / MASS + G0 * math.cos(self.theta)
        self.qdot = qS * CBAR * Cm / IYY
        self.rpm = self.omega * 60 / (2 * math.pi)

    def do_step(self, current_time, step_size):
        if not self.hold:
            return False  # free flight is not part of this test model
        V, h, w = self.V, step_size, self.omega
        k1 = self._omega_dot(w, V)
        k2 = self._omega_dot(w + 0.5 * h * k1, V)
        k3 = self._omega_dot(w + 0.5 * h * k2, V)
        k4 = self._omega_dot(w + h * k3, V)
        self.omega = w + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self._outputs()
        return True
'''

ROTOR = '''
import math
import time
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

G0 = 9.80665


class RotorBody(Fmi2Slave):
    """A rotor on a rigid body (longitudinal). Inputs: collective, cyclic [rad] and the held body states
    theta [rad], u, w [m/s], q [rad/s]. Thrust lags the collective (time constant tau) and carries a 2/rev
    ripple; the pitching moment a 1/rev ripple. Outputs: body accelerations and the rotor speed."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.mass, self.iyy, self.K, self.tau, self.h, self.Mf = 2000.0, 8000.0, 1.0e5, 0.2, 1.5, 300.0
        self.rho, self.f, self.Omega, self.ripple = 1.225, 2.0, 40.0, 0.3
        self.crash_above, self.nan_above, self.sleep_s = 1e9, 1e9, 0.0
        self.segfault_above, self.hang_above, self.chatter = 1e9, 1e9, 0.0
        self.collective = self.cyclic = self.theta = self.u = self.w = self.q = 0.0
        self.udot = self.wdot = self.qdot = 0.0
        self.omega = self.Omega
        self.T = 0.0
        for name in ("mass", "iyy", "K", "tau", "h", "Mf", "rho", "f", "Omega", "ripple", "crash_above",
                     "nan_above", "sleep_s", "segfault_above", "hang_above", "chatter"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        for name in ("collective", "cyclic", "theta", "u", "w", "q"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("udot", "wdot", "qdot", "omega"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.T = 0.0
        self.omega = self.Omega

    def do_step(self, current_time, step_size):
        if self.collective > self.crash_above:
            raise RuntimeError("rotor model diverged")
        if self.collective > self.segfault_above:  # native code that crashes: a read of address 0
            import ctypes
            ctypes.string_at(0)
        if self.collective > self.hang_above:  # a step that never returns
            time.sleep(3600.0)
        if self.chatter:  # a model that prints to standard output
            print("RotorBody: step", current_time, flush=True)
        if self.sleep_s:
            time.sleep(self.sleep_s)
        t = current_time + step_size
        self.T = self.K * self.collective + (self.T - self.K * self.collective) * math.exp(-step_size / self.tau)
        psi = self.Omega * t
        thrust = self.T * (1.0 + self.ripple * math.cos(2.0 * psi))
        V = math.hypot(self.u, self.w)
        k = 0.5 * self.rho * self.f * V
        X = thrust * math.sin(self.cyclic) - k * self.u
        Z = -thrust * math.cos(self.cyclic) - k * self.w
        M = -self.h * thrust * math.sin(self.cyclic) + self.Mf + 0.05 * self.Mf * math.sin(psi)
        self.udot = X / self.mass - G0 * math.sin(self.theta) - self.q * self.w
        self.wdot = Z / self.mass + G0 * math.cos(self.theta) + self.q * self.u
        self.qdot = M / self.iyy
        if self.collective > self.nan_above:
            self.wdot = float("nan")
        return True
'''


def _build(src: str, name: str, folder: Path) -> Path:
    script = folder / f"{name}.py"
    script.write_text(textwrap.dedent(src), encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(folder)],
                          capture_output=True, text=True, timeout=120)
    fmu = folder / f"{name}.fmu"
    if proc.returncode or not fmu.is_file():
        pytest.skip(f"pythonfmu cannot build an FMU here: {proc.stderr.strip()[-300:]}")
    return fmu


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmus")
    return {"aeroplane": _build(AEROPLANE, "Aeroplane", folder), "rotor": _build(ROTOR, "RotorBody", folder)}


# --------------------------------------------------------------------------------------- aeroplane


def aeroplane_mapping(fmu: Path) -> dict:
    return {
        "model": {"kind": "fmu", "path": str(fmu)},
        "timing": {"dt_s": 0.05, "settle_s": 16.0, "period_s": 0.05, "average_revolutions": 20},
        "hold": {"switch": "hold", "value": True},
        "condition": {"speed_m_s": "V", "climb_m_s": "climb"},
        "variables": [
            {"name": "theta", "variable": "theta", "unit": "rad", "lower": -0.5, "upper": 0.5, "scale": 0.1,
             "perturbation": 1e-6, "max_step": math.radians(5)},
            {"name": "elevator", "variable": "elevator", "unit": "rad", "lower": math.radians(-28),
             "upper": math.radians(23), "scale": 0.1, "perturbation": 1e-6, "max_step": math.radians(5)},
            {"name": "throttle", "variable": "throttle", "lower": 0.0, "upper": 1.0, "scale": 0.5,
             "perturbation": 1e-6, "max_step": 0.2},
        ],
        "residuals": [{"name": "udot", "variable": "udot", "unit": "m/s^2"},
                      {"name": "wdot", "variable": "wdot", "unit": "m/s^2"},
                      {"name": "qdot", "variable": "qdot", "unit": "rad/s^2"}],
        "outputs": ["rpm"],
    }


def aeroplane_closed_form(V: float, gamma: float) -> dict:
    """Wind-axis force balance, Cm = 0, engine torque = propeller torque (as test_trim_fixedwing.py)."""
    FT, LB = 0.3048, 0.45359237
    mass, S, rho = 2300.0 * LB, 174.0 * FT**2, 1.225
    CL0, CLa, CLde, CD0, K = 0.31, 5.143, 0.43, 0.031, 0.054
    CM0, CMa, CMde = -0.015, -0.89, -1.28
    D, CT0, CT2, CP0, CP2 = 75.0 * 0.0254, 0.095, 0.10, 0.060, 0.03
    Q_MAX = 160.0 * 745.7 / (2700.0 * 2.0 * math.pi / 60.0)
    W, qS = mass * G0, 0.5 * rho * V**2 * S

    def de(a):
        return -(CM0 + CMa * a) / CMde

    def thrust(a):
        CL = CL0 + CLa * a + CLde * de(a)
        return (qS * (CD0 + K * CL**2) + W * math.sin(gamma)) / math.cos(a)

    def balance(a):
        return qS * (CL0 + CLa * a + CLde * de(a)) + thrust(a) * math.sin(a) - W * math.cos(gamma)

    a = brentq(balance, -0.2, 0.4, xtol=1e-15, rtol=1e-15)
    n2 = (thrust(a) / (rho * D**4) + CT2 * (V / D) ** 2) / CT0
    torque = rho * D**5 * (CP0 * n2 - CP2 * (V / D) ** 2) / (2 * math.pi)
    return {"theta": a + gamma, "elevator": de(a), "throttle": torque / Q_MAX, "rpm": 60 * math.sqrt(n2)}


@pytest.mark.parametrize(("V", "climb"), [(55.0, 0.0), (40.0, 2.5)])
def test_aeroplane_fmu_with_hold_switch_trims_to_closed_form(fmus, V, climb):
    m = parse_mapping(aeroplane_mapping(fmus["aeroplane"]))
    res = trim_fmu(m, FlightCondition(speed_m_s=V, climb_m_s=climb), epsilon=1e-8)
    assert res.success, res.message
    assert res.nit <= 10
    ref = aeroplane_closed_form(V, math.atan2(climb, V))
    for name in ("theta", "elevator", "throttle"):
        assert res.x_named[name] == pytest.approx(ref[name], abs=1e-7), name
    assert res.outputs["rpm"] == pytest.approx(ref["rpm"], rel=1e-7)
    res.problem.close()


# ------------------------------------------------------------------------------------ rotor on a body


def rotor_mapping(fmu: Path, **params) -> dict:
    return {
        "model": {"kind": "fmu", "path": str(fmu)},
        # 36 steps per revolution of the 40 rad/s rotor; the thrust lag (0.2 s) settles in 4 s
        "timing": {"dt_s": 2 * math.pi / 40.0 / 36, "settle_s": 4.0, "average_revolutions": 4,
                   "rotor_speed": "omega", "rotor_speed_unit": "rad/s"},
        "hold": {"states": {"u_m_s": "u", "w_m_s": "w", "q_rad_s": "q"}},
        "set": params,
        "variables": [
            {"name": "collective", "variable": "collective", "unit": "rad", "lower": 0.0, "upper": 0.5,
             "scale": 0.1, "perturbation": 1e-6, "max_step": 0.1},
            {"name": "cyclic", "variable": "cyclic", "unit": "rad", "lower": -0.3, "upper": 0.3, "scale": 0.05,
             "perturbation": 1e-6, "max_step": 0.1},
            {"name": "pitch", "variable": "theta", "attitude": "theta", "unit": "rad", "lower": -0.5,
             "upper": 0.5, "scale": 0.05, "perturbation": 1e-6, "max_step": 0.1},
        ],
        "residuals": [{"name": "udot", "variable": "udot", "unit": "m/s^2"},
                      {"name": "wdot", "variable": "wdot", "unit": "m/s^2"},
                      {"name": "qdot", "variable": "qdot", "unit": "rad/s^2"}],
    }


def rotor_closed_form(V: float, mass=2000.0, K=1.0e5, h=1.5, Mf=300.0, rho=1.225, f=2.0) -> np.ndarray:
    """T sin(B1 - theta) = D, T cos(B1 - theta) = W, -h T sin(B1) + Mf = 0."""
    D, W = 0.5 * rho * f * V**2, mass * G0
    T = math.hypot(D, W)
    B1 = math.asin(Mf / (h * T))
    return np.array([T / K, B1, B1 - math.atan2(D, W)])


@pytest.mark.parametrize("V", [0.0, 30.0])
def test_rotor_on_body_fmu_trims_to_closed_form_over_whole_revolutions(fmus, V):
    m = parse_mapping(rotor_mapping(fmus["rotor"]))
    res = trim_fmu(m, FlightCondition(speed_m_s=V), epsilon=1e-9)
    assert res.success, res.message
    assert res.nit <= 8
    # the lag has settled to exp(-4/0.2) ~ 2e-9 and the 2/rev and 1/rev ripples average out exactly
    np.testing.assert_allclose(res.x, rotor_closed_form(V), atol=2e-8)
    assert res.outputs["window_revolutions"] == pytest.approx(4.0, abs=1e-9)
    # the ripple is large: an average over a fractional revolution would be far off
    p = res.problem
    half = parse_mapping({**rotor_mapping(fmus["rotor"]), "timing": {**rotor_mapping(fmus["rotor"])["timing"],
                          "period_s": 2 * math.pi / 40.0 * 1.125, "average_revolutions": 1}})
    r_frac, _ = FMUTrimProblem(half, FlightCondition(speed_m_s=V), fmus["rotor"]).run(res.x)
    assert np.linalg.norm(r_frac) > 0.1
    r_again, _ = p.run(res.x)  # runs are repeatable after other runs (reset between runs)
    np.testing.assert_allclose(r_again, res.residuals, rtol=0, atol=1e-12)
    p.close()


# --------------------------------------------------------------------------------- failures, bad input


def test_fmu_that_raises_mid_trim_ends_with_error_and_best_iterate(fmus):
    m = parse_mapping(rotor_mapping(fmus["rotor"], crash_above=0.15))
    res = trim_fmu(m, FlightCondition(speed_m_s=30.0))
    assert not res.success and res.reason == "error"
    assert "diverged" in res.message or "FMU" in res.message or res.exception is not None
    assert res.x_named["collective"] <= 0.15 and math.isfinite(res.residual_norm)
    # the problem recovers: a new instance runs after the failure
    r, _ = res.problem.run([0.1, 0.0, 0.0])
    assert np.all(np.isfinite(r))
    res.problem.close()


def test_fmu_that_returns_nan_mid_trim_ends_with_nan_and_best_iterate(fmus):
    m = parse_mapping(rotor_mapping(fmus["rotor"], nan_above=0.15))
    res = trim_fmu(m, FlightCondition(speed_m_s=30.0))
    assert not res.success and res.reason == "nan"
    assert res.x_named["collective"] <= 0.15 and math.isfinite(res.residual_norm)
    res.problem.close()


def test_slow_fmu_is_stopped_by_the_timeout(fmus):
    d = rotor_mapping(fmus["rotor"], sleep_s=0.01)
    d["timing"]["timeout_s"] = 0.3
    res = trim_fmu(parse_mapping(d), FlightCondition())
    assert res.reason == "error" and isinstance(res.exception, TimeoutError)
    res.problem.close()


def test_fmu_that_crashes_its_process_ends_the_trim_with_error_and_best_iterate(fmus):
    m = parse_mapping(rotor_mapping(fmus["rotor"], segfault_above=0.15))
    res = trim_fmu(m, FlightCondition(speed_m_s=30.0))
    assert not res.success and res.reason == "error"
    assert "SIGSEGV" in res.message and "RotorBody.fmu" in res.message, res.message
    assert res.x_named["collective"] <= 0.15 and math.isfinite(res.residual_norm)
    # this process lives on, and the problem recovers: the next run starts a fresh FMU process
    r, _ = res.problem.run([0.1, 0.0, 0.0])
    assert np.all(np.isfinite(r))
    res.problem.close()


def test_fmu_step_that_never_returns_is_ended_after_the_timeout(fmus):
    from rotortrim.adapters.fmi import HOST_GRACE_S

    d = rotor_mapping(fmus["rotor"], hang_above=0.05)
    d["timing"]["timeout_s"] = 0.5
    p = FMUTrimProblem(parse_mapping(d), FlightCondition())
    t0 = time.monotonic()
    with pytest.raises(TimeoutError, match="never returns"):
        p.run([0.1, 0.0, 0.0])
    assert time.monotonic() - t0 < 0.5 + HOST_GRACE_S + 5.0
    p.close()


def _maps_with(text: str) -> list[str]:
    with open("/proc/self/maps", encoding="utf-8") as fh:
        return [line for line in fh if text in line]


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads /proc/self/maps (Linux)")
def test_no_fmu_binary_is_loaded_into_this_process(fmus):
    res = trim_fmu(parse_mapping(rotor_mapping(fmus["rotor"])), FlightCondition(speed_m_s=10.0))
    assert res.success, res.message
    assert _maps_with("rotortrim-fmu-") == [] and _maps_with("pythonfmu") == []
    res.problem.close()


def _toml(mapping: dict) -> str:
    """The mapping dict as a TOML mapping file (the shapes used here: tables, one nested table, arrays of
    tables; values str, bool, int, float)."""

    def value(v) -> str:
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, bool):
            return "true" if v else "false"
        return repr(v)

    lines: list[str] = []
    for key, section in mapping.items():
        if isinstance(section, list):
            for item in section:
                lines += [f"[[{key}]]", *(f"{k} = {value(v)}" for k, v in item.items())]
        else:
            lines.append(f"[{key}]")
            lines += [f"{k} = {value(v)}" for k, v in section.items() if not isinstance(v, dict)]
            for k, sub in section.items():
                if isinstance(sub, dict):
                    lines += [f"[{key}.{k}]", *(f"{kk} = {value(vv)}" for kk, vv in sub.items())]
    return "\n".join(lines) + "\n"


def test_cli_trim_of_an_fmu_that_prints_keeps_the_json_on_stdout_and_exits_cleanly(fmus, tmp_path):
    mapping = tmp_path / "rotor.toml"
    mapping.write_text(_toml(rotor_mapping(fmus["rotor"], chatter=1.0)), encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "rotortrim.cli.main", "trim", "--model", f"fmu:{fmus['rotor']}",
                          "--mapping", str(mapping), "--speed", "30", "--epsilon", "1e-9", "--json", "-"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    d = json.loads(out.stdout)  # the FMU's prints went to standard error
    assert d["converged"] is True
    # the built-in trims' schema: unit-suffixed keys, angles in deg (the mapping's variables are in rad)
    assert list(d["variables"]) == ["collective_deg", "cyclic_deg", "pitch_deg"] and d["status"] == "converged"
    np.testing.assert_allclose(np.radians([d["variables"][k] for k in ("collective_deg", "cyclic_deg", "pitch_deg")]),
                               rotor_closed_form(30.0), atol=1e-6)
    assert d["units"]["pitch_deg"] == "deg" and "rotortrim_version" in d and d["within_limits"] is True
    assert "RotorBody: step" in out.stderr
    assert "corrupted" not in out.stderr and "Warning" not in out.stderr


def test_an_fmu_without_a_binary_for_this_platform_is_a_named_error_before_any_run(fmus, tmp_path):
    import fmpy

    stripped = tmp_path / "NoBinary.fmu"
    with zipfile.ZipFile(fmus["rotor"]) as src, zipfile.ZipFile(stripped, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith(f"binaries/{fmpy.platform}/"):
                dst.writestr(item, src.read(item))
    with pytest.raises(ModelError, match=rf"no binary for this platform \(binaries/{fmpy.platform}/RotorBody"):
        FMUTrimProblem(parse_mapping(rotor_mapping(stripped)))
    from rotortrim.cli.main import main

    mapping = tmp_path / "m.toml"
    mapping.write_text(_toml(rotor_mapping(stripped)), encoding="utf-8")
    assert main(["trim", "--model", f"fmu:{stripped}", "--mapping", str(mapping)]) == 2


def _fake_fmu(path: Path, version: str, cs: bool, me: bool) -> Path:
    parts = [f'<fmiModelDescription fmiVersion="{version}" modelName="m" guid="{{0}}">']
    if cs:
        parts.append('<CoSimulation modelIdentifier="m"/>')
    if me:
        parts.append('<ModelExchange modelIdentifier="m"/>')
    parts.append("<ModelVariables/><ModelStructure/></fmiModelDescription>")
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", '<?xml version="1.0"?>' + "".join(parts))
    return path


def test_unsupported_fmus_are_named_errors(fmus, tmp_path):
    base = rotor_mapping(fmus["rotor"])
    for name, version, cs, me, words in (("me.fmu", "2.0", False, True, "model-exchange only"),
                                          ("v1.fmu", "1.0", True, False, "FMI version '1.0'"),
                                          ("v3.fmu", "3.0", True, False, "FMI version '3.0'")):
        fmu = _fake_fmu(tmp_path / name, version, cs, me)
        with pytest.raises(ModelError, match=words):
            FMUTrimProblem(parse_mapping(base), fmu=fmu)
    (tmp_path / "junk.fmu").write_text("not a zip")
    with pytest.raises(ModelError, match="not a readable FMU"):
        FMUTrimProblem(parse_mapping(base), fmu=tmp_path / "junk.fmu")
    with pytest.raises(ModelError, match="no such file"):
        FMUTrimProblem(parse_mapping(base), fmu=tmp_path / "missing.fmu")


def test_mapping_errors_name_the_entry(fmus):
    base = rotor_mapping(fmus["rotor"])
    bad = {**base, "variables": [{**base["variables"][0], "variable": "colective"}, *base["variables"][1:]]}
    with pytest.raises(ModelError, match="no variable variables \\('collective'\\).variable = 'colective'"):
        FMUTrimProblem(parse_mapping(bad))
    bad = {**base, "residuals": [{"name": "udot", "variable": "collective"}, *base["residuals"][1:]]}
    # a residual read back from an input would converge by reading back what the trim wrote: refused
    with pytest.raises(ModelError, match=r"residuals \('udot'\).variable = 'collective' has causality 'input', "
                                         r"needs output or local or calculatedParameter"):
        FMUTrimProblem(parse_mapping(bad))
    bad = {**base, "hold": {"states": {"u_m_s": "udot"}}}
    with pytest.raises(ModelError, match="causality 'output'"):
        FMUTrimProblem(parse_mapping(bad))
    no_range = {**base, "variables": [{k: v for k, v in base["variables"][0].items() if k != "upper"}]}
    with pytest.raises(MappingError, match=r"variables\[0\] \(collective\)\.upper: missing required key: every trim variable needs a range"):
        parse_mapping(no_range)
    with pytest.raises(MappingError, match="needs \\[hold\\]"):
        parse_mapping({k: v for k, v in base.items() if k != "hold"})
    with pytest.raises(MappingError, match="unknown key"):
        parse_mapping({**base, "timing": {**base["timing"], "settle": 3}})
    with pytest.raises(MappingError, match="dt_s"):
        FMUTrimProblem(parse_mapping({**base, "timing": {k: v for k, v in base["timing"].items() if k != "dt_s"}}))


def test_a_condition_the_mapping_does_not_apply_is_refused_before_any_run(fmus):
    """The aeroplane's mapping applies speed and climb ([condition]); the rotor's applies the speeds, climb
    and sideslip through the held u, w and no body rates: a sideslip, an altitude or a turn they cannot
    apply is refused (it was echoed in the result and ignored), naming the field and the mapping entry."""
    plane = parse_mapping(aeroplane_mapping(fmus["aeroplane"]))
    with pytest.raises(ValueError, match=r"FlightCondition.sideslip_deg = 5: .* does not apply it .*\[hold.states\] "
                                         r"v_m_s"):
        FMUTrimProblem(plane, FlightCondition(speed_m_s=50.0, sideslip_deg=5.0))
    with pytest.raises(ValueError, match=r"FlightCondition.altitude_m = 1000: .*\[condition\] altitude_m"):
        FMUTrimProblem(plane, FlightCondition(speed_m_s=50.0, altitude_m=1000.0))
    rotor = parse_mapping(rotor_mapping(fmus["rotor"]))  # holds u, w, q: a longitudinal model
    with pytest.raises(ValueError, match=r"FlightCondition.bank_deg = 20: .*p_rad_s and q_rad_s and r_rad_s"):
        FMUTrimProblem(rotor, FlightCondition(speed_m_s=30.0, bank_deg=20.0))
    with pytest.raises(ValueError, match=r"FlightCondition.lateral_speed_m_s = 3: .*v_m_s"):
        FMUTrimProblem(rotor, FlightCondition(speed_m_s=30.0, lateral_speed_m_s=3.0))
    FMUTrimProblem(rotor, FlightCondition(speed_m_s=30.0, climb_m_s=-2.0)).close()  # in u and w: applied
    # from the command line: exit 2 before any run, the flag named
    from rotortrim.cli.main import main

    assert main(["trim", "--model", f"fmu:{fmus['aeroplane']}", "--mapping", "/dev/null", "--speed", "50"]) == 2


def test_an_fmu_runs_where_sys_stderr_has_no_file_descriptor(fmus, capsys):
    """In a notebook or under capsys ``sys.stderr`` has no file descriptor: the FMU's process writes to the
    process's own standard error instead (Popen would refuse the stream)."""
    import io
    import sys as _sys

    with pytest.raises(io.UnsupportedOperation):
        _sys.stderr.fileno()
    res = trim_fmu(parse_mapping(rotor_mapping(fmus["rotor"])), FlightCondition(speed_m_s=10.0))
    assert res.success, res.message
    res.problem.close()
