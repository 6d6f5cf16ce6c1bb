"""Blade lead-lag (``lead_lag = true``): a lag hinge per blade, flap then lag, with a lag spring and damper.

Closed forms (Johnson, *Rotorcraft Aeromechanics* (2013) section 16.3 and *Helicopter Theory* (1980) section
9.3; Padfield, *Helicopter Flight Dynamics* (2007) section 3.2.1): the rotating lag frequency of a blade with
its lag hinge at e_z, nu_z^2 = e_z S_z / I_z + K_z / (I_z Omega^2) (a uniform articulated blade with coincident
hinges: 3 e / (2 (R - e))); the damping ratio of a linear damper C, zeta = C / (2 I_z omega_z) in vacuum; the
steady lag under a profile drag, K_z zeta + Omega^2 S_z e_z sin(zeta) = the drag's moment about the lag hinge,
and the shaft torque, the drag's moment about the shaft (the sum of the blades' in-plane loads). Symmetry,
hold-mode settling, a trim from zero, the equivalence principle of the hub motion, and the loader's refusals.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import BLADE_MASS_KG, OMEGA_RAD_S, RADIUS_M, blade_inertia, rotor_toml
from scipy.optimize import brentq, curve_fit

import rotortrim
from rotortrim.aircraft import DefinitionError, load_aircraft
from rotortrim.aircraft.loader import load_aircraft_toml
from rotortrim.aircraft.toml_writer import aircraft_to_toml
from rotortrim.atmosphere import G0_M_S2
from rotortrim.model import layout as L
from rotortrim.model.aircraft import aircraft_rhs
from rotortrim.model.pack import pack
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator, controls_array

G = G0_M_S2


def lag_rotor(rotor_aircraft, *, e=0.25, ez=None, spring=0.0, damper=0.0, n_blades=3, hub="articulated", **kw):
    """The conftest test rotor with lead-lag: flap hinge ``e``, lag hinge ``ez`` (default coincident) [m]."""
    extra = "lead_lag = true" + (f"\nlag_hinge_offset_m = {ez!r}" if ez is not None else "")
    blade = f"lag_spring_Nm_per_rad = {spring!r}\nlag_damper_Nms_per_rad = {damper!r}"
    return rotor_aircraft(hub=hub, n_blades=n_blades, hinge_offset_m=e, rotor_extra=extra + "\n" + kw.pop(
        "rotor_extra", ""), blade_extra=blade + "\n" + kw.pop("blade_extra", ""), **kw)


def lag_inertia(e, ez, mass=BLADE_MASS_KG, radius=RADIUS_M):
    """(I_z, S_z) about the lag hinge of the uniform conftest blade (hinge e to the tip, all outboard of ez)."""
    inertia, moment = blade_inertia(e, mass, radius)
    d = ez - e
    return inertia - 2.0 * d * moment + d * d * mass, moment - d * mass


def decay_history(sim, fc, x0, revolutions):
    """Recorded hold-mode run from ``x0``, the blades' flap started at their droop under gravity,
    -S g / (I Omega^2 nu_beta^2) with nu_beta^2 = 1 + e S / I + K / (I Omega^2), so that they hardly flap."""
    b = sim.packed.bp[0, 0]
    rp = sim.packed.rp[0]
    i_om2 = b[L.B_I] * OMEGA_RAD_S**2
    droop = -b[L.B_S] * G / (i_om2 + rp[L.R_E] * b[L.B_S] * OMEGA_RAD_S**2 + b[L.B_K])
    x0 = x0.copy()
    for k in range(int(rp[L.R_NB])):
        x0[sim.state_names.index(f"main.flap{k}")] = droop
    r = sim.run(x0, None, fc, revolutions=revolutions, average_revolutions=1, record=True)
    return r.time_s, r.history


def fit_decay(t, y, w_guess, s_guess):
    """(omega_n, damping ratio) of y = a exp(-s t) cos(w_d t + p) by least squares."""
    def model(t, a, w, s, p):
        return a * np.exp(-s * t) * np.cos(w * t + p)

    p, _ = curve_fit(model, t, y, p0=[y[0], w_guess, s_guess, 0.0])
    wn = math.hypot(p[1], p[2])
    return wn, p[2] / wn


def vacuum():
    """Standard air (the null airfoil makes it a vacuum) and an environment row without gravity."""
    fc = FlightCondition()
    env = fc.environment()
    env[L.E_G] = 0.0
    return fc, env


# ------------------------------------------------------------------------------------ packing and signals
def test_lag_packs_states_and_outputs(rotor_aircraft):
    ac = lag_rotor(rotor_aircraft, e=0.2, ez=0.4, spring=1500.0, damper=250.0)
    p = pack(ac)
    assert p.rp[0, L.R_LAG] == 1.0 and p.rp[0, L.R_EZ] == 0.4
    assert np.all(p.bp[0, :3, L.B_KZ] == 1500.0) and np.all(p.bp[0, :3, L.B_CZ] == 250.0)
    names = [s.name for s in p.state_signals]
    # inflow, three flaps, three flap rates, three lags, three lag rates
    assert names[L.N_FIXED_STATES:] == ["main.inflow"] + [f"main.flap{k}" for k in range(3)] + [
        f"main.flap{k}_rate" for k in range(3)] + [f"main.lag{k}" for k in range(3)] + [
        f"main.lag{k}_rate" for k in range(3)]
    outputs = [s.name for s in p.output_signals]
    o = L.N_FIXED_OUTPUTS
    assert outputs[o + L.RL_ZETA0: o + L.RL_ZETA1S + 1] == ["main.zeta0", "main.zeta1c", "main.zeta1s"]
    # without lead_lag: no lag column set, no lag state or output (the rotor as before the lag existed)
    p0 = pack(rotor_aircraft(hub="articulated", n_blades=3, hinge_offset_m=0.2))
    assert p0.rp[0, L.R_LAG] == 0.0 and p0.n_states == p.n_states - 6 and p0.n_outputs == p.n_outputs - L.N_RL


# ------------------------------------------------------------------------------------ frequencies in vacuum
@pytest.mark.parametrize("e, ez, spring, rotation", [
    (0.25, 0.25, 0.0, "ccw"),   # articulated, coincident hinges: nu^2 = 3 e / (2 (R - e))
    (0.2, 0.45, 0.0, "cw"),     # lag hinge outboard of the flap hinge
    (0.5, 0.5, 3.0e4, "ccw"),   # hingeless: equivalent lag hinge with a spring
])
def test_lag_frequency_in_vacuum(rotor_aircraft, null_airfoil, e, ez, spring, rotation):
    """Rotating lag frequency nu_z^2 = e_z S_z / I_z + K_z / (I_z Omega^2), from a small free oscillation
    (no air, no damper; the blades start at their droop under gravity, whose flap-lag coupling moves
    the frequency by about 1e-5 here)."""
    ac = lag_rotor(rotor_aircraft, e=e, ez=ez, spring=spring, airfoil=null_airfoil, stations=6, rotation=rotation,
                   hub="hingeless" if spring else "articulated")
    sim = Simulator(ac, steps_per_rev=72)
    fc = FlightCondition()
    x0 = sim.initial_state(fc)
    i = sim.state_names.index("main.lag1")
    x0[i] = 1e-3
    t, xs = decay_history(sim, fc, x0, revolutions=8)
    iz, sz = lag_inertia(e, ez)
    nu2 = ez * sz / iz + spring / (iz * OMEGA_RAD_S**2)
    if ez == e and not spring:
        assert nu2 == pytest.approx(1.5 * e / (RADIUS_M - e), rel=1e-12)
    wn, ratio = fit_decay(t, xs[:, i], math.sqrt(nu2) * OMEGA_RAD_S, 1e-3)
    assert wn / OMEGA_RAD_S == pytest.approx(math.sqrt(nu2), rel=1e-4)
    assert abs(ratio) < 1e-4  # no damper, no air: no damping
    # the other blades stay where they are (no air, so nothing couples the blades)
    others = [sim.state_names.index(n) for n in ("main.lag0", "main.lag2")]
    assert np.abs(xs[:, others]).max() < 1e-6


@pytest.mark.parametrize("damper", [150.0, 600.0])
def test_lag_damper_damping_ratio_in_vacuum(rotor_aircraft, null_airfoil, damper):
    """A linear damper C about the lag hinge: zeta = C / (2 I_z omega_z), omega_z = nu_z Omega (free decay)."""
    e, ez, spring = 0.25, 0.35, 2000.0
    ac = lag_rotor(rotor_aircraft, e=e, ez=ez, spring=spring, damper=damper, airfoil=null_airfoil, stations=6,
                   hub="hingeless")
    sim = Simulator(ac, steps_per_rev=72)
    fc = FlightCondition()
    x0 = sim.initial_state(fc)
    i = sim.state_names.index("main.lag0")
    x0[i] = 1e-3
    t, xs = decay_history(sim, fc, x0, revolutions=6)
    iz, sz = lag_inertia(e, ez)
    wn_exact = math.sqrt((ez * sz * OMEGA_RAD_S**2 + spring) / iz)
    ratio_exact = damper / (2.0 * iz * wn_exact)
    wn, ratio = fit_decay(t, xs[:, i], wn_exact, ratio_exact * wn_exact)
    assert wn == pytest.approx(wn_exact, rel=1e-4)
    assert ratio == pytest.approx(ratio_exact, rel=1e-3)


# ------------------------------------------------------------------------ steady lag and the torque balance
@pytest.fixture(scope="module")
def drag_airfoil(tmp_path_factory):
    """cl = cm = 0, cd = 0.012 at every angle and Mach number: a pure profile drag, no lift."""
    path = tmp_path_factory.mktemp("airfoils_drag") / "drag.csv"
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("alpha_deg,cl,cd,cm\n")
        for a in range(-180, 181, 10):
            fh.write(f"{a},0,0.012,0\n")
    return str(path), 0.012


@pytest.mark.parametrize("e, ez, spring, neutral_deg", [(0.3, 0.3, 0.0, 0.0), (0.2, 0.5, 4000.0, 0.0),
                                                      (0.2, 0.5, 4000.0, 7.0), (0.2, 0.5, 4000.0, -5.0)])
def test_steady_lag_and_torque_under_profile_drag(rotor_aircraft, drag_airfoil, e, ez, spring, neutral_deg):
    """Hover, no lift (so no thrust, inflow or flapping), no gravity: each blade settles where its spring (relaxed
    at zeta_0, ``lag_spring_neutral_deg``) and the centrifugal moment balance the drag's moment about the lag hinge,

        K (zeta - zeta_0) + Omega^2 S_z e_z sin(zeta) = sum_j s_j q_j c dr_j c_d,
        q_j = rho/2 (Omega (e_z cos zeta + s_j))^2,

    (s_j = r_j - e_z), and the shaft torque is the drag's moment about the shaft, N sum_j q_j c dr_j c_d
    (e_z cos zeta + s_j): the hub torque with lag is the blades' in-plane loads about the shaft."""
    path, cd = drag_airfoil
    ac = lag_rotor(rotor_aircraft, e=e, ez=ez, spring=spring, damper=800.0, airfoil=path, stations=12,
                   hub="hingeless" if spring else "articulated",
                   blade_extra=f"lag_spring_neutral_deg = {neutral_deg!r}" if neutral_deg else "")
    z0 = math.radians(neutral_deg)
    sim = Simulator(ac)
    fc, env = vacuum()
    out = sim.run_batch(sim.initial_state(fc)[None], np.zeros(L.N_U), env, revolutions=40, average_revolutions=2)
    st = sim.packed.st[0, 0, :12]
    r_j, dr_j, c_j = st[:, L.S_R], st[:, L.S_DR], st[:, L.S_CHORD]
    s_j = r_j - ez
    rho = env[L.E_RHO]
    iz, sz = lag_inertia(e, ez)

    def q(z):
        return 0.5 * rho * (OMEGA_RAD_S * (ez * math.cos(z) + s_j)) ** 2 * c_j * dr_j * cd

    zeta = brentq(lambda z: spring * (z - z0) + OMEGA_RAD_S**2 * sz * ez * math.sin(z) - np.sum(s_j * q(z)), -1.0, 1.0)
    torque = 3 * np.sum(q(zeta) * (ez * math.cos(zeta) + s_j))
    names = sim.output_names
    y = out.averages[0]
    assert y[names.index("main.zeta0")] == pytest.approx(zeta, rel=1e-6)
    assert y[names.index("main.torque")] == pytest.approx(torque, rel=1e-6)
    assert abs(y[names.index("main.thrust")]) < 1e-9 and abs(y[names.index("main.beta0")]) < 1e-12
    assert zeta > (0.0 if neutral_deg >= 0.0 else z0)  # the drag lags the blades back
    x = out.states[0]
    lags = [x[sim.state_names.index(f"main.lag{k}")] for k in range(3)]
    np.testing.assert_allclose(lags, zeta, rtol=1e-6)  # every blade alike, at rest
    assert max(abs(x[sim.state_names.index(f"main.lag{k}_rate")]) for k in range(3)) < 1e-8


