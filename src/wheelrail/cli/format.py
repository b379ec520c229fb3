"""Output for a person: the run summary, the verification table, the figure findings, progress.

Plain functions from numbers to text; the JSON outputs are the dictionaries themselves.
Lengths are shown in mm, speeds in km/h, forces in kN, as on the command line.
"""

from __future__ import annotations

from ..model.units import KMH, MM

__all__ = ["format_summary", "model_text", "format_verify", "format_findings",
           "format_limit_depths", "progress_printer"]


def format_summary(model, s, *, solver="fast", out=None, plot=None, spectrum=None) -> str:
    """The summary of one run, as ``wheelrail run`` prints it.

    Parameters
    ----------
    model : wheelrail.model.parameters.Model
        The case that was run.
    s : dict
        :func:`wheelrail.results.dataset.summary` of its result.
    solver : {"fast", "direct"}
    out, plot, spectrum : str, optional
        Files written (NetCDF result, figure, force spectrum figure), listed when given.
    """
    fl = model.flat
    if fl.kind.value == "none":
        flat = "round wheel"
    elif fl.kind.value == "new":
        flat = f"new flat {fl.depth / MM:g} mm deep"
    else:
        flat = f"rounded flat {fl.depth / MM:g} mm deep, {fl.length / MM:g} mm long"
    lines = [
        f"wheelrail: {flat}, {model.run.speed / KMH:g} km/h, impact position "
        f"{model.run.impact_position:g} L_S",
        f"  static force      {s['static_force_kN']:8.1f} kN",
        f"  maximum force     {s['max_force_kN']:8.1f} kN  at x = {s['x_max_force_m']:.3f} m",
        f"  minimum force     {s['min_force_kN']:8.1f} kN  "
        f"({'loss of contact' if s['loss_of_contact'] else 'contact kept'})",
        (f"  Green's functions {s['greens_time_s']:8.2f} s,  time stepping {s['wall_time_s']:.3f} s"
         if solver == "fast" else
         f"  direct time integration {s['wall_time_s']:.3f} s"),
    ]
    lines.insert(1, "  model             " + model_text(s))
    wheels = s.get("wheels") or []
    if len(wheels) > 1:
        v = model.vehicle
        above = ("a bogie frame" if v.frame.value == "bogie"
                 else "the suspension tops held (preload)")
        lines[0] += f", wheel {v.flat_wheel} of {len(wheels)}"
        lines.insert(2, f"  vehicle           {len(wheels)} wheels, {above}; the figures below "
                        f"are wheel {v.flat_wheel}'s (x: its position)")
        at = len(lines) - 1
        rows = ["  per wheel          offset     maximum    minimum"]
        for k, w in enumerate(wheels, start=1):
            mark = " (flat)" if k == v.flat_wheel else ""
            rows.append(f"    wheel {k:<2d}{mark:8s}{w['offset_m']:8.2f} m {w['max_force_kN']:8.1f} kN "
                        f"{w['min_force_kN']:7.1f} kN  "
                        f"{'loss of contact' if w['loss_of_contact'] else 'contact kept'}")
        lines[at:at] = rows
    reach = s.get("reach_note")
    if reach:
        lines.insert(2, f"  note: {reach}")
    if "peak_pressure_note" in s:
        lines.insert(2, f"    peak pressure {s['peak_pressure_note']}")
    if "max_pad_force_kN" in s:
        lines += [
            "  loads on the track (peak over the chosen points, every wheel's load; static: "
            f"the vehicle at rest, wheel {model.vehicle.flat_wheel} above the point)"
            if len(wheels) > 1 else
            "  loads on the track (peak over the chosen points; static: the wheel at rest "
            "above the point)",
            f"    pad force       {s['max_pad_force_kN']:8.1f} kN    static "
            f"{s['static_pad_force_kN']:7.1f} kN    dynamic factor {s['pad_force_factor']:.2f}"
            f"    minimum {s['min_pad_force_kN']:.1f} kN",
            f"    ballast force   {s['max_ballast_force_kN']:8.1f} kN    static "
            f"{s['static_ballast_force_kN']:7.1f} kN    dynamic factor "
            f"{s['ballast_force_factor']:.2f}",
            f"    bending moment  {s['max_bending_moment_kNm']:8.1f} kN m  static "
            f"{s['static_bending_moment_kNm']:7.1f} kN m  dynamic factor "
            f"{s['bending_moment_factor']:.2f}",
        ]
    lines += [f"  note: {note}" for note in s.get("notes", ())]
    if out:
        lines.append(f"  result written to {out}")
    if plot:
        lines.append(f"  figure written to {plot}")
    if spectrum:
        lines.append(f"  force spectrum written to {spectrum}")
    return "\n".join(lines)


def model_text(s) -> str:
    """The contact model and the flat's mapping of a run summary, for a person: e.g.
    ``winkler bedding, time-preserving mapping of the flat (default; the paper's: --preset
    paper)``.

    Parameters
    ----------
    s : dict
        :func:`wheelrail.results.dataset.summary` of a result.
    """
    from ..contact.registry import contact_law
    from ..model.parameters import Contact

    model = s.get("contact_model", Contact.__dataclass_fields__["model"].default)
    text = contact_law(model).summary_text(s.get("flat_mapping", "time-preserving"))
    if "max_peak_pressure_MPa" in s:
        text += (f"; peak pressure {s['max_peak_pressure_MPa']:.0f} MPa, largest contact "
                 f"area {s['max_contact_area_mm2']:.0f} mm2")
    return text


