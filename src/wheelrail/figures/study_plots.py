"""Figures of studies: the force over speed (paper Fig. 6) and over depth (Fig. 9) of every
impact position, the speed-by-depth map and the contact models compared.

No physics here: every function takes a study Dataset (:func:`wheelrail.studies.sweep`) and
draws it with the helpers of :mod:`wheelrail.results.plotting` (matplotlib is imported only
when a figure is drawn).  Axes follow the paper's conventions: forces in kN, speeds in km/h,
depths in mm.
"""

from __future__ import annotations

from ..contact.registry import contact_series
from ..model.units import KMH_PER_M_S
from ..results import plotting
from .result import FigureResult

__all__ = [
    "STUDY_QUANTITIES",
    "FLAT_STYLES",
    "CONTACT_STYLES",
    "study_quantity",
    "plot_study_speed",
    "plot_study_depth",
    "plot_study_map",
    "plot_contact_models",
]

# ---------------------------------------------------------------------------- paper figures
#: what a study figure over speed can draw: name -> (the study's variables, drawn per impact
#: position, the axis label, the static variable of the study or None for the preload, the
#: static line's label)
STUDY_QUANTITIES = {
    "contact_force": (("max_force", "min_force"), "contact force [kN]", None, "static load"),
    "pad_force": (("max_pad_force", "min_pad_force"), "rail-seat (pad) force [kN]",
                  "static_pad_force", "static, preload above the sleeper"),
    "ballast_force": (("max_ballast_force",), "ballast force [kN]", "static_ballast_force",
                      "static, preload above the sleeper"),
    "bending_moment": (("max_bending_moment",), "rail bending moment [kN m]",
                       "static_bending_moment", "static, preload above the rail point"),
}

#: marker and grey level per flat type, as in the paper's Figures 6 and 9
FLAT_STYLES = {
    "rounded": dict(marker="o", color="0.25", label="rounded flat"),
    "new": dict(marker="s", color="0.6", label="new flat"),
    "none": dict(marker="^", color="0.0", label="round wheel"),
}



def _series(ds):
    """(flat, depth) combinations of a study with their label suffix (depth and length)."""
    out = []
    for flat in ds["flat"].values:
        for depth in ds["depth"].values:
            suffix = ""
            if str(flat) != "none":
                suffix = f" {depth * 1e3:g} mm deep"
                if "length" in ds.coords:
                    length = float(ds["length"].sel(flat=flat, depth=depth))
                    suffix += f", {length * 1e3:.3g} mm long"
            out.append((str(flat), depth, suffix))
    return out


def _plot_study(ds, dim, scale, xlabel, series, title, path, title_size=None,
                quantity="contact_force"):
    """Max and min force of every impact position over ``dim`` for each (flat, depth) series
    (or another of :data:`STUDY_QUANTITIES`)."""
    import numpy as np

    from ..errors import ParameterError

    names, ylabel, static, static_label = study_quantity(ds, quantity)

    varied = [d for d in ds["max_force"].dims if d not in ("flat", "depth", "speed", "position")]
    if varied:
        raise ParameterError(
            f"the study varies {', '.join(varied)}: plot one variant at a time, e.g. "
            f"ds.sel({{{varied[0]!r}: value}}) or ds.isel({{{varied[0]!r}: 0}})")
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.5), layout="constrained")
    xv = ds[dim].values * scale
    n_pos = ds.sizes["position"]
    xx = np.repeat(xv[:, None], n_pos, axis=1)
    for flat, sub, suffix in series:
        st = FLAT_STYLES.get(flat, dict(marker="x", color="k", label=flat))
        which = "max and min" if len(names) == 2 else "max"
        for var in names:
            F = sub[var].transpose(dim, "position").values / 1e3
            ax.plot(xx.ravel(), F.ravel(), ls="none", marker=st["marker"], ms=4, mfc="none",
                    mec=st["color"],
                    label=f"{st['label']}{suffix} ({which})" if var == names[0] else None)
    if static is None:
        plotting.static_line(ax, ds)
    elif static in ds and ds[static].ndim == 0:
        ax.axhline(float(ds[static]) / 1e3, color="0.5", lw=0.8, ls="--", label=static_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=title_size)
    return plotting.finish_figure(fig, path)