# ------------------------------------------------------------------------------ symmetry and hold mode
def forward_run(rotor_aircraft, rotation, revolutions=30, record=False):
    ac = lag_rotor(rotor_aircraft, e=0.25, ez=0.35, spring=500.0, damper=900.0, rotation=rotation, stations=15,
                   twist_deg=-8.0)
    sim = Simulator(ac)
    fc = FlightCondition(speed_m_s=30.0)
    x0 = sim.initial_state(fc, pitch_rad=-0.05)
    controls = {"collective": 8.0, "longitudinal_cyclic": 2.0}
    return sim, sim.run(x0, controls, fc, revolutions=revolutions, average_revolutions=2, record=record)


def test_identical_blades_lag_alike_and_settle_periodic(rotor_aircraft):
    """Forward flight: the hold-mode run settles every blade's lag to a periodic motion (one revolution apart the
    same state), and blade k repeats blade 0's motion 2 pi k / 3 of azimuth later (identical blades at the same
    azimuth lag the same)."""
    sim, r = forward_run(rotor_aircraft, "ccw", revolutions=30, record=True)
    n = sim.steps_per_rev
    h = r.history
    lag = [sim.state_names.index(f"main.lag{k}") for k in range(3)]
    rate = [sim.state_names.index(f"main.lag{k}_rate") for k in range(3)]
    last, prev = h[-1], h[-1 - n]
    assert np.abs(last[lag] - prev[lag]).max() < 1e-6
    assert np.abs(last[rate] - prev[rate]).max() / OMEGA_RAD_S < 1e-6
    k3 = n // 3
    # blade k is 2 pi k / 3 ahead: where blade 0 is a third of a revolution later (two thirds earlier)
    np.testing.assert_allclose(h[-1 - 2 * k3, lag[0]], h[-1, lag[1]], atol=1e-7)
    np.testing.assert_allclose(h[-1 - k3, lag[0]], h[-1, lag[2]], atol=1e-7)
    amp = np.ptp(h[-n:, lag[0]])
    assert amp > 1e-4  # the lag does move once per revolution in forward flight
    assert r.average("main.zeta0") > 0.0


