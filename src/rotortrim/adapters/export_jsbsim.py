"""Trims as files a JSBSim simulator loads: a ``<system>`` of trim tables, an ``<initialize>`` file.

* :func:`trim_tables_xml` - the trim variables of a sweep (speeds x altitudes) as ``<fcs_function>`` tables
  against forward speed [kt] and altitude [ft], in the form of the AH-1S's own
  ``Systems/steady_flight_data.xml`` (row: a signed forward ground speed ``rotortrim/trim/v-dir-kts``,
  column: ``position/h-sl-ft``). One function per trim variable, named ``rotortrim/trim/<name>`` (attitudes
  ``rotortrim/trim/<name>-rad``); its comment names the property it trims. With one altitude the tables are
  one-dimensional (speed only).
* :func:`initial_conditions_xml` - one trim as a JSBSim initialization file (body velocities [ft/s],
  attitude [rad], altitude above mean sea level [ft]); the header states the airspeed as TAS and CAS, lists
  the control settings and the mapping's properties (an initialization file cannot carry them) and the rotor
  spin-up the start needs.
* :func:`start_script_xml` - a JSBSim script that loads that file, sets those properties, holds the
  aircraft while the rotor spins up and releases it: a start that flies.

Both return text; :func:`write` puts it on disk atomically (:func:`rotortrim._io.atomic_write`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from xml.sax.saxutils import escape

import numpy as np

from rotortrim._io import atomic_write
from rotortrim._version import __version__
from rotortrim.adapters.mapping import FT_TO_M, Mapping
from rotortrim.atmosphere import isa
from rotortrim.condition import FlightCondition

__all__ = [
    "DEFAULT_INTEGRATORS",
    "SPEED_FUNCTION",
    "SPIN_UP_S",
    "calibrated_airspeed_m_s",
    "initial_conditions_xml",
    "start_script_xml",
    "table_name",
    "trim_tables_xml",
    "write",
]

#: The row variable of the exported tables: forward ground speed [kt], negative flying backwards.
SPEED_FUNCTION = "rotortrim/trim/v-dir-kts"
KT_TO_M_S = 1852.0 / 3600.0


def table_name(var) -> str:
    """Property name of the exported table of the trim variable ``var`` (a :class:`VariableMap`); attitudes
    are tabulated in rad, controls in the mapping's own units."""
    return f"rotortrim/trim/{var.name}-rad" if var.attitude else f"rotortrim/trim/{var.name}"


def _fmt(v: float) -> str:
    return f"{v:12.6f}"


