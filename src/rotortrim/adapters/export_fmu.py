"""The linear model at a trim as a self-contained FMI 2.0 or 3.0 co-simulation FMU (C source, no Python on the
target).

:func:`linear_fmu` writes ``modelDescription.xml``, ``sources/<id>.c`` (always) and, where a C compiler
is found, ``binaries/<platform>/<id>.<so|dylib>`` compiled at export. The C file is
``rotortrim/adapters/data/linear_core.c`` (the model) and ``linear_fmi2.c`` or ``linear_fmi3.c`` (the FMI
functions) with the model's numbers filled in (every float64 written with
``repr``, so exactly): the FMU integrates ``dx' = A dx + B du`` exactly for inputs held over each
communication step (zero-order hold), by the matrix exponential of ``[A B; 0 0] h`` computed inside the FMU
for the step size ``h`` it is given (once per step size). That is also what python-control's
``forced_response`` / ``step_response`` compute for a constant input (their first-order hold equals the zero-order
hold when the input does not change between samples), so a step response of the FMU and of
``LinearModel.to_statespace()`` agree to round-off.

Variables (names, units and descriptions from :mod:`rotortrim.signals`): inputs the controls [rad],
starting at the trim's, range ``limits.INPUTS["control_deg"]``; outputs the linear model's states (``u v w``
[m/s], ``p q r`` [rad/s], ``phi theta psi`` [rad]), trim value plus departure.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.adapters.fmu_files import (
    FmuVariable,
    build_description3,
    model_description,
    model_description3,
    new_guid,
    platform_folder,
    platform_tuple3,
    write_fmu,
)

__all__ = ["COMPILE_TIMEOUT_S", "FMI_VERSIONS", "c_array", "find_compiler", "linear_fmu", "model_identifier"]

#: Longest a compilation at export may take [s] before it is abandoned (the FMU is then written source-only).
COMPILE_TIMEOUT_S = 120.0
_DATA = Path(__file__).with_name("data")
#: The FMI versions :func:`linear_fmu` writes.
FMI_VERSIONS = ("2.0", "3.0")
#: The FMI 3.0 API functions the linear FMU implements; the others of the standard it exports as stubs that
#: report an error (an importer such as FMPy loads every one).
_FMI3_IMPLEMENTED = {"GetVersion", "SetDebugLogging", "InstantiateCoSimulation", "InstantiateModelExchange",
                     "InstantiateScheduledExecution", "FreeInstance", "EnterInitializationMode",
                     "ExitInitializationMode", "EnterStepMode", "Terminate", "Reset", "GetFloat64", "SetFloat64",
                     "DoStep"}
_FMI3_API = (
    "GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation InstantiateScheduledExecution "
    "FreeInstance EnterInitializationMode ExitInitializationMode EnterEventMode Terminate Reset GetFloat32 "
    "GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32 GetUInt32 GetInt64 GetUInt64 GetBoolean GetString "
    "GetBinary GetClock SetFloat32 SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 SetInt64 "
    "SetUInt64 SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies GetVariableDependencies "
    "GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState DeserializeFMUState "
    "GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode ExitConfigurationMode "
    "GetIntervalDecimal GetIntervalFraction GetShiftDecimal GetShiftFraction SetIntervalDecimal "
    "SetIntervalFraction SetShiftDecimal SetShiftFraction EvaluateDiscreteStates UpdateDiscreteStates "
    "EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates GetContinuousStateDerivatives "
    "GetEventIndicators GetContinuousStates GetNominalsOfContinuousStates GetNumberOfEventIndicators "
    "GetNumberOfContinuousStates EnterStepMode GetOutputDerivatives DoStep ActivateModelPartition"
).split()


def model_identifier(path: str | os.PathLike) -> str:
    """The FMU's model identifier from its file name ``path``: the stem with every character that is not a C
    identifier's replaced by ``_`` (and a leading ``_`` before a digit)."""
    stem = re.sub(r"\W", "_", Path(path).stem, flags=re.ASCII) or "model"
    return f"_{stem}" if stem[0].isdigit() else stem


