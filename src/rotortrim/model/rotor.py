"""Generic rotor: blade-element loads, rigid-blade flap dynamics, uniform inflow (compiled kernel).

One kernel serves every rotor: any orientation (shaft frame from the packed C_bs), either rotation sense,
any blade count, per-blade properties, teetering / articulated / hingeless hubs (one flap mechanism:
blade k flaps as precone + sign_k q[dof_k]), and two time treatments:

* ``dynamic``: blades at their true azimuth, flap degrees of freedom integrated in time;
* ``quasi_steady``: disc average over ``azimuth_points`` blade positions with rigid coned blades, for
  high-rpm rotors that the main-rotor time step would alias (tail rotors, propellers).

Shaft frame (s): z_s along the shaft pointing away from the thrust, x_s forward before tilt. Blade azimuth
psi is measured from the aft direction (-x_s) in the sense of rotation; ``dir`` = +1 for counter-clockwise
seen from the thrust side. Unit vectors of a blade at azimuth psi with flap beta (up = toward the thrust):

    e_r = (-cos psi, dir sin psi, 0)        radial, in the shaft plane
    e_t = ( sin psi, dir cos psi, 0)        direction of blade motion
    e_h = (0, 0, -1)                        toward the thrust
    u   = cos(beta) e_r + sin(beta) e_h     along the flapped blade
    w   = -sin(beta) e_r + cos(beta) e_h    normal to the blade, "up"
    h   = u x w = -dir e_t                  flap hinge axis (positive rotation raises the blade)

A blade point at distance s outboard of the hinge (offset e) is at rho = e e_r + s u. Blade-element forces
per unit span, from the section lift L and drag D in the (e_t, w) plane with U_T = -U.e_t and U_P = -U.w:

    F_t = (-L U_P - D U_T)/|U|,   F_n = (L U_T - D U_P)/|U|        (any quadrant: reverse flow included)

Inertial loads follow from the exact rigid-blade kinematics in a shaft frame rotating with the body rates
omega and accelerating with the body (angular acceleration alpha = omega', hub acceleration
a_hub = V' + omega x V + alpha x r_h + omega x (omega x r_h), r_h the hub's position from the CG):
a(s) = a0 + s a1 with a0 = -e Om^2 e_r + 2 omega x (e Om e_t) + omega x (omega x e e_r) + alpha x e e_r + a_hub
and a1 = beta'' w - beta'^2 u - 2 Om beta' sin(beta) e_t - Om^2 cos(beta) e_r + 2 omega x V1
+ omega x (omega x u) + alpha x u, V1 = beta' w + Om cos(beta) e_t. The body accelerations V' and alpha
are given (the loop they close is solved in :func:`rotortrim.model.aircraft.aircraft_rhs`),
zero in hold mode (the body does not accelerate there). Integrating over the blade with M (mass), S (first moment) and I (second
moment) about the hinge gives the flap equation, about h,

    I beta'' = M_aero,h - [S u x (a0 - g) + I u x a1_rest] . h - K (beta - beta_p),    M_aero,h = sum s F_n

(a1_rest: a1 without beta'' w; F_t and the section pitching moment have no moment about h)
With omega = 0 this is I beta'' + Om^2 sin(beta) (I cos(beta) + e S) + K (beta - beta_p) = M_aero,h, the
classical rigid-blade equation (Johnson, Helicopter Theory, ch. 9). The hub loads are
F_in = -(M a0 + S a1), M_in = -(e M e_r x a0 + e S e_r x a1 + S u x a0 + I u x a1) about the hub centre.
Gravity and the transport terms (a_hub, omega x (omega x .)) act on the blades in the flap equation only:
the rigid body's total mass and inertia already carry the blades along with the body, so the hub loads
take only the relative and Coriolis parts of the acceleration, plus the part of the transport and gravity
loads that a constant inertia cannot carry: their departure from their mean over azimuth
(:func:`azimuth_varying_transport_loads`; zero for three or more equally spaced blades, the 2/rev inertia
of a two-bladed rotor).

Undersling (teetering hubs; Johnson, Helicopter Theory; Bramwell, Helicopter Dynamics, on teetering rotors): the
blades' plane hangs a distance d below the teeter pin, so a blade point is at rho = c + s u with the root
c = e e_r - d w (e = 0 on a teetering hub). The blade turns with Omega_b = Om dir e_h + beta' h, so
u' = beta' w + Om cos(beta) e_t and w' = -beta' u - Om sin(beta) e_t, and with Om constant

    w'' = -beta'' u - beta'^2 w - 2 Om beta' cos(beta) e_t + Om^2 sin(beta) e_r.

The root's acceleration a0 gains the relative part -d (w''_rest + 2 omega x w') (w''_rest: w'' without
-beta'' u) and the transport part -d (omega x (omega x w) + alpha x w), and beta'' (s w + d u) replaces
beta'' s w. About the pin, (s u - d w) x (s w + d u) = (s^2 + d^2) h: the flap inertia is I + M d^2; the
moment of the remaining accelerations gains -d (M w x A0 + S w x A1) . h = d (M A0 + S A1) . u
(A0 = a0 + t0 - g and A1 = a1 + t1 of the flap equation above; the centrifugal pull along the blade acts
below the pin and raises it), so

    (I + M d^2) beta'' = M_aero,h - [S u x A0 + I u x A1] . h - d (M A0 + S A1) . u - K (beta - beta_p).

In hover with e = 0 the centrifugal part is -Om^2 [(I - M d^2) sin(beta) cos(beta) - S d cos(2 beta)], minus
the slope of the centrifugal potential -(Om^2/2) int (s cos(beta) + d sin(beta))^2 dm (tested).

The hub loads follow with c for e e_r: F_in = -(M a0 + S a1 + beta'' (S w + M d u)),
M_in = -(M c x a0 + S c x a1 + S u x a0 + I u x a1 + beta'' (c x (S w + M d u) + I h)). The air sees the
root's velocity: U_T gains Om d sin(beta), the body rates add omega x c, the inflow gradient acts at the
radius e + d sin(beta) + s cos(beta); the aerodynamic hub moment gains c x F (d F_t dir u: the drag and
in-plane force acting below the pin), the moment about h stays sum s F_n. With d = (S/M) tan(beta_p) the
teetering pair's centre of mass stays on the pin at any teeter angle q (its first moment about the pin,
2 sin(q) (M d cos(beta_p) - S sin(beta_p)) e_r + 2 cos(q) (S sin(beta_p) - M d cos(beta_p)) e_h, vanishes),
so teeter passes no in-plane inertial force to the hub (tests/test_fidelity.py). d = 0 takes the code path
without these terms, bit for bit the model without undersling.

Lead-lag (rotors with ``lead_lag``; rigid blade with offset flap and lag hinges: Johnson, Helicopter Theory (1980)
ch. 9 and Rotorcraft Aeromechanics (2013) ch. 16; Venkatesan, Fundamentals of Helicopter Dynamics (2014) ch. 6,
isolated lag dynamics; Morduchow & Hinchey, NACA, Dec 1950, offset flapping and lagging hinges): the blade flaps
about its hinge at e, then lags by zeta (positive against the rotation) about the blade normal w at the lag
hinge c = e e_r + d u, d = e_z - e. A point s outboard of the lag hinge is at c + s b with

    b  = cos(zeta) u - sin(zeta) e_t   (along the lagged blade),   t_z = sin(zeta) u + cos(zeta) e_t   (b x t_z = dir w)

and, Om constant, b' = A t_z + B w, t_z' = -A b + C w, w' = -B b - C t_z with A = Om cos(beta) - zeta',
B = cos(zeta) beta' - Om sin(zeta) sin(beta), C = sin(zeta) beta' + Om cos(zeta) sin(beta), so

    b'' = -(A^2 + B^2) b + (A' - B C) t_z + (B' + A C) w,
    c'' = -e Om^2 e_r + d (beta'' w - beta'^2 u - 2 Om beta' sin(beta) e_t - Om^2 cos(beta) e_r).

The relative acceleration a0 + s a1 (with 2 omega x (c' + s b'), Coriolis of the body rates) and the transport
part t0 + s t1 (omega x (omega x .) + alpha x . of c and b, and the hub's acceleration) are those of the flap-only
blade with c for e e_r and b for u. Virtual work with dr/dbeta = (d + s cos(zeta)) w and dr/dzeta = -s t_z gives a
diagonal mass matrix (w . t_z = 0):

    [d^2 M + 2 d cos(zeta) S_z + cos(zeta)^2 I_z] beta'' = d sum F_n + cos(zeta) sum s F_n
        - d w . (M A0 + S_z A1) - cos(zeta) w . (S_z A0 + I_z A1) - K (beta - beta_p) + M_stop,
    I_z zeta'' = -sum s F_t + t_z . (S_z A0 + I_z A1) - K_z zeta - C_z zeta',

A0 = a0 + t0 - g and A1 = a1 + t1 without the beta'', zeta'' terms, S_z = S - d M and I_z = I - 2 d S + d^2 M the
blade's moments about the lag hinge (its mass outboard of it), F_t along t_z and F_n along w the blade-element
forces of the lagged blade (U_T = -U . t_z, U_P = -U . w). The Coriolis couplings are in A1: the lag equation's
t_z . a1 carries -Om sin(beta) beta' - B C (2 Om beta beta' for small angles), the flap equation's w . a1 carries
-Om cos(zeta) zeta' sin(beta) + A C. In hover with beta = 0, zeta' = 0 the lag equation is
I_z zeta'' + Om^2 e_z S_z sin(zeta) + K_z zeta + C_z zeta' = -sum s F_t: the rotating lag frequency
nu_z^2 = e_z S_z / I_z + K_z / (I_z Om^2) (3 e / (2 (R - e)) for a uniform articulated blade with coincident
hinges), the damping ratio C_z / (2 I_z nu_z Om), the steady lag under the drag's moment (tests/test_lead_lag.py).
The hub loads are the aerodynamic ones plus -(M a0 + S_z a1) and its moment (:func:`blade_relative_momentum_rate`
with c and b) and the beta'', zeta'' shares; the azimuth-varying transport loads stay those of the unlagged blade
(zero for three or more blades). Stations between the flap and the lag hinge are taken on the lagged blade's
line (none with coincident hinges). A rotor without ``lead_lag`` runs the flap-only code above, bit for bit.

Inflow (:mod:`rotortrim.model.inflow`): one uniform induced velocity v_i along +z_s, Glauert's momentum
balance with a first-order lag whose apparent mass is that of Pitt & Peters' uniform mode (8/3 rho R^3):

    (8/3) rho R^3 dv_i/dt = T - 2 rho A v_i sqrt(V_xy^2 + (V_c + v_i)^2),    T = -z_s . F_aero

Controls: the pilot controls u reach the rotor through its mixing, (collective, lateral cyclic, longitudinal
cyclic) = offset + M u (``R_MIX0``, ``R_MIXN``, ``R_MIXT``: M's nonzero terms; identity rows for a conventional swashplate, differential
collective and cyclic for coaxial and tandem rotors), then the swashplate (:func:`swashplate`).

:func:`rotor_loads` runs the numbered steps below in this order: 1. kinematics (hub motion in the shaft
frame, another rotor's wash included; each blade's azimuth, flap and unit vectors), 2. blade pitch, 3. section aerodynamics (blade-element
sums), 4. inertial loads, 5. flap equation, 6. thrust and inflow, 7. hub loads on the body; a lagging blade takes
steps 3-5 in :func:`lag_blade`.
"""