def study_quantity(ds, quantity):
    """The entry of ``quantity`` in :data:`STUDY_QUANTITIES` (the study's variables, axis
    label, static variable and its label); ParameterError when the quantity is unknown or
    the study lacks it.

    Parameters
    ----------
    ds : xarray.Dataset
        A study (:func:`wheelrail.studies.sweep`).
    quantity : str
        A key of :data:`STUDY_QUANTITIES`.
    """
    from ..errors import ParameterError

    if quantity not in STUDY_QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r}: not one of "
                             f"{', '.join(STUDY_QUANTITIES)}")
    names = STUDY_QUANTITIES[quantity][0]
    missing = [n for n in names if n not in ds]
    if missing:
        raise ParameterError(f"the study holds no {', '.join(missing)}: run it with track "
                             f"loads (wheelrail sweep --track-loads, sweep(track_loads=True)) "
                             f"to draw the {quantity.replace('_', ' ')}")
    return STUDY_QUANTITIES[quantity]


def _points_words(ds, quantity) -> str:
    """Where a study's track load ``quantity`` is taken, from its attributes: "sleepers at
    x = -0.65, 0, 0.65, 1.3 m" ("" for the contact force or when not recorded)."""
    key, what = (("track_load_rail_points", "rail points") if quantity == "bending_moment"
                 else ("track_load_sleepers", "sleepers"))
    if quantity == "contact_force" or key not in ds.attrs:
        return ""
    import numpy as np

    xs = ", ".join(f"{float(v):g}" for v in np.atleast_1d(ds.attrs[key]))
    return f", {what} at x = {xs} m"


#: how a study figure's title names each quantity (the highest and lowest over its points)
_QUANTITY_TITLES = {
    "contact_force": "maximum and minimum contact force",
    "pad_force": "maximum and minimum rail-seat (pad) force",
    "ballast_force": "maximum ballast force",
    "bending_moment": "maximum rail bending moment",
}


def plot_study_speed(ds, path=None, title=None, quantity="contact_force", variants=None):
    """Maximum and minimum contact force of every impact position over speed (paper Fig. 6).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep` with a ``speed`` dimension.
    path : str or Path, optional
    title : str, optional
    quantity : str
        What is drawn (:data:`STUDY_QUANTITIES`): ``"contact_force"`` (the maximum and the
        minimum [kN]), ``"pad_force"`` (the highest and the lowest over the sleepers [kN]),
        ``"ballast_force"`` [kN] or ``"bending_moment"`` [kN m] (the highest over the
        sleepers or rail points) of a study with track loads, with its static value dashed.
    variants : list of (str, xarray.Dataset), optional
        Of a study that varies model fields, its variants with their labels
        (:func:`wheelrail.studies.study_variants`): drawn overlaid, per flat type and variant
        the highest value over the positions at each speed (and the lowest of a two-sided
        quantity, dotted), one line each, labelled.

    Returns
    -------
    matplotlib.figure.Figure
    """
    study_quantity(ds, quantity)
    variants = [("", ds)] if variants is None else list(variants)
    if title is None:
        title = (f"{_QUANTITY_TITLES[quantity]} over speed\n"
                 f"{ds.sizes['position']} impact positions per speed"
                 f"{_points_words(ds, quantity)}{_selected_words(ds)}")
        if variants[0][0]:
            title = title.replace(" per speed", " per speed, highest (and lowest) of each "
                                                 "variant", 1)
        title = plotting.model_title(title, ds.attrs)
    if variants[0][0]:
        return _plot_variants(variants, quantity, title, path)
    series = [(flat, ds.sel(flat=flat, depth=depth), suffix) for flat, depth, suffix in _series(ds)]
    return _plot_study(ds, "speed", KMH_PER_M_S, "train speed v [km/h]", series, title, path,
                       title_size=10 if quantity != "contact_force" or _selected_words(ds)
                       else None, quantity=quantity)


