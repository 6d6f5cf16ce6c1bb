"""Flight condition: air-relative velocity, attitude-dependent body velocity, environment."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from rotortrim import limits
from rotortrim.model import layout as L
from rotortrim.model.atmosphere import G0_M_S2, isa, speed_of_sound

#: The fields of :class:`FlightCondition` that are always numbers, and those that may be ``None``.
_NUMBER_FIELDS = ("speed_m_s", "lateral_speed_m_s", "climb_m_s", "sideslip_deg", "altitude_m")
_OPTIONAL_FIELDS = ("density_kg_m3", "temperature_K")


def real_number(value, name: str) -> float:
    """``value`` as a finite float (in whatever unit ``name`` carries): any real number (Python or numpy
    scalar) but a bool or a string.

    Raises ``TypeError`` for a value that is not a real number and ``ValueError`` for a non-finite one,
    each naming ``name``, the value and what is allowed.
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} = {value!r}: must be a real number, not {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r}: must be a finite number")
    return v


@dataclass(frozen=True)
class FlightCondition:
    """A steady flight condition, heading north (psi = 0).

    Any real number is accepted (``int``, ``float``, numpy scalars) and stored as ``float``; a bool, a
    string or a non-finite value is an error that names the field.

    Parameters
    ----------
    speed_m_s : float
        Horizontal airspeed along the flight path [m/s].
    lateral_speed_m_s : float
        Horizontal airspeed to the right of the flight path [m/s].
    climb_m_s : float
        Rate of climb [m/s] (negative: descent).
    sideslip_deg : float
        Angle of the horizontal air-relative velocity to the right of the body's heading [deg]
        (wind from the right of the nose for positive values, as body v > 0), within -90..90.
    altitude_m : float
        ISA altitude [m], -500..20000; ignored for density when ``density_kg_m3`` is given.
    density_kg_m3, temperature_K : float, optional
        Overrides of the ISA density [kg/m^3] and temperature [K].

    Every field has a physical range (:data:`rotortrim.limits.CONDITION`: speeds within -150..150 m/s,
    climb within -50..50 m/s, density 0.05..2 kg/m^3, temperature 150..350 K ...); a value outside it is a
    ``ValueError`` naming the field, the range and why.
    """

    speed_m_s: float = 0.0
    lateral_speed_m_s: float = 0.0
    climb_m_s: float = 0.0
    sideslip_deg: float = 0.0
    altitude_m: float = 0.0
    density_kg_m3: float | None = None
    temperature_K: float | None = None

    def __post_init__(self):
        for name in _NUMBER_FIELDS:
            object.__setattr__(self, name, real_number(getattr(self, name), f"FlightCondition.{name}"))
        for name in _OPTIONAL_FIELDS:
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, real_number(v, f"FlightCondition.{name}"))
        for name in self.fields():  # the physical ranges (rotortrim.limits.CONDITION)
            v, lim = getattr(self, name), limits.CONDITION.get(name)
            if v is not None and lim is not None:
                lim.check(v, f"FlightCondition.{name}")
        airspeed = math.sqrt(self.speed_m_s**2 + self.lateral_speed_m_s**2 + self.climb_m_s**2)
        if airspeed > limits.CONDITION["speed_m_s"].hi:
            raise ValueError(
                f"FlightCondition: the airspeed sqrt(speed_m_s^2 + lateral_speed_m_s^2 + climb_m_s^2) = "
                f"{airspeed:g} m/s is outside the physical range 0..{limits.CONDITION['speed_m_s'].hi:g} m/s "
                f"({limits.CONDITION['speed_m_s'].why})"
            )
        try:
            isa(self.altitude_m)  # range check
        except ValueError as exc:
            raise ValueError(f"FlightCondition.{exc}") from None

    @classmethod
    def fields(cls) -> tuple[str, ...]:
        """The field names, in order (each carries its unit)."""
        return tuple(cls.__dataclass_fields__)

    def replace(self, **changes) -> FlightCondition:
        """A copy with some fields changed (validated like a new condition)."""
        unknown = sorted(set(changes) - set(self.fields()))
        if unknown:
            raise TypeError(f"FlightCondition: unknown field {unknown[0]!r}; allowed: {', '.join(self.fields())}")
        return FlightCondition(**{**self.to_dict(), **changes})

    def air(self) -> tuple[float, float, float]:
        """Density [kg/m^3], temperature [K] and speed of sound [m/s] actually used (ISA unless overridden;
        a temperature override alone keeps the ISA pressure)."""
        rho, _, t, a = isa(self.altitude_m)
        if self.temperature_K is not None:
            t_isa = t
            t = self.temperature_K
            a = speed_of_sound(t)
            if self.density_kg_m3 is None:
                rho = rho * t_isa / t  # same pressure, other temperature
        if self.density_kg_m3 is not None:
            rho = self.density_kg_m3
        return rho, t, a

    def environment(self) -> np.ndarray:
        """``[density kg/m^3, speed of sound m/s, gravity m/s^2]`` (layout ``E_*``)."""
        rho, _, a = self.air()
        en = np.zeros(L.N_EN)
        en[L.E_RHO], en[L.E_SOUND], en[L.E_G] = rho, a, G0_M_S2
        return en

    def velocity_earth(self) -> np.ndarray:
        """Air-relative velocity [m/s] in north-east-down axes (the body heads north)."""
        b = math.radians(self.sideslip_deg)
        v, vy = self.speed_m_s, self.lateral_speed_m_s
        return np.array([v * math.cos(b) - vy * math.sin(b), v * math.sin(b) + vy * math.cos(b), -self.climb_m_s])

    def velocity_body(self, pitch_rad: float, roll_rad: float) -> np.ndarray:
        """Air-relative velocity [m/s] in body axes at the attitude ``pitch_rad``, ``roll_rad`` (heading zero)."""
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
        """The fields as given (``None`` where ISA applies), keys with units."""
        return {k: getattr(self, k) for k in self.fields()}

    def describe(self) -> dict:
        """The fields plus the air actually used: ``density_used_kg_m3``, ``temperature_used_K``,
        ``speed_of_sound_m_s``, ``gravity_m_s2``."""
        rho, t, a = self.air()
        return {**self.to_dict(), "density_used_kg_m3": rho, "temperature_used_K": t, "speed_of_sound_m_s": a,
                "gravity_m_s2": G0_M_S2}
