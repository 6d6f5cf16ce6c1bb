"""Rotor inflow: uniform momentum inflow, Pitt-Peters dynamic inflow, tip loss, and the wash the wake casts.

Shaft frame as in :mod:`rotortrim.model.rotor` (z_s along the shaft, away from the thrust; azimuth psi
from aft in the sense of rotation). The induced velocity at radius r and azimuth psi, along +z_s, is

    v(r, psi) = v_0 + (r/R) (v_1s sin psi + v_1c cos psi)

with v_1s = v_1c = 0 for the uniform model. With V_xy the hub's in-plane air speed, V_c = -V_z,s its
climb speed and V_d = V_c + v_0 the flow through the disc, the total and mass-flow velocities and the wake
skew angle chi (from the shaft axis) are (Peters & HaQuang 1988, Chen NASA TM-102219)

    V_T = sqrt(V_xy^2 + V_d^2),   V_m = (V_xy^2 + V_d (V_d + v_0)) / V_T,   tan chi = V_xy / V_d

**uniform** (``inflow = "uniform"``): Glauert's momentum balance with an induced-power factor kappa,
v_0 = kappa v_mom, relaxed with the apparent mass of Pitt & Peters' uniform mode (8/3 rho R^3):

    (8/3) rho R^3 dv_0/dt = T - 2 rho A (v_0/kappa) sqrt(V_xy^2 + (V_c + v_0/kappa)^2)

**Pitt-Peters** (``inflow = "pitt_peters"``, Pitt & Peters 1981): three states, in wind axes (c' along
the downwind direction of the in-plane flow, s' 90 deg further in the sense of rotation),

    M R dv/dt + V L^-1 v = F,    M = diag(8/(3 pi), 16/(45 pi), 16/(45 pi)),   V = diag(V_T, V_m, V_m)

        | 1/2      0           -k         |                  (order 0, s', c'; k = (15 pi/64) tan(chi/2))
    L = | 0        4/(1+cos chi)  0       |
        | k        0           4 cos chi/(1+cos chi) |

F = (T, F_s, F_c) / (rho A) with (F_s, F_c) R = sum of the normal loads times r (sin psi, cos psi): the
disc's first-harmonic loading, in the sense that raises the inflow where the loading is (so L_22, L_33 > 0;
Pitt & Peters' pitching moment C_M is -F_c', their rolling moment C_L is F_s' up to normalisation). In
steady flow v = L V^-1 F: in hover v_0 = sqrt(T/(2 rho A)) (momentum theory), in forward flight
v_1c' = (15 pi/32) tan(chi/2) v_0 (V_T/V_m) + ..., the fore-aft gradient of the skewed wake. Dividing by
(Omega R)^2 gives the usual non-dimensional form; Omega drops out of the dimensional one used here.

**Induced-power factor with Pitt-Peters** (``induced_power_factor`` kappa, default 1). kappa has the meaning it
has in the uniform model and in momentum theory's performance estimates: the mean induced velocity is kappa
times the ideal (momentum) one, so the induced power is P_i = kappa T v_ideal (Leishman, Principles of
Helicopter Aerodynamics, 2nd ed., ch. 2-3, the induced power factor: kappa about 1.1-1.2 for the non-uniform inflow and tip
losses a uniform or linear inflow does not carry). In the three-state model it scales the first row of L,
L_0j -> kappa L_0j, and the wake's mass-flow parameters V_T, V_m, its skew chi (hence L itself) and the
vortex-ring blend are taken from the momentum part v_0 / kappa. Then L^-1 v = L_kappa=1^-1 (v_0/kappa, v_s',
v_c'), the steady state is v_0 = kappa (L V^-1 F)_0 with the first harmonics unchanged as functions of the
momentum part: in hover v_0 = kappa sqrt(T / (2 rho A)) and P_i = T v_0 = kappa T v_h; in forward flight
(v_0/kappa) V_T = T / (2 rho A) (Glauert's balance for the momentum part) and v_1c = (15 pi/32) tan(chi/2)
(v_0/kappa). This form is our own consistent extension (no published Pitt-Peters formulation with kappa was
found here); kappa = 1 is the model exactly as before (v_0 / 1 is v_0 in floating point).

**Tip loss**: constant (lift only inboard of B R, packed per station) or Prandtl's function per station,
F(r) = (2/pi) arccos(exp(-f)), f = (N_b/2)(1 - r/R)/|lambda| with lambda = V_d/(Omega R) (Leishman,
Principles of Helicopter Aerodynamics, eq. 3.121 with phi = lambda/r), multiplying the section lift.

**Vortex-ring and turbulent-wake states** (both models). In axial descent between V_c = -2 v_h and 0
(v_h = sqrt(T / (2 rho A)), the hover induced velocity at the present thrust) the momentum balance above
has no physical solution: the wake no longer leaves the disc as a slipstream, and a descent with the flow
through the disc near zero, V_c + v_0 ~ 0 (the rotor's own autorotation), gives V_T ~ 0 and an unbounded
inflow. There the measured induced velocity is used instead, Leishman's empirical fit through the axial
descent data (Principles of Helicopter Aerodynamics, 2nd ed. 2006, sec. 2.14, "induced velocity curve" for
-2 <= V_c/v_h <= 0; the same curve in Johnson, Rotorcraft Aeromechanics 2013, sec. 4.1):

    v_0 / v_h = kappa + k_1 x + k_2 x^2 + k_3 x^3 + k_4 x^4,   x = V_c / v_h,
    k_1 = -1.125, k_2 = -1.372, k_3 = -1.718, k_4 = -0.655

(kappa the rotor's induced-power factor, for both models). It enters as the mass-flow velocity that makes
the momentum balance's steady solution that curve, V_emp = kappa v_h / (v_0/v_h)_emp (the balance
T/(rho A) = 2 V v_0/kappa then gives v_0 = v_h (v_0/v_h)_emp), so the inflow stays a relaxing state with
the same apparent mass. The curve is axial: its weight w = (1 - (V_xy/v_h)^2)^2 fades it out with the
edgewise speed, gone at V_xy = v_h, where the vortex-ring region closes (Wolkovitch, J. AHS 17(3) 1972;
Johnson, NASA TP-2005-213477), and a smoothstep 3 s^2 - 2 s^3 of s = -x (1 from x = -1 down) brings it in
from hover, so V_T -> (1 - w) V_T + w V_emp. The blend is our choice, not the book's: the curve's slope at
hover (-1.125) is not momentum theory's (-1/2), and a kink at hover would make the heave damping of a hover
linearisation depend on the side of the finite difference; with the blend the inflow is C1 through hover
(momentum theory's slope there), the curve holds unchanged in the developed vortex-ring and turbulent-wake
states (-2 < x <= -1, where the slowest vertical autorotation lies), and within -1 < x < 0 the two differ
by at most 0.2 v_h (at x = -1). Outside -2 < x < 0, for T <= 0 or
V_xy >= v_h the momentum balance is used unchanged (hover, climb, the windmill-brake state beyond
V_c = -2 v_h, where the curve meets momentum theory within 3 %, and forward flight). Pitt-Peters' first-harmonic
states take the same blend for their mass-flow velocity, V_m -> (1 - w) V_m + w V_emp: where a descent reverses
the flow through the disc (-v_0 < V_d < 0, the turbulent-wake state of a vertical autorotation) V_m =
(V_xy^2 + V_d (V_d + v_0)) / V_T is negative, which would make those states grow without bound (a Bo105 held
at a 20 m/s vertical descent: v_1c from 0 to -470 m/s in four revolutions) instead of relaxing; the dynamic
inflow's mass-flow parameter is where the vortex-ring state enters it (Johnson, NASA TP-2005-213477).

:func:`rotor_wash` is the velocity a rotor's wake adds at the fuselage or a surface: a fraction of v_0 along
the shaft, only while the skewed wake cylinder reaches the point (below); and at another rotor's disc (the lower
rotor of a coaxial, the rear rotor of a tandem), times the share of that disc the wake covers, a flow through
it like a climb (:func:`rotortrim.model.rotor.rotor_loads`). For a coaxial in hover, momentum theory with the
lower rotor in the upper rotor's contracted wake gives an induced power 1.281 times two isolated rotors' at equal
thrusts (Leishman, Principles of Helicopter Aerodynamics, 2nd ed.; Harrington 1951, NACA TN 2318); one uniform
inflow per rotor reproduces it with the factor f = 0.921 (docs/aircraft.md, rotor-rotor interference).
:func:`rotortrim.model.momentum.glauert_inflow` (Python, in a module without kernels) solves the uniform
balance itself, for the starting inflow of a run.
"""