import math

from rotortrim._jit import njit
from rotortrim.model.airfoil_lookup import airfoil_coefficients
from rotortrim.model.angles import NEAR, atan2_fast, atan_ratio, cos_sin_near, cos_sin_reduced
from rotortrim.model.inflow import (
    inflow_rates,
    peters_he_blade_terms,
    peters_he_project,
    peters_he_rates,
    peters_he_wind_axes,
    prandtl_tip_loss,
    rotor_wash,
)
from rotortrim.model.layout import (
    B_CZ,
    B_DOF,
    B_I,
    B_K,
    B_KSTOP,
    B_KZ,
    B_M,
    B_PITCH0,
    B_PRECONE,
    B_S,
    B_SIGN,
    B_STOPDN,
    B_STOPUP,
    B_Z0,
    D_OMEGA,
    N_U,
    N_W_COUPLING,
    PH_MAXC,
    PH_MAXS,
    PH_NPOLY,
    R_C,
    R_DIR,
    R_DRIVE,
    R_E,
    R_EZ,
    R_GEAR,
    R_IWASH,
    R_IWASHK,
    R_KP,
    R_LAG,
    R_MIX0,
    R_MIXN,
    R_MIXT,
    R_NAZ,
    R_NB,
    R_NI,
    R_NIN,
    R_NQ,
    R_NST,
    R_OOFF,
    R_PHASE,
    R_PHM,
    R_POS,
    R_PRANDTL,
    R_QS,
    R_QSF,
    R_QSG,
    R_QSISO,
    R_QSNU2,
    R_QSTAU,
    R_RADIUS,
    R_SOFF,
    R_SWC,
    R_SWS,
    R_TEETER,
    R_USL,
    R_WTAB,
    R_WVORTEX,
    RL_ZETA0,
    RL_ZETA1C,
    RL_ZETA1S,
    RO_BETA0,
    RO_BETA1C,
    RO_BETA1S,
    RO_CHI,
    RO_F,
    RO_M,
    RO_POWER,
    RO_STOP,
    RO_THRUST,
    RO_TORQUE,
    RO_VI,
    RO_VIC,
    RO_VIS,
    S_AF,
    S_CHORD,
    S_DCM,
    S_DR,
    S_R,
    S_TWIST,
    S_WLIFT,
    W_BLADE,
)
from rotortrim.model.vec import add, cross, dot, mat_t_vec, mat_vec, scale, sub

# ---------------------------------------------------------------------------------------------- 1. kinematics


@njit(cache=True, inline="always")
def hub_kinematics(rpi, vb, wb, gb):
    """Hub position (body axes) and, in the shaft frame, the hub velocity, body rates, gravity and the hub's
    transport acceleration omega x V_hub (the body's own acceleration is added in step 4,
    :func:`hub_acceleration`)."""
    r_h = (rpi[R_POS], rpi[R_POS + 1], rpi[R_POS + 2])
    v_hub_b = add(vb, cross(wb, r_h))
    vs = mat_t_vec(rpi, R_C, v_hub_b)
    ws = mat_t_vec(rpi, R_C, wb)
    gs = mat_t_vec(rpi, R_C, gb)
    ahub = mat_t_vec(rpi, R_C, add(cross(wb, vb), cross(wb, cross(wb, r_h))))
    return r_h, vs, ws, gs, ahub


@njit(cache=True, inline="always")
def blade_position(k, n_pos, az0, precone, sign, q, q_dot):
    """Azimuth psi, flap beta and flap rate of blade position ``k`` of ``n_pos``: the blade flaps as
    precone + sign q with the rate sign q' (q = q' = 0 for the rigid coned blades of a quasi-steady disc)."""
    return az0 + 2.0 * math.pi * k / n_pos, precone + sign * q, sign * q_dot


@njit(cache=True, inline="always")
def blade_axes_cs(cp, sp, beta, dirn):
    """cos/sin of psi and beta and the blade's unit vectors e_r, e_t, u, w, h (module docstring), from
    cos(psi) = ``cp`` and sin(psi) = ``sp`` (cos and sin of beta by :func:`rotortrim.model.angles.cos_sin_near`)."""
    cb, sb = cos_sin_near(beta)
    return blade_unit_vectors(cp, sp, cb, sb, dirn)


@njit(cache=True, inline="always")
def blade_unit_vectors(cp, sp, cb, sb, dirn):
    """:func:`blade_axes_cs` from cos/sin of psi (``cp``, ``sp``) and of beta (``cb``, ``sb``)."""
    e_r = (-cp, dirn * sp, 0.0)
    e_t = (sp, dirn * cp, 0.0)
    u = (-cb * cp, dirn * cb * sp, -sb)
    w = (sb * cp, -dirn * sb * sp, -cb)
    h = scale(-dirn, e_t)
    return cp, sp, cb, sb, e_r, e_t, u, w, h


# --------------------------------------------------------------------------------------------- 2. blade pitch


@njit(cache=True, inline="always")
def swashplate(lat, lon, dirn, cg, sg):
    """(A_s, A_c): the cyclic pitch is A_s sin(psi) + A_c cos(psi) = -lon sin(psi + G) - dir lat cos(psi + G)
    for the swashplate phase angle G (cos G = ``cg``, sin G = ``sg``; G > 0 applies the cyclic G earlier in
    azimuth)."""
    return -lon * cg + dirn * lat * sg, -lon * sg - dirn * lat * cg


@njit(cache=True, inline="always")
def blade_pitch(coll, a_s, a_c, pitch0, kp, flap, cp, sp):
    """theta = collective + pitch offset + A_s sin(psi) + A_c cos(psi) - tan(delta_3) (beta - beta_p) at the
    0.75 R twist reference: ``flap`` = beta - precone, ``kp`` = tan(delta_3) (pitch-flap coupling, flap up
    reduces the pitch for delta_3 > 0; Johnson, Helicopter Theory, section 5.9)."""
    return coll + pitch0 + a_s * sp + a_c * cp - kp * flap


# ------------------------------------------------------------------------------------ 3. section aerodynamics


