"""Figure 6 for each contact model: the Winkler bedding with both mappings of the flat, the
two Hertz springs and the elastic half-space, one panel per flat type."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..contact.registry import CONTACT_LAWS, reference_law
from ..contact.rules import widen_window
from ..errors import ParameterError
from ..model.parameters import Model
from ..model.units import KMH_PER_M_S
from ..studies import envelopes
from . import study_plots
from .common import default_model
from .fig6_speed import FIG6_SPEEDS, fig6_study
from .result import FigureResult

__all__ = ["CONTACT_SERIES", "SPEED_BANDS_KMH", "contact_models_model", "contact_models_study",
           "contact_models_findings", "contact_models_figure"]


#: the series of the ``contact-models`` figure: label -> (Contact.model, Flat.mapping)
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
    base = default_model(model)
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
    v = np.round(ds["speed"].values * KMH_PER_M_S, 9)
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
                                  first_loss_kmh=None if math.isnan(fl)
                                  else round(fl * KMH_PER_M_S, 9))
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

    Returns
    -------
    FigureResult
        The figure and its findings (:func:`contact_models_findings`).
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
    fig = study_plots.plot_contact_models(ds, path=path)
    return FigureResult(fig, contact_models_findings(ds))