import math

from rotortrim._jit import njit
from rotortrim.model.angles import atan2_fast
from rotortrim.model.layout import (
    PH_MAXC,
    PH_MAXS,
    PH_NPOLY,
    R_AREA,
    R_C,
    R_KAPPA,
    R_NB,
    R_NI,
    R_PHGC,
    R_PHGS,
    R_PHK,
    R_PHM,
    R_PHN0,
    R_PHNC,
    R_PHNS,
    R_PHP,
    R_PHR,
    R_POS,
    R_RADIUS,
    R_SOFF,
    S_R,
)
from rotortrim.model.vec import add, cross, mat_t_vec

_K_SKEW = 15.0 * math.pi / 64.0
# Leishman (2006) sec. 2.14: the empirical axial-descent induced-velocity fit (module docstring)
_VRS_K1 = -1.125
_VRS_K2 = -1.372
_VRS_K3 = -1.718
_VRS_K4 = -0.655
# descent rate -x at which the curve takes over fully from momentum theory (C1 blend from hover, docstring)
_VRS_FULL = 1.0
# the vortex-wake table's grid (rotortrim.model.wake: chi every 5 deg to 90, the wind's azimuth every 10 deg)
_WK_NCHI = 19
_WK_NAZ = 37
_WK_DCHI = math.radians(5.0)
_WK_DAZ = math.radians(10.0)
_M0 = 8.0 / (3.0 * math.pi)
_M1 = 16.0 / (45.0 * math.pi)
# Half-width of the wake edge as a fraction of R (smooth switch, see rotor_wash). A surface or the fuselage is
# washed at one point but spans 0.2-0.4 R (bell206's fin 1.2 m, stabiliser 2 m, R = 5.08 m), and the wake's
# edge is a shear layer that thickens downstream: 0.3 R covers that extent. Measured: with 0.1 R the wash
# switched over so short a range of attitude that bell206's zero-guess trim failed at 26 m/s (max iterations,
# norm 0.24) and took 7 iterations at 25 m/s; with 0.3 R every speed 0..65 m/s converges in at most 6.
WASH_EDGE = 0.3