@njit(cache=True, error_model="numpy", fastmath={"contract", "nsz", "arcp"}, inline="always")
def section_loads(ut, up, umag, cl, cd, cm, chord, dr, wlift, dcm, inv_a, half_rho):
    """(F_t, F_n, M_p) of one blade station [N, N, N m]: its tangential and normal force and pitching moment from
    the air velocity's components ``ut``, ``up`` and magnitude ``umag`` [m/s], the section coefficients, the
    ``chord`` and annulus width ``dr`` [m], the lift's tip-loss weight ``wlift``, a trim tab's moment increment
    ``dcm`` (:func:`rotortrim.model.pack.tab_increments`: Prandtl-Glauert up to Mach 0.95), 1 / a [s/m] and
    rho / 2 [kg/m^3]. With q = rho |U|^2 / 2: F_t = q c dr (-w c_l U_P - c_d U_T) / |U|, F_n = q c dr (w c_l U_T -
    c_d U_P) / |U|, M_p = q c^2 dr c_m, written with rho |U| c dr / 2 so that no division remains. Both station
    loops (:func:`blade_element_sums`, :func:`blade_element_sums_ph`) inline it."""
    if dcm != 0.0:
        mach = umag * inv_a
        cm += dcm / math.sqrt(max(1.0 - mach * mach, 0.0975))
    qu = half_rho * umag * chord * dr
    clt = cl * wlift
    return qu * (-clt * up - cd * ut), qu * (clt * ut - cd * up), qu * umag * chord * cm


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", fastmath={"contract", "nsz", "arcp"}, _nrt=False)
def blade_element_sums(
    j0, j1, st_ib, e, theta, a_t, b_t, a_w, b_w, om, cb, beta_dot, rho, a_snd, af_data, af_grid, tl, scr
):
    """Integrate the section loads of stations ``j0 <= j < j1`` of one blade; returns sums of F_t, F_n,
    s F_t, s F_n and the pitching moment.

    ``U.e_t = a_t + s b_t - om (e + s cos(beta))`` and ``U.w = a_w + s (b_w - beta_dot)`` give the air
    velocity at a station s = r - e from the hinge (linear in s, so precomputed per blade). The lift of a
    station is multiplied by its tip-loss weight ``tl[j]`` (the constant factor's lifting fraction, or
    Prandtl's F); a trim tab's moment coefficient increment ``S_DCM`` is added to the section's (its lift is
    in the twist, :func:`rotortrim.model.pack.tab_increments`).

    Three passes over the stations, through the scratch ``scr`` (at least ``7 (j1 - j0)`` floats): the air
    velocities, |U| and the angles of attack of all stations, then all table lookups, then the sums. Each
    station's chain of dependent operations (square root, the inflow angle's division, the table indices,
    the twelve reads, the interpolation) is long and the stations are independent; in one pass the
    processor overlaps little more than one station with the next, in three passes it keeps several in
    flight (docs/performance.md). The arithmetic is that of one pass (to round-off: the compiler may contract
    or take reciprocals differently).
    Compiled on its own (not inlined) so that its fastmath flags apply to this loop only.
    """
    sft = 0.0
    sfn = 0.0
    ssft = 0.0
    ssfn = 0.0
    smp = 0.0
    inv_a = 1.0 / a_snd
    half_rho = 0.5 * rho
    j0 = max(j0, 0)  # known non-negative: the station reads need no negative-index wraparound
    n = j1 - j0
    n_out = 0
    # scr: U_T, U_P, |U|^2, |U|, alpha (then cl) of station j0 + k at 5 k ..., its cd, cm at 5 n + 2 k ...
    for k in range(n):
        j = j0 + k
        # full indices, no row view: a view per station costs a reference-count increment and decrement
        s = st_ib[j, S_R] - e
        ut = om * (e + s * cb) - a_t - s * b_t
        up = -(a_w + s * (b_w - beta_dot))
        u2 = ut * ut + up * up
        scr[5 * k] = ut
        scr[5 * k + 1] = up
        scr[5 * k + 2] = u2
        scr[5 * k + 3] = math.sqrt(u2)
        # the inflow angle's rational approximation for every station, branch-free (atan2_fast's direct domain);
        # the stations outside it are counted and computed again below
        scr[5 * k + 4] = theta + st_ib[j, S_TWIST] - atan_ratio(up, ut)
        outside = (ut < 1e-30) | (ut > 1e30) | (abs(up) > NEAR * ut)
        n_out += outside
    if n_out > 0:
        for k in range(n):
            ut = scr[5 * k]
            up = scr[5 * k + 1]
            if (ut < 1e-30) | (ut > 1e30) | (abs(up) > NEAR * ut):
                scr[5 * k + 4] = theta + st_ib[j0 + k, S_TWIST] - atan2_fast(up, ut)
    for k in range(n):
        cl, cd, cm = airfoil_coefficients(af_data, af_grid, int(st_ib[j0 + k, S_AF]), scr[5 * k + 4],
                                          scr[5 * k + 3] * inv_a)
        scr[5 * k + 4] = cl
        scr[5 * n + 2 * k] = cd
        scr[5 * n + 2 * k + 1] = cm
    for k in range(n):
        j = j0 + k
        u2 = scr[5 * k + 2]
        if u2 < 1e-12:
            continue
        ut = scr[5 * k]
        up = scr[5 * k + 1]
        umag = scr[5 * k + 3]
        cl = scr[5 * k + 4]
        cd = scr[5 * n + 2 * k]
        cm = scr[5 * n + 2 * k + 1]
        s = st_ib[j, S_R] - e
        ft, fn, mp = section_loads(ut, up, umag, cl, cd, cm, st_ib[j, S_CHORD], st_ib[j, S_DR], tl[j], st_ib[j, S_DCM],
                                   inv_a, half_rho)
        sft += ft
        sfn += fn
        ssft += s * ft
        ssfn += s * fn
        smp += mp
    return sft, sfn, ssft, ssfn, smp


# _nrt=False: allocation-free (docs/performance.md)
@njit(cache=True, error_model="numpy", fastmath={"contract", "nsz", "arcp"}, _nrt=False)
def blade_element_sums_ph(
    j0, j1, st_ib, e, theta, a_t, b_t, a_w, b_w, om, cb, beta_dot, rho, a_snd, af_data, af_grid, tl, inv_r, m, poly,
    moments, r0, r1, kn, kt,
):
    """:func:`blade_element_sums` of a rotor with Peters-He inflow (``inflow = "peters_he"``): the induced velocity
    along +z_s beyond the uniform mode (in ``a_w`` with the hub's) at a station of radius r_perp = ``r0`` + s ``r1``,
    v(r_perp / R) with ``poly`` its PH_NPOLY coefficients (:func:`rotortrim.model.inflow.peters_he_blade_terms`),
    is added to the air velocity U; and the stations' loads along the thrust times (r_perp / R)^q for q = 0..``m``
    are added to ``moments`` (the Peters-He forcing, :func:`rotortrim.model.inflow.peters_he_project`).
    ``inv_r`` = 1 / R [1/m]. ``kn`` = k . n and ``kt`` = k . t are the thrust direction k = -z_s's components on
    the section's normal n and tangential direction t (the directions of F_n and F_t; U.t = -U_T, U.n = -U_P):
    U = ... + v z_s = ... - v k gives U_T += kt v, U_P += kn v, and the load along k is kn F_n + kt F_t. A
    flapping blade (n = w, t = e_t in the shaft plane): r0 = e, r1 = kn = cos(beta), kt = 0, the load
    cos(beta) F_n; a lagging one (:func:`lag_blade`: n = w, t = tz, s from the lag hinge): r0 = e + d cos(beta),
    r1 = cos(zeta) cos(beta), kn = cos(beta), kt = -tz . z_s = sin(zeta) sin(beta). Compiled on its own, so that
    rotors with the other inflow models keep their kernel."""
    sft = 0.0
    sfn = 0.0
    ssft = 0.0
    ssfn = 0.0
    smp = 0.0
    inv_a = 1.0 / a_snd
    half_rho = 0.5 * rho
    for j in range(j0, j1):
        s = st_ib[j, S_R] - e
        rr = (r0 + s * r1) * inv_r
        if rr > 1.0:
            rr = 1.0
        elif rr < 0.0:
            rr = 0.0
        v = poly[PH_NPOLY - 1]
        for q in range(PH_NPOLY - 2, -1, -1):
            v = v * rr + poly[q]
        ut = om * (e + s * cb) - a_t - s * b_t + kt * v
        up = -(a_w + s * (b_w - beta_dot)) + kn * v
        u2 = ut * ut + up * up
        if u2 < 1e-12:
            continue
        umag = math.sqrt(u2)
        alpha = theta + st_ib[j, S_TWIST] - atan2_fast(up, ut)
        cl, cd, cm = airfoil_coefficients(af_data, af_grid, int(st_ib[j, S_AF]), alpha, umag * inv_a)
        ft, fn, mp = section_loads(ut, up, umag, cl, cd, cm, st_ib[j, S_CHORD], st_ib[j, S_DR], tl[j], st_ib[j, S_DCM],
                                   inv_a, half_rho)
        sft += ft
        sfn += fn
        ssft += s * ft
        ssfn += s * fn
        smp += mp
        dt = kn * fn + kt * ft
        for q in range(m + 1):
            moments[q] += dt
            dt *= rr
    return sft, sfn, ssft, ssfn, smp


@njit(cache=True, inline="always")
def blade_air_velocity(u0_hub, ws, wxu, e, e_r, e_t, w):
    """(a_t, b_t, a_w, b_w) of :func:`blade_element_sums`: U = u0_hub - omega x (e e_r + s u) at a blade point
    s outboard of the hinge, before the blade's own rotation and flap (``wxu`` = omega x u)."""
    u0 = sub(u0_hub, cross(ws, scale(e, e_r)))
    return dot(u0, e_t), -dot(wxu, e_t), dot(u0, w), -dot(wxu, w)


@njit(cache=True, inline="always")
def blade_aero_loads(sft, sfn, ssft, ssfn, smp, e, e_r, e_t, u, w, dirn):
    """One blade's aerodynamic force and moment about the hub centre (shaft frame) from its sums:
    F = sum F_t e_t + F_n w,  M = e e_r x F + sum s u x (F_t e_t + F_n w) + M_pitch dir u,
    with u x e_t = dir w and u x w = h = -dir e_t. (The moment about the flap hinge h is sum s F_n; an
    undersling adds -d w x F = d F_t dir u, in :func:`rotor_loads`.)"""
    f_blade = add(scale(sft, e_t), scale(sfn, w))
    m_blade = add(
        add(cross(scale(e, e_r), f_blade), scale(dirn * ssft, w)),
        add(scale(-dirn * ssfn, e_t), scale(dirn * smp, u)),
    )
    return f_blade, m_blade


# ------------------------------------------------------------------------------------------ 4. inertial loads


@njit(cache=True, inline="always")
def hub_acceleration(rpi, acc_b, r_h):
    """The body's own acceleration at the hub, in the shaft frame: V' + alpha x r_h, and the angular
    acceleration alpha, from ``acc_b`` = (u', v', w' [m/s^2], p', q', r' [rad/s^2]) in body axes (the
    transport terms omega x V and omega x (omega x r_h) are in :func:`hub_kinematics`' a_hub)."""
    al_b = (acc_b[3], acc_b[4], acc_b[5])
    a_b = add((acc_b[0], acc_b[1], acc_b[2]), cross(al_b, r_h))
    return mat_t_vec(rpi, R_C, a_b), mat_t_vec(rpi, R_C, al_b)


@njit(cache=True, inline="always")
def blade_accelerations(e, om, e_r, e_t, u, w, ws, wxu, ahub, beta_dot, cb, sb, ahub_acc, als):
    """a(s) = a0 + t0 + s (a1 + t1) + s beta'' w: the relative parts a0, a1 (rotation, flap, Coriolis) and
    the transport parts t0, t1 (body motion: rates, and the hub's acceleration ``ahub_acc`` and angular
    acceleration ``als`` of :func:`hub_acceleration`) of a blade point's acceleration; beta'' w comes later."""
    er_e = scale(e, e_r)
    a0 = add(scale(-e * om * om, e_r), cross(ws, scale(2.0 * e * om, e_t)))
    t0 = add(add(cross(ws, cross(ws, er_e)), ahub), add(ahub_acc, cross(als, er_e)))
    v1 = add(scale(beta_dot, w), scale(om * cb, e_t))
    a1 = add(
        add(scale(-beta_dot * beta_dot, u), scale(-2.0 * om * beta_dot * sb, e_t)),
        add(scale(-om * om * cb, e_r), cross(ws, scale(2.0, v1))),
    )
    t1 = add(cross(ws, wxu), cross(als, u))
    return a0, t0, a1, t1


