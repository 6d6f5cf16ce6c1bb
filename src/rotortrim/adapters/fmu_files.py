"""The parts every FMU rotortrim writes shares: units, variables, the model structure, the archive.

* :func:`unit_definitions` - the ``<UnitDefinitions>`` of the SI units the variables use (signals.py's unit
  strings as the units' names, with their SI base-unit exponents);
* :class:`FmuVariable` and :func:`model_variables_xml` - one ``<ScalarVariable>`` each, with unit, range and
  description;
* :func:`write_fmu` - the archive (``modelDescription.xml``, ``sources/``, ``binaries/``, ``resources/``)
  written to a temporary file beside the target and renamed onto it (:func:`rotortrim._io.atomic_write`):
  an FMU on disk is complete or absent, never half-written.

Imports nothing above the floor but :mod:`rotortrim._io` and :mod:`rotortrim.signals`.
"""

from __future__ import annotations

import math
import os
import uuid
import zipfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from rotortrim import signals as S
from rotortrim._io import atomic_write
from rotortrim._version import __version__

__all__ = ["FmuVariable", "build_description3", "model_description", "model_description3", "model_variables_xml",
           "new_guid", "platform_folder", "platform_tuple3", "unit_definitions", "write_fmu"]

#: SI base-unit exponents (kg, m, s, rad) of every unit an exported variable may carry (signals.UNIT_SUFFIX
#: units; "" is dimensionless and gets no unit).
BASE_UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1}, "s": {"s": 1}, "kg": {"kg": 1}, "rad": {"rad": 1},
    "m/s": {"m": 1, "s": -1}, "m/s^2": {"m": 1, "s": -2},
    "rad/s": {"rad": 1, "s": -1}, "rad/s^2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2}, "N m": {"kg": 1, "m": 2, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3},
}


def new_guid() -> str:
    """A fresh ``{...}`` GUID for a model description (a new one for every export)."""
    return "{" + str(uuid.uuid4()) + "}"


def unit_definitions(units: Iterable[str]) -> str:
    """``<UnitDefinitions>`` of ``units`` (each once, in the order first met); ``ValueError`` for a unit without
    base-unit exponents here."""
    seen: list[str] = []
    for u in units:
        if u and u not in seen:
            if u not in BASE_UNITS:
                raise ValueError(f"unit {u!r}: no SI base units known for it; known: {', '.join(BASE_UNITS)}")
            seen.append(u)
    if not seen:
        return ""
    lines = ["  <UnitDefinitions>"]
    for u in seen:
        attrs = " ".join(f'{k}="{v}"' for k, v in BASE_UNITS[u].items())
        lines.append(f"    <Unit name={quoteattr(u)}><BaseUnit {attrs}/></Unit>")
    lines.append("  </UnitDefinitions>")
    return "\n".join(lines)


@dataclass(frozen=True)
class FmuVariable:
    """One scalar variable of an exported FMU.

    Attributes
    ----------
    name : str
        The FMU's variable name: the signal's name (:mod:`rotortrim.signals`), e.g. ``collective``, ``udot``,
        ``main.thrust``.
    causality : str
        ``input``, ``output`` or ``parameter``.
    unit : str
        SI unit as in signals.py (``""`` dimensionless).
    description : str
        One line.
    start : float or bool, optional
        Start value (inputs and parameters; outputs are calculated).
    min, max : float, optional
        The range.
    kind : str
        ``Real`` or ``Boolean``.
    """

    name: str
    causality: str
    unit: str = ""
    description: str = ""
    start: float | bool | None = None
    min: float | None = None
    max: float | None = None
    kind: str = "Real"

    @classmethod
    def of(cls, signal: S.Signal, causality: str, **kwargs) -> FmuVariable:
        """The variable of ``signal`` (its name, unit and description)."""
        return cls(signal.name, causality, signal.unit, signal.description, **kwargs)


def _num(v: float) -> str:
    if not math.isfinite(v):
        raise ValueError(f"FMU attribute value {v!r}: not finite")
    return repr(float(v))