def test_lag_mirror_symmetry_of_rotation(rotor_aircraft):
    """A cw rotor is the mirror image of a ccw one: in forward flight with no lateral input its flap and lag
    harmonics in its own azimuth are the same, its side force and rolling and yawing moments change sign."""
    _, a = forward_run(rotor_aircraft, "ccw")
    _, b = forward_run(rotor_aircraft, "cw")
    for k in ("zeta0", "zeta1c", "zeta1s", "beta0", "beta1c", "beta1s", "thrust", "torque"):
        assert b.average(f"main.{k}") == pytest.approx(a.average(f"main.{k}"), rel=1e-7, abs=1e-10), k
    for k in ("fy", "mx", "mz"):
        assert b.average(f"main.{k}") == pytest.approx(-a.average(f"main.{k}"), rel=1e-7, abs=1e-6), k


def test_a_stiff_lag_hinge_is_the_rotor_without_lag(rotor_aircraft):
    """A lag hinge with a stiff spring (nu_z = 2.5/rev) and a heavy damper barely moves: thrust, coning, the
    disc's tilt and the torque are the no-lag rotor's (the flap equation of the lag model reduces to it)."""
    i0, s0 = lag_inertia(0.3, 0.3)
    spring = (2.5**2 - 0.3 * s0 / i0) * i0 * OMEGA_RAD_S**2
    damper = 2.0 * 0.7 * i0 * 2.5 * OMEGA_RAD_S
    fc = FlightCondition(speed_m_s=25.0)
    controls = {"collective": 8.0, "longitudinal_cyclic": 1.5, "lateral_cyclic": 0.5}
    res = []
    for ac in (lag_rotor(rotor_aircraft, e=0.3, spring=spring, damper=damper, hub="hingeless"),
               rotor_aircraft(hub="hingeless", n_blades=3, hinge_offset_m=0.3)):
        sim = Simulator(ac, steps_per_rev=72)
        res.append(sim.run(sim.initial_state(fc), controls, fc, revolutions=20, average_revolutions=2))
    lagged, plain = res
    assert abs(lagged.average("main.zeta0")) < 2e-3
    for k in ("thrust", "beta0", "beta1c", "beta1s"):
        assert lagged.average(f"main.{k}") == pytest.approx(plain.average(f"main.{k}"), rel=5e-3), k
    assert lagged.average("main.torque") == pytest.approx(plain.average("main.torque"), rel=1e-2)


