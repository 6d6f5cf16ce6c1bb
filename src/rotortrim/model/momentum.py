"""Glauert's momentum balance of a rotor disc, in Python: the starting inflow of a run.

The kernels' own inflow (uniform and Pitt-Peters, relaxed with their apparent mass) is in
:mod:`rotortrim.model.inflow`; this module has no kernels, so the trim problem that starts its runs here
imports no numba (:mod:`rotortrim._jit`, rule 4).
"""

from __future__ import annotations

import math

__all__ = ["glauert_inflow"]


def glauert_inflow(thrust_N: float, rho: float, area_m2: float, v_shaft, kappa: float = 1.0) -> float:
    """Uniform induced velocity [m/s] solving the uniform model's balance (:mod:`rotortrim.model.inflow`):
    v = kappa v_m with v_m = T / (2 rho A sqrt(V_xy^2 + (V_c + v_m)^2)) (Glauert).

    Newton iteration on the residual, started from the hover value plus the climb (monotonic for T > 0,
    V_c + v_m > 0).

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
    kappa : float, optional
        Induced-power factor (dimensionless; 1: ideal momentum theory).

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
    return kappa * v
