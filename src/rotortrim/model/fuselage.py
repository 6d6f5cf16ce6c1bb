"""Fuselage aerodynamics: drag areas along the body axes and Munk-type moments (compiled kernel).

With V the air-relative velocity of the fuselage reference point in body axes (rotor wash included),
q = rho |V|^2 / 2, alpha = atan2(V_z, V_x) and sin(beta) = V_y / |V|:

    F_i = -(rho/2) f_i |V| V_i          (i = x, y, z; equals -q f along a single axis)
    M   =  q V_m sin(2 alpha)            (nose-up with angle of attack for V_m > 0: Munk, unstable)
    N   = -q V_n sin(2 beta)             (nose away from the wind for V_n > 0)
"""

import math

from numba import njit

from rotortrim.model.inflow import rotor_wash
from rotortrim.model.layout import F_FX, F_FY, F_FZ, F_POS, F_VOLM, F_VOLN, F_WASH, F_WASHK
from rotortrim.model.vec import add, cross, scale


@njit(cache=True, error_model="numpy")
def fuselage_loads(fpi, x, rp, vb, wb, rho):
    """Force [N] and moment about the CG [N m], body axes, of the fuselage described by row ``fpi``."""
    r_f = (fpi[F_POS], fpi[F_POS + 1], fpi[F_POS + 2])
    wash = rotor_wash(x, rp, int(fpi[F_WASH]), fpi[F_WASHK])
    v = add(add(vb, cross(wb, r_f)), scale(-1.0, wash))
    v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if v2 < 1e-12:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    vm = math.sqrt(v2)
    k = -0.5 * rho * vm
    f = (k * fpi[F_FX] * v[0], k * fpi[F_FY] * v[1], k * fpi[F_FZ] * v[2])
    q = 0.5 * rho * v2
    vxz2 = v[0] * v[0] + v[2] * v[2]
    sin2a = 2.0 * v[0] * v[2] / vxz2 if vxz2 > 1e-12 else 0.0
    sin2b = 2.0 * v[1] * math.sqrt(vxz2) / v2
    m = add(cross(r_f, f), (0.0, q * fpi[F_VOLM] * sin2a, -q * fpi[F_VOLN] * sin2b))
    return f[0], f[1], f[2], m[0], m[1], m[2]
