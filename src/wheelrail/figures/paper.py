"""The paper's figures: data from the public API, drawing in :mod:`wheelrail.results.plotting`.

==================  =================================================================================
name                content
==================  =================================================================================
``greens``          wheel Green's function and the track's moving Green's functions at 50, 100 and
                    150 km/h for excitation at midspan (paper Fig. 4)
``receptance``      track point receptance at midspan and above a sleeper
``fig6``            maximum and minimum force over speed, 20-200 km/h, 40 impact positions, rounded
                    flat 0.9 mm x 100 mm and new flat 0.9 mm (paper Fig. 6)
``fig7``            displacements and contact force over x at 50 and 150 km/h, rounded flat, impact
                    position 0.2 (paper Fig. 7)
``fig8``            force distribution in the contact zone over x and x' at 50 and 150 km/h (Fig. 8)
``fig9``            maximum and minimum force over depth at 100 km/h, new and rounded flats with
                    l = 1.76 l0 (paper Fig. 9)
``map``             highest force over the impact positions as contours over speed and depth, one
                    panel per flat type, with the contour line of a force limit (a finished study)
``contact-models``  Figure 6 for each contact model (:data:`CONTACT_SERIES`: the Winkler bedding
                    with both mappings of the flat, the two Hertz springs, the half-space), one
                    panel per flat type
==================  =================================================================================

``track-loads`` draws the pad and ballast forces of the sleepers around the impact over x for
one run (default Figure 7(a)'s: rounded flat, 50 km/h, impact position 0.2); ``fig6``
draws, with ``quantity``, the study's maxima of the pad or ballast force or of the rail
bending moment instead of the contact force (the study then runs with track loads).

``fig6``-``fig9`` reproduce the paper: without a ``model`` they run its settings exactly
(:meth:`Model.paper`, the paper's mapping of the flat onto the reduced wheel); the other
figures and every study run the default model (the time-preserving mapping,
:mod:`wheelrail.model.flats`) unless given one.  Every title names the contact model and mapping.

Every function returns the matplotlib Figure (and saves it when ``path`` is given); the
``*_findings`` functions extract the numbers that the paper reports from the same data.
Parameters are SI (speeds m/s, depths m) like the rest of the API.
"""

from __future__ import annotations

import dataclasses
import enum
import inspect
import math
from pathlib import Path

import numpy as np

from ..results import plotting
from ..errors import ParameterError
from ..contact.registry import CONTACT_LAWS, reference_law
from ..contact.rules import widen_window
from ..track.greens import moving_greens
from ..model.parameters import Model
from ..results.dataset import summary
from ..solvers.fast import simulate
from ..studies import check_study, envelopes, limit_depths, select_variant, study_variants, sweep
from ..track.loads import TrackLoads
from ..model.units import KMH, MM

__all__ = [
    "FigureName",
    "FIGURE_SETS",
    "FIG6_SPEEDS",
    "FIG9_DEPTHS",
    "FIG9_LENGTH_RATIO",
    "FIG6_QUANTITIES",
    "greens_figure",
    "receptance_figure",
    "fig6_study",
    "fig6",
    "fig6_findings",
    "fig7_results",
    "fig7",
    "fig7_findings",
    "fig8",
    "fig9_model",
    "fig9_study",
    "fig9",
    "fig9_findings",
    "map_figure",
    "map_findings",
    "track_loads_figure",
    "track_loads_findings",
    "CONTACT_SERIES",
    "PAPER_FIGURES",
    "contact_models_model",
    "contact_models_study",
    "contact_models_figure",
    "contact_models_findings",
    "make_figure",
    "figure_options",
]


