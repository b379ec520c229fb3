"""Simulation results as labelled xarray Datasets, their summary and NetCDF output.

A result Dataset has the dimension ``time`` [s] (and ``x_prime`` [m] for spring forces),
variables with ``units`` and ``long_name``, and the model parameters in ``attrs`` (as
``section_field``).  The accessor ``ds.wheelrail`` gives :meth:`summary`, :meth:`plot` and
:meth:`to_netcdf`; plotting is imported only when called.

The wheel: a one-wheel result holds the per-wheel variables (:data:`PER_WHEEL_VARIABLES`)
over ``time`` with the scalar coordinates ``wheel`` (1, counted from 1) and ``wheel_offset``
(0 m along the rail from the first wheel, negative behind it): the squeezed form of the
layout over ``(time, wheel)`` of several wheels (and of the kernels' outputs), which
``ds.expand_dims("wheel", axis=-1)`` gives (``wheel_offset`` stays scalar), ``ds.sel(wheel=1)``
reads.  Spring forces are the first wheel's, track loads the vehicle's."""

from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from .._version import __version__
from ..contact.rules import reach_note
from ..model.html import figures_table, format_value
from ..model.units import KMH_PER_M_S
from .wheels import (PER_WHEEL_VARIABLES, force_extrema, group_coords, main_wheel,
                     wheel_coords, wheel_summaries)

__all__ = ["make_dataset", "roughness_variables", "add_track_loads", "track_load_extrema",
           "track_load_peaks", "force_extrema", "summary", "netcdf_encoding", "is_study",
           "study_figures", "WheelrailAccessor", "TRACK_LOAD_VARIABLES", "PEAK_PRESSURE_CAVEAT",
           "experience_notes", "MAX_STATIC_RAIL_DEFLECTION", "MIN_FLAT_FORCE_RATIO",
           "PER_WHEEL_VARIABLES", "wheel_coords", "group_coords", "wheel_summaries", "main_wheel"]

def make_dataset(plan, asm, *, greens_time, wall_time, compile_time=0.0) -> xr.Dataset:
    """Label the kernel's output as a Dataset (see :func:`wheelrail.solvers.fast.simulate`).

    Parameters
    ----------
    plan : RunPlan
        The run's plan (:func:`wheelrail.plan.runplan.plan_run`): its model (stored in
        ``attrs``), positions ``x`` [m], time step ``dt`` [s] and ``x_impact`` [m] (where
        phi = 0).
    asm : Assembly
        The run's kernel records after the kernel ran, their output ``out`` over the plan's
        positions: contact force [N], wheel and rail displacement [m], contact length [m],
        the spring forces [N] when allocated (``spring_force`` over the spring positions
        x' [m] of ``asm.contact.xp``), contact area [m2] and largest pressure [Pa] when not
        empty (the half-space contact model), the static wheel position xi_W0 [m]; and the
        combined roughness table ``asm.roughness`` the kernel read (when it is not empty,
        the variables of :func:`roughness_variables`).
    greens_time, wall_time : float, s
        Time spent on the Green's functions and on the time stepping.
    compile_time : float, s
        Time numba spent compiling the kernel (or loading it from its disk cache) before the
        time stepping; stored as ``compile_time_s`` when not zero.
    """
    model, x, dt, out = plan.model, plan.x, plan.dt, asm.out
    n_w = out.force.shape[1]
    if n_w == 1:        # the kernels' per-wheel outputs are (n_steps, n_wheels): squeezed
        dims, cut = "time", (slice(None), 0)
        coords = wheel_coords()                      # one wheel, the first (module docstring)
    else:
        dims, cut = ("time", "wheel"), (slice(None), slice(None))
        coords = group_coords(model.vehicle.offsets)
    F, xiw, xir, clen = (out.force[cut], out.xi_wheel[cut], out.xi_rail[cut],
                         out.contact_length[cut])
    springs = out.springs if out.springs.shape[0] else None
    xp, roughness = asm.contact.xp, asm.roughness
    contact_area, peak_pressure = out.contact_area[cut], out.peak_pressure[cut]
    x_impact = plan.x_impact
    static_wheel = out.xi_wheel0[model.vehicle.flat_wheel - 1]
    t = np.arange(len(F)) * dt
    where = "" if n_w == 1 else " of each wheel"
    ds = xr.Dataset(
        data_vars=dict(
            contact_force=(dims, F, dict(units="N", long_name="normal contact force" + where)),
            wheel_displacement=(dims, xiw, dict(
                units="m", long_name="wheel displacement at the contact point (downward)")),
            rail_displacement=(dims, xir, dict(
                units="m", long_name="rail displacement at the contact point (downward)")),
            contact_length=(dims, clen, dict(units="m", long_name="length of the contact zone")),
        ),
        coords=dict(
            time=("time", t, dict(units="s", long_name="time")),
            x=("time", x, dict(units="m", long_name=(
                "wheel centre position (0 at a sleeper)" if n_w == 1 else
                "centre position of the wheel with the main flat (0 at a sleeper); wheel "
                "k stands at x + wheel_offset[k] - wheel_offset[flat wheel]"))),
            **coords,
        ),
    )
    for name, values, unit, long_name in (
            ("contact_area", contact_area, "m2", "area of the contact patch"),
            ("peak_pressure", peak_pressure, "Pa", "largest contact pressure")):
        if values is not None and len(values):
            ds[name] = (dims, np.asarray(values), dict(units=unit, long_name=long_name))
    for name, (values, attrs) in roughness_variables(model, x, roughness).items():
        ds[name] = ("time", values, attrs)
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
        speed_kmh=round(float(model.run.speed) * KMH_PER_M_S, 9),     # run_speed [m/s] in field units
        static_force=float(model.wheel.preload),
        static_wheel_position=float(static_wheel),
        **({} if n_w == 1 else dict(flat_wheel=int(model.vehicle.flat_wheel),
                                    static_wheel_positions=np.asarray(out.xi_wheel0, float))),
        greens_time_s=float(greens_time),
        wall_time_s=float(wall_time),
    )
    if compile_time:
        attrs["compile_time_s"] = float(compile_time)
    ds.attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    return ds


