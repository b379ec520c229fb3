"""The loads on the track of one run: the pad and ballast forces of the sleepers around the
impact over the wheel position."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..model.units import KMH
from ..results import plotting
from ..results.dataset import summary
from ..solvers.fast import simulate
from ..track.loads import TrackLoads
from .common import default_model
from .result import FigureResult

__all__ = ["track_loads_figure", "track_loads_findings"]


def track_loads_figure(path=None, *, model=None, speeds=(50 * KMH,), impact_position=0.2,
                       sleepers=None, cache=True, limits=None):
    """Pad and ballast forces of the sleepers around the impact over the wheel position.

    One run of the model's flat (default the paper's Figure 7(a) case: rounded flat 0.9 mm x
    100 mm at 50 km/h, impact position 0.2) with its track loads
    (:func:`wheelrail.simulate` with ``track_loads``), drawn by
    :func:`wheelrail.results.plotting.plot_track_loads`.  The run-out is lengthened (never
    shortened) to half a bay past the last sleeper, so that the wheel passes every one.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
        The run's model (its flat, track and run settings).
    speeds : sequence of one float, m/s
        The train speed v.
    impact_position : float, -
        Fraction of a bay at which phi = 0.
    sleepers : sequence of float, m, optional
        Sleeper positions (whole multiples of L_S, x = 0 at a sleeper); default the four
        nearest the impact, two before and two after (:class:`~wheelrail.track.loads.
        TrackLoads`).
    cache : bool or path
    limits : wheelrail.plan.resources.Limits, optional
        How much the run may take (:func:`wheelrail.plan.resources.check_resources`).

    Returns
    -------
    FigureResult
        The figure and its findings (:func:`track_loads_findings`).
    """
    speeds = list(np.atleast_1d(speeds))
    if len(speeds) != 1:
        raise ParameterError(f"figure track-loads draws one run: give one speed, got "
                             f"{len(speeds)}")
    m = default_model(model).replace(speed=float(speeds[0]),
                                     impact_position=float(impact_position))
    spec = TrackLoads(sleepers=None if sleepers is None else tuple(np.atleast_1d(sleepers)))
    s, _ = spec.resolve(m)
    L = m.track.sleeper_spacing
    reach = float(s.max()) + 0.5 * L - m.run.impact_position * L
    if reach > m.run.run_out:
        m = m.replace(run_out=reach)
    ds = simulate(m, track_loads=spec, cache=cache, limits=limits)
    fig = plotting.plot_track_loads(ds, path=path)
    return FigureResult(fig, track_loads_findings(ds))


def track_loads_findings(ds) -> dict:
    """The track loads of one run [kN, kN m] and their dynamic factors (peak over static).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` with ``track_loads``.

    Returns
    -------
    dict
        ``max_force_kN`` (contact), ``max_pad_force_kN``, ``min_pad_force_kN``,
        ``max_ballast_force_kN``, ``max_bending_moment_kNm``, their static values and
        factors (:func:`wheelrail.results.dataset.summary`), and per sleeper position [m] its
        highest pad and ballast force, ``sleepers``: ``{"x = 0 m": {"max_pad_force_kN":
        ..., "max_ballast_force_kN": ...}}``.
    """
    s = summary(ds)
    keys = ("max_force_kN", "max_pad_force_kN", "min_pad_force_kN", "max_ballast_force_kN",
            "max_bending_moment_kNm", "static_pad_force_kN", "static_ballast_force_kN",
            "static_bending_moment_kNm", "pad_force_factor", "ballast_force_factor",
            "bending_moment_factor")
    out = {k: s[k] for k in keys}
    pad, ballast = ds["pad_force"].values, ds["ballast_force"].values
    out["sleepers"] = {f"x = {float(x):g} m": dict(max_pad_force_kN=float(pad[:, j].max()) / 1e3,
                                                   max_ballast_force_kN=float(
                                                       ballast[:, j].max()) / 1e3)
                       for j, x in enumerate(ds["sleeper_x"].values)}
    return out