def _selected_words(ds) -> str:
    """The variant a study was reduced to (its varied fields left as scalar coordinates,
    :func:`wheelrail.studies.select_variant`): "; track.pad_stiffness = 2e+08 N/m"."""
    words = []
    for name, c in ds.coords.items():
        if "." in str(name) and c.ndim == 0:
            unit = c.attrs.get("units", "")
            unit = "" if unit in ("", "1", "-") else f" {unit}"
            words.append(f"{name} = {float(c):g}{unit}")
    return "; " + ", ".join(words) if words else ""


def _plot_variants(variants, quantity, title, path):
    """A study over speed that varies model fields: per flat type and variant the highest
    value over the positions at each speed (solid), and of a two-sided quantity the lowest
    (dotted), one colour per variant, one marker per flat type, labelled."""
    names, ylabel, static, static_label = STUDY_QUANTITIES[quantity]
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 5.8), layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["k"])
    for i, (label, sub) in enumerate(variants):
        colour = colours[i % len(colours)]
        for flat, depth, suffix in _series(sub):
            one = sub.sel(flat=flat, depth=depth)
            st = FLAT_STYLES.get(flat, dict(marker="x", label=flat))
            v = one["speed"].values * KMH_PER_M_S
            for k, var in enumerate(names):
                y = one[var].max("position") if k == 0 else one[var].min("position")
                ax.plot(v, y.values / 1e3, color=colour, marker=st["marker"], ms=4, mfc="none",
                        ls="-" if k == 0 else ":", lw=1.2,
                        label=f"{st['label']}{suffix}, {label}" if k == 0 else None)
    ax.set_xlabel("train speed v [km/h]")
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=7)
    ax.set_title(title, fontsize=9)
    return plotting.finish_figure(fig, path)