@njit(cache=True, inline="always")
def disc_flow(vs, v0):
    """(V_xy, V_d, V_T, V_m) [m/s] of the module docstring from the hub velocity ``vs`` (shaft frame) and the
    mean induced velocity ``v0``."""
    vxy = math.sqrt(vs[0] * vs[0] + vs[1] * vs[1])
    vd = v0 - vs[2]
    vt = math.sqrt(vxy * vxy + vd * vd)
    vm = (vxy * vxy + vd * (vd + v0)) / vt if vt > 1e-9 else 0.0
    return vxy, vd, vt, vm


@njit(cache=True, inline="always")
def wake_skew(vxy, vd):
    """Wake skew angle chi [rad] from the shaft axis: atan2(V_xy, V_d) (90 deg and beyond in the windmill
    state, where the wake no longer leaves below the disc)."""
    return atan2_fast(vxy, vd)  # within 3 ulp of math.atan2 (model/angles.py)


@njit(cache=True, inline="always")
def vortex_ring_blend(vxy, vc, thrust, rho, area, kappa):
    """(w, V_emp): the weight w [-] of Leishman's empirical curve in the vortex-ring and turbulent-wake
    states of a near-axial descent (0 outside them) and the mass-flow velocity V_emp [m/s] that makes the
    momentum balance's steady solution that curve (module docstring). ``vxy`` in-plane speed, ``vc`` climb
    speed along the shaft [m/s], ``thrust`` [N], ``rho`` [kg/m^3], ``area`` [m^2], ``kappa`` the
    induced-power factor [-]."""
    if thrust <= 0.0 or not vc < 0.0:
        return 0.0, 0.0
    vh = math.sqrt(thrust / (2.0 * rho * area))
    x = vc / vh
    e = vxy / vh
    if x <= -2.0 or e >= 1.0:
        return 0.0, 0.0
    s = -x / _VRS_FULL
    w = (1.0 - e * e) * (1.0 - e * e) * (1.0 if s >= 1.0 else s * s * (3.0 - 2.0 * s))
    f = kappa + x * (_VRS_K1 + x * (_VRS_K2 + x * (_VRS_K3 + x * _VRS_K4)))
    return w, kappa * vh / f


