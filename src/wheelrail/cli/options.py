"""Options shared by the subcommands, the parsing of value lists, and the Model they describe.

Every option that more than one subcommand takes is declared here, once:

* :func:`add_model_options`: one case (``run``, ``verify``), in field units (km/h, mm), with
  :func:`add_irregularity_options` (SI, m and rad);
* :func:`add_study_options`: the study grid and how it runs (``sweep``, ``figure``);
* both take the options of single model fields (:func:`add_field_options`: ``--set
  SECTION.FIELD=VALUE`` in SI, ``--radius``, ``--axle-load``/``--preload``,
  ``--pad-stiffness``; and ``--half-window``, ``--run-in``);
* :func:`add_impact_position_option`, :func:`add_json_option`, :func:`add_no_cache_option`,
  :func:`add_limit_options` (``--max-memory``, ``--max-time``: :func:`limits_from_args`).

:func:`check_output` and :func:`check_input` check the paths of files before any work;
:func:`parse_values` reads value lists (finite, different, at most :data:`MAX_VALUES`).

:func:`model_from_args` turns the parsed options into a :class:`~wheelrail.model.parameters.Model`,
the same way for every command (:func:`build_model`): the defaults, then the ``--config``
file (a table), then the options as overrides of single fields in SI
(:func:`overrides_from_args`), merged and validated once
(:meth:`~wheelrail.model.parameters.Model.from_layers`).  Each override remembers its option and
the value as typed (:class:`Origin`), so that an error about a field an option set quotes
the option in its units (``--speed 541: outside the valid range (0, 540] km/h``); errors
about fields from the file or the defaults keep the library's words.  Then, unless the user
chose them, the contact window is sized for the deepest new flat and the run extended over
the discrete irregularities (notes on stderr); options that would have no effect are errors.
:func:`grid_from_args` turns the grid options into SI lists.  Heavy modules are imported
inside the functions, so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path
from typing import NamedTuple

from ..errors import ConfigError, ParameterError, WheelrailError
from ..model.units import KMH, KN, MM, MN_PER_M, TONNE_FORCE

__all__ = [
    "add_model_options",
    "add_irregularity_options",
    "add_study_options",
    "add_impact_position_option",
    "add_json_option",
    "add_no_cache_option",
    "parse_values",
    "split_assignment",
    "parse_positions",
    "grid_from_args",
    "model_from_args",
    "add_field_options",
    "Origin",
    "FIELD_OPTIONS",
    "parse_set",
    "overrides_from_args",
    "build_model",
    "number",
    "study_model_options",
    "check_study_options",
    "add_limit_options",
    "limits_from_args",
    "check_output",
    "check_input",
    "restate",
    "restate_warning",
    "MAX_VALUES",
    "NETCDF",
    "FIGURE",
    "TOML",
    "HelpFormatter",
]

#: the most values one list option (``--speeds``, ``--depths``, ``--positions``, ``--vary``)
#: takes: a study of 1000 speeds is already hours of work; a range of more is a typo
MAX_VALUES = 1000

#: the extensions of the outputs each writer supports
NETCDF = (".nc",)
FIGURE = (".png", ".pdf", ".svg")
TOML = (".toml",)


# ------------------------------------------------------------------------ single options
class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help with each option's default, but for the options without one (no
    "(default: None)" after a help text that says what happens without the option)."""

    def _get_help_string(self, action):
        if action.default in (None, False, argparse.SUPPRESS):
            return action.help
        return super()._get_help_string(action)


class _Number(float):
    """A float that remembers the text it was typed as (for messages in the user's terms)."""

    text: str


def number(text: str) -> float:
    """The argparse type of the numeric model options: a float that keeps ``.text``, the
    value as typed.

    Parameters
    ----------
    text : str
    """
    value = _Number(text)
    value.text = str(text).strip()
    return value


def _add_config_option(p, help) -> None:
    p.add_argument("--config", metavar="FILE.toml", help=help)


def _add_dt_option(p) -> None:
    p.add_argument("--dt", type=number, metavar="S",
                   help="time step [s] (default 2e-5; the steady start shortens it to make a "
                        "sleeper bay a whole number of steps)")


def _add_half_window_option(p) -> None:
    p.add_argument("--half-window", type=number, metavar="MM",
                   help="half-length a' of the contact window [mm] (default 25, widened "
                        "automatically for a deep new flat unless given here, with --set or in "
                        "--config); it must hold the whole flat on the reduced wheel R/2 and "
                        "the contact patch")


def _add_run_in_option(p) -> None:
    p.add_argument("--run-in", type=number, metavar="M",
                   help="run-in [m] before the impact position (default 2); with flats no impact "
                        "may fall into it (at most 2 pi R - 0.5 m for one flat)")


def add_field_options(p) -> None:
    """Options that set single model fields: ``--set``, ``--start``, ``--radius``,
    ``--axle-load`` or ``--preload``, ``--pad-stiffness`` (read by :func:`overrides_from_args`).

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    g = p.add_argument_group(
        "model fields",
        "Set any field of the model: --set in SI units with the field names of a --config file "
        "(sections wheel, track, contact, flat, run), the others in the units in brackets. They "
        "override --config; one field may be set by one option only.")
    g.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE",
                   help="set one model field, SI units, the value as in TOML (e.g. --set "
                        "track.ballast_stiffness=70e6 [N/m], --set run.n_positions=64, --set "
                        "flat.kind=new); repeat it for several fields")
    g.add_argument("--start", choices=["steady", "static"],
                   help="how the run starts: steady (default): from the periodic steady state of "
                        "the round wheel, stepping only the impact; static: from static "
                        "equilibrium at the start of the run-in (--run-in)")
    g.add_argument("--preset", choices=["default", "paper"],
                   help="the model to start from, beneath --config and the other options: "
                        "default: right by default (each flat passes the contact in its true "
                        "time: --mapping time-preserving); paper: the paper's settings exactly "
                        "(--mapping paper), which reproduce its figures")
    g.add_argument("--contact", choices=["winkler", "hertz", "hertz-profile", "halfspace"],
                   help="contact model: winkler (default): the paper's bedding on the reduced "
                        "wheel R/2; hertz: one Hertz spring on the rigid wheel's centre "
                        "trajectory; hertz-profile: one Hertz spring on the flat's depth at the "
                        "contact point; halfspace: elastic half-spaces on a grid along and "
                        "across the rail (--set contact.element_size=..., half_width, "
                        "rail_transverse_radius, wheel_transverse_radius)")
    g.add_argument("--mapping", choices=["paper", "time-preserving"],
                   help="how a flat maps onto the bedding's reduced wheel R/2: "
                        "time-preserving (default): true depth, and each flat turns about its "
                        "centre as much faster as it spans a larger angle there, so it passes "
                        "the contact in its true time, the wheel keeping its true "
                        "circumference; paper: the paper's, the flat turns with the wheel and "
                        "passes about sqrt(2) times slower than on the real wheel (22-28 %% "
                        "low at speed); paper needs --contact winkler")
    g.add_argument("--radius", type=number, metavar="MM", help="wheel radius R [mm] (default 450)")
    load = g.add_mutually_exclusive_group()
    load.add_argument("--axle-load", type=number, metavar="T",
                      help="axle load [t] (default 24); the wheel load is half of its weight, "
                           "P = axle load / 2 * 9.80665 m/s2 (two wheels to an axle)")
    load.add_argument("--preload", type=number, metavar="KN",
                      help="static wheel load P [kN] (default 117.7)")
    g.add_argument("--pad-stiffness", type=number, metavar="MN/M",
                   help="rail pad stiffness k_P [MN/m] (default 120)")


def add_impact_position_option(p, help: str) -> None:
    """``--impact-position``: the case's fraction of a sleeper bay at which phi = 0.

    Parameters
    ----------
    p : argparse.ArgumentParser
    help : str
        The option's help text (it differs between a single run and a study).
    """
    p.add_argument("--impact-position", type=number, metavar="FRACTION", help=help)


def add_json_option(p, instead_of: str) -> None:
    """``--json``: print one JSON object instead of ``instead_of`` (e.g. "the summary")."""
    p.add_argument("--json", action="store_true", help=f"print one JSON object instead of {instead_of}")


def add_no_cache_option(p) -> None:
    """``--no-cache``: neither read nor write the Green's function cache.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("--no-cache", action="store_true", help="do not read or write the Green's function cache")


