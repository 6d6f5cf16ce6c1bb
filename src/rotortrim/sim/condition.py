"""Flight condition: air-relative velocity, attitude-dependent body velocity, environment."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotortrim.model import layout as L
from rotortrim.model.atmosphere import G0_M_S2, isa, speed_of_sound


@dataclass(frozen=True)
class FlightCondition:
    """A steady flight condition, heading north (psi = 0).

    Parameters
    ----------
    speed_m_s : horizontal airspeed along the flight path [m/s]
    lateral_m_s : horizontal airspeed to the right of the flight path [m/s]
    climb_m_s : rate of climb [m/s] (negative: descent)
    sideslip_deg : angle of the horizontal air-relative velocity to the right of the body's heading [deg]
        (wind from the right of the nose for positive values, as body v > 0)
    altitude_m : ISA altitude [m]; ignored for density when ``density_kg_m3`` is given
    density_kg_m3, temperature_K : optional overrides of the ISA values
    """

    speed_m_s: float = 0.0
    lateral_m_s: float = 0.0
    climb_m_s: float = 0.0
    sideslip_deg: float = 0.0
    altitude_m: float = 0.0
    density_kg_m3: float | None = None
    temperature_K: float | None = None

    def __post_init__(self):
        for name in ("speed_m_s", "lateral_m_s", "climb_m_s", "sideslip_deg", "altitude_m"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"FlightCondition.{name} = {v!r}: must be a finite number")
        if abs(self.sideslip_deg) > 90.0:
            raise ValueError(f"FlightCondition.sideslip_deg = {self.sideslip_deg}: must be within -90..90 deg")
        if self.density_kg_m3 is not None and not (0.0 < self.density_kg_m3 < 5.0):
            raise ValueError(f"FlightCondition.density_kg_m3 = {self.density_kg_m3}: must be in (0, 5) kg/m^3")
        if self.temperature_K is not None and not (100.0 < self.temperature_K < 400.0):
            raise ValueError(f"FlightCondition.temperature_K = {self.temperature_K}: must be in (100, 400) K")
        isa(self.altitude_m)  # range check

    def environment(self) -> np.ndarray:
        """``[density kg/m^3, speed of sound m/s, gravity m/s^2]`` (layout ``E_*``)."""
        rho, _, t, a = isa(self.altitude_m)
        if self.temperature_K is not None:
            t = self.temperature_K
            a = speed_of_sound(t)
            if self.density_kg_m3 is None:
                rho = rho * isa(self.altitude_m)[2] / t  # same pressure, other temperature
        if self.density_kg_m3 is not None:
            rho = self.density_kg_m3
        en = np.zeros(L.N_EN)
        en[L.E_RHO], en[L.E_SOUND], en[L.E_G] = rho, a, G0_M_S2
        return en

    def velocity_earth(self) -> np.ndarray:
        """Air-relative velocity [m/s] in north-east-down axes (the body heads north)."""
        b = math.radians(self.sideslip_deg)
        v, vy = self.speed_m_s, self.lateral_m_s
        return np.array([v * math.cos(b) - vy * math.sin(b), v * math.sin(b) + vy * math.cos(b), -self.climb_m_s])

    def velocity_body(self, pitch_rad: float, roll_rad: float) -> np.ndarray:
        """Air-relative velocity [m/s] in body axes at the given attitude (heading zero)."""
        ve = self.velocity_earth()
        cph, sph = math.cos(roll_rad), math.sin(roll_rad)
        cth, sth = math.cos(pitch_rad), math.sin(pitch_rad)
        # C_be for psi = 0 (transpose of earth-from-body)
        c_be = np.array(
            [
                [cth, 0.0, -sth],
                [sph * sth, cph, sph * cth],
                [cph * sth, -sph, cph * cth],
            ]
        )
        return c_be @ ve

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}