def _rhs(sim, x, u, fc, work=None):
    """(xdot, y) of one right-hand side in hold mode (its scratch in ``work`` if given)."""
    xdot, y = np.zeros(sim.n_states), np.zeros(sim.n_outputs)
    aircraft_rhs(x, u, fc.environment(), True, sim.model, xdot, y, np.zeros(sim.n_work) if work is None else work)
    return xdot, y


@pytest.mark.parametrize("inflow", ["pitt_peters", "peters_he"])
def test_a_lagging_blade_at_zero_lag_is_the_flapping_blade(rotor_aircraft, inflow):
    """Coincident hinges, every blade at zeta = zeta' = 0 and without lag acceleration (each blade's lag spring
    neutral set so that its spring cancels the lag moment there: zeta'' = 0): the lagging blade's kinematics, air
    velocity, loads and flap equation are the flapping blade's, so the right-hand side is the rotor's without lag
    to round-off, the inflow's derivatives included (with Peters-He: every mode's, the velocity at the stations
    and the loads projected on the modes through lag_blade). A settled forward-flight state (flap and inflow
    harmonics all non-zero)."""
    extra = f'inflow = "{inflow}"' + ("\ninflow_harmonics = 4" if inflow == "peters_he" else "")
    plain = rotor_aircraft(hub="articulated", n_blades=3, hinge_offset_m=0.25, twist_deg=-8.0, rotor_extra=extra)
    spring = 2.0e4
    lagged = lag_rotor(rotor_aircraft, e=0.25, spring=spring, twist_deg=-8.0, rotor_extra=extra)
    fc = FlightCondition(speed_m_s=25.0)
    u = controls_array({"collective": 8.0, "longitudinal_cyclic": 1.5, "lateral_cyclic": 0.5})
    sp = Simulator(plain)
    x = sp.run(sp.initial_state(fc, pitch_rad=-0.03), u, fc, revolutions=6).state
    xdot, y = _rhs(sp, x, u, fc)

    def lag_rhs(ac):
        sl = Simulator(ac)
        xl = np.array([x[sp.state_names.index(n)] if n in sp.state_names else 0.0 for n in sl.state_names])
        assert np.count_nonzero([n not in sp.state_names for n in sl.state_names]) == 6  # the lags and their rates
        xd, yl = _rhs(sl, xl, u, fc)
        zdd = np.array([xd[sl.state_names.index(f"main.lag{k}_rate")] for k in range(3)])
        return sl, xd, yl, zdd * sl.packed.bp[0, :3, L.B_I]  # the lag equations' moments

    _, _, _, q = lag_rhs(lagged)
    r = lagged.rotors[0]
    blades = tuple(dataclasses.replace(b, lag_spring_neutral_deg=math.degrees(-qk / spring))
                   for b, qk in zip(r.blades, q, strict=True))
    sl, xd, yl, q0 = lag_rhs(dataclasses.replace(lagged, rotors=(dataclasses.replace(r, blades=blades),)))
    assert np.abs(q0).max() < 1e-9 * np.abs(q).max()
    names = sp.state_names
    inflow_states = [n for n in names if n.startswith("main.inflow")]
    assert len(inflow_states) == (15 if inflow == "peters_he" else 3)
    for group in (inflow_states, [n for n in names if n.startswith("main.flap")], list(names[:L.N_FIXED_STATES])):
        a = np.array([xd[sl.state_names.index(n)] for n in group])
        b = np.array([xdot[names.index(n)] for n in group])
        assert np.abs(b).max() > 0.0
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max(), err_msg=str(group))
    for k in ("thrust", "torque", "fx", "fy", "fz", "mx", "my", "mz", "beta1c", "beta1s"):
        a = yl[sl.output_names.index(f"main.{k}")]
        b = y[sp.output_names.index(f"main.{k}")]
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), k