#: Figure 6 speeds [m/s]: 20 to 200 km/h in steps of 10 km/h
FIG6_SPEEDS = tuple(v * KMH for v in range(20, 201, 10))
#: Figure 9 depths [m]: 0.2 to 2.0 mm in steps of 0.1 mm
FIG9_DEPTHS = tuple(round(0.1 * i, 10) * MM for i in range(2, 21))
#: Figure 9 rounded-flat length as a multiple of the new flat's length l0 of the same depth
FIG9_LENGTH_RATIO = 1.76
#: what ``fig6`` can draw over speed (:data:`wheelrail.results.plotting.STUDY_QUANTITIES`): the
#: contact force [kN], the pad or ballast force [kN] or the rail bending moment [kN m]
FIG6_QUANTITIES = tuple(plotting.STUDY_QUANTITIES)


class FigureName(str, enum.Enum):
    """Figures that :func:`make_figure` draws."""

    GREENS = "greens"
    RECEPTANCE = "receptance"
    FIG6 = "fig6"
    FIG7 = "fig7"
    FIG8 = "fig8"
    FIG9 = "fig9"
    MAP = "map"
    TRACK_LOADS = "track-loads"
    CONTACT_MODELS = "contact-models"


#: the model fields each figure sets itself, whatever its base model holds, with what sets
#: them: a value the user gives for one of them has no effect (the command line refuses it)
_SPEEDS = ("run.speed", "the figure's speeds (--speeds)")
_POSITIONS = ("run.impact_position", "the study's impact positions (--positions)")
_POSITION = ("run.impact_position", "the figure's impact position (--impact-position)")
_KIND = ("flat.kind", "the figure's flat types")
FIGURE_SETS = {
    FigureName.GREENS: dict([_SPEEDS]),
    FigureName.RECEPTANCE: {},
    FigureName.FIG6: dict([_SPEEDS, _POSITIONS, _KIND]),
    FigureName.FIG7: dict([_SPEEDS, _POSITION, ("flat.kind", "the figure's rounded flat")]),
    FigureName.FIG8: dict([_SPEEDS, _POSITION, ("flat.kind", "the figure's rounded flat")]),
    FigureName.FIG9: dict([_SPEEDS, _POSITIONS, _KIND,
                           ("flat.depth", "the study's depths (--depths)"),
                           ("flat.length", "the ratio 1.76 to the new flat's length")]),
    FigureName.MAP: {},
    FigureName.TRACK_LOADS: dict([_SPEEDS, _POSITION]),
    FigureName.CONTACT_MODELS: dict([_SPEEDS, _POSITIONS, _KIND,
                                     ("contact.model", "the figure's series of contact models"),
                                     ("flat.mapping", "the figure's series of mappings")]),
}


def _model(model):
    return Model() if model is None else model


#: the figures of the paper, drawn with its settings (:meth:`Model.paper`) unless a model is
#: given
PAPER_FIGURES = ("fig6", "fig7", "fig8", "fig9")


def _paper_model(model):
    """The paper's model (preset ``paper``) unless ``model`` is given."""
    return Model.paper() if model is None else model


#: the dimensions of a study (:func:`wheelrail.studies.sweep`)
_STUDY_DIMS = ("flat", "depth", "speed", "position")


def _check_stored(ds, where: str) -> None:
    """ParameterError when a study read from ``where`` fails its checksums
    (:func:`wheelrail.studies.check_study`): altered numbers or attributes are not drawn."""
    if "max_force" not in ds.data_vars or "study_key" not in ds.attrs:
        return                               # not a study: the caller says what it holds
    why = check_study(ds)
    if why is not None:
        raise ParameterError(f"{where} holds a study, but {why}: it is not drawn; run the study "
                             f"again (wheelrail sweep --out FILE.nc)")


