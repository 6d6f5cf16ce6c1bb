"""Fuselage aerodynamics: drag areas or coefficient tables in angle of attack and sideslip (compiled kernel).

With V the air-relative velocity of the fuselage reference point in body axes (rotor wash included,
:func:`rotortrim.model.inflow.rotor_wash`), q = rho |V|^2 / 2, q_xz = rho (V_x^2 + V_z^2) / 2,
alpha = atan2(V_z, V_x) and beta = asin(V_y / |V|) (Padfield, Helicopter Flight Dynamics, section 3.2.3):

**drag areas** (``model = "drag_area"``): each body-axis force is a drag on its own velocity component,
with the Munk-type moments

    F_i = -(rho/2) f_i V_i |V_i|       (i = x, y, z; quadratic in the component: no lift slope at small
                                        angles, the full plan-area drag at 90 deg)
    M   =  q V_m sin(2 alpha)          (nose-up with angle of attack for V_m > 0: Munk, unstable)
    N   = -q V_n sin(2 beta)           (nose away from the wind for V_n > 0)

**coefficient tables** (``model = "coefficients"``): the way published helicopter models give them,
forces per unit dynamic pressure and reference area S, moments per unit q S l, the longitudinal ones
functions of alpha (with the dynamic pressure of the x-z plane, so they fade out in pure sideways flow),
the lateral ones functions of beta:

    X = q_xz S C_X(alpha),  Z = q_xz S C_Z(alpha),  M = q_xz S l C_M(alpha)
    Y = q S C_Y(beta),      L = q S l C_L(beta),    N = q S l C_N(beta)

The tables are packed as airfoil tables (one Mach number) and read with the same O(1) lookup.

**Parasite drag items** (``hub_drag_area_m2``, ``gear_drag_area_m2``; both forms): the airframe's drag outside
the fuselage data, the rotor hub and mast and the landing gear, each a flat-plate area f at its own point r_i
(from the CG) in the air velocity there, V_i = V_body + omega x r_i (no rotor wash: the hub sits in the disc
plane, the skids' download in hover is left to the fuselage's own data), as in every performance method's
equivalent flat-plate area (Prouty, Helicopter Performance, Stability and Control, ch. 4):

    F_i = -(rho/2) f_i |V_i| V_i,    M_i = r_i x F_i

They are added to the fuselage's loads (its outputs ``fuselage.fx`` ... ``mz``); an area of 0 adds nothing.
"""

import math

from rotortrim._jit import njit
from rotortrim.model.airfoil_lookup import airfoil_coefficients
from rotortrim.model.angles import atan2_fast
from rotortrim.model.inflow import rotor_wash
from rotortrim.model.layout import (
    F_FX,
    F_FY,
    F_FZ,
    F_GEAR,
    F_GEARP,
    F_HUB,
    F_HUBP,
    F_L,
    F_MODEL,
    F_POS,
    F_S,
    F_TA,
    F_TB,
    F_VOLM,
    F_VOLN,
    F_WASH,
    F_WASHK,
    F_WTAB,
    F_WVORTEX,
)
from rotortrim.model.vec import add, cross, sub


# _nrt=False: allocation-free, so no reference counting of its array views (docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def fuselage_loads(fpi, x, rp, vb, wb, rho, af_data, af_grid):
    """Force [N] and moment about the CG [N m], body axes, of the fuselage described by row ``fpi``.

    ``x`` the state (for the rotor wash), ``rp`` the rotor rows, ``vb``, ``wb`` body velocity [m/s] and
    rates [rad/s], ``rho`` density [kg/m^3], ``af_data``, ``af_grid`` the packed tables.
    """
    r_f = (fpi[F_POS], fpi[F_POS + 1], fpi[F_POS + 2])
    fx, fy, fz, mx, my, mz = _body_loads(fpi, x, rp, vb, wb, rho, af_data, af_grid, r_f)
    for col, pcol in ((F_HUB, F_HUBP), (F_GEAR, F_GEARP)):
        if fpi[col] > 0.0:
            r_i = (fpi[pcol], fpi[pcol + 1], fpi[pcol + 2])
            v = add(vb, cross(wb, r_i))
            k = -0.5 * rho * fpi[col] * math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            f = (k * v[0], k * v[1], k * v[2])
            m = cross(r_i, f)
            fx, fy, fz = fx + f[0], fy + f[1], fz + f[2]
            mx, my, mz = mx + m[0], my + m[1], mz + m[2]
    return fx, fy, fz, mx, my, mz


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _body_loads(fpi, x, rp, vb, wb, rho, af_data, af_grid, r_f):
    """The fuselage body's own force [N] and moment about the CG [N m] (drag areas or tables; module
    docstring), ``r_f`` its reference point from the CG [m]."""
    wash = rotor_wash(x, rp, int(fpi[F_WASH]), fpi[F_WASHK], r_f, vb, wb, 0.0, fpi,
                      F_WTAB if fpi[F_WVORTEX] > 0.5 else -1)
    v = sub(add(vb, cross(wb, r_f)), wash)
    v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if v2 < 1e-12:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    q = 0.5 * rho * v2
    vxz2 = v[0] * v[0] + v[2] * v[2]
    if fpi[F_MODEL] > 0.5:
        s_ref = fpi[F_S]
        l_ref = fpi[F_L]
        alpha = atan2_fast(v[2], v[0])  # within 3 ulp of math.atan2 (model/angles.py)
        # asin(v_y / |v|) as atan2(v_y, |v_xz|): the same angle, without the library's asin (to 3 ulp)
        beta = atan2_fast(v[1], math.sqrt(vxz2))
        cx, cz, cm = airfoil_coefficients(af_data, af_grid, int(fpi[F_TA]), alpha, 0.0)
        cy, cl, cn = airfoil_coefficients(af_data, af_grid, int(fpi[F_TB]), beta, 0.0)
        qa = 0.5 * rho * vxz2 * s_ref
        qb = q * s_ref
        f = (qa * cx, qb * cy, qa * cz)
        m = add(cross(r_f, f), (qb * l_ref * cl, qa * l_ref * cm, qb * l_ref * cn))
        return f[0], f[1], f[2], m[0], m[1], m[2]
    k = -0.5 * rho
    f = (k * fpi[F_FX] * v[0] * abs(v[0]), k * fpi[F_FY] * v[1] * abs(v[1]), k * fpi[F_FZ] * v[2] * abs(v[2]))
    sin2a = 2.0 * v[0] * v[2] / vxz2 if vxz2 > 1e-12 else 0.0
    sin2b = 2.0 * v[1] * math.sqrt(vxz2) / v2
    m = add(cross(r_f, f), (0.0, q * fpi[F_VOLM] * sin2a, -q * fpi[F_VOLN] * sin2b))
    return f[0], f[1], f[2], m[0], m[1], m[2]