def test_three_state_peters_he_on_lagging_blades_is_pitt_peters_field(rotor_aircraft):
    """Peters-He's three-state truncation (inflow_harmonics = 1) has the induced velocity field of Pitt-Peters'
    states: its (r, j) = (1, 2) shape function is linear in r/R, so v = v_0 + (r/R)(v_1s sin psi + v_1c cos psi)
    with v_1s, v_1c the outputs main.inflow_1s, _1c. On lagging blades (lag hinge outboard of the flap hinge,
    zeta near 7 deg, coned) the Peters-He stations (blade_element_sums_ph through lag_blade: the velocity on w
    and on the lagged in-plane direction tz, at r_perp = e + d cos(beta) + s cos(zeta) cos(beta)) and Pitt-Peters'
    gradient folded in lag_blade's a_t, b_t, a_w, b_w give the same air velocities, so every load, the flap
    and lag accelerations and the body's to round-off. And the forcing of the uniform mode is the thrust:
    tau_1^0 = sqrt(3) / (2 pi) T (phi_1^0 = sqrt(3); the loads projected along -z_s, F_n w + F_t tz, are the
    blade forces' thrust, the in-plane force's share sin(zeta) sin(beta) F_t included)."""
    kw = dict(e=0.2, ez=0.45, spring=3.0e4, damper=300.0, twist_deg=-8.0,
              blade_extra="lag_spring_neutral_deg = 15.0")
    he = lag_rotor(rotor_aircraft, rotor_extra='inflow = "peters_he"\ninflow_harmonics = 1', **kw)
    pp = lag_rotor(rotor_aircraft, rotor_extra='inflow = "pitt_peters"', **kw)
    fc = FlightCondition(speed_m_s=25.0)
    u = controls_array({"collective": 8.0, "longitudinal_cyclic": 1.5, "lateral_cyclic": 0.5})
    sh, spp = Simulator(he), Simulator(pp)
    x = sh.run(sh.initial_state(fc, pitch_rad=-0.03), u, fc, revolutions=6).state
    work = np.zeros(sh.n_work)
    xdot, y = _rhs(sh, x, u, fc, work)
    out = dict(zip(sh.output_names, y, strict=True))
    assert out["main.zeta0"] > 0.1 and out["main.beta0"] > 0.03  # lagged and coned [rad]
    assert min(abs(out["main.inflow_1s"]), abs(out["main.inflow_1c"])) > 0.05  # both gradients [m/s]
    names = sh.state_names
    grad = {"main.inflow_1s": out["main.inflow_1s"], "main.inflow_1c": out["main.inflow_1c"]}
    xp = np.array([grad[n] if n in grad else x[names.index(n)] for n in spp.state_names])
    xdot_p, y_p = _rhs(spp, xp, u, fc)
    same = [n for n in names if not n.startswith("main.inflow")]
    a = np.array([xdot[names.index(n)] for n in same])
    b = np.array([xdot_p[spp.state_names.index(n)] for n in same])
    lag_rates = [same.index(f"main.lag{k}_rate") for k in range(3)]
    assert np.abs(b[lag_rates]).min() > 0.1  # the lag equations are loaded
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    for k in ("thrust", "torque", "fx", "fy", "fz", "mx", "my", "mz", "beta0", "beta1c", "zeta0", "zeta1s"):
        assert out[f"main.{k}"] == pytest.approx(y_p[spp.output_names.index(f"main.{k}")], rel=1e-9, abs=1e-12), k
    # the forcing (rotor_loads' Peters-He scratch after the tip-loss weights: trig, poly, moments, then tau)
    rp = sh.packed.rp[0]
    nb = int(rp[L.R_NB])
    tau0 = work[L.W_BLADE * nb + 2 * nb + int(rp[L.R_NST]) + 4 * L.PH_NPOLY]
    assert tau0 == pytest.approx(math.sqrt(3.0) / (2.0 * math.pi) * out["main.thrust"], rel=1e-12)