def roughness_variables(model, x, table) -> dict:
    """The roughness the wheel met at the contact point (x' = 0, below the wheel centre).

    Parameters
    ----------
    model : Model
        Its ``irregularities`` give the rail and wheel parts.
    x : ndarray (n,), m
        Wheel-centre positions.
    table : RoughnessRecord or tuple (values, x0, dx), optional
        The combined roughness table of the run (values [m] at x0 + i dx [m]).

    Returns
    -------
    dict
        name -> (values (n,) [m], attrs): ``roughness``, the combined roughness
        r(x) = r_R(x) + r_W(s) as the kernel read it (the table, linear in between, the
        interpolation of :func:`wheelrail.core.roughness.sample_roughness`); with
        irregularities in the model also ``rail_roughness`` r_R(x) (sources, joints and
        defects) and ``wheel_roughness`` r_W(s) (sources and out-of-roundness at the arc
        length s = x - x_impact of the wheel, periodic over 2 pi R), evaluated exactly at
        the wheel's positions (a spectrum's cosines summed, :meth:`wheelrail.model.irregularities.
        Realisation.evaluate`): their sum differs from ``roughness`` by the table's linear
        interpolation.  Empty when the table is (no roughness).
    """
    if table is None:
        return {}
    values, x0, dx = table[0], float(table[1]), float(table[2])
    values = np.asarray(values, dtype=float)
    if values.shape[0] < 2:
        return {}
    x = np.asarray(x, dtype=float)
    pos = (x - x0) / dx
    i = np.clip(np.floor(pos).astype(np.int64), 0, values.shape[0] - 2)
    a = pos - i
    out = dict(roughness=((1.0 - a) * values[i] + a * values[i + 1], dict(
        units="m", long_name="combined rail and wheel roughness at the contact point "
                             "(positive: an asperity on the rail or a larger wheel radius)")))
    irr = model.irregularities
    if irr.has_roughness:
        from ..model.irregularities import rail_roughness, wheel_roughness

        x_ref = model.run.impact_position * model.track.sleeper_spacing
        out["rail_roughness"] = (rail_roughness(irr, x), dict(
            units="m", long_name="rail roughness at the contact point (sources, joints and "
                                 "defects; positive: an asperity)"))
        out["wheel_roughness"] = (wheel_roughness(irr, x - x_ref, model.wheel.radius), dict(
            units="m", long_name="wheel roughness at the contact point (sources and "
                                 "out-of-roundness; positive: a larger radius)"))
    return out


