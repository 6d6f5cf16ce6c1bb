"""The ``rotortrim`` command: ``aircraft``, ``simulate``, ``trim``, ``sweep``, ``linearize``, ``export``, ``paper``.

Exit codes: 0 success (trim converged), 1 failure (trim not converged, simulation non-finite, paper checks
failed), 2 bad input (a flag or value, an aircraft or airfoil definition, an output that cannot be
written), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM). See docs/cli.md.
"""

from __future__ import annotations

import argparse
import os
import sys

from rotortrim import __version__
from rotortrim._longrun import Terminated, terminate_raises
from rotortrim.aircraft import DefinitionError
from rotortrim.airfoils import AirfoilError
from rotortrim.cli import aircraft_cmd, export_cmd, linearize_cmd, simulate_cmd, sweep_cmd, trim_cmd
from rotortrim.cli.common import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, CliError, CliParser

EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process killed by it


def _add_paper(subparsers) -> None:
    """Wire ``rotortrim paper`` if :mod:`rotortrim.cli.paper_cmd` is importable; otherwise a stub that says
    why it is unavailable (so the other commands work regardless)."""
    try:
        from rotortrim.cli import paper_cmd
    except ImportError as exc:
        reason = str(exc)
        p = subparsers.add_parser("paper", help="reproduce the paper's figures (unavailable in this installation)",
                                  add_help=False)
        p.add_argument("rest", nargs=argparse.REMAINDER)

        def unavailable(args) -> int:
            print(f"rotortrim paper: error: not available in this installation ({reason})", file=sys.stderr)
            return EXIT_USAGE

        p.set_defaults(func=unavailable)
        return
    paper_cmd.add_parser(subparsers)


def build_parser() -> argparse.ArgumentParser:
    parser = CliParser(
        prog="rotortrim",
        description="Robust hold-mode trim of time-domain rotorcraft simulations (Friedman & Rand, AIAA "
        "2008-6361) with a built-in blade-element model. Exit codes: 0 success, 1 not converged / failed, "
        "2 bad input, 130 interrupted, 143 terminated.",
    )
    parser.add_argument("--version", action="version", version=f"rotortrim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="{aircraft,simulate,trim,sweep,linearize,export,paper}")
    sub.required = True
    aircraft_cmd.add_parser(sub)
    simulate_cmd.add_parser(sub)
    trim_cmd.add_parser(sub)
    sweep_cmd.add_parser(sub)
    linearize_cmd.add_parser(sub)
    export_cmd.add_parser(sub)  # rotortrim export jsbsim / jsbsim-ic (models through rotortrim.adapters)
    _add_paper(sub)
    return parser


def _command(args) -> str:
    return f"rotortrim {args.command}" if getattr(args, "command", None) else "rotortrim"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (the console script exits with it)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, parse errors (already reported on stderr)
        code = exc.code
        return code if isinstance(code, int) else (EXIT_OK if code is None else EXIT_USAGE)
    prog = _command(args)
    try:
        with terminate_raises():  # SIGTERM unwinds like Ctrl-C: temporary files are removed on the way out
            code = args.func(args)
        return EXIT_OK if code is None else int(code)
    except Terminated:
        print(f"{prog}: terminated (SIGTERM); nothing half-written was left", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; nothing half-written was left", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (CliError, DefinitionError, AirfoilError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return EXIT_FAILED
    except OSError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:  # a library range check the command did not re-word
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
