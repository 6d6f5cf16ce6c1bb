"""Models rotortrim did not write on the command line: ``trim --model`` and ``rotortrim export``.

* ``rotortrim trim --model jsbsim:ah1s`` (a built-in mapping), ``--model jsbsim:MAPPING.toml``, or
  ``--model fmu:MODEL.fmu --mapping MAPPING.toml``: hold-mode trim through :mod:`rotortrim.adapters`.
* ``rotortrim export jsbsim --model ... --speeds-kt 0,20,... --altitudes-ft 1000 --out trim.xml``: a sweep of
  trims written as a JSBSim ``<system>`` of tables (the AH-1S's form); ``rotortrim export jsbsim-ic --model
  ... --speed V --out ic.xml``: one trim as a JSBSim initialization file.

Exit codes as everywhere: 0 converged (file written), 1 not converged (no table / IC file written; the JSON,
if asked for, says which point failed), 2 bad input (a flag, a mapping, a model that does not load), found
before any trim runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time

import numpy as np

from rotortrim.cli import common as C
from rotortrim.cli import guard

__all__ = ["add_model_args", "add_parser", "run_trim"]

SCHEMES = ("jsbsim", "fmu")
KT_TO_M_S = 1852.0 / 3600.0
FT_TO_M = 0.3048


def add_model_args(p: argparse.ArgumentParser) -> None:
    """``--model KIND:WHAT`` and ``--mapping FILE``."""
    g = p.add_argument_group("foreign model (instead of the built-in one)")
    g.add_argument("--model", metavar="jsbsim:NAME|jsbsim:MAPPING.toml|fmu:MODEL.fmu", default=None,
                   help="trim a model rotortrim did not write: a JSBSim aircraft through a built-in mapping "
                   "(jsbsim:ah1s) or a mapping file, or a co-simulation FMU (with --mapping); see docs/adapters.md")
    g.add_argument("--mapping", metavar="FILE", default=None,
                   help="TOML mapping of the model's trim variables, residuals and timing (required for fmu:)")


def load_problem(args: argparse.Namespace, condition):
    """The :class:`~rotortrim.solver.TrimProblem` of ``--model`` / ``--mapping`` at ``condition``; every
    problem with the flags, the mapping or the model becomes a :class:`CliError` naming the flag."""
    from rotortrim.adapters import AdapterUnavailable, MappingError, ModelError, load_mapping

    spec = str(args.model)
    scheme, sep, what = spec.partition(":")
    if not sep or scheme not in SCHEMES or not what:
        raise C.CliError(f"--model {spec!r}: expected jsbsim:NAME, jsbsim:MAPPING.toml or fmu:MODEL.fmu")
    try:
        if scheme == "jsbsim":
            from rotortrim.adapters.jsbsim import JSBSimTrimProblem, jsbsim_mapping

            if args.mapping is not None:  # jsbsim:AIRCRAFT with a mapping file: that aircraft, that mapping
                mapping = jsbsim_mapping(load_mapping(args.mapping))
                mapping = dataclasses.replace(mapping, model={**mapping.model, "aircraft": what})
            else:
                mapping = jsbsim_mapping(what)
            return JSBSimTrimProblem(mapping, condition)
        from rotortrim.adapters.fmi import FMUTrimProblem

        if args.mapping is None:
            raise C.CliError(f"--mapping: required with --model {spec} (which FMU variables are the trim "
                             "variables, residuals and hold switch)")
        return FMUTrimProblem(load_mapping(args.mapping), condition, what)
    except AdapterUnavailable as exc:
        raise C.CliError(f"--model {spec}: {exc}") from None
    except MappingError as exc:
        raise C.CliError(f"--mapping {exc}" if args.mapping else f"--model {spec}: {exc}") from None
    except ModelError as exc:
        raise C.CliError(f"--model {spec}: {exc}") from None
    except ValueError as exc:  # a flight condition the model cannot take
        raise C.CliError(C.flagify(str(exc), C.CONDITION_FLAGS)) from None


def _refuse_builtin_flags(args: argparse.Namespace) -> None:
    used = [flag for attr, flag in (("mass", "--mass"), ("cg", "--cg")) if getattr(args, attr, None) is not None]
    if getattr(args, "aircraft", C.DEFAULT_AIRCRAFT) != C.DEFAULT_AIRCRAFT:
        used.append("--aircraft")
    if getattr(args, "initial", None):
        used.append("--initial")
    if getattr(args, "harmonics", None) is not None:
        used.append("--harmonics")
    if getattr(args, "plot", None) is not None:  # refused before the trim, not after it (and its JSON)
        used.append("--plot")
    if used:
        raise C.CliError(f"{', '.join(used)}: for the built-in model only; a --model is described by its mapping")


def _solve(problem, args, x0=None, progress: str | None = None):
    """The trim of ``problem``; with ``progress``, its iterations drawn on a terminal under that title
    (rotortrim._longrun.show_progress, as the built-in trim's)."""
    from rotortrim._longrun import report as report_progress
    from rotortrim._longrun import show_progress
    from rotortrim.solver import solve

    n = args.max_iterations
    if progress is None:
        return solve(problem, x0, epsilon=args.epsilon, max_iterations=n)

    def callback(rec) -> None:
        report_progress(rec.iteration / n, f"iteration {rec.iteration} of at most {n}, residual norm {rec.norm:.3e}")

    with show_progress(progress):
        return solve(problem, x0, epsilon=args.epsilon, max_iterations=n, callback=callback)


def _signal(name: str, unit: str):
    """A foreign model's variable or residual as a signal (its unit as the mapping states it)."""
    from rotortrim import signals as S

    return S.Signal(name, unit if unit in S.UNIT_SUFFIX else "", "")


def _si_key(sig) -> str:
    from rotortrim import signals as S

    suffix = S.unit_suffix(sig.unit)
    return f"{sig.name}_{suffix}" if suffix else sig.name


def _result_dict(problem, result, condition) -> dict:
    """The JSON document of ``trim --model``: the built-in trims' schema (``rotortrim_version``, ``status``,
    ``message``, the verdict and diagnosis, unit-suffixed keys, angles in deg, the history under ``result``)."""
    from rotortrim._version import __version__
    from rotortrim.solver.verdict import judged

    m = problem.mapping
    d = result.to_dict(include_history=True)
    d.pop("jac", None)
    vsig = [_signal(n, u) for n, u in zip(result.variable_names, result.variable_units, strict=True)]
    rsig = [_signal(n, u) for n, u in zip(result.residual_names, result.residual_units, strict=True)]
    units = {s.display_key: s.display_unit for s in vsig} | {_si_key(s): s.unit for s in rsig}
    verdict = m.verdict(result.x)
    reason, code, message = judged(result, verdict)
    diagnosis = result.diagnosis
    return {"rotortrim_version": __version__,
            "model": {"kind": m.kind, "name": m.name, "mapping": m.source}, "condition": condition.to_dict(),
            "converged": bool(result.success), "status": reason, "status_code": code,
            "message": message, "epsilon": result.options.get("epsilon"), **verdict.to_dict(),
            "diagnosis": None if diagnosis is None else diagnosis.to_dict(),
            "variables": {s.display_key: float(v) * s.display_factor for s, v in zip(vsig, result.x, strict=True)},
            "residuals": {_si_key(s): float(v) for s, v in zip(rsig, result.residuals, strict=True)},
            "units": units,
            "residual_norm": result.residual_norm, "iterations": result.nit, "simulations": result.nsim,
            "elapsed_s": result.elapsed_s, "outputs": result.outputs, "result": d}


def _report(d: dict, system: str = "si") -> str:
    from rotortrim.sim.condition import FlightCondition

    c = d["condition"]
    where = (f"speed {c['speed_m_s']:g} m/s, climb {c['climb_m_s']:g} m/s, sideslip {c['sideslip_deg']:g} deg, "
             f"altitude {c['altitude_m']:g} m") if system == "si" else C.describe_condition(
        FlightCondition(**{k: c[k] for k in FlightCondition.fields()}), system)
    lines = [f"rotortrim trim: {d['model']['name']} ({d['model']['kind']}), {where}",
             ("CONVERGED BEYOND LIMITS: " if d["converged"] and not d["within_limits"] else
              "CONVERGED: " if d["converged"] else "NOT CONVERGED: ") + str(d["message"])]
    if not d["converged"]:
        lines.append("  (the values below are those of the best iterate)")
    units = d["units"]
    lines.append(C.table(("variable", "value", "unit"),
                         [[k, C.fmt(v, ".6f"), units.get(k, "")] for k, v in d["variables"].items()]))
    lines.append(C.table(("residual", "value", "unit"),
                         [[k, C.fmt(v, ".3e"), units.get(k, "")] for k, v in d["residuals"].items()]))
    lines.append(f"  residual norm {C.fmt(d['residual_norm'], '.3e')}, epsilon {C.fmt(d['epsilon'], 'g')}, "
                 f"iterations {d['iterations']}, simulations {d['simulations']}, elapsed {d['elapsed_s']:.2f} s")
    return "\n".join(lines)


def run_trim(args: argparse.Namespace) -> int:
    """``rotortrim trim --model ...``."""
    _refuse_builtin_flags(args)
    condition = C.condition_from_args(args)
    problem = load_problem(args, condition)
    result = _solve(problem, args, progress="rotortrim trim")
    d = _result_dict(problem, result, condition)
    units = getattr(args, "units", "si")
    if units != "si":
        d[units] = C.companions(d, units)
    if args.json is not None:
        C.write_json(d, args.json)
    if args.json != "-":
        print(_report(d, units))
    elif not d["converged"]:
        print(f"rotortrim trim: not converged: {d['message']}", file=sys.stderr)
    if d["converged"] and not d["within_limits"]:
        print(f"rotortrim trim: warning: {d['message']}", file=sys.stderr)
        return C.EXIT_BEYOND_LIMITS
    return C.EXIT_OK if d["converged"] else C.EXIT_FAILED


# -------------------------------------------------------------------------------------------- export


def _number_list(unit: str, *, ge: float | None = None, least: int = 1):
    """argparse type: comma-separated, strictly increasing numbers in ``unit``, at least ``least`` of them."""
    one = C.number(unit, ge=ge)

    def parse(text: str):
        try:
            values = [one(t) for t in text.split(",") if t.strip()]
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"invalid list {text!r}: {exc}") from None
        if len(values) < least or any(b <= a for a, b in zip(values, values[1:], strict=False)):
            many = f"at least {least} " if least > 1 else ""
            raise argparse.ArgumentTypeError(f"invalid list {text!r}: expected {many}strictly increasing numbers "
                                             f"({unit}), comma-separated")
        return values

    parse.__name__ = "list"
    return parse