def test_hub_acceleration_acts_on_lagging_blades_like_gravity(rotor_aircraft, null_airfoil):
    """Equivalence principle, in vacuum: flying at V with a yaw rate r (hub acceleration omega x V) and hovering
    at the same rate under gravity g - a_hub give the same flap and lag motion, step for step (the lag equation
    takes the hub's motion and gravity as the flap equation does)."""
    ac = lag_rotor(rotor_aircraft, e=0.2, ez=0.4, spring=800.0, damper=100.0, airfoil=null_airfoil, stations=6)
    sim = Simulator(ac)
    r_yaw, u = 0.3, 30.0
    g_b = np.array([0.0, -r_yaw * u, G])
    phi = math.atan2(g_b[1], g_b[2])
    fc = FlightCondition()
    x_a = sim.initial_state(fc, rates_rad_s=(0.0, 0.0, r_yaw))
    x_a[L.X_U] = u
    x_b = sim.initial_state(fc, roll_rad=phi, rates_rad_s=(0.0, 0.0, r_yaw))
    env_a, env_b = fc.environment(), fc.environment()
    env_b[L.E_G] = float(np.linalg.norm(g_b))
    out = sim.run_batch(np.array([x_a, x_b]), np.zeros(L.N_U), np.array([env_a, env_b]), revolutions=2.5)
    rotor = slice(L.N_FIXED_STATES + 1, sim.n_states)
    a, b = out.states[0, rotor], out.states[1, rotor]
    lag = [sim.state_names.index(f"main.lag{k}") - L.N_FIXED_STATES - 1 for k in range(3)]
    assert np.abs(a[lag]).max() > 1e-5  # the blades did lag
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_lag_hub_shears_conserve_momentum_in_free_flight(rotor_aircraft, null_airfoil):
    """Free flight in vacuum without gravity, the hub at the CG: the blades' in-plane hub shears are all that
    accelerates the body, so the aircraft's momentum is conserved, m (V(t) - V(0)) = -(p(t) - p(0)) with the
    blades' momentum relative to the body p = sum_k (M c_k' + S_z b_k') (lag of the unbalanced rotor started
    on two blades; a large yaw inertia keeps the body from turning under the lag's torque)."""
    e, ez = 0.2, 0.45
    ac = lag_rotor(rotor_aircraft, e=e, ez=ez, damper=50.0, airfoil=null_airfoil, stations=6)
    ac = dataclasses.replace(ac, mass=dataclasses.replace(ac.mass, izz_kgm2=1e8))
    sim = Simulator(ac)
    fc, env = vacuum()
    names = sim.state_names
    x0 = sim.initial_state(fc)
    x0[names.index("main.lag0")] = 0.02
    x0[names.index("main.lag1_rate")] = 0.5
    iz, sz = lag_inertia(e, ez)

    def momentum(x):
        p = np.zeros(3)
        om = x[L.X_OMEGA]
        for k in range(3):
            psi = x[L.X_AZ] + 2.0 * math.pi * k / 3.0
            z, zd = x[names.index(f"main.lag{k}")], x[names.index(f"main.lag{k}_rate")]
            e_r = np.array([-math.cos(psi), math.sin(psi), 0.0])  # ccw, unflapped; shaft axes = body axes
            e_t = np.array([math.sin(psi), math.cos(psi), 0.0])
            t_z = math.sin(z) * e_r + math.cos(z) * e_t
            p += BLADE_MASS_KG * ez * om * e_t + sz * (om - zd) * t_z  # M c' + S_z b'
        return p

    x1 = sim.run_batch(x0[None], np.zeros(L.N_U), env, revolutions=1.5, average_revolutions=1, hold=False).states[0]
    dp = momentum(x1) - momentum(x0)
    dv = ac.mass.mass_kg * (x1[0:3] - x0[0:3])
    assert np.linalg.norm(dp) > 10.0  # the rotor's centre of mass did move
    np.testing.assert_allclose(dv, -dp, rtol=0, atol=1e-4 * np.linalg.norm(dp))
    assert abs(x1[names.index("main.flap0")]) < 1e-12  # unflapped: no Coriolis forcing of the flap


