"""Flight condition: air-relative velocity, attitude-dependent body velocity, environment.

On a low floor: it imports only the tables at the bottom (limits, signals, what counts as a number, the
atmosphere), so that every layer, the adapters to foreign models included, can use it without importing the
simulator. :mod:`rotortrim.sim.condition` re-exports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._checks import real_number
from rotortrim.atmosphere import G0_M_S2, isa, speed_of_sound

__all__ = ["FlightCondition"]

#: The fields of :class:`FlightCondition` that are always numbers, and those that may be ``None``.
_NUMBER_FIELDS = ("speed_m_s", "lateral_speed_m_s", "climb_m_s", "sideslip_deg", "altitude_m")
_OPTIONAL_FIELDS = ("density_kg_m3", "temperature_K", "turn_rate_deg_s", "bank_deg", "flight_path_deg")


@dataclass(frozen=True)
class FlightCondition:
    """A steady flight condition, heading north (psi = 0): straight, or a steady turn, level or along a
    flight-path angle.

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
    turn_rate_deg_s : float, optional
        Steady turn rate psi' [deg/s] about the vertical (right turn positive), within -180..180. The body
        rates of the turn, p = -psi' sin(theta), q = psi' sin(phi) cos(theta), r = psi' cos(phi) cos(theta),
        are held with the attitude (:meth:`body_rates`); the roll attitude phi stays a trim variable, so the
        turn is coordinated when the sideslip is zero (the default) or flown at the given sideslip.
    bank_deg : float, optional
        Bank angle of a coordinated turn [deg], within -89..89, instead of ``turn_rate_deg_s``: the turn
        rate is psi' = g tan(bank) / V_h (V_h the horizontal airspeed, > 0), the load-factor relation
        n = 1 / cos(bank) of a turn whose resultant force lies in the plane of symmetry. The trim variable
        is still the roll attitude phi (it comes out near the bank, off by what the tail rotor's side
        force needs).
    flight_path_deg : float, optional
        Flight-path angle above the horizontal [deg], within -89..89, instead of ``climb_m_s``: the climb
        rate is V_h tan(angle) (V_h > 0).

    Notes
    -----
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
    turn_rate_deg_s: float | None = None
    bank_deg: float | None = None
    flight_path_deg: float | None = None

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
        self._check_manoeuvre()

    def _check_manoeuvre(self) -> None:
        """Range and consistency checks of the turn and flight-path fields."""
        vh = self.horizontal_speed_m_s
        if self.turn_rate_deg_s is not None and self.bank_deg is not None:
            raise ValueError(f"FlightCondition.turn_rate_deg_s = {self.turn_rate_deg_s} and bank_deg = "
                             f"{self.bank_deg}: give one of them (the bank sets the turn rate g tan(bank) / V)")
        for name in ("bank_deg", "flight_path_deg"):  # their ranges: rotortrim.limits.CONDITION
            v = getattr(self, name)
            if v is None:
                continue
            if v != 0.0 and not vh > 0.0:
                raise ValueError(f"FlightCondition.{name} = {v}: needs a horizontal airspeed > 0 (speed_m_s or "
                                 f"lateral_speed_m_s); in hover give " + ("turn_rate_deg_s" if name == "bank_deg"
                                                                          else "climb_m_s"))
        if self.flight_path_deg is not None and self.climb_m_s != 0.0:
            raise ValueError(f"FlightCondition.flight_path_deg = {self.flight_path_deg} and climb_m_s = "
                             f"{self.climb_m_s}: give one of them (the angle sets the climb rate V tan(angle))")

    @property
    def horizontal_speed_m_s(self) -> float:
        """Horizontal airspeed [m/s]: the magnitude of the along-path and lateral speeds."""
        return math.hypot(self.speed_m_s, self.lateral_speed_m_s)

    @property
    def climb_rate_m_s(self) -> float:
        """The rate of climb used [m/s]: ``climb_m_s``, or V_h tan(flight path) when that is given."""
        if self.flight_path_deg is not None:
            return self.horizontal_speed_m_s * math.tan(math.radians(self.flight_path_deg))
        return self.climb_m_s

    @property
    def turn_rate_rad_s(self) -> float:
        """The turn rate used, psi' [rad/s]: ``turn_rate_deg_s``, or g tan(bank) / V_h with ``bank_deg``."""
        if self.bank_deg is not None:
            if self.bank_deg == 0.0:
                return 0.0
            return G0_M_S2 * math.tan(math.radians(self.bank_deg)) / self.horizontal_speed_m_s
        return math.radians(self.turn_rate_deg_s or 0.0)

    @property
    def load_factor(self) -> float:
        """Load factor of the steady turn, n = |a - g| / g = sqrt(1 + (V_h psi' / g)^2): the non-gravity
        force over the weight (1 in straight flight; 1 / cos(bank) with ``bank_deg``)."""
        return math.hypot(1.0, self.horizontal_speed_m_s * self.turn_rate_rad_s / G0_M_S2)

    def body_rates(self, pitch_rad: float, roll_rad: float) -> tuple[float, float, float]:
        """Body rates (p, q, r) [rad/s] of the steady turn at attitude ``pitch_rad``, ``roll_rad``: the
        earth-vertical rotation psi' in body axes, (-sin(theta), sin(phi) cos(theta), cos(phi) cos(theta))
        psi' (the 3-2-1 Euler kinematics with phi' = theta' = 0); zeros in straight flight."""
        psi_dot = self.turn_rate_rad_s
        if psi_dot == 0.0:
            return (0.0, 0.0, 0.0)
        cth = math.cos(pitch_rad)
        return (-psi_dot * math.sin(pitch_rad), psi_dot * math.sin(roll_rad) * cth,
                psi_dot * math.cos(roll_rad) * cth)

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
        """``[density kg/m^3, speed of sound m/s, gravity m/s^2]``: the run's environment vector, in the
        order of :data:`rotortrim.signals.ENVIRONMENT` (the kernels' ``layout.E_*``)."""
        rho, _, a = self.air()
        value = {"density": rho, "speed_of_sound": a, "gravity": G0_M_S2}
        en = np.zeros(len(S.ENVIRONMENT))
        for sig in S.ENVIRONMENT:
            en[sig.index] = value[sig.name]
        return en

    def velocity_earth(self) -> np.ndarray:
        """Air-relative velocity [m/s] in north-east-down axes (the body heads north)."""
        b = math.radians(self.sideslip_deg)
        v, vy = self.speed_m_s, self.lateral_speed_m_s
        return np.array([v * math.cos(b) - vy * math.sin(b), v * math.sin(b) + vy * math.cos(b), -self.climb_rate_m_s])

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
        ``speed_of_sound_m_s``, ``gravity_m_s2``; and for a turn or a flight-path angle, the manoeuvre
        actually flown: ``climb_used_m_s``, ``turn_rate_used_deg_s`` and ``load_factor``."""
        rho, t, a = self.air()
        d = {**self.to_dict(), "density_used_kg_m3": rho, "temperature_used_K": t, "speed_of_sound_m_s": a,
             "gravity_m_s2": G0_M_S2}
        if self.is_manoeuvre:
            d |= {"climb_used_m_s": self.climb_rate_m_s, "turn_rate_used_deg_s": math.degrees(self.turn_rate_rad_s),
                  "load_factor": self.load_factor}
        return d

    @property
    def is_manoeuvre(self) -> bool:
        """Whether a turn or a flight-path angle is given."""
        return any(getattr(self, f) is not None for f in ("turn_rate_deg_s", "bank_deg", "flight_path_deg"))

    @classmethod
    def manoeuvre_fields(cls) -> tuple[str, ...]:
        """The optional fields of a steady turn and a flight-path angle."""
        return ("turn_rate_deg_s", "bank_deg", "flight_path_deg")