def trim_tables_xml(mapping: Mapping, speeds_kt: Sequence[float], altitudes_ft: Sequence[float],
                    values: np.ndarray, note: str = "") -> str:
    """The ``<system>`` text of the trim tables.

    Parameters
    ----------
    mapping : Mapping
        The mapping the trims were made with (names and properties of the variables).
    speeds_kt : sequence of float
        Forward speeds [kt], increasing, at least two.
    altitudes_ft : sequence of float
        Altitudes above sea level [ft], increasing, at least one.
    values : ndarray, shape (len(speeds_kt), len(altitudes_ft), n_variables)
        The trim values [variables' units].
    note : str, optional
        A line for the file's header comment.

    Raises
    ------
    ValueError
        Breakpoints not strictly increasing, fewer than two speeds, a shape that does not match, or a
        non-finite value.
    """
    speeds = np.asarray(speeds_kt, dtype=float)
    alts = np.asarray(altitudes_ft, dtype=float)
    values = np.asarray(values, dtype=float)
    if speeds.size < 2 or np.any(np.diff(speeds) <= 0):
        raise ValueError("speeds_kt: need at least two strictly increasing speeds")
    if alts.size < 1 or np.any(np.diff(alts) <= 0):
        raise ValueError("altitudes_ft: need strictly increasing altitudes")
    if values.shape != (speeds.size, alts.size, len(mapping.variables)):
        raise ValueError(f"values: shape {values.shape}, expected {(speeds.size, alts.size, len(mapping.variables))}")
    if not np.all(np.isfinite(values)):
        raise ValueError("values: a trim value is not finite (a sweep point that did not converge?)")
    lines = ['<?xml version="1.0"?>',
             f"<!-- Trim tables written by rotortrim {__version__} (hold-mode trim, Friedman & Rand 2008)",
             f"     model: {escape(mapping.name)}; mapping: {escape(mapping.source)}",
             "     rows: forward ground speed [kt] (rotortrim/trim/v-dir-kts); columns: altitude [ft] (position/h-sl-ft)"]
    if note:
        lines.append(f"     {escape(note)}")
    lines += ["-->", '<system name="rotortrim trim tables">', '  <channel name="rotortrim trim">',
              f'    <fcs_function name="{SPEED_FUNCTION}">',
              "      <description>Forward ground speed [kt], negative when flying backwards.</description>",
              "      <function><product><property>velocities/vg-fps</property><v>0.5924838</v>"
              "<sign><property>velocities/u-fps</property></sign></product></function>",
              "    </fcs_function>"]
    for j, var in enumerate(mapping.variables):
        what = f"attitude {var.attitude} [rad]" if var.attitude else f"{var.target} [{var.unit or '-'}]"
        lines += ["", f"    <!-- {escape(what)} -->", f'    <fcs_function name="{table_name(var)}">',
                  "      <function>", "        <table>",
                  f'          <independentVar lookup="row">{SPEED_FUNCTION}</independentVar>']
        if alts.size > 1:
            lines.append('          <independentVar lookup="column">position/h-sl-ft</independentVar>')
        lines.append("          <tableData>")
        if alts.size > 1:
            lines.append("          " + " " * 8 + "".join(_fmt(a) for a in alts))
        for i, s in enumerate(speeds):
            lines.append(f"          {s:8.2f}" + "".join(_fmt(v) for v in values[i, :, j]))
        lines += ["          </tableData>", "        </table>", "      </function>", "    </fcs_function>"]
    lines += ["  </channel>", "</system>", ""]
    return "\n".join(lines)


#: JSBSim's default integrators (FGPropagate: rate rotational Euler, translational AB2, position rotational
#: Euler, translational AB3), restored at the end of the spin-up of :func:`start_script_xml`.
DEFAULT_INTEGRATORS = {
    "simulation/integrator/rate/rotational": 1,
    "simulation/integrator/rate/translational": 3,
    "simulation/integrator/position/rotational": 1,
    "simulation/integrator/position/translational": 4,
}
#: Hold before the release in :func:`start_script_xml` [s]: five time constants of the AH-1S governor's slow
#: mode (~60 s, docs/adapters.md); measured at 60 kt: released after 60 s the AH-1S drifts 0.11 kt, 0.08 deg
#: and 0.6 ft in 5 s, after 300 s 0.004 kt, 0.003 deg and 0.005 ft.
SPIN_UP_S = 300.0


def calibrated_airspeed_m_s(true_airspeed_m_s: float, altitude_m: float) -> float:
    """Calibrated airspeed [m/s] of the true airspeed ``true_airspeed_m_s`` [m/s] at the ISA altitude
    ``altitude_m`` [m] (subsonic compressible pitot relation: the impact pressure
    ``qc = p ((1 + 0.2 M^2)^3.5 - 1)`` read at sea level)."""
    _, p, _, a = isa(altitude_m)
    _, p0, _, a0 = isa(0.0)
    mach = true_airspeed_m_s / a
    qc = p * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)
    return a0 * math.sqrt(5.0 * ((qc / p0 + 1.0) ** (2.0 / 7.0) - 1.0))


def _comment(text: str) -> str:
    """``text`` made safe inside an XML comment (escaped, and no ``--``, which a comment may not hold)."""
    text = escape(text)
    while "--" in text:
        text = text.replace("--", "- -")
    return text


def _airspeed_line(condition: FlightCondition) -> str:
    tas = float(np.linalg.norm(condition.velocity_body(0.0, 0.0)))
    cas = calibrated_airspeed_m_s(tas, condition.altitude_m)
    return (f"     airspeed {tas / KT_TO_M_S:.3f} kt TAS (true; JSBSim's velocities/vtrue-kts) = {cas / KT_TO_M_S:.3f} "
            f"kt CAS (calibrated, ISA; velocities/vc-kts); flight-path speed {condition.speed_m_s / KT_TO_M_S:.3f} kt, "
            f"climb {condition.climb_m_s:.3f} m/s, sideslip {condition.sideslip_deg:g} deg")


