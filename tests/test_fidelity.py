"""Model fidelity (issue 7): drivetrain reactions, fuselage forms, wake-skew wash, the quasi-static tail rotor.

Each test checks a closed form, a balance or a bound with its reason; the bell206 speed sweep checks that
the built-in model trims from a zero guess wherever it must.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rotortrim.aircraft import load_aircraft_toml
from rotortrim.model import layout as L
from rotortrim.model.aircraft import aircraft_rhs
from rotortrim.model.inflow import WASH_EDGE, rotor_wash
from rotortrim.model.pack import pack
from rotortrim.problems.rotorcraft import trim
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator, controls_array


def _rhs(sim, x, u, fc, hold=True):
    """One evaluation of the compiled right-hand side: (xdot, y)."""
    xdot = np.zeros(sim.n_states)
    y = np.zeros(sim.n_outputs)
    aircraft_rhs(x, u, fc.environment(), hold, sim.model, xdot, y, np.zeros(sim.n_work))
    return xdot, y


def _with_drivetrain(ac, **kw):
    return dataclasses.replace(ac, drivetrain=dataclasses.replace(ac.drivetrain, **kw))


def _settled(sim, fc, u, revolutions=6):
    return sim.run(sim.initial_state(fc, pitch_rad=-0.03), u, fc, revolutions=revolutions).state


# ------------------------------------------------------------------------------------------- 1. drivetrain


@pytest.mark.parametrize("speed", [0.0, 40.0])
def test_free_drivetrain_with_engine_at_demand_equals_governed(bell206, speed):
    """With the engine torque equal to the instantaneous demand sum_i gear_i Q_i, dOmega/dt = 0 and the body
    receives exactly what a governed drivetrain passes: the same six body accelerations to round-off."""
    fc = FlightCondition(speed_m_s=speed)
    u = controls_array({"collective": 7.0, "longitudinal_cyclic": 1.0, "pedal": 5.0})
    gov = Simulator(bell206)
    x = _settled(gov, fc, u)
    xd_gov, y_gov = _rhs(gov, x, u, fc)
    j = 1100.0
    probe = Simulator(_with_drivetrain(bell206, mode="free", polar_inertia_kgm2=j, engine_torque_Nm=0.0))
    xd0, _ = _rhs(probe, x, u, fc)
    demand = -j * xd0[L.X_OMEGA]  # J dOmega/dt = 0 - demand
    assert demand > 0.0
    free = Simulator(_with_drivetrain(bell206, mode="free", polar_inertia_kgm2=j, engine_torque_Nm=demand))
    xd_free, y_free = _rhs(free, x, u, fc)
    assert abs(xd_free[L.X_OMEGA]) < 1e-12
    # round-off: the accelerations are sums of loads of order 1e4 N, 1e4 N m
    np.testing.assert_allclose(y_free[:6], y_gov[:6], rtol=1e-12, atol=1e-12)


def test_engine_off_yaw_moment_is_the_rotors_own_torques(bell206):
    """Engine off (autorotation): the body's moment is the sum of the rotors' loads, each with its own torque
    about its own shaft, minus J dOmega/dt about the main shaft; the main rotor's yaw moment is its own
    torque (vertical shaft at the CG's vertical: moment arm of the in-plane forces only)."""
    j = 1100.0
    ac = dataclasses.replace(
        _with_drivetrain(bell206, mode="free", polar_inertia_kgm2=j, engine_torque_Nm=0.0),
        fuselage=None, surfaces=(),
    )
    sim = Simulator(ac)
    fc = FlightCondition(speed_m_s=30.0)
    u = controls_array({"collective": 2.0, "pedal": 4.0})
    x = _settled(Simulator(dataclasses.replace(bell206, fuselage=None, surfaces=())), fc, u)
    xdot, y = _rhs(sim, x, u, fc)
    p = sim.packed
    inertia = np.array(p.mp[L.M_I : L.M_I + 9]).reshape(3, 3)
    m_body = inertia @ y[3:6]  # the reported accelerations (hold mode zeroes xdot); rates zero: I dw/dt = M
    names = [s.name for s in sim.output_signals]
    rotors_m = sum(np.array([y[names.index(f"{r}.m{a}")] for a in "xyz"]) for r in ("main", "tail"))
    n0 = -p.rp[0, L.R_DIR] * p.rp[0, L.R_C : L.R_C + 9].reshape(3, 3)[:, 2]  # rotation vector of the main shaft
    np.testing.assert_allclose(m_body, rotors_m - j * xdot[L.X_OMEGA] * n0, rtol=1e-10, atol=1e-9)
    # the main rotor's own torque reaches the body about its shaft: its body yaw moment equals its shaft torque
    # (aerodynamic plus the Coriolis torque of flapping) projected on body z, within its in-plane hub forces'
    # lever arm (hub 1.65 m above the CG, shaft tilted 5 deg: |r x F|_z <= 1.65 sin 5 deg |F_xy|)
    c = p.rp[0, L.R_C : L.R_C + 9].reshape(3, 3)
    r_h = p.rp[0, L.R_POS : L.R_POS + 3]
    f_main = np.array([y[names.index(f"main.f{a}")] for a in "xyz"])
    m_main = np.array([y[names.index(f"main.m{a}")] for a in "xyz"])
    q_shaft = p.rp[0, L.R_DIR] * (c.T @ (m_main - np.cross(r_h, f_main)))[2]
    assert abs(q_shaft) > 100.0  # the old model gave the body no yaw reaction at all in autorotation
    np.testing.assert_allclose((m_main - np.cross(r_h, f_main)) @ (-n0), q_shaft, rtol=1e-12)


# ------------------------------------------------------------------------------------------- 3. fuselage


COEFF_FUSELAGE = """
[fuselage]
position_m = [0.5, 0.0, 0.2]
model = "coefficients"
reference_area_m2 = 2.0
reference_length_m = 3.0
alpha_deg = [-180, -90, -10, 0, 10, 90, 180]
cx = [0.4, 0.0, -0.30, -0.25, -0.35, 0.0, 0.4]
cz = [0.0, 1.5, 0.20, -0.05, -0.30, -1.5, 0.0]
cm = [0.0, 0.1, -0.02, 0.01, 0.05, -0.1, 0.0]
beta_deg = [-90, 0, 90]
cy = [2.0, 0.0, -2.0]
cl = [0.05, 0.0, -0.05]
cn = [-0.3, 0.0, 0.3]
"""


def test_fuselage_coefficient_tables_closed_form(bare_aircraft, bell206):
    """X = q_xz S C_X(alpha), Z = q_xz S C_Z(alpha), M = q_xz S l C_M(alpha), Y = q S C_Y(beta),
    L = q S l C_L(beta), N = q S l C_N(beta), linear between breakpoints, plus r x F about the CG."""
    from rotortrim.aircraft.loader import aircraft_to_toml

    text = aircraft_to_toml(bare_aircraft) + COEFF_FUSELAGE
    ac = load_aircraft_toml(text, "coeff.toml")
    sim = Simulator(ac)
    fc = FlightCondition(speed_m_s=40.0, sideslip_deg=6.0)
    pitch = math.radians(4.0)
    x = sim.initial_state(fc, pitch_rad=pitch)
    _, y = _rhs(sim, x, controls_array(None), fc)
    v = x[0:3]
    rho = fc.environment()[L.E_RHO]
    alpha = math.degrees(math.atan2(v[2], v[0]))
    beta = math.degrees(math.asin(v[1] / np.linalg.norm(v)))
    f = ac.fuselage
    qa = 0.5 * rho * (v[0] ** 2 + v[2] ** 2) * 2.0
    qb = 0.5 * rho * (v @ v) * 2.0
    force = np.array([qa * np.interp(alpha, f.alpha_deg, f.cx), qb * np.interp(beta, f.beta_deg, f.cy),
                      qa * np.interp(alpha, f.alpha_deg, f.cz)])
    moment = np.array([qb * 3.0 * np.interp(beta, f.beta_deg, f.cl), qa * 3.0 * np.interp(alpha, f.alpha_deg, f.cm),
                       qb * 3.0 * np.interp(beta, f.beta_deg, f.cn)]) + np.cross([0.5, 0.0, 0.2], force)
    names = [s.name for s in sim.output_signals]
    got = np.array([y[names.index(f"fuselage.{k}")] for k in ("fx", "fy", "fz", "mx", "my", "mz")])
    np.testing.assert_allclose(got, np.concatenate([force, moment]), rtol=1e-12)


def test_drag_area_fuselage_has_no_lift_slope(bell206):
    """The drag-area form is quadratic in each velocity component: at 2 deg angle of attack the vertical force
    is q f_z sin^2(2 deg) (0.12 % of q f_z), where the old |V| V_z form gave a lift slope of f_z per rad."""
    fus = dataclasses.replace(bell206.fuselage, wash_rotor="", wash_factor=0.0)
    ac = dataclasses.replace(bell206, rotors=(), surfaces=(), fuselage=fus)
    sim = Simulator(ac)
    fc = FlightCondition(speed_m_s=60.0)
    a = math.radians(2.0)
    _, y = _rhs(sim, sim.initial_state(fc, pitch_rad=a), controls_array(None), fc)
    q = 0.5 * fc.environment()[L.E_RHO] * 60.0**2
    fz = y[[s.name for s in sim.output_signals].index("fuselage.fz")]
    assert fz == pytest.approx(-q * fus.drag_area_z_m2 * math.sin(a) * abs(math.sin(a)), rel=1e-12)


def test_rotor_wash_follows_the_skewed_wake(bell206):
    """The wash at a point below the disc: full inside the wake cylinder, none outside; in forward flight the
    cylinder's axis at depth d has moved d V_xy / V_d downstream, so a point behind the hub at that distance is
    in the wash and the one under the hub no longer is."""
    p = pack(bell206)
    rp = p.rp
    x = np.zeros(p.n_states)
    v0 = 8.0
    x[int(rp[0, L.R_SOFF])] = v0
    r_h = rp[0, L.R_POS : L.R_POS + 3]
    c = rp[0, L.R_C : L.R_C + 9].reshape(3, 3)
    radius = rp[0, L.R_RADIUS]
    zero = (0.0, 0.0, 0.0)

    def wash(point_shaft, vb):
        r_p = r_h + c @ np.asarray(point_shaft, dtype=float)
        return np.array(rotor_wash(x, rp, 0, 1.5, tuple(r_p), tuple(vb), zero))

    along = 1.5 * v0 * c[:, 2]  # factor v_0 along z_s, in body axes
    np.testing.assert_allclose(wash((0.0, 0.0, 2.0), zero), along, rtol=1e-15)
    np.testing.assert_allclose(wash((0.0, (1 - 1.01 * WASH_EDGE) * radius, 2.0), zero), along, rtol=1e-15)
    np.testing.assert_array_equal(wash(((1 + 1.01 * WASH_EDGE) * radius, 0.0, 2.0), zero), 0.0)
    np.testing.assert_array_equal(wash((0.0, 0.0, -0.5), zero), 0.0)  # above the disc
    # forward flight, shaft frame velocity 20 m/s along x_s: at depth 3 m the axis is 3 * 20 / 8 = 7.5 m aft
    vb = c @ np.array([20.0, 0.0, 0.0])
    np.testing.assert_allclose(wash((-7.5, 0.0, 3.0), vb), along, rtol=1e-15)
    np.testing.assert_array_equal(wash((0.0, 0.0, 3.0), vb), 0.0)
    # halfway across the edge the smooth step gives half the wash
    np.testing.assert_allclose(wash((-7.5 - radius, 0.0, 3.0), vb), 0.5 * along, rtol=1e-12)


@pytest.mark.parametrize("speed", [float(v) for v in range(0, 70, 5)])
def test_bell206_trims_from_zero_guess(speed):
    """The built-in model (rotor wash on the fuselage, stabiliser and fin; quadratic drag areas) trims from a
    zero guess at every speed 0..65 m/s with the library's defaults (measured: 3-7 iterations)."""
    r = trim("bell206", speed_m_s=speed)
    assert r.success and r.reason == "converged", (speed, r.message)
    assert r.residual_norm < 1e-3
    assert r.outputs["main.stop_deg"] == 0.0  # no spurious high-teeter equilibrium


# ------------------------------------------------------------------------------------------- 5. tail rotor


@pytest.mark.parametrize("speed", [30.0, 50.0])
def test_quasi_steady_tail_rotor_passes_no_spurious_hub_moment(speed):
    """The teetering tail rotor (no hinge offset, no spring) flaps quasi-statically: about its own hub it passes
    no moment in its disc plane but the sections' pitching and drag moments. With rigid blades the model
    passed 66 N m at 30 m/s and 155 N m at 50 m/s (issue 7); now below 1 N m, 0.2-0.3 % of the moment of its
    thrust about the CG."""
    r = trim("bell206", speed_m_s=speed)
    assert r.success
    sim = r.problem.simulator
    p = sim.packed
    o = r.outputs
    c = p.rp[1, L.R_C : L.R_C + 9].reshape(3, 3)
    r_h = p.rp[1, L.R_POS : L.R_POS + 3]
    f_b = np.array([o[f"tail.f{a}_N"] for a in "xyz"])
    m_b = np.array([o[f"tail.m{a}_Nm"] for a in "xyz"])
    m_shaft = c.T @ (m_b - np.cross(r_h, f_b))
    assert np.hypot(m_shaft[0], m_shaft[1]) < 1.0
    # and it flaps: the advancing side's lift tilts its disc by about a degree or two back from the wind
    assert 0.5 < abs(o["tail.beta1c_deg"]) < 4.0
