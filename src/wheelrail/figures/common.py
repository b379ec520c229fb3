"""What the figures share: their default models, finished studies read and checked, one
variant chosen of a study that varies model fields, and the helpers of their findings."""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError
from ..model.parameters import Model
from ..studies import check_study, select_variant

__all__ = [
    "PAPER_FIGURES",
    "STUDY_DIMS",
    "default_model",
    "paper_model",
    "check_stored",
    "load_study",
    "study_or_run",
    "one_variant",
    "local_extrema",
    "crossings",
]

#: the figures of the paper, drawn with its settings (:meth:`Model.paper`) unless a model is
#: given
PAPER_FIGURES = ("fig6", "fig7", "fig8", "fig9")

#: the dimensions of a study (:func:`wheelrail.studies.sweep`)
STUDY_DIMS = ("flat", "depth", "speed", "position")


def default_model(model):
    """The default :class:`Model` unless ``model`` is given.

    Parameters
    ----------
    model : Model, optional
    """
    return Model() if model is None else model


def paper_model(model):
    """The paper's model (preset ``paper``, :meth:`Model.paper`) unless ``model`` is given.

    Parameters
    ----------
    model : Model, optional
    """
    return Model.paper() if model is None else model


def check_stored(ds, where: str) -> None:
    """ParameterError when a study read from ``where`` fails its checksums
    (:func:`wheelrail.studies.check_study`): altered numbers or attributes are not drawn.

    Parameters
    ----------
    ds : xarray.Dataset
        What the file holds (anything but a study passes: the caller says what it holds).
    where : str
        The file, for the message.
    """
    if "max_force" not in ds.data_vars or "study_key" not in ds.attrs:
        return                               # not a study: the caller says what it holds
    why = check_study(ds)
    if why is not None:
        raise ParameterError(f"{where} holds a study, but {why}: it is not drawn; run the study "
                             f"again (wheelrail sweep --out FILE.nc)")


def load_study(study, name: str):
    """A finished study for the figure ``name`` (fig6: over speed; fig9: over depth at one
    speed): the Dataset itself, or read from a NetCDF file; ParameterError naming the file
    and what it holds when it is not such a study.

    Parameters
    ----------
    study : xarray.Dataset, str or Path
        The study, or its NetCDF file (checked by :func:`check_stored`).
    name : str
        The figure that draws it (``"fig6"``, ``"fig9"``, ``"map"``), for the checks and the
        messages.
    """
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
        check_stored(study, where)
    missing = [d for d in STUDY_DIMS if d not in study.dims]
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


def study_or_run(study, runner, grid_given, name, select=None):
    """The finished ``study`` (:func:`load_study`, its variant ``select``:
    :func:`one_variant`), or else the study that ``runner()`` runs.

    Parameters
    ----------
    study : xarray.Dataset, str or Path, optional
        A finished study; None runs it.
    runner : callable
        Runs the study (no arguments) and returns it.
    grid_given : bool
        Whether the caller chose a grid (speeds, positions, depths): refused with a study.
    name : str
        The figure, for the messages.
    select : mapping of str to float, SI, optional
        The variant of a finished study that varies model fields.
    """
    if study is not None:
        if grid_given:
            raise ParameterError("give either a finished study or grid options, not both")
        return one_variant(load_study(study, name), select, name)
    if select:
        raise ParameterError("select picks a variant of a finished study that varies model "
                             "fields: give the study as well (study=, --from) or leave "
                             "select out")
    return runner()


def one_variant(ds, select, name, overlay=True):
    """The study ``ds`` with the variant ``select`` (:func:`wheelrail.studies.select_variant`);
    a figure that cannot overlay variants (``overlay`` False) refuses a study that still varies
    a field, naming its values.

    Parameters
    ----------
    ds : xarray.Dataset
        A study (:func:`wheelrail.studies.sweep`).
    select : mapping of str to float, SI, optional
        The values of the varied fields, ``{"track.pad_stiffness": 200e6}``.
    name : str
        The figure, for the message.
    overlay : bool
        Whether the figure can overlay the variants of a study that still varies a field.
    """
    if select:
        ds = select_variant(ds, select)
    left = [d for d in ds["max_force"].dims if d not in STUDY_DIMS]
    if left and not overlay:
        key = left[0]
        values = ", ".join(f"{float(x):g}" for x in ds[key].values)
        raise ParameterError(f"the study varies {', '.join(left)}: figure {name} draws one "
                             f"variant; choose it with select={{{key!r}: value}} (--select "
                             f"{key}=VALUE, SI), VALUE one of {values}")
    return ds


def local_extrema(x, y):
    """The x of the interior local maxima and minima of y (plateaus count once).

    Parameters
    ----------
    x : array_like, shape (n,)
        The grid, in the caller's unit (km/h, mm).
    y : array_like, shape (n,)
        The values on it.

    Returns
    -------
    maxima, minima : list of float
    """
    maxima, minima = [], []
    for i in range(1, len(y) - 1):
        if y[i] > y[i - 1] and y[i] >= y[i + 1]:
            maxima.append(float(x[i]))
        if y[i] < y[i - 1] and y[i] <= y[i + 1]:
            minima.append(float(x[i]))
    return maxima, minima


def crossings(x, d):
    """The x where d changes sign, by linear interpolation between grid points.

    Parameters
    ----------
    x : array_like, shape (n,)
        The grid, in the caller's unit (km/h, mm).
    d : array_like, shape (n,)
        A difference of two curves on it.

    Returns
    -------
    list of float
    """
    out = []
    for i in range(len(d) - 1):
        if d[i] == 0.0:
            out.append(float(x[i]))
        elif d[i] * d[i + 1] < 0:
            out.append(float(x[i] + (x[i + 1] - x[i]) * d[i] / (d[i] - d[i + 1])))
    return out

