"""Figures of single results (matplotlib is imported only when a figure is drawn).

No physics here: every function takes a result Dataset (or arrays computed elsewhere, see
:mod:`wheelrail.figures.paper`) and draws it.  Axes follow the paper's conventions: forces in kN,
speeds in km/h, depths in mm.
"""

from __future__ import annotations

from ..contact.registry import CONTACT_LAWS, contact_law, contact_series

__all__ = [
    "model_description",
    "plot_result",
    "save_figure",
    "plot_greens",
    "plot_receptance",
    "plot_results_side_by_side",
    "plot_spring_forces",
    "plot_study_speed",
    "plot_study_depth",
    "plot_study_map",
    "plot_track_loads",
    "plot_force_spectrum",
    "plot_contact_models",
    "CONTACT_STYLES",
    "flat_description",
    "FLAT_STYLES",
    "STUDY_QUANTITIES",
    "SPECTRUM_F_MAX",
    "SPECTRUM_RANGE_DB",
]

#: highest frequency [Hz] a force spectrum figure shows (or the Nyquist frequency if lower):
#: above a few kHz the contact filter and the time step leave little that means anything
SPECTRUM_F_MAX = 5000.0
#: a force spectrum figure shows this many dB below its peak
SPECTRUM_RANGE_DB = 80.0


def _plt():
    """``matplotlib.pyplot``, imported on first use.

    The backend is left to matplotlib (``MPLBACKEND``, matplotlibrc, or its own default,
    which falls back to Agg where no display can be opened) and never switched here, so
    Jupyter's inline backend and macOS's native one keep working and a headless machine
    still writes figures to files.  Nothing here calls ``plt.show()``.
    """
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path) -> None:
    """Save ``fig`` to ``path``; the format (PNG, PDF, SVG) follows the extension."""
    fig.savefig(path, dpi=150, bbox_inches="tight")


def flat_description(attrs) -> str:
    """The wheel of a result in words: "round wheel", "new flat 0.9 mm deep, 80 mm long", ...

    Parameters
    ----------
    attrs : dict
        A result's ``attrs`` (``flat_kind``, ``flat_depth`` [m], ``flat_length`` [m],
        ``wheel_radius`` [m]).  The length of a new flat is l0 of its depth (paper eq. 1).
    """
    kind = str(attrs.get("flat_kind", ""))
    if kind in ("none", ""):
        return "round wheel" if kind == "none" else "wheel"
    depth = float(attrs.get("flat_depth", float("nan")))
    if kind == "new":
        from ..model.flats import new_flat_length

        radius = attrs.get("wheel_radius")
        if radius is None:
            return f"new flat {depth * 1e3:g} mm deep"
        length = new_flat_length(depth, float(radius))
        return f"new flat {depth * 1e3:g} mm deep, {length * 1e3:.1f} mm long"
    return f"{kind} flat {depth * 1e3:g} mm deep, {float(attrs.get('flat_length', 0)) * 1e3:g} mm long"


def model_description(attrs) -> str:
    """The contact model and the flat's mapping of a result or study in words: "Winkler
    bedding, time-preserving mapping", "Winkler bedding, the paper's mapping", "elastic
    half-space", ... ("" when the attributes do not say).

    Parameters
    ----------
    attrs : dict
        ``attrs`` of a result or study (``contact_model``, ``flat_mapping``).
    """
    model = str(attrs.get("contact_model", ""))
    if not model:
        return ""
    if model not in {m.value for m in CONTACT_LAWS}:
        return model
    return contact_law(model).describe(str(attrs.get("flat_mapping", "time-preserving")))


def _with_model(title: str, attrs) -> str:
    """``title`` with the model of ``attrs`` (:func:`model_description`) on a line of its own."""
    words = model_description(attrs)
    return f"{title}\n{words}" if words else title


def _run_description(attrs) -> str:
    """Speed and impact position of a result: "50 km/h, impact position 0.2 L_S"."""
    return (f"{float(attrs.get('run_speed', float('nan'))) * 3.6:.0f} km/h, impact position "
            f"{float(attrs.get('run_impact_position', 0)):g} L_S")