def _load_study(study, name: str):
    """A finished study for the figure ``name`` (fig6: over speed; fig9: over depth at one
    speed): the Dataset itself, or read from a NetCDF file; ParameterError naming the file
    and what it holds when it is not such a study."""
    where = "the study"
    alt = "" if name == "map" else f" or 'wheelrail figure {name} --save'"
    if isinstance(study, (str, Path)):
        import xarray as xr

        where = str(study)
        try:
            study = xr.load_dataset(study)
        except (ValueError, OSError) as exc:
            if isinstance(exc, (FileNotFoundError, PermissionError, IsADirectoryError)):
                raise                        # missing or unreadable: the file system's error
            raise ParameterError(f"{where} is not a NetCDF file that wheelrail can read "
                                 f"({type(exc).__name__}); give the study of 'wheelrail sweep "
                                 f"--out'{alt}") from None
        _check_stored(study, where)
    missing = [d for d in _STUDY_DIMS if d not in study.dims]
    if missing or "max_force" not in study.data_vars:
        if "contact_force" in study.data_vars:
            held = "a single run (wheelrail run --out)"
        else:
            held = (f"variables {sorted(map(str, study.data_vars))[:6]} over "
                    f"{sorted(map(str, study.dims))[:6]}")
        raise ParameterError(f"{where} holds {held}, not a study; figure {name} draws the "
                             f"study of 'wheelrail sweep --out'{alt}")
    if name == "fig9" and study.sizes["speed"] != 1:
        raise ParameterError(f"{where} holds a study at {study.sizes['speed']} speeds; figure "
                             f"fig9 draws a depth study at one speed (wheelrail sweep --speeds "
                             f"100 --depths ...)")
    if name == "map":
        few = [f"{study.sizes[d]} {d}{'s' if study.sizes[d] != 1 else ''}"
               for d in ("speed", "depth") if study.sizes[d] < 2]
        if few:
            raise ParameterError(f"{where} holds a study of {' and '.join(few)}; figure map "
                                 f"draws a study over at least 2 speeds and 2 depths "
                                 f"(wheelrail sweep --speeds ... --depths ...)")
    return study


# ---------------------------------------------------------------------------------- Fig. 4
def greens_figure(path=None, *, model=None, speeds=(50 * KMH, 100 * KMH, 150 * KMH), x0=None,
                  cache=True, limits=None):
    """Wheel and moving track Green's functions (paper Fig. 4).

    Parameters
    ----------
    path : str or Path, optional
        Save the figure there (PNG, PDF, SVG by extension).
    model : Model, optional
        Wheel, track and run settings (time step, Green's function length, positions).
    speeds : sequence of float, m/s
        Speeds of the moving Green's functions (one integration for all).
    x0 : float, m, optional
        Excitation position from a sleeper; default midspan L_S / 2.
    cache : bool or path
        Green's function cache.
    limits : wheelrail.plan.checks.Limits, optional
        Memory [bytes] and time [s] the integration may take (the Green's-function part of
        :func:`wheelrail.plan.checks.estimate`); refused before any work beyond them.
    """
    from ..wheel.twodof import greens_function

    m = _model(model)
    _check_greens_size(m, len(speeds), limits)
    r = m.run
    t_w, g_w = greens_function(m.wheel, r.time_step, r.greens_duration)
    mgs = moving_greens(m.track, list(speeds), r.time_step, r.greens_duration, r.n_positions,
                        cache=cache)
    x0 = m.track.sleeper_spacing / 2 if x0 is None else float(x0)
    curves = [(f"v = {mg.speed * 3.6:.0f} km/h", mg.t, mg.at(x0)) for mg in mgs]
    return plotting.plot_greens(t_w, g_w, curves, path=path, x0=x0)


