"""Command line: ``wheelrail run``, ``verify``, ``sweep``, ``figure`` and ``config``.

Only parses arguments, converts the field's units (km/h, mm; :mod:`wheelrail.model.units`) to SI
and calls the public API.  Errors of the user's making (a
:class:`~wheelrail.errors.WheelrailError`, an :class:`OSError` of a file with its path, a
usage error of argparse) exit with status 2 and a one-line message on stderr, no traceback;
any other exception is a bug and keeps its traceback.  Output paths and the size of each run
are checked before any work.  Warnings of the library are one line on stderr too
(``wheelrail: warning: ...``), and what the command line adjusted by itself (a wider contact
window, a longer run) is a ``wheelrail: note: ...``.

Modules: :mod:`~wheelrail.cli.options` (the declarations of the options shared by the
subcommands, with their help texts), :mod:`~wheelrail.cli.values` (value lists, the study
grid, the limits), :mod:`~wheelrail.cli.overrides` (``--set`` and the options of single
fields, errors restated in the option's terms), :mod:`~wheelrail.cli.build` (the Model they
describe; the run plan is the library's, :mod:`wheelrail.plan.policy`),
:mod:`~wheelrail.cli.paths` (files checked before any work), :mod:`~wheelrail.cli.format`
(output for a person), and one module per subcommand (:mod:`~wheelrail.cli.run`,
:mod:`~wheelrail.cli.verify`, :mod:`~wheelrail.cli.sweep`, :mod:`~wheelrail.cli.figure`,
:mod:`~wheelrail.cli.config`),
each with ``add_parser(sub)``
and its command function.  The solver, the studies and the figures are imported only when
a command runs, so that ``--help`` is fast.
"""

from __future__ import annotations

import argparse
import re
import sys

from .._version import __version__
from . import config, figure, run, sweep, verify

__all__ = ["main", "build_parser"]


#: an argument that starts like a negative number (``-1e-5``, ``-.5``, ``-inf``, ``-10:10:5``)
#: is an option's value, never an option: argparse alone takes ``--dt -1e-5`` for ``--dt``
#: without its value (no option of wheelrail starts with ``-`` and a digit)
_NUMBER = re.compile(r"^-(?:\d|\.\d|inf|nan)", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (status 2), and that takes a negative
    number (``-1e-5``, ``-inf``) as an option's value."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wheelrail`` command with all subcommands."""
    parser = _Parser(
        prog="wheelrail",
        description="Fast time-domain simulation of vertical wheel/rail interaction "
                    "(Pieringer, Kropp & Nielsen): wheel flats, roughness, sleeper passing.")
    parser.add_argument("--version", action="version", version=f"wheelrail {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in (run, verify, sweep, figure, config):
        command.add_parser(sub)
    parser.commands = dict(sub.choices)      # the subcommands' parsers, for their errors
    return parser


def main(argv=None) -> int:
    """Entry point of the ``wheelrail`` command.

    Errors of the user's making are :class:`~wheelrail.errors.WheelrailError` (and
    :class:`OSError` for files, reported with the path): one line on stderr, status 2.  Any
    other exception is a bug and keeps its traceback.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 done, 2 bad input (a usage error of argparse included), 130
        interrupted; ``--help`` and ``--version`` exit (SystemExit, status 0) as argparse does.
    """
    from ..errors import WheelrailError

    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:                          # said by the subcommand's parser, with its usage
            command = parser.commands.get(getattr(args, "command", None), parser)
            command.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:
        if not exc.code:
            raise                          # --help, --version: argparse's exit, status 0
        return exc.code if isinstance(exc.code, int) else 2     # a usage error (one line)
    if getattr(args, "func", None) is None:
        parser.print_help()
        print("wheelrail: error: give a command: run, verify, sweep, figure or config",
              file=sys.stderr)
        return 2
    import warnings

    from .overrides import restate_warning
    _show_library_notes()

    def show(message, category, filename, lineno, file=None, line=None):
        text = restate_warning(message, getattr(args, "origins", None))
        print(f"wheelrail: warning: {_one_line(text)}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            return args.func(args)
    except WheelrailError as exc:
        print(f"wheelrail: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"wheelrail: error: {_os_error(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("wheelrail: error: out of memory although the estimate before the run was "
              "within the limit (--max-memory); lower --max-memory to what this machine has "
              "free, shorten the run or drop --springs", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        said = _one_line(exc)                 # a study says what it saved and how to resume
        print(f"wheelrail: interrupted{': ' + said if said else ''}", file=sys.stderr)
        return 130


def _show_library_notes() -> None:
    """Show the library's notes (the logger "wheelrail", INFO: a kernel being compiled) on
    the stderr of the moment, one line each (once per process)."""
    import logging

    class _StderrNotes(logging.Handler):
        wheelrail_cli = True

        def emit(self, record):
            print(f"wheelrail: {_one_line(record.getMessage())}", file=sys.stderr)

    log = logging.getLogger("wheelrail")
    if not any(getattr(h, "wheelrail_cli", False) for h in log.handlers):
        log.addHandler(_StderrNotes())
        log.setLevel(logging.INFO)


def _one_line(message) -> str:
    """``message`` as one line (a message that spans lines is joined with ``; ``)."""
    return "; ".join(line.strip() for line in str(message).splitlines() if line.strip())


def _os_error(exc: OSError) -> str:
    """An error of the file system, with the path(s) it is about."""
    what = exc.strerror or str(exc)
    if exc.filename is None:
        return _one_line(what)
    if exc.filename2 is not None:
        return _one_line(f"{exc.filename} -> {exc.filename2}: {what}")
    return _one_line(f"{exc.filename}: {what}")
