"""Uniform rotor inflow: Glauert's momentum balance, its first-order lag, and the wash it casts.

Each rotor carries one induced velocity v_i [m/s] along +z_s (the shaft frame's z, away from the thrust).
With V_xy the hub's in-plane air speed and V_c = -V_z,s its climb speed through the disc, Glauert's
momentum balance is

    T = 2 rho A v_i sqrt(V_xy^2 + (V_c + v_i)^2)

The kernel does not solve it: v_i is a state that relaxes towards it with the apparent mass of Pitt &
Peters' uniform mode, m_app = (8/3) rho R^3 (Pitt & Peters 1981),

    m_app dv_i/dt = T - 2 rho A v_i sqrt(V_xy^2 + (V_c + v_i)^2)

:func:`glauert_inflow` (Python) solves the balance itself, for the starting inflow of a run.
:func:`rotor_wash` is the velocity a fraction of a rotor's v_i adds at the fuselage or a surface.
"""

import math

from numba import njit

from rotortrim.model.layout import R_C, R_SOFF


@njit(cache=True, inline="always")
def inflow_rate(thrust, vi, vs, rho, area, v_app):
    """dv_i/dt [m/s^2] of the lagged Glauert balance; ``vs`` the hub velocity in the shaft frame [m/s],
    ``area`` the disc area [m^2], ``v_app`` the apparent-mass volume 8 R^3 / 3 [m^3]."""
    v_c = -vs[2]
    v_t = math.sqrt(vs[0] * vs[0] + vs[1] * vs[1] + (v_c + vi) * (v_c + vi))  # air speed through the disc
    return (thrust - 2.0 * rho * area * v_t * vi) / (rho * v_app)


@njit(cache=True, inline="always")
def rotor_wash(x, rp, irotor, factor):
    """Air velocity [m/s, body axes] that a fraction ``factor`` of rotor ``irotor``'s induced velocity adds."""
    if irotor < 0 or factor == 0.0:
        return (0.0, 0.0, 0.0)
    vi = factor * x[int(rp[irotor, R_SOFF])]
    c = rp[irotor]
    return (vi * c[R_C + 2], vi * c[R_C + 5], vi * c[R_C + 8])  # v_i along z_s, in body axes: C_bs[:, 2]


def glauert_inflow(thrust_N: float, rho: float, area_m2: float, v_shaft) -> float:
    """Uniform induced velocity [m/s] solving v_i = T / (2 rho A sqrt(V_xy^2 + (V_c + v_i)^2)) (Glauert).

    Newton iteration on the residual, started from the hover value plus the climb (monotonic for T > 0,
    V_c + v_i > 0).

    Parameters
    ----------
    thrust_N : float
        Rotor thrust T [N] along the thrust direction (-z of the shaft frame); T <= 0 gives 0.
    rho : float
        Air density [kg/m^3].
    area_m2 : float
        Disc area A = pi R^2 [m^2].
    v_shaft : array_like, shape (3,)
        The hub's air-relative velocity [m/s] in the shaft frame (z along the shaft, away from the
        thrust), so the climb velocity through the disc is V_c = -v_shaft[2].

    Returns
    -------
    float
        The induced velocity v_i [m/s] along +z of the shaft frame (>= 0).
    """

    v_xy2 = float(v_shaft[0] ** 2 + v_shaft[1] ** 2)
    v_c = -float(v_shaft[2])
    if thrust_N <= 0.0:
        return 0.0
    k = thrust_N / (2.0 * rho * area_m2)
    v = max(math.sqrt(k), k / max(math.sqrt(v_xy2), 1e-9)) if v_xy2 > 0 else math.sqrt(k)
    v = max(v, -v_c + 1e-3) if v_c < 0 else v
    for _ in range(100):
        vt = math.sqrt(v_xy2 + (v_c + v) ** 2)
        f = v * vt - k
        df = vt + v * (v_c + v) / vt
        dv = -f / df
        v = max(v + dv, 0.5 * v)
        if abs(dv) < 1e-12 * max(1.0, v):
            break
    return v