def _check_greens_size(m, n_speeds, limits) -> None:
    """Raise ParameterError if the Green's-function integration of ``n_speeds`` speeds of
    the model ``m`` needs more memory or time than ``limits`` allow."""
    from ..plan.checks import Limits, estimate

    limits = Limits() if limits is None else limits
    est = estimate(m)
    memory, seconds = est.greens_memory * max(n_speeds, 1), est.greens_seconds
    what = (f"Green's functions of {est.n_lags} samples (greens_duration / dt = "
            f"{m.run.greens_duration:g} s / {m.run.time_step:g} s) at {m.run.n_positions} "
            f"positions and {n_speeds} speed(s)")
    fixes = "raise the time step (--dt), shorten the Green's functions (run.greens_duration)"
    if memory > limits.memory:
        raise ParameterError(f"the Green's functions need about {memory / 2 ** 30:.3g} GiB of "
                             f"memory, more than the limit of {limits.memory / 2 ** 30:.3g} GiB: "
                             f"{what}; {fixes}, or raise the limit (Limits(memory=...), "
                             f"--max-memory)")
    if seconds > limits.seconds:
        raise ParameterError(f"the Green's functions would take about {seconds:.3g} s, more than "
                             f"the limit of {limits.seconds:g} s: {what}; {fixes}, or raise the "
                             f"limit (Limits(seconds=...), --max-time)")


def receptance_figure(path=None, *, model=None, frequencies=None):
    """Track point receptance at midspan and above a sleeper.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    frequencies : int or array_like, optional
        Number of log-spaced frequencies from 20 Hz to 3 kHz (default 400), or the
        frequencies [Hz] themselves.
    """
    from ..track.fe import TrackModel, pinned_pinned_frequency

    m = _model(model)
    if frequencies is None or np.isscalar(frequencies):
        n = 400 if frequencies is None else int(frequencies)
        if not 2 <= n <= 100_000:
            raise ParameterError(f"frequencies = {frequencies!r}: the number of frequencies is "
                                 f"outside the valid range [2, 100000]")
        f = np.geomspace(20.0, 3000.0, n)
    else:
        f = np.asarray(frequencies, dtype=float)
    tm = TrackModel(m.track)
    L = m.track.sleeper_spacing
    curves = [("midspan", tm.receptance(tm.origin + L / 2, f)),
              ("above a sleeper", tm.receptance(tm.origin, f))]
    marks = [(f"pinned-pinned {pinned_pinned_frequency(m.track):.0f} Hz",
              pinned_pinned_frequency(m.track))]
    return plotting.plot_receptance(f, curves, path=path, marks=marks)


# ---------------------------------------------------------------------------------- Fig. 6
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
    m = _paper_model(model)
    return sweep(m, speeds=speeds, positions=positions, flats=("rounded", "new"),
                 depths=[m.flat.depth], length=m.flat.length, workers=workers, client=client,
                 scheduler=scheduler, out=save, progress=progress, cache=cache, limits=limits,
                 overwrite=overwrite, track_loads=track_loads)


def _study_or_run(study, runner, grid_given, name, select=None):
    if study is not None:
        if grid_given:
            raise ParameterError("give either a finished study or grid options, not both")
        return _selected(_load_study(study, name), select, name)
    if select:
        raise ParameterError("select picks a variant of a finished study that varies model "
                             "fields: give the study as well (study=, --from) or leave "
                             "select out")
    return runner()