def _impact_label(attrs) -> str:
    if str(attrs.get("flat_kind", "")) == "none":
        return "\u03c6 = 0 (reference point at the bottom)"
    return "\u03c6 = 0 (flat's centre at the bottom)"


def plot_result(ds, path=None, axes=None, title=None, xlim="impact"):
    """Wheel and rail displacement (upper) and contact force (lower) over x (paper Fig. 7).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate`.
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    axes : pair of matplotlib Axes, optional
        Draw into these instead of a new figure.
    title : str, optional
    xlim : "impact", None or (float, float), m
        x range: "impact" shows 0.3 m before the impact position to the end, None all.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6), layout="constrained")
    else:
        fig = axes[0].figure
    x = ds["x"].values
    x_imp = ds.attrs.get("x_impact", None)
    ax1, ax2 = axes
    ax1.plot(x, ds["wheel_displacement"].values * 1e3, "k-", label="wheel")
    ax1.plot(x, ds["rail_displacement"].values * 1e3, "k--", label="rail")
    ax1.set_ylabel("displacement [mm] (down)")
    ax1.invert_yaxis()
    ax1.legend(loc="best")
    ax2.plot(x, ds["contact_force"].values / 1e3, "k-", label="contact force")
    _static_line(ax2, ds)
    ax2.set_ylabel("contact force [kN]")
    ax2.set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)")
    for ax in axes:
        if x_imp is not None:
            ax.axvline(x_imp, color="0.5", lw=0.8,
                       label=_impact_label(ds.attrs) if ax is ax2 else None)
        ax.grid(True, lw=0.3)
    ax2.legend(loc="best", fontsize=8)
    if title is None:
        title = _with_model(f"{flat_description(ds.attrs)}\n{_run_description(ds.attrs)}",
                            ds.attrs)
    ax1.set_title(title, fontsize=11)
    if isinstance(xlim, str) and xlim == "impact" and x_imp is not None:
        xlim = (max(x[0], x_imp - 0.3), x[-1])
    if xlim is not None and not isinstance(xlim, str):
        ax2.set_xlim(*xlim)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_track_loads(ds, path=None, title=None, xlim="sleepers"):
    """Pad (upper) and ballast (lower) forces of each sleeper over the wheel position x.

    A line per sleeper, labelled with its position, the static value under the preload
    above the sleeper dashed, forces in kN (compression positive) and the impact position
    marked, as the paper's Figure 7 draws the contact force.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` with ``track_loads`` (``pad_force``,
        ``ballast_force`` [N] over (time, sleeper), ``sleeper_x`` [m], ``static_*`` [N]).
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    title : str, optional
        Default: the flat, the speed and the impact position.
    xlim : "sleepers", None or (float, float), m
        x range: "sleepers" from half a bay before the first sleeper to half a bay after
        the last (within the run), None the whole run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    from ..errors import ParameterError

    if "pad_force" not in ds or "ballast_force" not in ds:
        raise ParameterError("the result holds no track loads: run it with "
                             "wheelrail.simulate(model, track_loads=True) (wheelrail figure "
                             "track-loads)")
    plt = _plt()
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained")
    x = ds["x"].values
    sx = ds["sleeper_x"].values
    x_imp = ds.attrs.get("x_impact")
    panels = (("pad_force", "rail-seat (pad) force [kN]"), ("ballast_force", "ballast force [kN]"))
    for ax, (name, ylabel) in zip(axes, panels):
        F = ds[name].values / 1e3
        static = ds[f"static_{name}"].values / 1e3
        for j, xs in enumerate(sx):
            ax.plot(x, F[:, j], color=f"C{j}", lw=1.8 - 0.3 * (j % 3),
                    label=f"sleeper at x = {xs:g} m")
            ax.axvline(xs, color=f"C{j}", lw=0.6, ls=":")
        if np.allclose(static, static[0], rtol=1e-6, atol=0.0):
            ax.axhline(static[0], color="0.4", lw=0.9, ls="--",
                       label="static, preload above the sleeper")
        else:
            for j, xs in enumerate(sx):
                ax.axhline(static[j], color=f"C{j}", lw=0.9, ls="--",
                           label=f"static, preload above x = {xs:g} m")
        if x_imp is not None:
            ax.axvline(x_imp, color="0.5", lw=0.8,
                       label=_impact_label(ds.attrs) if ax is axes[1] else None)
        ax.set_ylabel(f"{ylabel} (compression +)")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.grid(True, lw=0.3)
        ax.legend(loc="best", fontsize=7)
    axes[1].set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)")
    if title is None:
        title = _with_model(f"{flat_description(ds.attrs)}\n{_run_description(ds.attrs)}",
                            ds.attrs)
    axes[0].set_title(title, fontsize=11)
    if isinstance(xlim, str) and xlim == "sleepers":
        half = 0.5 * float(ds.attrs.get("track_sleeper_spacing", 0.0))
        lo, hi = max(x[0], float(sx.min()) - half), min(x[-1], float(sx.max()) + half)
        xlim = (lo, hi) if hi > lo else None
    if xlim is not None and not isinstance(xlim, str):
        axes[1].set_xlim(*xlim)
    return _finish(fig, path)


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