def _variable_xml(v: FmuVariable, ref: int) -> str:
    variability = {"parameter": "fixed"}.get(v.causality, "continuous" if v.kind == "Real" else "discrete")
    head = (f'    <ScalarVariable name={quoteattr(v.name)} valueReference="{ref}" causality="{v.causality}" '
            f'variability="{variability}"')
    if v.causality == "output":
        head += ' initial="calculated"'
    elif v.causality == "parameter":
        head += ' initial="exact"'
    head += f" description={quoteattr(v.description)}>" if v.description else ">"
    attrs = []
    if v.kind == "Real":
        if v.unit:
            attrs.append(f"unit={quoteattr(v.unit)}")
        if v.min is not None:
            attrs.append(f'min="{_num(v.min)}"')
        if v.max is not None:
            attrs.append(f'max="{_num(v.max)}"')
        if v.start is not None:
            attrs.append(f'start="{_num(float(v.start))}"')
    elif v.start is not None:
        attrs.append(f'start="{"true" if v.start else "false"}"')
    return f"{head}<{v.kind} {' '.join(attrs)}/></ScalarVariable>"


def model_variables_xml(variables: Sequence[FmuVariable], first_reference: int = 0) -> tuple[str, str]:
    """``<ModelVariables>`` of ``variables`` (value references from ``first_reference`` in order) and
    ``<ModelStructure>`` (every output calculated from the states alone: no direct feed-through of an input)."""
    rows = [_variable_xml(v, first_reference + i) for i, v in enumerate(variables)]
    outputs = [i + 1 for i, v in enumerate(variables) if v.causality == "output"]
    unknowns = "\n".join(f'      <Unknown index="{i}" dependencies=""/>' for i in outputs)
    structure = ["  <ModelStructure>"]
    if outputs:
        structure += ["    <Outputs>", unknowns, "    </Outputs>", "    <InitialUnknowns>", unknowns,
                      "    </InitialUnknowns>"]
    structure.append("  </ModelStructure>")
    return "  <ModelVariables>\n" + "\n".join(rows) + "\n  </ModelVariables>", "\n".join(structure)


def model_description(*, model_name: str, model_identifier: str, guid: str, description: str,
                      variables: Sequence[FmuVariable], cosimulation_attrs: Mapping[str, str],
                      source_files: Sequence[str] = (), default_experiment: Mapping[str, float] | None = None,
                      first_reference: int = 0) -> str:
    """The whole FMI 2.0 co-simulation ``modelDescription.xml``.

    Parameters
    ----------
    model_name, model_identifier, guid, description : str
        The model's attributes (the identifier names the binary and the sources).
    variables : sequence of FmuVariable
        In value-reference order from ``first_reference``.
    cosimulation_attrs : mapping
        The ``<CoSimulation>`` element's other attributes (capability flags).
    source_files : sequence of str, optional
        Files under ``sources/`` (a source FMU).
    default_experiment : mapping, optional
        ``startTime``, ``stopTime``, ``stepSize`` [s].
    first_reference : int, optional
        The first value reference.
    """
    mv, ms = model_variables_xml(variables, first_reference)
    cs = " ".join(f'{k}="{v}"' for k, v in {"modelIdentifier": model_identifier, **cosimulation_attrs}.items())
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(model_name)} guid="{guid}"',
             f"  description={quoteattr(description)}",
             f'  generationTool="rotortrim {escape(__version__)}"',
             f'  generationDateAndTime="{datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")}"',
             '  variableNamingConvention="structured" numberOfEventIndicators="0">',
             f"  <CoSimulation {cs}>" if source_files else f"  <CoSimulation {cs}/>"]
    if source_files:
        lines += ["    <SourceFiles>", *[f"      <File name={quoteattr(f)}/>" for f in source_files],
                  "    </SourceFiles>", "  </CoSimulation>"]
    units = unit_definitions(v.unit for v in variables if v.kind == "Real")
    if units:
        lines.append(units)
    if default_experiment:
        lines.append("  <DefaultExperiment " + " ".join(f'{k}="{_num(v)}"' for k, v in default_experiment.items()) + "/>")
    lines += [mv, ms, "</fmiModelDescription>", ""]
    return "\n".join(lines)


def _variable3_xml(v: FmuVariable, ref: int) -> str:
    kind = {"Real": "Float64", "Boolean": "Boolean"}[v.kind]
    attrs = [f"name={quoteattr(v.name)}", f'valueReference="{ref}"', f'causality="{v.causality}"',
             f'variability="{"fixed" if v.causality == "parameter" else "continuous"}"']
    if v.causality == "output":
        attrs.append('initial="calculated"')
    if v.description:
        attrs.append(f"description={quoteattr(v.description)}")
    if v.unit:
        attrs.append(f"unit={quoteattr(v.unit)}")
    for key in ("min", "max", "start"):
        value = getattr(v, key)
        if value is not None:
            attrs.append(f'{key}="{_num(float(value))}"')
    return f"    <{kind} {' '.join(attrs)}/>"