def _solver_args(p: argparse.ArgumentParser) -> None:
    s = p.add_argument_group("solver")
    s.add_argument("--epsilon", type=C.number("residual norm", gt=0), default=1e-3, metavar="E",
                   help="convergence: Euclidean norm of the SI residuals below E (default 0.001)")
    s.add_argument("--max-iterations", type=C.number("iterations", ge=1, integer=True), default=20, metavar="N",
                   help="most Newton iterations per trim (default 20)")


def add_parser(subparsers) -> None:
    """Wire ``rotortrim export jsbsim``, ``rotortrim export jsbsim-ic`` and ``rotortrim export fmu``."""
    p = subparsers.add_parser("export", help="write trims as files a simulator loads (JSBSim tables, initial "
                              "conditions and a start script, FMUs)",
                              description="Trim a model (--model) and write the trims for a simulator. Exit code 0: "
                              "written, 1: a trim did not converge (nothing written), 2: bad input.")
    sub = p.add_subparsers(dest="format", metavar="{jsbsim,jsbsim-ic,fmu}")
    sub.required = True
    t = sub.add_parser("jsbsim", help="a sweep as a JSBSim <system> of trim tables against speed and altitude",
                       description="Trim at every speed and altitude and write the trim variables as JSBSim "
                       "<fcs_function> tables (rows: forward speed [kt], columns: altitude [ft]), as the AH-1S's "
                       "steady_flight_data.xml.")
    add_model_args(t)
    t.add_argument("--speeds-kt", type=_number_list("kt", least=2), required=True, metavar="LIST",
                   help="forward speeds [kt], at least two (a table's rows), increasing, e.g. 0,20,40,60,80,100,120")
    t.add_argument("--altitudes-ft", type=_number_list("ft"), default=[1000.0], metavar="LIST",
                   help="altitudes above sea level [ft], increasing (default 1000)")
    _solver_args(t)
    t.add_argument("--out", type=C.output_path(), required=True, metavar="FILE.xml", help="the <system> file to write")
    t.add_argument("--json", type=C.output_path(allow_stdout=True), metavar="PATH|-",
                   help="also write every trim of the sweep as JSON ('-': standard output)")
    t.set_defaults(func=run_tables)
    i = sub.add_parser("jsbsim-ic", help="one trim as a JSBSim initialization file",
                       description="Trim at one flight condition and write a JSBSim <initialize> file (the "
                       "control settings are listed in its header comment).")
    add_model_args(i)
    C.add_condition_args(i)
    _solver_args(i)
    i.add_argument("--out", type=C.output_path(), required=True, metavar="FILE.xml", help="the <initialize> file")
    i.add_argument("--json", type=C.output_path(allow_stdout=True), metavar="PATH|-", help="the trim as JSON")
    i.add_argument("--script", type=C.output_path(), metavar="FILE.xml",
                   help="also write a JSBSim script that starts the trim flying: loads the --out file, sets the "
                   "controls, holds the aircraft while the rotor spins up from JSBSim's 1 rpm, releases it "
                   "(JSBSim --script=FILE.xml)")
    i.set_defaults(func=run_ic)
    from rotortrim.cli import export_fmu_cmd

    export_fmu_cmd.add_parser(sub)  # rotortrim export fmu: the built-in model (or its linear model) as an FMU


