"""Lifting surface (stabiliser, fin, wing) in its own frame, from a tabulated airfoil (compiled kernel).

Surface frame: x along the chord (forward), y along the span, z completing the right-handed set (lift at
positive angle of attack along -z). With V the surface's air-relative velocity in that frame, only its
x-z part counts (sweep independence): alpha = atan2(V_z, V_x), q = rho (V_x^2 + V_z^2)/2,

    C_L = c_l(alpha_e, M),  alpha_e = alpha - kappa C_L,  C_D = c_d(alpha_e, M) + k_i C_L^2,  k_i = 1/(pi e AR)

(lifting line: the sections work at the geometric angle less the induced angle kappa C_L, and the induced
drag), lift normal to V and drag along -V in the x-z plane, and the section pitching moment q S c c_m(alpha_e)
about the surface's y axis. kappa (:func:`rotortrim.model.pack.induced_angle_factor`) makes the linear range
the finite-span slope k_L a_0 (k_L = AR/(AR+2), or a / a_0 where a definition gives the surface's slope a,
as published models do; a_0 the table's slope at zero angle of attack). Beyond it the lift is the table's:
C_L,max is the table's c_l,max at the surface's Mach number, reached at the section's stall angle plus
kappa c_l,max, and the post-stall lift is the table's at alpha_e (:func:`lifting_line_coefficients`).
Rotor wash: :func:`rotortrim.model.inflow.rotor_wash`
(only while the skewed wake reaches the surface). Control deflection: the pilot controls u turn the surface
(all-moving: a rudder or elevator) by delta = m @ u nose up about its span (``mixing`` of the definition), the
same as ``delta`` more incidence. Scheduled incidence (a stabilator's schedule, ``schedule_*`` of the
definition): delta gains clamp(T(V_eq, collective) + k_q q, lo, hi), T bilinear in the equivalent airspeed
V_eq = |V| sqrt(rho / rho_0) of the air-relative body velocity (the air-data sensors' airspeed) and the
``collective`` control, constant beyond its breakpoints (:func:`scheduled_incidence`).
"""

import math

from rotortrim._jit import njit
from rotortrim.atmosphere import RHO0_KG_M3
from rotortrim.model.airfoil_lookup import airfoil_coefficients
from rotortrim.model.angles import atan2_fast, cos_sin_near
from rotortrim.model.inflow import rotor_wash
from rotortrim.model.layout import (
    N_U,
    P_AF,
    P_AREA,
    P_C,
    P_CHORD,
    P_KALPHA,
    P_KIND,
    P_MIXM,
    P_MIXN,
    P_POS,
    P_SCHC,
    P_SCHHI,
    P_SCHLO,
    P_SCHM,
    P_SCHN,
    P_SCHQ,
    P_SCHT,
    P_SCHV,
    P_WASH,
    P_WASHK,
    P_WTAB,
    P_WVORTEX,
    U_COLL,
)
from rotortrim.model.vec import add, cross, mat_t_vec, mat_vec, sub

#: Bound on |c_l| of any table (limits.AIRFOIL "airfoil.cl"): the root of alpha_e + kappa c_l(alpha_e) = alpha
#: lies within alpha -+ |kappa| CL_BOUND.
CL_BOUND = 5.0


@njit(cache=True, inline="always")
def lifting_line_coefficients(af_data, af_grid, itab, alpha, mach, kappa):
    """(c_l, c_d, c_m) of table ``itab`` at the effective angle alpha_e [rad] that solves the lifting-line
    equation g(alpha_e) = alpha_e + kappa c_l(alpha_e, M) - alpha = 0 (module docstring), so C_L = c_l(alpha_e).

    g changes sign over [alpha - |kappa| B, alpha + |kappa| B] (B = :data:`CL_BOUND` >= |c_l|): secant steps
    from alpha, kept inside the shrinking bracket and replaced by bisection where they would leave it, to
    1e-13 rad. The table is linear between its points, so two points on one piece give its root exactly (2-4
    lookups below stall). Where the post-stall lift falls faster than 1 / kappa per radian the equation has
    several roots (the finite wing's stall hysteresis); the search returns one of them, the same for the same
    input. No allocation.
    """
    x = alpha
    cl, cd, cm = airfoil_coefficients(af_data, af_grid, itab, x, mach)
    if kappa == 0.0:
        return cl, cd, cm
    g = kappa * cl
    lo = alpha - abs(kappa) * CL_BOUND
    hi = alpha + abs(kappa) * CL_BOUND
    x_prev = x
    g_prev = g
    x_next = alpha - kappa * cl  # a fixed-point step: the root itself where the lift is flat
    for _ in range(100):
        if g == 0.0:
            break
        if g > 0.0:
            hi = x
        else:
            lo = x
        if not lo < x_next < hi:
            x_next = 0.5 * (lo + hi)
        if abs(x_next - x) <= 1e-13:
            break
        x_prev = x
        g_prev = g
        x = x_next
        cl, cd, cm = airfoil_coefficients(af_data, af_grid, itab, x, mach)
        g = x + kappa * cl - alpha
        x_next = x - g * (x - x_prev) / (g - g_prev) if g != g_prev else 0.5 * (lo + hi)
    return cl, cd, cm


