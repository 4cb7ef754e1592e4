"""The ``dhmu`` command line: ``derive``, ``simulate``, ``export``, ``check``, ``sweep``,
``grade``.

Each subcommand is a module of this package with ``add_arguments(parser)`` and
``run(args) -> exit status``; this module wires argparse to them and imports only the
module of the command given, so that ``dhmu derive`` does not pay for scipy. Exit
statuses: 0 success, 1 a wrong result or a failed run (a message, no traceback), 2 bad
input (a message naming it), 130 interrupted (Ctrl-C: one line saying what was written).
A traceback is printed only with ``--debug``; a warning is one line.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import warnings

from ..errors import UserError
from ..models.validation import allow_implausible

__all__ = ["main", "build_parser", "COMMANDS"]

#: the subcommands that read a parameter set (they take --allow-implausible)
WITH_PARAMS = ("simulate", "export", "sweep")
#: exit status after Ctrl-C (128 + SIGINT, as a shell reports it)
INTERRUPTED = 130

#: subcommand -> (module, help)
COMMANDS = {
    "derive": ("derivation.cli.derive", "derive the equations of motion (eq. 1-23)"),
    "simulate": ("derivation.cli.simulate", "simulate the start-up (the paper's Fig. 4-5)"),
    "export": ("derivation.cli.export", "write the generated ODEs as Python, C or Octave"),
    "check": ("derivation.cli.check", "check hand-derived equations against the derivation"),
    "sweep": ("derivation.cli.sweep", "simulate many start-ups over parameter values"),
    "grade": ("derivation.cli.grade", "grade a class's answer files against a key"),
}


def build_parser(commands=COMMANDS) -> argparse.ArgumentParser:
    """The parser; the options of the subcommands in ``commands`` (default all) are added."""
    parser = argparse.ArgumentParser(
        prog="dhmu",
        description="Lagrangian model of a diesel-hydraulic multiple unit powertrain "
                    "(Dizo et al., PRORAIL 2023)")
    parser.add_argument("--debug", action="store_true",
                        help="show a traceback when something goes wrong")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        if name in commands:
            importlib.import_module(module).add_arguments(p)
        if name in WITH_PARAMS:
            p.add_argument("--allow-implausible", action="store_true",
                           help="accept parameter values outside their plausible ranges "
                                "(with a warning; README, 'Limits and safety')")
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    given = [a for a in argv if a in COMMANDS][:1]
    args = build_parser(given or COMMANDS).parse_args(argv)
    module = importlib.import_module(args._module)
    name = f"dhmu {args.command}"
    try:
        with warnings.catch_warnings(), allow_implausible(
                getattr(args, "allow_implausible", False)):
            warnings.showwarning = _one_line(name)
            return int(module.run(args) or 0)
    except KeyboardInterrupt as exc:  # Ctrl-C: one line, what was written
        if args.debug:
            raise
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C waits
        print(f"{name}: interrupted; {exc.args[0] if exc.args else 'nothing written'}",
              file=sys.stderr)
        signal.signal(signal.SIGINT, previous)
        return INTERRUPTED
    except (UserError, OSError) as exc:  # bad input: one clear line
        if args.debug:
            raise
        print(f"{name}: error: {exc}", file=sys.stderr)
        # an output that could not be written (a full disk) is no bad input: it says 1
        return getattr(exc, "exit_status", 2)
    except Exception as exc:  # a failure of the package: a message, exit 1
        if args.debug:
            raise
        print(f"{name}: internal error: {type(exc).__name__}: {exc} (run again "
              "with --debug for the traceback)", file=sys.stderr)
        return 1


def _one_line(name: str):
    """``warnings.showwarning`` as one line per warning: ``dhmu CMD: warning: ...``."""
    def show(message, category, filename, lineno, file=None, line=None):
        kind = "" if issubclass(category, UserWarning) else f"{category.__name__}: "
        text = " ".join(str(message).split())
        print(f"{name}: warning: {kind}{text}", file=file or sys.stderr)

    return show


if __name__ == "__main__":
    sys.exit(main())