# ---------------------------------------------------------------------------------------- a trim with lag
def bo105_with_lag():
    """The bo105 with its main rotor's blades lagging about an equivalent lag hinge at its flap hinge, a spring
    giving nu_z = 0.65/rev (the soft-in-plane hub's first lag frequency, about 0.6-0.7/rev) and a damper of
    about 10 % of critical (test values: the built-in keeps lag off)."""
    ac = load_aircraft("bo105")
    r = ac.rotors[0]
    b = r.blades[0]
    om = ac.drivetrain.rpm * 2.0 * math.pi / 60.0 * r.gear_ratio
    e = r.hinge_offset_m
    nu = 0.65
    spring = (nu**2 - e * b.flap_moment_kgm / b.flap_inertia_kgm2) * b.flap_inertia_kgm2 * om**2
    damper = 2.0 * 0.10 * b.flap_inertia_kgm2 * nu * om
    blades = tuple(dataclasses.replace(x, lag_spring_Nm_per_rad=spring, lag_damper_Nms_per_rad=damper)
                   for x in r.blades)
    main = dataclasses.replace(r, lead_lag=True, lag_hinge_offset_m=e, blades=blades)
    return dataclasses.replace(ac, rotors=(main, *ac.rotors[1:])), spring


@pytest.mark.parametrize("speed", [0.0, 30.0])
def test_trim_with_lag_converges_from_zero(speed):
    """The bo105 with lead-lag trims from the default (zero) start, its lag states settled by the hold-mode runs;
    its blades lag back under the drag. Its lag hinge is on the shaft (e = 0, the bo105's equivalent flap
    hinge), so in hover the steady lag is the torque balance about it, K zeta_0 = Q / N (to O(beta_0^2) and
    O(zeta_0 beta_0): 1 %)."""
    ac, spring = bo105_with_lag()
    assert ac.rotors[0].hinge_offset_m == 0.0
    res = rotortrim.trim(ac, speed_m_s=speed)
    assert res.success
    out = res.outputs
    zeta0 = math.radians(out["main.zeta0_deg"])
    assert zeta0 > 0.0
    if speed == 0.0:
        assert zeta0 == pytest.approx(out["main.torque_Nm"] / (ac.rotors[0].n_blades * spring), rel=0.01)
        assert abs(out["main.zeta1c_deg"]) < 0.1 and abs(out["main.zeta1s_deg"]) < 0.1
    # hold mode settles the lag at the trim to a periodic motion: 10 revolutions on, one more changes it by little
    sim = Simulator(ac)
    controls = {k: res.variables[f"{k}_deg"] for k in ("collective", "lateral_cyclic", "longitudinal_cyclic", "pedal")}
    fc = FlightCondition(speed_m_s=speed)
    x = sim.run(res.state, controls, fc, revolutions=10, average_revolutions=1).state
    nxt = sim.run(x, controls, fc, revolutions=1, average_revolutions=1).state
    lag = [i for i, n in enumerate(sim.state_names) if ".lag" in n and not n.endswith("_rate")]
    assert np.abs(nxt[lag] - x[lag]).max() < 1e-3 * max(zeta0, 1e-3)