def _selected(ds, select, name, overlay=True):
    """The study ``ds`` with the variant ``select`` (:func:`wheelrail.studies.select_variant`);
    a figure that cannot overlay variants (``overlay`` False) refuses a study that still varies
    a field, naming its values."""
    if select:
        ds = select_variant(ds, select)
    left = [d for d in ds["max_force"].dims if d not in _STUDY_DIMS]
    if left and not overlay:
        key = left[0]
        values = ", ".join(f"{float(x):g}" for x in ds[key].values)
        raise ParameterError(f"the study varies {', '.join(left)}: figure {name} draws one "
                             f"variant; choose it with select={{{key!r}: value}} (--select "
                             f"{key}=VALUE, SI), VALUE one of {values}")
    return ds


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
    """
    if quantity not in FIG6_QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r}: not one of "
                             f"{', '.join(FIG6_QUANTITIES)}")
    grid = speeds is not None or positions is not None
    ds = _study_or_run(study, lambda: fig6_study(
        model, speeds=FIG6_SPEEDS if speeds is None else speeds,
        positions=40 if positions is None else positions, workers=workers, client=client,
        scheduler=scheduler, save=save, progress=progress, cache=cache, limits=limits,
        overwrite=overwrite, track_loads=quantity != "contact_force"), grid, "fig6", select)
    variants = study_variants(ds)
    fig = plotting.plot_study_speed(ds, path=path, quantity=quantity,
                                    variants=variants if variants[0][0] else None)
    fig.findings = fig6_findings(ds, quantity)
    return fig


def _local_extrema(x, y):
    """x of interior local maxima and minima of y (plateaus count once)."""
    maxima, minima = [], []
    for i in range(1, len(y) - 1):
        if y[i] > y[i - 1] and y[i] >= y[i + 1]:
            maxima.append(float(x[i]))
        if y[i] < y[i - 1] and y[i] <= y[i + 1]:
            minima.append(float(x[i]))
    return maxima, minima


def _crossings(x, d):
    """x where d changes sign, by linear interpolation between grid points."""
    out = []
    for i in range(len(d) - 1):
        if d[i] == 0.0:
            out.append(float(x[i]))
        elif d[i] * d[i + 1] < 0:
            out.append(float(x[i] + (x[i + 1] - x[i]) * d[i] / (d[i] - d[i + 1])))
    return out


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
    names = plotting._study_quantity(ds, quantity)[0] if quantity in FIG6_QUANTITIES else None
    if names is None:
        raise ParameterError(f"quantity = {quantity!r}: not one of "
                             f"{', '.join(FIG6_QUANTITIES)}")
    v = np.round(ds["speed"].values * 3.6, 9)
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
        mx, mn = _local_extrema(v, y)
        fl = float(env["first_loss_speed"].sel(flat=flat))
        unit = _curve_key(primary).rsplit("_", 1)[1]
        found = dict(local_max_kmh=mx, local_min_kmh=mn,
                     first_loss_kmh=None if math.isnan(fl) else round(fl * 3.6, 9))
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
        out["crossings_kmh"] = _crossings(v, d)
    return out


# ---------------------------------------------------------------------------------- Fig. 7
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
    limits : wheelrail.plan.checks.Limits, optional
        How much each run may take (:func:`wheelrail.plan.checks.check_resources`); every run
        is checked before the Green's functions are integrated.

    Returns
    -------
    list of xarray.Dataset
    """
    import warnings

    from ..plan.checks import check_model

    m = _paper_model(model).replace(kind="rounded", impact_position=float(impact_position))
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
    return [f"({letters[i]}) {ds.attrs['run_speed'] * 3.6:.0f} km/h" for i, ds in enumerate(results)]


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
    limits : wheelrail.plan.checks.Limits, optional
        See :func:`fig7_results`.
    """
    results = fig7_results(model, speeds=speeds, impact_position=impact_position, cache=cache,
                           limits=limits)
    x_imp = results[0].attrs["x_impact"]
    end = max(float(ds["x"].values[-1]) for ds in results)
    fig = plotting.plot_results_side_by_side(results, path=path, titles=_titles(results),
                                             xlim=(x_imp - 0.4, end))
    fig.findings = fig7_findings(results)
    return fig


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


# ---------------------------------------------------------------------------------- Fig. 8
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
    limits : wheelrail.plan.checks.Limits, optional
        See :func:`fig7_results`.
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
    fig.findings = fig7_findings(results)
    return fig


# ---------------------------------------------------------------------------------- Fig. 9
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
    m = _paper_model(model)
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
    """
    grid = depths is not None or speeds is not None or positions is not None
    ds = _study_or_run(study, lambda: fig9_study(
        model, depths=FIG9_DEPTHS if depths is None else depths,
        speeds=(100 * KMH,) if speeds is None else speeds,
        positions=40 if positions is None else positions, workers=workers, client=client,
        scheduler=scheduler, save=save, progress=progress, cache=cache, limits=limits,
        overwrite=overwrite), grid, "fig9", select)
    ds = _selected(ds, None, "fig9", overlay=False)
    fig = plotting.plot_study_depth(ds, path=path)
    fig.findings = fig9_findings(ds)
    return fig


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
        out["crossings_mm"] = _crossings(d, diff)
        out["rounded_above_mm"] = [float(x) for x in d[diff > 0]]
    return out


