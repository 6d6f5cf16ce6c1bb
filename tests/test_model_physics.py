"""Physics of the built-in model against closed forms (blade element, momentum, flap dynamics, rigid body).

Every test runs a synthetic aircraft (``conftest.rotor_aircraft``: one rotor at the CG, linear zero-drag
airfoil, no tip loss, no root cutout) or the Bell 206 in hold mode, and compares averaged outputs with a
textbook result or with an exact identity of the equations (mirror symmetry, energy, conservation laws).
References: Johnson, *Helicopter Theory* (1980) ch. 2, 5, 9; Gessow & Myers (1952) ch. 8; Padfield (2007).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import CHORD_M, LIFT_SLOPE, OMEGA_RAD_S, RADIUS_M, RHO, blade_inertia
from scipy.optimize import brentq, curve_fit

from rotortrim.aircraft import Surface
from rotortrim.atmosphere import G0_M_S2
from rotortrim.model import layout as L
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator

AREA = math.pi * RADIUS_M**2
TIP_SPEED = OMEGA_RAD_S * RADIUS_M
G = G0_M_S2
SPR = 36


def hover():
    return FlightCondition(density_kg_m3=RHO)


def settle(sim, condition, controls, *, revolutions=20, average=2, record=False, **state):
    """Hold-mode run from rest (rotor states zero) at the given attitude/rates."""
    x0 = sim.initial_state(condition, **state)
    return sim.run(
        x0, controls, condition, revolutions=revolutions, average_revolutions=average, record=record
    )


def shaft_matrix(sim, i=0):
    """C_bs of rotor ``i`` (v_body = C_bs v_shaft)."""
    return sim.packed.rp[i, L.R_C : L.R_C + 9].reshape(3, 3)


def hub_velocity_shaft(sim, x0, i=0):
    r_h = sim.packed.rp[i, L.R_POS : L.R_POS + 3]
    return shaft_matrix(sim, i).T @ (x0[0:3] + np.cross(x0[3:6], r_h))


def rotor_vector(r, what="f"):
    keys = ("fx", "fy", "fz") if what == "f" else ("mx", "my", "mz")
    return np.array([r.average(f"main.{k}") for k in keys])


def lock_number(hinge_offset_m=0.0):
    inertia, _ = blade_inertia(hinge_offset_m)
    return RHO * LIFT_SLOPE * CHORD_M * RADIUS_M**4 / inertia


def solidity(n_blades):
    return n_blades * CHORD_M / (math.pi * RADIUS_M)


# ============================================================================ 1. hover: blade element + momentum


def momentum_hover_ct(sigma, theta_75, theta_tw):
    """Combined blade-element/momentum hover: CT = (sigma a/2)(theta_0/3 + theta_tw/4 - lambda/2), CT = 2 lambda^2.

    theta_0 is the root pitch: the collective is set at 0.75 R, so theta_0 = theta_75 - 0.75 theta_tw.
    """
    k = sigma * LIFT_SLOPE / 2.0
    c = (theta_75 - 0.75 * theta_tw) / 3.0 + theta_tw / 4.0
    lam = (-k / 4.0 + math.sqrt(k * k / 16.0 + 2.0 * k * c)) / 2.0
    return 2.0 * lam * lam, lam


def exact_uniform_inflow_thrust(airfoil, n_blades, stations, theta_75, theta_tw):
    """Independent numpy blade-element sum (exact angles, same midpoint stations) solved with momentum theory."""
    edges = np.linspace(0.0, RADIUS_M, stations + 1)
    r = 0.5 * (edges[1:] + edges[:-1])
    dr = np.diff(edges)
    theta = theta_75 + theta_tw * (r / RADIUS_M - 0.75)
    u_t = OMEGA_RAD_S * r

    def thrust(vi):
        u = np.hypot(u_t, vi)
        lift = 0.5 * RHO * u * u * CHORD_M * dr * airfoil.cl_of(theta - np.arctan2(vi, u_t))
        return n_blades * float(np.sum(lift * u_t / u))

    vi = brentq(lambda v: thrust(v) - 2.0 * RHO * AREA * v * v, 1e-3, 50.0, xtol=1e-14, rtol=1e-15)
    return thrust(vi), vi


@pytest.mark.parametrize("coll_deg, twist_deg", [(4.0, 0.0), (8.0, -10.0), (12.0, -8.0)])
def test_hover_thrust_blade_element_momentum(rotor_aircraft, linear_airfoil, coll_deg, twist_deg):
    stations = 60
    sim = Simulator(rotor_aircraft(stations=stations, twist_deg=twist_deg))
    r = settle(sim, hover(), {"collective": coll_deg}, revolutions=30, record=True)

    # the inflow lag has settled: v_i no longer changes from one revolution to the next
    vi_hist = r.history[:, r.state_names.index("main.inflow")]
    assert abs(vi_hist[-1] - vi_hist[-1 - SPR]) < 1e-9 * vi_hist[-1]

    thrust = r.average("main.thrust")
    ct = thrust / (RHO * AREA * TIP_SPEED**2)
    ct_ref, lam_ref = momentum_hover_ct(solidity(2), math.radians(coll_deg), math.radians(twist_deg))
    assert ct == pytest.approx(ct_ref, rel=0.02)
    assert r.average("main.inflow") / TIP_SPEED == pytest.approx(lam_ref, rel=0.02)

    # and to solver precision against the same blade-element sum done independently (exact inflow angle)
    t_exact, vi_exact = exact_uniform_inflow_thrust(
        linear_airfoil, 2, stations, math.radians(coll_deg), math.radians(twist_deg)
    )
    assert thrust == pytest.approx(t_exact, rel=1e-6)
    assert r.average("main.inflow") == pytest.approx(vi_exact, rel=1e-6)


@pytest.mark.parametrize("hub, n_blades", [("teetering", 2), ("articulated", 3)])
def test_hover_power_is_induced_power_for_zero_drag(rotor_aircraft, hub, n_blades):
    """Zero profile drag, axisymmetric hover: P = T v_i exactly (every element's force is normal to its wind)."""
    sim = Simulator(rotor_aircraft(hub=hub, n_blades=n_blades, twist_deg=-8.0))
    r = settle(sim, hover(), {"collective": 8.0})
    assert r.average("main.power") == pytest.approx(r.average("main.thrust") * r.average("main.inflow"), rel=1e-9)
    assert r.average("main.power") == pytest.approx(r.average("main.torque") * OMEGA_RAD_S, rel=1e-12)


# ============================================================================ 2. induced velocity: momentum / Glauert


@pytest.mark.parametrize(
    "hub, n_blades, cutout, tip_loss", [("teetering", 2, 0.0, 1.0), ("articulated", 3, 0.5, 0.97)]
)
def test_hover_induced_velocity_momentum_theory(rotor_aircraft, hub, n_blades, cutout, tip_loss):
    """v_i = sqrt(T / (2 rho A)) whatever the blade details (cutout, tip loss, coning)."""
    ac = rotor_aircraft(
        hub=hub, n_blades=n_blades, root_cutout_m=cutout, tip_loss_factor=tip_loss, twist_deg=-8
    )
    sim = Simulator(ac)
    r = settle(sim, hover(), {"collective": 8.0})
    assert r.average("main.inflow") == pytest.approx(
        math.sqrt(r.average("main.thrust") / (2 * RHO * AREA)), rel=1e-6
    )


@pytest.mark.parametrize("hub, n_blades", [("teetering", 2), ("articulated", 3)])
@pytest.mark.parametrize(
    "speed, lateral, tilt, climb",
    [
        (10.0, 0.0, 5.0, 0.0),
        (30.0, 0.0, 8.0, 0.0),
        (50.0, 0.0, 10.0, -3.0),
        (20.0, 0.0, 0.0, 4.0),
        (15.0, 20.0, 3.0, 0.0),
    ],
)
def test_forward_flight_induced_velocity_glauert(rotor_aircraft, hub, n_blades, speed, lateral, tilt, climb):
    """v_i = T / (2 rho A sqrt(V_xy^2 + (V_c + v_i)^2)), V_xy and V_c from the hub velocity in the shaft frame."""
    sim = Simulator(rotor_aircraft(hub=hub, n_blades=n_blades, twist_deg=-8.0, tilt_fwd_deg=tilt))
    fc = FlightCondition(speed_m_s=speed, lateral_speed_m_s=lateral, climb_m_s=climb, density_kg_m3=RHO)
    x0 = sim.initial_state(fc, pitch_rad=-0.02, roll_rad=0.03)
    r = sim.run(
        x0, {"collective": 8.0, "longitudinal_cyclic": 2.0}, fc, revolutions=20, average_revolutions=2
    )
    vs = hub_velocity_shaft(sim, x0)
    v_xy, v_c = math.hypot(vs[0], vs[1]), -vs[2]
    vi, thrust = r.average("main.inflow"), r.average("main.thrust")
    assert v_xy > 0.9 * math.hypot(speed, lateral)
    assert vi == pytest.approx(thrust / (2 * RHO * AREA * math.hypot(v_xy, v_c + vi)), rel=3e-4)


@pytest.mark.parametrize("speed", [0.0, 5.0, 15.0])
def test_axial_climb_is_a_propeller_in_forward_flight(rotor_aircraft, speed):
    """A rotor tilted 90 deg forward flying at V is the same as the upright rotor climbing at V (same T, P,
    v_i), and v_i follows momentum theory in climb: v_i = -V/2 + sqrt(V^2/4 + T/(2 rho A))."""
    out = []
    for tilt, fc in [
        (0.0, FlightCondition(climb_m_s=speed, density_kg_m3=RHO)),
        (90.0, FlightCondition(speed_m_s=speed, density_kg_m3=RHO)),
    ]:
        sim = Simulator(rotor_aircraft(twist_deg=-8.0, tilt_fwd_deg=tilt))
        r = settle(sim, fc, {"collective": 8.0})
        out.append(r)
        thrust, vi = r.average("main.thrust"), r.average("main.inflow")
        assert vi == pytest.approx(-speed / 2 + math.sqrt(speed**2 / 4 + thrust / (2 * RHO * AREA)), rel=1e-9)
    climb, prop = out
    for k in ("thrust", "power", "inflow"):
        assert prop.average(f"main.{k}") == pytest.approx(climb.average(f"main.{k}"), rel=1e-9)
    # the propeller pushes forward (+x body), the climbing rotor upward (-z body)
    assert prop.average("main.fx") == pytest.approx(prop.average("main.thrust"), rel=1e-9)
    assert climb.average("main.fz") == pytest.approx(-climb.average("main.thrust"), rel=1e-9)


@pytest.mark.parametrize("speed, tilt", [(20.0, 0.0), (30.0, 4.0), (40.0, 6.0), (10.0, -3.0)])
def test_forward_flight_thrust_and_flapping_closed_form(rotor_aircraft, speed, tilt):
    """Teetering (nu = 1) rotor, uniform inflow, no cyclic (Gessow & Myers ch. 8; Johnson ch. 5), in the
    hub plane with mu = V_x/(Omega R), lambda = (v_i + V_c)/(Omega R), theta_0 the root pitch:

        CT/(sigma a) = 1/2 [theta_0 (1/3 + mu^2/2) + theta_tw (1 + mu^2)/4 - lambda/2]
        beta_1c = -2 mu (4/3 theta_0 + theta_tw - lambda) / (1 - mu^2/2)      (blowback: disc tilts aft)
        beta_1s = -4/3 mu beta_0 / (1 + mu^2/2)                               (coning: tilt to the advancing side)
    """
    coll, twist, precone = math.radians(8.0), math.radians(-8.0), math.radians(3.0)
    sim = Simulator(rotor_aircraft(stations=60, twist_deg=-8.0, precone_deg=3.0, tilt_fwd_deg=tilt))
    fc = FlightCondition(speed_m_s=speed, density_kg_m3=RHO)
    x0 = sim.initial_state(fc)
    r = sim.run(x0, {"collective": 8.0}, fc, revolutions=20, average_revolutions=2)
    vs = hub_velocity_shaft(sim, x0)
    mu = vs[0] / TIP_SPEED
    lam = (r.average("main.inflow") - vs[2]) / TIP_SPEED
    th0 = coll - 0.75 * twist
    ct = r.average("main.thrust") / (RHO * AREA * TIP_SPEED**2)
    ct_ref = solidity(2) * LIFT_SLOPE / 2 * (th0 * (1 / 3 + mu**2 / 2) + twist * (1 + mu**2) / 4 - lam / 2)
    assert ct == pytest.approx(ct_ref, rel=0.02)
    assert r.average("main.beta0") == pytest.approx(precone, rel=1e-12)
    b1c = -2 * mu * (4 / 3 * th0 + twist - lam) / (1 - mu**2 / 2)
    b1s = -4 / 3 * mu * precone / (1 + mu**2 / 2)
    assert r.average("main.beta1c") == pytest.approx(b1c, rel=0.015)
    assert r.average("main.beta1s") == pytest.approx(b1s, rel=0.03)


@pytest.mark.parametrize(
    "hub, n_blades, speed, tilt, climb",
    [
        ("teetering", 2, 0.0, 0.0, 5.0),
        ("teetering", 2, 30.0, 5.0, 0.0),
        ("teetering", 2, 45.0, 8.0, -3.0),
        ("articulated", 3, 0.0, 0.0, 5.0),
        ("articulated", 3, 30.0, 0.0, 0.0),
        ("articulated", 3, 45.0, 0.0, -3.0),
    ],
)
def test_energy_balance_zero_drag(rotor_aircraft, hub, n_blades, speed, tilt, climb):
    """With zero profile drag the shaft power goes into induced power and into work on the hub:
    mean(P) = mean(T v_i) + mean(F_aero) . V_hub (shaft frame): the flap motion does no net work over a
    period and the mean inertial hub force is zero. The residual is the integration error: it falls like
    h^3 with the step.

    Gravity must lie along the shaft (or the hub be teetering, where the blades' gravity moments cancel):
    with gravity across the shaft of an articulated rotor, gravity does net work on the flapping blades
    (through a moment the rotor torque does not include), about 1e-4 of P in fast flight (documented).
    """
    errors = []
    for spr in (36, 72):
        sim = Simulator(
            rotor_aircraft(hub=hub, n_blades=n_blades, twist_deg=-8.0, tilt_fwd_deg=tilt), steps_per_rev=spr
        )
        fc = FlightCondition(speed_m_s=speed, climb_m_s=climb, density_kg_m3=RHO)
        x0 = sim.initial_state(fc)
        r = sim.run(
            x0,
            {"collective": 8.0, "longitudinal_cyclic": 2.0},
            fc,
            revolutions=20,
            average_revolutions=2,
            record=True,
        )
        last = r.history[-1 - 2 * spr : -1]  # the averaged samples
        n_x = len(r.state_names)
        t_vi = np.mean(
            last[:, n_x + r.output_names.index("main.thrust")] * last[:, r.state_names.index("main.inflow")]
        )
        f_shaft = shaft_matrix(sim).T @ rotor_vector(r, "f")
        power = r.average("main.power")
        errors.append(abs(power - t_vi - f_shaft @ hub_velocity_shaft(sim, x0)) / abs(power))
    assert errors[0] < 1e-3
    assert errors[1] < errors[0] / 4


# ============================================================================ 3. orientation and mirror symmetry


@pytest.mark.parametrize(
    "tilt, cant", [(0.0, 0.0), (0.0, 90.0), (0.0, -90.0), (10.0, 0.0), (90.0, 0.0), (20.0, 30.0)]
)
def test_tilt_and_cant_direct_the_thrust(rotor_aircraft, tilt, cant):
    """Shaft tilted forward by ``tilt`` then canted right by ``cant``: the force on the body is
    T (sin(tilt) cos(cant), sin(cant), -cos(tilt) cos(cant)); cant 90 pushes along +y, tilt pushes forward."""
    sim = Simulator(rotor_aircraft(twist_deg=-8.0, tilt_fwd_deg=tilt, cant_right_deg=cant))
    r = settle(sim, hover(), {"collective": 8.0})
    t, c = math.radians(tilt), math.radians(cant)
    n = np.array([math.sin(t) * math.cos(c), math.sin(c), -math.cos(t) * math.cos(c)])
    thrust = r.average("main.thrust")
    np.testing.assert_allclose(rotor_vector(r, "f"), thrust * n, rtol=0, atol=1e-9 * thrust)
    # teetering, no precone: the orientation of gravity does not matter, so T is the same in every attitude
    ref = settle(Simulator(rotor_aircraft(twist_deg=-8.0)), hover(), {"collective": 8.0})
    assert thrust == pytest.approx(ref.average("main.thrust"), rel=1e-9)


def test_hub_offset_adds_r_cross_f(rotor_aircraft):
    fc = FlightCondition(speed_m_s=25.0, density_kg_m3=RHO)
    controls = {"collective": 8.0, "longitudinal_cyclic": 1.0, "lateral_cyclic": -1.0}
    kw = dict(hub="articulated", n_blades=3, hinge_offset_m=0.3, twist_deg=-8.0, tilt_fwd_deg=5.0)
    at_cg = settle(Simulator(rotor_aircraft(**kw)), fc, controls)
    offset = np.array([1.0, -0.5, -2.0])
    off = settle(Simulator(rotor_aircraft(position_m=tuple(offset), **kw)), fc, controls)
    f = rotor_vector(at_cg, "f")
    scale = np.abs(f).max()
    np.testing.assert_allclose(rotor_vector(off, "f"), f, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(
        rotor_vector(off, "m"), rotor_vector(at_cg, "m") + np.cross(offset, f), rtol=0, atol=1e-9 * scale
    )


MIRROR_SAME = ("thrust", "power", "torque", "inflow", "beta0", "beta1c", "beta1s", "fx", "fz", "my")
MIRROR_FLIP = ("fy", "mx", "mz")


@pytest.mark.parametrize(
    "hub, n_blades, e, spring",
    [("teetering", 2, 0.0, 0.0), ("articulated", 3, 0.0, 0.0), ("hingeless", 4, 0.3, 2e4)],
)
@pytest.mark.parametrize(
    "speed, rates", [(0.0, (0.0, 0.0, 0.0)), (30.0, (0.0, 0.0, 0.0)), (25.0, (0.2, 0.15, -0.25))]
)
def test_rotation_reversal_mirrors_the_loads(rotor_aircraft, hub, n_blades, e, spring, speed, rates):
    """A cw rotor is the mirror image (y -> -y) of the ccw one when the lateral cyclic, the roll and yaw
    rates are mirrored too: lateral force, roll and yaw moments change sign; thrust, power, flapping and
    the longitudinal loads are equal."""
    res = {}
    for rotation, s in (("ccw", 1.0), ("cw", -1.0)):
        ac = rotor_aircraft(
            hub=hub,
            n_blades=n_blades,
            hinge_offset_m=e,
            flap_spring_Nm_per_rad=spring,
            twist_deg=-8.0,
            tilt_fwd_deg=4.0,
            rotation=rotation,
            ixz_kgm2=150.0,
        )
        fc = FlightCondition(speed_m_s=speed, density_kg_m3=RHO)
        p, q, r_ = rates
        res[rotation] = settle(
            Simulator(ac),
            fc,
            {"collective": 8.0, "longitudinal_cyclic": 2.0, "lateral_cyclic": 1.5 * s},
            pitch_rad=-0.05,
            rates_rad_s=(s * p, q, s * r_),
        )
    a, b = res["ccw"], res["cw"]
    scale = max(abs(a.average(f"main.{k}")) for k in ("fx", "fy", "fz", "mx", "my", "mz"))
    for k in MIRROR_SAME:
        assert b.average(f"main.{k}") == pytest.approx(a.average(f"main.{k}"), rel=1e-9, abs=1e-12 * scale), k
    for k in MIRROR_FLIP:
        assert b.average(f"main.{k}") == pytest.approx(
            -a.average(f"main.{k}"), rel=1e-9, abs=1e-12 * scale
        ), k
    mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    np.testing.assert_allclose(b.accelerations, mirror * a.accelerations, rtol=1e-9, atol=1e-12)


# ============================================================================ 4. flap dynamics


def fitted_frequency(t, y, guess):
    """Angular frequency of y(t) = c + a cos(w t) + b sin(w t) by least squares."""

    def model(t, a, b, c, w):
        return a * np.cos(w * t) + b * np.sin(w * t) + c

    p, _ = curve_fit(model, t, y, p0=[y[0], 0.0, 0.0, guess])
    return p[3]


@pytest.mark.parametrize(
    "hub, n_blades, e, spring",
    [
        ("teetering", 2, 0.0, 0.0),
        ("articulated", 3, 0.0, 0.0),
        ("articulated", 3, 0.5, 0.0),
        ("hingeless", 4, 0.5, 2e4),
        ("hingeless", 1, 0.0, 2e4),
    ],
)
def test_flap_natural_frequency_in_vacuum(rotor_aircraft, hub, n_blades, e, spring):
    """Rotating-frame flap frequency: nu^2 = 1 + e S/I + K/(I Omega^2); uniform blade: e S/I = (3/2) e/(R - e).

    Teetering and zero-offset articulated blades flap at exactly 1/rev (period: one revolution).
    """
    sim = Simulator(
        rotor_aircraft(
            hub=hub, n_blades=n_blades, hinge_offset_m=e, flap_spring_Nm_per_rad=spring, stations=10
        ),
        steps_per_rev=72,
    )
    fc = FlightCondition(density_kg_m3=1e-6)
    x0 = sim.initial_state(fc)
    i = sim.state_names.index("main.flap0")
    x0[i] = math.radians(0.2)
    r = sim.run(x0, None, fc, revolutions=10, average_revolutions=1, record=True)
    inertia, moment = blade_inertia(e)
    nu = math.sqrt(1 + e * moment / inertia + spring / (inertia * OMEGA_RAD_S**2))
    if e > 0:
        assert e * moment / inertia == pytest.approx(1.5 * e / (RADIUS_M - e), rel=1e-12)
    w = fitted_frequency(r.time_s, r.history[:, i], nu * OMEGA_RAD_S)
    assert w / OMEGA_RAD_S == pytest.approx(nu, rel=1e-3)


@pytest.mark.parametrize(
    "coll_deg, twist_deg, spring", [(6.0, 0.0, 0.0), (10.0, -8.0, 0.0), (8.0, -8.0, 2e4)]
)
def test_hover_coning_lock_number(rotor_aircraft, coll_deg, twist_deg, spring):
    """Hover coning, e = 0, uniform inflow: nu^2 beta_0 = gamma (theta_0/8 + theta_tw/10 - lambda/6) - S g/(I Omega^2)."""
    hub = "hingeless" if spring else "articulated"
    sim = Simulator(
        rotor_aircraft(hub=hub, n_blades=3, flap_spring_Nm_per_rad=spring, twist_deg=twist_deg, stations=60)
    )
    r = settle(sim, hover(), {"collective": coll_deg})
    inertia, moment = blade_inertia()
    lam = r.average("main.inflow") / TIP_SPEED
    th75, ttw = math.radians(coll_deg), math.radians(twist_deg)
    nu2 = 1 + spring / (inertia * OMEGA_RAD_S**2)
    beta0 = (
        lock_number() * ((th75 - 0.75 * ttw) / 8 + ttw / 10 - lam / 6)
        - moment * G / (inertia * OMEGA_RAD_S**2)
    ) / nu2
    assert r.average("main.beta0") == pytest.approx(beta0, rel=0.01)


@pytest.mark.parametrize("hub, n_blades", [("teetering", 2), ("articulated", 3)])
@pytest.mark.parametrize("rotation, dirn", [("ccw", 1.0), ("cw", -1.0)])
@pytest.mark.parametrize("p, q", [(0.0, 0.1), (0.1, 0.0)])
def test_flap_response_to_body_rates_in_hover(rotor_aircraft, hub, n_blades, rotation, dirn, p, q):
    """nu = 1 rotor in hover with steady body rates (Johnson ch. 5): the disc lags the shaft so that the
    aerodynamic moment precesses the rotor's angular momentum:

        beta_1c = 16/gamma q/Omega - dir p/Omega,   beta_1s = q/Omega + dir 16/gamma p/Omega
    """
    sim = Simulator(rotor_aircraft(hub=hub, n_blades=n_blades, rotation=rotation, stations=40))
    r = settle(sim, hover(), {"collective": 2.0}, revolutions=30, rates_rad_s=(p, q, 0.0))
    k = 16 / lock_number()
    pb, qb = p / OMEGA_RAD_S, q / OMEGA_RAD_S
    assert r.average("main.beta1c") == pytest.approx(k * qb - dirn * pb, rel=0.01)
    assert r.average("main.beta1s") == pytest.approx(qb + dirn * k * pb, rel=0.01)


@pytest.mark.parametrize("rotation, dirn", [("ccw", 1.0), ("cw", -1.0)])
def test_hingeless_hub_moment_is_the_spring_moment(rotor_aircraft, rotation, dirn):
    """Zero offset, flap spring K: the hub moment is the spring's, M = -(N/2) K (dir beta_1s, beta_1c) in the
    shaft x-y plane (disc tilted forward -> nose-down moment). Within 1 %: the rotor torque acts about the
    mean blade normal, which tilts with the flapping (small here: zero collective)."""
    spring = 1e5
    sim = Simulator(
        rotor_aircraft(hub="hingeless", n_blades=4, flap_spring_Nm_per_rad=spring, rotation=rotation)
    )
    r = settle(sim, hover(), {"collective": 0.0, "longitudinal_cyclic": 2.0, "lateral_cyclic": 1.0})
    b1c, b1s = r.average("main.beta1c"), r.average("main.beta1s")
    assert r.average("main.my") == pytest.approx(-2 * spring * b1c, rel=0.01)
    assert r.average("main.mx") == pytest.approx(-dirn * 2 * spring * b1s, rel=0.01)
    assert b1c > 0 and r.average("main.my") < 0


def test_hub_acceleration_acts_on_the_blades_like_gravity(rotor_aircraft, null_airfoil):
    """Equivalence principle, in vacuum: a blade cannot tell the hub's acceleration a = omega x V from gravity.
    Flying at V with a yaw rate r (a_hub = (0, r u, 0)) and hovering with the same rate under gravity g - a_hub
    (a stronger g at a roll attitude) give the same flap motion, step for step."""
    sim = Simulator(rotor_aircraft(airfoil=null_airfoil, hub="articulated", n_blades=3, hinge_offset_m=0.3))
    r_yaw, u = 0.3, 30.0
    g_b = np.array([0.0, -r_yaw * u, G])  # gravity minus the hub acceleration, body axes
    phi = math.atan2(g_b[1], g_b[2])
    fc = FlightCondition()
    x_a = sim.initial_state(fc, rates_rad_s=(0.0, 0.0, r_yaw))
    x_a[L.X_U] = u
    x_b = sim.initial_state(fc, roll_rad=phi, rates_rad_s=(0.0, 0.0, r_yaw))
    env_a, env_b = fc.environment(), fc.environment()
    env_b[L.E_G] = float(np.linalg.norm(g_b))
    out = sim.run_batch(np.array([x_a, x_b]), np.zeros(L.N_U), np.array([env_a, env_b]), revolutions=2.5)
    flap = slice(L.N_FIXED_STATES + 1, sim.n_states)
    beta_a, beta_b = out.states[0, flap], out.states[1, flap]
    assert np.abs(beta_a[:3]).max() > 1e-4  # the blades did move
    np.testing.assert_allclose(beta_a, beta_b, rtol=1e-9, atol=1e-12)


# ============================================================================ 5. rigid body


def gravity_body(phi, theta):
    return G * np.array([-math.sin(theta), math.sin(phi) * math.cos(theta), math.cos(phi) * math.cos(theta)])


def earth_from_body(phi, theta, psi):
    """C_eb of the 3-2-1 Euler angles (yaw psi, then pitch theta, then roll phi)."""
    c, s = math.cos, math.sin
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    return rz @ ry @ rx


def inertia_matrix(ac):
    m = ac.mass
    return np.array(
        [
            [m.ixx_kgm2, -m.ixy_kgm2, -m.ixz_kgm2],
            [-m.ixy_kgm2, m.iyy_kgm2, -m.iyz_kgm2],
            [-m.ixz_kgm2, -m.iyz_kgm2, m.izz_kgm2],
        ]
    )


@pytest.mark.parametrize("phi, theta", [(0.0, 0.0), (0.3, 0.0), (0.0, -0.2), (-0.4, 0.25), (1.2, -1.0)])
def test_no_components_gives_gravity_only(bare_aircraft, phi, theta):
    sim = Simulator(bare_aircraft)
    fc = FlightCondition()
    r = settle(sim, fc, None, revolutions=1, average=1, pitch_rad=theta, roll_rad=phi)
    np.testing.assert_allclose(r.accelerations, np.r_[gravity_body(phi, theta), 0, 0, 0], rtol=0, atol=1e-12)


def test_rigid_body_rates_give_omega_cross_terms(bare_aircraft):
    """dV = g_b - omega x V and domega = -I^-1 (omega x I omega) with the full inertia tensor (Ixz != 0)."""
    sim = Simulator(bare_aircraft)
    fc = FlightCondition(speed_m_s=20.0, sideslip_deg=8.0, climb_m_s=-2.0)
    w = np.array([0.1, -0.2, 0.3])
    x0 = sim.initial_state(fc, pitch_rad=0.2, roll_rad=-0.3, rates_rad_s=tuple(w))
    r = sim.run(x0, None, fc, revolutions=1, average_revolutions=1)
    inertia = inertia_matrix(bare_aircraft)
    assert inertia[0, 2] != 0.0
    expected = np.r_[
        gravity_body(-0.3, 0.2) - np.cross(w, x0[0:3]), np.linalg.solve(inertia, -np.cross(w, inertia @ w))
    ]
    np.testing.assert_allclose(r.accelerations, expected, rtol=1e-12, atol=1e-13)


def test_fuselage_drag_and_munk_moment(bell206):
    """Fuselage alone at the CG: F_i = -(rho/2) f_i V_i |V_i| (a drag on each component, quadratic in it),
    M = q V_m sin(2 alpha), N = -q V_n sin(2 beta)."""
    fus = dataclasses.replace(bell206.fuselage, wash_rotor="", wash_factor=0.0)  # no rotor left to wash it
    ac = dataclasses.replace(bell206, rotors=(), surfaces=(), fuselage=fus)
    sim = Simulator(ac)
    inertia = inertia_matrix(ac)
    mass = ac.mass.mass_kg
    speed = 30.0
    fc = FlightCondition(speed_m_s=speed)
    rho = fc.environment()[L.E_RHO]
    qd = 0.5 * rho * speed**2
    r = settle(sim, fc, None, revolutions=1, average=1)
    assert r.accelerations[0] == pytest.approx(-qd * fus.drag_area_x_m2 / mass, rel=1e-12)
    np.testing.assert_allclose(r.accelerations[3:], 0.0, atol=1e-12)

    alpha, beta = 0.1, math.radians(10.0)
    fc = FlightCondition(speed_m_s=speed, sideslip_deg=math.degrees(beta))
    r = settle(sim, fc, None, revolutions=1, average=1, pitch_rad=alpha)
    v = fc.velocity_body(alpha, 0.0)
    vm = np.linalg.norm(v)
    f = -0.5 * rho * np.array([fus.drag_area_x_m2, fus.drag_area_y_m2, fus.drag_area_z_m2]) * v * np.abs(v)
    q = 0.5 * rho * vm**2
    a = math.atan2(v[2], v[0])
    b = math.asin(v[1] / vm)
    m = np.array(
        [
            0.0,
            q * fus.pitch_moment_volume_m3 * math.sin(2 * a),
            -q * fus.yaw_moment_volume_m3 * math.sin(2 * b),
        ]
    )
    np.testing.assert_allclose(r.accelerations[:3], f / mass + gravity_body(0.0, alpha), rtol=1e-12)
    np.testing.assert_allclose(r.accelerations[3:], np.linalg.solve(inertia, m), rtol=1e-12)
    assert r.accelerations[4] > 0  # Munk: nose-up with angle of attack (unstable)


def test_horizontal_stabiliser_lift_and_induced_drag(bare_aircraft, linear_airfoil):
    """A wing at the CG, incidence i, level flight: L = q S k_L 2 pi i with k_L = AR/(AR+2), D_i = q S C_L^2/(pi e AR)."""
    span, area, inc, oswald = 2.0, 1.0, 4.0, 0.8
    wing = Surface("wing", (0.0, 0.0, 0.0), area, span, inc, 0.0, linear_airfoil.path, oswald, "", 0.0)
    ac = dataclasses.replace(bare_aircraft, surfaces=(wing,))
    sim = Simulator(ac)
    speed = 40.0
    fc = FlightCondition(speed_m_s=speed)
    rho = fc.environment()[L.E_RHO]
    r = settle(sim, fc, None, revolutions=1, average=1)
    ar = span**2 / area
    cl = ar / (ar + 2) * LIFT_SLOPE * math.radians(inc)
    qs = 0.5 * rho * speed**2 * area
    mass = ac.mass.mass_kg
    assert r.average("wing.fz") == pytest.approx(-qs * cl, rel=1e-9)
    assert r.average("wing.fx") == pytest.approx(-qs * cl**2 / (math.pi * oswald * ar), rel=1e-9)
    assert r.accelerations[2] == pytest.approx(G - qs * cl / mass, rel=1e-9)


@pytest.mark.parametrize("phi, theta", [(0.0, 0.0), (0.4, 0.0), (0.0, -0.3), (-0.5, 0.35)])
def test_condition_velocity_is_earth_wind_in_body_axes(phi, theta):
    """velocity_body = C_eb^T v_earth (3-2-1 Euler angles, heading zero), and the air speed is preserved."""
    fc = FlightCondition(speed_m_s=30.0, lateral_speed_m_s=-7.0, climb_m_s=4.0, sideslip_deg=12.0)
    ve = fc.velocity_earth()
    b = math.radians(12.0)
    np.testing.assert_allclose(
        ve, [30 * math.cos(b) + 7 * math.sin(b), 30 * math.sin(b) - 7 * math.cos(b), -4.0]
    )
    np.testing.assert_allclose(
        fc.velocity_body(theta, phi), earth_from_body(phi, theta, 0.0).T @ ve, rtol=1e-13
    )


def test_free_drivetrain_speed_equation(bell206):
    """Free rotor speed: dOmega/dt = (Q_engine - sum gear_i Q_i) / J at every step, Q_i each rotor's shaft
    torque (its hub moment about its own shaft: aerodynamic and inertial); the rotors' own torques still reach
    the body, which in addition receives -J dOmega/dt about the first rotor's shaft."""
    q_engine = 3000.0
    ac = dataclasses.replace(
        bell206, drivetrain=dataclasses.replace(bell206.drivetrain, mode="free", engine_torque_Nm=q_engine)
    )
    sim = Simulator(ac)
    fc = FlightCondition(speed_m_s=20.0)
    r = sim.run(
        sim.initial_state(fc),
        {"collective": 8, "pedal": 5},
        fc,
        revolutions=4,
        average_revolutions=1,
        record=True,
    )
    n_x = len(r.state_names)
    y = r.history[:, n_x:]
    out = r.output_names.index

    def shaft_torque(i, name):
        c = shaft_matrix(sim, i)
        r_h = sim.packed.rp[i, L.R_POS : L.R_POS + 3]
        f_b = y[:, [out(f"{name}.fx"), out(f"{name}.fy"), out(f"{name}.fz")]]
        m_hub = y[:, [out(f"{name}.mx"), out(f"{name}.my"), out(f"{name}.mz")]] - np.cross(r_h, f_b)
        return sim.packed.rp[i, L.R_DIR] * (m_hub @ c)[:, 2]  # rows: C^T m; rotation vector -dir z_s

    q_main, q_tail = shaft_torque(0, "main"), shaft_torque(1, "tail")
    gear_tail = ac.rotor("tail").gear_ratio
    rhs = (q_engine - q_main - gear_tail * q_tail) / ac.drivetrain.polar_inertia_kgm2
    np.testing.assert_allclose(y[:, out("omega_dot")], rhs, rtol=1e-12, atol=1e-12)
    omega = r.history[:, r.state_names.index("omega")]
    # hold mode holds the rotor speed with the body (the trim's residual is dOmega/dt at the given speed) ...
    assert np.all(omega == omega[0]) and r.average("omega_dot") < 0.0
    # ... free flight integrates it: engine torque below the rotors' demand, the rotor slows down
    free = sim.run(sim.initial_state(fc), {"collective": 8, "pedal": 5}, fc, revolutions=1, average_revolutions=1,
                   hold=False, record=True)
    omega_free = free.history[:, free.state_names.index("omega")]
    assert omega_free[-1] < omega_free[0]
    # the main rotor's own torque reaches the body: its shaft torque is within 2 % of its aerodynamic torque
    # (the rest is the Coriolis torque of flapping, zero on average)
    np.testing.assert_allclose(q_main.mean(), y[:, out("main.torque")].mean(), rtol=0.02)


def test_spinning_rotor_in_vacuum_does_not_change_the_body_translational_acceleration(
    rotor_aircraft, null_airfoil
):
    """No air, yaw rate along the shaft (axisymmetric, nothing flaps): the whole aircraft, blades included, moves as
    one rigid body of mass m, so the averaged du, dv, dw are g_b - omega x V exactly as without the rotor.

    Regression: the hub loads used to carry the blades' transport acceleration omega x V as well, counting the
    blade mass twice (dv was (1 + M_blades/m) times -r u)."""
    sim = Simulator(rotor_aircraft(airfoil=null_airfoil))
    fc = FlightCondition(speed_m_s=30.0)
    w = np.array([0.0, 0.0, 0.3])
    x0 = sim.initial_state(fc, rates_rad_s=tuple(w))
    r = sim.run(x0, None, fc, revolutions=4, average_revolutions=2)
    expected = gravity_body(0.0, 0.0) - np.cross(w, x0[0:3])
    np.testing.assert_allclose(r.accelerations[:3], expected, rtol=1e-6, atol=1e-9)


# ============================================================================ 6. hold and free modes


def test_hold_mode_keeps_body_states_and_advances_azimuth(bell206_sim):
    sim = bell206_sim
    fc = FlightCondition(speed_m_s=30.0, sideslip_deg=5.0)
    x0 = sim.initial_state(fc, pitch_rad=-0.03, roll_rad=0.02, rates_rad_s=(0.01, 0.02, -0.03))
    x0[L.X_N], x0[L.X_E] = 100.0, -50.0
    revs = 15
    r = sim.run(
        x0, {"collective": 8, "pedal": 5, "lateral_cyclic": 1}, fc, revolutions=revs, average_revolutions=2
    )
    assert np.array_equal(r.state[: L.N_BODY_STATES], x0[: L.N_BODY_STATES])
    assert r.state[L.X_OMEGA] == x0[L.X_OMEGA]
    assert r.state[L.X_AZ] - x0[L.X_AZ] == pytest.approx(2 * math.pi * revs, rel=1e-12)
    assert np.all(np.abs(r.accelerations) > 1e-6)  # computed (and reported), only not integrated


def test_averages_do_not_depend_on_starting_azimuth(bell206_sim):
    """Shifting the start by whole steps gives the same settled averages (to 1e-9). Any other shift samples
    the outputs at other azimuths: the averages then differ by the aliasing of the loads' high harmonics
    (of order 1e-4 m/s^2 at 36 steps per revolution, see docs/conventions.md)."""
    sim = bell206_sim
    fc = FlightCondition(speed_m_s=30.0)
    controls = {"collective": 8, "pedal": 5, "lateral_cyclic": 1, "longitudinal_cyclic": 2}
    x0 = sim.initial_state(fc, pitch_rad=-0.03, rates_rad_s=(0.01, 0.02, -0.03))
    ref = sim.run(x0, controls, fc, revolutions=30, average_revolutions=2)
    scale = 1.0 + np.abs(ref.averages)
    for shift_deg in (10.0, 120.0, 180.0, 17.0):
        x1 = x0.copy()
        x1[L.X_AZ] = math.radians(shift_deg)
        r = sim.run(x1, controls, fc, revolutions=30, average_revolutions=2)
        if shift_deg % (360.0 / sim.steps_per_rev) == 0.0:
            np.testing.assert_array_less(np.abs(r.averages - ref.averages) / scale, 1e-9)
        else:
            np.testing.assert_array_less(np.abs(r.accelerations - ref.accelerations), 1e-3)


@pytest.mark.parametrize("method", ["euler", "rk3", "rk4"])
def test_free_fall(bare_aircraft, method):
    """hold=False integrates the body: z_d = g t^2/2, w = g t; RK3/RK4 are exact for this quadratic and
    forward Euler lags by exactly g h t / 2."""
    sim = Simulator(bare_aircraft, method=method)
    fc = FlightCondition(altitude_m=1000.0)
    x0 = sim.initial_state(fc)
    revs = 10
    r = sim.run(x0, None, fc, revolutions=revs, average_revolutions=1, hold=False)
    t = revs * sim.steps_per_rev * sim.dt_s
    lag = G * sim.dt_s * t / 2 if method == "euler" else 0.0
    assert r.state[L.X_W] == pytest.approx(G * t, rel=1e-12)
    assert r.state[L.X_D] - x0[L.X_D] == pytest.approx(G * t * t / 2 - lag, rel=1e-12)
    assert r.state[L.X_U] == 0.0 and r.state[L.X_N] == 0.0


def test_torque_free_body_conserves_angular_momentum(bare_aircraft):
    """Free mode, no loads: H_earth = C_eb I omega and the rotational energy are constant, the earth-axis
    velocity changes by g t only (tests the Euler kinematics, omega x I omega and -omega x V together)."""
    sim = Simulator(bare_aircraft, method="rk4", steps_per_rev=144)
    fc = FlightCondition(speed_m_s=20.0, lateral_speed_m_s=3.0, climb_m_s=2.0)
    x0 = sim.initial_state(fc, pitch_rad=0.1, roll_rad=-0.2, rates_rad_s=(0.3, 0.5, -0.4))
    revs = 5
    r = sim.run(x0, None, fc, revolutions=revs, average_revolutions=1, hold=False)
    inertia = inertia_matrix(bare_aircraft)
    t = revs * sim.steps_per_rev * sim.dt_s

    def earth(x, v):
        return earth_from_body(x[L.X_PHI], x[L.X_THETA], x[L.X_PSI]) @ v

    h0, h1 = earth(x0, inertia @ x0[3:6]), earth(r.state, inertia @ r.state[3:6])
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-9 * np.linalg.norm(h0))
    e0, e1 = x0[3:6] @ inertia @ x0[3:6], r.state[3:6] @ inertia @ r.state[3:6]
    assert e1 == pytest.approx(e0, rel=1e-9)
    assert abs(r.state[L.X_PSI] - x0[L.X_PSI]) > 0.1  # it did tumble
    ve0, ve1 = earth(x0, x0[0:3]), earth(r.state, r.state[0:3])
    np.testing.assert_allclose(ve1, ve0 + np.array([0.0, 0.0, G * t]), rtol=0, atol=1e-8)


# ============================================================================ 7. integrators


@pytest.mark.parametrize(
    "method, order, steps", [("euler", 1, (720, 1440)), ("rk3", 3, (72, 144)), ("rk4", 4, (72, 144))]
)
def test_integrator_order_on_flap_oscillator(rotor_aircraft, null_airfoil, method, order, steps):
    """A hingeless blade in vacuum (no aerodynamics, no gravity) is a linear oscillator at nu/rev:
    beta(t) = beta_0 cos(nu Omega t). The error after one revolution falls like h^order."""
    e, spring = 0.5, 2e4
    ac = rotor_aircraft(
        airfoil=null_airfoil,
        hub="hingeless",
        n_blades=1,
        hinge_offset_m=e,
        flap_spring_Nm_per_rad=spring,
        stations=4,
    )
    inertia, moment = blade_inertia(e)
    w = OMEGA_RAD_S * math.sqrt(1 + e * moment / inertia + spring / (inertia * OMEGA_RAD_S**2))
    b0 = 1e-6  # small: sin(beta) cos(beta) = beta to 1e-12
    errors = []
    for spr in steps:
        sim = Simulator(ac, method=method, steps_per_rev=spr)
        fc = FlightCondition()
        x0 = sim.initial_state(fc)
        i = sim.state_names.index("main.flap0")
        x0[i] = b0
        env = fc.environment()
        env[L.E_G] = 0.0
        out = sim.run_batch(x0[None], np.zeros(L.N_U), env, revolutions=1, average_revolutions=1)
        t = spr * sim.dt_s
        beta, rate = out.states[0, i], out.states[0, i + 1]
        errors.append(math.hypot(beta - b0 * math.cos(w * t), (rate + b0 * w * math.sin(w * t)) / w) / b0)
    observed = math.log2(errors[0] / errors[1])
    assert observed == pytest.approx(order, abs=0.15)


def test_rk3_and_rk4_converge_to_each_other(bell206):
    fc = FlightCondition(speed_m_s=30.0)
    controls = {"collective": 8, "pedal": 5, "lateral_cyclic": 1, "longitudinal_cyclic": 2}
    diff = []
    for spr in (36, 72):
        acc = []
        for method in ("rk3", "rk4"):
            sim = Simulator(bell206, method=method, steps_per_rev=spr)
            acc.append(settle(sim, fc, controls, pitch_rad=-0.03).accelerations)
        diff.append(np.abs(acc[0] - acc[1]).max())
    assert diff[0] < 1e-3
    assert diff[1] < diff[0] / 4


# ============================================================================ 9. batch runs


@pytest.mark.parametrize("hold", [True, False])
def test_run_batch_rows_equal_single_runs(bell206_sim, hold):
    sim = bell206_sim
    cases = [
        (FlightCondition(), 0.0, 0.0, (0.0, 0.0, 0.0), [8.0, 0.0, 0.0, 5.0]),
        (FlightCondition(speed_m_s=30.0), -0.05, 0.02, (0.01, 0.0, -0.02), [7.0, 1.0, 2.0, 4.0]),
        (
            FlightCondition(speed_m_s=50.0, altitude_m=2000.0, sideslip_deg=5.0),
            -0.08,
            0.0,
            (0.0, 0.0, 0.0),
            [9.0, -1.0, 3.0, 6.0],
        ),
    ]
    x0 = np.array(
        [sim.initial_state(fc, pitch_rad=th, roll_rad=ph, rates_rad_s=w) for fc, th, ph, w, _ in cases]
    )
    u = np.radians([c[-1] for c in cases])
    env = np.array([c[0].environment() for c in cases])
    batch = sim.run_batch(x0, u, env, revolutions=3, average_revolutions=1, hold=hold)
    assert batch.finite.all()
    for k, (fc, *_rest) in enumerate(cases):
        single = sim.run(x0[k], u[k], fc, revolutions=3, average_revolutions=1, hold=hold)
        np.testing.assert_allclose(batch.averages[k], single.averages, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(batch.states[k], single.state, rtol=1e-12, atol=1e-12)
        assert batch.rhs_evaluations[k] == single.rhs_evaluations == 3 * 36 * 3
        one = sim.run_batch(
            x0[k], u[k], env[k], revolutions=3, average_revolutions=1, hold=hold
        )  # one-row path
        np.testing.assert_allclose(one.averages[0], single.averages, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(one.states[0], single.state, rtol=1e-12, atol=1e-12)


# ============================================================================ 10. bad input


def test_unknown_control_name(bell206_sim):
    sim = bell206_sim
    x0 = sim.initial_state(FlightCondition())
    with pytest.raises(
        ValueError, match=r"control 'colective': unknown; allowed: collective, lateral_cyclic"
    ):
        sim.run(x0, {"colective": 5.0}, FlightCondition())


def test_non_finite_control(bell206_sim):
    sim = bell206_sim
    with pytest.raises(ValueError, match="finite"):
        sim.run(sim.initial_state(FlightCondition()), {"pedal": float("nan")}, FlightCondition())


@pytest.mark.parametrize("revolutions, average", [(12.01, 2), (0, 0), (-1, 1), (12, 1.5 + 1 / 72)])
def test_revolutions_must_be_whole_steps(bell206_sim, revolutions, average):
    sim = bell206_sim
    with pytest.raises(ValueError, match=r"positive multiple of 1/36"):
        sim.run(
            sim.initial_state(FlightCondition()),
            None,
            FlightCondition(),
            revolutions=revolutions,
            average_revolutions=average,
        )


def test_average_window_longer_than_run(bell206_sim):
    sim = bell206_sim
    with pytest.raises(ValueError, match=r"average_revolutions = 13: exceeds revolutions = 12"):
        sim.run(
            sim.initial_state(FlightCondition()),
            None,
            FlightCondition(),
            revolutions=12,
            average_revolutions=13,
        )


def test_bad_method_and_steps(bell206):
    with pytest.raises(ValueError, match="method 'rk5': unknown; allowed: euler, rk3, rk4"):
        Simulator(bell206, method="rk5")
    with pytest.raises(ValueError, match="steps_per_rev"):
        Simulator(bell206, steps_per_rev=2)


def test_run_batch_average_window_longer_than_run(bell206_sim):
    """Regression: run_batch used to accept it and return the sum of all samples divided by the window."""
    sim = bell206_sim
    fc = FlightCondition()
    with pytest.raises(ValueError, match=r"average_revolutions = 4: exceeds revolutions = 2"):
        sim.run_batch(
            sim.initial_state(fc)[None],
            np.zeros(L.N_U),
            fc.environment(),
            revolutions=2,
            average_revolutions=4,
        )


def test_state_of_wrong_length_or_non_finite(bell206_sim):
    """Regression: a short state used to reach the compiled kernel, which read past its end (no bounds checks).
    (Only short states are tried here: a long one would make an unchecked kernel write out of bounds.)"""
    sim = bell206_sim
    fc = FlightCondition()
    x0 = sim.initial_state(fc)
    short = x0[: L.N_FIXED_STATES]  # the rotor states missing
    msg = rf"state vector of length {L.N_FIXED_STATES}: this aircraft has {sim.n_states} states"
    with pytest.raises(ValueError, match=msg):
        sim.run(short, None, fc, revolutions=1, average_revolutions=1)
    with pytest.raises(ValueError, match=msg):
        sim.run_batch(short[None], np.zeros(L.N_U), fc.environment(), revolutions=1, average_revolutions=1)
    bad = x0.copy()
    bad[L.X_U] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        sim.run(bad, None, fc, revolutions=1, average_revolutions=1)