def _finish(fig, path):
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_greens(t_wheel, g_wheel, curves, path=None, x0=None):
    """Green's function of the wheel (a) and moving Green's functions of the track (b), Fig. 4.

    Parameters
    ----------
    t_wheel : ndarray, shape (n,), s
    g_wheel : ndarray, shape (n,), m/(N s)
        Wheel displacement at the contact point per unit impulse.
    curves : list of (str, ndarray, ndarray)
        (label, t [s], g [m/(N s)]) of each moving Green's function of the track.
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    x0 : float, m, optional
        Excitation position within the bay (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 7), layout="constrained")
    ax1.plot(t_wheel * 1e3, g_wheel * 1e6, "k-")
    ax1.set_title("(a) wheel, at the contact point")
    ax1.set_ylabel("g_W [\u00b5m/(N s)]")
    # the curves coincide over the first milliseconds and differ in the tail, where the
    # loaded point has moved on: each its own colour, line style and width, the tail enlarged
    styles = ["-", "--", "-.", ":"]
    tail = ax2.inset_axes([0.45, 0.42, 0.53, 0.5])
    for i, (label, t, g) in enumerate(curves):
        style = dict(color=f"C{i}", ls=styles[i % len(styles)], lw=2.0 - 0.4 * (i % 3))
        ax2.plot(t * 1e3, g * 1e6, label=label, **style)
        late = t >= 4e-3
        tail.plot(t[late] * 1e3, g[late] * 1e6, **style)
    tail.set_title("tail, enlarged", fontsize=8)
    tail.tick_params(labelsize=7)
    tail.grid(True, lw=0.3)
    where = "" if x0 is None else f"\nimpulse at x0 = {x0:.3f} m from a sleeper"
    ax2.set_title(f"(b) track, moving Green's functions{where}")
    ax2.set_ylabel("g_R,v [\u00b5m/(N s)]")
    ax2.legend(loc="upper left", bbox_to_anchor=(0.1, 0.97), title="train speed", fontsize=8,
               title_fontsize=8)
    for ax in (ax1, ax2):
        ax.set_xlabel("time t [ms]")
        ax.grid(True, lw=0.3)
        ax.axhline(0.0, color="0.5", lw=0.5)
    return _finish(fig, path)


def plot_receptance(frequency, curves, path=None, marks=()):
    """Magnitude and phase of point receptances over frequency.

    Parameters
    ----------
    frequency : ndarray, shape (n,), Hz
    curves : list of (str, ndarray of complex)
        (label, H [m/N]) per curve, H of shape (n,).
    path : str or Path, optional
    marks : list of (str, float)
        (label, frequency [Hz]) drawn as vertical dotted lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained",
                                   gridspec_kw=dict(height_ratios=[2, 1]))
    styles = ["-", "--", "-.", ":"]
    for i, (label, H) in enumerate(curves):
        ax1.loglog(frequency, np.abs(H), color="k", ls=styles[i % len(styles)], label=label)
        ax2.semilogx(frequency, np.degrees(np.angle(H)), color="k", ls=styles[i % len(styles)])
    for label, f in marks:
        for ax in (ax1, ax2):
            ax.axvline(f, color="0.5", ls=":", lw=0.8)
        ax1.text(f, ax1.get_ylim()[1], f" {label}", va="top", ha="left", fontsize=8, color="0.3")
    ax1.set_ylabel("receptance |H| [m/N]")
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("frequency f [Hz]")
    ax1.legend(loc="lower left")
    ax1.set_title("track point receptance")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3)
    return _finish(fig, path)


