"""``wheelrail figure``: draw one of the paper's figures (:func:`wheelrail.figures.make_figure`)."""

from __future__ import annotations

import json
import math
import sys

from ..errors import ParameterError
from ..model.units import KN
from .build import model_from_args
from .format import format_findings, format_limit_depths
from .options import add_impact_position_option, add_json_option, add_study_options, number
from .overrides import overrides_from_args
from .paths import FIGURE, NETCDF, check_input, check_outputs
from .values import grid_from_args, limits_from_args, parse_values, split_assignment

__all__ = ["FIGURE_NAMES", "QUANTITIES", "add_parser", "cmd_figure", "select_from_args"]

#: the option of each keyword of :func:`wheelrail.figures.make_figure` that the command passes
_OPTION = {"study": "--from", "save": "--save", "workers": "--workers",
           "scheduler": "--scheduler", "impact_position": "--impact-position",
           "frequencies": "--frequencies", "limits": "--max-memory/--max-time",
           "overwrite": "--overwrite", "limit": "--limit",
           "speeds": "--speeds", "positions": "--positions", "depths": "--depths",
           "quantity": "--quantity", "sleepers": "--sleepers", "select": "--select"}

#: the figures of ``wheelrail figure`` (wheelrail.figures.FigureName; not imported for --help)
FIGURE_NAMES = ["greens", "receptance", "fig6", "fig7", "fig8", "fig9", "map", "track-loads",
                "contact-models"]

#: what ``figure fig6 --quantity`` draws (wheelrail.figures.FIG6_QUANTITIES)
QUANTITIES = ["contact_force", "pad_force", "ballast_force", "bending_moment"]