@njit(cache=True, inline="always")
def vortex_ring_mass_flow(vt, vxy, vc, thrust, rho, area, kappa):
    """The mass-flow velocity [m/s] of the momentum balance: ``vt`` (momentum theory's V_T), or, in the
    vortex-ring and turbulent-wake states of a near-axial descent, its blend (1 - w) V_T + w V_emp with the
    velocity that makes the balance's steady solution Leishman's empirical curve (:func:`vortex_ring_blend`,
    same arguments)."""
    w, v_emp = vortex_ring_blend(vxy, vc, thrust, rho, area, kappa)
    if w == 0.0:
        return vt
    return (1.0 - w) * vt + w * v_emp


@njit(cache=True, inline="always")
def inflow_rates(rpi, x, soff, thrust, m_aero, vs, rho, dirn, xdot):
    """Write dv/dt [m/s^2] of rotor ``rpi``'s inflow states (``x[soff:soff + R_NI]``) into ``xdot``.

    ``thrust`` [N] along -z_s, ``m_aero`` the aerodynamic hub moment [N m] (shaft frame), ``vs`` the hub
    velocity (shaft frame) [m/s]. Returns (v_1s, v_1c, chi).
    """
    area = rpi[R_AREA]
    radius = rpi[R_RADIUS]
    v0 = x[soff]
    if rpi[R_NI] < 1.5:
        # uniform: Glauert with kappa (module docstring)
        kappa = rpi[R_KAPPA]
        vmom = v0 / kappa
        vd = vmom - vs[2]
        vt = math.sqrt(vs[0] * vs[0] + vs[1] * vs[1] + vd * vd)
        vt = vortex_ring_mass_flow(vt, math.sqrt(vs[0] * vs[0] + vs[1] * vs[1]), -vs[2], thrust, rho, area, kappa)
        xdot[soff] = (thrust / (rho * area) - 2.0 * vt * vmom) / (_M0 * radius)
        return 0.0, 0.0, wake_skew(math.sqrt(vs[0] * vs[0] + vs[1] * vs[1]), v0 - vs[2])
    v1s = x[soff + 1]
    v1c = x[soff + 2]
    # induced-power factor (module docstring): the wake's mass flow, skew and L act on the momentum part v0/kappa
    kappa = rpi[R_KAPPA]
    v0 = v0 / kappa
    vxy, vd, vt, vm = disc_flow(vs, v0)
    chi = wake_skew(vxy, vd)
    # wind axes: downwind azimuth psi_w (cos psi_w = vs_x / V_xy, sin psi_w = -dir vs_y / V_xy)
    if vxy > 1e-9:
        cw = vs[0] / vxy
        sw = -dirn * vs[1] / vxy
    else:
        cw = 1.0
        sw = 0.0
    # disc loading harmonics from the aerodynamic hub moment: sum dT r sin psi = -dir M_x, sum dT r cos psi = -M_y
    fs = -dirn * m_aero[0] / (rho * area * radius)
    fc = -m_aero[1] / (rho * area * radius)
    f0 = thrust / (rho * area)
    fcw = fc * cw + fs * sw
    fsw = -fc * sw + fs * cw
    vcw = v1c * cw + v1s * sw
    vsw = -v1c * sw + v1s * cw
    # L of the module docstring with cos chi = |V_d|/V_T, tan(chi/2) = V_xy/(V_T + |V_d|) (a flow reversed
    # through the disc, outside the model's validity, is treated as its mirror image so that L stays regular)
    vdp = abs(vd)
    den = vt + vdp
    k = _K_SKEW * vxy / den if den > 1e-9 else 0.0
    c2 = 4.0 * vdp / den if den > 1e-9 else 2.0  # 4 cos chi / (1 + cos chi)
    ls = 4.0 * vt / den if den > 1e-9 else 2.0  # 4 / (1 + cos chi)
    det = 0.5 * c2 + k * k
    li0 = (c2 * v0 + k * vcw) / det  # (L^-1 v)_0
    lic = (-k * v0 + 0.5 * vcw) / det  # (L^-1 v)_c'
    lis = vsw / ls  # (L^-1 v)_s'
    w, v_emp = vortex_ring_blend(vxy, -vs[2], thrust, rho, area, kappa)
    if w != 0.0:
        # the harmonics' mass flow V_m blended as V_T is: where the flow reverses through the disc in a descent
        # (-v_0 < V_d < 0) V_m = V_d (V_d + v_0) / V_T < 0 would undamp them (module docstring)
        vt = (1.0 - w) * vt + w * v_emp
        vm = (1.0 - w) * vm + w * v_emp
    d0 = (f0 - vt * li0) / (_M0 * radius)
    dcw = (fcw - vm * lic) / (_M1 * radius)
    dsw = (fsw - vm * lis) / (_M1 * radius)
    xdot[soff] = d0
    xdot[soff + 1] = dcw * sw + dsw * cw
    xdot[soff + 2] = dcw * cw - dsw * sw
    return v1s, v1c, chi