@njit(cache=True, inline="always")
def undersling_accelerations(usl, om, e_r, e_t, u, w, ws, als, beta_dot, cb, sb):
    """What the undersling ``usl`` = d [m] adds to the root acceleration [m/s^2] (module docstring): the
    relative part -d (w''_rest + 2 omega x w') and the transport part -d (omega x (omega x w) + alpha x w),
    from the rotor speed ``om`` [rad/s], the blade's unit vectors, the body rates ``ws`` [rad/s] and angular
    acceleration ``als`` [rad/s^2] (shaft frame), the flap rate [rad/s] and cos/sin of the flap."""
    w_dot = add(scale(-beta_dot, u), scale(-om * sb, e_t))
    w_dd = add(add(scale(-beta_dot * beta_dot, w), scale(-2.0 * om * beta_dot * cb, e_t)), scale(om * om * sb, e_r))
    da0 = scale(-usl, add(w_dd, cross(ws, scale(2.0, w_dot))))
    dt0 = scale(-usl, add(cross(ws, cross(ws, w)), cross(als, w)))
    return da0, dt0


@njit(cache=True, inline="always")
def undersling_flap_moment(usl, bm, bs, u, a0, t0, a1, t1, gs):
    """What the undersling ``usl`` [m] adds to the moment [N m] of the blade's accelerations about the pin,
    d (M A0 + S A1) . u with A0 = a0 + t0 - g and A1 = a1 + t1 (module docstring; ``bm`` [kg], ``bs`` [kg m]);
    the flap equation subtracts it."""
    return usl * dot(add(scale(bm, sub(add(a0, t0), gs)), scale(bs, add(a1, t1))), u)


@njit(cache=True, inline="always")
def blade_relative_momentum_rate(bm, bs, bi, er_e, u, a0, a1):
    """Integral over the blade of the relative acceleration (beta'' w excluded) times mass, and its moment
    about the hub centre: M a0 + S a1 and e M e_r x a0 + e S e_r x a1 + S u x a0 + I u x a1. The hub's
    inertial load is minus these (the transport part is carried by the rigid body's mass and inertia)."""
    f = add(scale(bm, a0), scale(bs, a1))
    m = add(
        add(scale(bm, cross(er_e, a0)), scale(bs, cross(er_e, a1))),
        add(scale(bs, cross(u, a0)), scale(bi, cross(u, a1))),
    )
    return f, m


@njit(cache=True, inline="always")
def _transport_loads(bm, bs, bi, e, om, cp, sp, cb, sb, dirn, ws, ahub, ahub_acc, als, gs):
    """Force and moment about the hub centre (shaft frame) of the transport acceleration (t0, t1 of
    :func:`blade_accelerations`) and gravity on a blade at azimuth cos, sin = ``cp``, ``sp`` with flap
    cos, sin = ``cb``, ``sb``: -(M (t0 - g) + S t1) and -(e M e_r x (t0 - g) + e S e_r x t1 + S u x (t0 - g) + I u x t1)."""
    _, _, cb, sb, e_r, e_t, u, w, h = blade_unit_vectors(cp, sp, cb, sb, dirn)
    _, t0, _, t1 = blade_accelerations(e, om, e_r, e_t, u, w, ws, cross(ws, u), ahub, 0.0, cb, sb, ahub_acc, als)
    f, m = blade_relative_momentum_rate(bm, bs, bi, scale(e, e_r), u, sub(t0, gs), t1)
    return scale(-1.0, f), scale(-1.0, m)


@njit(cache=True, inline="always")
def _transport_operator(ws, als, v):
    """A v = omega x (omega x v) + alpha x v: the transport acceleration of a blade point at ``v`` from the hub
    (``ws`` the body rates, ``als`` the angular acceleration, shaft frame)."""
    return add(cross(ws, cross(ws, v)), cross(als, v))


@njit(cache=True, inline="always")
def azimuth_varying_transport_loads(bm, bs, bi, e, om, cq, sq, cb, sb, dirn, ws, ahub, ahub_acc, als, gs):
    """The part of a blade's transport and gravity loads (:func:`_transport_loads`) that the rigid body's
    constant mass and inertia do not carry: their value at the blade's azimuth minus their mean over
    azimuth at the same flap (cos, sin = ``cb``, ``sb``). Summed over three or more equally spaced blades with
    equal flap it vanishes; for a two-bladed rotor (unconed, no offset) it is minus the 2/rev of the pair's
    inertia, dI = I_b (e_t e_t^T - e_r e_r^T) in the shaft plane, times the angular acceleration, which the
    body's 2/rev angular acceleration would otherwise rectify into a mean moment (docs/validation.md).

    In closed form: with v = e_r, k = (0, 0, -sin beta) (so u = cos(beta) v + k), A the linear map
    :func:`_transport_operator` and b = a_hub - g (the hub's transport and own acceleration less gravity), the
    transport accelerations are t0 - g = b + e A v and t1 = cos(beta) A v + A k, so the loads are
    polynomials of degree 2 in v:

        F = -(M b + S A k) - (M e + S cb) A v,
        M = const - v x [(e M + S cb) b + (e S + I cb) A k] - (S e + I cb) k x A v - Q v x A v,
        Q = e^2 M + 2 e S cb + I cb^2.

    Over azimuth v averages to 0 and v v^T to diag(1, 1, 0)/2, so the mean of v x A v is
    (x x A x + y x A y)/2 (x, y the shaft plane's axes) and the departures from the mean are the terms in v
    less that mean. (The same as (2 L(psi) - L(psi + 120) - L(psi + 240)) / 3 of :func:`_transport_loads`, an
    exact mean of harmonics 0-2, to round-off: tests/test_coupling.py.)"""
    v = (-cq, dirn * sq, 0.0)
    av = _transport_operator(ws, als, v)
    ak = scale(-sb, _transport_operator(ws, als, (0.0, 0.0, 1.0)))
    b = sub(add(ahub, ahub_acc), gs)
    c2 = bs * e + bi * cb
    c1 = add(scale(e * bm + bs * cb, b), scale(e * bs + bi * cb, ak))
    qq = e * e * bm + 2.0 * e * bs * cb + bi * cb * cb
    ex = (1.0, 0.0, 0.0)
    ey = (0.0, 1.0, 0.0)
    vav_mean = scale(0.5, add(cross(ex, _transport_operator(ws, als, ex)), cross(ey, _transport_operator(ws, als, ey))))
    f_var = scale(-(bm * e + bs * cb), av)
    m_var = scale(-1.0, add(add(cross(v, c1), scale(c2, cross((0.0, 0.0, -sb), av))),
                            scale(qq, sub(cross(v, av), vav_mean))))
    return f_var, m_var


# ------------------------------------------------------------------------------------------- 5. flap equation


@njit(cache=True, inline="always")
def flap_moment(bs, bi, spring, beta, precone, u, h, a0, t0, a1, t1, gs, m_aero):
    """I beta'' of one blade: M_aero,h - [S u x (a0 + t0 - g) + I u x (a1 + t1)] . h - K (beta - beta_p).

    The blade's own equation sees its whole acceleration (transport included) and gravity.
    """
    return (
        m_aero
        - dot(add(scale(bs, cross(u, sub(add(a0, t0), gs))), scale(bi, cross(u, add(a1, t1)))), h)
        - spring * (beta - precone)
    )


@njit(cache=True, inline="always")
def flap_share(bm, bs, bi, usl, er_e, u, w, h):
    """What a unit beta'' adds to the blade's relative momentum rate: S w + M d u to the force and
    c x (S w + M d u) + I h to the moment about the hub centre (``er_e`` the root c = e e_r - d w, ``usl``
    = d [m]; with d = 0: S w and e S e_r x w + I u x w = e S e_r x w + I h)."""
    if usl == 0.0:
        return scale(bs, w), add(scale(bs, cross(er_e, w)), scale(bi, h))
    sw = add(scale(bs, w), scale(bm * usl, u))
    return sw, add(cross(er_e, sw), scale(bi, h))


@njit(cache=True, inline="always")
def store_flap_share(work, base, dof, sign, sw, mv):
    """Keep what the blade's beta'' adds to the hub loads, once known: ``sw`` beta'' to the force and ``mv``
    beta'' to the moment (:func:`flap_share`)."""
    work[base] = dof
    work[base + 1] = sign
    work[base + 2] = sw[0]
    work[base + 3] = sw[1]
    work[base + 4] = sw[2]
    work[base + 5] = mv[0]
    work[base + 6] = mv[1]
    work[base + 7] = mv[2]


@njit(cache=True, inline="always")
def solve_flap(work, gen_off, nq, soff, x, xdot):
    """q''_j = sum_k sign_k (I beta'')_k / sum_k I_k over the blades k that dof j moves (sign_k^2 = 1);
    writes the flap states' derivatives and leaves q'' at ``work[gen_off + j]``."""
    for j in range(nq):
        gi = work[gen_off + nq + j]
        qdd = work[gen_off + j] / gi if gi > 0.0 else 0.0
        work[gen_off + j] = qdd
        xdot[soff + 1 + j] = x[soff + 1 + nq + j]
        xdot[soff + 1 + nq + j] = qdd


@njit(cache=True, inline="always")
def flap_acceleration_loads(work, gen_off, nb, fin, mi):
    """Subtract every blade's stored beta'' share (:func:`store_flap_share`) from the hub inertial loads."""
    for k in range(nb):
        base = W_BLADE * k
        bdd = work[base + 1] * work[gen_off + int(work[base])]
        fin = sub(fin, scale(bdd, (work[base + 2], work[base + 3], work[base + 4])))
        mi = sub(mi, scale(bdd, (work[base + 5], work[base + 6], work[base + 7])))
    return fin, mi


@njit(cache=True, inline="always")
def stop_moment(bpk, beta):
    """Moment [N m] about the flap hinge of the flap (or teeter) stops, and how far past a stop the blade is
    [rad]: a stiff spring K_stop acting only beyond the up-stop or below the down-stop angle."""
    over = beta - bpk[B_STOPUP]
    under = beta - bpk[B_STOPDN]
    if over > 0.0:
        return -bpk[B_KSTOP] * over, over
    if under < 0.0:
        return -bpk[B_KSTOP] * under, -under
    return 0.0, 0.0


