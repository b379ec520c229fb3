"""Reductions of a parameter study over the impact positions (the paper's Figures 6 and 9).

:func:`envelopes` reduces a :func:`wheelrail.studies.sweep` result over the impact
positions: highest and lowest maximum contact force [N], lowest minimum force [N], loss of
contact at any position and the number of such positions, and per (flat, depth, *vary) the
lowest speed of the grid [m/s] with loss of contact; of a study with track loads also the
highest and lowest pad force, the highest ballast force [N] and the highest rail bending
moment [N m] over the positions, and the static values.  The dimensions of varied model fields
(``vary``) are kept.  :func:`envelope_table` prints it (speeds in km/h, forces in kN, moments
in kN m, lengths in mm; the values of varied fields in SI with their units, one block per
variant).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import xarray as xr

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

__all__ = ["envelopes", "envelope_table"]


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
        for depth in env["depth"].values:
            e = env.sel(flat=flat, depth=depth)
            length = float(e["length"]) if "length" in e.coords else math.nan
            for v in env["speed"].values:
                s = e.sel(speed=v)
                row = (f"{str(flat):8s} {depth * 1e3:6.2f} {length * 1e3:7.1f} {v * 3.6:7.1f} "
                       f"{float(s['max_force']) / 1e3:8.1f} "
                       f"{float(s['max_force_lowest']) / 1e3:8.1f} "
                       f"{float(s['min_force']) / 1e3:8.1f} {int(s['n_loss_of_contact']):6d}")
                if loads:
                    row += "".join(f" {float(s[n]) / 1e3:7.1f}" for n in (
                        "max_pad_force", "min_pad_force", "max_ballast_force",
                        "max_bending_moment"))
                lines.append(row)
            fl = float(e["first_loss_speed"])
            where = "never" if math.isnan(fl) else f"{fl * 3.6:g} km/h"
            firsts.append(f"first loss of contact, {flat} flat {depth * 1e3:g} mm: {where}")
    return lines + [""] + firsts


def _value_text(env, dim, value) -> str:
    unit = env[dim].attrs.get("units", "")
    unit = "" if unit in ("", "1", "-") else f" {unit}"
    return f"{dim} = {value:g}{unit}"


def envelope_table(env: xr.Dataset) -> str:
    """Text table of :func:`envelopes` (speeds in km/h, forces in kN, lengths in mm; with
    track loads the highest and lowest pad force, the highest ballast force [kN] and the
    highest rail bending moment [kN m] over the positions).

    A study with varied model fields gets one block per variant, headed by the variant's
    values (SI, with their units).

    Parameters
    ----------
    env : xarray.Dataset
        A result of :func:`envelopes`.
    """
    vdims = _vary_dims(env)
    if not vdims:
        return "\n".join(_block(env))
    blocks = []
    for values in itertools.product(*(env[d].values for d in vdims)):
        sel = dict(zip(vdims, values))
        head = ", ".join(_value_text(env, d, v) for d, v in sel.items())
        blocks.append("\n".join([head] + _block(env.sel(sel))))
    return "\n\n".join(blocks)
