"""Figure 9 of the paper: the maximum and minimum contact force over flat depth at 100 km/h,
new flats and rounded flats 1.76 times as long."""

from __future__ import annotations

import numpy as np

from ..contact.rules import widen_window
from ..errors import ParameterError
from ..model.parameters import Model
from ..model.units import KMH, MM
from ..studies import envelopes, sweep
from . import study_plots
from .common import crossings, one_variant, paper_model, study_or_run
from .result import FigureResult

__all__ = ["FIG9_DEPTHS", "FIG9_LENGTH_RATIO", "fig9_model", "fig9_study", "fig9",
           "fig9_findings"]

#: Figure 9 depths [m]: 0.2 to 2.0 mm in steps of 0.1 mm
FIG9_DEPTHS = tuple(round(0.1 * i, 10) * MM for i in range(2, 21))
#: Figure 9 rounded-flat length as a multiple of the new flat's length l0 of the same depth
FIG9_LENGTH_RATIO = 1.76


def fig9_model(model=None, depths=FIG9_DEPTHS) -> Model:
    """The model for the depth study: the contact window widened to hold the deepest flat.

    The window is widened for the deepest new flat by :func:`wheelrail.contact.rules.widen_window`
    (l0*/2 + 10 mm on the reduced wheel, rounded up to whole mm; never narrowed).

    Parameters
    ----------
    model : Model, optional
        Default: the paper's (:meth:`Model.paper`).
    depths : sequence of float, m
        Flat depths of the study.
    """
    m = paper_model(model)
    return m.replace(contact=widen_window(m.contact, depths, m.wheel.radius))


def fig9_study(model=None, *, depths=FIG9_DEPTHS, speeds=(100 * KMH,), positions=40,
               length_ratio=FIG9_LENGTH_RATIO, workers=None, client=None, scheduler=None,
               save=None, progress=True, cache=True, limits=None, overwrite=False):
    """The Figure 9 study: new and rounded flats (l = 1.76 l0) over depth at 100 km/h.

    Parameters
    ----------
    model : Model, optional
        Base model; the contact window is widened for deep flats (:func:`fig9_model`).
    depths : sequence of float, m
    speeds : sequence of one float, m/s
    positions : int or sequence of float, -
    length_ratio : float, -
    workers, client, scheduler, save, progress, cache, limits, overwrite
        See :func:`fig6_study`.
    """
    speeds = list(np.atleast_1d(speeds))
    if len(speeds) != 1:
        raise ParameterError(f"the depth study takes one speed, got {len(speeds)}")
    return sweep(fig9_model(model, depths), speeds=speeds, positions=positions,
                 flats=("rounded", "new"), depths=depths, length_ratio=length_ratio,
                 workers=workers, client=client, scheduler=scheduler, out=save,
                 progress=progress, cache=cache, limits=limits, overwrite=overwrite)


def fig9(path=None, *, model=None, study=None, depths=None, speeds=None, positions=None,
         workers=None, client=None, scheduler=None, save=None, progress=True, cache=True,
         limits=None, overwrite=False, select=None):
    """Maximum and minimum contact force over flat depth at 100 km/h (paper Fig. 9).

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    study : xarray.Dataset or path, optional
        A finished depth study; otherwise it is run.
    depths : sequence of float, m, optional
        Default :data:`FIG9_DEPTHS`.
    speeds : sequence of one float, m/s, optional
        Default 100 km/h.
    positions : int or sequence of float, -, optional
        Default 40.
    workers, client, scheduler, save, progress, cache, limits, overwrite
        See :func:`fig6_study`.
    select : mapping of str to float, SI, optional
        Of a finished ``study`` that varies model fields: the variant to draw
        (:func:`wheelrail.studies.select_variant`; needed when it varies any).

    Returns
    -------
    FigureResult
        The figure and its findings (:func:`fig9_findings`).
    """
    grid = depths is not None or speeds is not None or positions is not None
    ds = study_or_run(study, lambda: fig9_study(
        model, depths=FIG9_DEPTHS if depths is None else depths,
        speeds=(100 * KMH,) if speeds is None else speeds,
        positions=40 if positions is None else positions, workers=workers, client=client,
        scheduler=scheduler, save=save, progress=progress, cache=cache, limits=limits,
        overwrite=overwrite), grid, "fig9", select)
    ds = one_variant(ds, None, "fig9", overlay=False)
    fig = study_plots.plot_study_depth(ds, path=path)
    return FigureResult(fig, fig9_findings(ds))


def fig9_findings(ds) -> dict:
    """The numbers that the paper reports for Figure 9, from a depth study.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`wheelrail.studies.sweep` result over depth at one speed.

    Returns
    -------
    dict
        ``depths_mm``; per flat type ``max_force_kN`` (highest maximum over the positions per
        depth) and ``increasing`` (whether it grows with depth at every step); with both types
        ``crossings_mm``, the depths where the rounded flat's highest maximum force crosses
        the new flat's (interpolated), and ``rounded_above_mm``, the depths where it is
        higher.
    """
    env = envelopes(ds).isel(speed=0)
    d = np.round(ds["depth"].values * 1e3, 9)
    out = dict(depths_mm=[float(x) for x in d])
    for flat in env["flat"].values:
        y = env["max_force"].sel(flat=flat).values
        out[str(flat)] = dict(max_force_kN=[float(f) / 1e3 for f in y],
                              increasing=bool(np.all(np.diff(y) > 0)))
    flats = [str(f) for f in env["flat"].values]
    if "new" in flats and "rounded" in flats:
        diff = env["max_force"].sel(flat="rounded").values - env["max_force"].sel(flat="new").values
        out["crossings_mm"] = crossings(d, diff)
        out["rounded_above_mm"] = [float(x) for x in d[diff > 0]]
    return out
