"""The vocabulary: one table of every signal's name, unit, description and position.

Every state, control input, output, trim variable, residual and flight-condition quantity of the built-in
model has exactly one :class:`Signal` here (per-rotor and per-component signals come from one template
each). Result objects, the JSON documents, the CSV headers, the command-line tables and the plot labels
are all generated from these entries, so the same quantity has the same name everywhere.

Naming rules (as JSBSim's property names, the unit is part of the key):

* :attr:`Signal.name` is the quantity: ``u``, ``theta``, ``main.thrust``, ``collective``, ``udot``.
  Per-rotor and per-component signals are prefixed with the rotor's or component's name and a dot.
* :attr:`Signal.unit` is the SI unit the value is stored and computed in (angles in rad).
* :attr:`Signal.key` is ``name`` + ``_`` + the unit's suffix (:data:`UNIT_SUFFIX`): ``u_m_s``,
  ``main.thrust_N``, ``udot_m_s2``. Files written for machines (CSV time histories, the settled state and
  the operating point) use SI keys.
* :attr:`Signal.display_key` is the key in the unit people read (:data:`DISPLAY_UNITS`: angles in deg):
  ``collective_deg``, ``main.beta0_deg``. Trim variables, flapping and attitudes are reported this way in
  the JSON and the tables.

This module imports nothing from the package: every layer may read it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

__all__ = [
    "ACCELERATIONS",
    "BODY_STATES",
    "COMPONENT_OUTPUTS",
    "CONDITION",
    "CONTROLS",
    "DISPLAY_UNITS",
    "DRIVETRAIN_OUTPUTS",
    "DRIVETRAIN_STATES",
    "ROTOR_OUTPUTS",
    "ROTOR_STATES",
    "Signal",
    "UNIT_SUFFIX",
    "component_outputs",
    "find",
    "rotor_outputs",
    "rotor_states",
    "unit_suffix",
]

#: Unit -> the suffix it gives a key (``m/s`` -> ``u_m_s``). Every unit a signal may have is listed.
UNIT_SUFFIX: dict[str, str] = {
    "": "",
    "m": "m",
    "s": "s",
    "kg": "kg",
    "K": "K",
    "N": "N",
    "W": "W",
    "N m": "Nm",
    "m/s": "m_s",
    "m/s^2": "m_s2",
    "rad": "rad",
    "deg": "deg",
    "rad/s": "rad_s",
    "deg/s": "deg_s",
    "rad/s^2": "rad_s2",
    "deg/s^2": "deg_s2",
    "kg/m^3": "kg_m3",
}

#: SI unit -> (unit people read, factor from SI). Only angles differ.
DISPLAY_UNITS: dict[str, tuple[str, float]] = {"rad": ("deg", 180.0 / math.pi)}


def unit_suffix(unit: str) -> str:
    """The key suffix of ``unit`` (``"m/s^2"`` -> ``"m_s2"``); raises ``ValueError`` for an unknown unit."""
    try:
        return UNIT_SUFFIX[unit]
    except KeyError:
        raise ValueError(f"unit {unit!r}: unknown; allowed: {', '.join(repr(u) for u in UNIT_SUFFIX)}") from None


@dataclass(frozen=True)
class Signal:
    """One named quantity.

    Attributes
    ----------
    name : str
        The quantity's name, without unit (``"u"``, ``"main.thrust"``).
    unit : str
        SI unit of the stored value (a key of :data:`UNIT_SUFFIX`; angles in rad).
    description : str
        One line, with the sign convention where there is one.
    index : int
        Position in its vector (state, output, control), ``-1`` where it has none.
    """

    name: str
    unit: str
    description: str
    index: int = -1

    def __post_init__(self):
        unit_suffix(self.unit)  # validates the unit

    @property
    def key(self) -> str:
        """``name_unit`` in SI (``"u_m_s"``); the name alone for a dimensionless signal."""
        s = unit_suffix(self.unit)
        return f"{self.name}_{s}" if s else self.name

    @property
    def display_unit(self) -> str:
        """The unit people read (deg for an angle in rad, otherwise :attr:`unit`)."""
        return DISPLAY_UNITS.get(self.unit, (self.unit, 1.0))[0]

    @property
    def display_factor(self) -> float:
        """Factor from :attr:`unit` to :attr:`display_unit` (180/pi for angles, else 1)."""
        return DISPLAY_UNITS.get(self.unit, (self.unit, 1.0))[1]

    @property
    def display_key(self) -> str:
        """``name_unit`` in the display unit (``"collective_deg"``)."""
        s = unit_suffix(self.display_unit)
        return f"{self.name}_{s}" if s else self.name

    @property
    def label(self) -> str:
        """Plot or table label in the display unit: ``"main.thrust [N]"``."""
        return f"{self.name} [{self.display_unit}]" if self.display_unit else self.name

    def at(self, index: int, prefix: str | None = None) -> Signal:
        """A copy at position ``index``, its name prefixed with ``prefix.`` if given."""
        name = f"{prefix}.{self.name}" if prefix else self.name
        return Signal(name, self.unit, self.description, index)


def _table(rows: Iterable[tuple[str, str, str]], start: int = 0) -> tuple[Signal, ...]:
    return tuple(Signal(n, u, d, start + i) for i, (n, u, d) in enumerate(rows))


# --- states (the order of the state vector; aircraft/layout.py X_* indices) ------------------------------
BODY_STATES = _table([
    ("u", "m/s", "body-axis air-relative velocity, forward"),
    ("v", "m/s", "body-axis air-relative velocity, to the right"),
    ("w", "m/s", "body-axis air-relative velocity, down"),
    ("p", "rad/s", "roll rate, right wing down positive"),
    ("q", "rad/s", "pitch rate, nose up positive"),
    ("r", "rad/s", "yaw rate, nose right positive"),
    ("phi", "rad", "roll attitude (Euler 3-2-1), right side down positive"),
    ("theta", "rad", "pitch attitude (Euler 3-2-1), nose up positive"),
    ("psi", "rad", "heading (Euler 3-2-1), from north, clockwise seen from above"),
    ("x_n", "m", "position north"),
    ("y_e", "m", "position east"),
    ("z_d", "m", "position down (minus the altitude)"),
])
DRIVETRAIN_STATES = _table([
    ("azimuth", "rad", "drivetrain azimuth (reference shaft, gear ratio 1)"),
    ("omega", "rad/s", "drivetrain speed (reference shaft, gear ratio 1)"),
], start=len(BODY_STATES))


def rotor_states(
    rotor: str, n_flap: int, start: int, n_inflow: int = 1, quasi_static_flap: bool = False
) -> tuple[Signal, ...]:
    """States of ``rotor`` from index ``start`` (``R_SOFF`` block of model/layout.py): the mean induced
    velocity [m/s] and, with ``n_inflow`` = 3 (Pitt-Peters), its sine and cosine gradients [m/s]; then
    ``n_flap`` flap degrees of freedom [rad] and their rates [rad/s]; then, with ``quasi_static_flap``, the
    three quasi-static flap harmonics [rad] of a quasi-steady rotor."""
    rows = [("inflow", "m/s", "mean induced velocity along the shaft, through the disc")]
    if n_inflow == 3:
        rows += [
            ("inflow_1s", "m/s", "Pitt-Peters sine gradient: induced velocity (r/R) sin(azimuth) component"),
            ("inflow_1c", "m/s", "Pitt-Peters cosine gradient: induced velocity (r/R) cos(azimuth) component"),
        ]
    rows += [(f"flap{j}", "rad", f"flap degree of freedom {j} (up, toward the thrust)") for j in range(n_flap)]
    rows += [(f"flap{j}_rate", "rad/s", f"rate of flap degree of freedom {j}") for j in range(n_flap)]
    if quasi_static_flap:
        rows += [
            ("qs_beta0", "rad", "quasi-static coning about the precone (0 for a teetering hub)"),
            ("qs_beta1c", "rad", "quasi-static cos(azimuth) flap harmonic"),
            ("qs_beta1s", "rad", "quasi-static sin(azimuth) flap harmonic"),
        ]
    return tuple(Signal(f"{rotor}.{n}", u, d, start + i) for i, (n, u, d) in enumerate(rows))


#: The per-rotor state template (names without the rotor prefix), for documentation.
ROTOR_STATES = rotor_states("ROTOR", 1, 0, n_inflow=3, quasi_static_flap=True)

# --- control inputs (aircraft/layout.py U_* indices) -------------------------------------------------------
CONTROLS = _table([
    ("collective", "rad", "main-rotor collective pitch, up positive"),
    ("lateral_cyclic", "rad", "lateral cyclic: positive tilts the main-rotor disc to the right"),
    ("longitudinal_cyclic", "rad", "longitudinal cyclic: positive tilts the main-rotor disc forward (stick forward)"),
    ("pedal", "rad", "tail-rotor collective pitch: positive gives more tail-rotor thrust"),
])

# --- outputs (aircraft/layout.py Y_*, RO_*, CO_* blocks) -----------------------------------------------------
ACCELERATIONS = _table([
    ("udot", "m/s^2", "body-axis acceleration du/dt"),
    ("vdot", "m/s^2", "body-axis acceleration dv/dt"),
    ("wdot", "m/s^2", "body-axis acceleration dw/dt"),
    ("pdot", "rad/s^2", "roll acceleration dp/dt"),
    ("qdot", "rad/s^2", "pitch acceleration dq/dt"),
    ("rdot", "rad/s^2", "yaw acceleration dr/dt"),
])
DRIVETRAIN_OUTPUTS = _table([("omega_dot", "rad/s^2", "drivetrain acceleration dOmega/dt")], start=len(ACCELERATIONS))

_ROTOR_OUTPUT_ROWS = [
    ("thrust", "N", "thrust along the shaft, toward the thrust side"),
    ("torque", "N m", "aerodynamic torque opposing the rotation"),
    ("power", "W", "shaft power (torque times rotor speed)"),
    ("inflow", "m/s", "mean induced velocity along the shaft, through the disc"),
    ("beta0", "rad", "coning: mean flap of the blades"),
    ("beta1c", "rad", "cos(azimuth) flap harmonic (see docs/conventions.md)"),
    ("beta1s", "rad", "sin(azimuth) flap harmonic (see docs/conventions.md)"),
    ("fx", "N", "hub force on the body, body x"),
    ("fy", "N", "hub force on the body, body y"),
    ("fz", "N", "hub force on the body, body z"),
    ("mx", "N m", "moment on the body about the CG, body x"),
    ("my", "N m", "moment on the body about the CG, body y"),
    ("mz", "N m", "moment on the body about the CG, body z"),
    ("inflow_1s", "m/s", "sine gradient of the induced velocity (Pitt-Peters; 0 for uniform inflow)"),
    ("inflow_1c", "m/s", "cosine gradient of the induced velocity (Pitt-Peters; 0 for uniform inflow)"),
    ("wake_skew", "rad", "wake skew angle from the shaft axis (0 in hover, 90 deg edgewise)"),
    ("stop", "rad", "largest flap angle beyond a flap or teeter stop over the blades (0: on no stop)"),
]
_COMPONENT_OUTPUT_ROWS = [
    ("fx", "N", "force on the body, body x"),
    ("fy", "N", "force on the body, body y"),
    ("fz", "N", "force on the body, body z"),
    ("mx", "N m", "moment on the body about the CG, body x"),
    ("my", "N m", "moment on the body about the CG, body y"),
    ("mz", "N m", "moment on the body about the CG, body z"),
]


def rotor_outputs(rotor: str, start: int) -> tuple[Signal, ...]:
    """Outputs (N, N m, W, m/s, rad) of ``rotor`` from index ``start`` (the ``RO_*`` block of aircraft/layout.py)."""
    return tuple(Signal(f"{rotor}.{n}", u, d, start + i) for i, (n, u, d) in enumerate(_ROTOR_OUTPUT_ROWS))


def component_outputs(component: str, start: int) -> tuple[Signal, ...]:
    """Outputs (N, N m) of ``component`` (the fuselage or a surface) from index ``start`` (the ``CO_*`` block)."""
    return tuple(
        Signal(f"{component}.{n}", u, d, start + i) for i, (n, u, d) in enumerate(_COMPONENT_OUTPUT_ROWS)
    )


#: Per-rotor and per-component output templates (names without prefix), for documentation.
ROTOR_OUTPUTS = rotor_outputs("ROTOR", 0)
COMPONENT_OUTPUTS = component_outputs("COMPONENT", 0)

# --- derived outputs of a trim or run ---------------------------------------------------------------------
TOTAL_POWER = Signal("total_power", "W", "sum of the rotors' shaft power")

# --- flight condition (the fields of sim/condition.py FlightCondition are the keys) -------------------------
CONDITION = _table([
    ("speed", "m/s", "horizontal airspeed along the flight path"),
    ("lateral_speed", "m/s", "horizontal airspeed to the right of the flight path"),
    ("climb", "m/s", "rate of climb (negative: descent)"),
    ("sideslip", "deg", "angle of the horizontal air-relative velocity to the right of the heading"),
    ("altitude", "m", "ISA altitude"),
    ("density", "kg/m^3", "air density"),
    ("temperature", "K", "air temperature"),
])


def find(signals: Sequence[Signal], name: str) -> Signal:
    """The signal called ``name`` (or whose key, with its unit, or display key is ``name``) in ``signals``."""
    for s in signals:
        if name in (s.name, s.key, s.display_key):
            return s
    raise KeyError(f"{name!r}: no such signal; known: {', '.join(s.name for s in signals)}")
