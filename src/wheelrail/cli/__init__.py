"""Command line: ``wheelrail run``, ``verify``, ``sweep``, ``figure`` and ``config``.

Only parses arguments, converts the field's units (km/h, mm; :mod:`wheelrail.units`) to SI
and calls the public API.  Errors of the user's making exit with status 2 and a one-line
message on stderr, no traceback; warnings of the library are one line on stderr too
(``wheelrail: warning: ...``), and what the command line adjusted by itself (a wider contact
window, a longer run) is a ``wheelrail: note: ...``.

Modules: :mod:`~wheelrail.cli.options` (options shared by the subcommands, value lists, the
Model they describe), :mod:`~wheelrail.cli.format` (output for a person), and one module per
subcommand (:mod:`~wheelrail.cli.run`, :mod:`~wheelrail.cli.verify`,
:mod:`~wheelrail.cli.sweep`, :mod:`~wheelrail.cli.figure`, :mod:`~wheelrail.cli.config`),
each with ``add_parser(sub)``
and its command function.  The solver, the studies and the figures are imported only when
a command runs, so that ``--help`` is fast.
"""

from __future__ import annotations

import argparse
import sys

from .._version import __version__
from . import config, figure, run, sweep, verify

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wheelrail`` command with all subcommands."""
    parser = argparse.ArgumentParser(
        prog="wheelrail",
        description="Fast time-domain simulation of vertical wheel/rail interaction "
                    "(Pieringer, Kropp & Nielsen): wheel flats, roughness, sleeper passing.")
    parser.add_argument("--version", action="version", version=f"wheelrail {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in (run, verify, sweep, figure, config):
        command.add_parser(sub)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``wheelrail`` command.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 done, 2 bad input, 130 interrupted.
    """
    from ..errors import WheelrailError

    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    import warnings

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"wheelrail: warning: {message}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            return args.func(args)
    except (WheelrailError, ValueError, OSError) as exc:
        print(f"wheelrail: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("wheelrail: interrupted", file=sys.stderr)
        return 130
