"""The options shared by the subcommands: their declarations and help texts.

Every option that more than one subcommand takes is declared here, once:

* :func:`add_model_options`: one case (``run``, ``verify``), in field units (km/h, mm), with
  :func:`add_irregularity_options` (SI, m and rad);
* :func:`add_study_options`: the study grid and how it runs (``sweep``, ``figure``);
* both take the options of single model fields (:func:`add_field_options`: ``--set
  SECTION.FIELD=VALUE`` in SI, ``--radius``, ``--axle-load``/``--preload``,
  ``--pad-stiffness``; and ``--half-window``, ``--run-in``);
* :func:`add_impact_position_option`, :func:`add_json_option`, :func:`add_no_cache_option`,
  :func:`add_limit_options` (``--max-memory``, ``--max-time``).

What the options mean is read elsewhere: the values and the grid in
:mod:`~wheelrail.cli.values`, the single fields in :mod:`~wheelrail.cli.overrides`, the Model
in :mod:`~wheelrail.cli.build`, the paths in :mod:`~wheelrail.cli.paths`.  This module imports
nothing heavy, so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse

from ..model.contact import ContactModel
from ..model.vehicle import VEHICLE_PRESETS

__all__ = [
    "add_model_options",
    "add_irregularity_options",
    "add_study_options",
    "add_impact_position_option",
    "add_json_option",
    "add_no_cache_option",
    "add_field_options",
    "add_limit_options",
    "number",
    "HelpFormatter",
]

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


def _offsets(text: str) -> list:
    """``0,-2.5`` as a list of floats [m] (the option ``--wheels``)."""
    parts = [t.strip() for t in str(text).split(",")]
    try:
        return [number(t) for t in parts if t]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give the offsets [m] separated by commas, e.g. 0,-2.5") from None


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
    ``--axle-load`` or ``--preload``, ``--pad-stiffness`` (read by :func:`wheelrail.cli.overrides.overrides_from_args`).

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
    g.add_argument("--contact", choices=[m.value for m in ContactModel],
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
    v = p.add_argument_group(
        "vehicle",
        "Several wheels on the rail, interacting through the track (and a bogie frame): "
        "results over (time, wheel); the summary's top-level figures are the flat wheel's "
        "(--set vehicle.FIELD=VALUE sets the others: frame, frame_mass, wheelbase, ...)")
    v.add_argument("--vehicle", choices=list(VEHICLE_PRESETS),
                   help="one-wheel (default): the paper's wheel under a held suspension top; "
                        "bogie: two wheels 2.56 m apart on a bogie frame; car: four wheels, two "
                        "bogies 19 m apart (the track is lengthened to hold it, --set "
                        "track.n_bays)")
    v.add_argument("--wheels", type=_offsets, metavar="M,M,...",
                   help="the wheels' offsets along the rail [m], the first 0 and the others "
                        "behind it, e.g. --wheels 0,-2.5 (with --vehicle bogie or car: their "
                        "frame over these wheels, paired in order)")
    v.add_argument("--flat-wheel", type=int, metavar="N",
                   help="which wheel, counted from 1, carries the flat (default 1)")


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
    (:class:`wheelrail.plan.resources.Limits`; read by :func:`wheelrail.cli.values.limits_from_args`).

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



# ------------------------------------------------------------------------ one case
def add_model_options(p) -> None:
    """Add the options that describe one case (read by :func:`wheelrail.cli.build.model_from_args`), in field units.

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
    """Roughness, discrete irregularities and the run length (read by :func:`wheelrail.cli.build.model_from_args`).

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
    the grid is read by :func:`wheelrail.cli.values.grid_from_args`.  Each subcommand supplies the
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
