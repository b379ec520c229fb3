"""Figure 6 of the paper: the maximum and minimum contact force over speed of every impact
position, rounded and new flats (or a track load: the pad or ballast force, the rail bending
moment)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..model.units import KMH, KMH_PER_M_S
from ..studies import envelopes, study_variants, sweep
from . import study_plots
from .common import crossings, local_extrema, paper_model, study_or_run
from .result import FigureResult

__all__ = ["FIG6_SPEEDS", "FIG6_QUANTITIES", "fig6_study", "fig6", "fig6_findings"]

#: Figure 6 speeds [m/s]: 20 to 200 km/h in steps of 10 km/h
FIG6_SPEEDS = tuple(v * KMH for v in range(20, 201, 10))
#: what ``fig6`` can draw over speed (:data:`wheelrail.figures.study_plots.STUDY_QUANTITIES`):
#: the contact force [kN], the pad or ballast force [kN] or the rail bending moment [kN m]
FIG6_QUANTITIES = tuple(study_plots.STUDY_QUANTITIES)


def fig6_study(model=None, *, speeds=FIG6_SPEEDS, positions=40, workers=None, client=None,
               scheduler=None, save=None, progress=True, cache=True, limits=None,
               overwrite=False, track_loads=False):
    """The Figure 6 study: rounded and new flats of the model's depth over speed.

    Parameters
    ----------
    model : Model, optional
        Base model; its flat depth and (rounded) length are used (default: the paper's,
        :meth:`Model.paper`, 0.9 mm, 100 mm).
    speeds : sequence of float, m/s
    positions : int or sequence of float, -
    workers, client, scheduler, progress, cache, limits, overwrite, track_loads
        See :func:`wheelrail.studies.sweep`.
    save : str or Path, optional
        NetCDF file of the study (``out`` of :func:`~wheelrail.studies.sweep`: resumable).
    """
    m = paper_model(model)
    return sweep(m, speeds=speeds, positions=positions, flats=("rounded", "new"),
                 depths=[m.flat.depth], length=m.flat.length, workers=workers, client=client,
                 scheduler=scheduler, out=save, progress=progress, cache=cache, limits=limits,
                 overwrite=overwrite, track_loads=track_loads)


def fig6(path=None, *, model=None, study=None, speeds=None, positions=None, workers=None,
         client=None, scheduler=None, save=None, progress=True, cache=True, limits=None,
         overwrite=False, quantity="contact_force", select=None):
    """Maximum and minimum contact force over speed (paper Fig. 6), or of a track load.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    study : xarray.Dataset or path, optional
        A finished study (e.g. from ``wheelrail sweep``); otherwise it is run.
    speeds : sequence of float, m/s, optional
        Default :data:`FIG6_SPEEDS`.
    positions : int or sequence of float, -, optional
        Default 40.
    workers, client, scheduler, save, progress, cache, limits, overwrite
        See :func:`fig6_study`.
    quantity : str
        What is drawn (:data:`FIG6_QUANTITIES`): ``"contact_force"`` (the maximum and
        minimum contact force [N, drawn in kN]), ``"pad_force"`` (the highest and lowest
        rail-seat force over the sleepers), ``"ballast_force"`` (the highest ballast force)
        [N, drawn in kN] or ``"bending_moment"`` (the highest rail bending moment [N m,
        drawn in kN m]) of every impact position; the last three run the study with track
        loads (a finished ``study`` must hold them: ``wheelrail sweep --track-loads``).
    select : mapping of str to float, SI, optional
        Of a finished ``study`` that varies model fields (``sweep(vary=...)``): draw only
        the variant of these values, ``{"track.pad_stiffness": 200e6}``
        (:func:`wheelrail.studies.select_variant`).  Without it the variants are overlaid:
        per flat type and variant the highest (and lowest) value over the positions at each
        speed, one line each, labelled with the variant's values.

    Returns
    -------
    FigureResult
        The figure and its findings (:func:`fig6_findings`).
    """
    if quantity not in FIG6_QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r}: not one of "
                             f"{', '.join(FIG6_QUANTITIES)}")
    grid = speeds is not None or positions is not None
    ds = study_or_run(study, lambda: fig6_study(
        model, speeds=FIG6_SPEEDS if speeds is None else speeds,
        positions=40 if positions is None else positions, workers=workers, client=client,
        scheduler=scheduler, save=save, progress=progress, cache=cache, limits=limits,
        overwrite=overwrite, track_loads=quantity != "contact_force"), grid, "fig6", select)
    variants = study_variants(ds)
    fig = study_plots.plot_study_speed(ds, path=path, quantity=quantity,
                                       variants=variants if variants[0][0] else None)
    return FigureResult(fig, fig6_findings(ds, quantity))

def _curve_key(var) -> str:
    """The findings' key of a study variable's curve in field units: ``max_force_kN``,
    ``max_bending_moment_kNm``."""
    return f"{var}_{'kNm' if var.endswith('bending_moment') else 'kN'}"


def fig6_findings(ds, quantity="contact_force") -> dict:
    """The numbers that the paper reports for Figure 6, from a speed study, of ``quantity``.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`wheelrail.studies.sweep` result over speed.
    quantity : str
        One of :data:`FIG6_QUANTITIES`: the findings are those of its highest value over the
        impact positions (of the contact force: its maximum; of the pad force: its highest
        rail-seat force over the sleepers; of the ballast force and the bending moment: their
        highest values).

    Returns
    -------
    dict
        ``quantity``, ``speeds_kmh`` (the grid) and per flat type: ``local_max_kmh`` and
        ``local_min_kmh`` (speeds [km/h] of the interior local maxima and minima of the
        quantity's highest value over the positions), the curve itself (``max_force_kN``,
        ``max_pad_force_kN``, ``max_ballast_force_kN`` or ``max_bending_moment_kNm``; the pad
        force adds ``min_pad_force_kN``, its lowest over the positions), ``spread_kN`` (or
        ``spread_kNm``: the highest minus the lowest of the positions' values at each speed)
        and ``first_loss_kmh`` (lowest speed with loss of contact, None if never).  With both
        types: ``new_below_rounded_kmh``, the speeds where the new flat's curve is below the
        rounded flat's, and ``crossings_kmh``, where the two cross (interpolated).  A study
        that varies model fields gives these per variant, under the variant's label
        (``"track.pad_stiffness = 2e+08 N/m"``).
    """
    names = study_plots.study_quantity(ds, quantity)[0] if quantity in FIG6_QUANTITIES else None
    if names is None:
        raise ParameterError(f"quantity = {quantity!r}: not one of "
                             f"{', '.join(FIG6_QUANTITIES)}")
    v = np.round(ds["speed"].values * KMH_PER_M_S, 9)
    out = dict(quantity=quantity, speeds_kmh=[float(x) for x in v])
    variants = study_variants(ds)
    if variants[0][0]:
        for label, sub in variants:
            one = fig6_findings(sub, quantity)
            del one["quantity"], one["speeds_kmh"]
            out[label] = one
        return out
    primary = names[0]
    env = envelopes(ds).isel(depth=0)
    per_position = ds.isel(depth=0)
    curves = {}
    for flat in env["flat"].values:
        p = per_position[primary].sel(flat=flat)
        y = p.max("position").values
        mx, mn = local_extrema(v, y)
        fl = float(env["first_loss_speed"].sel(flat=flat))
        unit = _curve_key(primary).rsplit("_", 1)[1]
        found = dict(local_max_kmh=mx, local_min_kmh=mn,
                     first_loss_kmh=None if math.isnan(fl) else round(fl * KMH_PER_M_S, 9))
        found[_curve_key(primary)] = [float(f) / 1e3 for f in y]
        for var in names[1:]:                  # the lowest of a two-sided quantity
            found[_curve_key(var)] = [float(f) / 1e3 for f in
                                      per_position[var].sel(flat=flat).min("position").values]
        found[f"spread_{unit}"] = [float(a - b) / 1e3 for a, b in zip(y, p.min("position").values)]
        out[str(flat)] = found
        curves[str(flat)] = y
    if "new" in curves and "rounded" in curves:
        d = curves["new"] - curves["rounded"]
        out["new_below_rounded_kmh"] = [float(x) for x in v[d < 0]]
        out["crossings_kmh"] = crossings(v, d)
    return out