@njit(cache=True, inline="always")
def prandtl_tip_loss(rpi, st_i0, x, soff, vs, om, tl):
    """Prandtl's tip-loss factor F [-] of every station of rotor ``rpi`` into ``tl`` (module docstring);
    ``st_i0`` the station rows of its blade 0, ``om`` the rotor speed [rad/s]."""
    n_st = tl.shape[0]
    radius = rpi[R_RADIUS]
    lam = abs(x[soff] - vs[2]) / (om * radius) if om > 0.0 else 1.0
    if lam < 1e-4:
        lam = 1e-4
    half_nb = 0.5 * rpi[R_NB]
    for j in range(n_st):
        rr = st_i0[j, S_R] / radius
        f = half_nb * (1.0 - rr) / lam
        tl[j] = (2.0 / math.pi) * math.acos(math.exp(-f)) if f > 0.0 else 0.0


@njit(cache=True, inline="always")
def disc_overlap(a, b, d):
    """Fraction (dimensionless) of a disc of radius ``b`` covered by a circle of radius ``a`` whose centre is
    ``d`` away (the lens area of two circles, divided by pi b^2; all lengths in the same unit)."""
    if d >= a + b:
        return 0.0
    if d <= abs(a - b):
        m = min(a, b)
        return m * m / (b * b)
    c1 = min(max((d * d + a * a - b * b) / (2.0 * d * a), -1.0), 1.0)
    c2 = min(max((d * d + b * b - a * a) / (2.0 * d * b), -1.0), 1.0)
    k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b)
    lens = a * a * math.acos(c1) + b * b * math.acos(c2) - 0.5 * math.sqrt(max(k, 0.0))
    return lens / (math.pi * b * b)


@njit(cache=True, inline="always")
def vortex_wash(tab, woff, chi, vs):
    """k [-]: the normal velocity per unit v_0 of the vortex-wake table at ``tab[woff:]`` (:mod:`rotortrim.model.wake`),
    against the skew ``chi`` [rad] and the direction the air leaves in the shaft plane (-``vs``'s in-plane
    part, ``vs`` the hub velocity in the shaft frame [m/s]), bilinear between its nodes. No allocation."""
    ci = chi / _WK_DCHI
    if ci >= _WK_NCHI - 1.0:
        ci = _WK_NCHI - 1.0 - 1e-12
    i = int(ci)
    fi = ci - i
    vxy = math.sqrt(vs[0] * vs[0] + vs[1] * vs[1])
    az = atan2_fast(-vs[1], -vs[0]) if vxy > 1e-9 else 0.0
    if az < 0.0:
        az += 2.0 * math.pi
    aj = az / _WK_DAZ
    if aj >= _WK_NAZ - 1.0:
        aj = _WK_NAZ - 1.0 - 1e-12
    j = int(aj)
    fj = aj - j
    b = woff + i * _WK_NAZ + j
    return ((1.0 - fi) * ((1.0 - fj) * tab[b] + fj * tab[b + 1])
            + fi * ((1.0 - fj) * tab[b + _WK_NAZ] + fj * tab[b + _WK_NAZ + 1]))