#: the track loads of a result: name -> (dimension, units, long name)
TRACK_LOAD_VARIABLES = dict(
    pad_force=("sleeper", "N", "rail-seat (pad) force, compression positive"),
    ballast_force=("sleeper", "N", "ballast force under the sleeper, compression positive"),
    sleeper_displacement=("sleeper", "m", "sleeper displacement, downward positive"),
    bending_moment=("rail_point", "N m", "rail bending moment, sagging positive"),
    shear_force=("rail_point", "N", "rail shear force (dM/dx)"),
)


def add_track_loads(ds: xr.Dataset, loads: dict, static: dict) -> xr.Dataset:
    """Add the loads on the track to a result (:mod:`wheelrail.track.loads`).

    Parameters
    ----------
    ds : xarray.Dataset
    loads : dict
        ``sleeper_x`` and ``rail_point_x`` [m] and the arrays over (time, point) of
        :data:`TRACK_LOAD_VARIABLES` [their units].
    static : dict
        The static value of each quantity at each point under the preload right above it
        [its unit], stored as ``static_<name>`` over the point.

    Returns
    -------
    xarray.Dataset
        With the coordinates ``sleeper`` (index), ``sleeper_x`` [m], ``rail_point``
        (index), ``rail_point_x`` [m] and the variables.
    """
    ds = ds.assign_coords(
        sleeper=("sleeper", np.arange(len(loads["sleeper_x"])), dict(long_name="sleeper")),
        sleeper_x=("sleeper", np.asarray(loads["sleeper_x"], dtype=float), dict(
            units="m", long_name="sleeper position (0 at the sleeper before the impact bay)")),
        rail_point=("rail_point", np.arange(len(loads["rail_point_x"])),
                    dict(long_name="rail point")),
        rail_point_x=("rail_point", np.asarray(loads["rail_point_x"], dtype=float), dict(
            units="m", long_name="rail point position")))
    new = {}
    for name, (dim, units, long) in TRACK_LOAD_VARIABLES.items():
        new[name] = xr.Variable(("time", dim), np.asarray(loads[name]),
                                dict(units=units, long_name=long))
        new[f"static_{name}"] = xr.Variable((dim,), np.asarray(static[name], dtype=float), dict(
            units=units, long_name=f"static {long.split(',')[0]} under the preload above the "
                                   f"point"))
    return ds.assign(new)


def track_load_peaks(loads) -> tuple:
    """The per-run reduction of the track loads: the one rule of summaries and studies.

    Parameters
    ----------
    loads : mapping
        ``pad_force``, ``ballast_force`` [N] and ``bending_moment`` [N m] over (time, point):
        a result Dataset or the arrays of :func:`wheelrail.track.loads.fast_track_loads`.

    Returns
    -------
    max_pad_force, min_pad_force, max_ballast_force : float, N
        Over the sleepers and the run.
    max_bending_moment : float, N m
        Over the rail points and the run.
    """
    pad = np.asarray(loads["pad_force"])
    return (float(pad.max()), float(pad.min()), float(np.max(np.asarray(loads["ballast_force"]))),
            float(np.max(np.asarray(loads["bending_moment"]))))