def c_array(values: np.ndarray) -> str:
    """A C initialiser of ``values``, a 1-D or 2-D float64 array (any unit, kept: SI in the FMUs), every number
    exact (``repr``); ``ValueError`` for a non-finite value."""
    a = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError("c_array: a value is not finite")
    if a.ndim == 1:
        return "{" + ", ".join(repr(float(v)) for v in a) + "}"
    return "{\n    " + ",\n    ".join(c_array(row) for row in a) + "}"


def find_compiler() -> str | None:
    """The C compiler used at export: ``$CC``, else ``cc`` or ``gcc`` on the PATH (``None``: none found)."""
    cc = os.environ.get("CC")
    if cc and shutil.which(cc):
        return shutil.which(cc)
    for name in ("cc", "gcc"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _compile(source: str, identifier: str, compiler: str) -> tuple[bytes | None, str]:
    """Compile ``source`` into this platform's shared library; (its bytes or None, what happened)."""
    where = platform_folder()
    if where is None or where[0] == "win64":
        return None, "no binary: compiling at export is done on 64-bit Linux and macOS only"
    with tempfile.TemporaryDirectory(prefix="rotortrim-fmu-cc-") as d:
        src, lib = Path(d, f"{identifier}.c"), Path(d, f"{identifier}{where[1]}")
        src.write_text(source, encoding="utf-8")
        cmd = [compiler, "-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-o", str(lib), str(src), "-lm"]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired) as exc:
            return None, f"no binary: {' '.join(cmd[:1])} failed ({exc})"
        if proc.returncode or not lib.is_file():
            return None, f"no binary: {compiler} exit status {proc.returncode}: {proc.stderr.strip()[-400:]}"
        return lib.read_bytes(), f"compiled with {compiler}"


def _source(model: Any, guid: str, header: str, fmi_version: str = "2.0") -> str:
    a, b = np.asarray(model.a, dtype=float), np.asarray(model.b, dtype=float)
    x0, u0 = np.asarray(model.x0, dtype=float), np.asarray(model.u0, dtype=float)
    n, m = a.shape[0], b.shape[1]
    if a.shape != (n, n) or b.shape != (n, m) or x0.shape != (n,) or u0.shape != (m,):
        raise ValueError(f"linear model: A {a.shape}, B {b.shape}, x0 {x0.shape}, u0 {u0.shape} do not fit together")
    lim = limits.INPUTS["control_deg"]
    fill = {"HEADER": header.replace("*/", "* /"), "NX": str(n), "NU": str(m), "GUID": guid,
            "A": c_array(a), "B": c_array(b), "X0": c_array(x0), "U0": c_array(u0),
            "UNAMES": "{" + ", ".join(json.dumps(sig.name) for sig in model.input_signals) + "}",
            "UMIN": c_array(np.full(m, math.radians(lim.lo))), "UMAX": c_array(np.full(m, math.radians(lim.hi)))}
    fill["FMI"] = fmi_version
    api = "linear_fmi2.c" if fmi_version == "2.0" else "linear_fmi3.c"
    text = (_DATA / "linear_core.c").read_text(encoding="utf-8") + (_DATA / api).read_text(encoding="utf-8")
    fill["UNSUPPORTED"] = "\n".join(f"UNSUPPORTED(fmi3{n})" for n in _FMI3_API if n not in _FMI3_IMPLEMENTED)
    for k, v in fill.items():
        text = text.replace(f"@{k}@", v)
    return text


def _variables(model: Any) -> list[FmuVariable]:
    lim = limits.INPUTS["control_deg"]
    inputs: Sequence[S.Signal] = model.input_signals
    states: Sequence[S.Signal] = model.state_signals
    out = [FmuVariable.of(s, "input", start=float(v), min=math.radians(lim.lo), max=math.radians(lim.hi))
           for s, v in zip(inputs, np.asarray(model.u0, dtype=float), strict=True)]
    return out + [FmuVariable.of(s, "output") for s in states]