@njit(cache=True, inline="always")
def rotor_wash(x, rp, irotor, factor, r_p, vb, wb, r_disc, tab, woff):
    """Air velocity [m/s, body axes] that rotor ``irotor``'s wake adds at the point ``r_p`` (from the CG, body
    axes): ``factor`` times its mean induced velocity v_0 along its shaft, while the skewed wake reaches the
    point (``r_disc`` = 0) or, for another rotor's disc of radius ``r_disc`` [m] centred at ``r_p``, times
    the fraction of that disc the wake covers.

    The wake is a cylinder of the rotor's radius leaving the disc along the flow through it: at a depth d
    below the disc its axis has moved downstream by d V_xy / V_d (d tan chi). The point is washed in full when
    its in-plane distance from that axis is below (1 - WASH_EDGE) R, not at all beyond (1 + WASH_EDGE) R
    (a smooth step between: a shear layer of that width, and a wash that stays differentiable for the
    Newton iteration); above the disc (d <= 0) or with no flow through the disc (V_d <= 0) there is none.
    A disc (a rotor in another rotor's wake: coaxial, tandem) is washed by the overlap of the wake's cross
    section with it, in the washing rotor's shaft plane (:func:`disc_overlap`, continuous in the distance).

    With ``woff`` >= 0 (``wash_model = "vortex"``) the wash is instead ``factor`` times the normal velocity
    (along the shaft) that the rotor's skewed, contracting vortex wake induces at the point, inside the wake
    and out, read from the table at ``tab[woff:]`` (:mod:`rotortrim.model.wake`, :func:`vortex_wash`); for a disc,
    at its centre. No wash where the flow does not leave below the disc (V_d <= 0), as for the cylinder.
    """
    if irotor < 0 or factor == 0.0:
        return (0.0, 0.0, 0.0)
    c = rp[irotor]
    v0 = x[int(c[R_SOFF])]
    r_h = (c[R_POS], c[R_POS + 1], c[R_POS + 2])
    vs = mat_t_vec(c, R_C, add(vb, cross(wb, r_h)))
    vd = v0 - vs[2]
    p = mat_t_vec(c, R_C, (r_p[0] - r_h[0], r_p[1] - r_h[1], r_p[2] - r_h[2]))
    if woff >= 0:
        if vd <= 1e-6:
            return (0.0, 0.0, 0.0)
        chi = wake_skew(math.sqrt(vs[0] * vs[0] + vs[1] * vs[1]), vd)
        vi = factor * v0 * vortex_wash(tab, woff, chi, vs)
        return (vi * c[R_C + 2], vi * c[R_C + 5], vi * c[R_C + 8])
    depth = p[2]
    if depth <= 0.0 or vd <= 1e-6:
        return (0.0, 0.0, 0.0)
    # the air moves in-plane along -vs_xy: the wake axis at this depth
    ax = -depth * vs[0] / vd
    ay = -depth * vs[1] / vd
    if r_disc > 0.0:
        vi = factor * v0 * disc_overlap(c[R_RADIUS], r_disc, math.sqrt((p[0] - ax) ** 2 + (p[1] - ay) ** 2))
        return (vi * c[R_C + 2], vi * c[R_C + 5], vi * c[R_C + 8])
    dist = math.sqrt((p[0] - ax) ** 2 + (p[1] - ay) ** 2) / c[R_RADIUS]
    t = (1.0 + WASH_EDGE - dist) / (2.0 * WASH_EDGE)
    if t <= 0.0:
        return (0.0, 0.0, 0.0)
    g = 1.0 if t >= 1.0 else t * t * (3.0 - 2.0 * t)
    vi = g * factor * v0
    return (vi * c[R_C + 2], vi * c[R_C + 5], vi * c[R_C + 8])  # v_0 along z_s, in body axes: C_bs[:, 2]


# ------------------------------------------------------------------------------ Peters-He finite-state inflow
# (inflow = "peters_he"; the closed forms and their sources in rotortrim.model.peters_he, the kernel's form in
# docs/model.md "Peters-He finite-state inflow"). States of a rotor, from R_SOFF: z_0 = sqrt(3) alpha_1^0 [m/s]
# (the velocity of the uniform mode, phi_1^0 = sqrt(3)), the other cosine states alpha_j^r [m/s], then the sine
# states beta_j^r [m/s], in wind axes (azimuth from the downwind direction in the sense of rotation).
_SQRT3 = math.sqrt(3.0)
_SQRT7_5 = math.sqrt(7.5)
# Largest wake skew the L matrices are built at: the diagonal blocks 1 -+ X^(2r) of L vanish at chi = 90 deg
# (X = tan(chi/2) = 1), where L is singular; beyond 89 deg the skew is held at 89 deg (X = 0.9827).
PH_X_MAX = math.tan(0.5 * math.radians(89.0))


