"""Peters-He finite-state inflow (issue 22 item 3): the closed forms of rotortrim.model.peters_he and the option
inflow = "peters_he" built on them.

Shape functions against scipy's associated Legendre functions, the hover L matrix against the Galerkin
integral it stands for, the skewed-wake L entries against the published formulas at chi = 0 and 60 deg, the
hover steady inflow against momentum theory and the local actuator disc, the three-state model against
Pitt-Peters, bad input; the kernel (model/inflow.py) against the closed forms, the definition key, and the
Bo105 trimmed with it against Pitt-Peters.
Tolerances: 1e-12 relative for closed forms evaluated two ways in floating point, 1e-9 for adaptive
quadrature (scipy quad's default absolute accuracy is 1.5e-8 on integrands of order 1).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import lpmv

from rotortrim.model import peters_he as ph


def _pbar(r, j, nu):
    """Peters & He's normalised associated Legendre function Pbar_j^r(nu), from scipy's P_j^r (which
    carries the Condon-Shortley phase (-1)^r)."""
    rho2 = math.factorial(j + r) / ((2 * j + 1) * math.factorial(j - r))
    return (-1) ** r * lpmv(r, j, nu) / math.sqrt(rho2)


def test_state_counts_follow_the_standard_truncation():
    # Peters & He 1991: 3, 6, 10, 15, 21 states for the highest harmonic 1..5
    assert [sum(len(s) for s in ph.states(m)) for m in range(1, 6)] == [3, 6, 10, 15, 21]
    assert ph.states(1) == ([(0, 1), (1, 2)], [(1, 2)])  # Pitt-Peters' three


def test_shape_functions_are_legendre_over_nu_and_biorthogonal():
    cos_states, _ = ph.states(4)
    for r, j in cos_states:
        for rb in (0.0, 0.3, 0.77, 0.99):
            nu = math.sqrt(1.0 - rb * rb)
            assert ph.shape_function(r, j, rb) == pytest.approx(_pbar(r, j, nu) / nu, rel=1e-12, abs=1e-12)
    assert ph.shape_function(0, 1, 0.5) == pytest.approx(math.sqrt(3.0), rel=1e-15)
    assert ph.shape_function(1, 2, 0.5) == pytest.approx(0.5 * math.sqrt(7.5), rel=1e-15)
    # int phi_j^r Pbar_n^r r dr = delta_jn: the velocity and pressure functions are biorthogonal
    for r in range(3):
        js = [j for (rr, j) in cos_states if rr == r]
        for j in js:
            for n in js:
                v = quad(lambda x, r=r, j=j, n=n: ph.shape_function(r, j, x) * _pbar(r, n, math.sqrt(1 - x * x)) * x, 0, 1)[0]
                assert v == pytest.approx(1.0 if j == n else 0.0, abs=1e-9)


def test_hover_gamma_is_the_galerkin_integral_of_the_local_actuator_disc():
    # axial flow: w = dp / (2 rho V) at each radius; projected with the pressure functions as weights,
    # Gamma_jn^rr = int Pbar_j^r Pbar_n^r r dr (an independent evaluation of the published closed form)
    cos_states, _ = ph.states(5)
    for r in range(4):
        js = [j for (rr, j) in cos_states if rr == r]
        for j in js:
            for n in js:
                g = quad(lambda x, r=r, j=j, n=n: _pbar(r, j, math.sqrt(1 - x * x)) * _pbar(r, n, math.sqrt(1 - x * x)) * x,
                         0, 1)[0]
                assert ph.gamma(r, r, j, n) == pytest.approx(g, abs=1e-9)
    assert ph.gamma(0, 0, 1, 1) == pytest.approx(0.75, rel=1e-15)
    assert ph.gamma(1, 1, 2, 2) == pytest.approx(0.625, rel=1e-15)


def test_l_matrix_at_chi_zero_and_sixty_degrees():
    lc0, ls0 = ph.l_matrices(2, 0.0)  # cos states (0,1) (0,3) (1,2) (2,3); sin (1,2) (2,3)
    assert np.allclose(lc0[:2, 2:], 0.0) and np.allclose(lc0[2, 3], 0.0)  # no harmonic coupling in hover
    assert lc0[0, 1] == pytest.approx(2 * math.sqrt(21) / ((2 / 3) * 4 * 6 * 3), rel=1e-13)  # Gamma_13^00
    assert np.allclose(ls0, np.diag([0.625, ph.gamma(2, 2, 3, 3)]))
    chi = math.radians(60.0)
    x = math.tan(chi / 2)
    lc, ls = ph.l_matrices(2, chi)
    g12 = -math.pi / (2 * math.sqrt(2 / 3)) / math.sqrt(15)  # Gamma_12^01: sgn(0 - 1) pi / (2 sqrt(H H (3)(5)))
    assert lc[0, 2] == pytest.approx(x * g12, rel=1e-13)  # row r = 0: X^m Gamma
    assert lc[2, 0] == pytest.approx(2 * x * -g12, rel=1e-13)  # r = 1, m = 0: (X + X) Gamma_21^10
    assert lc[2, 2] == pytest.approx((1 - x * x) * 0.625, rel=1e-13)  # X^0 - X^2
    assert ls[0, 0] == pytest.approx((1 + x * x) * 0.625, rel=1e-13)  # X^0 + X^2
    assert lc[0, 3] == pytest.approx(x * x * ph.gamma(0, 2, 1, 3), rel=1e-13)
    assert ph.gamma(0, 1, 1, 4) == 0.0  # r + m odd, |j - n| != 1


def test_hover_mean_inflow_converges_to_momentum_theory():
    # uniform pressure dp: the linear actuator disc's exact inflow is uniform, dp / (2 rho V) (momentum);
    # the truncated model's area mean approaches it as radial functions are added: 9/8 with one
    # (Gamma_11^00 = 3/4 against momentum's 2/3 in these variables), then closer with each added function
    errs = []
    for m in (1, 2, 4):
        cos_states, sin_states = ph.states(m)
        lc, _ = ph.l_matrices(m, 0.0)
        tau = np.array([quad(lambda x, r=r, j=j: ph.shape_function(r, j, x) * x, 0, 1)[0] if r == 0 else 0.0
                        for (r, j) in cos_states])
        alpha = lc @ tau / 2.0  # V = 1, dp / rho = 1: momentum's inflow is 1/2
        beta = np.zeros(len(sin_states))
        mean = quad(lambda x, m=m, alpha=alpha, beta=beta: 2 * x * ph.induced_velocity(m, alpha, beta, x, 0.0),
                    0, 1)[0]
        errs.append(mean / 0.5 - 1.0)
    assert errs[0] == pytest.approx(0.125, abs=1e-9)
    assert errs[0] > errs[1] > errs[2] > 0.0 and errs[2] < 0.03


def test_three_states_against_pitt_peters():
    # In Pitt-Peters' variables (v_0 = sqrt(3) alpha_1^0, v_1c = sqrt(7.5) alpha_2^1; forcing T/(rho A) and
    # M/(rho A R): tau_1^0 = (sqrt(3)/2) F_0, tau_2^1c = sqrt(7.5) F_c) the apparent masses are Pitt-Peters'
    # exactly, 8/(3 pi) and 16/(45 pi); the L matrix has Pitt-Peters' dependence on the skew (1, 1/(1+cos chi),
    # cos chi/(1+cos chi), X off the diagonal) with its own normalisation: 9/8 on the mean, 75/64 on the
    # harmonics, 64/45 on the fore-aft gradient (2 pi/3 X where Pitt-Peters has 15 pi/32 X)
    d = np.diag([math.sqrt(3.0), math.sqrt(7.5)])
    e = np.diag([math.sqrt(3.0) / 2.0, math.sqrt(7.5)])
    m_equiv = 2.0 * np.linalg.inv(e) @ np.diag([ph.apparent_mass(0, 1), ph.apparent_mass(1, 2)]) @ np.linalg.inv(d)
    assert np.allclose(np.diag(m_equiv), [8 / (3 * math.pi), 16 / (45 * math.pi)], rtol=1e-14)
    for chi in (0.0, math.radians(30.0), math.radians(75.0)):
        x = math.tan(chi / 2)
        c = math.cos(chi)
        lc, ls = ph.l_matrices(1, chi)
        le = d @ lc @ e / 2.0
        ls_e = math.sqrt(7.5) * ls[0, 0] * math.sqrt(7.5) / 2.0
        assert le[0, 0] == pytest.approx(9 / 8 * 0.5, rel=1e-13)
        assert le[1, 1] == pytest.approx(75 / 64 * 4 * c / (1 + c), rel=1e-13)
        assert ls_e == pytest.approx(75 / 64 * 4 / (1 + c), rel=1e-13)
        assert le[1, 0] / le[0, 0] == pytest.approx(64 / 45 * (15 * math.pi / 32) * x, rel=1e-13, abs=1e-15)
        assert le[0, 1] == pytest.approx(-le[1, 0], rel=1e-13, abs=1e-15)  # antisymmetric in these signs


def test_forcing_projects_thrust_and_moment():
    # a thrust T of one station load per blade at r = 0.75 R on four blades: tau_1^0 = sqrt(3) T / (2 pi);
    # tau_2^1c = sqrt(7.5) sum L r cos(psi) / pi, the cosine moment per R
    psi = np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi]) + 0.3
    load = np.array([100.0, 80.0, 60.0, 80.0])
    rb = np.full(4, 0.75)
    tc, ts = ph.forcing(1, rb, psi, load)
    assert tc[0] == pytest.approx(math.sqrt(3) * load.sum() / (2 * math.pi), rel=1e-14)
    assert tc[1] == pytest.approx(math.sqrt(7.5) * np.sum(load * 0.75 * np.cos(psi)) / math.pi, rel=1e-14)
    assert ts[0] == pytest.approx(math.sqrt(7.5) * np.sum(load * 0.75 * np.sin(psi)) / math.pi, rel=1e-14)


@pytest.mark.parametrize("bad", [0, 6, -1, 2.0, True, "3", None])
def test_bad_truncation_is_refused(bad):
    with pytest.raises(ValueError, match="an integer from 1 to 5"):
        ph.states(bad)


def test_bad_indices_and_skew_are_refused():
    with pytest.raises(ValueError, match="j > r >= 0 with j \\+ r odd"):
        ph.gamma(0, 0, 2, 1)
    with pytest.raises(ValueError, match="needs 0 <= chi < pi"):
        ph.l_matrices(2, math.pi)
    with pytest.raises(ValueError, match="n >= -1"):
        ph.double_factorial(-3)


# --------------------------------------------------------------------------- more closed forms (issue 22 item 3)


def test_hover_distribution_converges_to_the_local_actuator_disc():
    # hover, a blade-like pressure vanishing at the tip (dp ~ r nu, r^2 nu, nu = sqrt(1 - r^2)): the linear actuator
    # disc's inflow is local, w(r) = dp(r) / (2 rho V) (momentum theory annulus by annulus with the disc's mass
    # flow V, what blade-element momentum theory takes); the model's steady inflow alpha = Gamma tau / (2 V) with
    # 1..8 radial functions (the truncations take up to 3 at harmonic 0; the closed forms take any) approaches it in
    # the mean square over the disc, monotonically (the Galerkin projection with the pressure functions as weights)
    xs = np.linspace(0.0, 0.95, 40)
    for dp, last in ((lambda x: x * np.sqrt(1.0 - x * x), 0.04), (lambda x: x * x * np.sqrt(1.0 - x * x), 0.005)):
        errs = []
        for n in range(1, 9):
            js = [2 * k + 1 for k in range(n)]
            g = np.array([[ph.gamma(0, 0, j, jj) for jj in js] for j in js])
            # tau_j^0 = (1/(2 pi)) int dp phi_j^0 2 pi r dr (the load per radius of a disc of pressure dp)
            tau = np.array([quad(lambda x, j=j, dp=dp: dp(x) * ph.shape_function(0, j, x) * x, 0, 1)[0] for j in js])
            alpha = g @ tau / 2.0  # V = 1, rho = 1: the exact local inflow is dp / 2
            w = sum(a * ph.shape_function(0, j, xs) for a, j in zip(alpha, js, strict=True))
            errs.append(math.sqrt(np.mean((w - 0.5 * dp(xs)) ** 2)) / math.sqrt(np.mean((0.5 * dp(xs)) ** 2)))
        assert all(a > b for a, b in zip(errs, errs[1:], strict=False)), errs
        assert errs[-1] < last and errs[-1] < 0.1 * errs[0], errs


def test_steady_skewed_response_to_thrust_raises_the_inflow_downstream():
    # skewed wake, uniform pressure only (tau on (0, j) states): the steady response alpha = L tau / (2 V) has a
    # fore-aft gradient (alpha_2^1 > 0: more inflow at psi = 0, downstream), no lateral part (beta = 0), the mean
    # unchanged from hover (the r = 0 rows of L carry X^m: harmonic 0 of the forcing meets X^0 Gamma)
    m = 3
    cos_states, _ = ph.states(m)
    tau = np.array([quad(lambda x, r=r, j=j: ph.shape_function(r, j, x) * x, 0, 1)[0] if r == 0 else 0.0
                    for (r, j) in cos_states])
    hover = ph.l_matrices(m, 0.0)[0] @ tau
    for chi in (math.radians(30.0), math.radians(70.0)):
        lc, _ = ph.l_matrices(m, chi)
        alpha = lc @ tau
        i12 = cos_states.index((1, 2))
        assert alpha[i12] > 0.0
        n0 = sum(1 for r, _ in cos_states if r == 0)
        assert np.allclose(alpha[:n0], hover[:n0], rtol=1e-13)
    assert np.allclose(hover[n0:], 0.0)


# ------------------------------------------------------------------------------- the kernel (model/inflow.py)

def _rotor_row(m, kappa=1.0, radius=5.0):
    from rotortrim.model import layout as L
    from rotortrim.model.pack import pack_peters_he

    rpi = np.zeros(L.N_RP)
    rpi[L.R_RADIUS] = radius
    rpi[L.R_AREA] = math.pi * radius * radius
    rpi[L.R_KAPPA] = kappa
    ni = pack_peters_he(rpi, m)
    return rpi, ni


@pytest.mark.parametrize("m, kappa", [(1, 1.0), (2, 1.0), (4, 1.1), (5, 1.0)])
def test_kernel_rates_equal_the_closed_forms(m, kappa):
    # peters_he_rates against K R alpha' = tau / (2 rho R^2) - V L^-1 alpha' (alpha'_1^0 = z_0 / (sqrt(3) kappa))
    # with V_T, V_m from the momentum part z_0 / kappa (docs/model.md), L from rotortrim.model.peters_he
    from rotortrim.model import layout as L
    from rotortrim.model.inflow import disc_flow, peters_he_rates

    rho, radius = 1.1, 5.0
    rpi, ni = _rotor_row(m, kappa, radius)
    nc, ns = int(rpi[L.R_PHNC]), int(rpi[L.R_PHNS])
    rng = np.random.default_rng(m)
    for vs in ((-30.0, 4.0, 2.0), (0.0, 0.0, 0.5), (-55.0, -10.0, -3.0)):
        x = np.zeros(ni + 2)
        x[1:1 + ni] = rng.normal(0.0, 1.0, ni)
        x[1] = 9.0
        tau = np.zeros(L.PH_MAXC + L.PH_MAXS)
        tau[:nc + ns] = rng.normal(0.0, 2000.0, nc + ns)
        xdot = np.zeros_like(x)
        scratch = np.zeros(L.PH_MAXC * L.PH_MAXC + L.PH_MAXC)
        thrust = 0.0  # no vortex-ring blend (it needs a positive thrust)
        _, _, chi = peters_he_rates(rpi, x, 1, thrust, tau, vs, rho, 1.0, scratch, xdot)
        vxy, vd, vt, vm = disc_flow(vs, x[1] / kappa)
        assert chi == pytest.approx(math.atan2(vxy, vd), rel=1e-14)
        lc, ls = ph.l_matrices(m, min(chi, math.radians(89.0)))
        cos_states, sin_states = ph.states(m)
        alpha = x[1:1 + nc].copy()
        alpha[0] = x[1] / (math.sqrt(3.0) * kappa)
        beta = x[1 + nc:1 + ni]
        k = np.array([ph.apparent_mass(r, j) for (r, j) in cos_states])
        vv = np.array([vt] + [vm] * (nc - 1))
        da = (tau[:nc] / (2 * rho * radius**2) - vv * np.linalg.solve(lc, alpha)) / (k * radius)
        da[0] *= math.sqrt(3.0)
        assert np.allclose(xdot[1:1 + nc], da, rtol=1e-11, atol=1e-11)
        if ns:
            ks = np.array([ph.apparent_mass(r, j) for (r, j) in sin_states])
            db = (tau[nc:nc + ns] / (2 * rho * radius**2) - vm * np.linalg.solve(ls, beta)) / (ks * radius)
            assert np.allclose(xdot[1 + nc:1 + ni], db, rtol=1e-11, atol=1e-11)


def test_kernel_steady_state_is_the_l_matrix_solution():
    # the states alpha = L tau / (2 V) (and beta with L^s) are at rest: the kernel's steady forced response
    from rotortrim.model import layout as L
    from rotortrim.model.inflow import disc_flow, peters_he_rates

    m, rho, radius = 3, 1.225, 5.0
    rpi, ni = _rotor_row(m, 1.0, radius)
    nc, ns = int(rpi[L.R_PHNC]), int(rpi[L.R_PHNS])
    tau = np.zeros(L.PH_MAXC + L.PH_MAXS)
    tau[:nc + ns] = np.random.default_rng(7).normal(0.0, 3000.0, nc + ns)
    tau[0] = 20000.0  # a thrust: the flow goes down through the disc (V_d > 0, chi < 90 deg)
    vs = (-25.0, 0.0, 1.5)
    z0 = 6.0
    for _ in range(60):  # z_0 enters V and chi: a fixed point
        vxy, vd, vt, vm = disc_flow(vs, z0)
        lc, ls = ph.l_matrices(m, math.atan2(vxy, vd))
        vv = np.array([vt] + [vm] * (nc - 1))
        alpha = lc @ (tau[:nc] / (2 * rho * radius**2) / vv)
        z0 = math.sqrt(3.0) * alpha[0]
    beta = ls @ (tau[nc:nc + ns] / (2 * rho * radius**2) / vm)
    x = np.concatenate([[z0], alpha[1:], beta])
    xdot = np.zeros(ni)
    peters_he_rates(rpi, x, 0, 0.0, tau, vs, rho, 1.0, np.zeros(L.PH_MAXC * L.PH_MAXC + L.PH_MAXC), xdot)
    assert np.abs(xdot).max() < 1e-9


def test_kernel_blade_terms_equal_the_closed_forms():
    # peters_he_blade_terms: the induced velocity beyond the uniform mode at a blade (its polynomial in r/R);
    # peters_he_project: the forcing of station loads; both against induced_velocity and forcing of peters_he
    from rotortrim.model import layout as L
    from rotortrim.model.inflow import peters_he_blade_terms, peters_he_project

    m = 4
    rpi, ni = _rotor_row(m)
    nc = int(rpi[L.R_PHNC])
    x = np.random.default_rng(3).normal(0.0, 1.0, ni)
    alpha, beta = x[:nc].copy(), x[nc:]
    alpha[0] = 0.0  # the uniform mode is the hub's part of the velocity, outside the polynomial
    psi = 0.7
    trig, poly = np.zeros(2 * L.PH_NPOLY), np.zeros(L.PH_NPOLY)
    peters_he_blade_terms(rpi, x, 0, math.cos(psi), math.sin(psi), trig, poly)
    rs = np.linspace(0.0, 1.0, 11)
    assert np.allclose(np.polynomial.polynomial.polyval(rs, poly), ph.induced_velocity(m, alpha, beta, rs, psi),
                       rtol=1e-12, atol=1e-12)
    assert np.allclose(trig[:m + 1], np.cos(np.arange(m + 1) * psi), atol=1e-14)
    loads = np.array([120.0, 300.0, 650.0, 410.0])
    rr = np.array([0.3, 0.55, 0.8, 0.95])
    moments = np.array([np.sum(loads * rr**q) for q in range(L.PH_NPOLY)])
    tau = np.zeros(L.PH_MAXC + L.PH_MAXS)
    peters_he_project(rpi, 2.0, trig, moments, tau)
    tc, ts = ph.forcing(m, rr, np.full(4, psi), loads)
    assert np.allclose(tau[:nc], 2.0 * tc, rtol=1e-12) and np.allclose(tau[nc:ni], 2.0 * ts, rtol=1e-12)


def test_packed_block_sizes_match_the_module():
    from rotortrim.model import layout as L

    cos_states, sin_states = ph.states(ph.MAX_HARMONICS)
    assert L.PH_MAXM == ph.MAX_HARMONICS
    assert (L.PH_MAXC, L.PH_MAXS) == (len(cos_states), len(sin_states))


# ------------------------------------------------------------------------------------ the definition key


def test_loader_takes_and_refuses_harmonics(linear_airfoil):
    from conftest import rotor_toml

    from rotortrim.aircraft import DefinitionError, aircraft_to_toml, load_aircraft_toml

    text = rotor_toml(linear_airfoil.path, rotor_extra='inflow = "peters_he"\ninflow_harmonics = 2')
    ac = load_aircraft_toml(text)
    assert (ac.rotors[0].inflow, ac.rotors[0].inflow_harmonics) == ("peters_he", 2)
    assert load_aircraft_toml(aircraft_to_toml(ac), ac.source) == ac
    assert load_aircraft_toml(rotor_toml(linear_airfoil.path, rotor_extra='inflow = "peters_he"')).rotors[0] \
        .inflow_harmonics == 4
    for bad in ("0", "6", "2.5", '"3"', "true"):
        with pytest.raises(DefinitionError, match=r"inflow_harmonics = .*an integer from 1 to 5"):
            load_aircraft_toml(rotor_toml(linear_airfoil.path,
                                          rotor_extra=f'inflow = "peters_he"\ninflow_harmonics = {bad}'))
    with pytest.raises(DefinitionError, match=r"inflow_harmonics = 3: has no effect with inflow = .pitt_peters."):
        load_aircraft_toml(rotor_toml(linear_airfoil.path, rotor_extra='inflow = "pitt_peters"\ninflow_harmonics = 3'))
    # with lead-lag (the lagging blades' stations see the modes and force them: tests/test_lead_lag.py)
    lagging = load_aircraft_toml(rotor_toml(linear_airfoil.path, hub="articulated", n_blades=4, hinge_offset_m=0.3,
                                            rotor_extra='inflow = "peters_he"\nlead_lag = true'))
    assert (lagging.rotors[0].inflow, lagging.rotors[0].lead_lag) == ("peters_he", True)
    assert load_aircraft_toml(aircraft_to_toml(lagging), lagging.source) == lagging


# --------------------------------------------------------------------------------- the aircraft with it


def _bo105(inflow, **kw):
    import dataclasses

    from rotortrim.aircraft import load_aircraft

    ac = load_aircraft("bo105")
    main = dataclasses.replace(ac.rotors[0], inflow=inflow, **kw)
    return dataclasses.replace(ac, rotors=(main,) + ac.rotors[1:])


@pytest.mark.parametrize("speed", [0.0, 30.0])
def test_bo105_trims_with_peters_he_close_to_pitt_peters(speed):
    # the Bo105 with inflow = "peters_he" (6 states, inflow_harmonics = 2) trims from zero, with the quasi-steady
    # twin's prediction (its twin carries the same states) and without; its trim is near the Pitt-Peters one
    # (docs/validation.md section 12 gives the differences; the bounds here are loose: the two models differ)
    import rotortrim

    pp = rotortrim.trim(_bo105("pitt_peters"), speed_m_s=speed)
    he = rotortrim.trim(_bo105("peters_he", inflow_harmonics=2), speed_m_s=speed)
    plain = rotortrim.trim(_bo105("peters_he", inflow_harmonics=2), speed_m_s=speed, prediction="none")
    assert pp.success and he.success and plain.success
    assert he.prediction is not None and he.prediction.converged
    assert max(abs(he.variables[k] - plain.variables[k]) for k in he.variables) < 0.01  # the same trim, deg
    assert max(abs(he.variables[k] - pp.variables[k]) for k in he.variables) < 1.0
    assert he.outputs["main.thrust_N"] == pytest.approx(pp.outputs["main.thrust_N"], rel=0.02)
    # non-uniform inflow costs induced power: more than Pitt-Peters' linear inflow at the same kappa
    assert 1.0 < he.outputs["main.power_W"] / pp.outputs["main.power_W"] < 1.1


def _uh60a(inflow, **kw):
    import dataclasses

    from rotortrim.aircraft import load_aircraft

    ac = load_aircraft("uh60a")
    main = dataclasses.replace(ac.rotors[0], inflow=inflow, **kw)
    return dataclasses.replace(ac, rotors=(main,) + ac.rotors[1:])


@pytest.mark.parametrize("speed_kt", [0.0, 60.0, 120.0])
def test_uh60a_with_lead_lag_trims_with_peters_he_close_to_pitt_peters(speed_kt):
    # the uh60a (lead_lag = true) with inflow = "peters_he" (15 states, the default inflow_harmonics = 4) trims from
    # zero within its limits; its trim is near the Pitt-Peters one (docs/validation.md section 12: at most 0.97 deg,
    # the lateral cyclic at 60 kt). The bound, 2 deg, is the models' difference, not round-off: Peters-He's
    # fore-aft gradient (64/45 of Pitt-Peters' at three states) and its harmonics up to 4/rev are its own, and
    # the unlagged bo105 and bell206 differ by up to 0.7 deg; the exact checks of the lagging blades' Peters-He
    # terms are in tests/test_lead_lag.py
    import rotortrim

    v = {"speed_m_s": speed_kt * 0.514444}
    pp = rotortrim.trim(_uh60a("pitt_peters"), v)
    he = rotortrim.trim(_uh60a("peters_he"), v)
    assert pp.success and he.success and he.within_limits, he.message
    assert he.residual_norm < 1e-3
    assert max(abs(he.variables[k] - pp.variables[k]) for k in he.variables) < 2.0
    assert he.outputs["main.thrust_N"] == pytest.approx(pp.outputs["main.thrust_N"], rel=0.02)
    assert 1.0 < he.outputs["main.power_W"] / pp.outputs["main.power_W"] < 1.1
    # the lag follows the torque: more induced power, more lag (hover: K (zeta_0 - neutral) ~ Q / N)
    assert he.outputs["main.zeta0_deg"] > pp.outputs["main.zeta0_deg"]
