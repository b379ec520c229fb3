"""What a run of a parameter study gives, what makes it plausible, and the checksums of a
finished study.

Every run gives four numbers (:data:`RESULT_VARIABLES`): the maximum and minimum contact
force [N], whether contact was lost (bool; 0/1 in a sidecar) and the wheel-centre position
of the maximum [m] (x = 0 at a sleeper); a study with track loads four more
(:data:`TRACK_LOAD_RESULTS`): the highest and lowest rail-seat (pad) force [N], the highest
ballast force [N] over its sleepers and the highest rail bending moment [N m] over its rail
points, each over the whole run.  Such a study also holds the static values of those loads
(:data:`STATIC_LOAD_VARIABLES`, over the varied dimensions only).  The numbers are those of
the wheel with the main flat (the first of one wheel): a study of one wheel names it by the
scalar coordinates ``wheel`` (1) and ``wheel_offset`` (0 m), and its checksum covers them as
it covers every coordinate.

A study of a vehicle of several wheels (``Model.vehicle``, :mod:`wheelrail.model.vehicle`)
stores the same four numbers of every wheel too (:data:`WHEEL_RESULTS`, each over the
study's dimensions and ``wheel``, whose coordinates are ``wheel`` (1 .. N) and
``wheel_offset`` [m], over ``wheel`` and any varied vehicle field that moves the wheels):
``max_force_wheel``, ``min_force_wheel``, ``loss_of_contact_wheel`` and
``x_max_force_wheel`` (that wheel's own centre position at its maximum, x = 0 at a
sleeper); ``max_force`` ... remain the main wheel's (``attrs["flat_wheel"]``), so that
``ds.max_force`` equals ``ds.max_force_wheel.sel(wheel=flat_wheel)``.

* :func:`result_names`: the numbers of one run of a study;
* :func:`force_limits`, :func:`check_results`: what a stored run's numbers must satisfy
  (types, finite, 0 <= min <= max <= the model's force limit, loss of contact exactly where
  the minimum is 0);
* :func:`study_checksum`, :func:`attrs_checksum`, :func:`check_study`: the checksums of a
  finished study's numbers and coordinates and of its other attributes;
* :func:`canonical_json`: the compact sorted JSON that the checksums hash.
"""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import xarray as xr

from ..assembly.assemble import FORCE_LIMIT_FACTOR
from ..model.parameters import Model
from ..results.dataset import force_extrema
from .grid import StudyGrid

__all__ = ["RESULT_VARIABLES", "TRACK_LOAD_RESULTS", "WHEEL_RESULTS", "run_results", "STATIC_LOAD_VARIABLES", "result_names",
           "force_limits", "check_results", "canonical_json", "study_checksum",
           "attrs_checksum", "check_study"]

#: the per-run results, in the order of a sidecar line's ``r`` field
RESULT_VARIABLES = ("max_force", "min_force", "loss_of_contact", "x_max_force")

#: the per-run track-load results of a study with track loads, after
#: :data:`RESULT_VARIABLES` in a sidecar line's ``r`` field: name -> (units, long name)
TRACK_LOAD_RESULTS = {
    "max_pad_force": ("N", "maximum rail-seat (pad) force of the run over its sleepers, "
                           "compression positive"),
    "min_pad_force": ("N", "minimum rail-seat (pad) force of the run over its sleepers "
                           "(negative: the pad in tension)"),
    "max_ballast_force": ("N", "maximum ballast force of the run over its sleepers, "
                               "compression positive"),
    "max_bending_moment": ("N m", "maximum rail bending moment of the run over its rail "
                                  "points, sagging positive"),
}

#: the static loads of a study with track loads (over its varied dimensions): name ->
#: (quantity of :func:`wheelrail.track.loads.static_loads`, units, long name); each the
#: highest over the study's points of the static value under the preload above the point
STATIC_LOAD_VARIABLES = {
    "static_pad_force": ("pad_force", "N", "static rail-seat (pad) force under the preload "
                                           "above the sleeper (highest over the sleepers)"),
    "static_ballast_force": ("ballast_force", "N", "static ballast force under the preload "
                                                   "above the sleeper (highest over the "
                                                   "sleepers)"),
    "static_bending_moment": ("bending_moment", "N m", "static rail bending moment under the "
                                                       "preload above the point (highest "
                                                       "over the rail points)"),
}