def _description(fmi_version: str, model: Any, identifier: str, guid: str, name: str, description: str,
                 experiment: dict[str, float]) -> dict[str, str]:
    """``modelDescription.xml`` (and, for FMI 3.0, ``sources/buildDescription.xml``) of the linear FMU."""
    if fmi_version == "3.0":
        return {"modelDescription.xml": model_description3(
                    model_name=name, model_identifier=identifier, token=guid, description=description or name,
                    variables=_variables(model), default_experiment=experiment, time_reference=1000),
                "sources/buildDescription.xml": build_description3(identifier, f"{identifier}.c")}
    return {"modelDescription.xml": model_description(
        model_name=name, model_identifier=identifier, guid=guid, description=description or name,
        variables=_variables(model), source_files=[f"{identifier}.c"],
        cosimulation_attrs={"canHandleVariableCommunicationStepSize": "true", "canNotUseMemoryManagementFunctions":
                            "true", "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
                            "providesDirectionalDerivative": "false"},
        default_experiment=experiment)}


def linear_fmu(path: str | os.PathLike, model: Any, *, name: str = "rotortrim linear model",
               description: str = "", compiler: str | None | bool = None,
               step_size_s: float = 0.01, stop_time_s: float = 10.0, fmi_version: str = "2.0") -> dict:
    """Write the linear model ``model`` as an FMI 2.0 (or 3.0) co-simulation FMU at ``path``.

    Parameters
    ----------
    path : str or path-like
        The ``.fmu`` file (written to a temporary file beside it and renamed: complete or absent).
    model : rotortrim.flight.linear.LinearModel
        ``a`` (n x n), ``b`` (n x m), ``x0`` (n,), ``u0`` (m,), ``state_signals``, ``input_signals``.
    name, description : str, optional
        The model's name and one line about it (the trim it was made at).
    compiler : str, None or False, optional
        The C compiler (default :func:`find_compiler`); ``False``: write a source-only FMU.
    step_size_s, stop_time_s : float, optional
        The ``DefaultExperiment`` a tool starts with [s] (any step size works).
    fmi_version : str, optional
        ``"2.0"`` (default) or ``"3.0"`` (:data:`FMI_VERSIONS`).

    Returns
    -------
    dict
        ``path``, ``model_identifier``, ``guid``, ``binary`` (the archive member or ``None``), ``build`` (what
        the compilation did), ``fmi_version``.

    Raises
    ------
    ValueError
        Shapes that do not fit together, a non-finite number, or an FMI version not in :data:`FMI_VERSIONS`.
    """
    if fmi_version not in FMI_VERSIONS:
        raise ValueError(f"fmi_version = {fmi_version!r}: allowed {', '.join(FMI_VERSIONS)}")
    identifier = model_identifier(path)
    guid = new_guid()
    header = f"{name}: written by rotortrim {__version__}. {description}".strip()
    source = _source(model, guid, header, fmi_version)
    experiment = {"startTime": 0.0, "stopTime": stop_time_s, "stepSize": step_size_s}
    files: dict[str, bytes | str | Path] = {**_description(fmi_version, model, identifier, guid, name, description,
                                                           experiment), f"sources/{identifier}.c": source}
    cc = find_compiler() if compiler is None else (compiler or None)
    binary, build = None, ("no binary: source-only FMU, as asked (compile sources/*.c for the target)"
                           if compiler is False else
                           "no binary: source-only FMU (no C compiler found; compile sources/*.c for the target)")
    if cc:
        lib, build = _compile(source, identifier, str(cc))
        where = platform_folder()
        folder = None if where is None else where[0] if fmi_version == "2.0" else platform_tuple3()
        if lib is not None and where is not None and folder is not None:
            binary = f"binaries/{folder}/{identifier}{where[1]}"
            files[binary] = lib
            build += f" for {folder}"
    written = write_fmu(path, files)
    return {"path": str(written), "model_identifier": identifier, "guid": guid, "binary": binary, "build": build,
            "fmi_version": fmi_version}