def plot_results_side_by_side(results, path=None, titles=None, xlim=None):
    """Displacements and contact force of several results, one column each (paper Fig. 7).

    Parameters
    ----------
    results : list of xarray.Dataset
        Results of :func:`wheelrail.simulate`.
    path : str or Path, optional
    titles : list of str, optional
    xlim : (float, float), m, optional
        Range of the wheel centre position x shown.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    n = len(results)
    fig, axes = plt.subplots(2, n, figsize=(5.5 * n, 6.5), squeeze=False, layout="constrained")
    for j, ds in enumerate(results):
        title = None if titles is None else titles[j]
        plot_result(ds, axes=(axes[0, j], axes[1, j]), title=title)
        if xlim is not None:
            for ax in axes[:, j]:
                ax.set_xlim(*xlim)
    wheels = {flat_description(ds.attrs) for ds in results}
    if titles is not None and len(wheels) == 1:
        ip = float(results[0].attrs.get("run_impact_position", 0))
        words = model_description(results[0].attrs)
        fig.suptitle(f"{wheels.pop()}, impact position {ip:g} L_S" + (f"; {words}" if words
                                                                        else ""))
    return _finish(fig, path)


def plot_spring_forces(panels, path=None, xlim=None, title=None):
    """Force distribution in the contact zone over x and x' (paper Fig. 8).

    One shared grey scale for all panels.

    Parameters
    ----------
    panels : list of dict
        Each with ``x`` (n_t,) [m] wheel centre positions, ``x_prime`` (n_s,) [m] spring
        positions, ``q`` (n_t, n_s) [N/m] force per unit length of the bedding,
        ``x_impact`` [m] (where phi = 0) and ``title``.
    path : str or Path, optional
    xlim : (float, float), m, optional
        Range of x shown (default each panel's whole run).
    title : str, optional
        Title above all panels (e.g. the flat, :func:`flat_description`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    plt = _plt()
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(7, 3.2 * n + 0.6), squeeze=False,
                             layout="constrained")
    if title:
        fig.suptitle(title)
    axes = axes[:, 0]
    vmax = 0.0
    crops = []
    for p in panels:
        x = np.asarray(p["x"])
        lo, hi = (x[0], x[-1]) if xlim is None else xlim
        sel = (x >= lo) & (x <= hi)
        q = np.asarray(p["q"])[sel] * 1e-6           # N/m -> kN/mm
        crops.append((x[sel], q))
        if q.size:
            vmax = max(vmax, float(q.max()))
    vmax = vmax or 1.0
    im = None
    for ax, p, (x, q) in zip(axes, panels, crops):
        xp = np.asarray(p["x_prime"]) * 1e3
        if x.size:
            im = ax.imshow(q.T, origin="lower", aspect="auto", cmap="Greys", vmin=0.0, vmax=vmax,
                           extent=[x[0], x[-1], xp[0], xp[-1]], interpolation="nearest")
        ax.axvline(p["x_impact"], color="k", lw=0.8, label="\u03c6 = 0 (flat's centre at the bottom)")
        ax.axhline(0.0, color="0.6", lw=0.5, ls=":")
        ax.set_ylabel("x' [mm] (ahead of wheel centre)")
        ax.set_title(p.get("title", ""))
    axes[-1].set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)")
    if im is not None:
        fig.colorbar(im, ax=list(axes), label="contact force per unit length [kN/mm]")
    return _finish(fig, path)