def add_parser(sub):
    """Add the ``figure`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "figure", help="draw a figure of the paper (greens, receptance, fig6 .. fig9), a "
                       "speed-by-depth map of a study (map) or the loads on the sleepers of a "
                       "run (track-loads)",
        description=(
            "Draw a figure of the paper: greens (Fig. 4), receptance, fig6 (force over speed), "
            "fig7 (displacements and force over x), fig8 (force in the contact springs), fig9 "
            "(force over depth), map (highest force over speed and depth of a finished study, "
            "--from, with the contour of --limit), track-loads (pad and ballast forces of the "
            "sleepers around the impact over x, one run), contact-models (fig6 for each contact "
            "model: winkler with both mappings, hertz, hertz-profile, halfspace). fig6, fig9 and "
            "contact-models run their study unless "
            "--from gives a finished one; the grid options make smaller versions. Units: km/h, "
            "mm, kN, kN m."))
    p.add_argument("name", choices=FIGURE_NAMES, help="which figure")
    p.add_argument("--out", required=True, metavar="FILE", help="output file, PNG, PDF or SVG by extension")
    add_study_options(
        p,
        speeds_help="speeds [km/h], START:STOP:STEP or a comma list (greens: 50,100,150; "
                    "fig6: 20:200:10; fig7, fig8: 50,150; fig9: 100; track-loads: one speed, "
                    "50)",
        positions_help="fig6, fig9: impact positions, a number or fractions of a bay (default 40)",
        depths_help="fig9: flat depths [mm] (default 0.2:2.0:0.1)",
        workers_help="fig6, fig9: local worker processes (default: one per core)",
        scheduler_help="fig6, fig9: Dask scheduler address")
    p.add_argument("--from", dest="study", metavar="FILE.nc",
                   help="fig6, fig9, map: draw this finished study (wheelrail sweep --out, or "
                        "--save); map needs it")
    p.add_argument("--limit", type=number, metavar="KN",
                   help="map: draw and label the contour line of this contact force [kN], e.g. 250")
    p.add_argument("--select", action="append", metavar="SECTION.FIELD=VALUE",
                   help="fig6, fig9, map with --from a study of wheelrail sweep --vary: draw "
                        "the variant of this value of a varied field, in SI as in --vary, e.g. "
                        "--select track.pad_stiffness=200e6 [N/m]; repeat it for each varied "
                        "field. Without it fig6 overlays the variants (one line each, "
                        "labelled); fig9 and map need it")
    p.add_argument("--save", metavar="FILE.nc",
                   help="fig6, fig9: write the study to NetCDF (an interrupted study resumes)")
    p.add_argument("--overwrite", action="store_true",
                   help="fig6, fig9: let --save replace a file that holds another study or "
                        "another file (without it that is an error)")
    add_impact_position_option(p, "fig7, fig8, track-loads: fraction of a bay at which phi = 0 "
                                  "(default 0.2)")
    p.add_argument("--quantity", choices=QUANTITIES,
                   help="fig6: what is drawn over speed for every impact position: "
                        "contact_force (default; maximum and minimum [kN]), pad_force (highest "
                        "and lowest rail-seat force over the four sleepers around the impact "
                        "bay [kN]), ballast_force (highest ballast force there [kN]) or "
                        "bending_moment (highest rail bending moment above them and at their "
                        "midspans [kN m]), each with its static value dashed; the last three "
                        "run the study with track loads (--from: a study of wheelrail sweep "
                        "--track-loads)")
    p.add_argument("--sleepers", metavar="M",
                   help="track-loads: sleeper positions [m], a comma list of whole multiples "
                        "of the sleeper spacing (0.65 m by default; x = 0 at the sleeper that "
                        "starts the impact bay); default the four nearest the impact, "
                        "-0.65,0,0.65,1.3")
    p.add_argument("--frequencies", type=int, metavar="N",
                   help="receptance: number of frequencies from 20 Hz to 3 kHz (default 400)")
    add_json_option(p, "the findings (map --limit: the limit depth per speed)")
    p.set_defaults(func=cmd_figure)
    return p


def _refuse_what_the_figure_sets(args) -> None:
    """A model option for a field that the figure sets itself (its speeds, flats, contact
    models: :data:`wheelrail.figures.FIGURE_SETS`) would have no effect: an error."""
    from ..figures import FIGURE_SETS, FigureName

    sets = FIGURE_SETS[FigureName(args.name)]
    for key, origin in (getattr(args, "origins", None) or {}).items():
        if key in sets and origin.option != "--impact-position":
            raise ParameterError(f"{origin.text()}: figure {args.name} sets {key} itself "
                                 f"({sets[key]}); it would have no effect")


def _mapping_left_open(args) -> bool:
    """Whether nothing the user gave chooses the flat's mapping or a contact model on the true
    wheel (which takes no mapping): then a paper figure runs the paper's mapping, the one
    setting in which its model differs from the default (:meth:`Model.paper`)."""
    from ..contact.registry import CONTACT_LAWS, contact_law
    from ..model.flats import FlatMapping
    from ..model.parameters import Contact, read_config

    if getattr(args, "preset", None) is not None:
        return False
    over = overrides_from_args(args)[0]
    config = read_config(args.config) if getattr(args, "config", None) else {}
    if "preset" in config or "mapping" in config.get("flat", {}) or "flat.mapping" in over:
        return False
    model = over.get("contact.model", config.get("contact", {}).get(
        "model", Contact.__dataclass_fields__["model"].default))
    if model not in {m.value for m in CONTACT_LAWS}:
        return False              # no contact model: the model's own check says so
    return FlatMapping.PAPER in contact_law(model).mappings


def cmd_figure(args) -> int:
    """Draw the figure of ``args``, write it and print its findings. Returns 0."""
    check_outputs((args.out, "--out", FIGURE), (args.save, "--save", NETCDF))
    check_input(args.study, "--from")
    if args.overwrite and not args.save:
        raise ParameterError("--overwrite lets --save replace a file, and there is none: give "
                             "--save FILE.nc as well")
    grid = grid_from_args(args)
    if args.study and grid:
        given = ", ".join(f"--{k}" for k in grid)
        raise ParameterError(f"--from {args.study} draws a finished study, whose grid is its own: "
                             f"{given} would have no effect; give --from or the grid options")
    if args.name == "map" and not args.study:
        raise ParameterError("figure map draws a finished study: give --from FILE.nc (wheelrail "
                             "sweep --out over at least 2 speeds and 2 depths)")
    limit = None
    if args.limit is not None:
        limit = float(args.limit) * KN
        if not (math.isfinite(limit) and args.limit > 0):     # in N too (1e308 kN is inf N)
            raise ParameterError(f"--limit {getattr(args.limit, 'text', args.limit)}: outside "
                                 f"the valid range (0, {sys.float_info.max / KN:.4g}] kN")
    select = select_from_args(args.select)
    limits = limits_from_args(args, study=True)
    from ..figures import PAPER_FIGURES, figure_options, make_figure

    sleepers = None
    if args.sleepers is not None:
        sleepers = parse_values(args.sleepers, "--sleepers")
    opts = dict(study=args.study, save=args.save, workers=args.workers,
                scheduler=args.scheduler, impact_position=args.impact_position,
                frequencies=args.frequencies, limits=limits, overwrite=args.overwrite or None,
                limit=limit, quantity=args.quantity, sleepers=sleepers, select=select)
    opts.update(grid)
    takes = figure_options(args.name)
    unused = [_OPTION[k] for k, v in opts.items() if v is not None and k not in takes]
    if unused:
        usable = sorted(_OPTION[k] for k in takes if k in _OPTION)
        raise ParameterError(f"figure {args.name} does not take {', '.join(unused)} (it would "
                             f"have no effect); its options besides the model's: "
                             f"{', '.join(usable) or 'none'}")
    paper_note = None
    if "model" in takes:
        model = model_from_args(args)
        if args.name in PAPER_FIGURES and not args.study and _mapping_left_open(args):
            model = model.replace(mapping="paper")
            paper_note = (f"wheelrail: note: figure {args.name} reproduces the paper: it ran "
                          f"the paper's mapping of the flat (--preset paper); --preset default "
                          f"draws it with the default model")
        opts["model"] = model
        _refuse_what_the_figure_sets(args)
    elif args.config or overrides_from_args(args)[0]:
        raise ParameterError(f"figure {args.name} draws a finished study, whose model is its "
                             f"own: the model options (--config, --set, --dt, ...) would have "
                             f"no effect")
    if args.no_cache:
        opts["cache"] = False
    if args.quiet:
        opts["progress"] = False
    try:
        drawn = make_figure(args.name, args.out, **opts)
    except ParameterError as exc:
        if getattr(exc, "field", None) == "TrackLoads.sleepers":
            raise ParameterError(f"--sleepers {args.sleepers}: {exc}") from None
        raise
    findings = drawn.findings
    import matplotlib.pyplot as plt

    plt.close(drawn.figure)
    if paper_note:                    # after the work: an error before it stays one line
        print(paper_note, file=sys.stderr)
    if args.json:
        print(json.dumps(dict(figure=args.name, out=str(args.out), findings=findings or {})))
        return 0
    print(f"wheelrail figure {args.name} written to {args.out}")
    if findings and args.name == "map":
        print(format_limit_depths(findings))
    elif findings:
        print("\n".join(format_findings(findings)))
    return 0


def select_from_args(texts) -> dict | None:
    """The ``--select SECTION.FIELD=VALUE`` options as ``{key: value}`` (SI), or None.

    Parameters
    ----------
    texts : list of str or None
        The options as typed.

    Raises
    ------
    ParameterError
        An option without ``=``, a key given twice or a value that is not one finite number
        (keys and values are checked against the study by
        :func:`wheelrail.studies.select_variant`).
    """
    if not texts:
        return None
    select = {}
    for text in texts:
        key, value = split_assignment(text, "--select", "SECTION.FIELD=VALUE",
                                      "track.pad_stiffness=200e6", select,
                                      "a figure draws one value of each varied field")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        plain = value.strip().isascii() and "_" not in value
        if not (plain and math.isfinite(v)) or "," in value or ":" in value:
            raise ParameterError(f"--select {key}={value.strip()}: not one finite number "
                                 f"(SI, as in --vary), e.g. --select {key}=200e6")
        select[key] = v
    return select
