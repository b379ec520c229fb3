"""The wheels of a result: their coordinates, the wheel with the main flat, their figures.

A one-wheel result holds the per-wheel variables (:data:`PER_WHEEL_VARIABLES`) over
``time`` with the scalar coordinates ``wheel`` (1) and ``wheel_offset`` (0 m); a result of
several wheels holds them over ``(time, wheel)`` with ``wheel`` counted from 1 and
``wheel_offset`` [m] along the rail from the first wheel (negative behind it), and
``attrs["flat_wheel"]`` names the wheel with the main flat (:func:`main_wheel`), whose
position is ``x``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = ["PER_WHEEL_VARIABLES", "wheel_coords", "group_coords", "force_extrema",
           "main_wheel", "wheel_summaries"]

#: the result variables that belong to one wheel (module docstring)
PER_WHEEL_VARIABLES = ("contact_force", "wheel_displacement", "rail_displacement",
                       "contact_length", "contact_area", "peak_pressure")


def group_coords(offsets) -> dict:
    """The coordinates ``wheel`` (counted from 1) and ``wheel_offset`` [m] along the
    dimension ``wheel`` of a result of several wheels.

    Parameters
    ----------
    offsets : sequence of float, m
        The wheels' positions along the rail from the first (negative behind it).
    """
    one = wheel_coords()
    return dict(wheel=("wheel", np.arange(1, len(offsets) + 1, dtype=np.int64),
                       one["wheel"][2]),
                wheel_offset=("wheel", np.asarray(offsets, dtype=float), one["wheel_offset"][2]))


def wheel_coords(number: int = 1, offset: float = 0.0) -> dict:
    """The scalar coordinates that name the wheel of a one-wheel result.

    Parameters
    ----------
    number : int
        The wheel, counted from 1 along the vehicle.
    offset : float, m
        Its position along the rail from the first wheel (negative behind it).

    Returns
    -------
    dict
        ``wheel`` and ``wheel_offset`` as xarray coordinate tuples with their attributes.
    """
    return dict(
        wheel=((), np.int64(number), dict(long_name="wheel of the vehicle, counted from 1")),
        wheel_offset=((), float(offset), dict(
            units="m", long_name="position of the wheel along the rail from the first wheel "
                                 "(negative behind it)")))


def force_extrema(force, x):
    """The per-run reduction of a contact-force history (summaries and studies).

    Parameters
    ----------
    force : ndarray (n_steps,), N
        Contact force.
    x : ndarray (n_steps,), m
        Wheel-centre position of each step.

    Returns
    -------
    max_force : float, N
    min_force : float, N
    loss_of_contact : bool
        The force was zero at some step (no spring in contact).
    x_max_force : float, m
        Position of the (first) maximum.
    """
    F = np.asarray(force)
    i = int(np.argmax(F))
    return float(F[i]), float(F.min()), bool(np.any(F <= 0.0)), float(np.asarray(x)[i])


def main_wheel(ds: xr.Dataset) -> xr.Dataset:
    """The result of the wheel with the main flat (``attrs["flat_wheel"]``, counted from 1):
    a result of several wheels at that wheel, a one-wheel result as it is.

    Parameters
    ----------
    ds : xarray.Dataset
    """
    if "wheel" not in ds.dims:
        return ds
    return ds.sel(wheel=int(ds.attrs.get("flat_wheel", 1)))


def wheel_summaries(ds: xr.Dataset) -> list:
    """The key figures of each wheel of a result: its offset and its contact force's extremes.

    Parameters
    ----------
    ds : xarray.Dataset
        A result: one wheel (scalar ``wheel``, ``wheel_offset``; without them the first, at
        0 m) or several (over the dimension ``wheel``).

    Returns
    -------
    list of dict
        Per wheel in the order of ``wheel``: ``offset_m`` [m] (along the rail from the first
        wheel, negative behind it), ``max_force_kN``, ``min_force_kN`` [kN] and
        ``loss_of_contact`` (the force was zero at some step).
    """
    per = ([ds.isel(wheel=i) for i in range(ds.sizes["wheel"])] if "wheel" in ds.dims
           else [ds])
    out = []
    for w in per:
        f_max, f_min, loss, _ = force_extrema(w["contact_force"].values, w["x"].values)
        offset = float(w["wheel_offset"]) if "wheel_offset" in w.coords else 0.0
        out.append(dict(offset_m=offset, max_force_kN=f_max / 1e3, min_force_kN=f_min / 1e3,
                        loss_of_contact=loss))
    return out
