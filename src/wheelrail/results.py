"""Simulation results as labelled xarray Datasets, their summary and NetCDF output.

A result Dataset has the dimension ``time`` [s] (and ``x_prime`` [m] for spring forces),
variables with ``units`` and ``long_name``, and the model parameters in ``attrs`` (as
``section_field``).  The accessor ``ds.wheelrail`` gives :meth:`summary`, :meth:`plot` and
:meth:`to_netcdf`; plotting is imported only when called.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ._version import __version__

__all__ = ["make_dataset", "force_extrema", "summary", "netcdf_encoding", "WheelrailAccessor"]


def make_dataset(model, x, dt, F, xiw, xir, clen, xp, springs, *, greens_time, wall_time,
                 x_impact, static_wheel, compile_time=0.0) -> xr.Dataset:
    """Label the kernel's output arrays as a Dataset (see :func:`wheelrail.solver.simulate`).

    Parameters
    ----------
    model : Model
        Stored in ``attrs``.
    x : ndarray (n,), m
        Wheel centre positions.
    dt : float, s
        Time step.
    F, xiw, xir, clen : ndarray (n,)
        Contact force [N], wheel and rail displacement [m], contact length [m].
    xp : ndarray (n_springs,), m
        Spring positions x'.
    springs : ndarray (n, n_springs) or None, N
        Spring forces, if requested.
    greens_time, wall_time : float, s
        Time spent on the Green's functions and on the time stepping.
    compile_time : float, s
        Time numba spent compiling the kernel (or loading it from its disk cache) before the
        time stepping; stored as ``compile_time_s`` when not zero.
    x_impact : float, m
        Where phi = 0.
    static_wheel : float, m
        Static wheel position xi_W0.
    """
    t = np.arange(len(F)) * dt
    ds = xr.Dataset(
        data_vars=dict(
            contact_force=("time", F, dict(units="N", long_name="normal contact force")),
            wheel_displacement=("time", xiw, dict(
                units="m", long_name="wheel displacement at the contact point (downward)")),
            rail_displacement=("time", xir, dict(
                units="m", long_name="rail displacement at the contact point (downward)")),
            contact_length=("time", clen, dict(units="m", long_name="length of the contact zone")),
        ),
        coords=dict(
            time=("time", t, dict(units="s", long_name="time")),
            x=("time", x, dict(units="m", long_name="wheel centre position (0 at a sleeper)")),
        ),
    )
    if springs is not None:
        ds = ds.assign_coords(x_prime=("x_prime", xp, dict(
            units="m", long_name="position in the contact window ahead of the wheel centre")))
        ds["spring_force"] = (("time", "x_prime"), springs, dict(
            units="N", long_name="force in each contact spring"))
    attrs = model.attrs()
    attrs.update(
        title="wheelrail simulation",
        wheelrail_version=__version__,
        solver="fast",
        x_impact=float(x_impact),
        static_force=float(model.wheel.preload),
        static_wheel_position=float(static_wheel),
        greens_time_s=float(greens_time),
        wall_time_s=float(wall_time),
    )
    if compile_time:
        attrs["compile_time_s"] = float(compile_time)
    ds.attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    return ds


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


def summary(ds: xr.Dataset) -> dict:
    """Key figures of a result: forces in kN, times in s.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` or :func:`wheelrail.simulate_direct`.

    Returns
    -------
    dict with ``max_force_kN``, ``min_force_kN``, ``loss_of_contact`` (the force was zero at
    some step), ``static_force_kN``, ``x_max_force_m`` (where the peak occurred),
    ``speed_kmh``, ``greens_time_s`` (loading or computing the Green's functions) and
    ``wall_time_s`` (the time stepping).
    """
    f_max, f_min, loss, x_max = force_extrema(ds["contact_force"].values, ds["x"].values)
    return dict(
        max_force_kN=f_max / 1e3,
        min_force_kN=f_min / 1e3,
        loss_of_contact=loss,
        static_force_kN=float(ds.attrs["static_force"] / 1e3),
        x_max_force_m=x_max,
        speed_kmh=round(float(ds.attrs["run_speed"]) * 3.6, 9),   # no 150.00000000000003
        greens_time_s=float(ds.attrs["greens_time_s"]),
        wall_time_s=float(ds.attrs["wall_time_s"]),
    )


def netcdf_encoding(ds: xr.Dataset, complevel: int = 4) -> dict:
    """NetCDF encoding that compresses every numeric array (zlib, lossless).

    Parameters
    ----------
    ds : xarray.Dataset
    complevel : int, 1 .. 9
        zlib compression level.

    Returns
    -------
    dict
        ``{name: {"zlib": True, "complevel": complevel}}`` for each data variable and
        coordinate with at least one dimension and a numeric or boolean dtype (text cannot be
        compressed in NetCDF-4); pass it as ``ds.to_netcdf(path, encoding=...)``.
    """
    return {name: dict(zlib=True, complevel=int(complevel))
            for name, var in ds.variables.items()
            if var.ndim > 0 and var.dtype.kind in "biufc"}


@xr.register_dataset_accessor("wheelrail")
class WheelrailAccessor:
    """``ds.wheelrail``: summary, plotting and output of a wheelrail result."""

    def __init__(self, ds: xr.Dataset):
        self._ds = ds

    def summary(self) -> dict:
        """See :func:`summary`."""
        return summary(self._ds)

    def plot(self, path=None, **kwargs):
        """Displacements and contact force over x (like the paper's Figure 7).

        Delegates to :func:`wheelrail.plotting.plot_result`.
        """
        from .plotting import plot_result

        return plot_result(self._ds, path=path, **kwargs)

    def to_netcdf(self, path) -> None:
        """Write the result to NetCDF-4, its arrays zlib-compressed (:func:`netcdf_encoding`).

        Attributes that NetCDF cannot hold become JSON.  The values read back are the ones
        written (the compression is lossless).
        """
        ds = self._ds.copy()
        ds.attrs = {k: (v if isinstance(v, (int, float, str, np.number)) else json.dumps(v))
                    for k, v in ds.attrs.items()}
        ds.to_netcdf(path, engine="netcdf4", encoding=netcdf_encoding(ds))