def track_load_extrema(ds: xr.Dataset) -> dict:
    """The per-run reduction of the track loads (summaries and studies), SI units.

    Returns
    -------
    dict
        ``max_pad_force``, ``min_pad_force``, ``max_ballast_force`` [N] and
        ``max_bending_moment`` [N m] over the points and the run; for each maximum the
        static value of the point where it occurs (``static_pad_force``, ...) and the
        dynamic factor (peak over that static value, ``pad_force_factor``, ...).  Empty
        when the result has no track loads.
    """
    if "pad_force" not in ds:
        return {}
    peaks = track_load_peaks(ds)
    out = dict(max_pad_force=peaks[0], min_pad_force=peaks[1], max_ballast_force=peaks[2],
               max_bending_moment=peaks[3])
    for name in ("pad_force", "ballast_force", "bending_moment"):
        v = ds[name].values
        i = np.unravel_index(int(np.argmax(v)), v.shape)
        static = float(ds[f"static_{name}"].values[i[1]])
        out[f"static_{name}"] = static
        out[f"{name}_factor"] = out[f"max_{name}"] / static if static else float("nan")
    return out


def summary(ds: xr.Dataset) -> dict:
    """Key figures of a result: forces in kN, times in s.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` or :func:`wheelrail.simulate_direct`.

    Returns
    -------
    dict with ``max_force_kN``, ``min_force_kN``, ``loss_of_contact`` (the force was zero at
    some step) of the wheel with the main flat (:func:`main_wheel`), ``wheels`` (the same per wheel,
    :func:`wheel_summaries`), ``static_force_kN``, ``x_max_force_m`` (where the peak occurred),
    ``speed_kmh``, ``greens_time_s`` (loading or computing the Green's functions) and
    ``wall_time_s`` (the time stepping); with track loads also ``max_pad_force_kN``,
    ``min_pad_force_kN``, ``max_ballast_force_kN``, ``max_bending_moment_kNm`` (over the
    points and the run), the static values of the points where the maxima occur
    (``static_pad_force_kN``, ``static_ballast_force_kN``, ``static_bending_moment_kNm``),
    the dynamic factors (peak over static: ``pad_force_factor``, ``ballast_force_factor``,
    ``bending_moment_factor``) and ``track_loads_time_s``; ``contact_model`` and
    ``flat_mapping``, and with the half-space ``max_peak_pressure_MPa`` and
    ``max_contact_area_mm2`` (with a new flat, main or extra, also ``peak_pressure_note``,
    :data:`PEAK_PRESSURE_CAVEAT`: the corner's pressure is an elastic singularity);
    ``reach_note`` when the run's speed or flat depth lies outside the comparison with the
    half-space (:func:`wheelrail.contact.rules.reach_note`); ``notes`` (a list of texts) only where
    the result lies far outside the field's experience (:func:`experience_notes`).
    """
    wheels = wheel_summaries(ds)
    ds = main_wheel(ds)
    f_max, f_min, loss, x_max = force_extrema(ds["contact_force"].values, ds["x"].values)
    notes = experience_notes(ds, f_max)
    return dict(
        max_force_kN=f_max / 1e3,
        min_force_kN=f_min / 1e3,
        loss_of_contact=loss,
        static_force_kN=float(ds.attrs["static_force"] / 1e3),
        x_max_force_m=x_max,
        speed_kmh=round(float(ds.attrs["run_speed"]) * KMH_PER_M_S, 9),   # no 150.00000000000003
        greens_time_s=float(ds.attrs["greens_time_s"]),
        wall_time_s=float(ds.attrs["wall_time_s"]),
        wheels=wheels,
        **_contact_summary(ds),
        **_track_load_summary(ds),
        **({"notes": notes} if notes else {}),
    )


#: the largest rail deflection [m] under the static wheel load that a track has: 0.5-3 mm on
#: ballasted track (the default track: 0.9 mm), 5 mm on the softest; more is a model far
#: outside the field's experience (a pad or ballast stiffness typed in the wrong unit)
MAX_STATIC_RAIL_DEFLECTION = 5e-3

#: the smallest ratio of the largest contact force to the static load of a wheel with a flat:
#: the mean force is the static load, so the peak of an impact exceeds it (dynamic factors of
#: 1.2-4 on the paper's tracks); below one half the result is nonsense
MIN_FLAT_FORCE_RATIO = 0.5