@njit(cache=True, inline="always")
def quasi_static_flap_rates(rpi, x, qoff, res0, res1c, res1s, bi, om, rho, ks, xdot):
    """Relax the quasi-static flap harmonics (beta_0, beta_1c, beta_1s about the precone, at ``x[qoff:]``)
    towards the periodic solution of the flap equation, by a Newton step in pseudo-time.

    ``res*`` are the harmonics of the flap-equation residual I beta'' - (moments) [N m] over the disc. With
    the linear theory of the rigid blade in hover (Johnson, Helicopter Theory, section 5.2: flap frequency
    nu, Lock number gamma) their derivatives are d(res_1c, res_1s)/d(beta_1c, beta_1s) =
    -I Omega^2 [[nu^2 - 1, gamma/8], [-gamma/8, nu^2 - 1]] and d res_0/d beta_0 = -I Omega^2 nu^2; the states
    move by -J^-1 res per relaxation time tau. The fixed point, res = 0, does not depend on J or tau.
    Where samples of the disc rest on a flap stop, their springs K_k add -S to J, S the stops' stiffness in
    harmonic coordinates: the residual harmonics' projections (1, 2 cos psi_k, 2 sin psi_k) / n of the samples'
    d(moment)/d(beta) = -K_k times beta's own derivatives (1, cos psi_k, sin psi_k) along the harmonics. ``ks``
    holds its sums over the samples past a stop, (sum K, K c, K s, K c^2, K c s, K s^2) / n [N m/rad]. A stop
    that holds part of the disc stiffens the harmonics unevenly (a tail rotor pinned at beta_1c = -10 deg by
    samples near psi = 0 and pi: stiff in beta_1c, free in beta_1s); the mean stiffness on every harmonic
    alike, taken before, left beta_1s a step too short by that stiffness over its own and a transient of tens
    of revolutions (bell206 tail rotor at 70 m/s). Without a sample on a stop the step is the hover one. A rotor
    with ``R_QSISO`` set (the quasi-steady twin's, problems/predictor.py) takes that mean, ``ks[0]``, on every
    harmonic instead: its rates then stay of the residual's size as a sample reaches a stop, which the twin's
    implicit settling, a monotone descent of the rates, needs (with S, a teetering disc pinned in beta_1c has
    nu^2 - 1 ~ 0 and beta_1s moves by 2 S_cc / (I Omega^2 gamma/8)^2 times res_1s: a jump at the stop that the
    settling does not cross)."""
    tau = rpi[R_QSTAU]
    i_om2 = bi * om * om
    a = rpi[R_QSNU2]
    g = rpi[R_QSG] * rho / 8.0
    teeter = rpi[R_TEETER] > 0.5
    if i_om2 <= 0.0 or tau <= 0.0:
        xdot[qoff] = 0.0
        xdot[qoff + 1] = 0.0
        xdot[qoff + 2] = 0.0
        return
    s00, s0c, s0s, scc, scs, sss = ks
    if s00 == 0.0 or rpi[R_QSISO] > 0.5:
        a += s00 / i_om2  # R_QSISO: the stops' mean stiffness on every harmonic alike (zero off the stops)
        den = i_om2 * (a * a + g * g) * tau
        if den <= 0.0:
            xdot[qoff] = 0.0
            xdot[qoff + 1] = 0.0
            xdot[qoff + 2] = 0.0
            return
        xdot[qoff] = 0.0 if teeter else res0 / (i_om2 * (a + 1.0) * tau)
        xdot[qoff + 1] = (a * res1c - g * res1s) / den
        xdot[qoff + 2] = (g * res1c + a * res1s) / den
        return
    # A = -J = I Omega^2 [[nu^2, 0, 0], [0, nu^2 - 1, g], [0, -g, nu^2 - 1]] + S, rows (res_0, res_1c, res_1s),
    # columns (beta_0, beta_1c, beta_1s); the rates A^-1 res / tau (Cramer's rule; the teetering rotor's
    # coning is no state: its 2 x 2 block alone)
    a11 = i_om2 * a + 2.0 * scc
    a12 = i_om2 * g + 2.0 * scs
    a21 = -i_om2 * g + 2.0 * scs
    a22 = i_om2 * a + 2.0 * sss
    if teeter:
        det = a11 * a22 - a12 * a21
        if det == 0.0:
            xdot[qoff] = 0.0
            xdot[qoff + 1] = 0.0
            xdot[qoff + 2] = 0.0
            return
        xdot[qoff] = 0.0
        xdot[qoff + 1] = (a22 * res1c - a12 * res1s) / (det * tau)
        xdot[qoff + 2] = (a11 * res1s - a21 * res1c) / (det * tau)
        return
    a00 = i_om2 * (a + 1.0) + s00
    a01 = s0c
    a02 = s0s
    a10 = 2.0 * s0c
    a20 = 2.0 * s0s
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    if det == 0.0:
        xdot[qoff] = 0.0
        xdot[qoff + 1] = 0.0
        xdot[qoff + 2] = 0.0
        return
    # the inverse's rows from the cofactors (A^-1 = adj(A) / det)
    xdot[qoff] = (c00 * res0 + (a02 * a21 - a01 * a22) * res1c + (a01 * a12 - a02 * a11) * res1s) / (det * tau)
    xdot[qoff + 1] = (c01 * res0 + (a00 * a22 - a02 * a20) * res1c + (a02 * a10 - a00 * a12) * res1s) / (det * tau)
    xdot[qoff + 2] = (c02 * res0 + (a01 * a20 - a00 * a21) * res1c + (a00 * a11 - a01 * a10) * res1s) / (det * tau)


# --------------------------------------------------------------------------------------- 6. thrust and inflow


@njit(cache=True, inline="always")
def rotor_thrust(fa):
    """Rotor thrust T [N] = -z_s . F_aero: the blade-element forces summed over the blades, along the
    thrust direction -z_s. As e_t lies in the shaft plane and w . z_s = -cos(beta), T = sum_k cos(beta_k)
    sum_j F_n,jk (times nb / n_pos for the quasi-steady disc average)."""
    return -fa[2]


# ----------------------------------------------------------------------------------------------- 7. hub loads


@njit(cache=True, inline="always")
def hub_loads_on_body(rpi, f_hub, m_hub, r_h):
    """Force [N] and moment about the CG [N m] on the body, body axes, of the loads ``f_hub``, ``m_hub``
    about the hub centre in the shaft frame."""
    f_b = mat_vec(rpi, R_C, f_hub)
    m_b = add(mat_vec(rpi, R_C, m_hub), cross(r_h, f_b))
    return f_b, m_b


# ------------------------------------------------------------- steps 3-5 for hub-arm stations and quasi-static discs


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def hub_arm_loads(
    cp, sp, precone, dirn, coll, a_s, a_c, pitch0, u0_hub, ws, e, v1, n_in, st_ib, om, rho, a_snd, af_data, af_grid, tl,
    scr,
):
    """Aerodynamic force and moment about the hub centre (shaft frame) of a blade's ``n_in`` stations inboard
    of its hinge: on the hub arm at the precone, not flapping (steps 2 and 3 with beta = beta_p, beta' = 0).
    Compiled on its own so that the main loop stays small where no rotor has such stations."""
    cp0, sp0, cb0, sb0, e_r0, e_t0, u_0, w_0, h_0 = blade_axes_cs(cp, sp, precone, dirn)
    theta0 = blade_pitch(coll, a_s, a_c, pitch0, 0.0, 0.0, cp0, sp0)
    a_t0, b_t0, a_w0, b_w0 = blade_air_velocity(u0_hub, ws, cross(ws, u_0), e, e_r0, e_t0, w_0)
    a_w0 -= cb0 * v1 * e
    b_w0 -= cb0 * cb0 * v1
    i_ft, i_fn, i_sft, i_sfn, i_mp = blade_element_sums(
        0, n_in, st_ib, e, theta0, a_t0, b_t0, a_w0, b_w0, om, cb0, 0.0, rho, a_snd, af_data, af_grid, tl, scr
    )
    return blade_aero_loads(i_ft, i_fn, i_sft, i_sfn, i_mp, e, e_r0, e_t0, u_0, w_0, dirn)


