"""``wheelrail sweep``: a parameter study over flat type, depth, speed, impact position and
any model field (``--vary SECTION.FIELD=VALUES``, SI)."""

from __future__ import annotations

from ..model.units import MM
from ..errors import ParameterError
from .build import check_study_options, model_from_args, study_model_options
from .options import add_study_options, number
from .overrides import Origin, restate
from .paths import NETCDF, check_output
from .values import grid_from_args, limits_from_args, parse_values, split_assignment, typed_text

__all__ = ["add_parser", "cmd_sweep", "vary_from_args", "flats_from_text"]


def add_parser(sub):
    """Add the ``sweep`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "sweep", help="parameter study over speed, impact position, flat type, depth, length "
                      "and any model field (--vary)",
        description=(
            "Run a parameter study: one simulation for every combination of flat type, depth, "
            "speed, impact position and the values of any model field given with --vary (e.g. "
            "--vary track.pad_stiffness=60e6,120e6,240e6), in parallel over all cores (or on a "
            "Dask cluster), and "
            "print per speed the highest and lowest force over the impact positions and the "
            "first speed with loss of contact. With --out, finished runs are kept next to the "
            "file: an interrupted study run again with the same arguments resumes. Units on "
            "the command line: km/h and mm (--vary: SI); the output file is SI (N, m, m/s)."))
    add_study_options(
        p, speeds_required=True,
        speeds_help="train speeds [km/h]: START:STOP:STEP (STOP included), e.g. 20:200:10, "
                    "or a comma list",
        positions_default="40",
        positions_help="impact positions: a number N (i/N, i = 0 .. N-1, evenly over one "
                       "sleeper bay) or a comma list of fractions of a bay (default 40)",
        depths_help="flat depths [mm]: a value, a comma list or START:STOP:STEP "
                    "(default: the model's, 0.9)",
        workers_help="local worker processes (default: one per core; 1: serial)",
        scheduler_help="run on a Dask distributed cluster, e.g. tcp://HOST:8786")
    p.add_argument("--flat", dest="flats", default="rounded", metavar="TYPES",
                   help="flat types, a comma list of none, new, rounded (default rounded)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--length", dest="length_mm", type=number, metavar="MM",
                   help="true length of the rounded flats [mm] (default: the model's, 100)")
    g.add_argument("--length-ratio", type=number, metavar="R",
                   help="rounded length = R times the length of the new flat of the same depth "
                        "(the paper's Figure 9: 1.76)")
    p.add_argument("--out", metavar="FILE.nc",
                   help="write the study to NetCDF; finished runs are kept next to it while it "
                        "runs, so that an interrupted study resumes")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the --out file when it holds another study or another file "
                        "(without it that is an error; a file holding this same study is read, "
                        "not recomputed)")
    p.add_argument("--vary", action="append", metavar="SECTION.FIELD=VALUES",
                   help="also vary a model field, in SI units (unlike --speeds and --depths): "
                        "VALUES a comma list or START:STOP:STEP (STOP included), e.g. "
                        "--vary track.pad_stiffness=60e6,120e6,240e6 [N/m], with a unit after "
                        "them: --vary 'track.pad_stiffness=60,120,240 MN/m', or --vary "
                        "wheel.preload=80e3:120e3:20e3 [N]; any field of the sections wheel, "
                        "track, contact, run (the field names of a --config file); repeat it to "
                        "vary several fields (each a dimension of the study). The track's "
                        "Green's functions are computed once per track variant")
    p.add_argument("--track-loads", action="store_true",
                   help="also keep per run the loads on the track at the four sleepers around "
                        "the impact bay (x = -L_S, 0, L_S, 2 L_S) and the rail above them and "
                        "at their midspans: the highest and lowest rail-seat (pad) force and "
                        "the highest ballast force [N in --out, kN printed] and the highest "
                        "rail bending moment [N m in --out, kN m printed]; about 2-3 times the "
                        "study's time")
    p.set_defaults(func=cmd_sweep)
    return p


def vary_from_args(texts) -> dict:
    """The ``--vary SECTION.FIELD=VALUES`` options as ``{key: [values]}`` (SI, in order).

    Parameters
    ----------
    texts : list of str or None
        The options as typed; VALUES a comma list or START:STOP:STEP (:func:`parse_values`).

    Raises
    ------
    ParameterError
        An option without ``=``, a key given twice or values that are not numbers (keys and
        values are checked against the model by :func:`wheelrail.studies.sweep`).

    Notes
    -----
    Bare numbers are SI; a unit after the values applies to all of them and is converted to
    the field's SI unit: ``track.pad_stiffness=60,120,240 MN/m``.
    """
    vary = {}
    for text in texts or []:
        key, values = split_assignment(text, "--vary", "SECTION.FIELD=VALUES",
                                       "track.pad_stiffness=60e6,120e6,240e6", vary,
                                       "give all its values in one option")
        values, unit = _split_unit(values)
        vary[key] = parse_values(values, f"--vary {key}")
        if unit:
            vary[key] = _to_field_unit(key, vary[key], unit)
    return vary


def _split_unit(text):
    """``"60,120,240 MN/m"`` as (``"60,120,240"``, ``"MN/m"``); no unit: (text, "")."""
    import re

    text = str(text)
    if re.fullmatch(r"[\s\d.,:eE+\-_]*|.*(?i:inf|nan)\s*", text):
        return text, ""               # numbers only (1e8,2e8; -inf): no unit
    match = re.fullmatch(r"\s*(.*[\d.])\s*([A-Za-z\u00b5][A-Za-z0-9\u00b5/ *^.]*?)\s*", text)
    if not match:
        return text, ""
    return match.group(1), match.group(2)


def _to_field_unit(key, values, unit):
    """``values`` in ``unit`` converted to the SI unit of the field ``key``
    (:func:`wheelrail.model.units.to_si`); ParameterError for a unit of the wrong dimension."""
    from ..model.parameters import field_metadata
    from ..model.units import to_si

    found = field_metadata(key)
    if found is None or "unit" not in found[1]:
        raise ParameterError(f"--vary {key}=... {unit}: {key} is not a field with a unit "
                             f"(one of the sections wheel, track, contact, run)")
    where, md = found
    try:
        return [to_si(f"{v!r} {unit}", md["unit"], where) for v in values]
    except ParameterError as exc:
        raise ParameterError(f"--vary {key}: {exc}", field=where) from None


def flats_from_text(text) -> list:
    """The flat types of ``--flat TYPES`` (a comma list of none, new, rounded).

    Parameters
    ----------
    text : str
        The option's value as typed.

    Raises
    ------
    ParameterError
        An empty list, an unknown type or one given twice.
    """
    flats = [f.strip() for f in str(text).split(",") if f.strip()]
    valid = ("none", "new", "rounded")
    bad = [f for f in flats if f not in valid]
    if not flats or bad:
        what = f"{bad[0]!r} is not a flat type" if bad else "no flat type"
        raise ParameterError(f"--flat {text!r}: {what}; give a comma list of {', '.join(valid)}")
    if len(set(flats)) != len(flats):
        raise ParameterError(f"--flat {text!r}: a flat type is given twice; give each once")
    return flats


def _refuse_what_the_study_sets(args, vary) -> None:
    """A model option for a field that the study sets itself (its speeds, impact positions
    and flat types, and the depths, lengths and --vary fields given) would have no effect:
    an error."""
    sets = {"run.speed": "--speeds", "run.impact_position": "--positions", "flat.kind": "--flat"}
    if args.depths is not None:
        sets["flat.depth"] = "--depths"
    for dest, option in (("length_mm", "--length"), ("length_ratio", "--length-ratio")):
        if getattr(args, dest, None) is not None:
            sets["flat.length"] = option
    sets.update({key: f"--vary {key}" for key in vary})
    for key, origin in (getattr(args, "origins", None) or {}).items():
        if key in sets:
            raise ParameterError(f"{origin.text()}: the study sets {key} itself ({sets[key]}); "
                                 f"it would have no effect")


def cmd_sweep(args) -> int:
    """Run the study of ``args`` and print its envelopes. Returns 0."""
    from ..studies import envelope_table, envelopes, sweep

    check_output(args.out, "--out", NETCDF)
    if args.overwrite and not args.out:
        raise ParameterError("--overwrite lets --out replace a file, and there is none: give "
                             "--out FILE.nc as well")
    grid = grid_from_args(args)
    flats = flats_from_text(args.flats)
    check_study_options(args, flats)
    limits = limits_from_args(args, study=True)
    model = model_from_args(args, **study_model_options(grid, flats))
    vary = vary_from_args(args.vary)
    _refuse_what_the_study_sets(args, vary)
    origins = {}
    if args.length_mm is not None:
        origins["flat.length"] = Origin("--length", typed_text(args.length_mm), MM, "mm")
    try:
        ds = sweep(model, speeds=grid["speeds"], positions=grid["positions"], flats=flats,
                   depths=grid.get("depths"),
                   length=None if args.length_mm is None else args.length_mm * MM,
                   length_ratio=args.length_ratio, vary=vary or None, workers=args.workers,
                   scheduler=args.scheduler, out=args.out, overwrite=args.overwrite,
                   limits=limits, progress=not args.quiet, cache=not args.no_cache,
                   track_loads=args.track_loads)
    except ParameterError as exc:
        raise restate(exc, origins) from None
    n = ds.sizes
    varied = "".join(f" x {n[k]} {k} value(s)" for k in ds["max_force"].dims[4:])
    print(f"wheelrail sweep: {n['flat']} flat type(s) x {n['depth']} depth(s) x {n['speed']} "
          f"speed(s) x {n['position']} impact position(s){varied} = {ds.attrs['n_runs']} runs")
    print(envelope_table(envelopes(ds)))
    if args.out:
        print(f"study written to {args.out}")
    return 0
