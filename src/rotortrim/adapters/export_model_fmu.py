"""The built-in model of any aircraft definition as an FMI 2.0 co-simulation FMU that starts at a trim, and the
mapping that trims it again (``rotortrim trim --model fmu:FILE.fmu --mapping FILE.toml``).

:func:`model_fmu` builds the FMU with pythonfmu (``python -m pythonfmu build``; the slave is
``rotortrim/adapters/data/fmu_model.py``) and replaces pythonfmu's ``modelDescription.xml`` by one with the
units, ranges and descriptions of :mod:`rotortrim.signals` (the same variables, value references and GUID).
``resources/`` holds the slave, ``rotortrim_fmu.json`` (integrator, steps per revolution, the condition, the
trim's full settled state and controls, the variables), the aircraft definition as TOML and its airfoil
files that are not built in.

Runtime needs (where the FMU runs): a host process in which Python runs - FMPy, or any importer into which
``libpython3`` is loaded (pythonfmu's binary calls the Python C API and links no libpython of its own) -
with ``rotortrim`` (numpy, scipy, numba) and ``pythonfmu`` importable; the numba kernels compile on the first
run (about a minute) unless cached. docs/export.md.

:func:`trim_mapping_toml` writes the mapping: the trim variables as the FMU's inputs (controls) and start
parameters (``start.theta``, ``start.phi``: the attitudes), the hold switch ``hold``, the held body states
``start.u`` ... ``start.r`` from the flight condition, the condition's altitude, the six accelerations as
residuals, a communication step of one model step and the built-in trim's run lengths.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.adapters.fmu_files import FmuVariable, model_description, write_fmu
from rotortrim.aircraft.toml_format import toml_string
from rotortrim.aircraft.toml_writer import dump_aircraft_toml
from rotortrim.condition import FlightCondition
from rotortrim.model import layout as L

__all__ = ["BUILD_TIMEOUT_S", "ROTOR_LOADS", "check_trim_variables", "model_fmu", "model_fmu_spec", "trim_mapping_toml"]

#: Longest the pythonfmu build may take [s].
BUILD_TIMEOUT_S = 300.0
#: The rotor outputs an exported FMU reports, per rotor (signals.rotor_outputs names).
ROTOR_LOADS = ("thrust", "torque", "power", "fx", "fy", "fz", "mx", "my", "mz")
_SLAVE = Path(__file__).with_name("data") / "fmu_model.py"
_BODY = S.BODY_STATES[:9]  # u v w p q r phi theta psi: the start (held) body state
_DEG = math.pi / 180.0


def _start_range(sig: S.Signal) -> tuple[float | None, float | None]:
    if sig.unit == "m/s":
        lim = limits.CONDITION["speed_m_s"]
        return lim.lo, lim.hi
    if sig.name in ("phi", "theta"):
        lim = limits.INPUTS["attitude_deg"]
        return lim.lo * _DEG, lim.hi * _DEG
    return None, None


def _variables(sim: Any, condition: FlightCondition, state: np.ndarray, controls: np.ndarray) -> list[FmuVariable]:
    """Parameters, inputs, outputs in value-reference order."""
    alt = limits.CONDITION["altitude_m"]
    ctl = limits.INPUTS["control_deg"]
    out = [FmuVariable("hold", "parameter", description="true: hold mode (body states held at start.*, "
                       "accelerations reported, as in a trim run); false: free flight from start.*", start=False,
                       kind="Boolean"),
           FmuVariable("altitude", "parameter", "m", "ISA altitude of the air and the start height",
                       start=condition.altitude_m, min=alt.lo, max=alt.hi)]
    for sig in _BODY:
        lo, hi = _start_range(sig)
        out.append(FmuVariable(f"start.{sig.name}", "parameter", sig.unit, f"start (hold: held) value: {sig.description}",
                               start=float(state[sig.index]), min=lo, max=hi))
    out += [FmuVariable.of(sig, "input", start=float(u), min=ctl.lo * _DEG, max=ctl.hi * _DEG)
            for sig, u in zip(S.CONTROLS, controls, strict=True)]
    out += [FmuVariable.of(sig, "output") for sig in (*S.BODY_STATES, S.DRIVETRAIN_STATES[1])]
    out += [FmuVariable.of(sig, "output") for sig in _output_signals(sim)]
    out.append(FmuVariable.of(S.TOTAL_POWER, "output"))
    return out


def _output_signals(sim: Any) -> list[S.Signal]:
    names = [s.name for s in (*S.ACCELERATIONS, *S.DRIVETRAIN_OUTPUTS)]
    names += [f"{r.name}.{k}" for r in sim.aircraft.rotors for k in ROTOR_LOADS]
    by_name = {s.name: s for s in sim.output_signals}
    return [by_name[n] for n in names]


def model_fmu_spec(sim: Any, condition: FlightCondition, state, controls) -> dict[str, Any]:
    """The content of ``resources/rotortrim_fmu.json``: what the slave reads (module docstring).

    Parameters
    ----------
    sim : rotortrim.sim.simulator.Simulator
        The aircraft, integrator and steps per revolution.
    condition : FlightCondition
        The trim's flight condition (SI).
    state, controls : array
        The trim's settled state (SI, rad) and controls [rad].
    """
    state = np.asarray(state, dtype=float)
    controls = np.asarray(controls, dtype=float)
    if state.shape != (sim.n_states,) or controls.shape != (len(S.CONTROLS),):
        raise ValueError(f"state {state.shape} / controls {controls.shape}: expected ({sim.n_states},) and "
                         f"({len(S.CONTROLS)},)")
    if not (np.all(np.isfinite(state)) and np.all(np.isfinite(controls))):
        raise ValueError("state / controls: not finite")
    outs = _output_signals(sim)
    variables = _variables(sim, condition, state, controls)
    return {
        "rotortrim_version": __version__,
        "method": sim.method, "steps_per_rev": sim.steps_per_rev, "condition": condition.to_dict(),
        "state": state.tolist(), "controls": [s.name for s in S.CONTROLS], "body_states": [s.name for s in _BODY],
        "state_outputs": {s.name: s.index for s in (*S.BODY_STATES, S.DRIVETRAIN_STATES[1])},
        "outputs": {s.name: s.index for s in outs}, "omega_index": L.X_OMEGA,
        "power_outputs": [s.index for s in outs if s.name.endswith(".power")],
        "variables": [{"name": v.name, "causality": v.causality, "kind": v.kind, "unit": v.unit,
                       **{k: getattr(v, k) for k in ("start", "min", "max") if getattr(v, k) is not None}}
                      for v in variables],
    }


def _aircraft_files(sim: Any, folder: Path) -> list[Path]:
    """``aircraft.toml`` (and ``airfoils/``, the airfoil files that are not built in, the TOML pointing at
    them relative to itself) in ``folder``."""
    from rotortrim.airfoils import builtin_airfoils

    text = dump_aircraft_toml(sim.aircraft)
    files = [folder / "aircraft.toml"]
    builtin = set(builtin_airfoils())
    paths = sorted({a for r in sim.aircraft.rotors for b in r.blades for a in b.airfoils() if a not in builtin})
    if paths:
        (folder / "airfoils").mkdir()
        files.append(folder / "airfoils")
    for i, p in enumerate(paths):
        target = f"airfoils/{i}_{Path(p).name}"
        shutil.copy2(p, folder / target)
        text = text.replace(toml_string(str(p)), toml_string(target))
    files[0].write_text(text, encoding="utf-8")
    return files


def _pythonfmu_build(folder: Path, project: Sequence[Path]) -> Path:
    script = folder / "rotortrim_model.py"
    shutil.copyfile(_SLAVE, script)
    out = folder / "out"
    cmd = [sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(out), *map(str, project)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S, cwd=folder)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"pythonfmu build took longer than {BUILD_TIMEOUT_S:g} s") from None
    built = out / "RotortrimModel.fmu"
    if proc.returncode or not built.is_file():
        tail = (proc.stderr or proc.stdout).strip()[-600:]
        raise RuntimeError(f"pythonfmu build failed (exit status {proc.returncode}): {tail}")
    return built


def model_fmu(path: str | os.PathLike, sim: Any, condition: FlightCondition, state, controls, *,
              name: str = "", description: str = "") -> dict:
    """Write the FMU of ``sim``'s aircraft starting at the trim ``state`` / ``controls`` [SI, rad].

    Parameters
    ----------
    path : str or path-like
        The ``.fmu`` file (written to a temporary file beside it and renamed: complete or absent).
    sim : rotortrim.sim.simulator.Simulator
        The aircraft, integrator and steps per revolution of the trim.
    condition : FlightCondition
        The trim's flight condition (the FMU's air; its altitude is a parameter).
    state, controls : array
        The trim's settled state (every state of ``sim``) and controls [rad].
    name, description : str, optional
        The model's name and one line about it.

    Returns
    -------
    dict
        ``path``, ``guid``, ``model_identifier``, ``step_size_s`` (one model step), ``variables`` (count).

    Raises
    ------
    RuntimeError
        pythonfmu is missing or its build failed (its message quoted).
    ValueError
        A state or control vector of the wrong length or not finite.
    """
    spec = model_fmu_spec(sim, condition, state, controls)
    variables = _variables(sim, condition, np.asarray(state, dtype=float), np.asarray(controls, dtype=float))
    with tempfile.TemporaryDirectory(prefix="rotortrim-fmu-") as d:
        folder = Path(d)
        (folder / "rotortrim_fmu.json").write_text(json.dumps(spec, indent=1), encoding="utf-8")
        project = [folder / "rotortrim_fmu.json", *_aircraft_files(sim, folder)]
        built = _pythonfmu_build(folder, project)
        with zipfile.ZipFile(built) as z:
            members = {n: z.read(n) for n in z.namelist() if not n.endswith("/")}
        root = ET.fromstring(members["modelDescription.xml"])
        cs = dict(root.find("CoSimulation").attrib)  # type: ignore[union-attr]
        identifier = cs.pop("modelIdentifier")
        step = float(sim.dt_s)
        members["modelDescription.xml"] = model_description(
            model_name=name or f"rotortrim {sim.aircraft.name}", model_identifier=identifier, guid=root.get("guid", ""),
            description=description or f"rotortrim built-in model of {sim.aircraft.name} at a trim",
            variables=variables, cosimulation_attrs=cs,
            default_experiment={"startTime": 0.0, "stopTime": 10.0, "stepSize": step}).encode("utf-8")
        written = write_fmu(path, members)
    return {"path": str(written), "guid": root.get("guid"), "model_identifier": identifier, "step_size_s": step,
            "variables": len(variables)}


def check_trim_variables(names: Sequence[str]) -> None:
    """``ValueError`` unless every trim variable of ``names`` is one the FMU takes: a control (its input) or
    the attitude ``pitch`` / ``roll`` (its start parameters ``start.theta`` / ``start.phi``)."""
    allowed = [*(s.name for s in S.CONTROLS), "pitch", "roll"]
    bad = [n for n in names if n not in allowed]
    if bad:
        raise ValueError(f"trim variable {bad[0]!r}: the exported FMU takes the controls and the attitudes "
                         f"(pitch, roll) as trim variables; allowed: {', '.join(allowed)}")


def trim_mapping_toml(fmu_path: str | os.PathLike, mapping_path: str | os.PathLike, sim: Any,
                      variables: Sequence[Any], *, settle_revolutions: int = 4, average_revolutions: int = 1,
                      timeout_s: float = 300.0) -> str:
    """The mapping that trims the FMU at ``fmu_path`` in hold mode as the built-in trim does.

    Parameters
    ----------
    fmu_path, mapping_path : path
        The FMU and the mapping file (``model.path`` is written relative to the mapping where it can be).
    sim : rotortrim.sim.simulator.Simulator
        The FMU's aircraft (its model step is the communication step, a revolution its period).
    variables : sequence of rotortrim.solver.Variable
        The built-in trim's variables (their names, ranges, scales, perturbations and limiters); each must be
        a control or ``pitch`` / ``roll``.
    settle_revolutions, average_revolutions : int, optional
        Hold before the window and the window [main-rotor revolutions].
    timeout_s : float, optional
        Wall-clock limit of one run [s].

    Raises
    ------
    ValueError
        A variable that the FMU does not take (a trim of the rotor speed or of a flight-condition field).
    """
    check_trim_variables([v.name for v in variables])
    attitude = {"pitch": ("theta", "start.theta"), "roll": ("phi", "start.phi")}
    dt = float(sim.dt_s)
    period = sim.steps_per_rev * dt
    fmu, mp = Path(fmu_path).resolve(), Path(mapping_path).resolve()
    rel = os.path.relpath(fmu, mp.parent) if fmu.anchor == mp.anchor else str(fmu)
    lines = [f"# Mapping of the FMU {fmu.name} (rotortrim export fmu): trims it in hold mode as the built-in trim",
             "# trims the built-in model (same variables, ranges and limiters; residuals the six accelerations).",
             f"name = {toml_string('rotortrim ' + sim.aircraft.name + ' (FMU)')}",
             "outputs = [" + ", ".join(toml_string(f"{r.name}.power") for r in sim.aircraft.rotors) + "]", "",
             "[model]", 'kind = "fmu"', f"path = {toml_string(rel)}", "",
             "[hold]", 'switch = "hold"', "value = true", "",
             "[hold.states]", *[f'{s.key} = "start.{s.name}"' for s in S.BODY_STATES[:6]], "",
             "[condition]", 'altitude_m = "altitude"', "",
             "[timing]", f"dt_s = {dt!r}            # one model step: 2 pi / (Omega * {sim.steps_per_rev})",
             f"period_s = {period!r}", f"settle_s = {settle_revolutions * period!r}",
             f"average_revolutions = {int(average_revolutions)}", f"timeout_s = {float(timeout_s)!r}"]
    for v in variables:
        lines += ["", "[[variables]]", f"name = {toml_string(v.name)}"]
        if v.name in attitude:
            lines += [f'attitude = "{attitude[v.name][0]}"', f'variable = "{attitude[v.name][1]}"']
        else:
            lines.append(f"variable = {toml_string(v.name)}")
        lines += [f'unit = "{v.unit}"', f"lower = {float(v.lower)!r}", f"upper = {float(v.upper)!r}",
                  f"scale = {float(v.scale)!r}", f"perturbation = {float(v.perturbation)!r}",
                  f"max_step = {float(v.max_step)!r}"]
    for sig in S.ACCELERATIONS:
        lines += ["", "[[residuals]]", f"name = {toml_string(sig.name)}", f"variable = {toml_string(sig.name)}",
                  f'unit = "{sig.unit}"']
    return "\n".join(lines) + "\n"