@njit(cache=True, inline="always")
def surface_frame_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, deflected, delta):
    """:func:`surface_loads` of the surface turned by ``delta`` [rad] about its span when ``deflected`` (a
    compile-time constant at each of its two call sites, so the undeflected surface carries no rotation)."""
    r_s = (spi[P_POS], spi[P_POS + 1], spi[P_POS + 2])
    wash = rotor_wash(x, rp, int(spi[P_WASH]), spi[P_WASHK], r_s, vb, wb, 0.0, spi, P_WTAB if spi[P_WVORTEX] > 0.5 else -1)
    v = mat_t_vec(spi, P_C, sub(add(vb, cross(wb, r_s)), wash))
    cd_ = 1.0
    sd_ = 0.0
    if deflected:
        # the deflected frame is the surface frame turned by delta about its y axis (rot_y(delta), x towards -z)
        cd_, sd_ = cos_sin_near(delta)  # within 1 ulp of the library's (model/angles.py)
        v = (cd_ * v[0] - sd_ * v[2], v[1], sd_ * v[0] + cd_ * v[2])
    vxz2 = v[0] * v[0] + v[2] * v[2]
    if vxz2 < 1e-12:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    vm = math.sqrt(vxz2)
    alpha = atan2_fast(v[2], v[0])  # within 3 ulp of math.atan2 (model/angles.py)
    c_l, cd, cm = lifting_line_coefficients(af_data, af_grid, int(spi[P_AF]), alpha, vm / a_snd, spi[P_KALPHA])
    qs = 0.5 * rho * vxz2 * spi[P_AREA]
    lift = qs * c_l
    drag = qs * (cd + spi[P_KIND] * c_l * c_l)
    f_s = ((lift * v[2] - drag * v[0]) / vm, 0.0, (-lift * v[0] - drag * v[2]) / vm)
    if deflected:
        f_s = (cd_ * f_s[0] + sd_ * f_s[2], 0.0, -sd_ * f_s[0] + cd_ * f_s[2])
    f = mat_vec(spi, P_C, f_s)
    m = add(cross(r_s, f), mat_vec(spi, P_C, (0.0, qs * spi[P_CHORD] * cm, 0.0)))
    return f[0], f[1], f[2], m[0], m[1], m[2]


@njit(cache=True, inline="always")
def _bracket(spi, off, n, x):
    """(i, t): x lies a fraction t of the way from breakpoint i to i + 1 of the n increasing breakpoints at
    ``spi[off:off + n]``, t clamped to 0..1 beyond the ends (n = 1: (0, 0))."""
    if n < 2 or x <= spi[off]:
        return 0, 0.0
    if x >= spi[off + n - 1]:
        return n - 2, 1.0
    i = 0
    while i < n - 2 and x >= spi[off + i + 1]:
        i += 1
    return i, (x - spi[off + i]) / (spi[off + i + 1] - spi[off + i])


@njit(cache=True, inline="always")
def scheduled_incidence(spi, vb, wb, rho, u_ctrl):
    """The scheduled incidence [rad] of surface row ``spi``: the table ``P_SCHT`` bilinear in the equivalent
    airspeed |vb| sqrt(rho / rho_0) [m/s] and the collective control ``u_ctrl[U_COLL]`` [rad] (constant beyond
    the breakpoints), plus ``P_SCHQ`` times the pitch rate ``wb[1]``, clamped to ``P_SCHLO..P_SCHHI``
    (:meth:`rotortrim.aircraft.definition.Surface.scheduled_incidence_deg` is its reference). No allocation."""
    v_eq = math.sqrt((vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]) * rho / RHO0_KG_M3)
    nv = int(spi[P_SCHN])
    nc = int(spi[P_SCHM])
    m = nc if nc > 0 else 1
    iv, tv = _bracket(spi, P_SCHV, nv, v_eq)
    iv1 = iv + 1 if nv > 1 else iv
    ic, tc = _bracket(spi, P_SCHC, nc, u_ctrl[U_COLL])
    ic1 = ic + 1 if nc > 1 else ic
    t00 = spi[P_SCHT + iv * m + ic]
    t10 = spi[P_SCHT + iv1 * m + ic]
    t01 = spi[P_SCHT + iv * m + ic1]
    t11 = spi[P_SCHT + iv1 * m + ic1]
    value = (1.0 - tv) * ((1.0 - tc) * t00 + tc * t01) + tv * ((1.0 - tc) * t10 + tc * t11) + spi[P_SCHQ] * wb[1]
    if value < spi[P_SCHLO]:
        value = spi[P_SCHLO]
    if value > spi[P_SCHHI]:
        value = spi[P_SCHHI]
    return value


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def deflected_surface_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, u_ctrl):
    """:func:`surface_loads` of a surface that the controls turn (``P_MIXN`` > 0) or a schedule turns
    (``P_SCHN`` > 0): deflection m @ u [rad] plus the :func:`scheduled_incidence`. Compiled on its own, so
    that the loads of a fixed surface stay as small as before."""
    delta = 0.0
    for j in range(N_U):
        delta += spi[P_MIXM + j] * u_ctrl[j]
    if spi[P_SCHN] > 0.0:
        delta += scheduled_incidence(spi, vb, wb, rho, u_ctrl)
    return surface_frame_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, True, delta)


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def surface_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, u_ctrl):
    """Force [N] and moment about the CG [N m], body axes, of the surface described by row ``spi``.

    ``x`` the state (for the rotor wash), ``rp`` the rotor rows, ``vb``, ``wb`` body velocity [m/s] and rates
    [rad/s], ``rho`` density [kg/m^3], ``a_snd`` speed of sound [m/s], ``af_data``, ``af_grid`` the tables,
    ``u_ctrl`` the pilot controls [rad] (the deflection ``P_MIXM`` @ u).
    """
    if spi[P_MIXN] > 0.0 or spi[P_SCHN] > 0.0:
        return deflected_surface_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, u_ctrl)
    return surface_frame_loads(spi, x, rp, vb, wb, rho, a_snd, af_data, af_grid, False, 0.0)