def experience_notes(ds: xr.Dataset, max_force: float | None = None) -> list:
    """Notes on a result far outside the field's experience: a rail deflection at the start
    of the run (under the static load) above :data:`MAX_STATIC_RAIL_DEFLECTION`, or, with a
    flat, a largest force below :data:`MIN_FLAT_FORCE_RATIO` times the static load.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` or :func:`wheelrail.simulate_direct`.
    max_force : float, N, optional
        The largest contact force (default: computed from ``ds``).

    Returns
    -------
    list of str
        Empty for a result within experience.
    """
    notes = []
    rail = ds["rail_displacement"].values
    static = float(ds.attrs.get("static_force", 0.0))
    if rail.size and abs(float(rail[0])) > MAX_STATIC_RAIL_DEFLECTION:
        notes.append(f"the rail deflects {abs(float(rail[0])) * 1e3:.3g} mm under the static "
                     f"load at the start of the run, far more than the "
                     f"{MAX_STATIC_RAIL_DEFLECTION * 1e3:g} mm of the softest real track: check "
                     f"the track's stiffnesses (track_pad_stiffness = "
                     f"{float(ds.attrs.get('track_pad_stiffness', math.nan)):g} N/m, "
                     f"track_ballast_stiffness = "
                     f"{float(ds.attrs.get('track_ballast_stiffness', math.nan)):g} N/m) and "
                     f"their units")
    if max_force is None and rail.size:
        max_force = float(np.max(ds["contact_force"].values))
    flat = str(ds.attrs.get("flat_kind", "none"))
    if flat != "none" and static > 0 and max_force is not None \
            and max_force / static < MIN_FLAT_FORCE_RATIO:
        notes.append(f"the largest contact force is {max_force / static:.2g} times the static "
                     f"load with a {flat} flat, where an impact exceeds the static load (the "
                     f"mean force): the model lies far outside experience; check its values "
                     f"and their units")
    return notes


def _contact_summary(ds: xr.Dataset) -> dict:
    """The contact model of :func:`summary`, and the half-space's peak pressure [MPa] and
    largest contact area [mm2]."""
    out = {}
    if "contact_model" in ds.attrs:
        out["contact_model"] = str(ds.attrs["contact_model"])
    if "flat_mapping" in ds.attrs:
        out["flat_mapping"] = str(ds.attrs["flat_mapping"])
    a = ds.attrs
    if all(k in a for k in ("contact_model", "flat_kind", "run_speed", "flat_depth")):
        note = reach_note(a["contact_model"], a["flat_kind"], float(a["run_speed"]),
                          float(a["flat_depth"]))
        if note:
            out["reach_note"] = note
    if "peak_pressure" in ds:
        out["max_peak_pressure_MPa"] = float(ds["peak_pressure"].values.max()) / 1e6
        out["max_contact_area_mm2"] = float(ds["contact_area"].values.max()) * 1e6
        extra = json.loads(str(ds.attrs.get("irregularities_extra_flats", "[]")))
        if ds.attrs.get("flat_kind") == "new" or any(
                isinstance(e, dict) and e.get("kind") == "new" for e in extra):
            out["peak_pressure_note"] = PEAK_PRESSURE_CAVEAT
    return out


#: the caveat of the half-space's peak pressure on a wheel with a new flat
PEAK_PRESSURE_CAVEAT = ("not converged: a new flat's corner is a sharp edge, where the elastic "
                        "pressure is singular; the peak is the mean over one element and grows "
                        "as the elements shrink (docs/validation.md)")


def _track_load_summary(ds: xr.Dataset) -> dict:
    """The track-load figures of :func:`summary`: kN and kN m, with their static values."""
    e = track_load_extrema(ds)
    if not e:
        return {}
    out = dict(max_pad_force_kN=e["max_pad_force"] / 1e3,
               min_pad_force_kN=e["min_pad_force"] / 1e3,
               max_ballast_force_kN=e["max_ballast_force"] / 1e3,
               max_bending_moment_kNm=e["max_bending_moment"] / 1e3,
               static_pad_force_kN=e["static_pad_force"] / 1e3,
               static_ballast_force_kN=e["static_ballast_force"] / 1e3,
               static_bending_moment_kNm=e["static_bending_moment"] / 1e3,
               pad_force_factor=e["pad_force_factor"],
               ballast_force_factor=e["ballast_force_factor"],
               bending_moment_factor=e["bending_moment_factor"])
    if "track_loads_time_s" in ds.attrs:
        out["track_loads_time_s"] = float(ds.attrs["track_loads_time_s"])
    return out