# ---------------------------------------------------------------------------------- map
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
    """
    ds = _selected(_load_study(study, "map"), select, "map", overlay=False)
    findings = None if limit is None else map_findings(ds, limit)
    status = None if findings is None else {
        k: v["status"] for k, v in findings.items() if isinstance(v, dict)}
    fig = plotting.plot_study_map(ds, path=path, limit=limit, limit_status=status)
    if findings is not None:
        fig.findings = findings
    return fig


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
    v = np.round(lim["speed"].values * 3.6, 9)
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


# ---------------------------------------------------------------------------------- loads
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
    limits : wheelrail.plan.checks.Limits, optional
        How much the run may take (:func:`wheelrail.plan.checks.check_resources`).

    Returns
    -------
    matplotlib.figure.Figure
        With ``findings`` (:func:`track_loads_findings`).
    """
    speeds = list(np.atleast_1d(speeds))
    if len(speeds) != 1:
        raise ParameterError(f"figure track-loads draws one run: give one speed, got "
                             f"{len(speeds)}")
    m = _model(model).replace(speed=float(speeds[0]), impact_position=float(impact_position))
    spec = TrackLoads(sleepers=None if sleepers is None else tuple(np.atleast_1d(sleepers)))
    s, _ = spec.resolve(m)
    L = m.track.sleeper_spacing
    reach = float(s.max()) + 0.5 * L - m.run.impact_position * L
    if reach > m.run.run_out:
        m = m.replace(run_out=reach)
    ds = simulate(m, track_loads=spec, cache=cache, limits=limits)
    fig = plotting.plot_track_loads(ds, path=path)
    fig.findings = track_loads_findings(ds)
    return fig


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


# ---------------------------------------------------------------------------------- dispatch
# ---------------------------------------------------------------------------------- contact models
#: the series of the ``contact-models`` figure: label -> (Contact.model, Flat.mapping), each
#: contact model's own (:attr:`wheelrail.contact.base.ContactLaw.series`)
CONTACT_SERIES = {s.key: (law.name, s.mapping.value) for law in CONTACT_LAWS.values()
                  for s in law.series}


def contact_models_model(model=None, series="winkler time-preserving") -> Model:
    """The base model of one series of :data:`CONTACT_SERIES`.

    The contact model and the flat's mapping of the series (the models on the true wheel take
    no mapping: ``time-preserving``); for the half-space the window widened for a new flat
    of the model's depth on the true wheel (:func:`wheelrail.contact.rules.widen_window`).

    Parameters
    ----------
    model : Model, optional
    series : str
        A key of :data:`CONTACT_SERIES`.
    """
    if series not in CONTACT_SERIES:
        raise ParameterError(f"series = {series!r}: not one of {list(CONTACT_SERIES)}")
    base = _model(model)
    contact_model, mapping = CONTACT_SERIES[series]
    flat = dataclasses.replace(base.flat, mapping=mapping)
    contact = widen_window(dataclasses.replace(base.contact, model=contact_model), [flat.depth],
                           base.wheel.radius, only_if_too_short=True)
    return base.replace(contact=contact, flat=flat)