def _need_model(args) -> None:
    """A --model given, and the outputs named apart (``--out`` and ``--json`` the same file: one would
    overwrite the other), before any trim."""
    if args.model is None:
        raise C.CliError("--model: required (e.g. --model jsbsim:ah1s)")
    out, js = getattr(args, "out", None), getattr(args, "json", None)
    if out is not None and js not in (None, "-") and os.path.realpath(out) == os.path.realpath(js):
        raise C.CliError(f"--out {out} and --json {js}: the same file; the export and the JSON report must differ")


def run_tables(args: argparse.Namespace) -> int:
    """``rotortrim export jsbsim``."""
    from rotortrim.adapters.export_jsbsim import trim_tables_xml, write
    from rotortrim.sim.condition import FlightCondition

    _need_model(args)
    speeds, alts = args.speeds_kt, args.altitudes_ft
    try:
        conditions = [[FlightCondition(speed_m_s=s * KT_TO_M_S, altitude_m=a * FT_TO_M) for a in alts] for s in speeds]
    except ValueError as exc:
        raise C.CliError(f"--speeds-kt/--altitudes-ft: {exc}") from None
    problem = load_problem(args, conditions[0][0])  # checks model and mapping before any trim
    values = np.full((len(speeds), len(alts), len(problem.variables)), math.nan)
    points, failed = [], []
    t0 = time.perf_counter()
    for j, _a in enumerate(alts):
        x0 = None
        for i, _s in enumerate(speeds):
            problem.condition = conditions[i][j]
            res = _solve(problem, args, x0)
            d = _result_dict(problem, res, problem.condition)
            points.append({"speed_kt": speeds[i], "altitude_ft": alts[j], **d})
            if res.success:
                values[i, j] = res.x
                x0 = res.x  # continuation: the next speed starts from this trim
            else:
                failed.append(f"{speeds[i]:g} kt / {alts[j]:g} ft ({res.message})")
    out = {"model": points[0]["model"], "speeds_kt": speeds, "altitudes_ft": alts, "converged": not failed,
           "elapsed_s": time.perf_counter() - t0, "points": points}
    if args.json is not None:
        C.write_json(out, args.json)
    if failed:
        print(f"rotortrim export: not converged at {'; '.join(failed)}; {args.out} not written", file=sys.stderr)
        return C.EXIT_FAILED
    with guard.writing("--out", args.out):  # a full disk: the flag and the path named, nothing half-written
        write(args.out, trim_tables_xml(problem.mapping, speeds, alts, values,
                                        note=f"each trim converged to a residual norm below {args.epsilon:g}"))
    if args.json != "-":
        rows = [[f"{p['speed_kt']:g}", f"{p['altitude_ft']:g}", str(p["iterations"]), C.fmt(p["residual_norm"], ".1e"),
                 *(C.fmt(v, ".5f") for v in p["variables"].values())] for p in points]
        print(C.table(("kt", "ft", "it", "norm", *problem.mapping.variable_names), rows))
        print(f"written: {args.out}")
    return C.EXIT_OK