def is_study(ds: xr.Dataset) -> bool:
    """Whether a Dataset is a parameter study of :func:`wheelrail.sweep` (one ``max_force``
    per run) rather than one result of :func:`wheelrail.simulate` (a ``contact_force`` over
    time).

    Parameters
    ----------
    ds : xarray.Dataset
    """
    return "max_force" in ds and "contact_force" not in ds


def study_figures(ds: xr.Dataset) -> dict:
    """Key figures of a parameter study: forces in kN.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.sweep`.

    Returns
    -------
    dict with ``n_runs``, ``max_force_kN`` (the highest maximum force of all runs), ``at``
    (the coordinates of that run, a dict: flat, depth [m], speed [km/h], position and any
    varied field), ``min_force_kN`` (the lowest minimum force), ``runs_with_loss_of_contact``
    and, with track loads, ``max_pad_force_kN``, ``max_ballast_force_kN`` and
    ``max_bending_moment_kNm``.
    """
    peak = ds["max_force"]
    index = np.unravel_index(int(np.nanargmax(peak.values)), peak.shape)
    at = {}
    for dim, i in zip(peak.dims, index):
        value = ds[dim].values[i]
        if dim == "speed":
            at["speed_kmh"] = round(float(value) * KMH_PER_M_S, 9)
        elif isinstance(value, (float, np.floating)):
            at[dim] = float(value)
        else:
            at[dim] = str(value)
    out = dict(n_runs=int(peak.size), max_force_kN=float(peak.values[index]) / 1e3, at=at,
               min_force_kN=float(np.nanmin(ds["min_force"].values)) / 1e3,
               runs_with_loss_of_contact=int(np.asarray(ds["loss_of_contact"].values).sum()))
    for name, key, scale in (("max_pad_force", "max_pad_force_kN", 1e3),
                             ("max_ballast_force", "max_ballast_force_kN", 1e3),
                             ("max_bending_moment", "max_bending_moment_kNm", 1e3)):
        if name in ds:
            out[key] = float(np.nanmax(ds[name].values)) / scale
    return out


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

    def _repr_html_(self) -> str:
        """The summary as an HTML table for Jupyter (the Dataset's own repr stays xarray's):
        a result's :func:`summary`, or a study's :func:`study_figures`, with the peak force
        [kN] in the caption."""
        if is_study(self._ds):
            figures = study_figures(self._ds)
            where = ", ".join(f"{k} = {v}" for k, v in figures.pop("at").items())
            caption = (f"wheelrail parameter study, {figures['n_runs']} runs: peak "
                       f"{format_value(figures['max_force_kN'])} kN ({where})")
        else:
            figures = summary(self._ds)
            if len(figures["wheels"]) == 1:
                figures.pop("wheels")            # one wheel: its figures are the top-level ones
            caption = (f"wheelrail result: peak {format_value(figures['max_force_kN'])} kN "
                       f"at x = {format_value(figures['x_max_force_m'])} m")
        return figures_table(figures, caption)

    def plot(self, path=None, **kwargs):
        """Displacements and contact force over x (like the paper's Figure 7).

        Delegates to :func:`wheelrail.results.plotting.plot_result`; ``path`` (optional) is the file
        to save the figure to, the other keywords are passed on.
        """
        from .plotting import plot_result

        return plot_result(self._ds, path=path, **kwargs)

    def to_netcdf(self, path) -> None:
        """Write the result to the file ``path`` in NetCDF-4, its arrays zlib-compressed (:func:`netcdf_encoding`).

        Attributes that NetCDF cannot hold become JSON.  The values read back are the ones
        written (the compression is lossless).
        """
        ds = self._ds.copy()
        ds.attrs = {k: (v if isinstance(v, (int, float, str, np.number))
                        or (isinstance(v, np.ndarray) and v.dtype.kind in "if" and v.ndim == 1)
                        else json.dumps(v)) for k, v in ds.attrs.items()}
        ds.to_netcdf(path, engine="netcdf4", encoding=netcdf_encoding(ds))