def contact_models_study(model=None, *, speeds=FIG6_SPEEDS, positions=40, workers=None,
                         client=None, scheduler=None, save=None, progress=True, cache=True,
                         limits=None, overwrite=False):
    """The Figure 6 study (:func:`fig6_study`) for every series of :data:`CONTACT_SERIES`.

    Parameters
    ----------
    model : Model, optional
        Base model (default: the paper's flats, 0.9 mm deep, rounded 100 mm long).
    speeds : sequence of float, m/s
    positions : int or sequence of float, -
    workers, client, scheduler, progress, cache, limits, overwrite
        See :func:`wheelrail.studies.sweep`.
    save : str or Path, optional
        NetCDF file of the combined study; each series' study is kept beside it as
        ``<stem>-<series>.nc`` (resumable, :func:`wheelrail.studies.sweep`).

    Returns
    -------
    xarray.Dataset
        The studies over (contact, flat, depth, speed, position), ``contact`` the series'
        labels.
    """
    import xarray as xr

    from ..results.dataset import netcdf_encoding

    parts = []
    for label in CONTACT_SERIES:
        part = None
        if save is not None:
            part = Path(save).with_name(f"{Path(save).stem}-{label.replace(' ', '-')}.nc")
        ds = fig6_study(contact_models_model(model, label), speeds=speeds, positions=positions,
                        workers=workers, client=client, scheduler=scheduler, save=part,
                        progress=progress, cache=cache, limits=limits, overwrite=overwrite)
        parts.append(ds.expand_dims(contact=[label]))
    out = xr.concat(parts, "contact", combine_attrs="drop_conflicts")
    out.attrs["title"] = "wheelrail contact models: Figure 6 for each contact model"
    if save is not None:
        out.to_netcdf(save, engine="netcdf4", encoding=netcdf_encoding(out))
    return out


#: the speed bands [km/h] of the contact models' deviation from the half-space
SPEED_BANDS_KMH = ((20, 60), (70, 120), (130, 200))


def contact_models_findings(ds) -> dict:
    """Per series and flat type: the highest maximum force over the positions at each speed
    [kN], its largest value and speed, the first speed with loss of contact, and (when the
    study holds the half-space) its deviation from the half-space's per speed band of
    :data:`SPEED_BANDS_KMH`: ``vs_halfspace_pct = {"20-60 km/h": [mean, lowest, highest]}``
    of 100 (F / F_halfspace - 1) over the band's speeds.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`contact_models_study`.
    """
    v = np.round(ds["speed"].values * 3.6, 9)
    out = dict(speeds_kmh=[float(x) for x in v])
    for label in ds["contact"].values:
        env = envelopes(ds.sel(contact=label, drop=True)).isel(depth=0)
        per = {}
        for flat in env["flat"].values:
            e = env.sel(flat=flat)
            y = e["max_force"].values / 1e3
            fl = float(e["first_loss_speed"])
            i = int(np.argmax(y))
            per[str(flat)] = dict(max_force_kN=[float(f) for f in y], peak_kN=float(y[i]),
                                  peak_kmh=float(v[i]),
                                  first_loss_kmh=None if math.isnan(fl) else round(fl * 3.6, 9))
        out[str(label)] = per
    reference = reference_law().series[0].key
    if reference in out:
        for label, per in out.items():
            if label in ("speeds_kmh", reference) or not isinstance(per, dict):
                continue
            for flat, d in per.items():
                ref = np.asarray(out[reference][flat]["max_force_kN"])
                dev = 100 * (np.asarray(d["max_force_kN"]) / ref - 1)
                bands = {}
                for lo, hi in SPEED_BANDS_KMH:
                    sel = (v >= lo - 1e-9) & (v <= hi + 1e-9)
                    if sel.any():
                        bands[f"{lo}-{hi} km/h"] = [round(float(dev[sel].mean()), 1),
                                                    round(float(dev[sel].min()), 1),
                                                    round(float(dev[sel].max()), 1)]
                d["vs_halfspace_pct"] = bands
    return out