def plot_study_depth(ds, path=None, title=None):
    """Maximum and minimum contact force of every impact position over depth (paper Fig. 9).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep` with one speed.
    path : str or Path, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    series = [(str(flat), ds.sel(flat=flat).isel(speed=0), "") for flat in ds["flat"].values]
    if title is None:
        v = float(ds["speed"].values[0]) * KMH_PER_M_S
        ratio = ds.attrs.get("length_ratio")
        extra = (f"; rounded flats {ratio:g} times as long as a new flat of their depth"
                 if ratio is not None else "")
        title = plotting.model_title(f"maximum and minimum contact force over flat depth at "
                                     f"{v:g} km/h\n"
                                     f"{ds.sizes['position']} impact positions per depth{extra}"
                                     f"{_selected_words(ds)}", ds.attrs)
    return _plot_study(ds, "depth", 1e3, "flat depth d [mm]", series, title, path, title_size=10)


def _map_lengths(ds, flat) -> str:
    """The lengths of one flat type of a study in words: "l = l0", "l = 1.76 l0", "l = 100 mm"."""
    if flat == "none":
        return "no flat"
    if flat == "new":
        return "l = l0 of its depth"
    ratio = ds.attrs.get("length_ratio")
    if ratio is not None:
        return f"l = {float(ratio):.3g} l0"
    if "length" not in ds.coords:
        return "length not recorded"
    mm = ds["length"].sel(flat=flat).values * 1e3
    lo, hi = float(mm.min()), float(mm.max())
    return f"l = {lo:.3g} mm" if f"{lo:.3g}" == f"{hi:.3g}" else f"l = {lo:.3g}-{hi:.3g} mm"


def plot_study_map(ds, path=None, limit=None, title=None, limit_status=None):
    """Highest contact force over the impact positions as filled contours over speed and depth.

    One panel per flat type of the study, x: train speed [km/h], y: flat depth [mm], one
    shared colour scale [kN]; with ``limit`` the contour line of that force, labelled.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep` over at least 2 speeds and 2 depths.
    path : str or Path, optional
    limit : float, N, optional
        Force whose contour line is drawn (e.g. 250e3).
    title : str, optional
        Figure title; default says what is drawn and over how many impact positions.
    limit_status : dict, optional
        With ``limit``: per flat type the status of the limit at each speed (in the study's
        order; :func:`wheelrail.studies.limit_depths`): a speed where it is ``"not
        reached"`` is marked at the deepest depth (a red triangle up), one where it is
        ``"exceeded"`` at the shallowest depth already at the shallowest (down).

    Returns
    -------
    FigureResult
        The figure, no findings (:func:`wheelrail.figures.map_figure` adds the limit depths),
        and as ``data`` the map: ``speed_kmh`` (n_speed,), ``depth_mm`` (n_depth,),
        ``max_force_kN`` ({flat: (n_depth, n_speed) array}, the highest maximum over the
        positions, i.e. ``envelopes(ds)["max_force"]``), ``limit_kN`` and ``filled`` /
        ``limit_lines`` ({flat: QuadContourSet}, no entry where the limit lies outside a
        panel's forces).
    """
    import math

    import numpy as np
    from matplotlib.ticker import MaxNLocator

    from ..errors import ParameterError

    varied = [d for d in ds["max_force"].dims if d not in ("flat", "depth", "speed", "position")]
    if varied:
        raise ParameterError(
            f"the study varies {', '.join(varied)}: plot one variant at a time, e.g. "
            f"ds.sel({{{varied[0]!r}: value}}) or ds.isel({{{varied[0]!r}: 0}})")
    few = [f"{ds.sizes[d]} {d}{'s' if ds.sizes[d] != 1 else ''}" for d in ("speed", "depth")
           if ds.sizes[d] < 2]
    if few:
        raise ParameterError(f"the study has {' and '.join(few)}: a speed-by-depth map needs at "
                             f"least 2 speeds and 2 depths")
    if limit is not None and not (math.isfinite(limit) and limit > 0):
        raise ParameterError(f"limit = {limit!r} N: outside the valid range (0, inf) N")
    order = np.argsort(ds["speed"].values)
    speed = ds["speed"].values[order] * KMH_PER_M_S
    dorder = np.argsort(ds["depth"].values)
    depth = ds["depth"].values[dorder] * 1e3
    top = ds["max_force"].max("position")
    flats = [str(f) for f in ds["flat"].values]
    forces = {f: top.sel(flat=f).transpose("depth", "speed").values[dorder][:, order] / 1e3
              for f in flats}
    every = np.concatenate([z.ravel() for z in forces.values()])
    lo, hi = float(np.nanmin(every)), float(np.nanmax(every))
    if hi <= lo:
        hi = lo + 1.0
    levels = MaxNLocator(nbins=14).tick_values(lo, hi)
    plt = plotting.pyplot()
    fig, axes = plt.subplots(1, len(flats), figsize=(4.6 * len(flats) + 1.2, 4.8),
                             layout="constrained", sharey=True, squeeze=False)
    axes = list(axes[0])
    vv, dd = np.meshgrid(speed, depth)
    filled, lines = {}, {}
    limit_kn = None if limit is None else float(limit) / 1e3
    for ax, flat in zip(axes, flats):
        z = forces[flat]
        filled[flat] = ax.contourf(speed, depth, z, levels=levels, cmap="viridis", extend="neither")
        ax.plot(vv.ravel(), dd.ravel(), ls="none", marker=".", ms=1.5, color="k", alpha=0.35)
        if limit_kn is not None:
            if np.nanmin(z) < limit_kn < np.nanmax(z):
                cs = ax.contour(speed, depth, z, levels=[limit_kn], colors="red", linewidths=2.0)
                text = f"limit {limit_kn:g} kN"
                ax.clabel(cs, fmt={limit_kn: text}, fontsize=9, colors="red", inline=True)
                ax.plot([], [], color="red", lw=2.0, label=text)   # where clabel finds no room
                ax.legend(loc="lower left", fontsize=8, framealpha=0.8)
                lines[flat] = cs
            else:
                side = "below" if np.nanmax(z) <= limit_kn else "above"
                ax.text(0.03, 0.97, f"{side} the limit {limit_kn:g} kN everywhere",
                        transform=ax.transAxes, va="top", fontsize=9, color="red",
                        bbox=dict(fc="white", ec="none", alpha=0.8))
        if limit_kn is not None and limit_status and flat in limit_status and flat != "none":
            st = np.asarray(limit_status[flat])[order]
            said = []
            for state, y, marker, words in (
                    ("not reached", depth[-1], "^", f"\u25b2 not reached by {depth[-1]:g} mm"),
                    ("exceeded", depth[0], "v", f"\u25bc reached at {depth[0]:g} mm already")):
                at = speed[st == state]
                if at.size:
                    ax.plot(at, np.full(at.size, y), ls="none", marker=marker, ms=7,
                            color="red", clip_on=False, gid=f"limit {state}")
                    said.append(words)
            if said:
                ax.text(0.97, 0.97, "\n".join(said), transform=ax.transAxes, ha="right",
                        va="top", fontsize=8, color="red",
                        bbox=dict(fc="white", ec="none", alpha=0.8))
        label = FLAT_STYLES.get(flat, dict(label=flat))["label"]
        ax.set_title(f"{label}, {_map_lengths(ds, flat)}", fontsize=10)
        ax.set_xlabel("train speed v [km/h]")
    axes[0].set_ylabel("flat depth d [mm]")
    fig.colorbar(filled[flats[0]], ax=axes, label="highest contact force [kN]")
    if title is None:
        title = plotting.model_title(f"highest contact force over {ds.sizes['position']} impact "
                                     f"positions, by speed and flat depth{_selected_words(ds)}",
                                     ds.attrs)
    fig.suptitle(title, fontsize=11)
    data = dict(speed_kmh=speed, depth_mm=depth, max_force_kN=forces, limit_kN=limit_kn,
                filled=filled, limit_lines=lines)
    return FigureResult(plotting.finish_figure(fig, path), data=data)


#: line style of each series of the contact-models figure (wheelrail.figures.CONTACT_SERIES)
CONTACT_STYLES = {s.key: s.style for s in contact_series()}


def plot_contact_models(ds, path=None, title=None):
    """Figure 6 for each contact model: per flat type, the highest and lowest maximum force
    over the impact positions (a band around a line of the highest) and the lowest minimum
    force (thin) over speed, one colour per series.

    Parameters
    ----------
    ds : xarray.Dataset
        Over (contact, flat, depth, speed, position), e.g.
        :func:`wheelrail.figures.contact_models_study`.
    path : str or Path, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = plotting.pyplot()
    flats = [str(f) for f in ds["flat"].values]
    fig, axes = plt.subplots(1, len(flats), figsize=(6.0 * len(flats), 6.0),
                             layout="constrained", squeeze=False)
    v = ds["speed"].values * KMH_PER_M_S
    for ax, flat in zip(axes[0], flats):
        for label in ds["contact"].values:
            st = CONTACT_STYLES.get(str(label), dict(color="0.4", ls="-", label=str(label)))
            sub = ds.sel(contact=label, flat=flat).isel(depth=0)
            top = sub["max_force"].max("position").values / 1e3
            low = sub["max_force"].min("position").values / 1e3
            fmin = sub["min_force"].min("position").values / 1e3
            ax.fill_between(v, low, top, color=st["color"], alpha=0.15, lw=0)
            ax.plot(v, top, color=st["color"], ls=st["ls"], lw=1.6, label=st["label"])
            ax.plot(v, fmin, color=st["color"], ls=st["ls"], lw=0.8)
        plotting.static_line(ax, ds)
        depth = float(ds["depth"].values[0]) * 1e3
        ax.set_title(f"{flat} flat, {depth:g} mm deep" if flat != "none" else "round wheel")
        ax.set_xlabel("train speed v [km/h]")
        ax.grid(True, lw=0.3)
        ax.set_ylim(bottom=0.0)
    axes[0][0].set_ylabel("contact force [kN]: max (band over the positions), min (thin)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=8)
    fig.suptitle(title or f"maximum and minimum contact force over speed for each contact model, "
                          f"{ds.sizes['position']} impact positions per speed", fontsize=11)
    return plotting.finish_figure(fig, path)