def _attitude(mapping: Mapping, x: Sequence[float]) -> tuple[float, float]:
    pairs = list(zip(mapping.variables, x, strict=True))
    theta = next((v for var, v in pairs if var.attitude == "theta"), 0.0)
    phi = next((v for var, v in pairs if var.attitude == "phi"), 0.0)
    return float(theta), float(phi)


def _settings(mapping: Mapping, x: Sequence[float]) -> list[tuple[str, float]]:
    """The properties a start needs besides the initial condition: the mapping's ``[set]``, then the trim's
    controls."""
    sets = [(k, float(v)) for k, v in mapping.set_values.items()]
    return sets + [(var.target, float(v)) for var, v in zip(mapping.variables, x, strict=True) if var.target]


def initial_conditions_xml(mapping: Mapping, condition: FlightCondition, x: Sequence[float], name: str = "trim",
                           note: str = "", spin_up_s: float = SPIN_UP_S) -> str:
    """A JSBSim ``<initialize>`` file at one trim.

    The altitude is ``<altitudeMSL>`` (JSBSim reads ``<altitude>`` as height above the terrain), the header
    states the airspeed as TAS and CAS, the properties to set after loading (an initialization file cannot
    carry them) and the rotor spin-up: JSBSim's FGRotor starts at 1 rpm and its ``rotor-rpm`` cannot be set
    (``<running>`` spins it up at full throttle: 444 rpm on the AH-1S), so the aircraft must be held for
    ``spin_up_s`` with the four integrators at 0 before it is released - :func:`start_script_xml` does it.

    Parameters
    ----------
    mapping : Mapping
        The mapping of the trim.
    condition : FlightCondition
        The flight condition (SI) of the trim.
    x : sequence of float
        The trim values [variables' units].
    name : str, optional
        The file's ``name`` attribute.
    note : str, optional
        A line for the header comment.
    spin_up_s : float, optional
        The hold the header prescribes before the release [s] (default :data:`SPIN_UP_S`).

    Raises
    ------
    ValueError
        A trim value that is not finite.
    """
    x = [float(v) for v in x]
    if not all(math.isfinite(v) for v in x):
        raise ValueError("x: a trim value is not finite")
    theta, phi = _attitude(mapping, x)
    uvw = condition.velocity_body(theta, phi) / FT_TO_M
    holds = ", ".join(f"{k} = 0" for k in DEFAULT_INTEGRATORS)
    back = ", ".join(f"{k} = {v}" for k, v in DEFAULT_INTEGRATORS.items())
    lines = ['<?xml version="1.0"?>',
             f"<!-- Initial conditions at a trim written by rotortrim {__version__}",
             f"     model: {_comment(mapping.name)}; altitude {condition.altitude_m / FT_TO_M:.1f} ft above mean sea level",
             _airspeed_line(condition),
             "     Set these properties after loading (an initialization file cannot carry them):",
             *[f"       {escape(k)} = {v:.9g}" for k, v in _settings(mapping, x)],
             "     ROTOR SPEED: JSBSim starts the rotor at 1 rpm (FGRotor's floor; rotor-rpm is read-only and",
             "     <running> spins it up at full throttle, overspeeding it). The trim is a steady state of the",
             "     governed rotor: released at once the aircraft sinks (the AH-1S: 24 ft in 5 s). To fly: after",
             f"     run_ic, hold for {spin_up_s:g} s with {holds}",
             f"     (the rotor spins up and the governor settles), then set {back}",
             "     (JSBSim's defaults) and fly. The script option of rotortrim export jsbsim-ic writes a JSBSim script",
             "     that does it."]
    if note:
        lines.append(f"     {escape(note)}")
    lines += ["-->", f'<initialize name="{escape(name)}">',
              f'  <ubody unit="FT/SEC"> {uvw[0]:.9f} </ubody>',
              f'  <vbody unit="FT/SEC"> {uvw[1]:.9f} </vbody>',
              f'  <wbody unit="FT/SEC"> {uvw[2]:.9f} </wbody>',
              f'  <phi unit="RAD"> {phi:.12f} </phi>',
              f'  <theta unit="RAD"> {theta:.12f} </theta>',
              '  <psi unit="RAD"> 0.0 </psi>',
              '  <latitude unit="DEG"> 0.0 </latitude>',
              '  <longitude unit="DEG"> 0.0 </longitude>',
              f'  <altitudeMSL unit="FT"> {condition.altitude_m / FT_TO_M:.6f} </altitudeMSL>',
              "</initialize>", ""]
    return "\n".join(lines)


