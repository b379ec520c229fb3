"""Reductions of a parameter study over the impact positions (the paper's Figures 6 and 9).

:func:`envelopes` reduces a :func:`wheelrail.studies.sweep` result over the impact
positions: highest and lowest maximum contact force [N], lowest minimum force [N], loss of
contact at any position and the number of such positions, and per (flat, depth, *vary) the
lowest speed of the grid [m/s] with loss of contact; of a study with track loads also the
highest and lowest pad force, the highest ballast force [N] and the highest rail bending
moment [N m] over the positions, and the static values.  The dimensions of varied model fields
(``vary``) are kept.  :func:`envelope_table` prints it (speeds in km/h, forces in kN, moments
in kN m, lengths in mm; the values of varied fields in SI with their units, one block per
variant).  :func:`limit_depths` finds, per speed, the flat depth at which the highest force
reaches a limit (linear interpolation in depth between the study's depths).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import xarray as xr

from ..model.units import KMH_PER_M_S
from .grid import GRID_DIMS
from .store import STATIC_LOAD_VARIABLES

#: the envelopes of a study's track loads: name -> (variable of the study, reduction over the
#: positions, long name)
_LOAD_ENVELOPES = {
    "max_pad_force": ("max_pad_force", "max", "highest rail-seat (pad) force over the impact "
                                              "positions and the sleepers"),
    "min_pad_force": ("min_pad_force", "min", "lowest rail-seat (pad) force over the impact "
                                              "positions and the sleepers (negative: tension)"),
    "max_ballast_force": ("max_ballast_force", "max", "highest ballast force over the impact "
                                                      "positions and the sleepers"),
    "max_bending_moment": ("max_bending_moment", "max", "highest rail bending moment over the "
                                                        "impact positions and the rail points"),
}

__all__ = ["envelopes", "envelope_table", "limit_depths", "LIMIT_STATUS", "study_variants",
           "select_variant"]


def _vary_dims(ds) -> list:
    """The dimensions of varied model fields: those of the study that the grid does not have."""
    dims = ds["max_force"].dims if "max_force" in ds else tuple(ds.dims)
    return [d for d in dims if d not in GRID_DIMS]


def envelopes(ds: xr.Dataset) -> xr.Dataset:
    """Reduce a study over the impact positions.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep`.

    Returns
    -------
    xarray.Dataset
        Over (flat, depth, speed, *vary): ``max_force`` [N] (highest maximum over the
        positions), ``max_force_lowest`` [N] (lowest maximum), ``min_force`` [N] (lowest
        minimum), ``loss_of_contact`` (bool, at any position) and ``n_loss_of_contact``
        (number of positions with loss of contact); over (flat, depth, *vary):
        ``first_loss_speed`` [m/s], the lowest speed of the grid at which contact is lost
        (NaN if never).  A study with track loads adds over (flat, depth, speed, *vary)
        ``max_pad_force`` [N] (highest over the positions), ``min_pad_force`` [N] (lowest),
        ``max_ballast_force`` [N] and ``max_bending_moment`` [N m] (highest), and keeps
        ``static_pad_force``, ``static_ballast_force`` [N] and ``static_bending_moment``
        [N m] (over *vary).
    """
    vdims = _vary_dims(ds)
    loss = ds["loss_of_contact"].astype(bool)
    lost_any = loss.any("position")
    speeds = ds["speed"].values
    la = lost_any.transpose("flat", "depth", *vdims, "speed").values
    hit = np.where(la, speeds, np.inf).min(axis=-1, initial=np.inf)
    first = np.where(np.isfinite(hit), hit, np.nan)
    env = xr.Dataset(
        data_vars=dict(
            max_force=ds["max_force"].max("position").assign_attrs(
                units="N", long_name="highest maximum contact force over the impact positions"),
            max_force_lowest=ds["max_force"].min("position").assign_attrs(
                units="N", long_name="lowest maximum contact force over the impact positions"),
            min_force=ds["min_force"].min("position").assign_attrs(
                units="N", long_name="lowest minimum contact force over the impact positions"),
            loss_of_contact=lost_any.assign_attrs(
                long_name="loss of contact at any impact position"),
            n_loss_of_contact=loss.sum("position").astype(np.int64).assign_attrs(
                units="1", long_name="number of impact positions with loss of contact"),
            first_loss_speed=(("flat", "depth", *vdims), first, dict(
                units="m/s", long_name="lowest speed of the grid with loss of contact")),
        ),
        attrs=dict(ds.attrs, n_positions=int(ds.sizes["position"])),
    )
    for name, (var, how, long) in _LOAD_ENVELOPES.items():
        if var in ds:
            red = ds[var].max("position") if how == "max" else ds[var].min("position")
            env[name] = red.assign_attrs(units=ds[var].attrs.get("units", ""), long_name=long)
    for name in STATIC_LOAD_VARIABLES:
        if name in ds:
            env[name] = ds[name]
    return env


#: the states of :func:`limit_depths`: where the limit lies within the study's depths, where
#: the force stays below it at the deepest depth, and where it is reached at the shallowest
LIMIT_STATUS = ("reached", "not reached", "exceeded")


def limit_depths(ds: xr.Dataset, limit: float) -> xr.Dataset:
    """The flat depth at which the highest contact force over the positions reaches ``limit``.

    Per (flat, speed, *vary), the force ``envelopes(ds)["max_force"]`` over the study's depths
    (sorted) is scanned from the shallowest depth: the limit depth is the first depth at which
    it reaches ``limit``, linearly interpolated between the two depths of the grid around the
    crossing (the same linear interpolation that the map figure's contour line makes along
    a speed of the grid).  Where the force stays below the limit at every depth the limit is
    ``"not reached"`` (the limit depth lies deeper than the study's deepest, if anywhere);
    where it is reached already at the shallowest depth it is ``"exceeded"`` (shallower than
    the study's shallowest).  A round wheel (flat ``none``) has no depth: its status says
    whether its force is below the limit (``"not reached"``) or not (``"exceeded"``).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep` (over the impact positions) or of :func:`envelopes`.
    limit : float, N
        The force limit (> 0).

    Returns
    -------
    xarray.Dataset
        Over (flat, speed, *vary): ``limit_depth`` [m] (NaN unless ``"reached"``) and
        ``limit_status`` (str, one of :data:`LIMIT_STATUS`); attributes ``limit`` [N],
        ``depth_min`` and ``depth_max`` [m] (the study's range).
    """
    from ..errors import ParameterError

    limit = float(limit)
    if not (math.isfinite(limit) and limit > 0):
        raise ParameterError(f"limit = {limit!r} N: outside the valid range (0, inf) N")
    top = ds["max_force"].max("position") if "position" in ds["max_force"].dims else ds["max_force"]
    top = top.sortby("depth")
    vdims = _vary_dims(ds)
    F = top.transpose("flat", "speed", *vdims, "depth").values
    d = top["depth"].values.astype(float)
    above = F >= limit
    depth = np.full(F.shape[:-1], np.nan)
    status = np.full(F.shape[:-1], "not reached", dtype=object)
    status[above.any(axis=-1)] = "reached"
    status[above[..., 0]] = "exceeded"
    first = np.argmax(above, axis=-1)             # first depth at or above the limit
    for idx in zip(*np.nonzero(status == "reached")):
        i = int(first[idx])
        f0, f1 = F[idx][i - 1], F[idx][i]
        depth[idx] = d[i - 1] + (d[i] - d[i - 1]) * (limit - f0) / (f1 - f0)
    flats = [str(f) for f in top["flat"].values]
    if "none" in flats:
        j = flats.index("none")
        depth[j] = np.nan
        status[j] = np.where(above[j].any(axis=-1), "exceeded", "not reached")
    dims = ("flat", "speed", *vdims)
    coords = {k: (k, top[k].values, dict(top[k].attrs)) for k in dims}
    return xr.Dataset(
        dict(limit_depth=(dims, depth, dict(
                 units="m", long_name=f"flat depth at which the highest contact force reaches "
                                      f"{limit:g} N (linear in depth)")),
             limit_status=(dims, status.astype(str), dict(
                 long_name="where the limit lies: " + ", ".join(LIMIT_STATUS)))),
        coords=coords,
        attrs=dict(limit=limit, depth_min=float(d.min()), depth_max=float(d.max())))


def _block(env: xr.Dataset) -> list:
    """The table lines of one variant: a row per (flat, depth, speed), then first losses."""
    n_pos = env.attrs.get("n_positions", "?")
    loads = "max_pad_force" in env
    head = (f"{'flat':8s} {'depth':>6s} {'length':>7s} {'speed':>7s} {'max F':>8s} "
            f"{'lowest':>8s} {'min F':>8s} {'lost':>6s}"
            + (f" {'pad':>7s} {'pad':>7s} {'ballast':>7s} {'moment':>7s}" if loads else "")
            + f"\n{'':8s} {'[mm]':>6s} {'[mm]':>7s} {'[km/h]':>7s} {'[kN]':>8s} "
            f"{'max [kN]':>8s} {'[kN]':>8s} {'of ' + str(n_pos):>6s}"
            + (f" {'max kN':>7s} {'min kN':>7s} {'max kN':>7s} {'kN m':>7s}" if loads else ""))
    lines = [head]
    firsts = []
    for flat in env["flat"].values:
        round_wheel = str(flat) == "none"
        # a round wheel has no depth: its runs are those of the first depth (sweep)
        for depth in env["depth"].values[:1] if round_wheel else env["depth"].values:
            e = env.sel(flat=flat, depth=depth)
            length = float(e["length"]) if "length" in e.coords else math.nan
            size = (f"{'-':>6s} {'-':>7s}" if round_wheel
                    else f"{depth * 1e3:6.2f} {length * 1e3:7.1f}")
            for v in env["speed"].values:
                s = e.sel(speed=v)
                row = (f"{str(flat):8s} {size} {v * KMH_PER_M_S:7.1f} "
                       f"{float(s['max_force']) / 1e3:8.1f} "
                       f"{float(s['max_force_lowest']) / 1e3:8.1f} "
                       f"{float(s['min_force']) / 1e3:8.1f} {int(s['n_loss_of_contact']):6d}")
                if loads:
                    row += "".join(f" {float(s[n]) / 1e3:7.1f}" for n in (
                        "max_pad_force", "min_pad_force", "max_ballast_force",
                        "max_bending_moment"))
                lines.append(row)
            fl = float(e["first_loss_speed"])
            where = "never" if math.isnan(fl) else f"{fl * KMH_PER_M_S:g} km/h"
            what = "round wheel" if round_wheel else f"{flat} flat {depth * 1e3:g} mm"
            firsts.append(f"first loss of contact, {what}: {where}")
    return lines + [""] + firsts


#: a study with more rows than this (flat x depth x speed) over several depths and speeds is
#: printed as a speed-by-depth matrix per flat type (:func:`_matrix_block`)
MAX_TABLE_ROWS = 100


def _matrix_block(env: xr.Dataset) -> list:
    """The compact form of a speed-by-depth study: per flat type a matrix of the highest
    contact force over the positions [kN], a row per depth, a column per speed, marked where
    contact is lost at some position."""
    n_pos = env.attrs.get("n_positions", "?")
    speeds = env["speed"].values
    lines = [f"highest contact force over the {n_pos} impact positions [kN], a row per flat "
             f"depth [mm], a column per speed [km/h]; *: contact lost at some position"]
    for flat in env["flat"].values:
        e = env.sel(flat=flat)
        lines.append("")
        if str(flat) == "none":
            lines.append("round wheel (no depth)")
            depths = e["depth"].values[:1]
        else:
            lines.append(f"{flat} flat")
            depths = e["depth"].values
        lines.append(f"{'d / v':>6s}" + "".join(f"{v * KMH_PER_M_S:>6g} " for v in speeds))
        for depth in depths:
            s = e.sel(depth=depth)
            cells = "".join(
                f"{float(F) / 1e3:6.0f}{'*' if lost else ' '}"
                for F, lost in zip(s["max_force"].values, s["loss_of_contact"].values))
            label = "-" if str(flat) == "none" else f"{depth * 1e3:.3g}"
            lines.append(f"{label:>6s}" + cells)
    return lines



def _value_text(env, dim, value) -> str:
    unit = env[dim].attrs.get("units", "")
    unit = "" if unit in ("", "1", "-") else f" {unit}"
    return f"{dim} = {value:g}{unit}"


def study_variants(ds: xr.Dataset) -> list:
    """The variants of a study that varies model fields, one per combination of their values.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep` or of :func:`envelopes`.

    Returns
    -------
    list of (str, xarray.Dataset)
        The variant's label (``"track.pad_stiffness = 2e+08 N/m"``, SI with the field's
        units; several fields joined by ", ") and the study of that variant alone;
        ``[("", ds)]`` for a study that varies nothing.
    """
    vdims = _vary_dims(ds)
    if not vdims:
        return [("", ds)]
    out = []
    for values in itertools.product(*(ds[d].values for d in vdims)):
        sel = dict(zip(vdims, values))
        out.append((", ".join(_value_text(ds, d, v) for d, v in sel.items()), ds.sel(sel)))
    return out


def select_variant(ds: xr.Dataset, select) -> xr.Dataset:
    """The study of one value of each of the varied fields ``select`` names.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep` that varies model fields (``vary``).
    select : mapping of str to float, SI
        ``{"SECTION.FIELD": value}``: a varied field and one of its values in the study
        (equal within a relative 1e-9); the field is left as a scalar coordinate.

    Raises
    ------
    ParameterError
        A field the study does not vary, or a value that is not one of the study's.
    """
    from ..errors import ParameterError

    vdims = _vary_dims(ds)
    for key, value in dict(select).items():
        if key not in vdims:
            held = (f"it varies {', '.join(vdims)}" if vdims else "it varies no model field")
            raise ParameterError(f"select {key}: the study does not vary {key}; {held}")
        values = ds[key].values.astype(float)
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"select {key} = {value!r}: not a number") from None
        hit = np.nonzero(np.isclose(values, value, rtol=1e-9, atol=0.0))[0]
        if not hit.size:
            raise ParameterError(f"select {key} = {value:g}: not a value of the study; its "
                                 f"values: {', '.join(f'{x:g}' for x in values)}")
        ds = ds.isel({key: int(hit[0])})
    return ds


def envelope_table(env: xr.Dataset) -> str:
    """Text table of :func:`envelopes` (speeds in km/h, forces in kN, lengths in mm; with
    track loads the highest and lowest pad force, the highest ballast force [kN] and the
    highest rail bending moment [kN m] over the positions).

    A study with varied model fields gets one block per variant, headed by the variant's
    values (SI, with their units).  A round wheel's rows show no depth (it does not depend on
    it: one row per speed).  A speed-by-depth study of more than :data:`MAX_TABLE_ROWS` rows
    (e.g. the map study's 722) is printed compactly instead: per flat type the highest force
    [kN] as a matrix, a row per depth and a column per speed, marked where contact is lost.

    Parameters
    ----------
    env : xarray.Dataset
        A result of :func:`envelopes`.
    """
    n_rows = env.sizes["flat"] * env.sizes["depth"] * env.sizes["speed"]
    block = (_matrix_block if n_rows > MAX_TABLE_ROWS and env.sizes["depth"] > 1
             and env.sizes["speed"] > 1 else _block)
    variants = study_variants(env)
    if not variants[0][0]:
        return "\n".join(block(env))
    return "\n\n".join("\n".join([head] + block(sub)) for head, sub in variants)
