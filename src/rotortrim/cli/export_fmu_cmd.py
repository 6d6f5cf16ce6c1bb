"""``rotortrim export fmu``: the built-in model of an aircraft, trimmed, as an FMI 2.0 co-simulation FMU.

* ``rotortrim export fmu --aircraft bell206 --speed 30 --out bell206.fmu``: the nonlinear model (pythonfmu;
  needs Python with rotortrim where it runs) starting at the trim, and ``bell206.toml`` beside it (or
  ``--mapping-out``), the mapping with which ``rotortrim trim --model fmu:bell206.fmu --mapping bell206.toml``
  trims it again.
* ``rotortrim export fmu --linear ... --out lin.fmu``: the linear model at the trim, self-contained (C source,
  compiled at export where a C compiler is found; ``--no-compile``: source only).

Exit codes: 0 written, 1 the trim did not converge (nothing written), 2 bad input (before the trim), 3 written,
the trim converged beyond a limit of the aircraft (as ``rotortrim trim``).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from pathlib import Path

from rotortrim import limits
from rotortrim._version import __version__
from rotortrim.cli import common as C
from rotortrim.cli import guard

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    """Wire ``rotortrim export fmu`` into the ``export`` subcommands ``sub``."""
    from rotortrim.sim.simulator import METHODS

    p = sub.add_parser("fmu", help="the built-in model (or its linear model) at a trim as an FMI 2.0 "
                       "co-simulation FMU",
                       description="Trim the built-in model of --aircraft at the flight condition and write it as an "
                       "FMI 2.0 co-simulation FMU that starts at the trim (inputs: the controls [rad]; outputs: body "
                       "states, accelerations, rotor loads and power, SI) with the mapping that trims it again; with "
                       "--linear the linear model at the trim as a self-contained C FMU. Exit code 0: written, "
                       "1: the trim did not converge (nothing written), 2: bad input, 3: written, the trim beyond a "
                       "limit of the aircraft. See docs/export.md.")
    C.add_aircraft_args(p)
    C.add_condition_args(p)
    s = p.add_argument_group("trim")
    s.add_argument("--epsilon", type=C.number("residual norm", gt=0), default=1e-6, metavar="E",
                   help="the trim's convergence: norm of the six residuals below E (default 1e-6: the FMU starts "
                   "at a tight trim)")
    s.add_argument("--max-iterations", type=C.number("iterations", ge=1, integer=True), default=20, metavar="N",
                   help="most Newton iterations (default 20)")
    s.add_argument("--integrator", choices=tuple(METHODS), default="rk3", help="time integrator (default rk3)")
    s.add_argument("--steps-per-rev", type=C.number("steps", integer=True, limit=limits.INPUTS["steps_per_rev"]),
                   default=36, metavar="N", help="integration steps per main-rotor revolution (default 36)")
    o = p.add_argument_group("output")
    o.add_argument("--linear", action="store_true",
                   help="the linear model at the trim (A, B of u v w p q r phi theta psi and the controls) as a "
                   "self-contained FMU (C, no Python on the target)")
    o.add_argument("--fmi-version", choices=("2.0", "3.0"), default="2.0",
                   help="--linear: the FMI version of the FMU (default 2.0; the nonlinear FMU is FMI 2.0)")
    o.add_argument("--no-compile", dest="compile", action="store_false", default=True,
                   help="--linear: write the C source only (no binaries/), even where a compiler is found")
    o.add_argument("--out", type=C.output_path(), required=True, metavar="FILE.fmu", help="the FMU to write")
    o.add_argument("--mapping-out", type=C.output_path(), default=None, metavar="FILE.toml",
                   help="the mapping that trims the FMU again (default: --out with .toml; not with --linear)")
    o.add_argument("--json", type=C.output_path(allow_stdout=True), metavar="PATH|-",
                   help="what was written and the trim, as JSON ('-': standard output)")
    p.set_defaults(func=run)


def _check(args: argparse.Namespace) -> str | None:
    """Every flag problem before the trim; the mapping's path (None with --linear)."""
    if Path(args.out).suffix.lower() != ".fmu":
        raise C.CliError(f"--out {args.out}: an FMU's file name ends in .fmu")
    if args.linear:
        if args.mapping_out is not None:
            raise C.CliError(f"--mapping-out {args.mapping_out}: the linear FMU has no mapping (it is no hold-mode "
                             "model); leave --linear out for the nonlinear FMU and its mapping")
        mapping = None
    else:
        if not args.compile:
            raise C.CliError("--no-compile: for --linear only (the nonlinear FMU's binary is pythonfmu's)")
        if args.fmi_version != "2.0":
            raise C.CliError(f"--fmi-version {args.fmi_version}: for --linear only (pythonfmu builds FMI 2.0 FMUs; "
                             "allowed without --linear: 2.0)")
        if importlib.util.find_spec("pythonfmu") is None:
            raise C.CliError("--out: the nonlinear FMU is built with pythonfmu, which is not installed "
                             "(pip install 'rotortrim[fmi]'); --linear needs no Python package")
        mapping = args.mapping_out or str(Path(args.out).with_suffix(".toml"))
        if args.mapping_out is None:
            problem = guard.output_file_problem(mapping)
            if problem is not None:
                raise C.CliError(f"--mapping-out (default {mapping}): {problem}")
    paths = {"--out": args.out, "--mapping-out": mapping, "--json": None if args.json == "-" else args.json}
    seen: dict[str, str] = {}
    for flag, path in paths.items():
        if path is None:
            continue
        real = os.path.realpath(path)
        if real in seen:
            raise C.CliError(f"{flag} {path}: the same file as {seen[real]}; give each output its own file")
        seen[real] = flag
    return mapping


