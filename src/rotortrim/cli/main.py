"""The ``rotortrim`` command: ``aircraft``, ``simulate``, ``trim``, ``sweep``, ``linearize``, ``export``, ``paper``,
``compile``.

Exit codes: 0 success (trim converged), 1 failure (trim not converged, simulation non-finite, paper checks
failed), 2 bad input (a flag or value, an aircraft or airfoil definition, an output that cannot be
written), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM). See docs/cli.md.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from rotortrim._longrun import Terminated, terminate_raises
from rotortrim._version import __version__
from rotortrim.aircraft import DefinitionError
from rotortrim.airfoils import AirfoilError
from rotortrim.cli.common import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
    CliError,
    CliParser,
)

#: Each command and the module of ``rotortrim.cli`` that defines it, in the order ``--help`` lists them.
#: Only the command being run is imported (:func:`build_parser`): a trim does not import the flight,
#: linearisation or sweep code.
COMMANDS = {
    "aircraft": "aircraft_cmd",
    "simulate": "simulate_cmd",
    "trim": "trim_cmd",
    "sweep": "sweep_cmd",
    "linearize": "linearize_cmd",
    "export": "export_cmd",  # rotortrim export jsbsim / jsbsim-ic (models through rotortrim.adapters)
    "paper": "paper_cmd",
    "compile": "compile_cmd",
}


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


def _command_in(argv: list[str] | None) -> str | None:
    """The command named in ``argv`` (its first word that is not an option; the top level's options take
    no value), or None."""
    for word in sys.argv[1:] if argv is None else argv:
        if not word.startswith("-"):
            return word
    return None


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``rotortrim`` parser. With ``only`` a command of :data:`COMMANDS`, only that command's parser is
    added (and only its module imported); otherwise every command's (``--help`` lists them all, and an
    unknown command is reported with the known ones)."""
    parser = CliParser(
        prog="rotortrim",
        description="Robust hold-mode trim of time-domain rotorcraft simulations (Friedman & Rand, AIAA "
        "2008-6361) with a built-in blade-element model. Exit codes: 0 success, 1 not converged / failed, "
        "2 bad input, 130 interrupted, 143 terminated.",
    )
    parser.add_argument("--version", action="version", version=f"rotortrim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="{" + ",".join(COMMANDS) + "}")
    sub.required = True
    for command, module in COMMANDS.items():
        if only is not None and command != only:
            continue
        if command == "paper":
            _add_paper(sub)
        else:
            importlib.import_module(f"rotortrim.cli.{module}").add_parser(sub)
    return parser


def _command(args) -> str:
    return f"rotortrim {args.command}" if getattr(args, "command", None) else "rotortrim"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (the console script exits with it)."""
    command = _command_in(argv)
    parser = build_parser(only=command if command in COMMANDS else None)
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