#: the per-wheel results of a study of several wheels, after :data:`RESULT_VARIABLES` (and
#: :data:`TRACK_LOAD_RESULTS`) in a sidecar line's ``r`` field, N numbers each (one a wheel,
#: in the order of ``wheel``): name -> (units, long name); over (*study dims, wheel)
WHEEL_RESULTS = {
    "max_force_wheel": ("N", "maximum contact force of each wheel in the run"),
    "min_force_wheel": ("N", "minimum contact force of each wheel in the run"),
    "loss_of_contact_wheel": (None, "contact force of each wheel zero at some time step"),
    "x_max_force_wheel": ("m", "the wheel's own centre position at its maximum force (x = 0 "
                               "at a sleeper)"),
}


def result_names(grid: StudyGrid) -> tuple:
    """The numbers of one run of the study: :data:`RESULT_VARIABLES`, with track loads
    :data:`TRACK_LOAD_RESULTS`, with several wheels :data:`WHEEL_RESULTS` (N values each).

    Parameters
    ----------
    grid : StudyGrid
    """
    names = RESULT_VARIABLES
    if grid.track_loads is not None:
        names = names + tuple(TRACK_LOAD_RESULTS)
    if grid.n_wheels > 1:
        names = names + tuple(WHEEL_RESULTS)
    return names


def run_results(model: Model, force, x) -> tuple:
    """The contact-force numbers of one run (:data:`RESULT_VARIABLES`, then with several
    wheels :data:`WHEEL_RESULTS`): the one rule of every backend.

    Parameters
    ----------
    model : Model
        The run's model (its vehicle: the wheel with the main flat, the offsets).
    force : ndarray (n_steps, n_wheels), N
        Contact force of each wheel (:func:`wheelrail.solvers.fast.contact_forces`).
    x : ndarray (n_steps,), m
        Centre position of the wheel with the main flat.

    Returns
    -------
    tuple
        max_force [N], min_force [N], loss_of_contact, x_max_force [m] of the main wheel
        (:func:`wheelrail.results.dataset.force_extrema`); with several wheels followed by
        four tuples of N values: each wheel's maximum and minimum [N], loss of contact and
        own centre position at its maximum [m] (x plus its offset from the main wheel).
    """
    force = np.asarray(force)
    main = force_extrema(force[:, model.vehicle.flat_wheel - 1], x)
    if force.shape[1] == 1:
        return main
    per = [force_extrema(force[:, k], np.asarray(x) + d)
           for k, d in enumerate(model.vehicle.relative_offsets)]
    return (*main, *(tuple(p[j] for p in per) for j in range(4)))


# ---------------------------------------------------------------------------------- checks
def force_limits(grid: StudyGrid, model: Model):
    """The force limit [N] of every run: FORCE_LIMIT_FACTOR times its preload (a float, or
    an array that broadcasts to ``grid.shape`` when the preload is varied).

    A run whose force leaves [0, limit] stops as numerically unstable, so no stored maximum
    exceeds it.

    Parameters
    ----------
    grid : StudyGrid
    model : Model
        The base model (its preload [N] where the grid does not vary it).
    """
    if "wheel.preload" not in grid.vary_keys:
        return FORCE_LIMIT_FACTOR * float(model.wheel.preload)
    k = grid.vary_keys.index("wheel.preload")
    shape = [1] * len(grid.shape)
    shape[4 + k] = -1
    values = np.array(grid.vary[k][1], dtype=float)
    return FORCE_LIMIT_FACTOR * values.reshape(shape)


def check_results(max_force, min_force, loss_of_contact, x_max_force,
                  force_limit=math.inf, *, track_loads=None, wheels=None) -> str | None:
    """What is wrong with stored run results, or None when they are plausible.

    The contact force is a sum of spring forces k dx max(0, ...) >= 0 and the kernels stop a
    run whose force leaves [0, force_limit], so a run's results satisfy: all finite,
    0 <= min_force <= max_force <= force_limit, and loss of contact (the force reached 0)
    exactly where min_force == 0.  The track loads of a run are finite and its lowest pad
    force is not above its highest (the pad can be in tension: no sign is implied).

    Parameters
    ----------
    max_force, min_force : float or ndarray, N
    loss_of_contact : bool or ndarray of bool
    x_max_force : float or ndarray, m
    force_limit : float or ndarray, N
        The model's force limit (:data:`wheelrail.assembly.assemble.FORCE_LIMIT_FACTOR` times the
        preload), broadcast against the others.
    track_loads : sequence of 4 floats or ndarrays, optional
        ``max_pad_force`` [N], ``min_pad_force`` [N], ``max_ballast_force`` [N] and
        ``max_bending_moment`` [N m] (:data:`TRACK_LOAD_RESULTS`) of a study with track
        loads.
    wheels : sequence of 4 sequences or ndarrays, optional
        The per-wheel numbers of :data:`WHEEL_RESULTS` of a study of several wheels (one run:
        four tuples of N values; a study: arrays whose last axis is ``wheel``), each wheel
        under the rules of the main wheel's.

    Returns
    -------
    str or None
        The first problem found, e.g. ``"min_force -5 N < 0"``; None if there is none.
    """
    why = _check_forces(max_force, min_force, loss_of_contact, x_max_force, force_limit)
    if why is None and track_loads is not None:
        why = _check_loads(*track_loads)
    if why is None and wheels is not None:
        why = _check_wheels(wheels, force_limit)
    return why