@njit(cache=True, inline="always")
def blade_flap_terms(bpk, e, om, e_r, e_t, u, w, h, ws, wxu, ahub, gs, beta, beta_dot, cb, sb, m_aero, m_stop, ahub_acc,
                     als, usl):
    """Steps 4 and 5 common to a dynamic blade and a quasi-static disc sample (blade row ``bpk``): the flap
    equation's known moments [N m] (aerodynamic ``m_aero``, stop ``m_stop``, inertial and gravity, the
    undersling's ``usl`` [m] terms), the blade's relative momentum rate without its beta'' share (force [N],
    moment about the hub centre [N m]) and the blade root c = e e_r - d w [m] (module docstring)."""
    bm = bpk[B_M]
    bs = bpk[B_S]
    bi = bpk[B_I]
    a0, t0, a1, t1 = blade_accelerations(e, om, e_r, e_t, u, w, ws, wxu, ahub, beta_dot, cb, sb, ahub_acc, als)
    er_e = scale(e, e_r)  # the blade's root c (module docstring)
    if usl != 0.0:
        da0, dt0 = undersling_accelerations(usl, om, e_r, e_t, u, w, ws, als, beta_dot, cb, sb)
        a0 = add(a0, da0)
        t0 = add(t0, dt0)
        er_e = sub(er_e, scale(usl, w))
    gen = flap_moment(bs, bi, bpk[B_K], beta, bpk[B_PRECONE], u, h, a0, t0, a1, t1, gs, m_aero) + m_stop
    if usl != 0.0:
        gen -= undersling_flap_moment(usl, bm, bs, u, a0, t0, a1, t1, gs)
    f_rel, m_rel = blade_relative_momentum_rate(bm, bs, bi, er_e, u, a0, a1)
    return gen, f_rel, m_rel, er_e


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def quasi_static_sample(bpk, e, om, e_r, e_t, u, w, h, ws, wxu, ahub, gs, beta, beta_dot, beta_ddot, cb, sb, m_aero, m_stop,
                        ahub_acc, als, usl):
    """Steps 4 and 5 at one azimuth sample of a quasi-statically flapping disc: the flap-equation residual
    (moments - I beta'') [N m] and the blade's relative momentum rate (force, moment about the hub centre)
    with its known beta'' share (S w beta'', (e S e_r x w + I h) beta''); ``ahub_acc``, ``als`` the body's own
    acceleration at the hub (:func:`hub_acceleration`), ``usl`` the undersling [m]. Compiled on its own (see
    above)."""
    bm = bpk[B_M]
    bs = bpk[B_S]
    bi = bpk[B_I]
    gen, f_rel, m_rel, er_e = blade_flap_terms(bpk, e, om, e_r, e_t, u, w, h, ws, wxu, ahub, gs, beta, beta_dot, cb,
                                               sb, m_aero, m_stop, ahub_acc, als, usl)
    if usl == 0.0:
        f_rel = add(f_rel, scale(bs * beta_ddot, w))
        m_rel = add(m_rel, scale(beta_ddot, add(scale(bs, cross(er_e, w)), scale(bi, h))))
    else:
        sw, mv = flap_share(bm, bs, bi, usl, er_e, u, w, h)
        f_rel = add(f_rel, scale(beta_ddot, sw))
        m_rel = add(m_rel, scale(beta_ddot, mv))
    return gen - (bi + bm * usl * usl) * beta_ddot, f_rel, m_rel


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def lag_blade(bpk, e, ez, om, dirn, cq, sq, beta, beta_dot, zeta, zeta_dot, theta, u0_hub, ws, gs, ahub, ahub_acc,
              als, v1, m_stop, j0, j1, st_ib, rho, a_snd, af_data, af_grid, tl, scr, ph, inv_r, ph_poly, ph_mom):
    """Steps 3-5 of a blade with lead-lag (rotors with ``R_LAG``; module docstring, "Lead-lag"): flap hinge at
    ``e``, lag hinge at ``ez`` >= e [m] along the flapped blade, flap ``beta`` and lag ``zeta`` (positive against
    the rotation) with their rates. Returns the aerodynamic force and moment about the hub centre (shaft frame),
    the flap equation's known moment [N m] and its inertia M_bb [kg m^2], the lag equation's known moment
    [N m] and inertia I_z [kg m^2], the blade's relative momentum rate without its beta'', zeta'' shares (force
    [N], moment [N m]), those shares (force and moment per unit beta'' and per unit zeta'') and the lag's
    aerodynamic moment about the lag hinge [N m]. With Peters-He inflow (``ph`` > 0, its highest harmonic) the
    stations see its induced velocity from ``ph_poly`` and add their loads' projections to ``ph_mom``
    (:func:`blade_element_sums_ph`). Compiled on its own, so that rotors without lag keep their kernel as it was."""
    d = ez - e
    bm = bpk[B_M]
    bs = bpk[B_S] - d * bm  # first and second mass moments about the lag hinge (the blade outboard of it)
    bi = bpk[B_I] - 2.0 * d * bpk[B_S] + d * d * bm
    cp, sp, cb, sb, e_r, e_t, u, w, h = blade_axes_cs(cq, sq, beta, dirn)
    cz = math.cos(zeta)
    sz = math.sin(zeta)
    bv = sub(scale(cz, u), scale(sz, e_t))  # along the lagged blade
    tz = add(scale(sz, u), scale(cz, e_t))  # in its plane of motion, toward the rotation
    c = add(scale(e, e_r), scale(d, u))  # the lag hinge
    # rates: b' = A tz + B w, tz' = -A b + C w, w' = -B b - C tz (the blade turns with the hub, flaps and lags)
    aa = om * cb - zeta_dot
    bb = cz * beta_dot - om * sz * sb
    cc = sz * beta_dot + om * cz * sb
    c_dot = add(scale(e * om + d * om * cb, e_t), scale(d * beta_dot, w))
    b_dot = add(scale(aa, tz), scale(bb, w))
    # 3. section aerodynamics: U(s) = u0_hub + z_s v1 r_perp(s) - omega x (c + s b) - (c' + s b') at s outboard of
    # the lag hinge, r_perp = e + d cos(beta) + s cos(zeta) cos(beta) the radius the inflow gradient v1 acts at
    r0 = e + d * cb
    r1 = cz * cb
    u0 = sub(sub(u0_hub, cross(ws, c)), c_dot)
    u1 = sub(scale(-1.0, cross(ws, bv)), b_dot)
    a_t = dot(u0, tz) + tz[2] * v1 * r0
    b_t = dot(u1, tz) + tz[2] * v1 * r1
    a_w = dot(u0, w) + w[2] * v1 * r0
    b_w = dot(u1, w) + w[2] * v1 * r1
    # om = 0, beta' = 0: the sums take U.tz = a_t + s b_t and U.w = a_w + s b_w as they are, s = r - ez
    if ph > 0:
        # Peters-He: its velocity along z_s at r_perp(s) enters U.w with w[2] = -cos(beta) and U.tz with
        # tz[2] = -sin(zeta) sin(beta) (as v1's above); the thrust-direction load -z_s . (F_n w + F_t tz)
        sft, sfn, ssft, ssfn, smp = blade_element_sums_ph(
            j0, j1, st_ib, ez, theta, a_t, b_t, a_w, b_w, 0.0, 0.0, 0.0, rho, a_snd, af_data, af_grid, tl, inv_r, ph,
            ph_poly, ph_mom, r0, r1, -w[2], -tz[2],
        )
    else:
        sft, sfn, ssft, ssfn, smp = blade_element_sums(
            j0, j1, st_ib, ez, theta, a_t, b_t, a_w, b_w, 0.0, 0.0, 0.0, rho, a_snd, af_data, af_grid, tl, scr
        )
    f_blade, m_blade = blade_aero_loads(sft, sfn, ssft, ssfn, smp, 1.0, c, tz, bv, w, dirn)
    # 4. accelerations a(s) = a0 + t0 + s (a1 + t1) + beta'' (d w + s cz w) - zeta'' s tz
    a0 = add(
        add(scale(-e * om * om - d * om * om * cb, e_r), scale(-d * beta_dot * beta_dot, u)),
        add(scale(-2.0 * d * om * beta_dot * sb, e_t), cross(ws, scale(2.0, c_dot))),
    )
    t0 = add(add(cross(ws, cross(ws, c)), ahub), add(ahub_acc, cross(als, c)))
    a1 = add(
        add(scale(-(aa * aa + bb * bb), bv), scale(-om * sb * beta_dot - bb * cc, tz)),
        add(scale(-sz * zeta_dot * beta_dot - om * (cz * zeta_dot * sb + sz * cb * beta_dot) + aa * cc, w),
            cross(ws, scale(2.0, b_dot))),
    )
    t1 = add(cross(ws, cross(ws, bv)), cross(als, bv))
    big_a0 = sub(add(a0, t0), gs)
    big_a1 = add(a1, t1)
    s_a = add(scale(bs, big_a0), scale(bi, big_a1))
    # 5. flap and lag equations (virtual work of dr/dbeta = (d + s cz) w and dr/dzeta = -s tz; their mass matrix is
    # diagonal, w . tz = 0)
    m_bb = d * d * bm + 2.0 * d * cz * bs + cz * cz * bi
    gen_b = (d * sfn + cz * ssfn - d * dot(w, add(scale(bm, big_a0), scale(bs, big_a1))) - cz * dot(w, s_a)
             - bpk[B_K] * (beta - bpk[B_PRECONE]) + m_stop)
    q_lag = -ssft  # the drag's moment about the lag hinge
    gen_z = q_lag + dot(tz, s_a) - bpk[B_KZ] * (zeta - bpk[B_Z0]) - bpk[B_CZ] * zeta_dot
    # hub loads: relative and Coriolis parts (module docstring), and the shares of beta'' and zeta''
    f_rel, m_rel = blade_relative_momentum_rate(bm, bs, bi, c, bv, a0, a1)
    sw_b = scale(bm * d + bs * cz, w)
    mv_b = add(cross(c, sw_b), scale(bs * d + bi * cz, cross(bv, w)))
    sw_z = scale(-bs, tz)
    mv_z = scale(-1.0, add(scale(bs, cross(c, tz)), scale(bi, cross(bv, tz))))
    return f_blade, m_blade, gen_b, m_bb, gen_z, bi, f_rel, m_rel, sw_b, mv_b, sw_z, mv_z, q_lag


@njit(cache=True, error_model="numpy")
def rotor_on_rotor_wash(x, rp, i, iwash, r_h, vb, wb):
    """The wash [m/s] of rotor ``iwash``'s wake on rotor ``i``'s disc (hub at ``r_h``), in rotor ``i``'s shaft
    frame (:func:`rotortrim.model.inflow.rotor_wash` on a disc of its radius). Compiled on its own, so that the
    main kernel stays small where no rotor is in another's wake."""
    rpi = rp[i]
    vortex = rpi[R_WVORTEX] > 0.5  # the vortex wake's field at the hub, or the cylinder's share of the disc
    wash = rotor_wash(x, rp, iwash, rpi[R_IWASHK], r_h, vb, wb, 0.0 if vortex else rpi[R_RADIUS], rpi,
                      R_WTAB if vortex else -1)
    return mat_t_vec(rpi, R_C, wash)