@njit(cache=True, inline="always")
def peters_he_wind_axes(vs, dirn):
    """(cos psi_w, sin psi_w): the downwind azimuth of the in-plane flow (as Pitt-Peters', :func:`inflow_rates`)
    from the hub velocity ``vs`` [m/s, shaft frame] and the rotation ``dirn`` (+-1); (1, 0) without one."""
    vxy = math.sqrt(vs[0] * vs[0] + vs[1] * vs[1])
    if vxy > 1e-9:
        return vs[0] / vxy, -dirn * vs[1] / vxy
    return 1.0, 0.0


@njit(cache=True, inline="always")
def peters_he_blade_terms(rpi, x, soff, c1, s1, trig, poly):
    """For a blade at wind-axis azimuth psi' (``c1`` = cos psi', ``s1`` = sin psi'): cos(r psi') and sin(r psi')
    of r = 0..M into ``trig`` (cosines, then sines from PH_NPOLY), and the coefficients [m/s] of the polynomial
    in r/R of the induced velocity along +z_s beyond the uniform mode, sum over the states but z_0 of
    phi_j^r(r/R) (alpha_j^r cos(r psi') + beta_j^r sin(r psi')), into ``poly`` (PH_NPOLY floats)."""
    m = int(rpi[R_PHM])
    nc = int(rpi[R_PHNC])
    n0 = int(rpi[R_PHN0])
    trig[0] = 1.0
    trig[PH_NPOLY] = 0.0
    for r in range(1, m + 1):
        trig[r] = trig[r - 1] * c1 - trig[PH_NPOLY + r - 1] * s1
        trig[PH_NPOLY + r] = trig[PH_NPOLY + r - 1] * c1 + trig[r - 1] * s1
    for q in range(PH_NPOLY):
        poly[q] = 0.0
    for a in range(1, nc):
        r = int(rpi[R_PHR + a])
        coef = x[soff + a] * trig[r]
        if r > 0:
            coef += x[soff + nc + a - n0] * trig[PH_NPOLY + r]
        for q in range(PH_NPOLY):
            poly[q] += coef * rpi[R_PHP + a * PH_NPOLY + q]


@njit(cache=True, inline="always")
def peters_he_project(rpi, weight, trig, moments, tau):
    """Add one blade's loads to the forcing ``tau`` [N] (cosine states, then sine states): ``moments`` [N] the
    sums over its stations of the load along the thrust times (r/R)^q, q = 0..M; tau_j^rc += weight f_r
    cos(r psi') sum_q c_jq moments_q with f_0 = 1/(2 pi), f_r = 1/pi (Peters & He; ``trig`` from
    :func:`peters_he_blade_terms`, ``weight`` the quasi-steady disc's blades per sample, 1 otherwise)."""
    nc = int(rpi[R_PHNC])
    n0 = int(rpi[R_PHN0])
    for a in range(nc):
        r = int(rpi[R_PHR + a])
        p = 0.0
        for q in range(PH_NPOLY):
            p += rpi[R_PHP + a * PH_NPOLY + q] * moments[q]
        f = weight * p / (2.0 * math.pi if r == 0 else math.pi)
        tau[a] += f * trig[r]
        if r > 0:
            tau[nc + a - n0] += f * trig[PH_NPOLY + r]


@njit(cache=True, inline="always")
def _ph_solve(a, b, n):
    """Solve the n x n system a (row-major, stride n) y = b in place (y in ``b``; ``a`` destroyed) by Gaussian
    elimination with partial pivoting. No allocation."""
    for k in range(n):
        p = k
        big = abs(a[k * n + k])
        for i in range(k + 1, n):
            if abs(a[i * n + k]) > big:
                big = abs(a[i * n + k])
                p = i
        if p != k:
            for jj in range(n):
                t = a[k * n + jj]
                a[k * n + jj] = a[p * n + jj]
                a[p * n + jj] = t
            t = b[k]
            b[k] = b[p]
            b[p] = t
        piv = a[k * n + k]
        for i in range(k + 1, n):
            f = a[i * n + k] / piv
            if f != 0.0:
                for jj in range(k, n):
                    a[i * n + jj] -= f * a[k * n + jj]
                b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for jj in range(k + 1, n):
            s -= a[k * n + jj] * b[jj]
        b[k] = s / a[k * n + k]