def _static_line(ax, ds):
    P = ds.attrs.get("static_force", ds.attrs.get("wheel_preload"))
    if P is not None:
        ax.axhline(float(P) / 1e3, color="0.5", lw=0.8, ls="--", label="static load")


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

    names, ylabel, static, static_label = _study_quantity(ds, quantity)

    varied = [d for d in ds["max_force"].dims if d not in ("flat", "depth", "speed", "position")]
    if varied:
        raise ParameterError(
            f"the study varies {', '.join(varied)}: plot one variant at a time, e.g. "
            f"ds.sel({{{varied[0]!r}: value}}) or ds.isel({{{varied[0]!r}: 0}})")
    plt = _plt()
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
        _static_line(ax, ds)
    elif static in ds and ds[static].ndim == 0:
        ax.axhline(float(ds[static]) / 1e3, color="0.5", lw=0.8, ls="--", label=static_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=title_size)
    return _finish(fig, path)


def _study_quantity(ds, quantity):
    """The entry of ``quantity`` in :data:`STUDY_QUANTITIES` (the study's variables, axis
    label, static variable and its label); ParameterError when the quantity is unknown or
    the study lacks it."""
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
    _study_quantity(ds, quantity)
    variants = [("", ds)] if variants is None else list(variants)
    if title is None:
        title = (f"{_QUANTITY_TITLES[quantity]} over speed\n"
                 f"{ds.sizes['position']} impact positions per speed"
                 f"{_points_words(ds, quantity)}{_selected_words(ds)}")
        if variants[0][0]:
            title = title.replace(" per speed", " per speed, highest (and lowest) of each "
                                                 "variant", 1)
        title = _with_model(title, ds.attrs)
    if variants[0][0]:
        return _plot_variants(variants, quantity, title, path)
    series = [(flat, ds.sel(flat=flat, depth=depth), suffix) for flat, depth, suffix in _series(ds)]
    return _plot_study(ds, "speed", 3.6, "train speed v [km/h]", series, title, path,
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
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8.0, 5.8), layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["k"])
    for i, (label, sub) in enumerate(variants):
        colour = colours[i % len(colours)]
        for flat, depth, suffix in _series(sub):
            one = sub.sel(flat=flat, depth=depth)
            st = FLAT_STYLES.get(flat, dict(marker="x", label=flat))
            v = one["speed"].values * 3.6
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
    return _finish(fig, path)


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
        v = float(ds["speed"].values[0]) * 3.6
        ratio = ds.attrs.get("length_ratio")
        extra = (f"; rounded flats {ratio:g} times as long as a new flat of their depth"
                 if ratio is not None else "")
        title = _with_model(f"maximum and minimum contact force over flat depth at {v:g} km/h\n"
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
    matplotlib.figure.Figure
        With ``map_data``: ``speed_kmh`` (n_speed,), ``depth_mm`` (n_depth,), ``max_force_kN``
        ({flat: (n_depth, n_speed) array}, the highest maximum over the positions, i.e.
        ``envelopes(ds)["max_force"]``), ``limit_kN`` and ``filled`` / ``limit_lines``
        ({flat: QuadContourSet}, no entry where the limit lies outside a panel's forces).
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
    speed = ds["speed"].values[order] * 3.6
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
    plt = _plt()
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
        title = _with_model(f"highest contact force over {ds.sizes['position']} impact "
                            f"positions, by speed and flat depth{_selected_words(ds)}", ds.attrs)
    fig.suptitle(title, fontsize=11)
    fig.map_data = dict(speed_kmh=speed, depth_mm=depth, max_force_kN=forces, limit_kN=limit_kn,
                        filled=filled, limit_lines=lines)
    return _finish(fig, path)


def plot_force_spectrum(spec, path=None, title=None, f_range=None):
    """Contact force spectrum: narrow-band PSD (upper) and one-third-octave levels (lower).

    Parameters
    ----------
    spec : xarray.Dataset
        A result of :func:`wheelrail.results.spectra.force_spectrum` (``psd`` [N^2/Hz] over
        ``frequency`` [Hz], ``band_level`` [dB re 1 N] over ``band`` [Hz] with
        ``band_lower`` and ``band_upper``).
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    title : str, optional
    f_range : (float, float), Hz, optional
        Frequency range shown (default: from the lowest band up to :data:`SPECTRUM_F_MAX` or
        the Nyquist frequency, whichever is lower).

    Returns
    -------
    matplotlib.figure.Figure
        Both panels show :data:`SPECTRUM_RANGE_DB` below their peak in the range shown.
    """
    import numpy as np

    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained")
    f = spec["frequency"].values
    psd = spec["psd"].values
    lo = spec["band_lower"].values
    hi = spec["band_upper"].values
    lev = spec["band_level"].values
    if f_range is None:
        f_top = min(SPECTRUM_F_MAX, float(f[-1]))            # f[-1]: the Nyquist frequency
        f_range = (lo[0] if lo.size else max(f[1], 1.0), f_top)
    sel = (f > 0) & (f >= f_range[0]) & (f <= f_range[1])
    ax1.loglog(f[sel], np.maximum(psd[sel], 1e-300), "k-", lw=0.8)
    ax1.set_ylabel("PSD of the contact force [N\u00b2/Hz]")
    if sel.any() and psd[sel].max() > 0:
        peak = float(psd[sel].max())
        ax1.set_ylim(peak * 10 ** (-SPECTRUM_RANGE_DB / 10), peak * 3)
    ok = np.isfinite(lev) & (hi > f_range[0]) & (lo < f_range[1])
    if ok.any():
        edges = np.concatenate([lo[ok][:1], hi[ok]])
        ax2.stairs(lev[ok], edges, color="k", fill=False, baseline=None)
        ax2.plot(np.sqrt(lo[ok] * hi[ok]), lev[ok], "ko", ms=3)
    ax2.set_xscale("log")
    ax2.set_ylabel(f"band level [{spec['band_level'].attrs.get('units', 'dB re 1 N')}]")
    ax2.set_xlabel("frequency f [Hz] (one-third-octave bands below)")
    ax2.set_xlim(*f_range)
    if ok.any():
        top = float(lev[ok].max())
        ax2.set_ylim(top - SPECTRUM_RANGE_DB, top + 5.0)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3)
    if title is None:
        a = spec.attrs
        v = a.get("speed", float("nan")) * 3.6
        title = (f"contact force spectrum: {flat_description(a)}, {v:.0f} km/h\n"
                 f"x = {a.get('x_start', 0):.2f} .. {a.get('x_end', 0):.2f} m, "
                 f"rms {a.get('rms_force', 0) / 1e3:.2f} kN")
    ax1.set_title(title, fontsize=10)
    return _finish(fig, path)


#: line style of each series of the contact-models figure (wheelrail.figures.paper.CONTACT_SERIES)
#: (each contact model's own: wheelrail.contact.base.ContactLaw.series)
CONTACT_STYLES = {s.key: s.style for s in contact_series()}


def plot_contact_models(ds, path=None, title=None):
    """Figure 6 for each contact model: per flat type, the highest and lowest maximum force
    over the impact positions (a band around a line of the highest) and the lowest minimum
    force (thin) over speed, one colour per series.

    Parameters
    ----------
    ds : xarray.Dataset
        Over (contact, flat, depth, speed, position), e.g.
        :func:`wheelrail.figures.paper.contact_models_study`.
    path : str or Path, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    flats = [str(f) for f in ds["flat"].values]
    fig, axes = plt.subplots(1, len(flats), figsize=(6.0 * len(flats), 6.0),
                             layout="constrained", squeeze=False)
    v = ds["speed"].values * 3.6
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
        _static_line(ax, ds)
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
    return _finish(fig, path)