def format_verify(r) -> str:
    """The comparison table of ``wheelrail verify``.

    Parameters
    ----------
    r : dict
        :func:`wheelrail.solvers.verification.verify` of the case.
    """
    lines = [
        f"wheelrail verify: {'round wheel' if r['flat'] == 'none' else r['flat'] + ' flat'}, "
        f"{r['speed_kmh']:g} km/h, impact position "
        f"{r['impact_position']:g} L_S",
        f"  {'':22s} {'fast':>10s} {'direct':>10s} {'fast-direct':>12s}",
        f"  {'maximum force [kN]':22s} {r['max_force_fast_kN']:10.2f} {r['max_force_direct_kN']:10.2f} "
        f"{r['max_force_diff_kN']:+12.3f}  ({r['max_force_diff_pct']:+.3f} %)",
        f"  {'minimum force [kN]':22s} {r['min_force_fast_kN']:10.2f} {r['min_force_direct_kN']:10.2f} "
        f"{r['min_force_diff_kN']:+12.3f}  ({r['min_force_diff_pct']:+.3f} % of fast peak)",
        f"  {'time of peak [s]':22s} {r['t_max_fast_s']:10.5f} {r['t_max_direct_s']:10.5f}",
        f"  {'x of peak [m]':22s} {r['x_max_fast_m']:10.4f} {r['x_max_direct_m']:10.4f}",
        f"  {'time stepping [s]':22s} {r['wall_time_fast_s']:10.3f} {r['wall_time_direct_s']:10.3f}",
        f"  RMS force difference over x = {r['window_start_m']:.3f} .. {r['window_end_m']:.3f} m: "
        f"{r['rms_diff_kN']:.3f} kN ({r['rms_diff_pct']:.3f} % of fast peak)",
    ]
    for w in r.get("per_wheel", ()):      # several wheels: the table is the worst one's
        lines.append(f"  wheel {w['wheel']} ({w['wheel_offset']:+g} m): maximum force "
                     f"{w['max_force_diff_pct']:+.3f} %, RMS {w['rms_diff_pct']:.3f} % of its "
                     f"fast peak" + ("  (the table's)" if w['wheel'] == r['worst_wheel'] else ""))
    return "\n".join(lines)


#: keys of figure findings that are the plotted curves themselves, not printed
_CURVES = ("max_force_kN", "spread_kN", "spread_kNm", "speeds_kmh", "depths_mm")


def format_findings(findings, indent="  ") -> list:
    """Lines for the findings of a figure (nested dicts indent; curves are left out).

    Parameters
    ----------
    findings : dict
        ``FigureResult.findings`` of :mod:`wheelrail.figures`.
    indent : str

    Returns
    -------
    list of str
    """
    lines = []
    for key, value in findings.items():
        if isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            lines += format_findings(value, indent + "  ")
        elif key in _CURVES and isinstance(value, list):
            continue
        elif isinstance(value, float):
            lines.append(f"{indent}{key}: {value:.4g}")
        elif isinstance(value, list):
            lines.append(f"{indent}{key}: " + (", ".join(f"{v:.4g}" for v in value) or "none"))
        else:
            lines.append(f"{indent}{key}: {value}")
    return lines


def format_limit_depths(f) -> str:
    """The table of ``figure map --limit``: per speed and flat type the flat depth [mm] at
    which the highest contact force reaches the limit, or where it lies outside the study.

    Parameters
    ----------
    f : dict
        :func:`wheelrail.figures.map_findings`.
    """
    lo, hi = f["depth_range_mm"]
    flats = [k for k in f if isinstance(f[k], dict)]
    names = {"none": "round wheel", "new": "new flat", "rounded": "rounded flat"}
    lines = [f"  depth [mm] at which the highest contact force over the {f['n_positions']} "
             f"impact positions reaches {f['limit_kN']:g} kN (linear in depth between the "
             f"study's depths, {lo:g} .. {hi:g} mm):",
             f"  {'speed [km/h]':>12s}" + "".join(f"  {names.get(k, k):>19s}" for k in flats)]
    for i, v in enumerate(f["speeds_kmh"]):
        cells = []
        for k in flats:
            state, d = f[k]["status"][i], f[k]["limit_depth_mm"][i]
            if k == "none":
                cells.append("above the limit" if state == "exceeded" else "below the limit")
            elif state == "reached":
                cells.append(f"{d:.3f}")
            elif state == "not reached":
                cells.append(f"> {hi:g} (not reached)")
            else:
                cells.append(f"< {lo:g} (exceeded)")
        lines.append(f"  {v:12g}" + "".join(f"  {c:>19s}" for c in cells))
    lines.append(f"  not reached: the force stays below the limit up to the deepest flat of the "
                 f"study ({hi:g} mm); exceeded: it is reached already at the shallowest "
                 f"({lo:g} mm)")
    return "\n".join(lines)


def progress_printer(label):
    """A ``progress(done, total)`` callback that shows a percentage on a terminal's stderr
    (a :class:`wheelrail.studies.progress.PercentPrinter` with one decimal).

    Nothing is written when stderr is not a terminal (logs, pipes).

    Parameters
    ----------
    label : str
        What is being computed, written before the percentage.
    """
    from ..studies.progress import PercentPrinter

    return PercentPrinter(label, decimals=1)