def start_script_xml(mapping: Mapping, condition: FlightCondition, x: Sequence[float], initialize: str, *,
                     dt_s: float = 1.0 / 120.0, spin_up_s: float = SPIN_UP_S, flight_s: float = 60.0) -> str:
    """A JSBSim ``<runscript>`` that starts the trim flying: the aircraft of ``mapping`` with the
    initialization file ``initialize``, the mapping's ``[set]`` properties and the trim's controls, held for
    ``spin_up_s`` (the four integrators at 0: the rotor spins up from JSBSim's 1 rpm, the governor settles),
    then released (JSBSim's default integrators) and flown for ``flight_s`` with the controls fixed.

    Parameters
    ----------
    mapping : Mapping
        The (JSBSim) mapping of the trim.
    condition : FlightCondition
        The flight condition of the trim (for the header).
    x : sequence of float
        The trim values [variables' units].
    initialize : str
        The initialization file as the script names it: JSBSim reads a relative name in the aircraft's
        folder, an absolute path as it is (``load_script(..., initfile)`` / ``JSBSim --initfile`` override it).
    dt_s : float, optional
        The script's step [s] (default JSBSim's 1/120 s, the trim's).
    spin_up_s, flight_s : float, optional
        Hold before the release and flight after it [s].

    Raises
    ------
    ValueError
        A trim value that is not finite, or a non-positive time.
    """
    x = [float(v) for v in x]
    if not all(math.isfinite(v) for v in x):
        raise ValueError("x: a trim value is not finite")
    for key, v in (("dt_s", dt_s), ("spin_up_s", spin_up_s), ("flight_s", flight_s)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{key} = {v!r}: must be a positive number of seconds")
    aircraft = escape(str(mapping.model.get("aircraft", "")), {'"': "&quot;"})
    lines = ['<?xml version="1.0"?>',
             f"<!-- A start that flies, written by rotortrim {__version__}: {_comment(mapping.name)} at its trim",
             _airspeed_line(condition),
             f"     Held {spin_up_s:g} s (integrators 0: the rotor spins up from 1 rpm, the governor settles), "
             f"released at t = {spin_up_s:g} s,",
             f"     then {flight_s:g} s of free flight with the controls fixed. Run it with JSBSim's command-line option script=THIS_FILE "
             "(and root=JSBSIM_ROOT where the aircraft is not in JSBSim's default root)."]
    lines += ["-->", f'<runscript name="rotortrim start: {escape(mapping.name)}">',
              f'  <use aircraft="{aircraft}" initialize="{escape(initialize, {chr(34): "&quot;"})}"/>',
              f'  <run start="0.0" end="{spin_up_s + flight_s:.6f}" dt="{dt_s:.17g}">']
    lines += [f'    <property value="{v:.12g}"> {escape(k)} </property>' for k, v in _settings(mapping, x)]
    for name, when, values in (("hold: rotor spin-up", 0.0, dict.fromkeys(DEFAULT_INTEGRATORS, 0)),
                               ("release", spin_up_s, DEFAULT_INTEGRATORS)):
        lines += [f'    <event name="{name}">',
                  f"      <condition> simulation/sim-time-sec ge {when:.6f} </condition>",
                  *[f'      <set name="{k}" value="{v}"/>' for k, v in values.items()],
                  "    </event>"]
    lines += ["  </run>", "</runscript>", ""]
    return "\n".join(lines)


def write(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (never half-written)."""
    atomic_write(path, lambda fh: fh.write(text))