def _check_wheels(wheels, force_limit) -> str | None:
    """The per-wheel rules of :func:`check_results`: each wheel's numbers those of a run."""
    if any(isinstance(a, np.ndarray) for a in wheels):
        lim = np.asarray(force_limit, dtype=float)[..., None]
        why = _check_forces(*wheels, lim)
    else:
        why = None
        if len({len(a) for a in wheels}) != 1:
            return "the per-wheel results have different numbers of wheels"
        for k, values in enumerate(zip(*wheels)):
            why = _check_run(*values, force_limit)
            if why is not None:
                why = f"wheel {k + 1}: {why}"
                break
    return None if why is None else f"{why} (per wheel: *_wheel)"


def _check_loads(max_pad, min_pad, max_ballast, max_moment) -> str | None:
    """The track-load rules of :func:`check_results`: finite, min_pad <= max_pad."""
    values = dict(zip(TRACK_LOAD_RESULTS, (max_pad, min_pad, max_ballast, max_moment)))
    if not any(isinstance(v, np.ndarray) for v in values.values()):
        for name, v in values.items():            # one run's numbers: no numpy (fast)
            if not math.isfinite(v):
                return f"{name} {float(v)!r} is not finite"
        if min_pad > max_pad:
            return f"min_pad_force {min_pad:g} N > max_pad_force {max_pad:g} N"
        return None
    for name, v in values.items():
        bad = ~np.isfinite(np.asarray(v, dtype=float))
        if bad.any():
            at = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
            where = f" at {tuple(int(j) for j in at)}" if bad.ndim else ""
            return f"{name} {float(np.asarray(v, dtype=float)[at])!r} is not finite{where}"
    hi, lo = np.asarray(max_pad, dtype=float), np.asarray(min_pad, dtype=float)
    bad = lo > hi
    if bad.any():
        at = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        where = f" at {tuple(int(j) for j in at)}" if bad.ndim else ""
        return (f"min_pad_force {float(lo[at]):g} N > max_pad_force {float(hi[at]):g} "
                f"N{where}")
    return None


def _check_forces(max_force, min_force, loss_of_contact, x_max_force,
                  force_limit=math.inf) -> str | None:
    """The contact-force rules of :func:`check_results`."""
    args = (max_force, min_force, loss_of_contact, x_max_force, force_limit)
    if not any(isinstance(a, np.ndarray) for a in args):
        return _check_run(*args)
    mx, mn, xm = (np.asarray(a, dtype=float) for a in (max_force, min_force, x_max_force))
    loss = np.asarray(loss_of_contact)
    if loss.dtype != bool:
        return f"loss_of_contact has dtype {loss.dtype}, not bool"
    lim = np.broadcast_to(np.asarray(force_limit, dtype=float), mx.shape)

    def first(bad, text):
        i = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        at = f" at {tuple(int(j) for j in i)}" if bad.ndim else ""
        return text(i) + at

    for name, a in (("max_force", mx), ("min_force", mn), ("x_max_force", xm)):
        bad = ~np.isfinite(a)
        if bad.any():
            return first(bad, lambda i, a=a, name=name: f"{name} {float(a[i])!r} is not finite")
    checks = (
        (mn < 0, lambda i: f"min_force {float(mn[i]):g} N < 0"),
        (mn > mx, lambda i: f"min_force {float(mn[i]):g} N > max_force {float(mx[i]):g} N"),
        (mx > lim, lambda i: f"max_force {float(mx[i]):g} N above the force limit "
                             f"{float(lim[i]):g} N of the model"),
        (loss != (mn == 0), lambda i: f"loss_of_contact {bool(loss[i])} with min_force "
                                      f"{float(mn[i]):g} N"),
    )
    for bad, text in checks:
        bad = np.asarray(bad)
        if bad.any():
            return first(bad, text)
    return None


def _check_run(mx, mn, loss, xm, limit) -> str | None:
    """:func:`check_results` of one run's plain numbers (the same rules, without numpy: a
    sidecar of 10^7 runs is checked run by run)."""
    if not isinstance(loss, (bool, np.bool_)):
        return f"loss_of_contact has type {type(loss).__name__}, not bool"
    for name, v in (("max_force", mx), ("min_force", mn), ("x_max_force", xm)):
        if not math.isfinite(v):
            return f"{name} {float(v)!r} is not finite"
    if mn < 0:
        return f"min_force {mn:g} N < 0"
    if mn > mx:
        return f"min_force {mn:g} N > max_force {mx:g} N"
    if mx > limit:
        return f"max_force {mx:g} N above the force limit {float(limit):g} N of the model"
    if bool(loss) != (mn == 0):
        return f"loss_of_contact {bool(loss)} with min_force {mn:g} N"
    return None