# ---------------------------------------------------------------------------------------- the loader
@pytest.mark.parametrize("rotor_extra, blade_extra, kw, key, words", [
    ("lead_lag = true", "lag_damper_Nms_per_rad = -5.0", {}, "lag_damper_Nms_per_rad", ">= 0"),
    ("lead_lag = true", "lag_spring_Nm_per_rad = -1.0", {}, "lag_spring_Nm_per_rad", ">= 0"),
    ("lead_lag = true\nlag_hinge_offset_m = 0.1", "", {"hinge_offset_m": 0.3}, "lag_hinge_offset_m",
     "outboard of the flap hinge"),
    ("lead_lag = true\nlag_hinge_offset_m = 4.0", "", {"hinge_offset_m": 0.3}, "lag_hinge_offset_m",
     "centre of mass"),
    ("lead_lag = true\nlag_hinge_offset_m = 4.99", "", {"hinge_offset_m": 0.3, "tip_loss_factor": 0.97},
     "lag_hinge_offset_m", "tip_loss_factor"),
    ("lag_hinge_offset_m = 0.3", "", {"hinge_offset_m": 0.3}, "lag_hinge_offset_m", "lead_lag = true"),
    ("", "lag_damper_Nms_per_rad = 100.0", {}, "lag_damper_Nms_per_rad", "lead_lag = true"),
    ("", "lag_spring_neutral_deg = 7.0", {}, "lag_spring_neutral_deg", "lead_lag = true"),
    ("lead_lag = true", "lag_spring_neutral_deg = 40.0", {}, "lag_spring_neutral_deg", "30"),
    ("lead_lag = 1", "", {}, "lead_lag", "true or false"),
    ("lead_lag = true", "", {"hinge_offset_m": 0.0}, "lag_spring_Nm_per_rad", "nothing else holds the blade"),
    ("lead_lag = true", "", {"hub": "teetering", "n_blades": 2, "hinge_offset_m": 0.0}, "lead_lag", "teetering"),
    ("lead_lag = true\nmodel = \"quasi_steady\"", "", {}, "lead_lag", "dynamic"),
])
def test_loader_refuses_bad_lag_keys(linear_airfoil, rotor_extra, blade_extra, kw, key, words):
    kw = {"hub": "articulated", "n_blades": 3, "hinge_offset_m": 0.2, **kw}
    text = rotor_toml(linear_airfoil.path, rotor_extra=rotor_extra, blade_extra=blade_extra, **kw)
    with pytest.raises(DefinitionError) as err:
        load_aircraft_toml(text, source="lag.toml")
    msg = str(err.value)
    assert key in msg and words in msg and "lag.toml" in msg


def test_a_blade_override_changes_one_blades_damper_and_the_writer_keeps_it(linear_airfoil):
    """Dissimilar blades: an override changes blade 2's damper only; the TOML writer writes the lag keys and the
    written file loads back to the same aircraft. A rotor without lag is written without lag keys."""
    text = rotor_toml(linear_airfoil.path, hub="articulated", n_blades=3, hinge_offset_m=0.2,
                      rotor_extra="lead_lag = true\nlag_hinge_offset_m = 0.3",
                      blade_extra="lag_damper_Nms_per_rad = 400.0\n[[rotor.blade_override]]\nindex = 2\n"
                                  "lag_damper_Nms_per_rad = 0.0")
    ac = load_aircraft_toml(text, source="lag.toml")
    p = pack(ac)
    assert list(p.bp[0, :3, L.B_CZ]) == [400.0, 400.0, 0.0]
    again = load_aircraft_toml(aircraft_to_toml(ac), source="written.toml")
    assert again.rotors == ac.rotors
    plain = aircraft_to_toml(load_aircraft("bo105"))
    assert "lead_lag" not in plain and "lag_hinge" not in plain and "lag_damper" not in plain


def test_lag_keys_are_definition_keys_of_a_sweep(linear_airfoil):
    """A lagging rotor's lag keys are keys a sweep or a population may change (``rotortrim.aircraft.keys``), one
    blade's too, checked by the loader as the file's are."""
    from rotortrim.aircraft.keys import definition_keys, with_keys

    text = rotor_toml(linear_airfoil.path, hub="articulated", n_blades=3, hinge_offset_m=0.2,
                      rotor_extra="lead_lag = true", blade_extra="lag_damper_Nms_per_rad = 400.0")
    ac = load_aircraft_toml(text, source="lag.toml")
    assert {"rotor.main.lag_hinge_offset_m", "rotor.main.blade.lag_damper_Nms_per_rad",
            "rotor.main.blade.lag_spring_Nm_per_rad"} <= set(definition_keys(ac))
    p = pack(with_keys(ac, {"rotor.main.blade.lag_damper_Nms_per_rad": 900.0, "rotor.main.lag_hinge_offset_m": 0.3,
                            "rotor.main.blade[1].lag_spring_Nm_per_rad": 50.0}))
    assert list(p.bp[0, :3, L.B_CZ]) == [900.0, 900.0, 900.0] and p.rp[0, L.R_EZ] == 0.3
    assert list(p.bp[0, :3, L.B_KZ]) == [0.0, 50.0, 0.0]
    with pytest.raises(DefinitionError, match="lag_damper_Nms_per_rad"):
        with_keys(ac, {"rotor.main.blade.lag_damper_Nms_per_rad": -1.0})
