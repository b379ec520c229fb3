"""Reductions of a parameter study over the impact positions (the paper's Figures 6 and 9).

:func:`envelopes` reduces a :func:`wheelrail.studies.sweep` result over the impact
positions: highest and lowest maximum contact force [N], lowest minimum force [N], loss of
contact at any position and the number of such positions, and per (flat, depth) the lowest
speed of the grid [m/s] with loss of contact.  :func:`envelope_table` prints it (speeds in
km/h, forces in kN, lengths in mm).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

__all__ = ["envelopes", "envelope_table"]


def envelopes(ds: xr.Dataset) -> xr.Dataset:
    """Reduce a study over the impact positions.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep`.

    Returns
    -------
    xarray.Dataset
        Over (flat, depth, speed): ``max_force`` [N] (highest maximum over the positions),
        ``max_force_lowest`` [N] (lowest maximum), ``min_force`` [N] (lowest minimum),
        ``loss_of_contact`` (bool, at any position) and ``n_loss_of_contact`` (number of
        positions with loss of contact); over (flat, depth): ``first_loss_speed`` [m/s], the
        lowest speed of the grid at which contact is lost (NaN if never).
    """
    loss = ds["loss_of_contact"].astype(bool)
    lost_any = loss.any("position")
    speeds = ds["speed"].values
    la = lost_any.transpose("flat", "depth", "speed").values
    first = np.full(la.shape[:2], np.nan)
    for a in range(la.shape[0]):
        for b in range(la.shape[1]):
            hit = speeds[la[a, b]]
            if hit.size:
                first[a, b] = hit.min()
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
            first_loss_speed=(("flat", "depth"), first, dict(
                units="m/s", long_name="lowest speed of the grid with loss of contact")),
        ),
        attrs=dict(ds.attrs, n_positions=int(ds.sizes["position"])),
    )
    return env


def envelope_table(env: xr.Dataset) -> str:
    """Text table of :func:`envelopes` (speeds in km/h, forces in kN, lengths in mm)."""
    n_pos = env.attrs.get("n_positions", "?")
    head = (f"{'flat':8s} {'depth':>6s} {'length':>7s} {'speed':>7s} {'max F':>8s} "
            f"{'lowest':>8s} {'min F':>8s} {'lost':>6s}\n"
            f"{'':8s} {'[mm]':>6s} {'[mm]':>7s} {'[km/h]':>7s} {'[kN]':>8s} "
            f"{'max [kN]':>8s} {'[kN]':>8s} {'of ' + str(n_pos):>6s}")
    lines = [head]
    firsts = []
    for flat in env["flat"].values:
        for depth in env["depth"].values:
            e = env.sel(flat=flat, depth=depth)
            length = float(e["length"]) if "length" in e.coords else math.nan
            for v in env["speed"].values:
                s = e.sel(speed=v)
                lines.append(
                    f"{str(flat):8s} {depth * 1e3:6.2f} {length * 1e3:7.1f} {v * 3.6:7.1f} "
                    f"{float(s['max_force']) / 1e3:8.1f} {float(s['max_force_lowest']) / 1e3:8.1f} "
                    f"{float(s['min_force']) / 1e3:8.1f} {int(s['n_loss_of_contact']):6d}")
            fl = float(e["first_loss_speed"])
            where = "never" if math.isnan(fl) else f"{fl * 3.6:g} km/h"
            firsts.append(f"first loss of contact, {flat} flat {depth * 1e3:g} mm: {where}")
    return "\n".join(lines + [""] + firsts)