# ---------------------------------------------------------------------------------- checksums
def canonical_json(obj) -> str:
    """Compact JSON with sorted keys and no NaN (ValueError): the text the checksums hash.

    Parameters
    ----------
    obj : JSON-serialisable object
    """
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _canonical_bytes(values: np.ndarray) -> bytes:
    """The bytes of an array as :func:`study_checksum` hashes them (NetCDF round trips
    keep them): little-endian float64 (NaN canonical), int64, uint8 for bool, JSON text."""
    a = np.asarray(values)
    if a.dtype == bool:
        return a.astype(np.uint8).tobytes()
    if a.dtype.kind in "iu":
        return a.astype("<i8").tobytes()
    if a.dtype.kind == "f":
        a = a.astype("<f8")
        return np.where(np.isnan(a), np.nan, a).astype("<f8").tobytes()
    return canonical_json([str(x) for x in a.ravel().tolist()]).encode()


def study_checksum(ds: xr.Dataset) -> str:
    """Checksum [hex] of a study's numbers: its result variables (with track loads, those of
    :data:`TRACK_LOAD_RESULTS` and :data:`STATIC_LOAD_VARIABLES` too, with several wheels
    :data:`WHEEL_RESULTS`) and its coordinates
    (names, dimensions, values) and its ``study_key`` (the ``study_checksum`` attribute of
    a study).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep`.
    """
    h = hashlib.sha256(str(ds.attrs.get("study_key", "")).encode())
    loads = [n for n in (*TRACK_LOAD_RESULTS, *STATIC_LOAD_VARIABLES, *WHEEL_RESULTS)
             if n in ds.variables]
    for name in [*RESULT_VARIABLES, *loads, *sorted(str(c) for c in ds.coords)]:
        if name not in ds.variables:
            h.update(f"|{name}:missing".encode())
            continue
        var = ds.variables[name]
        h.update(f"|{name}:{','.join(map(str, var.dims))}:{var.shape}:".encode())
        h.update(_canonical_bytes(var.values))
    return h.hexdigest()


#: the attributes that :func:`attrs_checksum` leaves out (the checksums themselves)
_CHECKSUM_ATTRS = ("study_checksum", "attrs_checksum")


def _attr_bytes(value) -> bytes:
    """The bytes of an attribute as :func:`attrs_checksum` hashes them (NetCDF round trips
    keep them: a list comes back as an array, one of length 1 as a scalar)."""
    if isinstance(value, str):
        return b"s" + value.encode()
    a = np.atleast_1d(np.asarray(value)).ravel()
    if a.dtype.kind in "US":
        return b"s" + canonical_json([str(x) for x in a.tolist()]).encode()
    return b"n" + _canonical_bytes(a.astype(float) if a.dtype.kind in "iub" else a)


def attrs_checksum(ds: xr.Dataset) -> str:
    """Checksum [hex] of a study's attributes but its two checksums: the model's parameters,
    the static force, the track-load points, the timings (``attrs_checksum`` attribute).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep`.
    """
    h = hashlib.sha256()
    for name in sorted(str(k) for k in ds.attrs):
        if name not in _CHECKSUM_ATTRS:
            h.update(f"|{name}:".encode())
            h.update(_attr_bytes(ds.attrs[name]))
    return h.hexdigest()


def check_study(ds: xr.Dataset) -> str | None:
    """What is wrong with a stored study's checksums, or None when its numbers, coordinates
    and attributes are those it was written with (:func:`study_checksum`,
    :func:`attrs_checksum`).

    A study without ``attrs_checksum`` (written by wheelrail 0.1.0 before its attributes
    were covered) is refused: its attributes (the static force drawn as the static line,
    the model) cannot be trusted.

    Parameters
    ----------
    ds : xarray.Dataset
        A study read from a file.
    """
    stored = ds.attrs.get("study_checksum")
    if stored is None:
        return "it carries no checksum (study_checksum)"
    if stored != study_checksum(ds):
        return "its numbers do not match their checksum"
    stored = ds.attrs.get("attrs_checksum")
    if stored is None:
        return ("it carries no checksum of its attributes (attrs_checksum: written by an "
                "older wheelrail); run the study again")
    if stored != attrs_checksum(ds):
        return "its attributes (model, static force) do not match their checksum"
    return None

