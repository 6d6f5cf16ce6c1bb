"""The generic trim solver on two models that are not helicopters.

1. A Cessna-172-like light aeroplane, longitudinal, run in **hold mode**: airspeed, flight
   path angle, pitch attitude and pitch rate (zero) are held; the propeller/engine speed is
   a real state integrated in time (RK4) until it has settled, and the body accelerations
   ``u'``, ``w'``, ``q'`` are averaged over the end of the run. Trim variables: pitch
   attitude, elevator, throttle. The trim is checked against an independent closed form
   (force balance in wind axes, moment balance, algebraic steady state of the engine).
2. A damped oscillator forced at a fixed frequency (a flapping blade in all but name),
   integrated in time with a whole number of steps per period; the residuals are averages
   over whole periods of nonlinear functions of its response. Checked against the
   harmonic-balance closed form.

Neither model knows anything about the solver beyond the ``TrimProblem`` protocol, and
the solver knows nothing about them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve

G0 = 9.80665  # m/s^2
RHO0 = 1.225  # kg/m^3, ISA sea level

# --------------------------------------------------------------------------- Cessna 172-like data
# Geometry, weight and aerodynamic derivatives of the UIUC Applied Aerodynamics Group
# Cessna 172 linear model (J. Scott, M. Selig, 2000, after the FlightGear c172_aero.c model;
# "very similar to the Cessna 182 data in Roskam, Airplane Flight Dynamics and Automatic
# Flight Controls, Part I, pp. 480-482"): b = 35.8 ft, cbar = 4.9 ft, S = 174 ft^2,
# gross weight 2300 lb; Iyy = 1346 slug ft^2 (JSBSim c172p). Elevator positive trailing
# edge down, limits -28/+23 deg (JSBSim c172p).
FT, LB, SLUG_FT2 = 0.3048, 0.45359237, 1.3558179483
MASS = 2300.0 * LB  # 1043.3 kg
S_WING = 174.0 * FT**2  # 16.17 m^2
CBAR = 4.9 * FT  # 1.494 m
IYY = 1346.0 * SLUG_FT2  # 1825 kg m^2
CL0, CL_ALPHA, CL_DE = 0.31, 5.143, 0.43  # -, 1/rad, 1/rad
CD0, K_INDUCED = 0.031, 0.054  # -, 1/(pi e AR)
CM0, CM_ALPHA, CM_DE = -0.015, -0.89, -1.28  # -, 1/rad, 1/rad
# Propeller and engine: 75 in fixed-pitch propeller, Lycoming O-320 (160 hp at 2700 rpm).
# The thrust and power coefficients are simple quadratic fits in advance ratio J = V/(n D)
# of the shape of a fixed-pitch propeller map (eta ~ 0.7 at cruise J ~ 0.7); illustrative.
PROP_D = 75.0 * 0.0254  # 1.905 m
CT0, CT2 = 0.095, 0.10  # C_T = CT0 - CT2 J^2
CP0, CP2 = 0.060, 0.03  # C_P = CP0 - CP2 J^2
P_MAX = 160.0 * 745.7  # W
OMEGA_MAX = 2700.0 * 2.0 * math.pi / 60.0  # rad/s
Q_MAX = P_MAX / OMEGA_MAX  # N m, piston engine: torque ~ throttle, ~ independent of rpm
I_ROT = 2.0  # kg m^2, propeller + crankshaft polar inertia (illustrative)


def propeller(omega, V, rho=RHO0):
    """Thrust (N) and absorbed torque (N m) of the propeller at shaft speed ``omega`` (rad/s)."""
    n = omega / (2.0 * math.pi)
    # n^2 C_T(J) = CT0 n^2 - CT2 V^2/D^2: written this way it stays finite as n -> 0
    thrust = rho * PROP_D**4 * (CT0 * n**2 - CT2 * (V / PROP_D) ** 2)
    torque = rho * PROP_D**5 * (CP0 * n**2 - CP2 * (V / PROP_D) ** 2) / (2.0 * math.pi)
    return thrust, torque


def aero(alpha, de, V, rho=RHO0):
    """Lift, drag (N) and pitching moment (N m) about the CG (thrust line through the CG)."""
    qS = 0.5 * rho * V**2 * S_WING
    CL = CL0 + CL_ALPHA * alpha + CL_DE * de
    CD = CD0 + K_INDUCED * CL**2
    Cm = CM0 + CM_ALPHA * alpha + CM_DE * de
    return qS * CL, qS * CD, qS * CBAR * Cm


class LightAeroplaneHold(TrimProblem):
    """Longitudinal Cessna-172-like aeroplane in hold mode.

    Held: true airspeed ``V`` (m/s), flight path angle ``gamma`` (rad), pitch rate 0, and
    the pitch attitude (a trim variable; ``alpha = theta - gamma``). Integrated in time: the
    engine/propeller speed, ``I dOmega/dt = Q_engine(throttle) - Q_prop(Omega, V)``, by RK4 at
    ``dt``, for ``settle_s`` (``settle_warm_s`` when warm-started from a previous run's
    settled speed), then averaged over ``average_s``. Residuals: body-axis accelerations
    (x forward, z down)::

        u' = X/m - g sin(theta)        w' = Z/m + g cos(theta)        q' = M/Iyy
    """

    variables = (
        Variable("theta", "rad", scale=0.1, perturbation=1e-6, max_step=math.radians(5.0),
                 lower=math.radians(-30.0), upper=math.radians(30.0)),
        Variable("elevator", "rad", scale=0.1, perturbation=1e-6, max_step=math.radians(5.0),
                 lower=math.radians(-28.0), upper=math.radians(23.0)),
        Variable("throttle", "", scale=0.5, perturbation=1e-6, max_step=0.2, lower=0.0, upper=1.0),
    )  # fmt: skip
    residuals = (Residual("udot", "m/s^2"), Residual("wdot", "m/s^2"), Residual("qdot", "rad/s^2"))

    def __init__(self, V, gamma=0.0, dt=0.05, settle_s=16.0, settle_warm_s=4.0, average_s=1.0,
                 omega_start=2000.0 * 2.0 * math.pi / 60.0):  # fmt: skip
        self.V, self.gamma, self.dt = float(V), float(gamma), float(dt)
        self.settle_s, self.settle_warm_s, self.average_s = settle_s, settle_warm_s, average_s
        self.omega_start = omega_start

    def accelerations(self, theta, de, omega):
        alpha = theta - self.gamma
        lift, drag, moment = aero(alpha, de, self.V)
        thrust, _ = propeller(omega, self.V)
        X = thrust - drag * np.cos(alpha) + lift * np.sin(alpha)
        Z = -drag * np.sin(alpha) - lift * np.cos(alpha)
        return np.stack([X / MASS - G0 * np.sin(theta), Z / MASS + G0 * np.cos(theta), moment / IYY], axis=-1)

    def omega_dot(self, omega, throttle):
        _, q_prop = propeller(omega, self.V)
        return (throttle * Q_MAX - q_prop) / I_ROT

    def evaluate(self, X, warm_start=None, stencil=None):
        X = np.atleast_2d(np.asarray(X, dtype=float))
        theta, de, throttle = X.T
        omega = np.full(X.shape[0], self.omega_start if warm_start is None else warm_start["omega"])
        settle = self.settle_s if warm_start is None else self.settle_warm_s
        n_settle, n_avg = round(settle / self.dt), round(self.average_s / self.dt)
        dt, acc = self.dt, np.zeros((X.shape[0], 3))
        for step in range(n_settle + n_avg):
            if step >= n_settle:
                acc += self.accelerations(theta, de, omega)
            k1 = self.omega_dot(omega, throttle)
            k2 = self.omega_dot(omega + 0.5 * dt * k1, throttle)
            k3 = self.omega_dot(omega + 0.5 * dt * k2, throttle)
            k4 = self.omega_dot(omega + dt * k3, throttle)
            omega = omega + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        acc /= n_avg
        thrust, _ = propeller(omega, self.V)
        lift, drag, moment = aero(theta - self.gamma, de, self.V)
        outputs = [
            {"thrust_N": t, "rpm": o * 60 / (2 * math.pi), "lift_N": li, "drag_N": d, "moment_Nm": m}
            for t, o, li, d, m in zip(thrust, omega, lift, drag, moment, strict=True)
        ]
        return Evaluation(
            residuals=acc,
            states=[{"omega": float(o)} for o in omega],
            outputs=outputs,
            rhs_evaluations=4 * (n_settle + n_avg) * X.shape[0],
            simulations=X.shape[0],
        )


def closed_form_trim(V, gamma):
    """Independent trim: wind-axis force balance, Cm = 0, engine torque = propeller torque.

    ``L + T sin(alpha) = W cos(gamma)``, ``T cos(alpha) = D + W sin(gamma)``, ``Cm = 0``
    reduce to one equation in ``alpha``; the propeller fits are then inverted for the
    shaft speed giving that thrust, and the throttle is the torque it absorbs over Q_MAX.
    """
    W = MASS * G0

    def elevator(a):
        return -(CM0 + CM_ALPHA * a) / CM_DE

    def thrust(a):
        _, drag, _ = aero(a, elevator(a), V)
        return (drag + W * math.sin(gamma)) / math.cos(a)

    def lift_balance(a):
        lift, _, _ = aero(a, elevator(a), V)
        return lift + thrust(a) * math.sin(a) - W * math.cos(gamma)

    alpha = brentq(lift_balance, -0.2, 0.4, xtol=1e-15, rtol=1e-15)
    T = thrust(alpha)
    n2 = (T / (RHO0 * PROP_D**4) + CT2 * (V / PROP_D) ** 2) / CT0
    omega = 2.0 * math.pi * math.sqrt(n2)
    _, q_prop = propeller(omega, V)
    return {"theta": alpha + gamma, "elevator": elevator(alpha), "throttle": q_prop / Q_MAX,
            "alpha": alpha, "thrust_N": T, "rpm": omega * 60 / (2 * math.pi)}  # fmt: skip


@pytest.mark.parametrize(("V", "gamma_deg"), [(55.0, 0.0), (40.0, 4.0), (60.0, -3.0)])
def test_light_aeroplane_trims_from_zero_to_closed_form(V, gamma_deg):
    gamma = math.radians(gamma_deg)
    problem = LightAeroplaneHold(V, gamma)
    res = solve(problem, epsilon=1e-8)  # zero guess: level attitude, neutral elevator, idle
    assert res.success, res.message
    assert res.nit <= 10 and res.residual_norm < 1e-8
    ref = closed_form_trim(V, gamma)
    for name in ("theta", "elevator", "throttle"):
        assert res.x_named[name] == pytest.approx(ref[name], abs=1e-8), name
    assert 0.0 < res.x_named["throttle"] < 1.0
    # the settled outputs of the final base run satisfy the balances in wind axes
    out, W, alpha = res.outputs, MASS * G0, res.x_named["theta"] - gamma
    assert out["thrust_N"] == pytest.approx(ref["thrust_N"], rel=1e-8)
    assert out["lift_N"] + out["thrust_N"] * math.sin(alpha) == pytest.approx(W * math.cos(gamma), rel=1e-9)
    assert out["thrust_N"] * math.cos(alpha) == pytest.approx(out["drag_N"] + W * math.sin(gamma), rel=1e-8)
    assert abs(out["moment_Nm"]) < 1e-8 * IYY
    assert out["rpm"] == pytest.approx(ref["rpm"], rel=1e-8)
    assert res.state["omega"] == pytest.approx(ref["rpm"] * 2 * math.pi / 60, rel=1e-8)
    # the limiter worked on the way from the zero guess and had let go by the end
    assert np.any(res.history[0].limited) and not np.any(res.history[res.nit - 1].limited)
    assert res.nrhs == res.nsim * round(17.0 / 0.05) * 4  # every run: 17 s of RK4 steps


def test_light_aeroplane_warm_start_and_broyden_agree_and_cost_less():
    V, gamma = 55.0, 0.0
    ref = closed_form_trim(V, gamma)
    cold = solve(LightAeroplaneHold(V, gamma), epsilon=1e-8)
    warm = solve(LightAeroplaneHold(V, gamma), epsilon=1e-8, warm_start=True)
    cheap = solve(LightAeroplaneHold(V, gamma), epsilon=1e-8, warm_start=True, jacobian_update="broyden")
    for res in (cold, warm, cheap):
        assert res.success, res.message
        np.testing.assert_allclose(res.x, [ref["theta"], ref["elevator"], ref["throttle"]], atol=1e-7)
    # warm runs settle 4 s instead of 16 s: a few more iterations (each run starts from the
    # previous iterate's engine speed, not quite settled after a big throttle step), but far
    # fewer right-hand-side evaluations (here about 18k instead of 33k)
    assert warm.nrhs < 0.7 * cold.nrhs
    assert cheap.nsim < warm.nsim


# --------------------------------------------------------------------------- forced oscillator


class ForcedOscillatorHold(TrimProblem):
    """A damped oscillator forced once per period of a fixed-speed "rotor".

    ``beta'' + 2 zeta omega beta' + omega^2 beta = G + Fc cos(psi) + Fs sin(psi)``,
    ``psi = Omega t``: a flapping blade with Lock number 8 and flap frequency 1.04/rev.
    Integrated by RK4 with ``steps_per_period`` steps for ``settle_periods`` whole periods
    from rest, then sampled over ``average_periods`` whole periods. Residuals (targets
    subtracted): ``mean(beta + beta^2/2)``, ``2 mean(beta cos psi)``, ``2 mean(beta sin psi)``.
    """

    OMEGA = 40.0  # rad/s
    NU = 1.04  # flap frequency / OMEGA
    LOCK = 8.0
    TARGET = np.array([0.05, 0.02, -0.01])

    variables = (
        Variable("G", "rad/s^2", scale=100.0, max_step=50.0),
        Variable("Fc", "rad/s^2", scale=30.0, max_step=50.0),
        Variable("Fs", "rad/s^2", scale=30.0, max_step=50.0),
    )
    residuals = (Residual("mean", "rad"), Residual("cos1", "rad"), Residual("sin1", "rad"))

    def __init__(self, steps_per_period=72, settle_periods=10, average_periods=2):
        self.N, self.n_settle, self.n_avg = steps_per_period, settle_periods, average_periods
        self.omega = self.NU * self.OMEGA
        self.zeta = self.LOCK / (16.0 * self.NU)

    def rhs(self, t, beta, dbeta, G, Fc, Fs):
        psi = self.OMEGA * t
        force = G + Fc * np.cos(psi) + Fs * np.sin(psi)
        return dbeta, force - 2.0 * self.zeta * self.omega * dbeta - self.omega**2 * beta

    def evaluate(self, X, warm_start=None, stencil=None):
        X = np.atleast_2d(np.asarray(X, dtype=float))
        G, Fc, Fs = X.T
        beta, dbeta = np.zeros(X.shape[0]), np.zeros(X.shape[0])
        dt = 2.0 * math.pi / self.OMEGA / self.N
        sums = np.zeros((X.shape[0], 3))
        n_total = (self.n_settle + self.n_avg) * self.N
        for k in range(n_total):
            t = k * dt
            if k >= self.n_settle * self.N:
                psi = self.OMEGA * t
                sums += np.stack(
                    [beta + 0.5 * beta**2, 2 * beta * np.cos(psi), 2 * beta * np.sin(psi)], axis=-1
                )
            a1, b1 = self.rhs(t, beta, dbeta, G, Fc, Fs)
            a2, b2 = self.rhs(t + dt / 2, beta + dt / 2 * a1, dbeta + dt / 2 * b1, G, Fc, Fs)
            a3, b3 = self.rhs(t + dt / 2, beta + dt / 2 * a2, dbeta + dt / 2 * b2, G, Fc, Fs)
            a4, b4 = self.rhs(t + dt, beta + dt * a3, dbeta + dt * b3, G, Fc, Fs)
            beta = beta + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            dbeta = dbeta + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        means = sums / (self.n_avg * self.N)
        return Evaluation(means - self.TARGET, rhs_evaluations=4 * n_total * X.shape[0])

    def closed_form(self):
        """Harmonic balance: beta = b0 + a cos(psi) + b sin(psi) in steady state."""
        c0, a, b = self.TARGET
        b0 = -1.0 + math.sqrt(1.0 + 2.0 * (c0 - 0.25 * (a * a + b * b)))  # b0 + (b0^2 + (a^2+b^2)/2)/2 = c0
        H_inv = self.omega**2 - self.OMEGA**2 + 2j * self.zeta * self.omega * self.OMEGA
        F = (a - 1j * b) * H_inv  # forcing Fc - i Fs gives response (a - i b) e^{i psi}
        return np.array([self.omega**2 * b0, F.real, -F.imag])


def test_forced_oscillator_period_averages_trim_to_harmonic_balance():
    problem = ForcedOscillatorHold()
    res = solve(problem, epsilon=1e-8)
    assert res.success, res.message
    assert res.nit <= 6 and res.residual_norm < 1e-8
    ref = problem.closed_form()
    # RK4 at 72 steps per period: the discrete steady response differs from the exact one
    # by O((Omega dt)^4), about 1e-6 relative here; averages over whole periods are exact
    np.testing.assert_allclose(res.x, ref, rtol=5e-6)
    finer = solve(ForcedOscillatorHold(steps_per_period=144), res.x, epsilon=1e-8)
    assert np.max(np.abs(finer.x - ref) / np.abs(ref)) < np.max(np.abs(res.x - ref) / np.abs(ref)) / 8