def add_limit_options(p, study: bool = False) -> None:
    """``--max-memory GB`` and ``--max-time S``: how much one run (and a study) may take
    (:class:`wheelrail.plan.checks.Limits`; read by :func:`limits_from_args`).

    Parameters
    ----------
    p : argparse.ArgumentParser
    study : bool
        The command runs a study (``sweep``, ``figure``): the limits are those of each run
        and of the whole study.
    """
    g = p.add_argument_group(
        "limits", "A run (or study) whose estimated memory or time exceeds a limit is refused "
                  "before any work, with the estimate; these options raise (or lower) the "
                  "limits.")
    if study:
        g.add_argument("--max-memory", type=number, metavar="GB",
                       help="memory each run and the whole study may use [GiB] (default 4 per "
                            "run, half of this machine's memory for a study; at most this "
                            "machine's memory)")
        g.add_argument("--max-time", type=number, metavar="S",
                       help="estimated time each run (on one core) and the whole study (with "
                            "its workers) may take [s] (default 120 per run, 24 h for a study)")
    else:
        g.add_argument("--max-memory", type=number, metavar="GB",
                       help="memory one run may use [GiB] (default 4, or half of this "
                            "machine's memory where that is less; at most this machine's "
                            "memory)")
        g.add_argument("--max-time", type=number, metavar="S",
                       help="estimated time one run may take on one core [s] (default 120)")


def limits_from_args(args, study: bool = False):
    """The :class:`wheelrail.plan.checks.Limits` of ``--max-memory`` and ``--max-time``; None
    when neither is given (the library's defaults).

    Parameters
    ----------
    args : argparse.Namespace
    study : bool
        The limits are those of each run and of the whole study (``study_memory``,
        ``study_seconds``) alike.

    Raises
    ------
    ParameterError
        A limit that is not a positive finite number, or more memory than this machine has.
    """
    from ..plan.checks import Limits, _physical_memory

    memory, seconds = getattr(args, "max_memory", None), getattr(args, "max_time", None)
    if memory is None and seconds is None:
        return None
    kwargs = {}
    if memory is not None:
        physical = _physical_memory() / 2 ** 30
        if not (math.isfinite(memory) and 0 < memory <= physical):
            raise ParameterError(f"--max-memory {_typed(memory)}: outside the valid range "
                                 f"(0, {physical:.4g}] GiB (this machine's memory)")
        kwargs["memory"] = float(memory) * 2 ** 30
    if seconds is not None:
        if not (math.isfinite(seconds) and seconds > 0):
            raise ParameterError(f"--max-time {_typed(seconds)}: outside the valid range "
                                 f"(0, inf) s")
        kwargs["seconds"] = float(seconds)
    if study:
        kwargs.update({f"study_{k}": v for k, v in kwargs.items()})
    return Limits(**kwargs)


