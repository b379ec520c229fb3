"""Options shared by the subcommands, the parsing of value lists, and the Model they describe.

Every option that more than one subcommand takes is declared here, once:

* :func:`add_model_options`: one case (``run``, ``verify``), in field units (km/h, mm), with
  :func:`add_irregularity_options` (SI, m and rad);
* :func:`add_study_options`: the study grid and how it runs (``sweep``, ``figure``);
* :func:`add_impact_position_option`, :func:`add_json_option`, :func:`add_no_cache_option`.

:func:`model_from_args` turns the parsed options into a :class:`~wheelrail.parameters.Model`
(field units to SI), :func:`grid_from_args` the grid options into SI lists.  Heavy modules are
imported inside the functions, so that ``--help`` stays fast.
"""

from __future__ import annotations

from ..errors import ParameterError
from ..units import KMH, MM

__all__ = [
    "add_model_options",
    "add_irregularity_options",
    "add_study_options",
    "add_impact_position_option",
    "add_json_option",
    "add_no_cache_option",
    "parse_values",
    "parse_positions",
    "grid_from_args",
    "model_from_args",
]


# ------------------------------------------------------------------------ single options
def _add_config_option(p, help) -> None:
    p.add_argument("--config", metavar="FILE.toml", help=help)


def _add_dt_option(p) -> None:
    p.add_argument("--dt", type=float, metavar="S", help="time step [s]")


def add_impact_position_option(p, help: str) -> None:
    """``--impact-position``: the case's fraction of a sleeper bay at which phi = 0.

    Parameters
    ----------
    p : argparse.ArgumentParser
    help : str
        The option's help text (it differs between a single run and a study).
    """
    p.add_argument("--impact-position", type=float, metavar="FRACTION", help=help)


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


