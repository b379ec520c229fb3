"""The maintenance map: the highest contact force over the impact positions over speed and
flat depth, per flat type, with the depth at which a force limit is reached."""

from __future__ import annotations

import math

import numpy as np

from ..model.units import KMH_PER_M_S
from ..studies import limit_depths
from . import study_plots
from .common import load_study, one_variant
from .result import FigureResult

__all__ = ["map_figure", "map_findings"]


def map_figure(path=None, *, study, limit=None, select=None):
    """Highest contact force over the impact positions over speed and depth, per flat type.

    Filled contours of ``envelopes(study)["max_force"]`` over speed [km/h] (x) and depth [mm]
    (y), one panel per flat type, a shared colour bar [kN], and with ``limit`` the contour
    line of that force: how deep a flat may be at a line speed.

    Parameters
    ----------
    path : str or Path, optional
    study : xarray.Dataset or path
        A finished study over at least 2 speeds and 2 depths (``wheelrail sweep --out``).
    limit : float, N, optional
        Force whose contour line is drawn and labelled (e.g. 250e3); the figure's
        ``findings`` then give the depth at which it is reached per speed
        (:func:`map_findings`).
    select : mapping of str to float, SI, optional
        Of a study that varies model fields: the variant to draw
        (:func:`wheelrail.studies.select_variant`; needed when it varies any).

    Returns
    -------
    FigureResult
        The figure, with ``limit`` its findings (:func:`map_findings`; none without), and as
        ``data`` the map (:func:`wheelrail.figures.study_plots.plot_study_map`).
    """
    ds = one_variant(load_study(study, "map"), select, "map", overlay=False)
    findings = None if limit is None else map_findings(ds, limit)
    status = None if findings is None else {
        k: v["status"] for k, v in findings.items() if isinstance(v, dict)}
    drawn = study_plots.plot_study_map(ds, path=path, limit=limit, limit_status=status)
    return FigureResult(drawn.figure, {} if findings is None else findings, drawn.data)


def map_findings(ds, limit) -> dict:
    """Per flat type and speed, the flat depth at which the highest contact force reaches
    ``limit`` (:func:`wheelrail.studies.limit_depths`: linear interpolation in depth).

    Parameters
    ----------
    ds : xarray.Dataset
        A study over at least 2 speeds and 2 depths (:func:`wheelrail.studies.sweep`).
    limit : float, N

    Returns
    -------
    dict
        ``limit_kN``, ``n_positions``, ``depth_range_mm`` ([shallowest, deepest] of the
        study), ``speeds_kmh`` and per flat type ``limit_depth_mm`` (per speed; None unless
        the status is ``"reached"``) and ``status`` (per speed: ``"reached"``, ``"not
        reached"``: below the limit at the deepest depth, ``"exceeded"``: at or above it at
        the shallowest; a round wheel: whether its force is below the limit).
    """
    lim = limit_depths(ds, limit)
    v = np.round(lim["speed"].values * KMH_PER_M_S, 9)
    out = dict(limit_kN=float(limit) / 1e3, n_positions=int(ds.sizes["position"]),
               depth_range_mm=[round(lim.attrs["depth_min"] * 1e3, 9),
                               round(lim.attrs["depth_max"] * 1e3, 9)],
               speeds_kmh=[float(x) for x in v])
    for flat in lim["flat"].values:
        e = lim.sel(flat=flat)
        out[str(flat)] = dict(
            limit_depth_mm=[None if math.isnan(x) else round(float(x) * 1e3, 9)
                            for x in e["limit_depth"].values],
            status=[str(x) for x in e["limit_status"].values])
    return out
