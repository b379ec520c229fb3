"""Figures 7 and 8 of the paper: displacements and contact force over x, and the force in
the contact zone over x and x', of a rounded flat at 50 and 150 km/h."""

from __future__ import annotations

from ..model.units import KMH, KMH_PER_M_S
from ..results import plotting
from ..results.dataset import summary
from ..solvers.fast import simulate
from ..track.greens import moving_greens
from .common import paper_model
from .result import FigureResult

__all__ = ["fig7_results", "fig7", "fig7_findings", "fig8"]


def fig7_results(model=None, *, speeds=(50 * KMH, 150 * KMH), impact_position=0.2,
                 spring_forces=False, cache=True, limits=None):
    """Simulations of Figures 7 and 8: rounded flat at ``speeds``, one Green's integration.

    Parameters
    ----------
    model : Model, optional
        Base model (its flat is made a rounded flat of the same depth and length; default
        the paper's, :meth:`Model.paper`).
    speeds : sequence of float, m/s
    impact_position : float, -
        Fraction of a bay at which phi = 0.
    spring_forces : bool
        Also return the force in each contact spring.
    cache : bool or path
    limits : wheelrail.plan.resources.Limits, optional
        How much each run may take (:func:`wheelrail.plan.resources.check_resources`); every run
        is checked before the Green's functions are integrated.

    Returns
    -------
    list of xarray.Dataset
    """
    import warnings

    from ..plan.checks import check_model

    m = paper_model(model).replace(kind="rounded", impact_position=float(impact_position))
    with warnings.catch_warnings():              # the runs themselves warn, once each
        warnings.simplefilter("ignore")
        for v in speeds:
            check_model(m.replace(speed=v), limits, spring_forces=spring_forces)
    r = m.run
    mgs = moving_greens(m.track, list(speeds), r.time_step, r.greens_duration, r.n_positions,
                        cache=cache)
    return [simulate(m.replace(speed=mg.speed), greens=mg, spring_forces=spring_forces,
                     cache=False, limits=limits) for mg in mgs]


def _titles(results):
    letters = "abcdefgh"
    return [f"({letters[i]}) {ds.attrs['run_speed'] * KMH_PER_M_S:.0f} km/h"
            for i, ds in enumerate(results)]


def fig7(path=None, *, model=None, speeds=(50 * KMH, 150 * KMH), impact_position=0.2,
         cache=True, limits=None):
    """Displacements and contact force over x, rounded flat (paper Fig. 7).

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    speeds : sequence of float, m/s
    impact_position : float, -
    cache : bool or path
    limits : wheelrail.plan.resources.Limits, optional
        See :func:`fig7_results`.

    Returns
    -------
    FigureResult
        The figure and its findings (:func:`fig7_findings`).
    """
    results = fig7_results(model, speeds=speeds, impact_position=impact_position, cache=cache,
                           limits=limits)
    x_imp = results[0].attrs["x_impact"]
    end = max(float(ds["x"].values[-1]) for ds in results)
    fig = plotting.plot_results_side_by_side(results, path=path, titles=_titles(results),
                                             xlim=(x_imp - 0.4, end))
    return FigureResult(fig, fig7_findings(results))


def fig7_findings(results) -> dict:
    """Peak and minimum force [kN] and loss of contact per speed [km/h] of Figure 7's runs.

    Parameters
    ----------
    results : iterable of xarray.Dataset
        Results of :func:`wheelrail.simulate`.
    """
    out = {}
    for ds in results:
        s = summary(ds)
        out[f"{s['speed_kmh']:.0f} km/h"] = {k: s[k] for k in ("max_force_kN", "min_force_kN",
                                                                "loss_of_contact")}
    return out


def fig8(path=None, *, model=None, speeds=(50 * KMH, 150 * KMH), impact_position=0.2,
         x_range=(-0.1, 0.1), cache=True, limits=None):
    """Force in each contact spring over x and x' (paper Fig. 8), one shared grey scale.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    speeds : sequence of float, m/s
    impact_position : float, -
    x_range : (float, float), m
        Range of x shown, relative to the position where phi = 0.
    cache : bool or path
    limits : wheelrail.plan.resources.Limits, optional
        See :func:`fig7_results`.

    Returns
    -------
    FigureResult
        The figure and the findings of its runs (:func:`fig7_findings`).
    """
    results = fig7_results(model, speeds=speeds, impact_position=impact_position,
                           spring_forces=True, cache=cache, limits=limits)
    panels = []
    for ds, title in zip(results, _titles(results)):
        xp = ds["x_prime"].values
        spacing = float(xp[1] - xp[0])
        panels.append(dict(x=ds["x"].values, x_prime=xp,
                           q=ds["spring_force"].values / spacing,   # N per spring -> N/m
                           x_impact=ds.attrs["x_impact"], title=title))
    x_imp = results[0].attrs["x_impact"]
    ip = float(results[0].attrs["run_impact_position"])
    fig = plotting.plot_spring_forces(
        panels, path=path, xlim=(x_imp + x_range[0], x_imp + x_range[1]),
        title=f"{plotting.flat_description(results[0].attrs)}, impact position {ip:g} L_S")
    return FigureResult(fig, fig7_findings(results))