# ------------------------------------------------------------------------ one case
def add_model_options(p) -> None:
    """Add the options that describe one case (read by :func:`model_from_args`), in field units.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    _add_config_option(p, "model in TOML (sections wheel, track, contact, flat, run; SI units); "
                          "options given here override it")
    p.add_argument("--speed", type=float, metavar="KMH", help="train speed [km/h] (default 50)")
    p.add_argument("--flat", choices=["none", "new", "rounded"], help="wheel flat type (default rounded)")
    p.add_argument("--depth", type=float, metavar="MM", help="flat depth [mm] (default 0.9)")
    p.add_argument("--length", type=float, metavar="MM",
                   help="true length of a rounded flat [mm] (default 100)")
    add_impact_position_option(
        p, "fraction of a sleeper bay, measured from a sleeper, at which the wheel centre stands "
           "when phi = 0, i.e. when the flat's centre is at the bottom (default 0.2)")
    _add_dt_option(p)
    p.add_argument("--half-window", type=float, metavar="MM",
                   help="half-length a' of the contact window [mm] (default 25); it must hold "
                        "the whole flat on the reduced wheel R/2 and the contact patch")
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
    g.add_argument("--seed", type=int, metavar="N",
                   help="seed of the spectrum realisations on the command line: the k-th "
                        "spectrum:NAME source (rail first, then wheel; k = 0, 1, ...) uses seed "
                        "N + k (default 0)")
    g.add_argument("--distance", type=float, metavar="M",
                   help="length of track [m] the wheel centre runs over, run-in included (sets "
                        "the run-out to DISTANCE minus the run-in); a round wheel has no limit of "
                        "one revolution")
    g.add_argument("--run-in", type=float, metavar="M",
                   help="run-in [m] before the impact position (default 2); with flats no impact "
                        "may fall into it (at most 2 pi R - 0.5 m for one flat)")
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

    Declares ``--config``, ``--dt``, ``--speeds``, ``--positions``, ``--depths``,
    ``--workers``, ``--scheduler``, ``--no-cache`` and ``--quiet``; the grid is read by
    :func:`grid_from_args`.  Each subcommand supplies the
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
    p.add_argument("--speeds", required=speeds_required, metavar="KMH", help=speeds_help)
    p.add_argument("--positions", default=positions_default, metavar="N|LIST", help=positions_help)
    p.add_argument("--depths", metavar="MM", help=depths_help)
    p.add_argument("--workers", type=int, metavar="N", help=workers_help)
    p.add_argument("--scheduler", metavar="ADDRESS", help=scheduler_help)
    add_no_cache_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def parse_values(text, what) -> list:
    """Numbers [field units] from ``START:STOP:STEP`` (inclusive) or a comma list.

    Parameters
    ----------
    text : str
    what : str
        The option's name, for the error message.

    Raises
    ------
    ValueError
        Not a range with STEP > 0 and STOP >= START, nor a list of numbers.
    """
    text = str(text).strip()
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if not (step > 0 and stop >= start):
                raise ValueError
            n = int((stop - start) / step + 1e-9) + 1
            values = [round(start + i * step, 10) for i in range(n)]
        else:
            values = [float(x) for x in text.split(",") if x.strip()]
        if not values:
            raise ValueError
    except ValueError:
        raise ParameterError(f"{what} {text!r}: give START:STOP:STEP (STEP > 0, STOP included) or a "
                             f"comma list of numbers") from None
    return values


def parse_positions(text):
    """An impact-position count N (int) or a list of fractions of a bay (``--positions``).

    Parameters
    ----------
    text : str
        The option's value as typed: ``N`` or a value list (:func:`parse_values`).
    """
    text = str(text).strip()
    if text.isdigit():
        return int(text)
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
    grid = {}
    if args.speeds is not None:
        grid["speeds"] = [v * KMH for v in parse_values(args.speeds, "--speeds")]
    if args.positions is not None:
        grid["positions"] = parse_positions(args.positions)
    if args.depths is not None:
        grid["depths"] = [d * MM for d in parse_values(args.depths, "--depths")]
    return grid


# ------------------------------------------------------------------------ the Model
def model_from_args(args):
    """The Model that the common options describe (config file, then overrides).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (speed in km/h, lengths in mm are converted to SI here).

    Returns
    -------
    wheelrail.parameters.Model
    """
    from ..parameters import Model

    model = Model.from_toml(args.config) if getattr(args, "config", None) else Model()
    over = {}
    if getattr(args, "speed", None) is not None:
        over["speed"] = args.speed * KMH
    if getattr(args, "flat", None) is not None:
        over["kind"] = args.flat
    if getattr(args, "depth", None) is not None:
        over["depth"] = args.depth * MM
    if getattr(args, "length", None) is not None:
        over["length"] = args.length * MM
    if getattr(args, "impact_position", None) is not None:
        over["impact_position"] = args.impact_position
    if getattr(args, "dt", None) is not None:
        over["time_step"] = args.dt
    if getattr(args, "half_window", None) is not None:
        over["half_window"] = args.half_window * MM
    if getattr(args, "run_in", None) is not None:
        over["run_in"] = args.run_in
    model = model.replace(**over) if over else model
    return _irregularities_from_args(model, args)


def _irregularities_from_args(model, args):
    """``model`` with the roughness, irregularity and run-length options of ``args`` applied."""
    from ..irregularities import (Irregularities, OutOfRoundness, SpectrumRoughness,
                                  defect_from_text, extra_flat_from_text, harmonic_from_text,
                                  joint_from_text, source_from_text)

    irr = model.irregularities
    seed = getattr(args, "seed", None) or 0
    k = 0
    kw = {}
    for name in ("rail_roughness", "wheel_roughness"):
        items = list(getattr(irr, name))
        for text in getattr(args, name, None) or []:
            src = source_from_text(text, seed=seed + k)
            k += isinstance(src, SpectrumRoughness)
            items.append(src)
        kw[name] = tuple(items)
    kw["rail_joints"] = irr.rail_joints + tuple(
        joint_from_text(t) for t in getattr(args, "rail_joint", None) or [])
    kw["rail_defects"] = irr.rail_defects + tuple(
        defect_from_text(t) for t in getattr(args, "rail_defect", None) or [])
    kw["extra_flats"] = irr.extra_flats + tuple(
        extra_flat_from_text(t, default=model.flat) for t in getattr(args, "extra_flat", None) or [])
    oor = irr.out_of_roundness
    texts = getattr(args, "out_of_roundness", None) or []
    if texts:
        harmonics = list(oor.harmonics) if oor is not None else []
        path = oor.path if oor is not None else ""
        for t in texts:
            if t.strip().lower().endswith(".csv"):
                if path:
                    raise ParameterError(f"--out-of-roundness {t!r}: only one out-of-roundness file "
                                     f"can be given (already {path!r})")
                path = t.strip()
            else:
                harmonics.append(harmonic_from_text(t))
        oor = OutOfRoundness(harmonics=tuple(harmonics), path=path)
    kw["out_of_roundness"] = oor
    over = {}
    new = Irregularities(**kw)
    if new != irr:
        over["irregularities"] = new
    if getattr(args, "distance", None) is not None:
        run_out = args.distance - model.run.run_in
        if not run_out > 0:
            raise ParameterError(f"--distance {args.distance!r} m must exceed the run-in "
                             f"Run.run_in = {model.run.run_in!r} m; valid range "
                             f"({model.run.run_in:g}, {model.run.run_in + 100:g}] m")
        over["run_out"] = run_out
    return model.replace(**over) if over else model