@njit(cache=True, inline="always")
def _ph_l_inverse(rpi, xlm, x, soff, first, n, sine, kappa, lm, vec):
    """(L^c)^-1 alpha' (``sine`` False; alpha' the cosine states with alpha_1^0 = z_0 / (sqrt(3) kappa)) or
    (L^s)^-1 beta (``sine`` True) into ``vec`` at the skew X = ``xlm`` (docs/model.md), ``lm`` scratch for L."""
    n0 = int(rpi[R_PHN0])
    for a in range(n):
        ia = a + n0 if sine else a
        r = int(rpi[R_PHR + ia])
        for b in range(n):
            ib = b + n0 if sine else b
            m = int(rpi[R_PHR + ib])
            if sine:
                f = xlm ** abs(m - r) - (-1.0) ** min(r, m) * xlm ** (m + r)
                g = rpi[R_PHGS + a * PH_MAXS + b]
            elif r == 0:
                f = xlm**m
                g = rpi[R_PHGC + a * PH_MAXC + b]
            else:
                f = xlm ** abs(m - r) + (-1.0) ** min(r, m) * xlm ** (m + r)
                g = rpi[R_PHGC + a * PH_MAXC + b]
            lm[a * n + b] = f * g
        vec[a] = x[soff + first + a]
    if not sine:
        vec[0] = x[soff] / (_SQRT3 * kappa)
    _ph_solve(lm, vec, n)


@njit(cache=True, inline="always")
def peters_he_rates(rpi, x, soff, thrust, tau, vs, rho, dirn, scratch, xdot):
    """Write the derivatives [m/s^2] of rotor ``rpi``'s Peters-He states (``x[soff:soff + R_NI]``) into ``xdot``
    from the forcing ``tau`` [N] (:func:`peters_he_project`, cosine then sine states), the thrust [N] (for the
    vortex-ring blend), the hub velocity ``vs`` [m/s, shaft frame] and the density ``rho`` [kg/m^3]:

        K_j^r R d(alpha_j^r)/dt = tau_j^r / (2 rho R^2) - V_j^r (L^-1 alpha)_j^r   (and beta with L^s)

    with V = V_T for (r, j) = (0, 1) and V_m otherwise, from the momentum part v_0 / kappa of z_0 (as Pitt-Peters':
    :func:`disc_flow`, the vortex-ring blend), and L at X = tan(chi/2) (at most PH_X_MAX). ``scratch``: at least
    PH_MAXC * PH_MAXC + PH_MAXC floats. Returns (v_1s, v_1c, chi): the first-harmonic (r, j) = (1, 2) mode's
    velocity at the tip, sqrt(7.5) (alpha_2^1, beta_2^1), in the shaft frame [m/s], and the skew [rad]."""
    area = rpi[R_AREA]
    radius = rpi[R_RADIUS]
    kappa = rpi[R_KAPPA]
    nc = int(rpi[R_PHNC])
    ns = int(rpi[R_PHNS])
    n0 = int(rpi[R_PHN0])
    v0 = x[soff] / kappa
    vxy, vd, vt, vm = disc_flow(vs, v0)
    chi = wake_skew(vxy, vd)
    vdp = abs(vd)
    den = vt + vdp
    xlm = vxy / den if den > 1e-9 else 0.0
    if xlm > PH_X_MAX:
        xlm = PH_X_MAX
    w, v_emp = vortex_ring_blend(vxy, -vs[2], thrust, rho, area, kappa)
    if w != 0.0:
        vt = (1.0 - w) * vt + w * v_emp
        vm = (1.0 - w) * vm + w * v_emp
    cw, sw = peters_he_wind_axes(vs, dirn)
    lm = scratch[: PH_MAXC * PH_MAXC]
    vec = scratch[PH_MAXC * PH_MAXC : PH_MAXC * PH_MAXC + PH_MAXC]
    q = 0.5 / (rho * radius * radius)
    _ph_l_inverse(rpi, xlm, x, soff, 0, nc, False, kappa, lm, vec)
    for a in range(nc):
        v = vt if a == 0 else vm
        d = (q * tau[a] - v * vec[a]) / (rpi[R_PHK + a] * radius)
        xdot[soff + a] = _SQRT3 * d if a == 0 else d
    if ns > 0:
        _ph_l_inverse(rpi, xlm, x, soff, nc, ns, True, kappa, lm, vec)
        for b in range(ns):
            xdot[soff + nc + b] = (q * tau[nc + b] - vm * vec[b]) / (rpi[R_PHK + n0 + b] * radius)
    vcw = _SQRT7_5 * x[soff + n0]
    vsw = _SQRT7_5 * x[soff + nc]
    return vcw * sw + vsw * cw, vcw * cw - vsw * sw, chi
