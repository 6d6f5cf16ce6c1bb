"""``rotortrim linearize``: trim, then the linear model at the trim (A, B, modes, stability derivatives).

Exit codes: 0 done, 1 the trim did not converge, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys

from rotortrim import limits
from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.cli import common as C
from rotortrim.flight.linear import linearize
from rotortrim.problems.front import trim
from rotortrim.problems.rotorcraft import TrimSettings
from rotortrim.sim.simulator import METHODS

#: Derivatives printed in the table (all of them are in the JSON).
SHOWN = ("Xu", "Xw", "Xq", "Yv", "Yp", "Yr", "Zu", "Zw", "Zq", "Lv", "Lp", "Lr", "Mu", "Mw", "Mq", "Nv", "Np", "Nr")


def add_parser(subparsers) -> None:
    """Register ``rotortrim linearize``."""
    p = subparsers.add_parser(
        "linearize",
        help="trim, then the linear model at the trim: A, B, named modes, stability derivatives",
        description="Trim the built-in model (zero guess, default settings), then linearise it there: A and B of "
        "u, v, w, p, q, r, phi, theta, psi and the four controls by central differences of revolution-averaged "
        "held runs with the rotor settled; eigenvalues with mode names; normalised stability derivatives. "
        "Exit code 0: done, 1: the trim did not converge, 2: bad input.",
    )
    C.add_aircraft_args(p)
    C.add_condition_args(p)
    r = p.add_argument_group("runs")
    r.add_argument("--settle-revolutions", type=C.number("revolutions", integer=True, limit=limits.INPUTS["analysis_revolutions"]), default=8,
                   metavar="N", help="length of each perturbed held run [revolutions] (default 8)")
    r.add_argument("--average-revolutions", type=C.number("revolutions", integer=True, limit=limits.INPUTS["analysis_revolutions"]), default=2,
                   metavar="N", help="average over the last N revolutions (default 2)")
    r.add_argument("--integrator", choices=tuple(METHODS), default="rk3", help="time integrator (default rk3)")
    r.add_argument("--steps-per-rev", type=C.number("steps", integer=True, limit=limits.INPUTS["steps_per_rev"]), default=36,
                   metavar="N", help="integration steps per main-rotor revolution (default 36)")
    o = p.add_argument_group("output")
    o.add_argument("--json", type=C.output_path(allow_stdout=True), metavar="PATH|-",
                   help="write the linear model as JSON ('-': standard output, and nothing else there)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Trim and linearise from parsed flags."""
    if args.average_revolutions > args.settle_revolutions:
        raise C.CliError(f"--average-revolutions {args.average_revolutions}: must not exceed --settle-revolutions "
                         f"({args.settle_revolutions})")
    aircraft = C.aircraft_from_args(args)
    condition = C.condition_from_args(args)
    trimmed = trim(aircraft, condition, settings=TrimSettings(integrator=args.integrator,
                                                              steps_per_rev=args.steps_per_rev))
    if not trimmed.success:
        print(f"rotortrim linearize: the trim did not converge: {trimmed.message}", file=sys.stderr)
        return C.EXIT_FAILED
    p = trimmed.problem
    model = linearize(p.simulator, trimmed.state, trimmed.controls_rad, condition,
                      settle_revolutions=args.settle_revolutions, average_revolutions=args.average_revolutions)
    data = {"rotortrim_version": __version__, "aircraft": {"name": aircraft.name, "source": aircraft.source},
            "condition": condition.describe(), "trim_variables": trimmed.variables, **model.to_dict()}
    if args.json is not None:
        C.write_json(data, args.json)
    if args.json != "-":
        print(report(data))
    return C.EXIT_OK


def report(d: dict) -> str:
    """The readable text of a linear model."""
    lines = [f"rotortrim linearize: {d['aircraft']['name']}", "states: "
             + ", ".join(s["key"] for s in d["states"]) + "; inputs: " + ", ".join(s["key"] for s in d["inputs"]), ""]
    rows = []
    for m in d["modes"]:
        rows.append([m["name"], C.fmt(m["real_1_s"], ".4f"), C.fmt(m["imag_rad_s"], ".4f"),
                     C.fmt(m["damping_ratio"], ".3f"), C.fmt(m["period_s"], ".2f"),
                     C.fmt(m["time_to_double_s"], ".2f"), C.fmt(m["time_to_half_s"], ".2f")])
    lines.append("modes")
    lines.append(C.table(("mode", "real 1/s", "imag rad/s", "damping", "period s", "t double s", "t half s"), rows))
    lines.append("")
    lines.append("stability derivatives (normalised: force per unit mass, angular acceleration; SI)")
    units = d["units"]
    by_name = {k.removesuffix("_" + S.unit_suffix(units[k])): k for k in d["derivatives"]}
    rows = [[n, C.fmt(d["derivatives"][by_name[n]], ".4g"), units[by_name[n]]] for n in SHOWN if n in by_name]
    lines.append(C.table(("derivative", "value", "unit"), rows))
    lines.append(f"  (every derivative, controls included, is in the JSON; {len(d['derivatives'])} in all)")
    unstable = [m for m in d["modes"] if m["time_to_double_s"] is not None]
    if unstable:
        lines.append("unstable: " + ", ".join(f"{m['name']} (doubles in {m['time_to_double_s']:.2f} s)"
                                              for m in unstable))
    return "\n".join(lines)


__all__ = ["add_parser", "report", "run"]
