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


# --- airspeeds: true, equivalent, calibrated -------------------------------------------------------------
RHO0_KG_M3 = P0_PA / (R_AIR_J_KGK * T0_K)  # ISA sea-level density, 1.2250 kg/m^3
_EXP = GAMMA_AIR / (GAMMA_AIR - 1.0)  # 3.5
_HALF = (GAMMA_AIR - 1.0) / 2.0  # 0.2


def _impact_pressure(speed_m_s: float, p_pa: float, a_m_s: float) -> float:
    """Subsonic isentropic impact pressure q_c = p [(1 + 0.2 M^2)^3.5 - 1] of air at pressure ``p_pa`` moving at
    ``speed_m_s`` (speed of sound ``a_m_s``)."""
    mach = speed_m_s / a_m_s
    if not mach < 1.0:
        raise ValueError(f"airspeed {speed_m_s:g} m/s is Mach {mach:.3g}: the pitot formula here is subsonic")
    return p_pa * ((1.0 + _HALF * mach * mach) ** _EXP - 1.0)


def _speed_of_impact(qc_pa: float, p_pa: float, a_m_s: float) -> float:
    """The subsonic airspeed whose impact pressure at pressure ``p_pa`` (speed of sound ``a_m_s``) is ``qc_pa``
    (the inverse of :func:`_impact_pressure`)."""
    mach2 = ((qc_pa / p_pa + 1.0) ** (1.0 / _EXP) - 1.0) / _HALF
    if not mach2 < 1.0:
        raise ValueError(f"impact pressure {qc_pa:.6g} Pa is supersonic (Mach {math.sqrt(mach2):.3g}) at "
                         f"{p_pa:.6g} Pa: the pitot formula here is subsonic")
    return a_m_s * math.sqrt(mach2)


def true_airspeed(speed_m_s: float, kind: str, density_kg_m3: float, temperature_K: float) -> float:
    """The true airspeed [m/s] of an airspeed ``speed_m_s`` [m/s] of ``kind`` in air of density
    ``density_kg_m3`` [kg/m^3] and temperature ``temperature_K`` [K] (its static pressure from the gas law,
    p = rho R T).

    * ``"tas"``: true airspeed, returned as it is;
    * ``"eas"``: equivalent airspeed, the speed at sea-level density with the same dynamic pressure:
      ``TAS = EAS sqrt(rho0 / rho)``;
    * ``"cas"``: calibrated airspeed, what a pitot-static indicator calibrated to the ISA at sea level shows:
      the speed whose subsonic isentropic impact pressure at ``p0``, ``a0`` equals that of the true airspeed
      at ``p``, ``a``: ``q_c = p0 [(1 + 0.2 (CAS/a0)^2)^3.5 - 1] = p [(1 + 0.2 (TAS/a)^2)^3.5 - 1]``.

    The sign is kept (a negative speed: backward flight). Raises ``ValueError`` for an unknown kind or a
    supersonic speed.
    """
    if kind == "tas":
        return speed_m_s
    if kind == "eas":
        return speed_m_s * math.sqrt(RHO0_KG_M3 / density_kg_m3)
    if kind != "cas":
        raise ValueError(f"airspeed kind {kind!r}: unknown; allowed: tas, cas, eas")
    qc = _impact_pressure(abs(speed_m_s), P0_PA, speed_of_sound(T0_K))
    p = density_kg_m3 * R_AIR_J_KGK * temperature_K
    return math.copysign(_speed_of_impact(qc, p, speed_of_sound(temperature_K)), speed_m_s)


def airspeeds(tas_m_s: float, density_kg_m3: float, temperature_K: float) -> dict[str, float]:
    """The calibrated and equivalent airspeeds [m/s] of the true airspeed ``tas_m_s`` [m/s] in air of density
    ``density_kg_m3`` [kg/m^3] and temperature ``temperature_K`` [K] (the inverse of :func:`true_airspeed`):
    ``{"cas": ..., "eas": ...}``."""
    p = density_kg_m3 * R_AIR_J_KGK * temperature_K
    qc = _impact_pressure(abs(tas_m_s), p, speed_of_sound(temperature_K))
    return {"cas": math.copysign(_speed_of_impact(qc, P0_PA, speed_of_sound(T0_K)), tas_m_s),
            "eas": tas_m_s * math.sqrt(density_kg_m3 / RHO0_KG_M3)}
