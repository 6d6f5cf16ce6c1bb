"""The built-in model's trim variables and residuals: each trim variable a :class:`TrimAxis` that names what it
drives (in the spirit of JSBSim's ``FGTrimAxis``: a control input of the model, an attitude, a flight-condition
quantity or the drivetrain's rotor speed) and the residual it mostly balances; the paper's six
(:data:`DEFAULT_AXES`), autorotation's seventh, the aircraft's declared ``[trim]`` set, and the one resolution
of a trim's set (:func:`resolve_trim_set`) that the single trim and the sweeps share.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim.aircraft.definition import Aircraft
from rotortrim.problems.configuration import axis_specs
from rotortrim.sim.condition import FlightCondition
from rotortrim.solver import Residual, Variable

DEG = math.pi / 180.0


@dataclass(frozen=True)
class TrimAxis:
    """One trim variable and what it drives.

    Attributes
    ----------
    variable : str
        The trim variable's name (``"collective"``).
    drives : str
        ``"control"`` (a control input, :data:`rotortrim.signals.CONTROLS`), ``"attitude"`` (``theta`` or
        ``phi`` of :data:`rotortrim.signals.BODY_STATES`), ``"condition"`` (a field of
        :class:`FlightCondition`, e.g. ``climb_m_s``) or ``"drivetrain"`` (``omega``, the drivetrain speed
        [rad/s] a hold-mode run starts at and holds: the rotor speed solved in trim, e.g. by ``omega_dot``;
        the drivetrain must be ``free``).
    target : str
        The control, attitude state or condition field it sets.
    balances : str
        The residual it mostly balances (as ``FGTrimAxis`` pairs a state with a control): documentation
        and the order of the tables; the Newton step couples every variable with every residual.
    """

    variable: str
    drives: str
    target: str
    balances: str

    def __post_init__(self):
        allowed = {
            "control": [s.name for s in S.CONTROLS],
            "attitude": ["theta", "phi"],
            "condition": [f for f in FlightCondition.fields()
                          if f not in ("density_kg_m3", "temperature_K", *FlightCondition.manoeuvre_fields())],
            "drivetrain": ["omega"],
        }
        if self.drives not in allowed:
            raise ValueError(f"TrimAxis {self.variable!r}: drives = {self.drives!r}; allowed: {', '.join(allowed)}")
        if self.target not in allowed[self.drives]:
            raise ValueError(
                f"TrimAxis {self.variable!r}: target = {self.target!r} for a {self.drives}; "
                f"allowed: {', '.join(allowed[self.drives])}"
            )
        S.find(S.ACCELERATIONS + S.DRIVETRAIN_OUTPUTS, self.balances)

    @property
    def signal(self) -> S.Signal:
        """The variable as a :class:`~rotortrim.signals.Signal` (unit from what it drives)."""
        if self.drives == "control":
            base = S.find(S.CONTROLS, self.target)
            return S.Signal(self.variable, base.unit, base.description)
        if self.drives == "attitude":
            base = S.find(S.BODY_STATES, self.target)
            return S.Signal(self.variable, base.unit, f"fuselage {base.description}")
        if self.drives == "drivetrain":
            return S.Signal(self.variable, S.ROTOR_SPEED.unit, S.ROTOR_SPEED.description)
        name = self.target.rsplit("_", 2)[0] if self.target.endswith("_m_s") else self.target.rsplit("_", 1)[0]
        base = S.find(S.CONDITION, name)
        return S.Signal(self.variable, base.unit, base.description)


#: The paper's six trim variables (Friedman & Rand 2008, section III), each with what it drives.
DEFAULT_AXES: tuple[TrimAxis, ...] = (
    TrimAxis("collective", "control", "collective", "wdot"),
    TrimAxis("lateral_cyclic", "control", "lateral_cyclic", "pdot"),
    TrimAxis("longitudinal_cyclic", "control", "longitudinal_cyclic", "qdot"),
    TrimAxis("pedal", "control", "pedal", "rdot"),
    TrimAxis("pitch", "attitude", "theta", "udot"),
    TrimAxis("roll", "attitude", "phi", "vdot"),
)
#: The paper's six residuals: the averaged body accelerations.
DEFAULT_RESIDUALS: tuple[str, ...] = tuple(s.name for s in S.ACCELERATIONS)

#: Autorotation (Friedman & Rand 2008, section IV.E): engine off, the descent rate a seventh trim variable
#: and the rotor-speed acceleration at the nominal speed (hold mode holds it) the seventh residual.
AUTOROTATION_AXES: tuple[TrimAxis, ...] = (*DEFAULT_AXES, TrimAxis("climb", "condition", "climb_m_s", "omega_dot"))
AUTOROTATION_RESIDUALS: tuple[str, ...] = (*DEFAULT_RESIDUALS, "omega_dot")
#: Its documented initial guess (display units): a descent of 12 m/s and 2 deg of collective, the rest zero.
AUTOROTATION_GUESS = {"climb": -12.0, "collective": 2.0}


#: The rotor speed as a trim variable (the drivetrain speed, reference shaft), balancing the rotor-speed
#: acceleration: a free rotor whose speed is solved in trim (autorotation at a given descent rate, an autogyro).
ROTOR_SPEED_AXIS = TrimAxis(S.ROTOR_SPEED.name, "drivetrain", "omega", "omega_dot")
#: The other classic form of autorotation: the descent rate given, the rotor speed the seventh variable.
AUTOROTATION_ROTOR_SPEED_AXES: tuple[TrimAxis, ...] = (*DEFAULT_AXES, ROTOR_SPEED_AXIS)
#: ``trim(autorotation=...)``: what the seventh variable is (True is ``"descent"``).
AUTOROTATION_FORMS = ("descent", "rotor_speed")
#: Rotor-speed variable settings as fractions of the reference speed: scale, finite-difference perturbation,
#: step limit per iteration, bounds (a rotor beyond +-50 % of its rated speed is far outside any flight
#: envelope: autorotation keeps it within about 90-110 %).
ROTOR_SPEED_SETTINGS = {"scale": 0.05, "perturbation": 2e-4, "max_step": 0.1, "lower": 0.5, "upper": 1.5}


def blades_polar_inertia_kgm2(aircraft: Aircraft) -> float:
    """The polar inertia [kg m^2] of the blades of ``aircraft``'s rotors about their shafts, referred to the
    drivetrain's reference shaft: sum over the rotors on the drivetrain of gear_ratio^2 times, per blade, its moment
    about the shaft, I_h + 2 e S + e^2 M (the parallel-axis theorem from the flap hinge at offset e [m],
    with the blade's second and first mass moments about the hinge I_h [kg m^2], S [kg m] and mass M [kg];
    a slender blade's polar moment equals its flap moment). The hubs, shafts, gearboxes and engine are
    not in a definition: this is the rotating inertia's lower bound."""
    total = 0.0
    for r in aircraft.rotors:
        if r.drive != "drivetrain":
            continue
        e = r.hinge_offset_m
        per_shaft = sum(b.flap_inertia_kgm2 + 2.0 * e * b.flap_moment_kgm + e * e * b.mass_kg for b in r.blades)
        total += r.gear_ratio**2 * per_shaft
    return total


def autorotating(aircraft: Aircraft) -> Aircraft:
    """``aircraft`` with its engine off: a free drivetrain (rotor speed a state) with zero engine torque
    [N m]. Its polar inertia [kg m^2] is the definition's ``[drivetrain] polar_inertia_kgm2``, or, where a
    definition gives none (a governed drivetrain needs none), the blades' own
    (:func:`blades_polar_inertia_kgm2`). The trim does not depend on it (at the trim the rotor-speed
    acceleration is zero whatever the inertia); a free flight's rotor-speed response does."""
    import dataclasses

    d = aircraft.drivetrain
    inertia = d.polar_inertia_kgm2 if d.polar_inertia_kgm2 > 0 else blades_polar_inertia_kgm2(aircraft)
    return dataclasses.replace(aircraft, drivetrain=dataclasses.replace(d, mode="free", engine_torque_Nm=0.0,
                                                                        polar_inertia_kgm2=inertia))

VARIABLE_NAMES = tuple(a.variable for a in DEFAULT_AXES)
RESIDUAL_NAMES = DEFAULT_RESIDUALS

# Per unit of a trim variable: (scale, finite-difference perturbation, bounds) in that unit; the limiter
# (max_step_deg) applies to angles. Angles: the paper's 5 deg scale, 0.02 deg perturbation, +-60 deg.
_VARIABLE_SETTINGS = {
    "rad": (5.0 * DEG, 0.02 * DEG, limits.INPUTS["control_deg"].hi * DEG),
    "m/s": (1.0, 1e-3, limits.CONDITION["speed_m_s"].hi),
    "deg": (5.0, 0.02, limits.CONDITION["sideslip_deg"].hi),
    "m": (100.0, 0.1, limits.CONDITION["altitude_m"].hi),
}




def axis_variables(axes: Sequence[TrimAxis], max_step_deg: float = 5.0,
                   rotor_speed_rad_s: float | None = None) -> tuple[Variable, ...]:
    """The solver's :class:`Variable` s of ``axes``: angles limited to ``max_step_deg`` per iteration
    (the paper's 5 deg), scaled by 5 deg, perturbed by 0.02 deg, bounded to +-60 deg; a rotor-speed
    (``drivetrain``) axis relative to the reference drivetrain speed ``rotor_speed_rad_s`` [rad/s]
    (:data:`ROTOR_SPEED_SETTINGS`; required for such an axis)."""
    out = []
    for a in axes:
        sig = a.signal
        if a.drives == "drivetrain":
            if rotor_speed_rad_s is None:
                raise ValueError(f"trim axis {a.variable!r}: a rotor-speed axis needs the reference rotor speed")
            f = {k: v * float(rotor_speed_rad_s) for k, v in ROTOR_SPEED_SETTINGS.items()}
            out.append(Variable(a.variable, unit=sig.unit, scale=f["scale"], perturbation=f["perturbation"],
                                max_step=f["max_step"], lower=f["lower"], upper=f["upper"],
                                display_unit=sig.display_unit, display_factor=sig.display_factor))
            continue
        scale, h, bound = _VARIABLE_SETTINGS[sig.unit]
        lim = max_step_deg * DEG if sig.unit == "rad" else (max_step_deg if sig.unit == "deg" else 5.0 * scale)
        out.append(Variable(a.variable, unit=sig.unit, scale=scale, perturbation=h, max_step=lim,
                            lower=-bound, upper=bound, display_unit=sig.display_unit,
                            display_factor=sig.display_factor))
    return tuple(out)


def default_variables(max_step_deg: float = 5.0) -> tuple[Variable, ...]:
    """The paper's six trim variables in rad (see :func:`axis_variables`)."""
    return axis_variables(DEFAULT_AXES, max_step_deg)


def default_residuals() -> tuple[Residual, ...]:
    """The paper's six residuals: udot, vdot, wdot [m/s^2], pdot, qdot, rdot [rad/s^2]."""
    return tuple(Residual(s.name, unit=s.unit) for s in S.ACCELERATIONS)



def check_rotor_speed_axes(aircraft: Aircraft, axes: Sequence[TrimAxis]) -> None:
    """``ValueError`` (naming the axis, ``drivetrain.mode`` and the aircraft's source) when ``axes`` solve the
    rotor speed (a ``drivetrain`` axis) of an ``aircraft`` whose drivetrain is governed (its speed fixed), or
    hold more than one rotor-speed axis. Checked before any run."""
    solved = [a.variable for a in axes if a.drives == "drivetrain"]
    if len(solved) > 1:
        raise ValueError(f"trim axes {solved}: more than one rotor-speed (drivetrain) axis; the drivetrain has one "
                         "speed")
    if solved and aircraft.drivetrain.mode != "free":
        raise ValueError(
            f"{aircraft.source}: drivetrain.mode = {aircraft.drivetrain.mode!r} holds the rotor speed at "
            f"drivetrain.rpm = {aircraft.drivetrain.rpm:g}, but the trim variable {solved[0]!r} solves it: a rotor "
            "cannot be both governed and solved; allowed: drivetrain.mode = \"free\" (with engine_torque_Nm, 0 "
            "for an unpowered rotor), or no rotor-speed variable"
        )



@dataclass(frozen=True)
class TrimSet:
    """What a trim solves (:func:`resolve_trim_set`): the aircraft as trimmed, the variables and residuals,
    a zero start's guess (display units: deg, m/s) and the autorotation form."""

    #: the aircraft as trimmed (in autorotation: engine off, :func:`autorotating`)
    aircraft: Aircraft
    #: the trim variables and what each drives
    axes: tuple[TrimAxis, ...]
    #: the residuals: names of averaged outputs, as many as ``axes``
    residuals: tuple[str, ...]
    #: a zero start's guess ``((variable, display value), ...)``: autorotation's :data:`AUTOROTATION_GUESS`
    guess: tuple[tuple[str, float], ...] = ()
    #: False, ``"descent"`` (the descent rate the seventh variable) or ``"rotor_speed"``
    autorotation: bool | str = False


def resolve_trim_set(aircraft: Aircraft, axes: Sequence[TrimAxis] | None = None,
                     residuals: Sequence[str] | None = None, autorotation: bool | str = False) -> TrimSet:
    """The one resolution of a trim's variables and residuals (:func:`trim` and the sweeps use it).

    ``axes`` and ``residuals`` as given, else the aircraft's declared ``[trim]`` set (:func:`declared_axes`:
    the paper's six for most). With ``autorotation`` (True or ``"descent"``: the descent rate, ``climb``
    [m/s], is the seventh variable; ``"rotor_speed"``: the rotor speed [rad/s] at the given descent) the
    aircraft is the engine-off one, the seventh variable and ``omega_dot`` are appended to the declared set
    (autorotation sets them: ``axes`` must not be given) and the guess is :data:`AUTOROTATION_GUESS` (its
    descent left out for the rotor-speed form). ``TypeError`` names what is wrong.
    """
    if not (isinstance(autorotation, bool | np.bool_) or autorotation in AUTOROTATION_FORMS):
        raise TypeError(f"autorotation = {autorotation!r}: must be True, False or one of "
                        f"{', '.join(repr(f) for f in AUTOROTATION_FORMS)} (what the seventh variable is)")
    if axes is None:
        axes, residuals = declared_axes(aircraft)
    elif autorotation:
        raise TypeError("autorotation sets the axes and residuals: leave axes and residuals out")
    if residuals is None:
        residuals = DEFAULT_RESIDUALS
    axes = tuple(axes)
    for a in axes:
        if not isinstance(a, TrimAxis):
            raise TypeError(f"axes: {a!r} is not a TrimAxis")
    residuals = tuple(str(r) for r in residuals)
    if not autorotation:
        return TrimSet(aircraft, axes, residuals)
    if AUTOROTATION_RESIDUALS[-1] in residuals:  # an autogyro: its rotor autorotates in every trim
        raise ValueError(f"autorotation: {aircraft.name}'s trim set already balances the rotor speed "
                         f"({AUTOROTATION_RESIDUALS[-1]!r} is one of its residuals): its rotor autorotates in "
                         "every trim; trim it without autorotation")
    form = "rotor_speed" if autorotation == "rotor_speed" else "descent"
    seventh = (AUTOROTATION_ROTOR_SPEED_AXES if form == "rotor_speed" else AUTOROTATION_AXES)[-1]
    guess = tuple((k, float(v)) for k, v in AUTOROTATION_GUESS.items() if not (form == "rotor_speed" and k == "climb"))
    return TrimSet(autorotating(aircraft), (*axes, seventh), (*residuals, AUTOROTATION_RESIDUALS[-1]), guess, form)


def declared_axes(aircraft: Aircraft) -> tuple[tuple[TrimAxis, ...], tuple[str, ...]]:
    """The trim axes and residuals that ``aircraft`` declares in its ``[trim]`` table
    (:func:`rotortrim.problems.configuration.axis_specs`); the paper's six give :data:`DEFAULT_AXES`."""
    specs, residuals = axis_specs(aircraft)
    axes = tuple(TrimAxis(*spec) for spec in specs)
    return (DEFAULT_AXES if axes == DEFAULT_AXES else axes), residuals


__all__ = [
    "AUTOROTATION_AXES",
    "AUTOROTATION_FORMS",
    "AUTOROTATION_GUESS",
    "AUTOROTATION_RESIDUALS",
    "AUTOROTATION_ROTOR_SPEED_AXES",
    "DEFAULT_AXES",
    "DEFAULT_RESIDUALS",
    "RESIDUAL_NAMES",
    "ROTOR_SPEED_AXIS",
    "ROTOR_SPEED_SETTINGS",
    "TrimAxis",
    "TrimSet",
    "VARIABLE_NAMES",
    "autorotating",
    "blades_polar_inertia_kgm2",
    "check_rotor_speed_axes",
    "declared_axes",
    "resolve_trim_set",
]
