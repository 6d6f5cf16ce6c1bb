"""International Standard Atmosphere (ISO 2533), troposphere and lower stratosphere (0-20 km).

This module imports nothing from the package: every layer may use it (the flight condition,
:mod:`rotortrim.condition`, reads it).
"""

from __future__ import annotations

import math

G0_M_S2 = 9.80665
R_AIR_J_KGK = 287.05287
GAMMA_AIR = 1.4
T0_K = 288.15
P0_PA = 101325.0
LAPSE_K_M = -0.0065
TROPOPAUSE_M = 11000.0
MAX_ALTITUDE_M = 20000.0


def isa(altitude_m: float, temperature_offset_K: float = 0.0) -> tuple[float, float, float, float]:
    """Density [kg/m^3], pressure [Pa], temperature [K] and speed of sound [m/s] at a geopotential altitude.

    Parameters
    ----------
    altitude_m : float
        Geopotential altitude [m], -500 to 20000 (troposphere with its lapse rate, isothermal above
        11000 m).
    temperature_offset_K : float, optional
        Shift of the temperature profile [K] (ISA+dT) at the ISA pressure. Default 0.

    Returns
    -------
    (float, float, float, float)
        ``(rho [kg/m^3], p [Pa], T [K], a [m/s])``.

    Raises
    ------
    ValueError
        For an altitude outside -500..20000 m (or not finite), or an offset that makes T <= 0 K.
    """

    if not math.isfinite(altitude_m) or not (-500.0 <= altitude_m <= MAX_ALTITUDE_M):
        raise ValueError(f"altitude_m = {altitude_m}: must be between -500 and {MAX_ALTITUDE_M:.0f} m")
    if altitude_m <= TROPOPAUSE_M:
        t_isa = T0_K + LAPSE_K_M * altitude_m
        p = P0_PA * (t_isa / T0_K) ** (-G0_M_S2 / (LAPSE_K_M * R_AIR_J_KGK))
    else:
        t11 = T0_K + LAPSE_K_M * TROPOPAUSE_M
        p11 = P0_PA * (t11 / T0_K) ** (-G0_M_S2 / (LAPSE_K_M * R_AIR_J_KGK))
        t_isa = t11
        p = p11 * math.exp(-G0_M_S2 * (altitude_m - TROPOPAUSE_M) / (R_AIR_J_KGK * t11))
    t = t_isa + temperature_offset_K
    if t <= 0.0:
        raise ValueError(f"temperature_offset_K = {temperature_offset_K}: gives a temperature {t:.1f} K <= 0")
    rho = p / (R_AIR_J_KGK * t)
    return rho, p, t, speed_of_sound(t)


def speed_of_sound(temperature_K: float) -> float:
    """Speed of sound [m/s] of dry air at ``temperature_K``."""
    return math.sqrt(GAMMA_AIR * R_AIR_J_KGK * temperature_K)