def _mapping_problem(aircraft) -> str | None:
    """Why no mapping can trim the FMU of ``aircraft`` again (its [trim] table's variables), or None."""
    from rotortrim.adapters.export_model_fmu import check_trim_variables
    from rotortrim.problems.configuration import axis_specs

    try:
        check_trim_variables([spec[0] for spec in axis_specs(aircraft)[0]])
    except ValueError as exc:
        return f"{exc} (its [trim] table)"
    return None


def _write(args: argparse.Namespace, trimmed, condition, mapping: str | None) -> dict:
    p = trimmed.problem
    note = f"trim at {condition.describe()}, residual norm {trimmed.residual_norm:.3e}"
    if args.linear:
        from rotortrim.adapters.export_fmu import linear_fmu
        from rotortrim.flight.linear import linearize

        model = linearize(p.simulator, trimmed.state, trimmed.controls_rad, condition)
        with guard.writing("--out", args.out):
            return linear_fmu(args.out, model, name=f"rotortrim {p.simulator.aircraft.name} linear",
                              description=f"linear model of {p.simulator.aircraft.name}: {note}",
                              compiler=None if args.compile else False, fmi_version=args.fmi_version)
    from rotortrim._io import atomic_write_text
    from rotortrim.adapters.export_model_fmu import model_fmu, trim_mapping_toml

    text = None if mapping is None else trim_mapping_toml(args.out, mapping, p.simulator, p.variables)
    try:
        with guard.writing("--out", args.out):
            info = model_fmu(args.out, p.simulator, condition, trimmed.state, trimmed.controls_rad,
                             description=f"rotortrim built-in model of {p.simulator.aircraft.name}: {note}")
    except RuntimeError as exc:
        raise C.CliError(f"--out {args.out}: {exc}; nothing was written") from None
    if mapping is not None and text is not None:
        with guard.writing("--mapping-out", mapping):
            atomic_write_text(mapping, text)
    return {**info, "mapping": mapping}


def run(args: argparse.Namespace) -> int:
    """``rotortrim export fmu``."""
    from rotortrim.problems.front import trim
    from rotortrim.problems.rotorcraft import TrimSettings

    mapping = _check(args)
    aircraft = C.aircraft_from_args(args)
    condition = C.condition_from_args(args)
    no_mapping = None if args.linear else _mapping_problem(aircraft)
    if no_mapping is not None:  # the FMU is written, its mapping cannot be: refused if asked for by name
        if args.mapping_out is not None:
            raise C.CliError(f"--mapping-out {args.mapping_out}: --aircraft {args.aircraft}: {no_mapping}")
        mapping = None
    try:
        trimmed = trim(aircraft, condition, epsilon=args.epsilon, max_iterations=args.max_iterations,
                       settings=TrimSettings(integrator=args.integrator, steps_per_rev=args.steps_per_rev))
    except ValueError as exc:
        raise C.CliError(str(exc)) from None
    if not trimmed.success:
        print(f"rotortrim export: the trim did not converge: {trimmed.message}; {args.out} not written",
              file=sys.stderr)
        return C.EXIT_FAILED
    try:
        info = _write(args, trimmed, condition, mapping)
    except C.CliError:
        raise
    except ValueError as exc:  # the model at the trim: a linearisation that went non-finite
        print(f"rotortrim export: {exc}; {args.out} not written", file=sys.stderr)
        return C.EXIT_FAILED
    if no_mapping is not None:
        print(f"rotortrim export: note: no mapping written: {no_mapping}", file=sys.stderr)
    data = {"rotortrim_version": __version__, "kind": "linear" if args.linear else "nonlinear",
            "fmi_version": args.fmi_version, **info,
            "aircraft": {"name": aircraft.name, "source": aircraft.source}, "condition": condition.describe(),
            "trim": trimmed.to_dict(include_history=False)}
    if args.json is not None:
        C.write_json(data, args.json)
    if args.json != "-":
        print(f"rotortrim export fmu: {aircraft.name}, trim residual norm {trimmed.residual_norm:.3e} in "
              f"{trimmed.nit} iterations")
        if args.linear:
            print(f"  {info['build']}")
        print(f"written: {info['path']}" + (f", {mapping}" if mapping else ""))
    if not trimmed.within_limits:
        print(f"rotortrim export: warning: {trimmed.message}", file=sys.stderr)
        return C.EXIT_BEYOND_LIMITS
    return C.EXIT_OK
