"""``wheelrail run``: one simulation, printed as a summary or JSON, optionally saved and drawn."""

from __future__ import annotations

import json
import math

from .format import format_summary, progress_printer
from .build import model_from_args
from .options import (HelpFormatter, add_json_option, add_limit_options, add_model_options,
                      add_no_cache_option)
from .paths import FIGURE, NETCDF, check_outputs
from .values import limits_from_args

__all__ = ["add_parser", "cmd_run", "track_loads_from_args"]


def _positions(text: str, option: str):
    """The comma-separated positions [m] of ``option``."""
    from ..errors import ParameterError

    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        values = ()
    if not values or not all(math.isfinite(v) for v in values):
        raise ParameterError(f"{option} {text}: positions in m separated by commas, "
                             f"e.g. {option} 0,0.65")
    return values


def track_loads_from_args(args, model):
    """The TrackLoads of ``--track-loads``, ``--sleepers`` and ``--rail-points`` (False:
    none), their points checked against ``model``.

    Parameters
    ----------
    args : argparse.Namespace
    model : wheelrail.model.parameters.Model
    """
    if not args.track_loads and args.sleepers is None and args.rail_points is None:
        return False
    from ..track.loads import TrackLoads

    spec = TrackLoads(
        sleepers=None if args.sleepers is None else _positions(args.sleepers, "--sleepers"),
        rail_points=None if args.rail_points is None else _positions(args.rail_points,
                                                                      "--rail-points"))
    spec.resolve(model)
    return spec


def add_parser(sub):
    """Add the ``run`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "run", help="one simulation (default: the paper's Figure 7(a) case)",
        description=(
            "Run one simulation of the fast wheel/rail model. With no options: rounded flat "
            "0.9 mm deep and 100 mm long, 50 km/h, impact position 0.2 (the paper's Figure 7a). "
            "Units on the command line: speed in km/h, depth and length in mm, time step in s; "
            "the config file and all outputs are SI (N, m, s)."),
        formatter_class=HelpFormatter)
    add_model_options(p)
    p.add_argument("--out", metavar="FILE.nc", help="write the result Dataset to NetCDF")
    p.add_argument("--plot", metavar="FILE.png",
                   help="figure of wheel and rail displacement and contact force over x "
                        "(PNG, PDF or SVG by extension)")
    p.add_argument("--spectrum", metavar="FILE.png",
                   help="figure of the contact force spectrum after the run-in: narrow-band PSD "
                        "[N^2/Hz] and one-third-octave band levels [dB re 1 N] (PNG, PDF or SVG "
                        "by extension)")
    p.add_argument("--springs", action="store_true",
                   help="also store the force in each contact spring in the --out file (an error "
                        "without --out)")
    p.add_argument("--track-loads", action="store_true",
                   help="also compute the loads on the track: pad (rail-seat) and ballast "
                        "forces and displacement of the four sleepers nearest the impact, rail "
                        "bending moment and shear force above them and at the midspans "
                        "between; the summary gives their peaks [kN, kN m] with the static "
                        "values of the same points and the dynamic factor (peak / static)")
    p.add_argument("--sleepers", metavar="X,...",
                   help="sleeper positions for --track-loads [m], x = 0 at a sleeper, whole "
                        "multiples of the sleeper spacing (default: the four nearest the "
                        "impact); implies --track-loads")
    p.add_argument("--rail-points", metavar="X,...",
                   help="rail sections for the bending moment and shear force of "
                        "--track-loads [m] (default: above the sleepers and at the midspans "
                        "between them); implies --track-loads")
    p.add_argument("--overwrite", action="store_true",
                   help="let --out, --plot and --spectrum replace files that exist (without it "
                        "an existing file is an error, before any work)")
    add_json_option(p, "the summary")
    add_no_cache_option(p)
    add_limit_options(p)
    p.add_argument("--solver", choices=["fast", "direct"], default="fast",
                   help="fast: the Green's-function model; direct: the verification solver "
                        "(direct time integration of the finite-element track)")
    p.set_defaults(func=cmd_run)
    return p


def cmd_run(args) -> int:
    """Run the case of ``args``; write and draw what was asked; print the summary. Returns 0."""
    from ..errors import ParameterError
    from ..results.dataset import summary
    from ..solvers.fast import simulate

    check_outputs((args.out, "--out", NETCDF), (args.plot, "--plot", FIGURE),
                  (args.spectrum, "--spectrum", FIGURE), overwrite=args.overwrite)
    if args.overwrite and not (args.out or args.plot or args.spectrum):
        raise ParameterError("--overwrite lets --out, --plot or --spectrum replace a file, and "
                             "none is given")
    if args.springs and not args.out:
        raise ParameterError("--springs stores the force of every contact spring in the result "
                             "file, and there is none: give --out FILE.nc as well")
    limits = limits_from_args(args)
    model = model_from_args(args)
    loads = track_loads_from_args(args, model)
    if args.out:                  # the NetCDF write's buffers, while the result is in memory
        from ..plan.resources import check_resources

        check_resources(model, limits, solver=args.solver, spring_forces=args.springs,
                        netcdf=True)
    if args.solver == "direct":
        from ..solvers.direct import simulate_direct

        ds = simulate_direct(model, spring_forces=args.springs, limits=limits,
                             progress=progress_printer("time stepping"), track_loads=loads)
    else:
        ds = simulate(model, spring_forces=args.springs, cache=not args.no_cache, limits=limits,
                      progress=progress_printer("Green's functions"), track_loads=loads)
    s = summary(ds)
    if args.out:
        ds.wheelrail.to_netcdf(args.out)
    if args.plot:
        ds.wheelrail.plot(args.plot)
    if args.spectrum:
        from ..results.plotting import plot_force_spectrum
        from ..results.spectra import force_spectrum

        plot_force_spectrum(force_spectrum(ds), args.spectrum)
    if args.json:
        print(json.dumps(s))
    else:
        print(format_summary(model, s, solver=args.solver, out=args.out, plot=args.plot,
                             spectrum=args.spectrum))
    return 0