def check_output(path, option: str, suffixes, *, force=None, overwrite=None):
    """Check an output path before any work; returns it as a Path (None stays None).

    The folder must exist and be writable, the path must not be a folder and its extension
    must be one that the writer supports.

    Parameters
    ----------
    path : str or None
        The path as typed.
    option : str
        The option (or argument) that gave it, for the message.
    suffixes : tuple of str
        The extensions the writer supports (:data:`NETCDF`, :data:`FIGURE`, :data:`TOML`).
    force : bool, optional
        When not None: an existing file is an error unless ``force`` (``--force``).
    overwrite : bool, optional
        When not None: an existing file is an error unless ``overwrite`` (``--overwrite``).

    Raises
    ------
    ParameterError
        What is wrong with the path.
    """
    if path is None:
        return None
    text = str(path)
    if not text.strip():
        raise ParameterError(f"{option} {text!r}: give a file name")
    p = Path(text)                     # as the writer takes it (no ~ expansion)
    if p.is_dir():
        raise ParameterError(f"{option} {text}: is a folder; give a file name in it, e.g. "
                             f"{p / ('result' + suffixes[0])}")
    if p.suffix.lower() not in suffixes:
        raise ParameterError(f"{option} {text}: the extension {p.suffix or '(none)'!r} is not "
                             f"supported; give a file ending in {' or '.join(suffixes)}")
    folder = p.parent
    if not folder.exists():
        raise ParameterError(f"{option} {text}: folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ParameterError(f"{option} {text}: {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} {text}: folder {str(folder)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise ParameterError(f"{option} {text}: the file exists and is not writable")
    if force is not None and p.exists() and not force:
        raise ParameterError(f"{option} {text}: the file exists; give --force to overwrite it")
    if overwrite is not None and os.path.lexists(p) and not overwrite:
        raise ParameterError(f"{option} {text}: the file exists; give --overwrite to replace "
                             f"it, or another file")
    return p


def check_outputs(*specs, overwrite=None) -> None:
    """:func:`check_output` of every ``(path, option, suffixes)``, and no file given twice.

    Parameters
    ----------
    *specs : tuple (path or None, option, suffixes)
    overwrite : bool, optional
        When not None: an existing file is an error unless ``overwrite`` (``--overwrite``).
    """
    seen = {}
    for path, option, suffixes in specs:
        p = check_output(path, option, suffixes, overwrite=overwrite)
        if p is None:
            continue
        key = os.path.abspath(p)
        if key in seen:
            raise ParameterError(f"{seen[key]} and {option} name the same file {str(path)!r}; "
                                 f"give each output its own file")
        seen[key] = option


def check_input(path, option: str):
    """Check an input file before any work: it exists, is a file and can be read.

    Parameters
    ----------
    path : str or None
    option : str

    Raises
    ------
    ParameterError
        What is wrong with the path.
    """
    if path is None:
        return None
    p = Path(str(path))
    if not p.exists():
        raise ParameterError(f"{option} {path}: the file does not exist")
    if p.is_dir():
        raise ParameterError(f"{option} {path}: is a folder, not a file")
    if not os.access(p, os.R_OK):
        raise ParameterError(f"{option} {path}: the file cannot be read (permission denied)")
    return p


# ------------------------------------------------------------------------ one case
def add_model_options(p) -> None:
    """Add the options that describe one case (read by :func:`model_from_args`), in field units.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    _add_config_option(p, "model in TOML (sections wheel, track, contact, flat, run; SI units); "
                          "options given here override it")
    p.add_argument("--speed", type=number, metavar="KMH", help="train speed [km/h] (default 50)")
    p.add_argument("--flat", choices=["none", "new", "rounded"], help="wheel flat type (default rounded)")
    p.add_argument("--depth", type=number, metavar="MM", help="flat depth [mm] (default 0.9)")
    lengths = p.add_mutually_exclusive_group()
    lengths.add_argument("--length", type=number, metavar="MM",
                         help="true length of a rounded flat [mm] (default 100, the paper's "
                              "0.9 mm flat; with another --depth 1.76 times the new flat's "
                              "length of that depth, the paper's ratio; an error with a new "
                              "flat, whose length follows from its depth)")
    lengths.add_argument("--length-ratio", type=number, metavar="R",
                         help="rounded flat length = R times the length of the new flat of the "
                              "same depth (the paper's Figure 9: 1.76)")
    add_impact_position_option(
        p, "fraction of a sleeper bay, measured from a sleeper, at which the wheel centre stands "
           "when phi = 0, i.e. when the flat's centre is at the bottom (default 0.2)")
    _add_dt_option(p)
    _add_half_window_option(p)
    add_field_options(p)
    add_irregularity_options(p)


def add_irregularity_options(p) -> None:
    """Roughness, discrete irregularities and the run length (read by :func:`model_from_args`).

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    g = p.add_argument_group(
        "roughness and irregularities",
        "All values of these options are SI (m, rad), unlike --depth and --length. Rail "
        "positions are track positions x [m] (x = 0 at a sleeper, as in the output); wheel "
        "positions are measured along the circumference from the reference point, the wheel "
        "point at the bottom when the wheel centre stands at the impact position (where the "
        "main flat's centre is). Options that take one item can be repeated to add several; "
        "they add to what --config describes.")
    g.add_argument("--rail-roughness", action="append", metavar="SOURCE",
                   help="rail roughness: FILE.csv (a measured profile, lines 'position [m], "
                        "roughness [m]', covering the run), spectrum:NAME (a random realisation "
                        "of a one-third-octave spectrum; NAME iso3095 = the EN ISO 3095:2013 rail "
                        "roughness limit) or sine:WAVELENGTH_M,AMPLITUDE_M")
    g.add_argument("--wheel-roughness", action="append", metavar="SOURCE",
                   help="wheel roughness, forms as --rail-roughness: a file holds one revolution "
                        "(arc length [m] from the reference point, 0 .. 2 pi R); a sine's "
                        "wavelength is rounded to a whole number per revolution")
    g.add_argument("--roughness-units", choices=["um", "mm", "m"],
                   help="unit of the roughness column of the FILE.csv sources of "
                        "--rail-roughness and --wheel-roughness (default m; measured files are "
                        "often in um); in a config file: units = \"um\" in the file's table")
    g.add_argument("--seed", type=int, metavar="N",
                   help="seed of the spectrum realisations on the command line: the k-th "
                        "spectrum:NAME source (rail first, then wheel; k = 0, 1, ...) uses seed "
                        "N + k (default 0)")
    g.add_argument("--distance", type=number, metavar="M",
                   help="length of track [m] the wheel centre runs over, run-in included (sets "
                        "the run-out to DISTANCE minus the run-in); a round wheel has no limit of "
                        "one revolution. Without it the run is extended, up to a run-out of 20 m, "
                        "over the rail joints, rail defects and extra-flat impacts that lie after "
                        "its end")
    _add_run_in_option(g)
    g.add_argument("--rail-joint", action="append", metavar="x=X,length=L,depth=D|angle=A",
                   help="dipped rail joint: a V-shaped dip at X [m], L [m] long, D [m] deep or "
                        "with the total dip angle A [rad] (D = A L / 4)")
    g.add_argument("--rail-defect", action="append", metavar="x=X,length=L,height=H[,shape=S]",
                   help="local rail bump (H > 0) or depression (H < 0) of height H [m] over the "
                        "length L [m] centred at X [m]; shape cosine (default) or triangle")
    g.add_argument("--extra-flat", action="append", metavar="angle=A[,kind=K,depth=D,length=L]",
                   help="a further flat on the wheel, its centre A [rad] after the main flat's "
                        "(the reference point); kind new or rounded, depth D [m], true length "
                        "L [m]; missing keys as the main flat (--flat, --depth, --length)")
    g.add_argument("--out-of-roundness", action="append", metavar="ORDER,AMPLITUDE_M[,PHASE_RAD]|FILE.csv",
                   help="wheel out-of-roundness: a harmonic radius deviation A cos(ORDER theta + "
                        "PHASE), theta from the reference point, or a CSV of one revolution "
                        "(angle [rad], radius deviation [m]); treated as wheel roughness")


# ------------------------------------------------------------------------ a study
def add_study_options(p, *, speeds_help: str, positions_help: str, depths_help: str,
                      workers_help: str, scheduler_help: str, speeds_required: bool = False,
                      positions_default=None) -> None:
    """Add the options of a study: base model, grid (km/h, mm) and how it runs.

    Declares ``--config``, ``--dt``, ``--half-window``, ``--run-in``, the field options of
    :func:`add_field_options`, ``--speeds``, ``--positions``, ``--depths``, ``--workers``,
    ``--scheduler``, ``--no-cache``, ``--quiet`` and the limits (:func:`add_limit_options`);
    the grid is read by :func:`grid_from_args`.  Each subcommand supplies the
    words that say what the options mean to it.

    Parameters
    ----------
    p : argparse.ArgumentParser
    speeds_help, positions_help, depths_help, workers_help, scheduler_help : str
        Help texts of ``--speeds``, ``--positions``, ``--depths``, ``--workers``,
        ``--scheduler``.
    speeds_required : bool
        Whether ``--speeds`` must be given.
    positions_default : str, optional
        Default of ``--positions`` (None: leave the positions to the study).
    """
    _add_config_option(p, "base model in TOML (sections wheel, track, contact, flat, run; SI units)")
    _add_dt_option(p)
    _add_half_window_option(p)
    _add_run_in_option(p)
    add_field_options(p)
    p.add_argument("--speeds", required=speeds_required, metavar="KMH", help=speeds_help)
    p.add_argument("--positions", default=positions_default, metavar="N|LIST", help=positions_help)
    p.add_argument("--depths", metavar="MM", help=depths_help)
    p.add_argument("--workers", type=int, metavar="N", help=workers_help)
    p.add_argument("--scheduler", metavar="ADDRESS", help=scheduler_help)
    add_no_cache_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    add_limit_options(p, study=True)


def split_assignment(text, option: str, form: str, example: str, given, twice: str):
    """``SECTION.FIELD`` and the text after ``=`` of one ``option`` as typed (``--vary``,
    ``--select``): the key must be there and not be among ``given`` yet.

    Parameters
    ----------
    text : str
        The option's value as typed.
    option : str
        The option, e.g. ``--vary``.
    form, example : str
        What the option takes (``SECTION.FIELD=VALUES``) and an example of it, for the error.
    given : container of str
        The keys given so far.
    twice : str
        What the error says after "given twice; ".

    Raises
    ------
    ParameterError
        No ``=`` or no key, or a key given twice.
    """
    key, eq, value = str(text).partition("=")
    key = key.strip()
    if not eq or not key:
        raise ParameterError(f"{option} {text!r}: give {form}, e.g. {option} {example}")
    if key in given:
        raise ParameterError(f"{option} {key}: given twice; {twice}")
    return key, value


def parse_values(text, what) -> list:
    """Numbers [field units] from ``START:STOP:STEP`` (inclusive) or a comma list.

    Parameters
    ----------
    text : str
    what : str
        The option's name, for the error message.

    Raises
    ------
    ParameterError
        Not a range with STEP > 0 and STOP >= START, nor a list of numbers; a number that is
        not finite; more than :data:`MAX_VALUES` values; a value given twice.
    """
    text = str(text).strip()
    form = (f"give START:STOP:STEP (STEP > 0, STOP included) or a comma list of at most "
            f"{MAX_VALUES} different finite numbers")
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3:
                raise ValueError
        else:
            parts = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ParameterError(f"{what} {text!r}: {form}") from None
    bad = [x for x in parts if not math.isfinite(x)]
    if bad:
        raise ParameterError(f"{what} {text!r}: {bad[0]:g} is not a finite number; {form}")
    if ":" in text:
        start, stop, step = parts
        if not (step > 0 and stop >= start):
            raise ParameterError(f"{what} {text!r}: {form}")
        n = (stop - start) / step + 1e-9
        if not n < MAX_VALUES:
            raise ParameterError(f"{what} {text!r}: {math.floor(n) + 1:.4g} values, more than "
                                 f"the {MAX_VALUES} one option takes; give a larger STEP")
        values = [round(start + i * step, 10) for i in range(int(n) + 1)]
    else:
        values = parts
    if not values:
        raise ParameterError(f"{what} {text!r}: {form}")
    if len(values) > MAX_VALUES:
        raise ParameterError(f"{what} {text!r}: {len(values)} values, more than the "
                             f"{MAX_VALUES} one option takes")
    if len(set(values)) != len(values):
        twice = next(v for v in values if values.count(v) > 1)
        raise ParameterError(f"{what} {text!r}: {twice:g} is given twice; give each value once")
    return values


def parse_positions(text):
    """An impact-position count N (int) or a list of fractions of a bay (``--positions``).

    Parameters
    ----------
    text : str
        The option's value as typed: ``N`` (1 .. :data:`MAX_VALUES`) or a value list
        (:func:`parse_values`).
    """
    text = str(text).strip()
    if text.isdigit():
        n = int(text)
        if not 1 <= n <= MAX_VALUES:
            raise ParameterError(f"--positions {text}: the number of impact positions is outside "
                                 f"the valid range [1, {MAX_VALUES}]")
        return n
    return parse_values(text, "--positions")


def grid_from_args(args) -> dict:
    """The study grid of :func:`add_study_options` in SI, only the options given.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (speeds in km/h and depths in mm are converted to SI here).

    Returns
    -------
    dict
        ``speeds`` [m/s] (list), ``positions`` (int or list of fractions of a bay), ``depths``
        [m] (list); a key is missing where its option is None.
    """
    from ..model.flats import Flat
    from ..model.parameters import Run

    grid = {}
    if args.speeds is not None:
        speeds = parse_values(args.speeds, "--speeds")
        _check_values(speeds, "--speeds", args.speeds, lambda v: Run(speed=v * KMH), KMH, "km/h")
        grid["speeds"] = [v * KMH for v in speeds]
    if args.positions is not None:
        positions = parse_positions(args.positions)
        if not isinstance(positions, int):
            _check_values(positions, "--positions", args.positions,
                          lambda p: Run(impact_position=p), 1.0, "")
        grid["positions"] = positions
    if args.depths is not None:
        depths = parse_values(args.depths, "--depths")
        _check_values(depths, "--depths", args.depths, lambda d: Flat(kind="new", depth=d * MM),
                      MM, "mm")
        grid["depths"] = [d * MM for d in depths]
    return grid


def _check_values(values, option, typed, build, factor, unit) -> None:
    """Each value of a list option against its field's own range (``build(value)`` builds
    the field's section), an error in the option's units."""
    for v in values:
        try:
            build(v)
        except ParameterError as exc:
            if getattr(exc, "valid", None) is None:
                raise
            rng = _range(exc.valid, factor, 0.0, unit)
            raise ParameterError(f"{option} {str(typed).strip()!r}: {v:g} is outside the valid "
                                 f"range {rng} ({exc.field})", field=exc.field,
                                 valid=exc.valid) from None


def _range(valid, factor, offset, unit) -> str:
    """A valid range ``(lo, hi, lo_open, hi_open, si_unit)`` in an option's units."""
    lo, hi, lo_open, hi_open, _ = valid
    return (f"{'(' if lo_open else '['}{lo / factor + offset:g}, {hi / factor + offset:g}"
            f"{')' if hi_open else ']'}{'' if unit in ('', '-') else ' ' + unit}")


# ------------------------------------------------------------------------ the Model
class Origin(NamedTuple):
    """Where an override came from: the option and the value as the user typed them.

    Attributes
    ----------
    option : str
        The option, e.g. ``"--speed"`` or ``"--set"``.
    typed : str
        Its value as typed, e.g. ``"541"`` or ``"run.speed=200"``.
    factor : float, units of the field per unit of the option
        SI units per unit of the option (``KMH`` for km/h); 1 for ``--set``.
    unit : str or None
        The option's unit as the messages write it (``"km/h"``, ``""`` for a pure number);
        None: the field's own SI unit (``--set``).
    offset : float, units of the option
        Added after the conversion: the option's value = SI value / factor + offset
        (``--distance``, which is the run-out plus the run-in).
    """
    option: str
    typed: str
    factor: float = 1.0
    unit: str | None = None
    offset: float = 0.0

    def text(self) -> str:
        """The option as typed, e.g. ``--speed 541``."""
        return f"{self.option} {self.typed}"


#: the options that set one model field: (argparse dest, option, dotted key, SI per unit
#: of the option, the option's unit); ``--flat``, ``--distance`` and ``--set`` are read apart
FIELD_OPTIONS = [
    ("speed", "--speed", "run.speed", KMH, "km/h"),
    ("depth", "--depth", "flat.depth", MM, "mm"),
    ("length", "--length", "flat.length", MM, "mm"),
    ("impact_position", "--impact-position", "run.impact_position", 1.0, ""),
    ("dt", "--dt", "run.time_step", 1.0, "s"),
    ("half_window", "--half-window", "contact.half_window", MM, "mm"),
    ("run_in", "--run-in", "run.run_in", 1.0, "m"),
    ("radius", "--radius", "wheel.radius", MM, "mm"),
    ("axle_load", "--axle-load", "wheel.preload", TONNE_FORCE / 2, "t"),
    ("preload", "--preload", "wheel.preload", KN, "kN"),
    ("pad_stiffness", "--pad-stiffness", "track.pad_stiffness", MN_PER_M, "MN/m"),
]


#: the one value of ``--set``: a decimal number (``70e6``, ``-5``, ``1_000``), a number with a
#: unit (``120 MN/m``, ``50 km/h``), a boolean or a plain word (an enum: ``new``,
#: ``time-preserving``); optionally in quotes
_SET_NUMBER = re.compile(r"[+-]?(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(?:[eE][+-]?\d+)?|[+-]?(?:inf|nan)")
_SET_TEXT = re.compile(r"[A-Za-z0-9 ._/*^+\-]+")


def parse_set(text: str):
    """``SECTION.FIELD=VALUE`` of ``--set`` as (key, value): one field, one value.

    VALUE is a decimal number (SI), a number with a unit (``120 MN/m``: the field's metadata
    converts it, :func:`wheelrail.model.units.to_si`), ``true``/``false``, or a plain word for a
    field of choices (``flat.kind=new``), each optionally in quotes.  Anything else, which
    TOML would take (a second line with another key, hex or octal integers, escapes, arrays,
    tables), is refused.

    Parameters
    ----------
    text : str

    Raises
    ------
    ParameterError
        No ``=``, no key, or a value that is not one of those forms.
    """
    key, eq, raw = str(text).partition("=")
    key, raw = key.strip(), raw.strip()
    if not eq or not key:
        raise ParameterError(f"--set {text!r}: give SECTION.FIELD=VALUE in SI units, e.g. "
                             f"--set track.pad_stiffness=60e6")
    form = ("one value: a number (SI), a number with a unit ('120 MN/m'), true/false or a "
            "word for a choice (flat.kind=new)")
    if not re.fullmatch(r"[A-Za-z0-9_.\[\]]+", key):
        raise ParameterError(f"--set {text!r}: {key!r} is not a key SECTION.FIELD; one --set sets "
                             f"one field to {form}")
    quoted = len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\""
    if quoted:                        # a text, as in TOML: a word or a value with its unit
        raw = raw[1:-1].strip()
        if raw and _SET_TEXT.fullmatch(raw) and not re.match(r"[+-]?0[xob]", raw, re.I):
            return key, raw
        raise ParameterError(f"--set {text!r}: one --set sets one field to {form}")
    if raw in ("true", "false"):
        return key, raw == "true"
    if _SET_NUMBER.fullmatch(raw):
        if re.fullmatch(r"[+-]?\d[\d_]*", raw):
            return key, int(raw)
        return key, float(raw)
    if not raw or not _SET_TEXT.fullmatch(raw) or re.match(r"[+-]?0[xob]", raw, re.IGNORECASE):
        raise ParameterError(f"--set {text!r}: one --set sets one field to {form}")
    return key, raw


def _typed(value) -> str:
    return getattr(value, "text", None) or f"{value:g}"


def overrides_from_args(args):
    """The options of ``args`` that set single fields, as SI overrides and their origins.

    ``--set`` and the options of :data:`FIELD_OPTIONS` (converted to SI), ``--flat`` and
    ``--start``;
    ``--distance`` and the irregularity options need the merged config and are read by
    :func:`build_model`.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    overrides : dict
        ``{"section.field": SI value}``.
    origins : dict
        ``{"section.field": Origin}``.

    Raises
    ------
    ParameterError
        A malformed ``--set``, or two options that set the same field.
    """
    over, origins = {}, {}

    def put(key, value, origin):
        if key in over:
            raise ParameterError(f"{origins[key].text()} and {origin.text()} both set {key}; "
                                 f"give one")
        over[key], origins[key] = value, origin

    for text in getattr(args, "set", None) or []:
        key, value = parse_set(text)
        put(key, value, Origin("--set", str(text).strip()))
    if getattr(args, "flat", None) is not None:
        put("flat.kind", args.flat, Origin("--flat", args.flat))
    if getattr(args, "start", None) is not None:
        put("run.start", args.start, Origin("--start", args.start))
    if getattr(args, "contact", None) is not None:
        put("contact.model", args.contact, Origin("--contact", args.contact))
    if getattr(args, "mapping", None) is not None:
        put("flat.mapping", args.mapping, Origin("--mapping", args.mapping))
    for dest, option, key, factor, unit in FIELD_OPTIONS:
        value = getattr(args, dest, None)
        if value is not None:
            put(key, float(value) * factor, Origin(option, _typed(value), factor, unit))
    return over, origins


def restate(exc, origins):
    """``exc`` in the user's terms when the field it is about was set by an option.

    Parameters
    ----------
    exc : WheelrailError
        An error whose ``field`` names the parameter it is about.
    origins : dict
        ``{"section.field": Origin}`` of the fields that options set.

    Returns
    -------
    WheelrailError
        ``exc`` itself when no option set its field, else one of its type that quotes the
        option as typed and gives the valid range in the option's units.
    """
    from ..model.parameters import field_key

    field = getattr(exc, "field", None)
    if not field:
        return exc
    key = field_key(field) or field
    origin = origins.get(key)
    if origin is None:
        return exc
    valid, reason = getattr(exc, "valid", None), getattr(exc, "reason", None)
    if valid is None:
        body = reason or str(exc)
    else:
        f, off, unit = ((1.0, 0.0, valid[4]) if origin.unit is None
                        else (origin.factor, origin.offset, origin.unit))
        rng = _range(valid, f, off, unit)
        body = f"{reason}; valid range {rng}" if reason else f"outside the valid range {rng}"
    if origin.option != "--set" and "." in field and field != key:
        body += f" ({field})"
    return type(exc)(f"{origin.text()}: {body}", field=field, reason=reason, valid=valid)


def restate_warning(warning, origins) -> str:
    """The text of a library warning in the user's terms: an
    :class:`~wheelrail.errors.ImplausibleValueWarning` about a field that an option set
    quotes the option as typed and gives the likely slip in the option's units (``--depth
    0.001: Flat.depth = 0.001 mm is far below the usual 0.05-5 mm: did you mean 1 mm?
    (--depth 1)``); any other warning keeps its text.

    Parameters
    ----------
    warning : Warning
    origins : dict or None
        ``{"section.field": Origin}`` of the fields that options set (:func:`build_model`).
    """
    from ..errors import ImplausibleValueWarning
    from ..model.parameters import field_key
    from ..model.units import factor
    from ..model.validation import slip_message

    field = getattr(warning, "field", None)
    origin = (origins or {}).get(field_key(field) or "") if field else None
    if not isinstance(warning, ImplausibleValueWarning) or origin is None:
        return str(warning)
    md = warning.metadata
    if origin.unit is None:                       # --set: SI, or a value with its unit
        text, suggested = slip_message(field, warning.value, md)
        if suggested is not None:
            band_unit = md["band"][2]
            text += (f" (--set \"{field_key(field)}={suggested / factor(band_unit):g} "
                     f"{band_unit}\")")
    else:
        number = warning.value / origin.factor + origin.offset
        text, suggested = slip_message(field, warning.value, md,
                                       typed=(number, origin.unit, origin.factor))
        if suggested is not None:
            text += f" ({origin.option} {suggested / origin.factor + origin.offset:g})"
    return f"{origin.text()}: {text}"


def _section(data, name) -> dict:
    sec = data.get(name, {})
    return sec if isinstance(sec, dict) else {}


def _irregularity_overrides(args, merged):
    """The roughness and irregularity options as overrides of whole ``irregularities``
    fields (the file's items followed by the command line's), and whether any extra flat of
    the command line took the main flat's depth and length."""
    from ..model.flats import Flat, FlatKind
    from ..model.irregularities import (SpectrumRoughness, defect_from_text, extra_flat_from_text,
                                  harmonic_from_text, joint_from_text, source_from_text)

    irr = _section(merged, "irregularities")
    over = {}

    def items(name):
        found = irr.get(name, [])
        if not isinstance(found, list):        # --set irregularities.NAME.FIELD=... made a table
            option = {"rail_roughness": "--rail-roughness spectrum:iso3095,level_offset=-5",
                      "wheel_roughness": "--wheel-roughness spectrum:NAME,level_offset=-5"
                      }.get(name, f"--{name.replace('_', '-').rstrip('s')} ...")
            raise ParameterError(f"irregularities.{name} is a list of items, so --set "
                                 f"irregularities.{name}.FIELD cannot set a field of one; give "
                                 f"the field with the item ({option}) or in a "
                                 f"[[irregularities.{name}]] table of --config")
        return list(found)

    seed = getattr(args, "seed", None) or 0
    if not 0 <= seed < 2 ** 63:
        raise ParameterError(f"--seed {seed}: outside the valid range [0, {2 ** 63 - 1}]")
    k = 0
    units = getattr(args, "roughness_units", None)
    files = 0
    for name in ("rail_roughness", "wheel_roughness"):
        texts = getattr(args, name, None) or []
        if texts:
            new = []
            for text in texts:
                src = source_from_text(text, seed=seed + k, units=units or "m")
                files += hasattr(src, "path")
                k += isinstance(src, SpectrumRoughness)
                new.append(src.to_dict())
            over[f"irregularities.{name}"] = items(name) + new
    if units is not None and files == 0:
        raise ParameterError(f"--roughness-units {units}: no roughness file on the command line "
                             f"uses it (--rail-roughness or --wheel-roughness FILE.csv; a file "
                             f"in --config has its own units key)")
    if getattr(args, "seed", None) is not None and k == 0:
        raise ParameterError(f"--seed {args.seed}: no spectrum:NAME source on the command line "
                             f"uses it (--rail-roughness or --wheel-roughness spectrum:NAME; a "
                             f"spectrum in --config has its own seed)")
    for name, option, parse in (("rail_joints", "rail_joint", joint_from_text),
                                ("rail_defects", "rail_defect", defect_from_text)):
        texts = getattr(args, option, None) or []
        if texts:
            over[f"irregularities.{name}"] = items(name) + [parse(t).to_dict() for t in texts]
    took = {"depth": False, "length": False}
    texts = getattr(args, "extra_flat", None) or []
    if texts:
        try:
            main = Flat(**_section(merged, "flat"))
        except (WheelrailError, TypeError):
            main = None      # the model's validation reports it
        new = []
        for text in texts:
            ef = extra_flat_from_text(text, default=main)
            keys = {item.partition("=")[0].strip() for item in text.split(",")}
            if main is not None and main.kind is not FlatKind.NONE:
                took["depth"] |= "depth" not in keys
                took["length"] |= "length" not in keys and ef.kind is FlatKind.ROUNDED
            new.append(ef.to_dict())
        over["irregularities.extra_flats"] = items("extra_flats") + new
    texts = getattr(args, "out_of_roundness", None) or []
    if texts:
        oor = irr.get("out_of_roundness")
        oor = dict(oor) if isinstance(oor, dict) else {}
        harmonics = list(oor.get("harmonics", []))
        path = oor.get("path", "")
        for t in texts:
            if t.strip().lower().endswith(".csv"):
                if path:
                    raise ParameterError(f"--out-of-roundness {t!r}: only one out-of-roundness file "
                                         f"can be given (already {path!r})")
                path = t.strip()
            else:
                harmonics.append(list(harmonic_from_text(t)))
        oor.update(harmonics=harmonics, path=path)
        over["irregularities.out_of_roundness"] = oor
    return over, took


def _check_no_ops(args, model, took, origins=None) -> None:
    """Options that would have no effect on ``model`` are errors (exit status 2)."""
    from ..model.flats import FlatKind, new_flat_length

    kind = model.flat.kind
    length = getattr(args, "length", None)
    if length is not None and kind is not FlatKind.ROUNDED and not took["length"]:
        if kind is FlatKind.NEW:
            l0 = new_flat_length(model.flat.depth, model.wheel.radius)
            why = (f"a new flat's length follows from its depth ({l0 / MM:.4g} mm for "
                   f"{model.flat.depth / MM:g} mm)")
        else:
            why = "a round wheel (--flat none) has no flat"
        raise ParameterError(f"--length {_typed(length)}: {why}; --length is the true length of "
                             f"a rounded flat (--flat rounded)")
    depth = getattr(args, "depth", None)
    if depth is not None and kind is FlatKind.NONE and not took["depth"]:
        raise ParameterError(f"--depth {_typed(depth)}: a round wheel (--flat none) has no flat; "
                             f"give --flat new or rounded")
    _check_set_no_ops(model, origins or {})


def _check_set_no_ops(model, origins) -> None:
    """A ``--set`` of a field that ``model`` does not use is an error, as ``--length`` is: the
    length of a flat that is not rounded, the depth of a round wheel, the contact window
    and grid of a contact model without them."""
    from ..contact.registry import CONTACT_LAWS
    from ..model.flats import FlatKind

    # the contact fields each contact model uses; a --set of another has no effect
    uses = {m.value: law.fields for m, law in CONTACT_LAWS.items()}
    kind = model.flat.kind
    for key, origin in origins.items():
        if origin.option != "--set":
            continue
        why = None
        if key == "flat.length" and kind is not FlatKind.ROUNDED:
            why = ("a new flat's length follows from its depth" if kind is FlatKind.NEW
                   else "a round wheel has no flat")
            why += "; flat.length is the true length of a rounded flat (flat.kind = rounded)"
        elif key == "flat.depth" and kind is FlatKind.NONE:
            why = "a round wheel (flat.kind = none) has no flat; give flat.kind new or rounded"
        elif key.startswith("contact.") and key.split(".")[1] in set().union(*uses.values()):
            contact = model.contact.model.value
            if key.split(".")[1] not in uses[contact]:
                users = sorted(m for m, used in uses.items() if key.split(".")[1] in used)
                why = (f"the contact model {contact!r} does not use it (it belongs to "
                       f"{' and '.join(users)}; --contact chooses the model)")
        if why:
            raise ParameterError(f"{origin.text()}: would have no effect: {why}")


def _config_speed_note(args, config, over) -> list:
    """The note that says in km/h the speed a config file gives as a bare whole number (SI:
    m/s, where the command line speaks km/h: ``speed = 50`` is 180 km/h; a file written by
    ``wheelrail config`` holds 13.88888888888889, which needs no note)."""
    speed = _section(config, "run").get("speed")
    if ("run.speed" in over or hasattr(args, "speeds") or isinstance(speed, bool)
            or not isinstance(speed, (int, float)) or not float(speed).is_integer()):
        return []                     # set by an option or a study's grid, or not typed whole
    return [f"--config {args.config}: [run] speed = {speed:g} is in m/s (the file is SI): "
            f"{speed / KMH:.4g} km/h; write speed = \"{speed:g} km/h\" if km/h was meant"]


def _auto_window(model, new_flat_depths):
    """``model`` with the contact window widened for its deepest new flat when it is too
    short (:func:`wheelrail.contact.rules.auto_window`, the library's policy), and the note that
    says so."""
    from ..contact.rules import auto_window

    depths = [model.flat.depth if d is None else d for d in new_flat_depths]
    wider, note = auto_window(model, depths)
    return wider, (f"{note}; --half-window sets it" if note else None)


def _rounded_length(args, merged, config, over, origins):
    """The length of a rounded flat from ``--length-ratio``, or from the paper's ratio 1.76
    when only its depth was given (``--depth 1.2``: the paper's 0.9 mm x 100 mm flat scaled,
    not 100 mm whatever the depth); ``over`` gets it, and the note that says so (None
    otherwise: a length given, a depth not given or the default one, a flat not rounded)."""
    from ..model.flats import Flat, PAPER_LENGTH_RATIO, new_flat_length
    from ..model.parameters import Wheel

    if hasattr(args, "speeds"):
        return None                   # a study: its --length and --length-ratio are its own
    flat, wheel = _section(merged, "flat"), _section(merged, "wheel")
    default = Flat()
    depth = flat.get("depth", default.depth)
    radius = wheel.get("radius", Wheel.__dataclass_fields__["radius"].default)
    ratio = getattr(args, "length_ratio", None)
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf
           for v in (depth, radius)) or not depth < radius / 2:
        return None                   # the validation says what is wrong with them
    if ratio is not None:
        if flat.get("kind", default.kind.value) != "rounded":
            raise ParameterError(f"--length-ratio {_typed(ratio)}: the flat is not rounded; "
                                 f"--length-ratio sets the length of a rounded flat, a new "
                                 f"flat's length follows from its depth")
        if "flat.length" in over:
            raise ParameterError(f"{origins['flat.length'].text()} and --length-ratio "
                                 f"{_typed(ratio)} both set flat.length; give one")
        if not (math.isfinite(ratio) and ratio > 0):
            raise ParameterError(f"--length-ratio {_typed(ratio)}: outside the valid range "
                                 f"(1, inf)")
        l0 = new_flat_length(depth, radius)
        over["flat.length"] = float(ratio) * l0
        origins["flat.length"] = Origin("--length-ratio", _typed(ratio), l0, "")
        return None
    if (flat.get("kind", default.kind.value) != "rounded" or "flat.length" in over
            or "length" in _section(config, "flat")
            or math.isclose(depth, default.depth, rel_tol=1e-9)):
        return None
    if "flat.depth" not in over and "depth" not in _section(config, "flat"):
        return None
    length = PAPER_LENGTH_RATIO * new_flat_length(depth, radius)
    over["flat.length"] = length
    given = origins.get("flat.depth")
    origins["flat.length"] = Origin(
        given.option if given else f"--config {getattr(args, 'config', '')}",
        f"{given.typed if given else ''} (a rounded flat {PAPER_LENGTH_RATIO:g} l0 = "
        f"{length / MM:.4g} mm long)".strip(), MM, "mm")
    return (f"rounded flat {depth / MM:g} mm deep: length {length / MM:.4g} mm, the paper's "
            f"ratio {PAPER_LENGTH_RATIO:g} to the new flat of that depth ({new_flat_length(depth, radius) / MM:.4g} "
            f"mm; the 0.9 mm flat is 100 mm long); --length or --length-ratio sets it")


def _cover_run(model, extend, positions):
    """``model`` with its run extended over the discrete irregularities after its end, at
    every impact position of ``positions`` (None: the model's), and the note that says so."""
    from ..plan.coverage import cover_irregularities, discrete_irregularities

    if not discrete_irregularities(model):
        return model, None
    cases = [model] if not positions else [
        model.replace(impact_position=p) for p in (min(positions), max(positions))]
    run_out = max(cover_irregularities(m, extend=extend).run.run_out for m in cases)
    if run_out == model.run.run_out:
        return model, None
    return model.replace(run_out=run_out), (
        f"run-out raised from {model.run.run_out:g} m to {run_out:.4g} m so that the run passes "
        f"the rail joints, defects and flat impacts after its end; --distance sets it")


def _fit_run_in(config, over, user_run_in):
    """The model of ``config`` and ``over``, with its run-in shortened (unless the user set
    it) when an extra flat's earlier impact would fall into it
    (:func:`wheelrail.model.parameters.run_in_limit`: an extra flat half a turn on hits pi R =
    1.41 m before the main impact); and the note that says so (None otherwise)."""
    from ..model.parameters import Model, run_in_limit

    try:
        return Model.from_layers(config, over), None
    except ParameterError as exc:
        if user_run_in or getattr(exc, "field", None) != "Run.run_in":
            raise
        try:
            probe = Model.from_layers(config, {**over, "run.run_in": 0.1})
        except WheelrailError:
            raise exc from None
        default = Model().run.run_in
        one_turn = run_in_limit(probe.flat, probe.wheel.radius)
        if not probe.irregularities.extra_flats or one_turn < default:
            raise                     # not the extra flats: the wheel itself is too small
        run_in = math.floor(run_in_limit(probe) * 10 + 1e-9) / 10
        if run_in < 0.1:
            raise
        over["run.run_in"] = run_in
        return Model.from_layers(config, over), (
            f"run-in shortened to {run_in:g} m (from {default:g} m) so that no earlier impact "
            f"of the extra flats falls into it; --run-in sets it")


def _with_preset(config: dict, preset):
    """``config`` with ``--preset`` at its top (the config's own ``preset`` must agree)."""
    if preset is None:
        return config
    own = config.get("preset")
    if own is not None and own != preset:
        raise ConfigError(f"--preset {preset} and the config file's preset = {own!r} disagree; "
                          f"give one")
    return {**config, "preset": preset}


def build_model(args, *, new_flat_depths=(), positions=None):
    """The Model the options describe and the notes on what was adjusted.

    One way for every command: the defaults, then the ``--config`` file as a table
    (:func:`wheelrail.model.parameters.read_config`), then the options as overrides of single
    fields in SI (:func:`overrides_from_args`; ``--distance`` and the irregularity options,
    which add to the file's items), validated once
    (:meth:`wheelrail.model.parameters.Model.from_layers`).  An error about a field that an option
    set is restated with the option, the value as typed and the valid range in the option's
    units.  Then:

    * options with no effect (``--length`` without a rounded flat, ``--depth`` on a round
      wheel, ``--seed`` without a spectrum) are errors;
    * the contact window is widened for the deepest new flat where it is too short
      (:func:`wheelrail.contact.rules.widen_window`), unless ``--half-window``, ``--set
      contact.half_window`` or the file set it (then a short window stays an error of
      :func:`wheelrail.plan.checks.check_window`);
    * the run is extended over the rail joints, rail defects and extra-flat impacts after
      its end (:func:`wheelrail.plan.coverage.cover_irregularities`, up to a run-out of 20 m),
      unless ``--distance``, ``--set run.run_out`` or the file set the run-out (then one
      outside is an error); one before the run's start is always an error.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (speed in km/h, lengths in mm, ...; converted to SI here).
    new_flat_depths : sequence of float, m
        Depths of further new flats the model must hold (a study's grid); None in it stands
        for the depth of the model's flat.
    positions : sequence of float, optional
        Impact positions the run must cover the irregularities at (a study's grid).

    Returns
    -------
    model : wheelrail.model.parameters.Model
    notes : list of str
        What was adjusted automatically, for the user.

    Raises
    ------
    ParameterError, ConfigError
        Bad options or config (exit status 2 on the command line).
    """
    from ..model.parameters import Run, merge_layers, read_config

    config = read_config(args.config) if getattr(args, "config", None) else {}
    config = _with_preset(config, getattr(args, "preset", None))
    over, origins = overrides_from_args(args)
    try:
        merged = merge_layers(config, over)
        distance = getattr(args, "distance", None)
        run_in = _section(merged, "run").get("run_in", Run.__dataclass_fields__["run_in"].default)
        if not isinstance(run_in, (int, float)) or isinstance(run_in, bool):
            distance = None           # the run-in itself is invalid: the validation says so
        if distance is not None:
            if math.isfinite(distance) and not distance - run_in > 0:
                raise ParameterError(f"--distance {_typed(distance)} m must exceed the run-in "
                                     f"Run.run_in = {run_in!r} m; valid range "
                                     f"({run_in:g}, {run_in + 100:g}] m")
            if "run.run_out" in over:
                raise ParameterError(f"{origins['run.run_out'].text()} and --distance "
                                     f"{_typed(distance)} both set run.run_out; give one")
            over["run.run_out"] = float(distance) - float(run_in)
            origins["run.run_out"] = Origin("--distance", _typed(distance), 1.0, "m", float(run_in))
        length_note = _rounded_length(args, merged, config, over, origins)
        if length_note:
            merged = merge_layers(config, over)
        irr_over, took = _irregularity_overrides(args, merged)
        over.update(irr_over)
        user_run_in = ("run.run_in" in over or "run_in" in _section(config, "run")
                       or distance is not None)
        model, run_in_note = _fit_run_in(config, over, user_run_in)
    except (ParameterError, ConfigError) as exc:
        raise restate(exc, origins) from None
    _check_no_ops(args, model, took, origins)
    args.origins = origins            # the CLI restates the library's warnings with them
    notes = [n for n in (run_in_note, length_note) if n]
    notes += _config_speed_note(args, config, over)
    if "contact.half_window" not in over and "half_window" not in _section(config, "contact"):
        model, note = _auto_window(model, new_flat_depths)
        notes += [note] if note else []
    else:                             # the user's window: one too short is an error
        from ..plan.checks import check_window
        from ..model.flats import Flat

        depths = [model.flat.depth if d is None else d for d in new_flat_depths]
        cases = [model] + ([model.replace(flat=Flat(kind="new", depth=max(depths),
                                                    mapping=model.flat.mapping))]
                           if depths else [])
        try:
            for case in cases:        # the model, and the deepest new flat of a study's grid
                check_window(case)
        except ParameterError as exc:
            raise restate(exc, origins) from None
    user_run_out = "run.run_out" in over or "run_out" in _section(config, "run")
    model, note = _cover_run(model, not user_run_out, positions)
    notes += [note] if note else []
    return model, notes


def study_model_options(grid, flats) -> dict:
    """What the base model of a study must hold, as keywords of :func:`model_from_args`.

    The window must hold the deepest new flat of the grid (when ``new`` is among the flat
    types: the grid's depths, or the model's own depth), and the run must cover the
    irregularities at the first and the last impact position.

    Parameters
    ----------
    grid : dict
        :func:`grid_from_args` of the study.
    flats : list of str
        The study's flat types.
    """
    out = {}
    if "new" in flats:
        out["new_flat_depths"] = list(grid.get("depths") or [None])
    positions = grid.get("positions")
    if isinstance(positions, int):
        positions = [i / positions for i in range(positions)] if positions > 0 else None
    if positions:
        out["positions"] = list(positions)
    return out


def check_study_options(args, flats) -> None:
    """A study's options that would have no effect are errors: ``--length`` or
    ``--length-ratio`` without rounded flats, ``--depths`` with round wheels only.

    Parameters
    ----------
    args : argparse.Namespace
    flats : list of str
        The study's flat types (``--flat``).
    """
    if "rounded" not in flats:
        for dest, option in (("length_mm", "--length"), ("length_ratio", "--length-ratio")):
            value = getattr(args, dest, None)
            if value is not None:
                raise ParameterError(
                    f"{option} {_typed(value)}: the study has no rounded flats (--flat "
                    f"{','.join(flats)}); {option} sets the length of rounded flats, a new "
                    f"flat's length follows from its depth")
    if flats and set(flats) == {"none"} and getattr(args, "depths", None) is not None:
        raise ParameterError(f"--depths {args.depths}: the study has round wheels only (--flat "
                             f"none); give --flat new or rounded")


def model_from_args(args, *, new_flat_depths=(), positions=None):
    """The Model the options describe (:func:`build_model`); its notes go to stderr.

    Parameters
    ----------
    args : argparse.Namespace
    new_flat_depths : sequence of float, m
        See :func:`build_model`.
    positions : sequence of float, optional
        See :func:`build_model`.

    Returns
    -------
    wheelrail.model.parameters.Model
    """
    model, notes = build_model(args, new_flat_depths=new_flat_depths, positions=positions)
    for note in notes:
        print(f"wheelrail: note: {note}", file=sys.stderr)
    return model