def _load_contact_models(study):
    """A finished contact-models study: the Dataset, or read from its NetCDF file."""
    if isinstance(study, (str, Path)):
        import xarray as xr

        where = str(study)
        try:
            with xr.open_dataset(study) as f:
                ds = f.load()
        except (ValueError, OSError) as exc:
            if isinstance(exc, (FileNotFoundError, PermissionError, IsADirectoryError)):
                raise                        # missing or unreadable: the file system's error
            raise ParameterError(f"{where} is not a NetCDF file that wheelrail can read "
                                 f"({type(exc).__name__}); give the study of 'wheelrail figure "
                                 f"contact-models --save FILE.nc'") from None
    else:
        ds, where = study, "the study"
    if "contact" not in ds.dims or "max_force" not in ds or "speed" not in ds.dims:
        raise ParameterError(f"{where} is not a contact-models study (dimensions contact, flat, "
                             f"depth, speed, position: 'wheelrail figure contact-models "
                             f"--save FILE.nc')")
    return ds


def contact_models_figure(path=None, *, model=None, study=None, speeds=None, positions=None,
                          workers=None, client=None, scheduler=None, save=None, progress=True,
                          cache=True, limits=None, overwrite=False):
    """Figure 6 for each contact model, both mappings of the bedding, one panel per flat type.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    study : xarray.Dataset or path, optional
        A finished study (:func:`contact_models_study`, ``--save``); otherwise it is run.
    speeds : sequence of float, m/s, optional
        Default :data:`FIG6_SPEEDS`.
    positions : int or sequence of float, -, optional
        Default 40.
    workers, client, scheduler, save, progress, cache, limits, overwrite
        See :func:`contact_models_study`.
    """
    if study is not None:
        if speeds is not None or positions is not None:
            raise ParameterError("give either a finished study or grid options, not both")
        ds = _load_contact_models(study)
    else:
        ds = contact_models_study(
            model, speeds=FIG6_SPEEDS if speeds is None else speeds,
            positions=40 if positions is None else positions, workers=workers, client=client,
            scheduler=scheduler, save=save, progress=progress, cache=cache, limits=limits,
            overwrite=overwrite)
    fig = plotting.plot_contact_models(ds, path=path)
    fig.findings = contact_models_findings(ds)
    return fig


_FUNCTIONS = {
    FigureName.GREENS: greens_figure,
    FigureName.RECEPTANCE: receptance_figure,
    FigureName.FIG6: fig6,
    FigureName.FIG7: fig7,
    FigureName.FIG8: fig8,
    FigureName.FIG9: fig9,
    FigureName.MAP: map_figure,
    FigureName.TRACK_LOADS: track_loads_figure,
    FigureName.CONTACT_MODELS: contact_models_figure,
}

#: options that a figure without them silently ignores (they change nothing it draws)
_OPTIONAL = {"progress", "cache"}


def _figure_name(name) -> FigureName:
    try:
        return FigureName(name)
    except ValueError:
        raise ParameterError(f"unknown figure {name!r}; choose from {[f.value for f in FigureName]}") from None


def figure_options(name) -> set:
    """The keyword options that the figure ``name`` (see :class:`FigureName`) takes.

    Parameters
    ----------
    name : str or FigureName
    """
    return set(inspect.signature(_FUNCTIONS[_figure_name(name)]).parameters) - {"path"}


def make_figure(name, path=None, **options):
    """Draw the figure ``name`` (see :class:`FigureName`) and save it to ``path``.

    Options that are None are left at the figure's default; ``progress`` and ``cache`` are
    passed only to figures that take them; any other option a figure does not take is an
    error.

    Returns
    -------
    matplotlib.figure.Figure
        With the attribute ``findings`` (dict) where the figure has any.
    """
    key = _figure_name(name)
    fn = _FUNCTIONS[key]
    accepted = figure_options(key)
    given = {k: v for k, v in options.items() if v is not None}
    bad = sorted(k for k in given if k not in accepted and k not in _OPTIONAL)
    if bad:
        raise ParameterError(f"figure {key.value} does not take the option(s) {bad}; it takes "
                         f"{sorted(accepted)}")
    kwargs = {k: v for k, v in given.items() if k in accepted}
    return fn(path, **kwargs)