def run_ic(args: argparse.Namespace) -> int:
    """``rotortrim export jsbsim-ic``."""
    from rotortrim.adapters.export_jsbsim import initial_conditions_xml, write

    _need_model(args)
    script = getattr(args, "script", None)
    if script is not None and not str(args.model).startswith("jsbsim:"):
        raise C.CliError(f"--script {script}: a JSBSim script needs a JSBSim model (--model jsbsim:...), not "
                         f"--model {args.model}")
    if script is not None and os.path.realpath(script) in {os.path.realpath(p) for p in (args.out, args.json)
                                                           if p not in (None, "-")}:
        raise C.CliError(f"--script {script}: the same file as --out or --json; give it a name of its own")
    condition = C.condition_from_args(args)
    problem = load_problem(args, condition)
    res = _solve(problem, args)
    d = _result_dict(problem, res, condition)
    if args.json is not None:
        C.write_json(d, args.json)
    if not res.success:
        print(f"rotortrim export: not converged: {res.message}; {args.out} not written", file=sys.stderr)
        return C.EXIT_FAILED
    with guard.writing("--out", args.out):
        write(args.out, initial_conditions_xml(problem.mapping, condition, res.x,
                                               note=f"residual norm {res.residual_norm:.3e} after {res.nit} "
                                               "iterations"))
    if script is not None:
        from rotortrim.adapters.export_jsbsim import start_script_xml

        with guard.writing("--script", script):  # the IC by its absolute path (a relative one is read in the aircraft's folder)
            write(script, start_script_xml(problem.mapping, condition, res.x, os.path.abspath(args.out),
                                           dt_s=problem.dt))
    if args.json != "-":
        print(_report(d))
        print(f"written: {args.out}" + (f", {script}" if script is not None else ""))
    return C.EXIT_OK
