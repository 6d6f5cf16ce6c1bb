"""Trims as files a JSBSim simulator loads: a ``<system>`` of trim tables, an ``<initialize>`` file.

* :func:`trim_tables_xml` - the trim variables of a sweep (speeds x altitudes) as ``<fcs_function>`` tables
  against forward speed [kt] and altitude [ft], in the form of the AH-1S's own
  ``Systems/steady_flight_data.xml`` (row: a signed forward ground speed ``rotortrim/trim/v-dir-kts``,
  column: ``position/h-sl-ft``). One function per trim variable, named ``rotortrim/trim/<name>`` (attitudes
  ``rotortrim/trim/<name>-rad``); its comment names the property it trims. With one altitude the tables are
  one-dimensional (speed only).
* :func:`initial_conditions_xml` - one trim as a JSBSim initialization file (body velocities [ft/s],
  attitude [rad], altitude [ft]); the control settings, which an initialization file cannot carry, are listed
  in a comment, with the properties the mapping sets.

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
from rotortrim.condition import FlightCondition

__all__ = ["SPEED_FUNCTION", "initial_conditions_xml", "table_name", "trim_tables_xml", "write"]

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


def initial_conditions_xml(mapping: Mapping, condition: FlightCondition, x: Sequence[float], name: str = "trim",
                           note: str = "") -> str:
    """A JSBSim ``<initialize>`` file at one trim.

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
    """
    x = [float(v) for v in x]
    theta = next((v for var, v in zip(mapping.variables, x, strict=True) if var.attitude == "theta"), 0.0)
    phi = next((v for var, v in zip(mapping.variables, x, strict=True) if var.attitude == "phi"), 0.0)
    uvw = condition.velocity_body(theta, phi) / FT_TO_M
    controls = [f"       {var.target} = {v:.9g}" for var, v in zip(mapping.variables, x, strict=True) if var.target]
    sets = [f"       {k} = {float(v):.9g}" for k, v in mapping.set_values.items()]
    lines = ['<?xml version="1.0"?>',
             f"<!-- Initial conditions at a trim written by rotortrim {__version__}",
             f"     model: {escape(mapping.name)}; speed {condition.speed_m_s / KT_TO_M_S:.3f} kt, climb "
             f"{condition.climb_m_s:.3f} m/s, sideslip {condition.sideslip_deg:g} deg, altitude "
             f"{condition.altitude_m / FT_TO_M:.1f} ft",
             "     Set these properties after loading (an initialization file cannot carry them):",
             *[escape(c) for c in sets + controls]]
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
              f'  <altitude unit="FT"> {condition.altitude_m / FT_TO_M:.6f} </altitude>',
              "</initialize>", ""]
    if not all(math.isfinite(v) for v in x):
        raise ValueError("x: a trim value is not finite")
    return "\n".join(lines)


def write(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (never half-written)."""
    atomic_write(path, lambda fh: fh.write(text))
