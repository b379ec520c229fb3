"""``wheelrail figure``: draw one of the paper's figures (:func:`wheelrail.figures.make_figure`)."""

from __future__ import annotations

from .format import format_findings
from .options import add_impact_position_option, add_study_options, grid_from_args, model_from_args

__all__ = ["FIGURE_NAMES", "add_parser", "cmd_figure"]

#: the figures of ``wheelrail figure`` (wheelrail.figures.FigureName; not imported for --help)
FIGURE_NAMES = ["greens", "receptance", "fig6", "fig7", "fig8", "fig9"]


def add_parser(sub):
    """Add the ``figure`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "figure", help="draw a figure of the paper (greens, receptance, fig6 .. fig9)",
        description=(
            "Draw a figure of the paper: greens (Fig. 4), receptance, fig6 (force over speed), "
            "fig7 (displacements and force over x), fig8 (force in the contact springs), fig9 "
            "(force over depth). fig6 and fig9 run their study unless --from gives a finished "
            "one; the grid options make smaller versions. Units: km/h, mm."))
    p.add_argument("name", choices=FIGURE_NAMES, help="which figure")
    p.add_argument("--out", required=True, metavar="FILE", help="output file, PNG, PDF or SVG by extension")
    add_study_options(
        p,
        speeds_help="speeds [km/h], START:STOP:STEP or a comma list (greens: 50,100,150; "
                    "fig6: 20:200:10; fig7, fig8: 50,150; fig9: 100)",
        positions_help="fig6, fig9: impact positions, a number or fractions of a bay (default 40)",
        depths_help="fig9: flat depths [mm] (default 0.2:2.0:0.1)",
        workers_help="fig6, fig9: local worker processes (default: one per core)",
        scheduler_help="fig6, fig9: Dask scheduler address")
    p.add_argument("--from", dest="study", metavar="FILE.nc",
                   help="fig6, fig9: draw this finished study (wheelrail sweep --out, or --save)")
    p.add_argument("--save", metavar="FILE.nc",
                   help="fig6, fig9: write the study to NetCDF (an interrupted study resumes)")
    add_impact_position_option(p, "fig7, fig8: fraction of a bay at which phi = 0 (default 0.2)")
    p.add_argument("--frequencies", type=int, metavar="N",
                   help="receptance: number of frequencies from 20 Hz to 3 kHz (default 400)")
    p.set_defaults(func=cmd_figure)
    return p


def cmd_figure(args) -> int:
    """Draw the figure of ``args``, write it and print its findings. Returns 0."""
    from ..figures import make_figure

    opts = dict(model=model_from_args(args), study=args.study, save=args.save,
                workers=args.workers, scheduler=args.scheduler,
                impact_position=args.impact_position, frequencies=args.frequencies)
    opts.update(grid_from_args(args))
    if args.no_cache:
        opts["cache"] = False
    if args.quiet:
        opts["progress"] = False
    fig = make_figure(args.name, args.out, **opts)
    findings = getattr(fig, "findings", None)
    import matplotlib.pyplot as plt

    plt.close(fig)
    print(f"wheelrail figure {args.name} written to {args.out}")
    if findings:
        print("\n".join(format_findings(findings)))
    return 0
