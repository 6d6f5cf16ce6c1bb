"""``rotortrim simulate --from-trim --duration T``: a flight from trim (hold, release, pilot inputs, SCAS).

The arguments are added to ``simulate`` by :func:`add_flight_args`; :func:`run` runs the flight when
``--duration`` is given. Every value is checked (and the input file read) before the trim starts.
Exit codes: 0 done, 1 the trim did not converge or the flight went non-finite, 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import sys

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.cli import common as C
from rotortrim.flight.free import (
    DEFAULT_RELEASE,
    DEFAULT_SCAS_SIGNS,
    MAX_DURATION_S,
    RELEASES,
    Doublet,
    InputHistory,
    PilotInput,
    Scas,
    Step,
    fly,
)
from rotortrim.problems.front import trim
from rotortrim.problems.rotorcraft import TrimSettings

#: ``--hold`` given without seconds: hold mode (the simulate command's own meaning of the flag).
HOLD_MODE = -1.0
DEFAULT_HOLD_S = 1.0
_CONTROLS = [s.name for s in S.CONTROLS]


def triple(what: str, *, signs: bool = False):
    """An argparse ``type`` for ``A,B,C``: three finite numbers (``signs``: each +1 or -1)."""

    def parse(text: str):
        parts = [p.strip() for p in text.split(",")]
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            values = ()
        ok = len(values) == 3 and all(math.isfinite(v) for v in values)
        if ok and signs:
            ok = all(v in (-1.0, 1.0) for v in values)
        if not ok:
            allowed = "three signs, each 1 or -1, e.g. -1,1,1" if signs else "three finite numbers, e.g. 0.1,1,1"
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: expected {allowed} ({what})")
        return values

    parse.__name__ = "triple"
    return parse


def hold_seconds(text: str) -> float:
    """``--hold S``: seconds held before the release, within limits.INPUTS["flight_hold_s"]."""
    return C.number("s", limit=limits.INPUTS["flight_hold_s"])(text)


def add_flight_args(p: argparse.ArgumentParser) -> None:
    """The ``flight from trim`` argument group of ``simulate``."""
    g = p.add_argument_group(
        "flight from trim (--from-trim --duration T): hold the trim for --hold S seconds, then release all six "
        "degrees of freedom; controls = trim + pilot inputs + SCAS")
    g.add_argument("--duration", type=C.number("s", limit=limits.INPUTS["flight_duration_s"]), default=None, metavar="T",
                   help=f"free flight after the release [s], in (0, {MAX_DURATION_S:g}] (needs --from-trim)")
    g.add_argument("--release", choices=RELEASES, default=None,
                   help=f"how the body is released (default {DEFAULT_RELEASE}): orbit puts its velocities and "
                   "rates on the trim's periodic orbit (the rotor's n/rev at its phase); mean releases them as "
                   "held, at the trim's revolution means, as the paper did (a disturbance that follows the "
                   "release azimuth)")
    g.add_argument("--scas", type=triple("kp,kq,kr [s]"), default=None, metavar="KP,KQ,KR",
                   help="rate-feedback SCAS gains [s = rad per rad/s]: lateral cyclic += sp kp p, longitudinal "
                   "cyclic += sq kq q, pedal += sr kr r (rates from the trim's); the paper's 0.1,1,1")
    g.add_argument("--scas-signs", type=triple("sp,sq,sr", signs=True), default=DEFAULT_SCAS_SIGNS,
                   metavar="SP,SQ,SR", help="signs of the SCAS feedback (default -1,1,1: positive gains damp on "
                   "this model's control conventions)")
    g.add_argument("--no-notch", dest="notch", action="store_false", default=True,
                   help="feed back the sampled rates as they are instead of their mean over the last rotor "
                   "revolution (the default filters the rotor's n/rev out of the SCAS)")
    g.add_argument("--step", type=C.assignment(_CONTROLS, "deg"), action="append", default=[], metavar="NAME=DEG",
                   help="a step of DEG on a control at --input-start (repeatable); names: " + ", ".join(_CONTROLS))
    g.add_argument("--doublet", type=C.assignment(_CONTROLS, "deg"), action="append", default=[],
                   metavar="NAME=DEG", help="a doublet +DEG then -DEG, each --doublet-width long, from --input-start "
                   "(repeatable)")
    g.add_argument("--input-start", type=C.number("s", ge=0), default=1.0, metavar="S",
                   help="time from the release of --step and --doublet [s] (default 1)")
    g.add_argument("--doublet-width", type=C.number("s", gt=0), default=1.0, metavar="S",
                   help="length of each half of a doublet [s] (default 1)")
    g.add_argument("--input", dest="input_file", metavar="FILE", default=None,
                   help="pilot inputs as CSV: a header with t_s (from the release, increasing) and any of "
                   + ", ".join(s.display_key for s in S.CONTROLS) + " (increments to the trim [deg])")
    g.add_argument("--plot", type=C.output_path(), metavar="PATH",
                   help="write the body rates against time (as the paper's figure 5) as PNG")


FLAGS = {"duration_s": "--duration", "hold_s": "--hold", "scas": "--scas", "width_s": "--doublet-width"}


def flight_requested(args: argparse.Namespace) -> bool:
    """Whether any flight-from-trim flag is given (they need ``--duration``)."""
    return args.duration is not None


def check_flight_args(args: argparse.Namespace) -> None:
    """Refuse flight flags without ``--duration`` and ``--duration`` without ``--from-trim``."""
    used = [f for f, given in (("--scas", args.scas is not None), ("--step", bool(args.step)),
                               ("--doublet", bool(args.doublet)), ("--input", args.input_file is not None),
                               ("--plot", args.plot is not None), ("--release", args.release is not None),
                               ("--hold S", args.hold_s not in (None, HOLD_MODE))) if given]
    if args.duration is None:
        if used:
            raise C.CliError(f"{', '.join(used)}: only with --from-trim --duration T (a flight from trim)")
        return
    if not args.from_trim:
        raise C.CliError("--duration: a flight starts from a trim; give --from-trim")


def _inputs(args: argparse.Namespace) -> list[PilotInput]:
    out: list[PilotInput] = [Step(n, v, start_s=args.input_start) for n, v in args.step]
    out += [Doublet(n, v, start_s=args.input_start, width_s=args.doublet_width) for n, v in args.doublet]
    if args.input_file is not None:
        try:
            out.append(InputHistory.from_csv(args.input_file))
        except ValueError as exc:
            raise C.CliError(f"--input {exc}") from None
    return out


def run(args: argparse.Namespace) -> int:
    """The flight from trim of parsed ``simulate`` flags (``--duration`` given)."""
    inputs = _inputs(args)  # read and checked before any work
    scas = None
    if args.scas is not None:
        kp, kq, kr = args.scas  # --scas reads exactly three gains
        scas = Scas(kp, kq, kr, signs=args.scas_signs, notch=args.notch)
    hold_s = DEFAULT_HOLD_S if args.hold_s in (None, HOLD_MODE) else args.hold_s
    aircraft = C.aircraft_from_args(args)
    condition = C.condition_from_args(args)
    settings = TrimSettings(integrator=args.integrator, steps_per_rev=args.steps_per_rev)
    trimmed = trim(aircraft, condition, settings=settings)
    if not trimmed.success:
        print(f"rotortrim simulate: the trim did not converge: {trimmed.message}", file=sys.stderr)
        return C.EXIT_FAILED
    problem = trimmed.problem
    try:
        flight = fly(problem.simulator, trimmed.state, trimmed.controls_rad, condition, duration_s=args.duration,
                     hold_s=hold_s, scas=scas, inputs=inputs, release=args.release or DEFAULT_RELEASE)
    except ValueError as exc:
        raise C.CliError(C.flagify(str(exc), FLAGS)) from None
    if args.csv is not None:
        flight.to_csv(args.csv)
    data = summary(args, trimmed, flight)
    if args.plot is not None:
        from rotortrim.analysis.plots import plot_body_rates, rate_series  # matplotlib only when asked

        label = "SCAS " + ",".join(f"{g:g}" for g in flight.scas.gains) if scas is not None else "no SCAS"
        label += f", released {_RELEASE_TEXT[flight.meta['release']]}"
        plot_body_rates([rate_series(flight, label)], args.plot,
                        title=f"{aircraft.name} released from trim: "
                        f"{C.describe_condition(condition, getattr(args, 'units', 'si'))}")
    if args.json is not None:
        C.write_json(data, args.json)
    if args.json != "-":
        print(report(data))
    if not flight.finite:
        print("rotortrim simulate: the flight went non-finite (diverged)", file=sys.stderr)
        return C.EXIT_FAILED
    return C.EXIT_OK


def summary(args: argparse.Namespace, trimmed, flight) -> dict:
    """The JSON document of a flight from trim (docs/cli.md)."""
    return {
        "rotortrim_version": __version__,
        "mode": "flight_from_trim",
        "aircraft": {"name": trimmed.problem.aircraft.name, "source": trimmed.problem.aircraft.source},
        "condition": trimmed.problem.condition.describe(),
        "trim": {"converged": trimmed.success, "iterations": trimmed.nit, "residual_norm": trimmed.residual_norm,
                 "variables": trimmed.variables},
        **flight.summary(),
        "integrator": {"integrator": args.integrator, "steps_per_rev": args.steps_per_rev},
        "csv": args.csv, "plot": args.plot,
    }


def report(d: dict) -> str:
    """The readable text of a flight from trim."""
    scas = d["scas"]
    gains = [scas[s.key] for s in S.SCAS_GAINS]
    lines = [
        f"rotortrim simulate (flight from trim): {d['aircraft']['name']}",
        "trim: " + ", ".join(f"{k.removesuffix('_deg')} {v:.3f}" for k, v in d["trim"]["variables"].items())
        + f" deg ({d['trim']['iterations']} iterations, residual norm {d['trim']['residual_norm']:.2e})",
        f"held {d['hold_s']:.3f} s, then released {_RELEASE_TEXT[d['release']]} and free for "
        f"{d['duration_s']:.3f} s (dt {d['dt_s'] * 1e3:.3f} ms); SCAS "
        + ("off" if not any(gains) else "kp, kq, kr = " + ", ".join(f"{g:g}" for g in gains) + " s, signs "
           + ",".join(f"{s:+g}" for s in scas["signs"]) + (", notch" if scas["notch"] else "")),
        "pilot inputs: " + (", ".join(_describe_input(i) for i in d["inputs"]) or "none"),
        "",
        f"peak body rate {d['peak_rate_deg_s']:.3f} deg/s"
        + (f"; a rate first exceeded 20 deg/s at {d['first_rate_above_20_deg_s_at_s']:.2f} s"
           if d["first_rate_above_20_deg_s_at_s"] is not None else "; no rate exceeded 20 deg/s"),
        "largest departures from the trim: " + ", ".join(f"{k} {v:.3f}" for k, v in d["max_deviation"].items()),
    ]
    s = d["final_state"]
    lines.append(
        "final state: u {u:.3f}, v {v:.3f}, w {w:.3f} m/s; p {p:.3f}, q {q:.3f}, r {r:.3f} deg/s; roll {phi:.3f}, "
        "pitch {theta:.3f}, heading {psi:.3f} deg".format(
            u=s["u_m_s"], v=s["v_m_s"], w=s["w_m_s"], p=math.degrees(s["p_rad_s"]), q=math.degrees(s["q_rad_s"]),
            r=math.degrees(s["r_rad_s"]), phi=math.degrees(s["phi_rad"]), theta=math.degrees(s["theta_rad"]),
            psi=math.degrees(s["psi_rad"])))
    if not d["finite"]:
        lines.append("the flight went NON-FINITE (diverged)")
    lines.append(f"time history: {d['csv']}" if d["csv"] else "time history: not written (--csv PATH)")
    if d.get("plot"):
        lines.append(f"plot: {d['plot']}")
    return "\n".join(lines)


_RELEASE_TEXT = {"orbit": "on the trim's periodic orbit", "mean": "at the trim's mean state"}


def _describe_input(i: dict) -> str:
    if i["kind"] == "history":
        return f"history {i['source']} ({i['rows']} rows)"
    extra = f", width {i['width_s']:g} s" if i["kind"] == "doublet" else ""
    return f"{i['kind']} {i['control']} {i['amplitude_deg']:g} deg at {i['start_s']:g} s{extra}"


__all__ = ["add_flight_args", "check_flight_args", "flight_requested", "report", "run", "summary"]