def model_description3(*, model_name: str, model_identifier: str, token: str, description: str,
                       variables: Sequence[FmuVariable], default_experiment: Mapping[str, float],
                       time_reference: int) -> str:
    """An FMI 3.0 co-simulation ``modelDescription.xml`` of ``variables`` (value references from 0 in order,
    the independent variable ``time`` [s] at ``time_reference``; every output calculated from the states
    alone).

    Parameters
    ----------
    model_name, model_identifier, token, description : str
        The model's attributes (``token``: the ``instantiationToken``).
    variables : sequence of FmuVariable
        In value-reference order from 0.
    default_experiment : mapping
        ``startTime``, ``stopTime``, ``stepSize`` [s].
    time_reference : int
        The value reference of ``time``.
    """
    rows = [f'    <Float64 name="time" valueReference="{time_reference}" causality="independent" '
            'variability="continuous" unit="s" description="simulation time"/>']
    rows += [_variable3_xml(v, i) for i, v in enumerate(variables)]
    outputs = [i for i, v in enumerate(variables) if v.causality == "output"]
    units = unit_definitions(["s", *(v.unit for v in variables if v.kind == "Real")])
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName={quoteattr(model_name)} instantiationToken="{token}"',
             f"  description={quoteattr(description)}", f'  generationTool="rotortrim {escape(__version__)}"',
             f'  generationDateAndTime="{datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")}"',
             '  variableNamingConvention="structured">',
             f'  <CoSimulation modelIdentifier="{model_identifier}" canHandleVariableCommunicationStepSize="true" '
             'canGetAndSetFMUState="false" canSerializeFMUState="false" providesDirectionalDerivatives="false" '
             'providesAdjointDerivatives="false" hasEventMode="false"/>',
             units,
             "  <DefaultExperiment " + " ".join(f'{k}="{_num(v)}"' for k, v in default_experiment.items()) + "/>",
             "  <ModelVariables>", *rows, "  </ModelVariables>", "  <ModelStructure>",
             *[f'    <Output valueReference="{i}" dependencies=""/>' for i in outputs],
             *[f'    <InitialUnknown valueReference="{i}" dependencies=""/>' for i in outputs],
             "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def build_description3(model_identifier: str, source: str) -> str:
    """``sources/buildDescription.xml`` of an FMI 3.0 source FMU: one source file ``source``, built as
    ``model_identifier``."""
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>', '<fmiBuildDescription fmiVersion="3.0">',
                      f'  <BuildConfiguration modelIdentifier="{model_identifier}">',
                      f'    <SourceFileSet language="C99"><SourceFile name={quoteattr(source)}/></SourceFileSet>',
                      "  </BuildConfiguration>", "</fmiBuildDescription>", ""])


def platform_tuple3() -> str | None:
    """FMI 3.0's ``binaries/`` folder of this machine (``x86_64-linux``, ``aarch64-darwin`` ...) or None."""
    import platform
    import sys

    arch = {"x86_64": "x86_64", "amd64": "x86_64", "aarch64": "aarch64", "arm64": "aarch64"}.get(
        platform.machine().lower())
    system = {"linux": "linux", "darwin": "darwin", "win32": "windows"}.get(
        "linux" if sys.platform.startswith("linux") else sys.platform)
    return f"{arch}-{system}" if arch and system else None


def platform_folder() -> tuple[str, str] | None:
    """FMI 2.0's ``binaries/`` folder name and shared-library suffix of this machine (``linux64``, ``.so``;
    ``darwin64``, ``.dylib``; ``win64``, ``.dll``), or ``None`` for a 32-bit or unknown platform."""
    import struct
    import sys

    if struct.calcsize("P") != 8:
        return None
    if sys.platform.startswith("linux"):
        return "linux64", ".so"
    if sys.platform == "darwin":
        return "darwin64", ".dylib"
    if sys.platform == "win32":
        return "win64", ".dll"
    return None


def write_fmu(path: str | os.PathLike, files: Mapping[str, bytes | str | Path]) -> Path:
    """Write the FMU archive ``path`` from ``files`` (``{name inside the archive: bytes, text or a file to
    copy}``), atomically: a temporary file in the same folder, renamed onto ``path``."""

    def write(fh) -> None:
        with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as z:
            for name, content in files.items():
                if isinstance(content, Path):
                    z.write(content, name)
                else:
                    z.writestr(name, content.encode("utf-8") if isinstance(content, str) else content)

    return atomic_write(path, write, binary=True)