# ------------------------------------------------------------------------------------------------- the kernel


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def rotor_loads(i, x, xdot, y, u_ctrl, vb, wb, gb, rho, a_snd, omega_d, az_d, rp, bp, st, dp, af_data, af_grid, work,
                acc_b):
    """Loads of rotor ``i`` on the body and the derivatives of its states.

    Parameters
    ----------
    i : rotor index (row of ``rp``, ``bp``, ``st``)
    x, xdot : state and its derivative (this rotor's entries of ``xdot`` are written)
    y : output vector (this rotor's block is written)
    u_ctrl : pilot controls [rad]
    vb, wb, gb : body velocity [m/s], rates [rad/s], gravity [m/s^2] as 3-tuples in body axes
    rho, a_snd : air density [kg/m^3], speed of sound [m/s]
    omega_d, az_d : drivetrain speed [rad/s] and azimuth [rad]
    rp, bp, st, dp : packed rotor, blade, station and drivetrain rows (:mod:`rotortrim.model.layout`)
    af_data, af_grid : packed airfoil tables
    work : scratch, at least ``W_BLADE * n_blades + 2 * n_blades + 8 n_stations + layout.N_W_PH + 8 +
        layout.N_W_COUPLING`` floats (``Simulator.n_work``: the station loop's 7 per station sit just below the
        last ``N_W_COUPLING``)
    acc_b : the body's acceleration (u', v', w' [m/s^2], p', q', r' [rad/s^2], body axes) that the blades
        see (:func:`hub_acceleration`; zeros in hold mode)

    Returns
    -------
    (fx, fy, fz, mx, my, mz, torque) : force [N] and moment about the CG [N m] in body axes (the rotor's own
    torque about its shaft included), and the shaft torque opposing rotation [N m] (aerodynamic and
    inertial) that the drivetrain must supply.
    """
    rpi = rp[i]
    dirn = rpi[R_DIR]
    e = rpi[R_E]
    # an engine-driven rotor (a propeller) turns at its geared reference speed whatever the drivetrain state
    om = (dp[D_OMEGA] if rpi[R_DRIVE] > 0.5 else omega_d) * rpi[R_GEAR]
    nb = int(rpi[R_NB])
    soff = int(rpi[R_SOFF])
    ni = int(rpi[R_NI])
    nq = int(rpi[R_NQ])
    quasi = rpi[R_QS] > 0.5
    qsf = rpi[R_QSF] > 0.5  # quasi-steady rotor with quasi-static flapping
    qoff = soff + ni + 2 * nq  # its three flap harmonics
    n_st = int(rpi[R_NST])
    n_in = int(rpi[R_NIN])
    v0 = x[soff]  # mean induced velocity
    ph = int(rpi[R_PHM])  # Peters-He: its highest harmonic (0: uniform or Pitt-Peters inflow)
    v1s = x[soff + 1] if ni > 1 and ph == 0 else 0.0
    v1c = x[soff + 2] if ni > 1 and ph == 0 else 0.0
    inv_r = 1.0 / rpi[R_RADIUS]
    kp = rpi[R_KP]
    usl = rpi[R_USL]  # undersling: the blades' plane below the teeter pin
    lag = rpi[R_LAG] > 0.5  # lead-lag: a lag hinge per blade at ez, lag states after the flap rates
    ez = rpi[R_EZ]
    loff = soff + ni + 2 * nq

    r_h, vs, ws, gs, ahub = hub_kinematics(rpi, vb, wb, gb)
    iwash = int(rpi[R_IWASH])
    if iwash >= 0:
        # another rotor's wake through this disc (coaxial, tandem): air moving at the wash velocity
        # (inflow.rotor_wash: the wake's share of this disc), so the hub's air-relative velocity loses it and the blades,
        # the momentum balance and the wake skew all see it (a climb-like flow through the disc)
        wv = rotor_on_rotor_wash(x, rp, i, iwash, r_h, vb, wb)
        vs = (vs[0] - wv[0], vs[1] - wv[1], vs[2] - wv[2])
    # wind at the hub: induced velocity along +z_s minus the hub's own motion
    u0_hub = (-vs[0], -vs[1], v0 - vs[2])
    # pilot controls wired to this rotor, through the swashplate: (collective, lateral, longitudinal cyclic)
    # = offset + M @ u, the rotor's mixing (an identity row reproduces the control exactly: 0 + 1 u + 0 ...)
    coll = rpi[R_MIX0]
    for t in range(int(rpi[R_MIXN])):
        coll += rpi[R_MIXT + 2 * t + 1] * u_ctrl[int(rpi[R_MIXT + 2 * t])]
    lat = rpi[R_MIX0 + 1]
    for t in range(int(rpi[R_MIXN + 1])):
        lat += rpi[R_MIXT + 2 * (N_U + t) + 1] * u_ctrl[int(rpi[R_MIXT + 2 * (N_U + t)])]
    lon = rpi[R_MIX0 + 2]
    for t in range(int(rpi[R_MIXN + 2])):
        lon += rpi[R_MIXT + 2 * (2 * N_U + t) + 1] * u_ctrl[int(rpi[R_MIXT + 2 * (2 * N_U + t)])]
    a_s, a_c = swashplate(lat, lon, dirn, rpi[R_SWC], rpi[R_SWS])

    n_pos = int(rpi[R_NAZ]) if quasi else nb
    weight = nb / n_pos if quasi else 1.0
    az0 = 0.0 if quasi else az_d * rpi[R_GEAR] + rpi[R_PHASE]
    gen_off = W_BLADE * nb
    for j in range(nq):
        work[gen_off + j] = 0.0  # generalised flap force
        work[gen_off + nq + j] = 0.0  # generalised flap inertia
    tl = work[gen_off + 2 * nb : gen_off + 2 * nb + n_st]  # tip-loss weight of each station's lift
    # the station loop's scratch (blade_element_sums, 7 per station): just below the free-flight solve's (layout.
    # N_W_COUPLING) at the end of work, clear of whatever follows the tip-loss weights
    scr_end = work.shape[0] - N_W_COUPLING
    scr = work[scr_end - 7 * n_st : scr_end]
    if rpi[R_PRANDTL] > 0.5:
        prandtl_tip_loss(rpi, st[i, 0], x, soff, vs, om, tl)
    else:
        for j in range(n_st):
            tl[j] = st[i, 0, j, S_WLIFT]
    # Peters-He scratch after the tip-loss weights: trig (2 PH_NPOLY), the velocity polynomial and the load moments
    # (PH_NPOLY each), the forcing (cosine, sine states), the L solve's matrix and vector (layout.N_W_PH)
    pb = gen_off + 2 * nb + n_st
    ph_trig = work[pb : pb + 2 * PH_NPOLY]
    ph_poly = work[pb + 2 * PH_NPOLY : pb + 3 * PH_NPOLY]
    ph_mom = work[pb + 3 * PH_NPOLY : pb + 4 * PH_NPOLY]
    ph_tau = work[pb + 4 * PH_NPOLY : pb + 4 * PH_NPOLY + PH_MAXC + PH_MAXS]
    ph_scr = work[pb + 4 * PH_NPOLY + PH_MAXC + PH_MAXS : pb + 4 * PH_NPOLY + PH_MAXC + PH_MAXS + PH_MAXC * PH_MAXC
                  + PH_MAXC]
    ph_cw = 1.0
    ph_sw = 0.0
    if ph > 0:
        for t in range(PH_MAXC + PH_MAXS):
            ph_tau[t] = 0.0
        ph_cw, ph_sw = peters_he_wind_axes(vs, dirn)
    qs0 = x[qoff] if qsf else 0.0
    qs1c = x[qoff + 1] if qsf else 0.0
    qs1s = x[qoff + 2] if qsf else 0.0

    fa = (0.0, 0.0, 0.0)  # aerodynamic force about the hub, shaft frame
    ma = (0.0, 0.0, 0.0)
    fin = (0.0, 0.0, 0.0)  # inertial
    mi = (0.0, 0.0, 0.0)
    beta_sum = 0.0
    beta_c = 0.0
    beta_s = 0.0
    past_stop = 0.0
    zeta_sum = 0.0  # lag harmonics (rotors with lead-lag)
    zeta_c = 0.0
    zeta_s = 0.0
    res0 = 0.0  # quasi-static flap residual harmonics
    res1c = 0.0
    res1s = 0.0
    # the stop springs' stiffness in the flap harmonics over the disc samples past a stop [N m/rad]: sums of K,
    # K cos, K sin, K cos^2, K cos sin, K sin^2 over the samples, / n (quasi_static_flap_rates)
    ks00 = 0.0
    ks0c = 0.0
    ks0s = 0.0
    kscc = 0.0
    kscs = 0.0
    ksss = 0.0
    # the body's own acceleration at the hub (zero in hold mode), the same for every blade
    ahub_acc, als = hub_acceleration(rpi, acc_b, r_h)
    # cos/sin of the blade azimuths az0 + 2 pi k / n_pos by the angle-addition recurrence from the first blade's
    # (exact to round-off, a few ulp): the first's by a reduction to within pi/4 (no library call below 1e5 rad),
    # the step's from a quarter of it, within pi/4 for two or more positions (cos_sin_near), doubled twice
    cq_next, sq_next = cos_sin_reduced(az0)  # within 2.2e-16 of the library's (model/angles.py)
    c_step, s_step = cos_sin_near(0.5 * math.pi / n_pos)
    for _ in range(2):
        c_step, s_step = (c_step - s_step) * (c_step + s_step), 2.0 * s_step * c_step
    for k in range(n_pos):
        kb = k % nb
        bpk = bp[i, kb]
        # 1. kinematics
        dof = int(bpk[B_DOF])
        sign = bpk[B_SIGN]
        q = 0.0 if quasi else x[soff + ni + dof]
        q_dot = 0.0 if quasi else x[soff + ni + nq + dof]
        psi, beta, beta_dot = blade_position(k, n_pos, az0, bpk[B_PRECONE], sign, q, q_dot)
        cq = cq_next
        sq = sq_next
        cq_next = cq * c_step - sq * s_step
        sq_next = sq * c_step + cq * s_step
        beta_ddot = 0.0
        if qsf:
            beta += qs0 + qs1c * cq + qs1s * sq
            beta_dot = om * (qs1s * cq - qs1c * sq)
            beta_ddot = -om * om * (qs1c * cq + qs1s * sq)
        cp, sp, cb, sb, e_r, e_t, u, w, h = blade_axes_cs(cq, sq, beta, dirn)
        wxu = cross(ws, u)
        # 2. blade pitch
        theta = blade_pitch(coll, a_s, a_c, bpk[B_PITCH0], kp, beta - bpk[B_PRECONE], cp, sp)
        # 3. section aerodynamics (the inflow gradient v_1 (r/R) along +z_s is linear in s: folded in a_w, b_w)
        a_t, b_t, a_w, b_w = blade_air_velocity(u0_hub, ws, wxu, e, e_r, e_t, w)
        v1 = (v1s * sp + v1c * cp) * inv_r
        a_w -= cb * v1 * e
        b_w -= cb * cb * v1
        if usl != 0.0:
            # the root c = e e_r - d w: U_T gains Om d sin(beta), U gains omega x (d w) (no part along w), the
            # inflow gradient acts at the radius e + d sin(beta) + s cos(beta)
            a_t += usl * (dot(cross(ws, w), e_t) - om * sb)
            a_w -= cb * v1 * usl * sb
        m_stop, past = stop_moment(bpk, beta)
        if lag:
            # a lagging blade: steps 3-5 in lag_blade; its flap and lag shares are applied after the loop
            zeta = x[loff + k]
            zeta_dot = x[loff + nb + k]
            if ph > 0:  # Peters-He: as below, the lagged blade's stations in lag_blade
                peters_he_blade_terms(rpi, x, soff, cq * ph_cw + sq * ph_sw, sq * ph_cw - cq * ph_sw, ph_trig, ph_poly)
                for t in range(PH_NPOLY):
                    ph_mom[t] = 0.0
            f_blade, m_blade, gen, m_bb, gen_z, i_z, f_rel, m_rel, sw, mv, sw_z, mv_z, q_lag = lag_blade(
                bpk, e, ez, om, dirn, cq, sq, beta, beta_dot, zeta, zeta_dot, theta, u0_hub, ws, gs, ahub, ahub_acc,
                als, v1, m_stop, n_in, n_st, st[i, kb], rho, a_snd, af_data, af_grid, tl, scr, ph, inv_r, ph_poly,
                ph_mom,
            )
            if ph > 0:
                peters_he_project(rpi, weight, ph_trig, ph_mom, ph_tau)
            zdd = gen_z / i_z
            xdot[loff + k] = zeta_dot
            xdot[loff + nb + k] = zdd
            fin = sub(sub(fin, f_rel), scale(zdd, sw_z))
            mi = sub(sub(mi, m_rel), scale(zdd, mv_z))
            work[gen_off + dof] += sign * gen
            work[gen_off + nq + dof] += m_bb
            store_flap_share(work, W_BLADE * k, dof, sign, sw, mv)
            zeta_sum += zeta
            zeta_c += zeta * cp
            zeta_s += zeta * sp
            ssfn = 0.0  # the flap-only steps below do not run for a lagging blade
        elif ph > 0:
            # Peters-He: the induced velocity beyond the uniform mode per station, the loads' projections on its modes
            peters_he_blade_terms(rpi, x, soff, cq * ph_cw + sq * ph_sw, sq * ph_cw - cq * ph_sw, ph_trig, ph_poly)
            for t in range(PH_NPOLY):
                ph_mom[t] = 0.0
            sft, sfn, ssft, ssfn, smp = blade_element_sums_ph(
                n_in, n_st, st[i, kb], e, theta, a_t, b_t, a_w, b_w, om, cb, beta_dot, rho, a_snd, af_data, af_grid,
                tl, inv_r, ph, ph_poly, ph_mom, e, cb, cb, 0.0,
            )
            peters_he_project(rpi, weight, ph_trig, ph_mom, ph_tau)
            f_blade, m_blade = blade_aero_loads(sft, sfn, ssft, ssfn, smp, e, e_r, e_t, u, w, dirn)
            if usl != 0.0:
                m_blade = add(m_blade, scale(dirn * usl * sft, u))  # -d w x F: the in-plane force below the pin
        else:
            sft, sfn, ssft, ssfn, smp = blade_element_sums(
                n_in, n_st, st[i, kb], e, theta, a_t, b_t, a_w, b_w, om, cb, beta_dot, rho, a_snd, af_data, af_grid,
                tl, scr,
            )
            f_blade, m_blade = blade_aero_loads(sft, sfn, ssft, ssfn, smp, e, e_r, e_t, u, w, dirn)
            if usl != 0.0:
                m_blade = add(m_blade, scale(dirn * usl * sft, u))  # -d w x F: the in-plane force below the pin
        fa = add(fa, scale(weight, f_blade))
        ma = add(ma, scale(weight, m_blade))
        if n_in > 0:
            # stations inboard of the hinge: on the hub arm, at the precone, not flapping
            f_in, m_in = hub_arm_loads(
                cq, sq, bpk[B_PRECONE], dirn, coll, a_s, a_c, bpk[B_PITCH0], u0_hub, ws, e, v1, n_in, st[i, kb], om,
                rho, a_snd, af_data, af_grid, tl, scr,
            )
            fa = add(fa, scale(weight, f_in))
            ma = add(ma, scale(weight, m_in))
        beta_sum += beta
        beta_c += beta * cp
        beta_s += beta * sp
        if past > past_stop:
            past_stop = past

        if lag:
            # the transport loads that the body's constant inertia does not carry, as of the unlagged blade
            f_tv, m_tv = azimuth_varying_transport_loads(bpk[B_M], bpk[B_S], bpk[B_I], e, om, cq, sq, cb, sb, dirn, ws,
                                                         ahub, ahub_acc, als, gs)
            fin = add(fin, f_tv)
            mi = add(mi, m_tv)
        elif not quasi:
            # 4. inertial loads and 5. the blade's flap equation
            bm = bpk[B_M]
            bs = bpk[B_S]
            bi = bpk[B_I]
            gen, f_rel, m_rel, er_e = blade_flap_terms(bpk, e, om, e_r, e_t, u, w, h, ws, wxu, ahub, gs, beta,
                                                       beta_dot, cb, sb, ssfn, m_stop, ahub_acc, als, usl)
            work[gen_off + dof] += sign * gen
            work[gen_off + nq + dof] += bi + bm * usl * usl
            fin = sub(fin, f_rel)
            mi = sub(mi, m_rel)
            # the blade's transport loads that the body's constant inertia does not carry (2-bladed: 2/rev)
            f_tv, m_tv = azimuth_varying_transport_loads(bm, bs, bi, e, om, cq, sq, cb, sb, dirn, ws, ahub, ahub_acc,
                                                         als, gs)
            fin = add(fin, f_tv)
            mi = add(mi, m_tv)
            sw, mv = flap_share(bm, bs, bi, usl, er_e, u, w, h)
            store_flap_share(work, W_BLADE * k, dof, sign, sw, mv)
        elif qsf:
            # 4. inertial loads and 5. the flap equation of the quasi-statically flapping disc sample
            res, f_rel, m_rel = quasi_static_sample(
                bpk, e, om, e_r, e_t, u, w, h, ws, wxu, ahub, gs, beta, beta_dot, beta_ddot, cb, sb, ssfn, m_stop,
                ahub_acc, als, usl,
            )
            res0 += res / n_pos
            res1c += 2.0 * res * cp / n_pos
            res1s += 2.0 * res * sp / n_pos
            if past > 0.0:  # on a stop: the stop spring stiffens the flap equation there
                kn = bpk[B_KSTOP] / n_pos
                ks00 += kn
                ks0c += kn * cp
                ks0s += kn * sp
                kscc += kn * cp * cp
                kscs += kn * cp * sp
                ksss += kn * sp * sp
            fin = sub(fin, scale(weight, f_rel))
            mi = sub(mi, scale(weight, m_rel))

    if not quasi:
        # 5. flap equation: solve for q'', then add the blades' beta'' shares to the hub inertial loads
        solve_flap(work, gen_off, nq, soff + ni - 1, x, xdot)
        fin, mi = flap_acceleration_loads(work, gen_off, nb, fin, mi)
    elif qsf:
        quasi_static_flap_rates(rpi, x, qoff, res0, res1c, res1s, bp[i, 0, B_I], om, rho,
                                (ks00, ks0c, ks0s, kscc, kscs, ksss), xdot)

    # 6. thrust and inflow
    thrust = rotor_thrust(fa)
    if ph > 0:
        o_v1s, o_v1c, chi = peters_he_rates(rpi, x, soff, thrust, ph_tau, vs, rho, dirn, ph_scr, xdot)
    else:
        o_v1s, o_v1c, chi = inflow_rates(rpi, x, soff, thrust, ma, vs, rho, dirn, xdot)
    torque = dirn * ma[2]  # aerodynamic torque opposing rotation (rotation vector is -dir z_s)

    # 7. hub loads (every rotor's own torque about its own shaft included; the drivetrain's reaction is
    # added by the caller)
    f_hub = add(fa, fin)
    m_hub = add(ma, mi)
    f_b, m_b = hub_loads_on_body(rpi, f_hub, m_hub, r_h)

    o = int(rpi[R_OOFF])
    y[o + RO_THRUST] = thrust
    y[o + RO_TORQUE] = torque
    y[o + RO_POWER] = torque * om
    y[o + RO_VI] = v0
    y[o + RO_VIS] = o_v1s
    y[o + RO_VIC] = o_v1c
    y[o + RO_CHI] = chi
    y[o + RO_STOP] = past_stop
    if quasi and not qsf:
        y[o + RO_BETA0] = bp[i, 0, B_PRECONE]
        y[o + RO_BETA1C] = 0.0
        y[o + RO_BETA1S] = 0.0
    else:
        y[o + RO_BETA0] = beta_sum / n_pos
        y[o + RO_BETA1C] = 2.0 * beta_c / n_pos
        y[o + RO_BETA1S] = 2.0 * beta_s / n_pos
    for m in range(3):
        y[o + RO_F + m] = f_b[m]
        y[o + RO_M + m] = m_b[m]
    if lag:
        y[o + RL_ZETA0] = zeta_sum / nb
        y[o + RL_ZETA1C] = 2.0 * zeta_c / nb
        y[o + RL_ZETA1S] = 2.0 * zeta_s / nb
    return f_b[0], f_b[1], f_b[2], m_b[0], m_b[1], m_b[2], dirn * m_hub[2]
